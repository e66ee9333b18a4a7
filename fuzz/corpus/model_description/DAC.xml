<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="DAC" guid="{bcb7c010-cb12-ce14-6a02-5abb4d8bd2bd}" description="Digital-to-analogue converters of the F-4E flight control computer" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="DAC" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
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
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.0125"/>
  <VendorAnnotations>
    <Tool name="dfc">
      <dfc:Schedules xmlns:dfc="urn:dfc:annotations:1">
        <dfc:Sampling period="0.0125" offset="0.0"/>
        <dfc:Sampling period="0.05" offset="0.0"/>
      </dfc:Schedules>
    </Tool>
  </VendorAnnotations>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="eta" valueReference="0" description="elevator command" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" start="0.0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="thrust" valueReference="1" description="thrust command" causality="input" variability="continuous">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="eta_out" valueReference="2" description="sampled, quantised and held eta" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="thrust_out" valueReference="3" description="sampled, quantised and held thrust" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="eta_code" valueReference="0" description="converter code of eta (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="thrust_code" valueReference="1" description="converter code of thrust (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="saturations" valueReference="2" description="samples that fell outside a channel's range (saturated or wrapped)" causality="output" variability="discrete" initial="calculated">
      <Integer min="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1"/>
      <Unknown index="4" dependencies="2"/>
      <Unknown index="5" dependencies="1"/>
      <Unknown index="6" dependencies="2"/>
      <Unknown index="7" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
