<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Counter" guid="{3e8a1c05-6b2d-4f97-a4c3-9d1e7b5f2a68}"
    description="Integer and Boolean outputs and inputs: steps taken, their parity, and the inputs echoed"
    generationTool="hand-written C" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="counter" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="1"><BaseUnit/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="n" valueReference="0" causality="output" variability="discrete" initial="exact" description="steps taken"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="m" valueReference="1" causality="input" variability="discrete" description="an integer input"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="even" valueReference="0" causality="output" variability="discrete" initial="exact" description="whether n is even"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="b" valueReference="1" causality="input" variability="discrete" description="a boolean input"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="parity" valueReference="0" causality="output" variability="discrete" initial="exact" description="even or odd"><String start="even"/></ScalarVariable>
    <ScalarVariable name="said" valueReference="1" causality="input" variability="discrete" description="a string input"><String start=""/></ScalarVariable>
    <ScalarVariable name="echo" valueReference="0" causality="output" variability="discrete" initial="calculated" description="m + b"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="heard" valueReference="1" causality="output" variability="discrete" initial="calculated" description="the length of said"><Real unit="1"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="3" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="7" dependencies="2 4"/>
      <Unknown index="8" dependencies="6"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="7" dependencies="2 4"/>
      <Unknown index="8" dependencies="6"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
