<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Types3" instantiationToken="{types3-0001}"
  description="A variable of every FMI 3.0 type, and arrays (a test fixture)">
  <CoSimulation modelIdentifier="Types3" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="Mode">
      <Item name="off" value="1"/>
      <Item name="on" value="2"/>
      <Item name="auto" value="3"/>
    </EnumerationType>
  </TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.25"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float32 name="f32_in" valueReference="1" causality="input" start="0" unit="m"/>
    <Float32 name="f32_out" valueReference="2" causality="output" unit="m"/>
    <Int8 name="i8_in" valueReference="3" causality="input" start="0"/>
    <Int8 name="i8_out" valueReference="4" causality="output"/>
    <UInt8 name="u8_in" valueReference="5" causality="input" start="0"/>
    <UInt8 name="u8_out" valueReference="6" causality="output"/>
    <Int16 name="i16_in" valueReference="7" causality="input" start="0"/>
    <Int16 name="i16_out" valueReference="8" causality="output"/>
    <UInt16 name="u16_in" valueReference="9" causality="input" start="0"/>
    <UInt16 name="u16_out" valueReference="10" causality="output"/>
    <Int32 name="i32_in" valueReference="11" causality="input" start="0"/>
    <Int32 name="i32_out" valueReference="12" causality="output"/>
    <UInt32 name="u32_in" valueReference="13" causality="input" start="0"/>
    <UInt32 name="u32_out" valueReference="14" causality="output"/>
    <Int64 name="i64_in" valueReference="15" causality="input" start="0"/>
    <Int64 name="i64_out" valueReference="16" causality="output"/>
    <UInt64 name="u64_in" valueReference="17" causality="input" start="0"/>
    <UInt64 name="u64_out" valueReference="18" causality="output"/>
    <Boolean name="bool_in" valueReference="19" causality="input" start="false"/>
    <Boolean name="bool_out" valueReference="20" causality="output"/>
    <String name="str_in" valueReference="21" causality="input"><Start value=""/></String>
    <String name="str_out" valueReference="22" causality="output"/>
    <Binary name="bin_in" valueReference="23" causality="input"><Start value=""/></Binary>
    <Binary name="bin_out" valueReference="24" causality="output"/>
    <Enumeration name="mode_in" valueReference="25" declaredType="Mode" causality="input" start="1"/>
    <Enumeration name="mode_out" valueReference="26" declaredType="Mode" causality="output"/>
    <Float64 name="A" valueReference="27" causality="parameter" variability="tunable" start="1 2 3 4 5 6">
      <Dimension start="2"/>
      <Dimension start="3"/>
    </Float64>
    <Float64 name="u" valueReference="28" causality="input" start="0 0 0">
      <Dimension start="3"/>
    </Float64>
    <Float64 name="y" valueReference="29" causality="output">
      <Dimension start="2"/>
    </Float64>
    <Int16 name="k" valueReference="30" causality="parameter" variability="fixed" start="7 -7">
      <Dimension start="2"/>
    </Int16>
    <Int32 name="ksum" valueReference="31" causality="output"/>
    <UInt64 name="steps" valueReference="32" causality="output"/>
    <Boolean name="pos" valueReference="33" causality="output">
      <Dimension start="3"/>
    </Boolean>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="1"/>
    <Output valueReference="4" dependencies="3"/>
    <Output valueReference="6" dependencies="5"/>
    <Output valueReference="8" dependencies="7"/>
    <Output valueReference="10" dependencies="9"/>
    <Output valueReference="12" dependencies="11"/>
    <Output valueReference="14" dependencies="13"/>
    <Output valueReference="16" dependencies="15"/>
    <Output valueReference="18" dependencies="17"/>
    <Output valueReference="20" dependencies="19"/>
    <Output valueReference="22" dependencies="21"/>
    <Output valueReference="24" dependencies="23"/>
    <Output valueReference="26" dependencies="25"/>
    <Output valueReference="29" dependencies="27 28"/>
    <Output valueReference="31" dependencies="30"/>
    <Output valueReference="32" dependencies=""/>
    <Output valueReference="33" dependencies="28"/>
    <InitialUnknown valueReference="2" dependencies="1"/>
    <InitialUnknown valueReference="4" dependencies="3"/>
    <InitialUnknown valueReference="6" dependencies="5"/>
    <InitialUnknown valueReference="8" dependencies="7"/>
    <InitialUnknown valueReference="10" dependencies="9"/>
    <InitialUnknown valueReference="12" dependencies="11"/>
    <InitialUnknown valueReference="14" dependencies="13"/>
    <InitialUnknown valueReference="16" dependencies="15"/>
    <InitialUnknown valueReference="18" dependencies="17"/>
    <InitialUnknown valueReference="20" dependencies="19"/>
    <InitialUnknown valueReference="22" dependencies="21"/>
    <InitialUnknown valueReference="24" dependencies="23"/>
    <InitialUnknown valueReference="26" dependencies="25"/>
    <InitialUnknown valueReference="29" dependencies="27 28"/>
    <InitialUnknown valueReference="31" dependencies="30"/>
    <InitialUnknown valueReference="32" dependencies=""/>
    <InitialUnknown valueReference="33" dependencies="28"/>
  </ModelStructure>
</fmiModelDescription>
