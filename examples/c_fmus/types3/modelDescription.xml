<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Types3" instantiationToken="{5b1e7d3a-2c94-4f08-8a6e-3d9f1b2c7e45}"
    description="An output of every FMI 3.0 type, arrays included; asks to end the simulation at terminate_at"
    generationTool="hand-written C" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="types3" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="s"><BaseUnit s="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Phase">
      <Item name="climb" value="1"/>
      <Item name="circle" value="2"/>
      <Item name="hover" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.1"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="y64" valueReference="1" causality="output" variability="continuous" description="t" unit="s"/>
    <Float32 name="y32" valueReference="2" causality="output" variability="continuous" description="t / 2"/>
    <Int8 name="i8" valueReference="3" causality="output" variability="discrete" description="-(n mod 100)"/>
    <UInt8 name="u8" valueReference="4" causality="output" variability="discrete" description="7 n mod 256"/>
    <Int16 name="i16" valueReference="5" causality="output" variability="discrete" description="-300 n"/>
    <UInt16 name="u16" valueReference="6" causality="output" variability="discrete" description="1000 n mod 65536"/>
    <Int32 name="i32" valueReference="7" causality="output" variability="discrete" description="-100000 n"/>
    <UInt32 name="u32" valueReference="8" causality="output" variability="discrete" description="3000000000 + n"/>
    <Int64 name="i64" valueReference="9" causality="output" variability="discrete" description="-5000000000 n - 1"/>
    <UInt64 name="u64" valueReference="10" causality="output" variability="discrete" description="10^19 + n"/>
    <Boolean name="b" valueReference="11" causality="output" variability="discrete" description="n is odd"/>
    <String name="s" valueReference="12" causality="output" variability="discrete" description="step n"/>
    <Binary name="bin" valueReference="13" causality="output" variability="discrete" description="the bytes n, 0xab, 255 - n"/>
    <Enumeration name="e" valueReference="14" declaredType="Phase" causality="output" variability="discrete" description="n mod 3 + 1"/>
    <Float64 name="ua" valueReference="15" causality="input" variability="continuous" start="0 0 0" description="an input array">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="ya" valueReference="16" causality="output" variability="continuous" description="(k + 1) ua[k] + t">
      <Dimension start="3"/>
    </Float64>
    <Int32 name="ia" valueReference="17" causality="output" variability="discrete" description="10 n + 2 i + j">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Int32>
    <Float64 name="terminate_at" valueReference="18" causality="parameter" variability="fixed" start="1e300" unit="s"
             description="the first step that reaches this time asks the host to end the simulation"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1" dependencies=""/>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="13" dependencies=""/>
    <Output valueReference="14" dependencies=""/>
    <Output valueReference="16" dependencies="15"/>
    <Output valueReference="17" dependencies=""/>
    <InitialUnknown valueReference="1" dependencies=""/>
    <InitialUnknown valueReference="2" dependencies=""/>
    <InitialUnknown valueReference="3" dependencies=""/>
    <InitialUnknown valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="5" dependencies=""/>
    <InitialUnknown valueReference="6" dependencies=""/>
    <InitialUnknown valueReference="7" dependencies=""/>
    <InitialUnknown valueReference="8" dependencies=""/>
    <InitialUnknown valueReference="9" dependencies=""/>
    <InitialUnknown valueReference="10" dependencies=""/>
    <InitialUnknown valueReference="11" dependencies=""/>
    <InitialUnknown valueReference="12" dependencies=""/>
    <InitialUnknown valueReference="13" dependencies=""/>
    <InitialUnknown valueReference="14" dependencies=""/>
    <InitialUnknown valueReference="16" dependencies="15"/>
    <InitialUnknown valueReference="17" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
