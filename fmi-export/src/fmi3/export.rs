//! The FMI 3.0 export macro: one call emits all 75 functions of
//! `fmi3Functions.h` for a [`Model`] type.
//!
//! Every binary has every function, whatever interfaces its description
//! declares: importers load them all (fmpy's FMI 3.0 classes resolve each
//! name when they load the library, and fail on the first missing one).
//! A function of an interface the FMU does not declare refuses by name:
//! fmi3InstantiateModelExchange fails for a Co-Simulation-only model, so
//! no instance ever reaches the Model Exchange functions, and those refuse
//! a Co-Simulation instance.
//!
//! Each exported function is a single call into [`crate::fmi3`]; the
//! macro holds no logic. A constant at the end assigns every export to its
//! function type from `fmi3::functions`, so a signature that drifts from
//! the standard's does not compile.
//!
//! [`Model`]: crate::Model

/// Exports the FMI 3.0 Co-Simulation API for a model type:
/// `fmi_export::export_fmi3!(my_crate::MyModel);`, and Model Exchange
/// beside it with `fmi_export::export_fmi3!(my_crate::MyModel,
/// model_exchange);`. [`crate::export_fmu!`] exports FMI 2.0 and FMI 3.0.
#[macro_export]
macro_rules! export_fmi3 {
    // Model Exchange is in every binary (see the module's note); the arm
    // stays so that an FMU crate says what it declares.
    ($model:ty, model_exchange) => {
        $crate::export_fmi3!($model);
    };
    ($model:ty) => {
        mod __fmi3_exports {
            #![allow(non_snake_case, unused_variables, clippy::missing_safety_doc)]
            use super::*;
            use $crate::fmi3 as s;
            use $crate::fmi3::types::*;
            type M = $model;

            // SAFETY (all functions below): the FMI 3.0 standard is the
            // contract; each pointer argument is null or valid as it
            // requires, and `crate::fmi3` checks nulls before any use.
            // --- exports begin ---
            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> fmi3String {
                s::VERSION.as_ptr()
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(instance: fmi3Instance, loggingOn: fmi3Boolean, nCategories: usize, categories: *const fmi3String) -> fmi3Status {
                unsafe { s::set_debug_logging::<M>(instance, loggingOn, nCategories, categories) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback) -> fmi3Instance {
                unsafe { s::instantiate::<M>(s::Interface::ModelExchange, instanceName, instantiationToken, resourcePath, loggingOn, None, instanceEnvironment, logMessage, None) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, eventModeUsed: fmi3Boolean, earlyReturnAllowed: fmi3Boolean, requiredIntermediateVariables: *const fmi3ValueReference, nRequiredIntermediateVariables: usize, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, intermediateUpdate: fmi3IntermediateUpdateCallback) -> fmi3Instance {
                unsafe { s::instantiate::<M>(s::Interface::CoSimulation, instanceName, instantiationToken, resourcePath, loggingOn, Some(s::CoSimulationArgs { event_mode_used: eventModeUsed, early_return_allowed: earlyReturnAllowed }), instanceEnvironment, logMessage, None) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(instanceName: fmi3String, instantiationToken: fmi3String, resourcePath: fmi3String, visible: fmi3Boolean, loggingOn: fmi3Boolean, instanceEnvironment: fmi3InstanceEnvironment, logMessage: fmi3LogMessageCallback, clockUpdate: fmi3ClockUpdateCallback, lockPreemption: fmi3LockPreemptionCallback, unlockPreemption: fmi3UnlockPreemptionCallback) -> fmi3Instance {
                unsafe { s::instantiate::<M>(s::Interface::ScheduledExecution, instanceName, instantiationToken, resourcePath, loggingOn, None, instanceEnvironment, logMessage, Some(s::ScheduledArgs { lock: lockPreemption, unlock: unlockPreemption })) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
                unsafe { s::free_instance::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(instance: fmi3Instance, toleranceDefined: fmi3Boolean, tolerance: fmi3Float64, startTime: fmi3Float64, stopTimeDefined: fmi3Boolean, stopTime: fmi3Float64) -> fmi3Status {
                unsafe { s::enter_initialization_mode::<M>(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::exit_initialization_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::enter_event_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::terminate::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::reset::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::evaluate_discrete_states::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float32, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3Float32>(instance, "fmi3GetFloat32", "Float32", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float32, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3Float32>(instance, "fmi3SetFloat32", "Float32", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Float64, nValues: usize) -> fmi3Status {
                unsafe { s::get_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Float64, nValues: usize) -> fmi3Status {
                unsafe { s::set_float64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int8, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3Int8>(instance, "fmi3GetInt8", "Int8", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int8, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3Int8>(instance, "fmi3SetInt8", "Int8", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt8, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3UInt8>(instance, "fmi3GetUInt8", "UInt8", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt8, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3UInt8>(instance, "fmi3SetUInt8", "UInt8", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int16, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3Int16>(instance, "fmi3GetInt16", "Int16", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int16, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3Int16>(instance, "fmi3SetInt16", "Int16", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt16, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3UInt16>(instance, "fmi3GetUInt16", "UInt16", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt16, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3UInt16>(instance, "fmi3SetUInt16", "UInt16", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int32, nValues: usize) -> fmi3Status {
                unsafe { s::get_int32::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int32, nValues: usize) -> fmi3Status {
                unsafe { s::set_int32::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt32, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3UInt32>(instance, "fmi3GetUInt32", "UInt32", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt32, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3UInt32>(instance, "fmi3SetUInt32", "UInt32", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Int64, nValues: usize) -> fmi3Status {
                unsafe { s::get_int64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Int64, nValues: usize) -> fmi3Status {
                unsafe { s::set_int64::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3UInt64, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3UInt64>(instance, "fmi3GetUInt64", "UInt64", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3UInt64, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3UInt64>(instance, "fmi3SetUInt64", "UInt64", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Boolean, nValues: usize) -> fmi3Status {
                unsafe { s::get_boolean::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Boolean, nValues: usize) -> fmi3Status {
                unsafe { s::set_boolean::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3String, nValues: usize) -> fmi3Status {
                unsafe { s::get_string::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3String, nValues: usize) -> fmi3Status {
                unsafe { s::set_string::<M>(instance, valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize) -> fmi3Status {
                unsafe { s::get_none::<M, fmi3Binary>(instance, "fmi3GetBinary", "Binary", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, valueSizes: *const usize, values: *const fmi3Binary, nValues: usize) -> fmi3Status {
                unsafe { s::set_none::<M, fmi3Binary>(instance, "fmi3SetBinary", "Binary", valueReferences, nValueReferences, values, nValues) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock) -> fmi3Status {
                unsafe { s::get_clock::<M>(instance, valueReferences, nValueReferences, values) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock) -> fmi3Status {
                unsafe { s::set_clock::<M>(instance, valueReferences, nValueReferences, values) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(instance: fmi3Instance, valueReference: fmi3ValueReference, nDependencies: *mut usize) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetNumberOfVariableDependencies", "the FMU does not provide per-element dependencies (providesPerElementDependencies is false); its ModelStructure lists them") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(instance: fmi3Instance, dependent: fmi3ValueReference, elementIndicesOfDependent: *mut usize, independents: *mut fmi3ValueReference, elementIndicesOfIndependents: *mut usize, dependencyKinds: *mut fmi3DependencyKind, nDependencies: usize) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetVariableDependencies", "the FMU does not provide per-element dependencies (providesPerElementDependencies is false); its ModelStructure lists them") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
                unsafe { s::get_fmu_state::<M>(instance, FMUState) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(instance: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
                unsafe { s::set_fmu_state::<M>(instance, FMUState) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(instance: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
                unsafe { s::free_fmu_state::<M>(instance, FMUState) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(instance: fmi3Instance, FMUState: fmi3FMUState, size: *mut usize) -> fmi3Status {
                unsafe { s::serialized_fmu_state_size::<M>(instance, FMUState, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(instance: fmi3Instance, FMUState: fmi3FMUState, serializedState: *mut fmi3Byte, size: usize) -> fmi3Status {
                unsafe { s::serialize_fmu_state::<M>(instance, FMUState, serializedState, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(instance: fmi3Instance, serializedState: *const fmi3Byte, size: usize, FMUState: *mut fmi3FMUState) -> fmi3Status {
                unsafe { s::deserialize_fmu_state::<M>(instance, serializedState, size, FMUState) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetDirectionalDerivative", "the FMU provides no directional derivatives (providesDirectionalDerivatives is false)") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, nUnknowns: usize, knowns: *const fmi3ValueReference, nKnowns: usize, seed: *const fmi3Float64, nSeed: usize, sensitivity: *mut fmi3Float64, nSensitivity: usize) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetAdjointDerivative", "the FMU provides no adjoint derivatives (providesAdjointDerivatives is false)") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3EnterConfigurationMode", "the FMU has no structural parameters") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3ExitConfigurationMode", "the FMU has no structural parameters") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetIntervalDecimal", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetIntervalFraction", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetShiftDecimal", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetShiftFraction", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3SetIntervalDecimal", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3SetIntervalFraction", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3SetShiftDecimal", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3SetShiftFraction", s::CONSTANT_CLOCKS) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(instance: fmi3Instance, discreteStatesNeedUpdate: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, nominalsOfContinuousStatesChanged: *mut fmi3Boolean, valuesOfContinuousStatesChanged: *mut fmi3Boolean, nextEventTimeDefined: *mut fmi3Boolean, nextEventTime: *mut fmi3Float64) -> fmi3Status {
                unsafe { s::update_discrete_states::<M>(instance, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::enter_step_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(instance: fmi3Instance, valueReferences: *const fmi3ValueReference, nValueReferences: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, nValues: usize) -> fmi3Status {
                unsafe { s::unsupported::<M>(instance, "fmi3GetOutputDerivatives", "the FMU provides no output derivatives (maxOutputDerivativeOrder is 0)") }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(instance: fmi3Instance, currentCommunicationPoint: fmi3Float64, communicationStepSize: fmi3Float64, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, eventHandlingNeeded: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean, earlyReturn: *mut fmi3Boolean, lastSuccessfulTime: *mut fmi3Float64) -> fmi3Status {
                unsafe { s::do_step::<M>(instance, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) }
            }
            // Model Exchange and Scheduled Execution.
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
                unsafe { s::enter_continuous_time_mode::<M>(instance) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(instance: fmi3Instance, noSetFMUStatePriorToCurrentPoint: fmi3Boolean, enterEventMode: *mut fmi3Boolean, terminateSimulation: *mut fmi3Boolean) -> fmi3Status {
                unsafe { s::completed_integrator_step::<M>(instance, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
                unsafe { s::set_time::<M>(instance, time) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(instance: fmi3Instance, continuousStates: *const fmi3Float64, nContinuousStates: usize) -> fmi3Status {
                unsafe { s::set_continuous_states::<M>(instance, continuousStates, nContinuousStates) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(instance: fmi3Instance, values: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { s::get_continuous_state_derivatives::<M>(instance, values, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(instance: fmi3Instance, values: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { s::get_event_indicators::<M>(instance, values, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(instance: fmi3Instance, values: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { s::get_continuous_states::<M>(instance, values, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(instance: fmi3Instance, values: *mut fmi3Float64, n: usize) -> fmi3Status {
                unsafe { s::get_nominals_of_continuous_states::<M>(instance, values, n) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(instance: fmi3Instance, nEventIndicators: *mut usize) -> fmi3Status {
                unsafe { s::get_number::<M>(instance, "fmi3GetNumberOfEventIndicators", nEventIndicators, |_| 0) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(instance: fmi3Instance, nContinuousStates: *mut usize) -> fmi3Status {
                unsafe { s::get_number::<M>(instance, "fmi3GetNumberOfContinuousStates", nContinuousStates, <M as $crate::Model>::continuous_states) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(instance: fmi3Instance, clockReference: fmi3ValueReference, activationTime: fmi3Float64) -> fmi3Status {
                unsafe { s::activate_model_partition::<M>(instance, clockReference, activationTime) }
            }
            // --- exports end ---
            const _: () = {
                use $crate::fmi3::functions::*;
                let _: fmi3GetVersionTYPE = fmi3GetVersion;
                let _: fmi3SetDebugLoggingTYPE = fmi3SetDebugLogging;
                let _: fmi3InstantiateModelExchangeTYPE = fmi3InstantiateModelExchange;
                let _: fmi3InstantiateCoSimulationTYPE = fmi3InstantiateCoSimulation;
                let _: fmi3InstantiateScheduledExecutionTYPE = fmi3InstantiateScheduledExecution;
                let _: fmi3FreeInstanceTYPE = fmi3FreeInstance;
                let _: fmi3EnterInitializationModeTYPE = fmi3EnterInitializationMode;
                let _: fmi3ExitInitializationModeTYPE = fmi3ExitInitializationMode;
                let _: fmi3EnterEventModeTYPE = fmi3EnterEventMode;
                let _: fmi3TerminateTYPE = fmi3Terminate;
                let _: fmi3ResetTYPE = fmi3Reset;
                let _: fmi3EvaluateDiscreteStatesTYPE = fmi3EvaluateDiscreteStates;
                let _: fmi3GetFloat32TYPE = fmi3GetFloat32;
                let _: fmi3SetFloat32TYPE = fmi3SetFloat32;
                let _: fmi3GetFloat64TYPE = fmi3GetFloat64;
                let _: fmi3SetFloat64TYPE = fmi3SetFloat64;
                let _: fmi3GetInt8TYPE = fmi3GetInt8;
                let _: fmi3SetInt8TYPE = fmi3SetInt8;
                let _: fmi3GetUInt8TYPE = fmi3GetUInt8;
                let _: fmi3SetUInt8TYPE = fmi3SetUInt8;
                let _: fmi3GetInt16TYPE = fmi3GetInt16;
                let _: fmi3SetInt16TYPE = fmi3SetInt16;
                let _: fmi3GetUInt16TYPE = fmi3GetUInt16;
                let _: fmi3SetUInt16TYPE = fmi3SetUInt16;
                let _: fmi3GetInt32TYPE = fmi3GetInt32;
                let _: fmi3SetInt32TYPE = fmi3SetInt32;
                let _: fmi3GetUInt32TYPE = fmi3GetUInt32;
                let _: fmi3SetUInt32TYPE = fmi3SetUInt32;
                let _: fmi3GetInt64TYPE = fmi3GetInt64;
                let _: fmi3SetInt64TYPE = fmi3SetInt64;
                let _: fmi3GetUInt64TYPE = fmi3GetUInt64;
                let _: fmi3SetUInt64TYPE = fmi3SetUInt64;
                let _: fmi3GetBooleanTYPE = fmi3GetBoolean;
                let _: fmi3SetBooleanTYPE = fmi3SetBoolean;
                let _: fmi3GetStringTYPE = fmi3GetString;
                let _: fmi3SetStringTYPE = fmi3SetString;
                let _: fmi3GetBinaryTYPE = fmi3GetBinary;
                let _: fmi3SetBinaryTYPE = fmi3SetBinary;
                let _: fmi3GetClockTYPE = fmi3GetClock;
                let _: fmi3SetClockTYPE = fmi3SetClock;
                let _: fmi3GetNumberOfVariableDependenciesTYPE = fmi3GetNumberOfVariableDependencies;
                let _: fmi3GetVariableDependenciesTYPE = fmi3GetVariableDependencies;
                let _: fmi3GetFMUStateTYPE = fmi3GetFMUState;
                let _: fmi3SetFMUStateTYPE = fmi3SetFMUState;
                let _: fmi3FreeFMUStateTYPE = fmi3FreeFMUState;
                let _: fmi3SerializedFMUStateSizeTYPE = fmi3SerializedFMUStateSize;
                let _: fmi3SerializeFMUStateTYPE = fmi3SerializeFMUState;
                let _: fmi3DeserializeFMUStateTYPE = fmi3DeserializeFMUState;
                let _: fmi3GetDirectionalDerivativeTYPE = fmi3GetDirectionalDerivative;
                let _: fmi3GetAdjointDerivativeTYPE = fmi3GetAdjointDerivative;
                let _: fmi3EnterConfigurationModeTYPE = fmi3EnterConfigurationMode;
                let _: fmi3ExitConfigurationModeTYPE = fmi3ExitConfigurationMode;
                let _: fmi3GetIntervalDecimalTYPE = fmi3GetIntervalDecimal;
                let _: fmi3GetIntervalFractionTYPE = fmi3GetIntervalFraction;
                let _: fmi3GetShiftDecimalTYPE = fmi3GetShiftDecimal;
                let _: fmi3GetShiftFractionTYPE = fmi3GetShiftFraction;
                let _: fmi3SetIntervalDecimalTYPE = fmi3SetIntervalDecimal;
                let _: fmi3SetIntervalFractionTYPE = fmi3SetIntervalFraction;
                let _: fmi3SetShiftDecimalTYPE = fmi3SetShiftDecimal;
                let _: fmi3SetShiftFractionTYPE = fmi3SetShiftFraction;
                let _: fmi3UpdateDiscreteStatesTYPE = fmi3UpdateDiscreteStates;
                let _: fmi3EnterStepModeTYPE = fmi3EnterStepMode;
                let _: fmi3GetOutputDerivativesTYPE = fmi3GetOutputDerivatives;
                let _: fmi3DoStepTYPE = fmi3DoStep;
                let _: fmi3EnterContinuousTimeModeTYPE = fmi3EnterContinuousTimeMode;
                let _: fmi3CompletedIntegratorStepTYPE = fmi3CompletedIntegratorStep;
                let _: fmi3SetTimeTYPE = fmi3SetTime;
                let _: fmi3SetContinuousStatesTYPE = fmi3SetContinuousStates;
                let _: fmi3GetContinuousStateDerivativesTYPE = fmi3GetContinuousStateDerivatives;
                let _: fmi3GetEventIndicatorsTYPE = fmi3GetEventIndicators;
                let _: fmi3GetContinuousStatesTYPE = fmi3GetContinuousStates;
                let _: fmi3GetNominalsOfContinuousStatesTYPE = fmi3GetNominalsOfContinuousStates;
                let _: fmi3GetNumberOfEventIndicatorsTYPE = fmi3GetNumberOfEventIndicators;
                let _: fmi3GetNumberOfContinuousStatesTYPE = fmi3GetNumberOfContinuousStates;
                    let _: fmi3ActivateModelPartitionTYPE = fmi3ActivateModelPartition;
            };
        }
    };
}
