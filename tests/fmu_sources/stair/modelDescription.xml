<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="stair" guid="{6f1d2a57-3c1e-4b8e-9d1a-5e7c0b1f2a03}"
  description="A ramp with direct feedthrough, declared like many tool exports: no output dependencies"
  generationTool="hand-written test FMU" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="stair" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="false"/>
  <TypeDefinitions>
    <SimpleType name="Direction"><Enumeration><Item name="up" value="1"/><Item name="down" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous" description="input added to the ramp"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" description="u + x"><Real/></ScalarVariable>
    <ScalarVariable name="x" valueReference="2" causality="output" variability="continuous" description="the ramp"><Real/></ScalarVariable>
    <ScalarVariable name="rate" valueReference="3" causality="parameter" variability="fixed" description="slope of the ramp"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="x0" valueReference="4" causality="parameter" variability="fixed" description="start of the ramp"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="5" causality="parameter" variability="fixed" description="direction of the ramp"><Enumeration declaredType="Direction" start="1"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="6" causality="parameter" variability="fixed" description="a name"><String start="stair"/></ScalarVariable>
    <ScalarVariable name="stop_time" valueReference="7" causality="parameter" variability="fixed" description="the FMU ends the simulation here (negative: never)"><Real start="-1"/></ScalarVariable>
    <ScalarVariable name="jump" valueReference="8" causality="parameter" variability="fixed" description="added to x on leaving initialization"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="max_step" valueReference="10" causality="parameter" variability="fixed" description="longer steps are refused with Discard (0: none)"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="label_length" valueReference="9" causality="output" variability="discrete" description="characters in label"><Integer/></ScalarVariable>
    <ScalarVariable name="n_in" valueReference="11" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="rising_in" valueReference="12" causality="input" variability="discrete"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="text_in" valueReference="13" causality="input" variability="discrete"><String start=""/></ScalarVariable>
    <ScalarVariable name="direction_in" valueReference="14" causality="input" variability="discrete"><Enumeration declaredType="Direction" start="1"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="15" causality="output" variability="discrete" description="steps taken"><Integer/></ScalarVariable>
    <ScalarVariable name="rising" valueReference="16" causality="output" variability="discrete" description="mode is up"><Boolean/></ScalarVariable>
    <ScalarVariable name="text" valueReference="17" causality="output" variability="discrete" description="the label and one + per step taken (at most 64)"><String/></ScalarVariable>
    <ScalarVariable name="direction" valueReference="18" causality="output" variability="discrete" description="the mode"><Enumeration declaredType="Direction"/></ScalarVariable>
    <ScalarVariable name="echo" valueReference="19" causality="output" variability="continuous" description="n_in + 10 rising_in + 100 length(text_in) + 1000 direction_in"><Real/></ScalarVariable>
    <ScalarVariable name="step_end" valueReference="20" causality="output" variability="continuous" description="the end of the last step, currentCommunicationPoint + communicationStepSize as the FMU adds them"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2"/>
      <Unknown index="3"/>
      <Unknown index="11"/>
      <Unknown index="16"/>
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
