<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="AllTypes" guid="{5f1c9a52-7b0e-4d7e-9a31-a11e7f0c0001}"
  description="A parameter, an input and an output of every FMI 2.0 type, and a step counter (test FMU); the outputs are in AllTypes.c"
  generationTool="hand-written C" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="AllTypes" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canGetAndSetFMUstate="false"
    canSerializeFMUstate="false" providesDirectionalDerivative="false"/>
  <TypeDefinitions>
    <SimpleType name="Colour">
      <Enumeration>
        <Item name="red" value="1" description="index 0"/>
        <Item name="green" value="2" description="index 1"/>
        <Item name="blue" value="3" description="index 2"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents"/>
    <Category name="logStatusDiscard"/>
    <Category name="logStatusError"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="real_param" valueReference="0" causality="parameter" variability="fixed" initial="exact"><Real start="2"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="real_in" valueReference="1" causality="input" variability="continuous"><Real start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="real_out" valueReference="2" causality="output" variability="continuous" initial="calculated" description="real_param * time + real_in"><Real/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="int_param" valueReference="3" causality="parameter" variability="fixed" initial="exact"><Integer start="3"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="int_in" valueReference="4" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="int_out" valueReference="5" causality="output" variability="discrete" initial="calculated" description="int_param + int_in + counter"><Integer/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="counter" valueReference="6" causality="output" variability="discrete" initial="calculated" description="number of fmi2DoStep calls done"><Integer/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="bool_param" valueReference="7" causality="parameter" variability="fixed" initial="exact"><Boolean start="false"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="bool_in" valueReference="8" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="bool_out" valueReference="9" causality="output" variability="discrete" initial="calculated" description="bool_param XOR bool_in XOR (counter odd)"><Boolean/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="string_param" valueReference="10" causality="parameter" variability="fixed" initial="exact"><String start="abc"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="string_in" valueReference="11" causality="input" variability="discrete"><String start=""/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="string_out" valueReference="12" causality="output" variability="discrete" initial="calculated" description="string_param string_in '/' counter"><String/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="enum_param" valueReference="13" causality="parameter" variability="fixed" initial="exact"><Enumeration declaredType="Colour" start="1"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="enum_in" valueReference="14" causality="input" variability="discrete"><Enumeration declaredType="Colour" start="1"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="enum_out" valueReference="15" causality="output" variability="discrete" initial="calculated" description="item ((enum_param - 1) + (enum_in - 1) + counter) mod 3, plus 1"><Enumeration declaredType="Colour"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="2" dependenciesKind="constant"/>
      <Unknown index="6" dependencies="5"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="10" dependencies="9"/>
      <Unknown index="13" dependencies="12"/>
      <Unknown index="16" dependencies="15"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2"/>
      <Unknown index="6" dependencies="4 5"/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="10" dependencies="8 9"/>
      <Unknown index="13" dependencies="11 12"/>
      <Unknown index="16" dependencies="14 15"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
