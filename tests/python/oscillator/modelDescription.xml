<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Oscillator" guid="{8c4e810f-3df3-4a00-8276-176fa3c9f000}"
  description="Damped oscillator m x'' + c x' + k x = f, RK4 inside each step (test FMU)" generationTool="hand-written C"
  variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Oscillator" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="5" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="f" valueReference="0" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="output" variability="continuous" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="2" causality="output" variability="continuous" initial="exact"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="m" valueReference="10" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="c" valueReference="11" causality="parameter" variability="fixed"><Real start="0.4"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="12" causality="parameter" variability="fixed"><Real start="39.47841760435743"/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="13" causality="parameter" variability="fixed"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="v0" valueReference="14" causality="parameter" variability="fixed"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="fail_at" valueReference="15" causality="parameter" variability="fixed" description="a step past this time answers fmi2Discard (fault injection)"><Real start="1e300"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies=""/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
