<?xml version="1.0" encoding="UTF-8"?>
<!-- A first-order lag written by hand in C, with conventions unlike ours:
     flat camelCase names, value references from 100 (an Integer and a Real
     share 100), Model Exchange and Co-Simulation in one description, no
     units, an output with direct feedthrough from the input. The tests
     compile lag.c with gcc and zip this file beside the binary. -->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="Lag"
  guid="{6a1f3c52-1d2e-4f7b-9a8c-0c5e2b7d9f10}"
  description="y = x + D u, T dx/dt = u - x"
  generationTool="hand-written C fixture"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Lag" canNotUseMemoryManagementFunctions="false"/>
  <CoSimulation modelIdentifier="Lag" canHandleVariableCommunicationStepSize="true"/>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="signalIn" valueReference="100" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="signalOut" valueReference="101" causality="output" variability="continuous">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="lagState" valueReference="102" causality="local" variability="continuous" initial="exact">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="der(lagState)" valueReference="103" causality="local" variability="continuous">
      <Real derivative="3"/>
    </ScalarVariable>
    <ScalarVariable name="timeConstant" valueReference="104" causality="parameter" variability="fixed">
      <Real start="0.5" min="1e-6"/>
    </ScalarVariable>
    <ScalarVariable name="feedthrough" valueReference="105" causality="parameter" variability="fixed">
      <Real start="0.25"/>
    </ScalarVariable>
    <ScalarVariable name="failAt" valueReference="106" causality="parameter" variability="fixed" description="doStep fails once the step passes this time (negative: never)">
      <Real start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="warnAt" valueReference="107" causality="parameter" variability="fixed" description="doStep warns once when the step passes this time (negative: never)">
      <Real start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="stepCount" valueReference="100" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="stopAt" valueReference="108" causality="parameter" variability="fixed" description="a step that would pass this time returns fmi2Discard and asks to terminate (negative: never)">
      <Real start="-1"/>
    </ScalarVariable>
    <ScalarVariable name="countIn" valueReference="101" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="countOut" valueReference="102" causality="output" variability="discrete" description="2 countIn">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="enableIn" valueReference="100" causality="input" variability="discrete" description="false: the state holds">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="aboveHalf" valueReference="101" causality="output" variability="discrete" description="lagState &gt; 0.5">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="labelIn" valueReference="100" causality="input" variability="discrete">
      <String start="none"/>
    </ScalarVariable>
    <ScalarVariable name="labelOut" valueReference="101" causality="output" variability="discrete" description="labelIn, '#', countIn">
      <String/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1 3"/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="12" dependencies="11"/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="16" dependencies="11 15"/>
    </Outputs>
    <Derivatives>
      <Unknown index="4" dependencies="1 3"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="4"/>
      <Unknown index="9"/>
      <Unknown index="12"/>
      <Unknown index="14"/>
      <Unknown index="16"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
