<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="MotorRadPerSecond" guid="{7c2e9b14-3d5a-4f60-8b1e-2a9c6d4f0e83}"
    description="First-order rotor-speed dynamics, in rad/s"
    generationTool="hand-written C" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="motor_rads" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stopTime="70" stepSize="0.001"/>
  <ModelVariables>
    <ScalarVariable name="omega_cmd1" valueReference="0" causality="input" variability="continuous" description="commanded speed of rotor 1"><Real unit="rad/s" start="131.4124543575133"/></ScalarVariable>
    <ScalarVariable name="omega_cmd2" valueReference="1" causality="input" variability="continuous" description="commanded speed of rotor 2"><Real unit="rad/s" start="131.4124543575133"/></ScalarVariable>
    <ScalarVariable name="omega_cmd3" valueReference="2" causality="input" variability="continuous" description="commanded speed of rotor 3"><Real unit="rad/s" start="131.4124543575133"/></ScalarVariable>
    <ScalarVariable name="omega_cmd4" valueReference="3" causality="input" variability="continuous" description="commanded speed of rotor 4"><Real unit="rad/s" start="131.4124543575133"/></ScalarVariable>
    <ScalarVariable name="omega1" valueReference="4" causality="output" variability="continuous" initial="calculated" description="speed of rotor 1"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="omega2" valueReference="5" causality="output" variability="continuous" initial="calculated" description="speed of rotor 2"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="omega3" valueReference="6" causality="output" variability="continuous" initial="calculated" description="speed of rotor 3"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="omega4" valueReference="7" causality="output" variability="continuous" initial="calculated" description="speed of rotor 4"><Real unit="rad/s"/></ScalarVariable>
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
