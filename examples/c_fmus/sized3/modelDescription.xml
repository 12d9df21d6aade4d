<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Sized3" instantiationToken="{c4a1f7e2-93d5-4b6a-8e20-5f1d3b7a9c64}"
    description="Arrays sized by structural parameters: y = gain .* u + t (k + 1) of length n, z of n x m"
    generationTool="hand-written C" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="sized3" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time"/>
    <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="fixed" start="3" min="1" max="8"
            description="length of gain, u and y, rows of z (set in Configuration Mode)"/>
    <UInt64 name="m" valueReference="2" causality="structuralParameter" variability="fixed" start="2" min="1" max="4"
            description="columns of z (set in Configuration Mode)"/>
    <Float64 name="gain" valueReference="3" causality="parameter" variability="fixed" start="1 2 3"
             description="gains, k + 1 by default">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="u" valueReference="4" causality="input" variability="continuous" start="0 0 0" description="inputs">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="y" valueReference="5" causality="output" variability="continuous" description="gain[k] u[k] + (k + 1) t">
      <Dimension valueReference="1"/>
    </Float64>
    <Float64 name="z" valueReference="6" causality="output" variability="continuous" description="10 i + j + t">
      <Dimension valueReference="1"/>
      <Dimension valueReference="2"/>
    </Float64>
    <Float64 name="total" valueReference="7" causality="output" variability="continuous" description="the sum of y"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="5" dependencies="4"/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies="4"/>
    <InitialUnknown valueReference="5" dependencies="1 3 4"/>
    <InitialUnknown valueReference="6" dependencies="1 2"/>
    <InitialUnknown valueReference="7" dependencies="1 3 4"/>
  </ModelStructure>
</fmiModelDescription>
