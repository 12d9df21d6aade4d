<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Motor" guid="{4d0f7a3e-8c1b-4f7e-9a55-3b8d2e6f1a90}"
    description="First-order rotor-speed dynamics between a speed command and the rotors"
    generationTool="hand-written C" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="motor" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="rpm"><BaseUnit s="-1" rad="1" factor="0.10471975511965977"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="70" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="omega_cmd1" valueReference="0" causality="input" variability="continuous" description="commanded speed of rotor 1"><Real unit="rpm" start="1254.8965016901793"/></ScalarVariable>
    <ScalarVariable name="omega_cmd2" valueReference="1" causality="input" variability="continuous" description="commanded speed of rotor 2"><Real unit="rpm" start="1254.8965016901793"/></ScalarVariable>
    <ScalarVariable name="omega_cmd3" valueReference="2" causality="input" variability="continuous" description="commanded speed of rotor 3"><Real unit="rpm" start="1254.8965016901793"/></ScalarVariable>
    <ScalarVariable name="omega_cmd4" valueReference="3" causality="input" variability="continuous" description="commanded speed of rotor 4"><Real unit="rpm" start="1254.8965016901793"/></ScalarVariable>
    <ScalarVariable name="omega1" valueReference="4" causality="output" variability="continuous" initial="calculated" description="speed of rotor 1"><Real unit="rpm"/></ScalarVariable>
    <ScalarVariable name="omega2" valueReference="5" causality="output" variability="continuous" initial="calculated" description="speed of rotor 2"><Real unit="rpm"/></ScalarVariable>
    <ScalarVariable name="omega3" valueReference="6" causality="output" variability="continuous" initial="calculated" description="speed of rotor 3"><Real unit="rpm"/></ScalarVariable>
    <ScalarVariable name="omega4" valueReference="7" causality="output" variability="continuous" initial="calculated" description="speed of rotor 4"><Real unit="rpm"/></ScalarVariable>
    <ScalarVariable name="tau" valueReference="8" causality="parameter" variability="fixed" initial="exact" description="time constant of the rotor speed"><Real unit="s" start="0.01" min="0"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5" dependencies="1 9"/>
      <Unknown index="6" dependencies="2 9"/>
      <Unknown index="7" dependencies="3 9"/>
      <Unknown index="8" dependencies="4 9"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
