//! The C ABI of each FMU driven by a structured fuzzer: the input bytes
//! choose an FMU (plant, converter, controller, stimulus), then a sequence
//! of FMI calls with their arguments (value references real and made up,
//! every kind of number, null pointers where a pointer may be null, steps
//! from exact to absurd, FMU states got, set, serialised and deserialised
//! from the fuzzer's bytes). The calls are the very functions the
//! `export_fmu!` symbols forward to, in-process, so that the fuzzer's
//! coverage reaches the framework and the models.
//!
//! Invariants checked after every call:
//! - the status is one of the enum's, and never fmi2Fatal (our FMUs
//!   return Fatal only for a panic their barrier caught);
//! - a setter that returns fmi2Error changed nothing: every value it
//!   named reads back as before;
//!
//! and at the end, whatever the sequence did: fmi2Reset, set-up,
//! initialisation and one step of the FMU's own step size all return
//! fmi2OK, so an instance is never left unusable.
//!
//! This crate calls `unsafe` FMI functions as a master does; every block
//! says why its pointers are valid. It is test code, not shipped.

use std::ffi::{c_char, CStr, CString};
use std::sync::OnceLock;

use fmi2::types::*;
use fmi_export::fmi2::{self as s};
use fmi_export::{InstantiateContext, Model};
use master::import::{callbacks_for, LogSink};

/// The bytes of the input, read front to back; past the end every read
/// gives zeros, so any input is a complete program.
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn done(&self) -> bool {
        self.0.is_empty()
    }
    fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((b, rest)) => {
                self.0 = rest;
                *b
            }
            None => 0,
        }
    }
    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    fn f64_raw(&mut self) -> f64 {
        let mut b = [0; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    fn pick<T: Copy>(&mut self, options: &[T]) -> T {
        options[usize::from(self.u8()) % options.len()]
    }
    /// A number: mostly the interesting ones, sometimes any bit pattern.
    fn real(&mut self) -> f64 {
        const SPECIAL: [f64; 14] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.0125,
            0.05,
            1e-300,
            1e300,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            1e-9,
        ];
        match self.u8() % 4 {
            0 => self.f64_raw(),
            _ => self.pick(&SPECIAL),
        }
    }
    /// Bytes for a string or a serialized state.
    fn bytes(&mut self, max: usize) -> Vec<u8> {
        let n = usize::from(self.u8()) % (max + 1);
        (0..n).map(|_| self.u8()).collect()
    }
}

/// What the harness knows of one FMU: how to instantiate it and what it
/// declares.
struct Setup {
    guid: CString,
    uri: CString,
    /// Value references per base type: Real, Integer, Boolean, String.
    vrs: [Vec<u32>; 4],
    /// A step the FMU takes (its DefaultExperiment's, or its sample
    /// period).
    step: f64,
    model_exchange: bool,
}

fn setup<M: Model>(name: &str, config: String) -> Setup {
    let dir = super::scratch().join(name);
    let resources = dir.join("resources");
    let _ = std::fs::create_dir_all(&resources);
    let _ = std::fs::write(resources.join("config.toml"), config);
    let ctx = InstantiateContext {
        instance_name: "setup",
        resource_dir: Some(resources.clone()),
    };
    let (_, d) = match M::instantiate(&ctx) {
        Ok(x) => x,
        Err(e) => panic!("the default {name} does not instantiate: {e}"),
    };
    let mut vrs: [Vec<u32>; 4] = Default::default();
    for v in &d.model_variables {
        let k = match v.kind.base_type() {
            fmi2::description::BaseType::Real => 0,
            fmi2::description::BaseType::Integer => 1,
            fmi2::description::BaseType::Boolean => 2,
            fmi2::description::BaseType::String => 3,
        };
        vrs[k].push(v.value_reference);
    }
    let step = d
        .default_experiment
        .as_ref()
        .and_then(|e| e.step_size)
        .or_else(|| d.sampling.iter().map(|s| s.period).reduce(f64::min))
        .unwrap_or(0.01);
    Setup {
        guid: CString::new(d.guid.clone()).unwrap_or_default(),
        uri: CString::new(format!("file://{}", resources.display())).unwrap_or_default(),
        vrs,
        step,
        model_exchange: d.model_exchange.is_some(),
    }
}

fn plant() -> &'static Setup {
    static S: OnceLock<Setup> = OnceLock::new();
    S.get_or_init(|| {
        setup::<fmu_plant::model::Aircraft>(
            "plant",
            fmu_plant::config::PlantConfig::default().to_toml(),
        )
    })
}
fn converter() -> &'static Setup {
    static S: OnceLock<Setup> = OnceLock::new();
    S.get_or_init(|| {
        setup::<fmu_zoh_quantiser::model::ZohQuantiser>(
            "converter",
            fmu_zoh_quantiser::config::ZohConfig::adc().to_toml(),
        )
    })
}
fn controller() -> &'static Setup {
    static S: OnceLock<Setup> = OnceLock::new();
    S.get_or_init(|| {
        setup::<fmu_controller::model::MultirateController>(
            "controller",
            fmu_controller::config::ControllerConfig::default().to_toml(),
        )
    })
}
fn stimulus() -> &'static Setup {
    static S: OnceLock<Setup> = OnceLock::new();
    S.get_or_init(|| {
        setup::<fmu_stimulus::Stimulus>(
            "stimulus",
            fmu_stimulus::config::StimulusConfig::pilot_step().to_toml(),
        )
    })
}

/// Checks a status: one of the enum's, not Fatal.
fn checked(function: &str, st: fmi2Status) -> fmi2Status {
    assert!(
        st.name().is_some(),
        "{function} returned {}, outside the fmi2Status enum",
        st.0
    );
    assert!(
        st != fmi2Status::fmi2Fatal,
        "{function} returned fmi2Fatal: a panic inside the FMU"
    );
    st
}

/// One FMU instance under the fuzzer's control.
struct Run<'a, M: Model> {
    c: fmi2Component,
    setup: &'a Setup,
    /// The instance's log, for the messages of a broken invariant.
    sink: &'a LogSink,
    /// FMU states got and not yet freed.
    states: Vec<fmi2FMUstate>,
    /// The time of the last accepted step's end (what a master tracks).
    now: f64,
    _m: std::marker::PhantomData<M>,
}

impl<M: Model> Run<'_, M> {
    /// Value references for a call: real ones, made-up ones, repeats.
    fn refs(&self, b: &mut Bytes, ty: usize) -> Vec<u32> {
        let n = usize::from(b.u8() % 6);
        let known = &self.setup.vrs[ty];
        (0..n)
            .map(|_| match b.u8() % 5 {
                0 => b.u32(),
                _ if known.is_empty() => b.u32(),
                _ => known[usize::from(b.u8()) % known.len()],
            })
            .collect()
    }

    fn get_reals(&self, vrs: &[u32]) -> Option<Vec<f64>> {
        let mut out = vec![0.0; vrs.len()];
        // SAFETY: `c` is our live instance; both buffers hold `vrs.len()`.
        let st = unsafe { s::get_real::<M>(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (checked("fmi2GetReal", st) == fmi2Status::fmi2OK).then_some(out)
    }

    /// One call chosen by the bytes.
    fn op(&mut self, b: &mut Bytes) {
        let c = self.c;
        match b.u8() % 24 {
            0 => {
                let (tol_on, tol, start, stop_on, stop) =
                    (b.bool(), b.real(), b.real(), b.bool(), b.real());
                // SAFETY: `c` is our live instance; all arguments are values.
                let st = unsafe {
                    s::setup_experiment::<M>(c, tol_on.into(), tol, start, stop_on.into(), stop)
                };
                if checked("fmi2SetupExperiment", st) == fmi2Status::fmi2OK && start.is_finite() {
                    self.now = start;
                }
            }
            // SAFETY (1..=3): `c` is our live instance.
            1 => {
                checked("fmi2EnterInitializationMode", unsafe {
                    s::enter_initialization_mode::<M>(c)
                });
            }
            2 => {
                checked("fmi2ExitInitializationMode", unsafe {
                    s::exit_initialization_mode::<M>(c)
                });
            }
            3 => {
                checked("fmi2Terminate", unsafe { s::terminate::<M>(c) });
            }
            4..=6 => {
                let h = self.setup.step;
                let step = match b.u8() % 8 {
                    0 => b.real(),
                    1 => h / 2.0,
                    2 => 3.0 * h,
                    3 => 1e-14,
                    _ => h,
                };
                let t = if b.u8().is_multiple_of(8) {
                    b.real()
                } else {
                    self.now
                };
                // SAFETY: `c` is our live instance; arguments are values.
                let st = unsafe { s::do_step::<M>(c, t, step, fmi2False) };
                if checked("fmi2DoStep", st) == fmi2Status::fmi2OK {
                    self.now = t + step;
                }
            }
            7 => {
                let vrs = self.refs(b, 0);
                let _ = self.get_reals(&vrs);
                // A null output buffer with values asked for.
                if !vrs.is_empty() {
                    // SAFETY: a null `value` is one of the arguments the
                    // FMU must refuse; `vrs` is valid.
                    checked("fmi2GetReal", unsafe {
                        s::get_real::<M>(c, vrs.as_ptr(), vrs.len(), std::ptr::null_mut())
                    });
                }
            }
            8 | 9 => {
                let vrs = self.refs(b, 0);
                let values: Vec<f64> = vrs.iter().map(|_| b.real()).collect();
                let before = self.get_reals(&vrs);
                // SAFETY: `c` is our live instance; both arrays hold
                // `vrs.len()` entries.
                let st = unsafe { s::set_real::<M>(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
                if checked("fmi2SetReal", st) == fmi2Status::fmi2Error {
                    if let (Some(a), Some(after)) = (before, self.get_reals(&vrs)) {
                        let same = a
                            .iter()
                            .zip(&after)
                            .all(|(x, y)| x.to_bits() == y.to_bits());
                        assert!(
                            same,
                            "a refused fmi2SetReal changed values: {a:?} -> {after:?}"
                        );
                    }
                }
            }
            10 => {
                let vrs = self.refs(b, 1);
                let mut out = vec![0; vrs.len()];
                // SAFETY: as for fmi2GetReal.
                checked("fmi2GetInteger", unsafe {
                    s::get_integer::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                });
                let values: Vec<i32> = vrs.iter().map(|_| b.u32() as i32).collect();
                // SAFETY: as for fmi2SetReal.
                checked("fmi2SetInteger", unsafe {
                    s::set_integer::<M>(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
                });
            }
            11 => {
                let vrs = self.refs(b, 2);
                let mut out = vec![fmi2False; vrs.len()];
                // SAFETY: as for fmi2GetReal.
                checked("fmi2GetBoolean", unsafe {
                    s::get_boolean::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                });
                // Any int is an fmi2Boolean a C master may pass.
                let values: Vec<fmi2Boolean> = vrs.iter().map(|_| b.u32() as fmi2Boolean).collect();
                // SAFETY: as for fmi2SetReal.
                checked("fmi2SetBoolean", unsafe {
                    s::set_boolean::<M>(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
                });
            }
            12 => {
                let vrs = self.refs(b, 3);
                let mut out: Vec<fmi2String> = vec![std::ptr::null(); vrs.len()];
                // SAFETY: as for fmi2GetReal.
                let st = checked("fmi2GetString", unsafe {
                    s::get_string::<M>(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                });
                if st == fmi2Status::fmi2OK {
                    for p in out {
                        assert!(
                            !p.is_null(),
                            "fmi2GetString returned fmi2OK and a NULL string"
                        );
                        // SAFETY: non-null, NUL-terminated, valid until the
                        // next call (we read it now).
                        let _ = unsafe { CStr::from_ptr(p) };
                    }
                }
                let owned: Vec<CString> = vrs
                    .iter()
                    .map(|_| {
                        let mut v = b.bytes(40);
                        v.retain(|&x| x != 0);
                        CString::new(v).unwrap_or_default()
                    })
                    .collect();
                let mut ptrs: Vec<*const c_char> = owned.iter().map(|x| x.as_ptr()).collect();
                if b.u8().is_multiple_of(8) && !ptrs.is_empty() {
                    ptrs[0] = std::ptr::null();
                }
                // SAFETY: `ptrs` holds `vrs.len()` entries, each null or a
                // string alive in `owned`.
                checked("fmi2SetString", unsafe {
                    s::set_string::<M>(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr())
                });
            }
            13 => {
                let mut st_ptr: fmi2FMUstate = std::ptr::null_mut();
                // SAFETY: `st_ptr` is a valid place for the FMU to write.
                let st = checked("fmi2GetFMUstate", unsafe {
                    s::get_fmu_state::<M>(c, &mut st_ptr)
                });
                if st == fmi2Status::fmi2OK && !st_ptr.is_null() {
                    self.states.push(st_ptr);
                }
            }
            14 => {
                let state = if self.states.is_empty() || b.u8().is_multiple_of(8) {
                    std::ptr::null_mut()
                } else {
                    self.states[usize::from(b.u8()) % self.states.len()]
                };
                // SAFETY: `state` is null or a state this instance gave and
                // we have not freed.
                checked("fmi2SetFMUstate", unsafe {
                    s::set_fmu_state::<M>(c, state)
                });
            }
            15 => {
                if !self.states.is_empty() {
                    let k = usize::from(b.u8()) % self.states.len();
                    let mut state = self.states.swap_remove(k);
                    // SAFETY: a state this instance gave, freed once.
                    checked("fmi2FreeFMUstate", unsafe {
                        s::free_fmu_state::<M>(c, &mut state)
                    });
                }
            }
            16 | 17 => self.serialise_round_trip(b),
            18 => {
                // Logging: known categories, made-up ones, all.
                let names = ["logAll", "logStatusError", "logCalls", "nonsense", ""];
                let owned: Vec<CString> = (0..b.u8() % 4)
                    .map(|_| CString::new(b.pick(&names)).unwrap_or_default())
                    .collect();
                let ptrs: Vec<*const c_char> = owned.iter().map(|x| x.as_ptr()).collect();
                // SAFETY: `ptrs` holds `ptrs.len()` live strings.
                checked("fmi2SetDebugLogging", unsafe {
                    s::set_debug_logging::<M>(c, b.bool().into(), ptrs.len(), ptrs.as_ptr())
                });
            }
            19 => {
                let kind = fmi2StatusKind(i32::from(b.u8() % 6) - 1);
                let mut t = 0.0;
                // SAFETY: `t` is a valid place to write.
                checked("fmi2GetRealStatus", unsafe {
                    s::get_status::<M, f64>(
                        c,
                        "fmi2GetRealStatus",
                        kind,
                        &mut t,
                        s::real_status::<M>,
                    )
                });
            }
            20 => {
                // SAFETY: `c` is our live instance.
                checked("fmi2Reset", unsafe { s::reset::<M>(c) });
                self.now = 0.0;
            }
            _ => {
                // Several ordinary steps: reach deep states quickly.
                for _ in 0..usize::from(b.u8() % 16) {
                    let h = self.setup.step;
                    // SAFETY: `c` is our live instance.
                    let st = unsafe { s::do_step::<M>(c, self.now, h, fmi2False) };
                    if checked("fmi2DoStep", st) == fmi2Status::fmi2OK {
                        self.now += h;
                    } else {
                        break;
                    }
                }
            }
        }
    }

    /// Serialises a state (or takes the fuzzer's bytes, or flips some of
    /// the serialised ones) and deserialises it.
    fn serialise_round_trip(&mut self, b: &mut Bytes) {
        let c = self.c;
        let mut bytes = b.bytes(255);
        if let Some(&state) = self.states.first() {
            let mut size = 0usize;
            // SAFETY: a live state of this instance; `size` is writable.
            let st = checked("fmi2SerializedFMUstateSize", unsafe {
                s::serialized_fmu_state_size::<M>(c, state, &mut size)
            });
            if st == fmi2Status::fmi2OK && size <= 1 << 20 {
                let mut buf = vec![0u8; size];
                // SAFETY: `buf` holds `size` bytes.
                let st = checked("fmi2SerializeFMUstate", unsafe {
                    s::serialize_fmu_state::<M>(c, state, buf.as_mut_ptr() as *mut fmi2Byte, size)
                });
                if st == fmi2Status::fmi2OK && b.bool() {
                    // Flip a few bytes of a genuine state.
                    for _ in 0..b.u8() % 4 {
                        if !buf.is_empty() {
                            let k = usize::from(b.u8()) % buf.len();
                            buf[k] ^= b.u8() | 1;
                        }
                    }
                    bytes = buf;
                } else if st == fmi2Status::fmi2OK {
                    bytes = buf;
                }
            }
        }
        let mut out: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` holds `bytes.len()` bytes; `out` is writable.
        let st = checked("fmi2DeSerializeFMUstate", unsafe {
            s::de_serialize_fmu_state::<M>(
                c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut out,
            )
        });
        if st == fmi2Status::fmi2OK && !out.is_null() {
            self.states.push(out);
            if b.bool() {
                // SAFETY: the state just made.
                checked("fmi2SetFMUstate", unsafe { s::set_fmu_state::<M>(c, out) });
            }
        }
    }

    /// The instance must come back: reset, set up, initialise, step.
    fn still_usable(&mut self) {
        let c = self.c;
        let h = self.setup.step;
        // SAFETY: `c` is our live instance; arguments are values.
        let steps = unsafe {
            [
                ("fmi2Reset", s::reset::<M>(c)),
                (
                    "fmi2SetupExperiment",
                    s::setup_experiment::<M>(c, fmi2False, 0.0, 0.0, fmi2False, 0.0),
                ),
                (
                    "fmi2EnterInitializationMode",
                    s::enter_initialization_mode::<M>(c),
                ),
                (
                    "fmi2ExitInitializationMode",
                    s::exit_initialization_mode::<M>(c),
                ),
                ("fmi2DoStep", s::do_step::<M>(c, 0.0, h, fmi2False)),
            ]
        };
        for (f, st) in steps {
            assert_eq!(
                checked(f, st),
                fmi2Status::fmi2OK,
                "{f} after the fuzzed sequence: the instance was left unusable; its log: {:?}",
                self.sink.take()
            );
        }
    }
}

impl<M: Model> Drop for Run<'_, M> {
    fn drop(&mut self) {
        for mut state in self.states.drain(..) {
            // SAFETY: states of this instance, each freed once.
            unsafe {
                s::free_fmu_state::<M>(self.c, &mut state);
            }
        }
        // SAFETY: our instance, freed once, after its states.
        unsafe { s::free_instance::<M>(self.c) };
    }
}

fn drive<M: Model>(setup: &Setup, b: &mut Bytes, ops_only_state: bool) {
    let sink = LogSink::default();
    let callbacks = callbacks_for(&sink);
    // The state target steps its instance first: Co-Simulation only. (The
    // fuzzer's first input, the empty one, found that this was missing.)
    let me = !ops_only_state && setup.model_exchange && b.u8().is_multiple_of(4);
    let kind = if me {
        fmi2Type::fmi2ModelExchange
    } else {
        fmi2Type::fmi2CoSimulation
    };
    let name = CString::new("fuzz").unwrap_or_default();
    // SAFETY: every string is NUL-terminated and alive across the call;
    // `callbacks` and `sink` outlive the instance (dropped after `run`).
    let c = unsafe {
        s::instantiate::<M>(
            name.as_ptr(),
            kind,
            setup.guid.as_ptr(),
            setup.uri.as_ptr(),
            &callbacks,
            fmi2False,
            b.bool().into(),
        )
    };
    assert!(
        !c.is_null(),
        "the default FMU did not instantiate: {:?}",
        sink.take()
    );
    let mut run = Run::<M> {
        c,
        setup,
        sink: &sink,
        states: Vec::new(),
        now: 0.0,
        _m: std::marker::PhantomData,
    };
    if ops_only_state {
        // Straight to a stepped state, then states from the bytes.
        run.still_usable();
        run.now = setup.step;
        let mut got: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `got` is writable.
        if checked("fmi2GetFMUstate", unsafe {
            s::get_fmu_state::<M>(c, &mut got)
        }) == fmi2Status::fmi2OK
        {
            run.states.push(got);
        }
        while !b.done() {
            run.serialise_round_trip(b);
            run.op(b);
        }
    } else {
        let mut n = 0;
        while !b.done() && n < 200 {
            run.op(b);
            n += 1;
        }
    }
    if !me {
        run.still_usable();
    }
    drop(run);
    drop(sink);
}

fn dispatch(data: &[u8], state: bool) {
    let mut b = Bytes(data);
    match b.u8() % 4 {
        0 => drive::<fmu_plant::model::Aircraft>(plant(), &mut b, state),
        1 => drive::<fmu_zoh_quantiser::model::ZohQuantiser>(converter(), &mut b, state),
        2 => drive::<fmu_controller::model::MultirateController>(controller(), &mut b, state),
        _ => drive::<fmu_stimulus::Stimulus>(stimulus(), &mut b, state),
    }
}

/// The C ABI of one of the four FMUs under an arbitrary call sequence.
pub fn fmu_abi(data: &[u8]) {
    dispatch(data, false);
}

/// FMU state deserialisation from arbitrary and corrupted bytes, on an
/// instance that has stepped, mixed with other calls.
pub fn fmu_state(data: &[u8]) {
    dispatch(data, true);
}
