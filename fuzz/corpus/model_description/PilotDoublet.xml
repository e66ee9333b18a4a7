<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PilotDoublet" guid="{945bbea0-d6b2-65c3-115e-8717410ac4ec}" description="The F-4E case study's pilot: a 0.1 rad elevator doublet (1 s each way), no thrust command" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="PilotDoublet" canHandleVariableCommunicationStepSize="true" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <UnitDefinitions>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="eta_cmd" valueReference="0" description="pilot elevator command" causality="output" variability="discrete" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="thrust_cmd" valueReference="1" description="thrust command" causality="output" variability="discrete" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="eta_cmd.amplitude" valueReference="2" description="amplitude of eta_cmd (doublet signal)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.1"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="eta_cmd.width" valueReference="3" description="width of eta_cmd (doublet signal)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="1.0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="eta_cmd.start" valueReference="4" description="start of eta_cmd (doublet signal)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" start="0.0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="eta_cmd.offset" valueReference="5" description="offset of eta_cmd (doublet signal)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" start="0.0"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="thrust_cmd.value" valueReference="6" description="value of thrust_cmd (constant signal)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N" start="0.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="1" dependencies=""/>
      <Unknown index="2" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="1"/>
      <Unknown index="2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
