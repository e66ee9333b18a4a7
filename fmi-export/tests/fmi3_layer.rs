//! The FMI 3.0 layer over a small model, in process, through the very
//! functions the `fmi3*` symbols forward to:
//! - references by type: a Float64 reference is not an Int32 one, `time`
//!   reads as the instance's time and is never set, a type the model has
//!   no variable of refuses every reference, and `nValues` must be one
//!   value per reference;
//! - random call sequences (property test): never a status but OK or
//!   Error, never a panic, a refused setter changes nothing, and after any
//!   sequence reset, initialisation and a step succeed.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::ffi::{c_char, c_void, CStr};
use std::sync::Mutex;

use fmi2::description::*;
use fmi3::refs;
use fmi3::types::*;
use fmi_export::fmi3 as s;
use fmi_export::{InstantiateContext, Model, Parts};
use proptest::prelude::*;

/// `y = k u` with a fixed gain `k`, a tunable integer `n`, a boolean
/// output `big` (`|y| > 1`) and a string parameter `label`.
#[derive(Clone)]
struct Gain {
    u: f64,
    k: f64,
    n: i32,
    label: String,
    t: f64,
}

fn real(
    name: &str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    start: Option<f64>,
) -> ScalarVariable {
    ScalarVariable {
        name: name.to_string(),
        value_reference: vr,
        description: None,
        causality,
        variability,
        initial: match (causality, start) {
            (Causality::Output, _) => Some(Initial::Calculated),
            (Causality::Parameter, _) => Some(Initial::Exact),
            _ => None,
        },
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Real {
            declared_type: None,
            attributes: RealAttributes::default(),
            start,
            derivative: None,
            reinit: false,
        },
    }
}

fn description() -> ModelDescription {
    let mut vars = vec![
        real("u", 0, Causality::Input, Variability::Continuous, Some(0.0)),
        real("y", 1, Causality::Output, Variability::Continuous, None),
        real("k", 2, Causality::Parameter, Variability::Fixed, Some(2.0)),
    ];
    vars.push(ScalarVariable {
        kind: VariableKind::Integer {
            declared_type: None,
            quantity: None,
            min: None,
            max: None,
            start: Some(3),
        },
        ..real(
            "n",
            0,
            Causality::Parameter,
            Variability::Tunable,
            Some(0.0),
        )
    });
    vars.push(ScalarVariable {
        initial: Some(Initial::Calculated),
        kind: VariableKind::Boolean {
            declared_type: None,
            start: None,
        },
        ..real("big", 0, Causality::Output, Variability::Discrete, None)
    });
    vars.push(ScalarVariable {
        kind: VariableKind::String {
            declared_type: None,
            start: Some("gain".to_string()),
        },
        ..real(
            "label",
            0,
            Causality::Parameter,
            Variability::Fixed,
            Some(0.0),
        )
    });
    Parts {
        name: "Gain".to_string(),
        description: None,
        units: Vec::new(),
        variables: vars,
        outputs: vec![
            Unknown {
                index: 2,
                dependencies: Some(vec![1]),
                dependencies_kind: None,
            },
            Unknown {
                index: 5,
                dependencies: Some(vec![1]),
                dependencies_kind: None,
            },
        ],
        stop_time: 10.0,
        step: Some(0.1),
        sampling: Vec::new(),
        model_exchange: None,
        clocks: Default::default(),
        scheduled_execution: false,
    }
    .build()
}

impl Model for Gain {
    fn instantiate(_: &InstantiateContext) -> Result<(Self, ModelDescription), String> {
        let g = Gain {
            u: 0.0,
            k: 2.0,
            n: 3,
            label: "gain".to_string(),
            t: 0.0,
        };
        Ok((g, description()))
    }
    fn get_real(&self, vr: u32) -> f64 {
        match vr {
            0 => self.u,
            1 => self.k * self.u,
            _ => self.k,
        }
    }
    fn set_real(&mut self, vr: u32, v: f64) {
        match vr {
            0 => self.u = v,
            _ => self.k = v,
        }
    }
    fn get_integer(&self, _: u32) -> i32 {
        self.n
    }
    fn set_integer(&mut self, _: u32, v: i32) {
        self.n = v
    }
    fn get_boolean(&self, _: u32) -> bool {
        (self.k * self.u).abs() > 1.0
    }
    fn get_string(&self, _: u32) -> String {
        self.label.clone()
    }
    fn set_string(&mut self, _: u32, v: &str) {
        self.label = v.to_string()
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.t = t + h;
        Ok(())
    }
    fn serialize(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.u.to_le_bytes());
    }
    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String> {
        let b: [u8; 8] = bytes
            .get(..8)
            .ok_or("short")?
            .try_into()
            .map_err(|_| "short")?;
        Ok(Gain {
            u: f64::from_le_bytes(b),
            ..self.clone()
        })
    }
}

static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn log(_: fmi3InstanceEnvironment, _: fmi3Status, _: fmi3String, m: fmi3String) {
    // SAFETY: the layer passes a NUL-terminated string.
    let m = unsafe { CStr::from_ptr(m) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push(m);
}

fn last() -> String {
    LOG.lock().unwrap().last().cloned().unwrap_or_default()
}

fn new_instance() -> fmi3Instance {
    let token = std::ffi::CString::new(description().guid).unwrap();
    // SAFETY: valid strings and callback.
    let c = unsafe {
        s::instantiate::<Gain>(
            s::Interface::CoSimulation,
            c"gain".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            fmi3False,
            Some(s::CoSimulationArgs {
                event_mode_used: fmi3False,
                early_return_allowed: fmi3False,
            }),
            std::ptr::null_mut::<c_void>(),
            Some(log),
            None,
        )
    };
    assert!(!c.is_null(), "{}", last());
    c
}

const U: u32 = 0;
const Y: u32 = 1;
const K: u32 = 2;
fn n_ref() -> u32 {
    refs::to_fmi3(BaseType::Integer, 0).unwrap()
}
fn big_ref() -> u32 {
    refs::to_fmi3(BaseType::Boolean, 0).unwrap()
}
fn label_ref() -> u32 {
    refs::to_fmi3(BaseType::String, 0).unwrap()
}

#[test]
fn references_are_typed_time_reads_and_nvalues_counts_scalars() {
    let c = new_instance();
    // SAFETY (every call below): a live instance and arrays of the lengths
    // passed.
    unsafe {
        assert_eq!(
            s::enter_initialization_mode::<Gain>(c, 0, 0.0, 1.5, 0, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(s::exit_initialization_mode::<Gain>(c), fmi3Status::fmi3OK);
        assert_eq!(
            s::set_float64::<Gain>(c, [U].as_ptr(), 1, [0.75].as_ptr(), 1),
            fmi3Status::fmi3OK
        );
        let mut v = [0.0; 3];
        assert_eq!(
            s::get_float64::<Gain>(c, [refs::TIME, U, Y].as_ptr(), 3, v.as_mut_ptr(), 3),
            fmi3Status::fmi3OK
        );
        assert_eq!(v, [1.5, 0.75, 1.5]);
        // The Integer `n` is not a Float64, and a Float64 is not an Int32.
        assert_eq!(
            s::get_float64::<Gain>(c, [n_ref()].as_ptr(), 1, v.as_mut_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(),
            format!(
                "fmi3GetFloat64: unknown value reference {} for a Float64 variable",
                n_ref()
            )
        );
        let mut i = [0i32; 1];
        assert_eq!(
            s::get_int32::<Gain>(c, [U].as_ptr(), 1, i.as_mut_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(),
            "fmi3GetInt32: unknown value reference 0 for an Int32 variable"
        );
        assert_eq!(
            s::get_int32::<Gain>(c, [n_ref()].as_ptr(), 1, i.as_mut_ptr(), 1),
            fmi3Status::fmi3OK
        );
        assert_eq!(i, [3]);
        // An Int32 is not an enumeration, which FMI 3.0 reads as Int64.
        let mut l = [0i64; 1];
        assert_eq!(
            s::get_int64::<Gain>(c, [n_ref()].as_ptr(), 1, l.as_mut_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(),
            format!(
                "fmi3GetInt64: unknown value reference {} for an Int64 variable",
                n_ref()
            )
        );
        let mut b = [9u8; 1];
        assert_eq!(
            s::get_boolean::<Gain>(c, [big_ref()].as_ptr(), 1, b.as_mut_ptr(), 1),
            fmi3Status::fmi3OK
        );
        assert_eq!(b, [fmi3True]);
        let mut p: [*const c_char; 1] = [std::ptr::null()];
        assert_eq!(
            s::get_string::<Gain>(c, [label_ref()].as_ptr(), 1, p.as_mut_ptr(), 1),
            fmi3Status::fmi3OK
        );
        assert_eq!(CStr::from_ptr(p[0]), c"gain");
        // The tunable integer may be set while stepping; the fixed gain not.
        assert_eq!(
            s::set_int32::<Gain>(c, [n_ref()].as_ptr(), 1, [7].as_ptr(), 1),
            fmi3Status::fmi3OK
        );
        assert_eq!(
            s::set_float64::<Gain>(c, [K].as_ptr(), 1, [5.0].as_ptr(), 1),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(), "fmi3SetFloat64: cannot set 'k' in state 'step mode': it is a fixed parameter, settable only before fmi3ExitInitializationMode");
        // nValues: one per scalar reference.
        assert_eq!(
            s::get_float64::<Gain>(c, [U].as_ptr(), 1, v.as_mut_ptr(), 2),
            fmi3Status::fmi3Error
        );
        assert_eq!(last(), "fmi3GetFloat64: nValues is 2, but the 1 value references name scalars, which take 1 values");
        // Types the model has none of.
        let mut f = [0f32; 1];
        assert_eq!(
            s::get_none::<Gain, f32>(
                c,
                "fmi3GetFloat32",
                "Float32",
                [U].as_ptr(),
                1,
                f.as_mut_ptr(),
                1
            ),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(),
            "fmi3GetFloat32: unknown value reference 0 for a Float32 variable"
        );
        assert_eq!(
            s::set_none::<Gain, u8>(
                c,
                "fmi3SetUInt8",
                "UInt8",
                [U].as_ptr(),
                1,
                [1u8].as_ptr(),
                1
            ),
            fmi3Status::fmi3Error
        );
        assert_eq!(
            last(),
            "fmi3SetUInt8: unknown value reference 0 for a UInt8 variable"
        );
        // Nothing asked is nothing done, in every type.
        assert_eq!(
            s::get_none::<Gain, f32>(
                c,
                "fmi3GetFloat32",
                "Float32",
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                0
            ),
            fmi3Status::fmi3OK
        );
        s::free_instance::<Gain>(c);
    }
}

/// One call of a random sequence.
/// Each of fmi3DoStep's four out-arguments is required: a null one is
/// refused with its name, and the step is not taken (the instance's time
/// stays, and a correct call afterwards steps from it).
#[test]
fn a_null_do_step_out_argument_is_refused_by_name_and_no_step_is_taken() {
    let c = new_instance();
    let names = [
        "eventHandlingNeeded",
        "terminateSimulation",
        "earlyReturn",
        "lastSuccessfulTime",
    ];
    // SAFETY (every call below): a live instance; the out-arguments are
    // valid or null, as each case says.
    unsafe {
        assert_eq!(
            s::enter_initialization_mode::<Gain>(c, 0, 0.0, 0.0, 0, 0.0),
            fmi3Status::fmi3OK
        );
        assert_eq!(s::exit_initialization_mode::<Gain>(c), fmi3Status::fmi3OK);
        for (i, name) in names.iter().enumerate() {
            let (mut a, mut b, mut e, mut l) = (0u8, 0u8, 0u8, 0.0);
            let (pa, pb, pe, pl) = (
                &mut a as *mut u8,
                &mut b as *mut u8,
                &mut e as *mut u8,
                &mut l as *mut f64,
            );
            let st = s::do_step::<Gain>(
                c,
                0.0,
                0.25,
                0,
                if i == 0 { std::ptr::null_mut() } else { pa },
                if i == 1 { std::ptr::null_mut() } else { pb },
                if i == 2 { std::ptr::null_mut() } else { pe },
                if i == 3 { std::ptr::null_mut() } else { pl },
            );
            assert_eq!(st, fmi3Status::fmi3Error);
            let expected = format!("fmi3DoStep: the out-argument {name} is NULL (fmi3DoStep writes all four of eventHandlingNeeded, terminateSimulation, earlyReturn and lastSuccessfulTime)");
            assert!(
                LOG.lock().unwrap().contains(&expected),
                "no log line {expected:?}"
            );
            let mut now = [f64::NAN];
            assert_eq!(
                s::get_float64::<Gain>(c, [refs::TIME].as_ptr(), 1, now.as_mut_ptr(), 1),
                fmi3Status::fmi3OK
            );
            assert_eq!(now, [0.0], "a refused step moved the time");
        }
        let (mut a, mut b, mut e, mut l) = (1u8, 1u8, 1u8, 0.0);
        assert_eq!(
            s::do_step::<Gain>(c, 0.0, 0.25, 0, &mut a, &mut b, &mut e, &mut l),
            fmi3Status::fmi3OK,
            "{}",
            last()
        );
        assert_eq!((a, b, e, l), (0, 0, 0, 0.25));
        s::free_instance::<Gain>(c);
    }
}

#[derive(Debug, Clone)]
enum Op {
    Enter(f64, Option<f64>),
    Exit,
    Step(f64, f64),
    SetReal(Vec<u32>, Vec<f64>, usize),
    GetReal(Vec<u32>, usize),
    SetInt(Vec<u32>, Vec<i32>),
    Terminate,
    Reset,
    SaveRestore(usize),
}

fn reference() -> impl Strategy<Value = u32> {
    prop_oneof![
        Just(U),
        Just(Y),
        Just(K),
        Just(refs::TIME),
        Just(n_ref()),
        Just(big_ref()),
        Just(label_ref()),
        any::<u32>(),
    ]
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(0.0),
        Just(0.1),
        -1e3..1e3f64,
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        (number(), proptest::option::of(number())).prop_map(|(a, b)| Op::Enter(a, b)),
        Just(Op::Exit),
        (number(), number()).prop_map(|(t, h)| Op::Step(t, h)),
        (
            proptest::collection::vec(reference(), 0..4),
            proptest::collection::vec(number(), 4),
            0..6usize
        )
            .prop_map(|(r, v, n)| Op::SetReal(r, v, n)),
        (proptest::collection::vec(reference(), 0..4), 0..6usize)
            .prop_map(|(r, n)| Op::GetReal(r, n)),
        (
            proptest::collection::vec(reference(), 0..3),
            proptest::collection::vec(any::<i32>(), 3)
        )
            .prop_map(|(r, v)| Op::SetInt(r, v)),
        Just(Op::Terminate),
        Just(Op::Reset),
        (0..64usize).prop_map(Op::SaveRestore),
    ]
}

/// Every real the model has, as the layer reads it (`None` where it may
/// not read now).
fn reals(c: fmi3Instance) -> Option<[f64; 4]> {
    let mut v = [0.0; 4];
    // SAFETY: a live instance and arrays of four.
    let st =
        unsafe { s::get_float64::<Gain>(c, [refs::TIME, U, Y, K].as_ptr(), 4, v.as_mut_ptr(), 4) };
    (st == fmi3Status::fmi3OK).then_some(v)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_calls_never_break_an_instance(ops in proptest::collection::vec(op(), 1..24)) {
        let c = new_instance();
        let mut t = 0.0;
        for op in ops {
            // SAFETY (every call): a live instance; arrays as long as the
            // counts passed, or the counts are what is being tested and
            // the arrays are long enough for the larger of the two.
            let st = unsafe {
                match op {
                    Op::Enter(a, b) => s::enter_initialization_mode::<Gain>(c, 0, 0.0, a, b.is_some() as u8, b.unwrap_or(0.0)),
                    Op::Exit => s::exit_initialization_mode::<Gain>(c),
                    Op::Step(dt, h) => {
                        let cur = reals(c).map_or(t, |v| v[0]);
                        let at = if dt.is_finite() && dt.abs() < 1.0 { cur } else { dt };
                        let (mut a, mut b, mut e, mut l) = (0u8, 0u8, 0u8, 0.0);
                        let st = s::do_step::<Gain>(c, at, h, 0, &mut a, &mut b, &mut e, &mut l);
                        if st == fmi3Status::fmi3OK {
                            prop_assert_eq!((a, b, e), (0, 0, 0));
                            t = l;
                        }
                        st
                    }
                    Op::SetReal(r, v, n) => {
                        let before = reals(c);
                        // Often the right count, sometimes not.
                        let nv = if n >= 4 { r.len() } else { n };
                        let st = s::set_float64::<Gain>(c, r.as_ptr(), r.len(), v.as_ptr(), nv);
                        if st != fmi3Status::fmi3OK {
                            prop_assert_eq!(reals(c).map(|x| x.map(f64::to_bits)), before.map(|x| x.map(f64::to_bits)), "a refused set changed something");
                        }
                        st
                    }
                    Op::GetReal(r, n) => {
                        let mut out = [0.0; 6];
                        let nv = if n >= 4 { r.len() } else { n };
                        s::get_float64::<Gain>(c, r.as_ptr(), r.len(), out.as_mut_ptr(), nv)
                    }
                    Op::SetInt(r, v) => s::set_int32::<Gain>(c, r.as_ptr(), r.len(), v.as_ptr(), r.len()),
                    Op::Terminate => s::terminate::<Gain>(c),
                    Op::Reset => s::reset::<Gain>(c),
                    Op::SaveRestore(cut) => {
                        let mut state: fmi3FMUState = std::ptr::null_mut();
                        let st = s::get_fmu_state::<Gain>(c, &mut state);
                        if st == fmi3Status::fmi3OK {
                            let mut size = 0;
                            prop_assert_eq!(s::serialized_fmu_state_size::<Gain>(c, state, &mut size), fmi3Status::fmi3OK);
                            let mut bytes = vec![0u8; size];
                            prop_assert_eq!(s::serialize_fmu_state::<Gain>(c, state, bytes.as_mut_ptr(), size), fmi3Status::fmi3OK);
                            bytes.truncate(cut.min(size));
                            let mut back: fmi3FMUState = std::ptr::null_mut();
                            let d = s::deserialize_fmu_state::<Gain>(c, bytes.as_ptr(), bytes.len(), &mut back);
                            if d == fmi3Status::fmi3OK {
                                prop_assert_eq!(s::set_fmu_state::<Gain>(c, back), fmi3Status::fmi3OK);
                                s::free_fmu_state::<Gain>(c, &mut back);
                            } else {
                                prop_assert!(back.is_null());
                            }
                            s::free_fmu_state::<Gain>(c, &mut state);
                        }
                        st
                    }
                }
            };
            prop_assert!(st == fmi3Status::fmi3OK || st == fmi3Status::fmi3Error, "status {:?}: {}", st.0, last());
        }
        // Whatever happened, the instance is usable again.
        // SAFETY: a live instance and valid out-arguments.
        unsafe {
            prop_assert_eq!(s::reset::<Gain>(c), fmi3Status::fmi3OK);
            prop_assert_eq!(s::enter_initialization_mode::<Gain>(c, 0, 0.0, 0.0, 0, 0.0), fmi3Status::fmi3OK, "{}", last());
            prop_assert_eq!(s::exit_initialization_mode::<Gain>(c), fmi3Status::fmi3OK);
            let (mut a, mut b, mut e, mut l) = (0u8, 0u8, 0u8, 0.0);
            prop_assert_eq!(s::do_step::<Gain>(c, 0.0, 0.1, 0, &mut a, &mut b, &mut e, &mut l), fmi3Status::fmi3OK, "{}", last());
            prop_assert_eq!(l, 0.1);
            s::free_instance::<Gain>(c);
        }
    }
}
