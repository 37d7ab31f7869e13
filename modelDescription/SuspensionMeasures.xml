<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="SuspensionMeasures"
  guid="{5b0f3c52-8d1e-4c3a-9a57-7e2d4f6b9c11}"
  description="Running performance measures of docs/model.md over the communication points of a co-simulation: RMS, peak and ISO 2631-1 Wk-weighted body acceleration, working space, road holding, actuator effort"
  author="active-suspension project"
  version="0.1.0"
  generationTool="hand-written; checked and compiled into the FMU by fmi2-description"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SuspensionMeasures"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="mA"><BaseUnit A="1" factor="0.001"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Settings in effect"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusDiscard" description="Steps the FMU could not complete"/>
    <Category name="logStatusError" description="Refused calls and failed initialisation"/>
    <Category name="logStatusFatal" description="Unrecoverable faults"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="body.acceleration" valueReference="0" causality="input" variability="continuous" description="dx3/dt from the plant">
      <Real unit="m/s2" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="body.position" valueReference="1" causality="input" variability="continuous" description="x1 from the plant">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="suspension.deflection" valueReference="2" causality="input" variability="continuous" description="d = x1 - x2 from the plant">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="tyre.deflection" valueReference="3" causality="input" variability="continuous" description="x2 - r from the plant">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="actuator.force" valueReference="4" causality="input" variability="continuous" description="A x5 from the plant">
      <Real unit="N" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="valve.current" valueReference="5" causality="input" variability="continuous" description="u from the controller (0 when unconnected: the passive car)">
      <Real unit="mA" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="adaptation.estimate" valueReference="6" causality="input" variability="continuous" description="theta_hat from the controller">
      <Real start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="tyre.dynamic_load_ratio" valueReference="7" causality="input" variability="continuous" description="K_t (r - x2) / ((M_s + M_u) g) from the plant, which holds the vehicle's parameters">
      <Real start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="suspension.travel_ratio" valueReference="8" causality="input" variability="continuous" description="d / x_b from the plant">
      <Real start="0"/></ScalarVariable>

    <!-- 10 --><ScalarVariable name="rms_body_acceleration" valueReference="10" causality="output" variability="continuous" description="RMS body acceleration">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="peak_body_acceleration" valueReference="11" causality="output" variability="continuous" description="peak |body acceleration|">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="wk_rms_body_acceleration" valueReference="12" causality="output" variability="continuous" description="ISO 2631-1 Wk-weighted RMS body acceleration (Wk filter, input held over each step)">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="peak_suspension_deflection" valueReference="13" causality="output" variability="continuous" description="suspension working space: peak |d|">
      <Real unit="m"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="working_space_used" valueReference="14" causality="output" variability="continuous" description="peak |d| / x_b">
      <Real/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="rms_tyre_deflection" valueReference="15" causality="output" variability="continuous" description="RMS tyre deflection">
      <Real unit="m"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="peak_dynamic_tyre_load_ratio" valueReference="16" causality="output" variability="continuous" description="peak K_t |x2 - r| / ((M_s + M_u) g)">
      <Real/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="rms_dynamic_tyre_load_ratio" valueReference="17" causality="output" variability="continuous" description="RMS of K_t |x2 - r| / ((M_s + M_u) g)">
      <Real/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="peak_actuator_force" valueReference="18" causality="output" variability="continuous" description="actuator effort: peak A |x5|">
      <Real unit="N"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="peak_valve_current" valueReference="19" causality="output" variability="continuous" description="actuator effort: peak |u|">
      <Real unit="mA"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="final_estimate" valueReference="20" causality="output" variability="continuous" description="theta_hat at the latest communication point">
      <Real/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="body_position_min" valueReference="21" causality="output" variability="continuous" description="lowest body displacement">
      <Real unit="m"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="body_position_max" valueReference="22" causality="output" variability="continuous" description="highest body displacement">
      <Real unit="m"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="samples" valueReference="23" causality="output" variability="discrete" description="number of communication points the measures are taken over (those after the start)">
      <Integer/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="10" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="11" dependencies="1" dependenciesKind="dependent"/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies="3" dependenciesKind="dependent"/>
      <Unknown index="14" dependencies="9" dependenciesKind="dependent"/>
      <Unknown index="15" dependencies="4" dependenciesKind="dependent"/>
      <Unknown index="16" dependencies="8" dependenciesKind="dependent"/>
      <Unknown index="17" dependencies="8" dependenciesKind="dependent"/>
      <Unknown index="18" dependencies="5" dependenciesKind="dependent"/>
      <Unknown index="19" dependencies="6" dependenciesKind="dependent"/>
      <Unknown index="20" dependencies="7" dependenciesKind="dependent"/>
      <Unknown index="21" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="22" dependencies="2" dependenciesKind="dependent"/>
      <Unknown index="23" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies="7"/>
      <Unknown index="21" dependencies="2"/>
      <Unknown index="22" dependencies="2"/>
      <Unknown index="23" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
