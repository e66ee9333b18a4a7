<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="DAC" instantiationToken="{bcb7c010-cb12-ce14-6a02-5abb4d8bd2bd}" description="Digital-to-analogue converters of the F-4E flight control computer" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="DAC" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true"/>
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
  <ModelVariables>
    <Float64 name="time" valueReference="1073741824" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="eta" valueReference="0" description="elevator command" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="thrust" valueReference="1" description="thrust command" causality="input" variability="continuous" unit="N" start="0.0"/>
    <Float64 name="eta_out" valueReference="2" description="sampled, quantised and held eta" causality="output" variability="discrete" initial="calculated" unit="rad" displayUnit="deg"/>
    <Float64 name="thrust_out" valueReference="3" description="sampled, quantised and held thrust" causality="output" variability="discrete" initial="calculated" unit="N"/>
    <Int32 name="eta_code" valueReference="268435456" description="converter code of eta (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated" min="0"/>
    <Int32 name="thrust_code" valueReference="268435457" description="converter code of thrust (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated" min="0"/>
    <Int32 name="saturations" valueReference="268435458" description="samples that fell outside a channel's range (saturated or wrapped)" causality="output" variability="discrete" initial="calculated" min="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies="0"/>
    <Output valueReference="3" dependencies="1"/>
    <Output valueReference="268435456" dependencies="0"/>
    <Output valueReference="268435457" dependencies="1"/>
    <Output valueReference="268435458" dependencies=""/>
    <InitialUnknown valueReference="2"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="268435456"/>
    <InitialUnknown valueReference="268435457"/>
    <InitialUnknown valueReference="268435458"/>
  </ModelStructure>
  <Annotations>
    <Annotation type="dfc">
      <dfc:Schedules xmlns:dfc="urn:dfc:annotations:1">
        <dfc:Sampling period="0.0125" offset="0.0"/>
        <dfc:Sampling period="0.05" offset="0.0"/>
      </dfc:Schedules>
    </Annotation>
  </Annotations>
</fmiModelDescription>
