<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Types2" guid="{a4f2c9e1-0d3b-4e6a-9b57-1c8d2e7f3a90}"
    description="An output of every FMI 2.0 type (Real, Integer, an enumeration, Boolean, String); asks to end the simulation at terminate_at"
    generationTool="hand-written C" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="types2" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Phase">
      <Enumeration>
        <Item name="climb" value="1"/>
        <Item name="circle" value="2"/>
        <Item name="hover" value="3"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="r" valueReference="0" causality="output" variability="continuous" initial="exact" description="time"><Real start="0" unit="s"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="1" causality="input" variability="continuous" description="a Real input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="2" causality="output" variability="continuous" initial="calculated" description="2 x"><Real/></ScalarVariable>
    <ScalarVariable name="terminate_at" valueReference="3" causality="parameter" variability="fixed" description="the first step that reaches this time asks the host to end the simulation"><Real start="1e300" unit="s"/></ScalarVariable>
    <ScalarVariable name="i" valueReference="0" causality="output" variability="discrete" initial="exact" description="1000 n - 5 after n steps"><Integer start="-5"/></ScalarVariable>
    <ScalarVariable name="phase" valueReference="1" causality="output" variability="discrete" initial="exact" description="n mod 3 + 1"><Enumeration declaredType="Phase" start="1"/></ScalarVariable>
    <ScalarVariable name="odd" valueReference="0" causality="output" variability="discrete" initial="exact" description="whether n is odd"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="0" causality="output" variability="discrete" initial="exact" description="step n, odd or even"><String start="step 0, even"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="3" dependencies="2"/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
