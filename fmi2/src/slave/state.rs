//! FMU states: snapshots of the model with the framework's phase and
//! time, and their serialized form (a tag, the GUID, then the model's
//! bytes), checked on restore.

use super::*;

/// A saved FMU state.
struct Snapshot<M: Model> {
    guid: String,
    model: M,
    phase: Phase,
    time: f64,
    start_time: f64,
}

/// A tag at the start of every serialized state.
const MAGIC: &[u8; 8] = b"DFCFMU2\0";

/// FMI 2.0 allows getting and setting a state in every phase but the
/// fatal one (and error, where the state may be inconsistent but reading
/// it is harmless).
const STATE_PHASES: [Phase; 7] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// `fmi2GetFMUstate`: a new snapshot, or an update of the one given.
///
/// # Safety
/// `state` is valid for reading and writing one pointer, which is null or a
/// snapshot from this FMU; see `with_instance` (the private guard every export goes through).
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2GetFMUstate", |inst| {
            if let Err(s) = inst.require("fmi2GetFMUstate", &STATE_PHASES) {
                return s;
            }
            if state.is_null() {
                return inst.error("fmi2GetFMUstate: FMUstate is NULL");
            }
            let snap = Snapshot {
                guid: inst.guid.clone(),
                model: inst.model.clone(),
                phase: inst.phase,
                time: inst.time,
                start_time: inst.start_time,
            };
            let old = *state;
            if old.is_null() {
                *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
            } else {
                // SAFETY: a non-null state is one we made for this FMU type.
                let existing = &mut *(old as *mut Snapshot<M>);
                *existing = snap;
            }
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `state` is null or a snapshot from this FMU type; see `with_instance` (the private guard every export goes through).
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SetFMUstate", |inst| {
            if let Err(s) = inst.require("fmi2SetFMUstate", &STATE_PHASES) {
                return s;
            }
            if state.is_null() {
                return inst.error("fmi2SetFMUstate: FMUstate is NULL");
            }
            // SAFETY: non-null states passed to us are our snapshots.
            let snap = &*(state as *const Snapshot<M>);
            if snap.guid != inst.guid {
                return inst
                    .error("fmi2SetFMUstate: the state belongs to an FMU with another GUID");
            }
            inst.model = snap.model.clone();
            inst.phase = snap.phase;
            inst.time = snap.time;
            inst.accepted_time = snap.time;
            inst.start_time = snap.start_time;
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or our snapshot; see `with_instance` (the private guard every export goes through).
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2FreeFMUstate", |_inst| {
            if !state.is_null() && !(*state).is_null() {
                // SAFETY: made by Box::into_raw in get_fmu_state or
                // de_serialize_fmu_state, and given up by the master here.
                drop(Box::from_raw(*state as *mut Snapshot<M>));
                *state = std::ptr::null_mut();
            }
            fmi2Status::fmi2OK
        })
    }
}

fn serialize_snapshot<M: Model>(s: &Snapshot<M>) -> Vec<u8> {
    let mut out = Vec::with_capacity(64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(s.guid.len() as u32).to_le_bytes());
    out.extend_from_slice(s.guid.as_bytes());
    out.push(s.phase.code());
    out.extend_from_slice(&s.time.to_le_bytes());
    out.extend_from_slice(&s.start_time.to_le_bytes());
    s.model.serialize(&mut out);
    out
}

/// `fmi2SerializedFMUstateSize`.
///
/// # Safety
/// `state` is our snapshot; `size` is valid for one write.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SerializedFMUstateSize", |inst| {
            if state.is_null() || size.is_null() {
                return inst.error("fmi2SerializedFMUstateSize: FMUstate or size is NULL");
            }
            // SAFETY: our snapshot by contract.
            *size = serialize_snapshot(&*(state as *const Snapshot<M>)).len();
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2SerializeFMUstate`.
///
/// # Safety
/// `state` is our snapshot; `bytes` has room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2SerializeFMUstate", |inst| {
            if state.is_null() || bytes.is_null() {
                return inst.error("fmi2SerializeFMUstate: FMUstate or serializedState is NULL");
            }
            // SAFETY: our snapshot by contract.
            let data = serialize_snapshot(&*(state as *const Snapshot<M>));
            if data.len() > size {
                return inst.error(&format!(
                    "fmi2SerializeFMUstate: the buffer holds {size} bytes but the state needs {}",
                    data.len()
                ));
            }
            // SAFETY: `bytes` has at least `size >= data.len()` bytes.
            std::ptr::copy_nonoverlapping(data.as_ptr(), bytes as *mut u8, data.len());
            fmi2Status::fmi2OK
        })
    }
}

/// `fmi2DeSerializeFMUstate`.
///
/// # Safety
/// `bytes` has `size` readable bytes; `state` is valid for one write.
pub unsafe fn de_serialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with_instance::<M>(c, "fmi2DeSerializeFMUstate", |inst| {
            if bytes.is_null() || state.is_null() {
                return inst.error("fmi2DeSerializeFMUstate: serializedState or FMUstate is NULL");
            }
            // SAFETY: `size` readable bytes by contract.
            let data = std::slice::from_raw_parts(bytes as *const u8, size);
            match parse_snapshot::<M>(&inst.model, data) {
                // Bytes are not a snapshot we took: the phase they name
                // must be one this instance's interface can be in and a
                // state can be taken in (the fuzzer restored "fatal" into a
                // Co-Simulation instance, leaving it dead without a Fatal).
                Ok(snap) if snap.guid == inst.guid && !restorable(snap.phase, inst.model_exchange) => {
                    inst.error(&format!(
                        "fmi2DeSerializeFMUstate: the state is in the {} phase, which a {} instance cannot be restored to",
                        snap.phase.name(),
                        if inst.model_exchange { "Model Exchange" } else { "Co-Simulation" }
                    ))
                }
                Ok(snap) if snap.guid == inst.guid && !(snap.time.is_finite() && snap.start_time.is_finite()) => {
                    inst.error("fmi2DeSerializeFMUstate: the state's time is not a finite number")
                }
                Ok(snap) if snap.guid == inst.guid => {
                    *state = Box::into_raw(Box::new(snap)) as fmi2FMUstate;
                    fmi2Status::fmi2OK
                }
                Ok(_) => inst.error(
                    "fmi2DeSerializeFMUstate: the state belongs to an FMU with another GUID",
                ),
                Err(e) => inst.error(&format!("fmi2DeSerializeFMUstate: {e}")),
            }
        })
    }
}

/// Whether a deserialised state's phase is one an instance of this
/// interface can take a state in.
fn restorable(phase: Phase, model_exchange: bool) -> bool {
    STATE_PHASES.contains(&phase)
        && match phase {
            Phase::StepComplete => !model_exchange,
            Phase::EventMode | Phase::ContinuousTimeMode => model_exchange,
            _ => true,
        }
}

fn parse_snapshot<M: Model>(template: &M, data: &[u8]) -> Result<Snapshot<M>, String> {
    let short = || "the serialized state is truncated".to_string();
    if data.len() < MAGIC.len() + 4 || &data[..MAGIC.len()] != MAGIC {
        return Err("the bytes are not a serialized state of this FMU".to_string());
    }
    let mut pos = MAGIC.len();
    let len = u32::from_le_bytes(data[pos..pos + 4].try_into().map_err(|_| short())?) as usize;
    pos += 4;
    let guid = std::str::from_utf8(data.get(pos..pos + len).ok_or_else(short)?)
        .map_err(|_| "bad GUID in the serialized state".to_string())?
        .to_string();
    pos += len;
    let phase = Phase::from_code(*data.get(pos).ok_or_else(short)?)
        .ok_or("bad state code in the serialized state")?;
    pos += 1;
    let f = |p: usize| -> Result<f64, String> {
        Ok(f64::from_le_bytes(
            data.get(p..p + 8)
                .ok_or_else(short)?
                .try_into()
                .map_err(|_| short())?,
        ))
    };
    let time = f(pos)?;
    let start_time = f(pos + 8)?;
    pos += 16;
    let model = template.deserialize(&data[pos..])?;
    Ok(Snapshot {
        guid,
        model,
        phase,
        time,
        start_time,
    })
}
