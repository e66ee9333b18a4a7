//! The function types of FMI 3.0 (fmi3FunctionTypes.h) as Rust
//! function-pointer types under the official names, parameters in the
//! header's order (named in each type's documentation), and the function
//! names by interface type. `tests/tests/fmi3_abi.rs` checks the names
//! against the header, and calls one function of each signature shape,
//! loaded at these types, in a C library compiled against the official
//! header, checking that every argument and result crosses intact.

#![allow(non_camel_case_types)]

use crate::types::*;

/// The functions every FMU exports, whatever its interface types.
pub const COMMON_SYMBOLS: [&str; 61] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
];

/// The functions of Model Exchange.
pub const ME_SYMBOLS: [&str; 10] = [
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
];

/// The functions of Co-Simulation.
pub const CS_SYMBOLS: [&str; 3] = [
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
];

/// The functions of Scheduled Execution.
pub const SE_SYMBOLS: [&str; 1] = ["fmi3ActivateModelPartition"];

/// `fmi3GetVersion()`.
pub type fmi3GetVersionTYPE = unsafe extern "C" fn() -> fmi3String;
/// `fmi3SetDebugLogging(instance, loggingOn, nCategories, categories)`.
pub type fmi3SetDebugLoggingTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
/// `fmi3InstantiateModelExchange(instanceName, instantiationToken, resourcePath, visible, loggingOn, instanceEnvironment, logMessage)`.
pub type fmi3InstantiateModelExchangeTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
) -> fmi3Instance;
/// `fmi3InstantiateCoSimulation(instanceName, instantiationToken, resourcePath, visible, loggingOn, eventModeUsed, earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables, instanceEnvironment, logMessage, intermediateUpdate)`.
pub type fmi3InstantiateCoSimulationTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const fmi3ValueReference,
    usize,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3IntermediateUpdateCallback,
) -> fmi3Instance;
/// `fmi3InstantiateScheduledExecution(instanceName, instantiationToken, resourcePath, visible, loggingOn, instanceEnvironment, logMessage, clockUpdate, lockPreemption, unlockPreemption)`.
pub type fmi3InstantiateScheduledExecutionTYPE = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    fmi3LogMessageCallback,
    fmi3ClockUpdateCallback,
    fmi3LockPreemptionCallback,
    fmi3UnlockPreemptionCallback,
) -> fmi3Instance;
/// `fmi3FreeInstance(instance)`.
pub type fmi3FreeInstanceTYPE = unsafe extern "C" fn(fmi3Instance);
/// `fmi3EnterInitializationMode(instance, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime)`.
pub type fmi3EnterInitializationModeTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Boolean,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    fmi3Float64,
) -> fmi3Status;
/// `fmi3ExitInitializationMode(instance)`.
pub type fmi3ExitInitializationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3EnterEventMode(instance)`.
pub type fmi3EnterEventModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3Terminate(instance)`.
pub type fmi3TerminateTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3Reset(instance)`.
pub type fmi3ResetTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3GetFloat32(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetFloat32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float32,
    usize,
) -> fmi3Status;
/// `fmi3GetFloat64(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetFloat64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3GetInt8(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int8,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt8(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetUInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt8,
    usize,
) -> fmi3Status;
/// `fmi3GetInt16(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int16,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt16(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetUInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt16,
    usize,
) -> fmi3Status;
/// `fmi3GetInt32(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int32,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt32(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetUInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt32,
    usize,
) -> fmi3Status;
/// `fmi3GetInt64(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Int64,
    usize,
) -> fmi3Status;
/// `fmi3GetUInt64(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetUInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    usize,
) -> fmi3Status;
/// `fmi3GetBoolean(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetBooleanTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Boolean,
    usize,
) -> fmi3Status;
/// `fmi3GetString(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3GetStringTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3String,
    usize,
) -> fmi3Status;
/// `fmi3GetBinary(instance, valueReferences, nValueReferences, valueSizes, values, nValues)`.
pub type fmi3GetBinaryTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut usize,
    *mut fmi3Binary,
    usize,
) -> fmi3Status;
/// `fmi3GetClock(instance, valueReferences, nValueReferences, values)`.
pub type fmi3GetClockTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Clock,
) -> fmi3Status;
/// `fmi3SetFloat32(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetFloat32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float32,
    usize,
) -> fmi3Status;
/// `fmi3SetFloat64(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetFloat64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3SetInt8(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int8,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt8(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetUInt8TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt8,
    usize,
) -> fmi3Status;
/// `fmi3SetInt16(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int16,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt16(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetUInt16TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt16,
    usize,
) -> fmi3Status;
/// `fmi3SetInt32(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int32,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt32(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetUInt32TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt32,
    usize,
) -> fmi3Status;
/// `fmi3SetInt64(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int64,
    usize,
) -> fmi3Status;
/// `fmi3SetUInt64(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetUInt64TYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    usize,
) -> fmi3Status;
/// `fmi3SetBoolean(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetBooleanTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Boolean,
    usize,
) -> fmi3Status;
/// `fmi3SetString(instance, valueReferences, nValueReferences, values, nValues)`.
pub type fmi3SetStringTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3String,
    usize,
) -> fmi3Status;
/// `fmi3SetBinary(instance, valueReferences, nValueReferences, valueSizes, values, nValues)`.
pub type fmi3SetBinaryTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const usize,
    *const fmi3Binary,
    usize,
) -> fmi3Status;
/// `fmi3SetClock(instance, valueReferences, nValueReferences, values)`.
pub type fmi3SetClockTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Clock,
) -> fmi3Status;
/// `fmi3GetNumberOfVariableDependencies(instance, valueReference, nDependencies)`.
pub type fmi3GetNumberOfVariableDependenciesTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status;
/// `fmi3GetVariableDependencies(instance, dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents, dependencyKinds, nDependencies)`.
pub type fmi3GetVariableDependenciesTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3ValueReference,
    *mut usize,
    *mut fmi3ValueReference,
    *mut usize,
    *mut fmi3DependencyKind,
    usize,
) -> fmi3Status;
/// `fmi3GetFMUState(instance, FMUState)`.
pub type fmi3GetFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
/// `fmi3SetFMUState(instance, FMUState)`.
pub type fmi3SetFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status;
/// `fmi3FreeFMUState(instance, FMUState)`.
pub type fmi3FreeFMUStateTYPE = unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status;
/// `fmi3SerializedFMUStateSize(instance, FMUState, size)`.
pub type fmi3SerializedFMUStateSizeTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status;
/// `fmi3SerializeFMUState(instance, FMUState, serializedState, size)`.
pub type fmi3SerializeFMUStateTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status;
/// `fmi3DeserializeFMUState(instance, serializedState, size, FMUState)`.
pub type fmi3DeserializeFMUStateTYPE =
    unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status;
/// `fmi3GetDirectionalDerivative(instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity)`.
pub type fmi3GetDirectionalDerivativeTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3GetAdjointDerivative(instance, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity)`.
pub type fmi3GetAdjointDerivativeTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
    usize,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3EnterConfigurationMode(instance)`.
pub type fmi3EnterConfigurationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3ExitConfigurationMode(instance)`.
pub type fmi3ExitConfigurationModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3GetIntervalDecimal(instance, valueReferences, nValueReferences, intervals, qualifiers)`.
pub type fmi3GetIntervalDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
    *mut fmi3IntervalQualifier,
) -> fmi3Status;
/// `fmi3GetIntervalFraction(instance, valueReferences, nValueReferences, counters, resolutions, qualifiers)`.
pub type fmi3GetIntervalFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    *mut fmi3UInt64,
    *mut fmi3IntervalQualifier,
) -> fmi3Status;
/// `fmi3GetShiftDecimal(instance, valueReferences, nValueReferences, shifts)`.
pub type fmi3GetShiftDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3Float64,
) -> fmi3Status;
/// `fmi3GetShiftFraction(instance, valueReferences, nValueReferences, counters, resolutions)`.
pub type fmi3GetShiftFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut fmi3UInt64,
    *mut fmi3UInt64,
) -> fmi3Status;
/// `fmi3SetIntervalDecimal(instance, valueReferences, nValueReferences, intervals)`.
pub type fmi3SetIntervalDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
) -> fmi3Status;
/// `fmi3SetIntervalFraction(instance, valueReferences, nValueReferences, counters, resolutions)`.
pub type fmi3SetIntervalFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    *const fmi3UInt64,
) -> fmi3Status;
/// `fmi3SetShiftDecimal(instance, valueReferences, nValueReferences, shifts)`.
pub type fmi3SetShiftDecimalTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Float64,
) -> fmi3Status;
/// `fmi3SetShiftFraction(instance, valueReferences, nValueReferences, counters, resolutions)`.
pub type fmi3SetShiftFractionTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3UInt64,
    *const fmi3UInt64,
) -> fmi3Status;
/// `fmi3EvaluateDiscreteStates(instance)`.
pub type fmi3EvaluateDiscreteStatesTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3UpdateDiscreteStates(instance, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime)`.
pub type fmi3UpdateDiscreteStatesTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;
/// `fmi3EnterContinuousTimeMode(instance)`.
pub type fmi3EnterContinuousTimeModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3CompletedIntegratorStep(instance, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation)`.
pub type fmi3CompletedIntegratorStepTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
) -> fmi3Status;
/// `fmi3SetTime(instance, time)`.
pub type fmi3SetTimeTYPE = unsafe extern "C" fn(fmi3Instance, fmi3Float64) -> fmi3Status;
/// `fmi3SetContinuousStates(instance, continuousStates, nContinuousStates)`.
pub type fmi3SetContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *const fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetContinuousStateDerivatives(instance, derivatives, nContinuousStates)`.
pub type fmi3GetContinuousStateDerivativesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetEventIndicators(instance, eventIndicators, nEventIndicators)`.
pub type fmi3GetEventIndicatorsTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetContinuousStates(instance, continuousStates, nContinuousStates)`.
pub type fmi3GetContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetNominalsOfContinuousStates(instance, nominals, nContinuousStates)`.
pub type fmi3GetNominalsOfContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut fmi3Float64, usize) -> fmi3Status;
/// `fmi3GetNumberOfEventIndicators(instance, nEventIndicators)`.
pub type fmi3GetNumberOfEventIndicatorsTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status;
/// `fmi3GetNumberOfContinuousStates(instance, nContinuousStates)`.
pub type fmi3GetNumberOfContinuousStatesTYPE =
    unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status;
/// `fmi3EnterStepMode(instance)`.
pub type fmi3EnterStepModeTYPE = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
/// `fmi3GetOutputDerivatives(instance, valueReferences, nValueReferences, orders, values, nValues)`.
pub type fmi3GetOutputDerivativesTYPE = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const fmi3Int32,
    *mut fmi3Float64,
    usize,
) -> fmi3Status;
/// `fmi3DoStep(instance, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint, eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime)`.
pub type fmi3DoStepTYPE = unsafe extern "C" fn(
    fmi3Instance,
    fmi3Float64,
    fmi3Float64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
) -> fmi3Status;
/// `fmi3ActivateModelPartition(instance, clockReference, activationTime)`.
pub type fmi3ActivateModelPartitionTYPE =
    unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, fmi3Float64) -> fmi3Status;
