<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Aircraft" instantiationToken="{2703745d-d15d-afb6-ec40-9d5a921e9f77}" description="F-4E longitudinal dynamics at Mach 1.1, sea level (rigid body, stability axes)" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="Aircraft" canGetAndSetFMUState="true" canSerializeFMUState="true" needsCompletedIntegratorStep="true"/>
  <CoSimulation modelIdentifier="Aircraft" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
      <DisplayUnit name="deg/s" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls that failed: the reason, naming the variable or state at fault"/>
    <Category name="logStatusWarning" description="Calls that succeeded with a warning"/>
    <Category name="logStatusFatal" description="Internal failures (a panic) that make the instance unusable"/>
    <Category name="logStatusDiscard" description="Calls that returned Discard (a status that is not available)"/>
    <Category name="logCalls" description="Every call with its arguments (debug logging)"/>
    <Category name="logAll" description="Every category above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.0005"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1073741824" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="eta" valueReference="0" description="elevator deflection" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="thrust" valueReference="1" description="thrust perturbation" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="u" valueReference="2" description="forward speed perturbation" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="w" valueReference="3" description="normal speed perturbation" causality="output" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="q" valueReference="4" description="pitch rate" causality="output" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="theta" valueReference="5" description="pitch attitude" causality="output" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="A" valueReference="6" description="state matrix" causality="parameter" variability="fixed" initial="exact" start="-0.068 -0.011 0.0 -9.81 0.023 -2.1 375.0 0.0 0.011 -0.16 -2.2 0.0 0.0 0.0 1.0 0.0">
      <Dimension start="4"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="B" valueReference="22" description="input matrix" causality="parameter" variability="fixed" initial="exact" start="-0.41 1.0 -77.0 -0.09 -61.0 -0.11 0.0 0.0">
      <Dimension start="4"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="C" valueReference="30" description="output matrix" causality="parameter" variability="fixed" initial="exact" start="1.0 0.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 0.0 1.0">
      <Dimension start="4"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="D" valueReference="46" description="feedthrough matrix" causality="parameter" variability="fixed" initial="exact" start="0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0">
      <Dimension start="4"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="x0[1]" valueReference="54" description="initial value of state 1 (u)" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="0.0"/>
    <Float64 name="x0[2]" valueReference="55" description="initial value of state 2 (w)" causality="parameter" variability="fixed" initial="exact" unit="m/s" start="0.0"/>
    <Float64 name="x0[3]" valueReference="56" description="initial value of state 3 (q)" causality="parameter" variability="fixed" initial="exact" unit="rad/s" start="0.0"/>
    <Float64 name="x0[4]" valueReference="57" description="initial value of state 4 (theta)" causality="parameter" variability="fixed" initial="exact" unit="rad" start="0.0"/>
    <Float64 name="x[1]" valueReference="58" description="state 1 (u)" causality="local" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="x[2]" valueReference="59" description="state 2 (w)" causality="local" variability="continuous" initial="calculated" unit="m/s"/>
    <Float64 name="x[3]" valueReference="60" description="state 3 (q)" causality="local" variability="continuous" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="x[4]" valueReference="61" description="state 4 (theta)" causality="local" variability="continuous" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="der(x[1])" valueReference="62" description="time derivative of state 1 (u)" causality="local" variability="continuous" initial="calculated" derivative="58"/>
    <Float64 name="der(x[2])" valueReference="63" description="time derivative of state 2 (w)" causality="local" variability="continuous" initial="calculated" derivative="59"/>
    <Float64 name="der(x[3])" valueReference="64" description="time derivative of state 3 (q)" causality="local" variability="continuous" initial="calculated" derivative="60"/>
    <Float64 name="der(x[4])" valueReference="65" description="time derivative of state 4 (theta)" causality="local" variability="continuous" initial="calculated" derivative="61"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="58"/>
    <Output valueReference="3" dependencies="59"/>
    <Output valueReference="4" dependencies="60"/>
    <Output valueReference="5" dependencies="61"/>
    <ContinuousStateDerivative valueReference="62" dependencies="0 1 58 59 61"/>
    <ContinuousStateDerivative valueReference="63" dependencies="0 1 58 59 60"/>
    <ContinuousStateDerivative valueReference="64" dependencies="0 1 58 59 60"/>
    <ContinuousStateDerivative valueReference="65" dependencies="60"/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="58"/>
    <InitialUnknown valueReference="59"/>
    <InitialUnknown valueReference="60"/>
    <InitialUnknown valueReference="61"/>
    <InitialUnknown valueReference="62"/>
    <InitialUnknown valueReference="63"/>
    <InitialUnknown valueReference="64"/>
    <InitialUnknown valueReference="65"/>
  </ModelStructure>
</fmiModelDescription>
