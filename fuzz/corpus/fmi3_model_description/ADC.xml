<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="ADC" instantiationToken="{d9057604-1f44-6adc-f8ee-0653282b8414}" description="Analogue-to-digital converters of the F-4E flight control computer" generationTool="dfc packaging 0.1.0" variableNamingConvention="structured">
  <CoSimulation modelIdentifier="ADC" canGetAndSetFMUState="true" canSerializeFMUState="true" canHandleVariableCommunicationStepSize="true"/>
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
  <ModelVariables>
    <Float64 name="time" valueReference="1073741824" description="Simulation time" causality="independent" variability="continuous"/>
    <Float64 name="u" valueReference="0" description="forward speed" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="w" valueReference="1" description="normal speed" causality="input" variability="continuous" unit="m/s" start="0.0"/>
    <Float64 name="q" valueReference="2" description="pitch rate" causality="input" variability="continuous" unit="rad/s" displayUnit="deg/s" start="0.0"/>
    <Float64 name="theta" valueReference="3" description="pitch attitude" causality="input" variability="continuous" unit="rad" displayUnit="deg" start="0.0"/>
    <Float64 name="u_out" valueReference="4" description="sampled, quantised and held u" causality="output" variability="discrete" initial="calculated" unit="m/s"/>
    <Float64 name="w_out" valueReference="5" description="sampled, quantised and held w" causality="output" variability="discrete" initial="calculated" unit="m/s"/>
    <Float64 name="q_out" valueReference="6" description="sampled, quantised and held q" causality="output" variability="discrete" initial="calculated" unit="rad/s" displayUnit="deg/s"/>
    <Float64 name="theta_out" valueReference="7" description="sampled, quantised and held theta" causality="output" variability="discrete" initial="calculated" unit="rad" displayUnit="deg"/>
    <Int32 name="u_code" valueReference="268435456" description="converter code of u (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated" min="0"/>
    <Int32 name="w_code" valueReference="268435457" description="converter code of w (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated" min="0"/>
    <Int32 name="q_code" valueReference="268435458" description="converter code of q (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated" min="0"/>
    <Int32 name="theta_code" valueReference="268435459" description="converter code of theta (0 for an ideal channel)" causality="output" variability="discrete" initial="calculated" min="0"/>
    <Int32 name="saturations" valueReference="268435460" description="samples that fell outside a channel's range (saturated or wrapped)" causality="output" variability="discrete" initial="calculated" min="0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="4" dependencies="0"/>
    <Output valueReference="5" dependencies="1"/>
    <Output valueReference="6" dependencies="2"/>
    <Output valueReference="7" dependencies="3"/>
    <Output valueReference="268435456" dependencies="0"/>
    <Output valueReference="268435457" dependencies="1"/>
    <Output valueReference="268435458" dependencies="2"/>
    <Output valueReference="268435459" dependencies="3"/>
    <Output valueReference="268435460" dependencies=""/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="268435456"/>
    <InitialUnknown valueReference="268435457"/>
    <InitialUnknown valueReference="268435458"/>
    <InitialUnknown valueReference="268435459"/>
    <InitialUnknown valueReference="268435460"/>
  </ModelStructure>
  <Annotations>
    <Annotation type="dfc">
      <dfc:Schedules xmlns:dfc="urn:dfc:annotations:1">
        <dfc:Sampling period="0.05" offset="0.0"/>
        <dfc:Sampling period="0.0125" offset="0.0"/>
      </dfc:Schedules>
    </Annotation>
  </Annotations>
</fmiModelDescription>
