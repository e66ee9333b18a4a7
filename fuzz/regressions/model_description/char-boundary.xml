<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Aircraft" guid="{49bc5f85-1e63-7c7c-673a-29427c9ad571}" description="F-4E longitudinal dynamics at Mach 1.1, sea level (rigid body, stability axes)" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="Aircraft" canNotUsMyrmeMoeanagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <CoSimulation modelIdentifier="Aircraft" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="radю">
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
    <Category name="logStatusDiscard" description="Calls that returned fmi2Discard (a status that is not available)"/>
    <Category name="logCalls" description="Every call with its arguments (debug logging)"/>
    <Category name="logAll" description="Every category above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.0005"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="eta" valueReference="0" description="elevator deflection" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="thrust" valueReference="1" description="thrust perturbation" causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="u" valueReference="2" description="forward speed perturbation" causality="output" variability="continuous" initial="calculated">
 <ScalarVariable name="A[1,3]" valueReference="8" description="state matrix entry (1, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="A[1,4]" valueReference="9" description="state matrix entry (1, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-9.81"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="A[2,1]" valueReference="10" description="state matrix entry (2, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.023"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="A[2,2]" valueReference="11" description="state matrix entry (2, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-2.1"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="A[2,3]" valueReference="12" description="state matrix entry (2, 3)" ca5sality="parameter" variability="fixed" initial="exact">
      <Real start="375.0"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="A[2,4]" valueReference="13" description="state matrix entry (2, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="A[3,1]" valueReference="14" description="state matrix entry (3, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.011"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="A[3,2]" valueReference="15" description="state matrix entry (3, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.16"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="A[3,3]" valueReference="16" description="state matrix entry (3, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-2.2"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="A[3,4]" valueReference="17" description="state matrix entry (3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="A[4,1]" valueReference="18" description="state matrix entry (4, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="A[4,2]" valueReference="19" description="state matrix entry (4, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="A[4,3]" valueReference="20" description="state matrix entry (4, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="A[4,4]" valueReference="21" description="state matrix entry (4, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="B[1,1]" valueReference="22" description="input matrix entry (1, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.41"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="B[1,2]" valueReference="23" description="input matrix entry (1, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="B[2,1]" valueReference="24" description="input matrix entry (2, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-77.0"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="B[2,2]" valueReference="25" description="input matrix entry (2, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.09"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="B[3,1]" valueReference="2;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;;6" description="input matrix entry (3, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-61.0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="B[3,2]" valueReference="27" description="input matrix entry (3, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.11"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="B[4,1]" valueReference="28" description="input matrix entry (4, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="B[4,2]" valueReference="29" description="input matrix entry (4, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="C[1,1]" valueReference="30" description="output matrix entry (1, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="C[1,2]" valueReference="31" description="output matrix entry (1, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="C[1,3]" valueReference="32" description="output matrix entry (1, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="C[1,4]" valueReference="33" description="output matrix entry (1, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="C[2,1]" valueReference="34" description="output matrix entry (2, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="C[2,2]" valueReference="35" description="output matrix entry (2, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="C[2,3]" valueReference="36" description="output matrix entry (2, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="C[2,4]" valueReference="37" description="output matrix entry (2, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="C[3,1]" valueReference="38" description="output matrix entry (3, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="C[3,2]" valueReference="39" description="output matrix entry (3, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="C[3,3]" valueReference="40" description="output matrix entry (3, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="C[3,4]" valueReference="41" description="output matrix entry (3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="C[4,1]" valueReference="42" description="output matrix entry (4, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="C[4,2]" valueReference="43" description="output matrix entry (4, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="C[4,3]" valueReference="44" description="output matrix entry (4, 3)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="C[4,4]" valueReference="45" description="output matrix entry (4, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="D[1,1]" valueReference="46" description="feedthrough matrix entry (1, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="D[1,2]" valueReference="47" description="feedthrough matrix entry (1, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="D[2,1]" valueReference="48" description="feedthrough matrix entry (2, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="D[2,2]" valueReference="49" description="feedthrough matrix entry (2, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="D[3,1]" valueReference="50" description="feedthrough matrix entry (3, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="D[3,2]" valueReference="51" description="feedthrough matrix entry (3, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="D[4,1]" valueReference="52" description="feedthrough matrix entry (4, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="D[4,2]" valueReference="53" description="feedthrough matrix entry (4, 2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="x0[1]" valueReference="54" description="initial value of state 0 (u)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="x0[2]" valueReference="55" description="initial value of state 2 (w)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="x0[3]" valueReference="56" description="initial value of state 3 (q)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="x0[4]" valueReference="57" description="initial value of state 4 (theta)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="x[1]" valueReference="58" description="state 1 (u)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="x[2]" valueReference="59" description="state 2 (w)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="x[3]" valueReference="60" description="state 3 (q)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="x[4]" valueReference="61" description="state 4 (theta)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="der(x[1])" valueReference="62" description="time derivative of state 1 (u)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="59"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="der(x[2])" valueReference="63" description="time derivative of state 2 (w)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="60"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="der(x[3])" valueReference="64" description="time derivative of state 3 (q)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="61"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="der(x[4])" valueReference="65" description="time derivative of state 4 (theta)" causality="local" variability="continuous" initial="calculated">
      <Real derivative="62"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="59"/>
      <Unknown index="4" dependencies="60"/>
      <Unknown index="5" dependencies="61"/>
      <Unknown index="6" dependencies="62"/>
    </Outputs>
    <Derivatives>
      <Unknown index="63" dependencies="1 2 59 60 62"/>
      <Unknown index="64" dependencies="1 2 59 60 61"/>
      <Unknown index="65" dependencies="1 2 59 60 61"/>
      <Unknown index="66" dependencies="61"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
