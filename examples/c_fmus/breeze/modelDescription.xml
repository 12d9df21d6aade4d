<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Breeze" guid="{3f6b2d8e-91a4-4c57-b0d2-6e8a1c4f7b95}"
    description="A steady breeze from a speed in km/h and a compass bearing"
    generationTool="hand-written C" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="breeze" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="km/h"><BaseUnit m="1" s="-1" factor="0.2777777777777778"/></Unit>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="speed" valueReference="0" causality="parameter" variability="fixed" initial="exact" description="wind speed"><Real unit="km/h" start="7.2" min="0"/></ScalarVariable>
    <ScalarVariable name="bearing" valueReference="1" causality="parameter" variability="fixed" initial="exact" description="compass bearing the wind blows towards, clockwise from north"><Real unit="deg" start="90"/></ScalarVariable>
    <ScalarVariable name="east" valueReference="2" causality="output" variability="continuous" initial="calculated" description="wind towards the east"><Real unit="km/h"/></ScalarVariable>
    <ScalarVariable name="north" valueReference="3" causality="output" variability="continuous" initial="calculated" description="wind towards the north"><Real unit="km/h"/></ScalarVariable>
    <ScalarVariable name="up" valueReference="4" causality="output" variability="continuous" initial="calculated" description="wind upwards"><Real unit="km/h"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies=""/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2"/>
      <Unknown index="4" dependencies="1 2"/>
      <Unknown index="5" dependencies="1 2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
