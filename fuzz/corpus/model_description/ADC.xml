<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ADC" guid="{d9057604-1f44-6adc-f8ee-0653282b8414}" description="Analogue-to-digital converters of the F-4E flight control computer" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ADC" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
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
  </UnitDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Calls that failed: the reason, naming the variable or state at fault"/>
    <Category name="logStatusWarning" description="Calls that succeeded with a warning"/>
    <Category name="logStatusFatal" description="Internal failures (a panic) that make the instance unusable"/>
    <Category name="logStatusDiscard" description="Calls that returned fmi2Discard (a status that is not available)"/>
    <Category name="logCalls" description="Every call with its arguments (debug logging)"/>
    <Category name="logAll" description="Every category above"/>
  </LogCategories>
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.0125"/>
  <VendorAnnotations>
    <Tool name="dfc">
      <dfc:Schedules xmlns:dfc="urn:dfc:annotations:1">
        <dfc:Sampling period="0.05" offset="0.0"/>
        <dfc:Sampling period="0.0125" offset="0.0"/>
      </dfc:Schedules>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="u" valueReference="0" description="forward speed" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="w" valueReference="1" description="normal speed" causality="input" variability="continuous">
      <Real unit="m/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="q" valueReference="2" description="pitch rate" causality="input" variability="continuous">
      <Real unit="rad/s" displayUnit="deg/s" start="0.0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="theta" valueReference="3" description="pitch attitude" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="u_out" valueReference="4" description="sampled, quantised and held u" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="w_out" valueReference="5" description="sampled, quantised and held w" causality="output" variability="discrete" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="q_out" valueReference="6" description="sampled, quantised and held q" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad/s" displayUnit="deg/s"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="theta_out" valueReference="7" description="sampled, quantised and held theta" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="u_code" valueReference="0" description="converter code of u (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="w_code" valueReference="1" description="converter code of w (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="q_code" valueReference="2" description="converter code of q (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="theta_code" valueReference="3" description="converter code of theta (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="saturations" valueReference="4" description="samples that fell outside a channel's range (saturated or wrapped)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="5" dependencies="1"/>
      <Unknown index="6" dependencies="2"/>
      <Unknown index="7" dependencies="3"/>
      <Unknown index="8" dependencies="4"/>
      <Unknown index="9" dependencies="1"/>
      <Unknown index="10" dependencies="2"/>
      <Unknown index="11" dependencies="3"/>
      <Unknown index="12" dependencies="4"/>
      <Unknown index="13" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
