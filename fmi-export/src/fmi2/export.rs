//! The export macro: one call in an FMU crate's `lib.rs` emits the 34
//! functions of FMI 2.0 (common and Co-Simulation) for a [`Model`] type,
//! and with `model_exchange` the ten Model Exchange functions too (44).
//!
//! Each exported function is a single call into [`crate::fmi2`], which
//! calls the version-neutral instance where the checks, the panic barrier
//! and the state machine live; the macro itself holds no logic, so every
//! FMU behaves the same at the ABI.
//!
//! [`Model`]: crate::Model

/// Exports the FMI 2.0 Co-Simulation API for a model type:
/// `fmi_export::export_fmi2!(my_crate::MyModel);`, and Model Exchange
/// beside it with `fmi_export::export_fmi2!(my_crate::MyModel,
/// model_exchange);`. [`crate::export_fmu!`] exports FMI 2.0 and FMI 3.0.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty, model_exchange) => {
        $crate::export_fmi2!($model);
        mod __fmi2_me_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use $crate::fmi2 as s;
            use $crate::fmi2::types::*;
            type M = $model;

            // SAFETY (all functions below): as for the Co-Simulation
            // exports; `crate::fmi2` checks every pointer before use.
            // --- model exchange exports begin ---

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
                unsafe { s::enter_event_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(
                c: fmi2Component,
                fmi2eventInfo: *mut fmi2EventInfo,
            ) -> fmi2Status {
                unsafe { s::new_discrete_states::<M>(c, fmi2eventInfo) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
                unsafe { s::enter_continuous_time_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
                c: fmi2Component,
                noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
                enterEventMode: *mut fmi2Boolean,
                terminateSimulation: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    s::completed_integrator_step::<M>(
                        c,
                        noSetFMUStatePriorToCurrentPoint,
                        enterEventMode,
                        terminateSimulation,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
                unsafe { s::set_time::<M>(c, time) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(
                c: fmi2Component,
                x: *const fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { s::set_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(
                c: fmi2Component,
                derivatives: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { s::get_derivatives::<M>(c, derivatives, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(
                c: fmi2Component,
                eventIndicators: *mut fmi2Real,
                ni: usize,
            ) -> fmi2Status {
                unsafe { s::get_event_indicators::<M>(c, eventIndicators, ni) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(
                c: fmi2Component,
                x: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { s::get_continuous_states::<M>(c, x, nx) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
                c: fmi2Component,
                x_nominal: *mut fmi2Real,
                nx: usize,
            ) -> fmi2Status {
                unsafe { s::get_nominals_of_continuous_states::<M>(c, x_nominal, nx) }
            }
            // --- model exchange exports end ---
            const _: () = {
                use $crate::fmi2::functions::*;
                let _: fmi2ComponentOnlyTYPE = fmi2EnterEventMode;
                let _: fmi2NewDiscreteStatesTYPE = fmi2NewDiscreteStates;
                let _: fmi2ComponentOnlyTYPE = fmi2EnterContinuousTimeMode;
                let _: fmi2CompletedIntegratorStepTYPE = fmi2CompletedIntegratorStep;
                let _: fmi2SetTimeTYPE = fmi2SetTime;
                let _: fmi2SetContinuousStatesTYPE = fmi2SetContinuousStates;
                let _: fmi2GetRealsTYPE = fmi2GetDerivatives;
                let _: fmi2GetRealsTYPE = fmi2GetEventIndicators;
                let _: fmi2GetRealsTYPE = fmi2GetContinuousStates;
                let _: fmi2GetRealsTYPE = fmi2GetNominalsOfContinuousStates;
            };
        }
    };
    ($model:ty) => {
        mod __fmi2_exports {
            #![allow(non_snake_case, clippy::missing_safety_doc)]
            use super::*;
            use $crate::fmi2 as s;
            use $crate::fmi2::types::*;
            type M = $model;

            // SAFETY (all functions below): the FMI 2.0 standard is the
            // contract; each pointer argument is null or valid as it
            // requires, and `crate::fmi2` checks nulls before any use.
            // (The packaging tool reads the functions between the two
            // marker lines to generate the C header; keep them there.)
            // --- exports begin ---

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String {
                fmi2TypesPlatform.as_ptr() as fmi2String
            }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String {
                fmi2Version.as_ptr() as fmi2String
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                loggingOn: fmi2Boolean,
                nCategories: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                unsafe { s::set_debug_logging::<M>(c, loggingOn, nCategories, categories) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                instanceName: fmi2String,
                fmuType: fmi2Type,
                fmuGUID: fmi2String,
                fmuResourceLocation: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                loggingOn: fmi2Boolean,
            ) -> fmi2Component {
                unsafe {
                    s::instantiate::<M>(
                        instanceName,
                        fmuType,
                        fmuGUID,
                        fmuResourceLocation,
                        functions,
                        visible,
                        loggingOn,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                unsafe { s::free_instance::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                toleranceDefined: fmi2Boolean,
                tolerance: fmi2Real,
                startTime: fmi2Real,
                stopTimeDefined: fmi2Boolean,
                stopTime: fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    s::setup_experiment::<M>(
                        c,
                        toleranceDefined,
                        tolerance,
                        startTime,
                        stopTimeDefined,
                        stopTime,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { s::enter_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                unsafe { s::exit_initialization_mode::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                unsafe { s::terminate::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                unsafe { s::reset::<M>(c) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe { s::get_real::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe { s::get_integer::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe { s::get_boolean::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe { s::get_string::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                unsafe { s::set_real::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                unsafe { s::set_integer::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                unsafe { s::set_boolean::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                unsafe { s::set_string::<M>(c, vr, nvr, value) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { s::get_fmu_state::<M>(c, FMUstate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { s::set_fmu_state::<M>(c, FMUstate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { s::free_fmu_state::<M>(c, FMUstate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                unsafe { s::serialized_fmu_state_size::<M>(c, FMUstate, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                FMUstate: fmi2FMUstate,
                serializedState: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                unsafe { s::serialize_fmu_state::<M>(c, FMUstate, serializedState, size) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                serializedState: *const fmi2Byte,
                size: usize,
                FMUstate: *mut fmi2FMUstate,
            ) -> fmi2Status {
                unsafe { s::de_serialize_fmu_state::<M>(c, serializedState, size, FMUstate) }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                vUnknown_ref: *const fmi2ValueReference,
                nUnknown: usize,
                vKnown_ref: *const fmi2ValueReference,
                nKnown: usize,
                dvKnown: *const fmi2Real,
                dvUnknown: *mut fmi2Real,
            ) -> fmi2Status {
                let _ = (
                    vUnknown_ref,
                    nUnknown,
                    vKnown_ref,
                    nKnown,
                    dvKnown,
                    dvUnknown,
                );
                unsafe {
                    s::unsupported::<M>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        "providesDirectionalDerivative is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *const fmi2Real,
            ) -> fmi2Status {
                let _ = (vr, nvr, order, value);
                unsafe {
                    s::unsupported::<M>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        "canInterpolateInputs is false",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                order: *const fmi2Integer,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                let _ = (vr, nvr, order, value);
                unsafe {
                    s::unsupported::<M>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        "maxOutputDerivativeOrder is 0",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                currentCommunicationPoint: fmi2Real,
                communicationStepSize: fmi2Real,
                noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    s::do_step::<M>(
                        c,
                        currentCommunicationPoint,
                        communicationStepSize,
                        noSetFMUStatePriorToCurrentPoint,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                unsafe {
                    s::unsupported::<M>(
                        c,
                        "fmi2CancelStep",
                        "steps are synchronous (canRunAsynchronuously is false)",
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                s_: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                unsafe {
                    s::get_status::<M, fmi2Status>(c, "fmi2GetStatus", s_, value, |_, _| None)
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                s_: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                unsafe {
                    s::get_status::<M, fmi2Real>(
                        c,
                        "fmi2GetRealStatus",
                        s_,
                        value,
                        s::real_status::<M>,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                s_: fmi2StatusKind,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                unsafe {
                    s::get_status::<M, fmi2Integer>(c, "fmi2GetIntegerStatus", s_, value, |_, _| {
                        None
                    })
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                s_: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                unsafe {
                    s::get_status::<M, fmi2Boolean>(
                        c,
                        "fmi2GetBooleanStatus",
                        s_,
                        value,
                        s::boolean_status::<M>,
                    )
                }
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                s_: fmi2StatusKind,
                value: *mut fmi2String,
            ) -> fmi2Status {
                unsafe {
                    s::get_status::<M, fmi2String>(c, "fmi2GetStringStatus", s_, value, |_, _| None)
                }
            }
            // --- exports end ---
            // Every export has exactly its official type.
            const _: () = {
                use $crate::fmi2::functions::*;
                let _: fmi2GetTypesPlatformTYPE = fmi2GetTypesPlatform;
                let _: fmi2GetVersionTYPE = fmi2GetVersion;
                let _: fmi2SetDebugLoggingTYPE = fmi2SetDebugLogging;
                let _: fmi2InstantiateTYPE = fmi2Instantiate;
                let _: fmi2FreeInstanceTYPE = fmi2FreeInstance;
                let _: fmi2SetupExperimentTYPE = fmi2SetupExperiment;
                let _: fmi2ComponentOnlyTYPE = fmi2EnterInitializationMode;
                let _: fmi2ComponentOnlyTYPE = fmi2ExitInitializationMode;
                let _: fmi2ComponentOnlyTYPE = fmi2Terminate;
                let _: fmi2ComponentOnlyTYPE = fmi2Reset;
                let _: fmi2GetRealTYPE = fmi2GetReal;
                let _: fmi2GetIntegerTYPE = fmi2GetInteger;
                let _: fmi2GetBooleanTYPE = fmi2GetBoolean;
                let _: fmi2GetStringTYPE = fmi2GetString;
                let _: fmi2SetRealTYPE = fmi2SetReal;
                let _: fmi2SetIntegerTYPE = fmi2SetInteger;
                let _: fmi2SetBooleanTYPE = fmi2SetBoolean;
                let _: fmi2SetStringTYPE = fmi2SetString;
                let _: fmi2GetFMUstateTYPE = fmi2GetFMUstate;
                let _: fmi2SetFMUstateTYPE = fmi2SetFMUstate;
                let _: fmi2FreeFMUstateTYPE = fmi2FreeFMUstate;
                let _: fmi2SerializedFMUstateSizeTYPE = fmi2SerializedFMUstateSize;
                let _: fmi2SerializeFMUstateTYPE = fmi2SerializeFMUstate;
                let _: fmi2DeSerializeFMUstateTYPE = fmi2DeSerializeFMUstate;
                let _: fmi2GetDirectionalDerivativeTYPE = fmi2GetDirectionalDerivative;
                let _: fmi2SetRealInputDerivativesTYPE = fmi2SetRealInputDerivatives;
                let _: fmi2GetRealOutputDerivativesTYPE = fmi2GetRealOutputDerivatives;
                let _: fmi2DoStepTYPE = fmi2DoStep;
                let _: fmi2ComponentOnlyTYPE = fmi2CancelStep;
                let _: fmi2GetStatusTYPE = fmi2GetStatus;
                let _: fmi2GetRealStatusTYPE = fmi2GetRealStatus;
                let _: fmi2GetIntegerStatusTYPE = fmi2GetIntegerStatus;
                let _: fmi2GetBooleanStatusTYPE = fmi2GetBooleanStatus;
                let _: fmi2GetStringStatusTYPE = fmi2GetStringStatus;
            };
        }
    };
}
