<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Kinds" instantiationToken="{kinds}">
  <ModelExchange modelIdentifier="Kinds"/>
  <CoSimulation modelIdentifier="Kinds" canHandleVariableCommunicationStepSize="true"/>
  <TypeDefinitions>
    <Float64Type name="Angle" unit="rad" displayUnit="deg"/>
    <EnumerationType name="Mode"><Item name="off" value="0"/><Item name="on" value="1"/></EnumerationType>
  </TypeDefinitions>
  <ModelVariables>
    <Float64 name="t" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="1" declaredType="Angle" causality="local" variability="continuous" initial="exact" start="1.5"/>
    <Float64 name="der(x)" valueReference="2" causality="local" variability="continuous" derivative="1"/>
    <Int32 name="n" valueReference="3" causality="parameter" variability="fixed" start="3"/>
    <Boolean name="on" valueReference="4" causality="input" start="true"/>
    <String name="label" valueReference="5" causality="parameter" variability="fixed"><Start value="a &lt; b"/></String>
    <Enumeration name="mode" valueReference="6" declaredType="Mode" causality="input" start="1"/>
    <Float64 name="y" valueReference="7" causality="output" variability="continuous"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies="1 4" dependenciesKind="dependent dependent"/>
    <ContinuousStateDerivative valueReference="2" dependencies="1"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
