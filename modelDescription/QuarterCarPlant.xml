<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuarterCarPlant"
  guid="{ea0189a5-64f5-4a87-88f3-9f86a976713a}"
  description="Nonlinear quarter car with an electro-hydraulic actuator (load pressure, spool valve, servo current); docs/model.md"
  author="active-suspension project"
  version="0.1.0"
  generationTool="hand-written; checked and compiled into the FMU by fmi2-description"
  variableNamingConvention="structured"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuarterCarPlant"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="true"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="m2"><BaseUnit m="2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="N/m"><BaseUnit kg="1" s="-2"/></Unit>
    <Unit name="N/m3"><BaseUnit kg="1" m="-2" s="-2"/></Unit>
    <Unit name="N/m5"><BaseUnit kg="1" m="-4" s="-2"/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <!-- N (s/m)^0.5 and N/(m^2.5 kg^0.5) have fractional exponents, which BaseUnit cannot state -->
    <Unit name="N.s0.5/m0.5"/>
    <Unit name="N/(m2.5.kg0.5)"/>
    <Unit name="mA"><BaseUnit A="1" factor="0.001"/></Unit>
    <Unit name="m/mA"><BaseUnit m="1" A="-1" factor="1000"/></Unit>
  </UnitDefinitions>

  <LogCategories>
    <Category name="logEvents" description="Operating events (status OK), on entry and on release: bump stop, spool at its hard stop, load pressure at the supply pressure, tyre lift-off and touch-down; integrator settings"/>
    <Category name="logStatusWarning" description="Warnings (results to distrust): input derivatives of an order the FMU ignores"/>
    <Category name="logStatusDiscard" description="Steps the FMU could not complete"/>
    <Category name="logStatusError" description="Refused calls and failed initialisation"/>
    <Category name="logStatusFatal" description="Unrecoverable faults"/>
    <Category name="logCalls" description="Every FMI function call with its arguments"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>

  <ModelVariables>
    <!-- 1 --><ScalarVariable name="road.elevation" valueReference="0" causality="input" variability="continuous" description="r: road elevation under the tyre, upward from static equilibrium">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="valve.current" valueReference="1" causality="input" variability="continuous" description="u: servo-valve current">
      <Real unit="mA" start="0"/></ScalarVariable>

    <!-- 3 --><ScalarVariable name="body.position" valueReference="10" causality="output" variability="continuous" description="x1: body (sprung mass) displacement">
      <Real unit="m"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="body.velocity" valueReference="11" causality="output" variability="continuous" description="x3: body velocity">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="body.acceleration" valueReference="12" causality="output" variability="continuous" description="dx3/dt: body acceleration">
      <Real unit="m/s2"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="wheel.position" valueReference="13" causality="output" variability="continuous" description="x2: wheel (unsprung mass) displacement">
      <Real unit="m"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="wheel.velocity" valueReference="14" causality="output" variability="continuous" description="x4: wheel velocity">
      <Real unit="m/s"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="actuator.pressure" valueReference="15" causality="output" variability="continuous" description="x5: load pressure across the piston, P_p">
      <Real unit="Pa"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="actuator.force" valueReference="16" causality="output" variability="continuous" description="F = A x5: actuator force, upward on the body and downward on the wheel">
      <Real unit="N"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="valve.position" valueReference="17" causality="output" variability="continuous" description="x6: spool valve displacement">
      <Real unit="m"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="suspension.deflection" valueReference="18" causality="output" variability="continuous" description="d = x1 - x2: suspension deflection">
      <Real unit="m"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="tyre.deflection" valueReference="19" causality="output" variability="continuous" description="x2 - r: tyre deflection (positive when the tyre is stretched)">
      <Real unit="m"/></ScalarVariable>

    <!-- 13 --><ScalarVariable name="sprung_mass" valueReference="100" causality="parameter" variability="fixed" description="M_s: sprung (body) mass of the quarter car">
      <Real unit="kg" start="443" min="1e-3"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="unsprung_mass" valueReference="101" causality="parameter" variability="fixed" description="M_u: unsprung (wheel) mass">
      <Real unit="kg" start="40" min="1e-3"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="spring_linear_stiffness" valueReference="102" causality="parameter" variability="fixed" description="K_l: linear suspension spring stiffness">
      <Real unit="N/m" start="14671" min="0"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="spring_cubic_stiffness" valueReference="103" causality="parameter" variability="fixed" description="K_n: cubic suspension spring coefficient (force K_n d^3)">
      <Real unit="N/m3" start="100000" min="0"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="damper_linear_coefficient" valueReference="104" causality="parameter" variability="fixed" description="C_l: linear damping coefficient">
      <Real unit="N.s/m" start="100" min="0"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="damper_asymmetric_coefficient" valueReference="105" causality="parameter" variability="fixed" description="C_s: asymmetric damping coefficient (force C_s |dv|)">
      <Real unit="N.s/m" start="220" min="0"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="damper_sqrt_coefficient" valueReference="106" causality="parameter" variability="fixed" description="C_n: square-root damping coefficient (force C_n sqrt(|dv|) sgn(dv))">
      <Real unit="N.s0.5/m0.5" start="41400" min="0"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="tyre_stiffness" valueReference="107" causality="parameter" variability="fixed" description="K_t: tyre stiffness">
      <Real unit="N/m" start="124660" min="0"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="travel_limit" valueReference="108" causality="parameter" variability="fixed" description="x_b: suspension travel limit, where the bump stops engage">
      <Real unit="m" start="0.08" min="1e-6"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="bump_stop_stiffness" valueReference="109" causality="parameter" variability="fixed" description="k_bs: bump-stop stiffness beyond the travel limit (assumed; docs/model.md)">
      <Real unit="N/m" start="1000000" min="0"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="piston_area" valueReference="110" causality="parameter" variability="fixed" description="A: actuator piston area">
      <Real unit="m2" start="3.35e-4" min="0"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="hydraulic_stiffness" valueReference="111" causality="parameter" variability="fixed" description="alpha = 4 beta_e / V_t: hydraulic stiffness of the actuator chambers">
      <Real unit="N/m5" start="4.515e13" min="0"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="leakage_coefficient" valueReference="112" causality="parameter" variability="fixed" description="beta: internal leakage coefficient of the pressure dynamics">
      <Real unit="1/s" start="1" min="0"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="flow_gain" valueReference="113" causality="parameter" variability="fixed" description="gamma: servo-valve flow gain">
      <Real unit="N/(m2.5.kg0.5)" start="1.545e9" min="0"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="supply_pressure" valueReference="114" causality="parameter" variability="fixed" description="P_s: hydraulic supply pressure">
      <Real unit="Pa" start="10342500" min="1"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="spool_time_constant" valueReference="115" causality="parameter" variability="fixed" description="tau: servo-valve spool time constant">
      <Real unit="s" start="0.03333333333333333" min="1e-6"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="valve_gain" valueReference="116" causality="parameter" variability="fixed" description="k: spool displacement per unit current at steady state">
      <Real unit="m/mA" start="1e-3" min="0"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="spool_limit" valueReference="117" causality="parameter" variability="fixed" description="x6_max: spool hard stop, |x6| &lt;= x6_max">
      <Real unit="m" start="0.01" min="0"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="hydraulic_scale" valueReference="118" causality="parameter" variability="tunable" description="theta: true hydraulic scale of the pressure dynamics, unknown to the controller (nominal 1); tunable to study adaptation">
      <Real start="1" min="0.01" max="100"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="integrator_tolerance" valueReference="119" causality="parameter" variability="fixed" description="Relative tolerance of the internal error-controlled integrator (absolute tolerances scale with it); a tighter tolerance given in fmi2SetupExperiment is used instead, a looser one is not (masters such as OMSimulator always pass one)">
      <Real start="1e-6" min="1e-10" max="1e-2"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="initial_body_position" valueReference="120" causality="parameter" variability="fixed" description="x1 at the start time">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="initial_wheel_position" valueReference="121" causality="parameter" variability="fixed" description="x2 at the start time">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="initial_body_velocity" valueReference="122" causality="parameter" variability="fixed" description="x3 at the start time">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="initial_wheel_velocity" valueReference="123" causality="parameter" variability="fixed" description="x4 at the start time">
      <Real unit="m/s" start="0"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="initial_pressure" valueReference="124" causality="parameter" variability="fixed" description="x5 at the start time (ignored when the actuator is disabled)">
      <Real unit="Pa" start="0"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="initial_spool_position" valueReference="125" causality="parameter" variability="fixed" description="x6 at the start time, within +-spool_limit (ignored when the actuator is disabled)">
      <Real unit="m" start="0"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="actuator_enabled" valueReference="126" causality="parameter" variability="fixed" description="false: passive quarter car (F = 0, x5 and x6 stay 0), the baseline for every active result">
      <Boolean start="true"/></ScalarVariable>

    <!-- outputs added after the parameters, so that the indices above stay as they were -->
    <!-- 40 --><ScalarVariable name="tyre.dynamic_load_ratio" valueReference="20" causality="output" variability="continuous" description="F_t / ((M_s + M_u) g): dynamic tyre load over the static load, F_t = K_t (r - x2) while the tyre is on the road; -1 while the wheel is off the road (never below -1 with tyre_lift_off)">
      <Real/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="suspension.travel_ratio" valueReference="21" causality="output" variability="continuous" description="d / x_b: suspension deflection over the travel limit; beyond +-1 the bump stop is engaged">
      <Real/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="tyre_lift_off" valueReference="127" causality="parameter" variability="fixed" description="true: unilateral tyre contact, F_t = max(K_t (r - x2), -(M_s + M_u) g): the tyre pushes but cannot pull, the wheel leaves the road when its static load is used up (lift-off and touch-down are logged events); false: the paper's linear tyre F_t = K_t (r - x2), which can pull the wheel down to the road">
      <Boolean start="true"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies="1" dependenciesKind="constant"/>
      <Unknown index="40" dependencies="1" dependenciesKind="constant"/>
      <Unknown index="41" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="33"/>
      <Unknown index="4" dependencies="35"/>
      <Unknown index="5" dependencies="13 15 16 17 18 19 21 22 23 33 34 35 36 37 39"/>
      <Unknown index="6" dependencies="34"/>
      <Unknown index="7" dependencies="36"/>
      <Unknown index="8" dependencies="37 39"/>
      <Unknown index="9" dependencies="23 37 39"/>
      <Unknown index="10" dependencies="38 39"/>
      <Unknown index="11" dependencies="33 34"/>
      <Unknown index="12" dependencies="1 34"/>
      <Unknown index="40" dependencies="1 13 14 20 34 42"/>
      <Unknown index="41" dependencies="21 33 34"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
