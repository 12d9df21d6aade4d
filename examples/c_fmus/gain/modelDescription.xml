<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{0c6f3b27-9d14-4a85-b2e9-7f5a1d8c3e60}"
    description="y = k u + w, a direct feedthrough of both inputs, for algebraic loops"
    generationTool="hand-written C" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="gain" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous" description="the gained input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="w" valueReference="1" causality="input" variability="continuous" description="the added input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="2" causality="parameter" variability="fixed" description="the gain"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output" variability="continuous" initial="calculated" description="k u + w"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4" dependencies="1 2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
