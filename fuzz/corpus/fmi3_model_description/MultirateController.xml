<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="MultirateController" instantiationToken="{8b3443c5-39f5-a9cb-4d29-862fd4767269}" description="F-4E dual-rate flight control law (stability augmentation at 80 Hz, decoupling at 20 Hz)" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="MultirateController" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true"/>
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
  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="0.0125"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1073741824" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" description="measured forward speed" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="w" valueReference="1" description="measured normal speed" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="q" valueReference="2" description="measured pitch rate" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0.0"/>
    <Float64 name="theta" valueReference="3" description="measured pitch attitude" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="eta_cmd" valueReference="4" description="pilot elevator command" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="thrust_cmd" valueReference="5" description="thrust command" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="eta" valueReference="6" description="elevator demand" causality="output" variability="discrete" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="thrust" valueReference="7" description="thrust demand" causality="output" variability="discrete" initial="calculated" unit="N"/>
    <Float64 name="stability_augmentation.H" valueReference="8" description="stability_augmentation state feedback gain" causality="parameter" variability="fixed" initial="exact" start="0.0 0.0 -0.12 0.0 0.0 0.0 0.0 0.0">
      <Dimension start="2"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="stability_augmentation.G" valueReference="16" description="stability_augmentation command mixing" causality="parameter" variability="fixed" initial="exact" start="0.0 0.0 0.0 0.0">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
    <Float64 name="decoupling.H" valueReference="20" description="decoupling state feedback gain" causality="parameter" variability="fixed" initial="exact" start="0.0 0.0 -0.034 -1.27 0.23 0.0 0.0 0.0">
      <Dimension start="2"/>
      <Dimension start="4"/>
    </Float64>
    <Float64 name="decoupling.G" valueReference="28" description="decoupling command mixing" causality="parameter" variability="fixed" initial="exact" start="1.0 0.0 0.0 1.0">
      <Dimension start="2"/>
      <Dimension start="2"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="6" dependencies="2 3 4"/>
    <Output valueReference="7" dependencies="0 5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
  </ModelStructure>
  <Annotations>
    <Annotation type="dfc">
      <dfc:Schedules xmlns:dfc="urn:dfc:annotations:1">
        <dfc:Sampling period="0.012499999999999999" offset="0.0"/>
      </dfc:Schedules>
    </Annotation>
  </Annotations>
</fmiModelDescription>
