//! FMU states: snapshots of the model with the framework's phase and
//! time, and their serialized form (a tag, the GUID, then the model's
//! bytes), checked on restore. Both standards have the same six calls on
//! opaque pointers; a state taken through one can be restored through the
//! other, since the bytes name the GUID and not the standard.

use std::ffi::c_void;

use crate::instance::{Instance, Phase, Standard, Status};
use crate::model::Model;

/// A saved FMU state.
pub(crate) struct Snapshot<M: Model> {
    guid: String,
    model: M,
    phase: Phase,
    time: f64,
    start_time: f64,
}

/// A tag at the start of every serialized state.
const MAGIC: &[u8; 8] = b"DFCFMU2\0";

/// A state may be taken and restored in every phase but the fatal one
/// (and error, where the state may be inconsistent but reading it is
/// harmless).
const STATE_PHASES: [Phase; 7] = [
    Phase::Instantiated,
    Phase::InitializationMode,
    Phase::StepComplete,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// The standard's name of the state argument, for messages.
fn state_arg(std: Standard) -> &'static str {
    match std {
        Standard::Fmi2 => "FMUstate",
        Standard::Fmi3 => "FMUState",
    }
}

impl<M: Model> Instance<M> {
    /// A new snapshot into `*state`, or an update of the one there.
    ///
    /// # Safety
    /// `state` is null or valid for reading and writing one pointer, which
    /// is null or a snapshot of this model type.
    pub(crate) unsafe fn get_state(&mut self, function: &str, state: *mut *mut c_void) -> Status {
        if let Err(s) = self.require(function, &STATE_PHASES) {
            return s;
        }
        if state.is_null() {
            return self.error(&format!("{function}: {} is NULL", state_arg(self.std)));
        }
        let snap = Snapshot {
            guid: self.guid.clone(),
            model: self.model.clone(),
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
        };
        // SAFETY: valid for reading and writing one pointer by contract.
        let old = unsafe { *state };
        if old.is_null() {
            // SAFETY: as above.
            unsafe { *state = Box::into_raw(Box::new(snap)) as *mut c_void };
        } else {
            // SAFETY: a non-null state is one we made for this model type.
            let existing = unsafe { &mut *(old as *mut Snapshot<M>) };
            *existing = snap;
        }
        Status::Ok
    }

    /// Restores a snapshot.
    ///
    /// # Safety
    /// `state` is null or a snapshot of this model type.
    pub(crate) unsafe fn set_state(&mut self, function: &str, state: *mut c_void) -> Status {
        if let Err(s) = self.require(function, &STATE_PHASES) {
            return s;
        }
        if state.is_null() {
            return self.error(&format!("{function}: {} is NULL", state_arg(self.std)));
        }
        // SAFETY: non-null states passed to us are our snapshots.
        let snap = unsafe { &*(state as *const Snapshot<M>) };
        if snap.guid != self.guid {
            return self.error(&format!(
                "{function}: the state belongs to an FMU with another GUID"
            ));
        }
        // A Co-Simulation state must not put a Model Exchange instance in
        // a Co-Simulation phase, nor the other way round.
        if !self.restorable(snap.phase) {
            return self.unrestorable(function, snap.phase);
        }
        self.model = snap.model.clone();
        self.phase = snap.phase;
        self.time = snap.time;
        self.accepted_time = snap.time;
        self.start_time = snap.start_time;
        Status::Ok
    }

    /// The serialized form of a snapshot, or the error naming what is
    /// missing.
    ///
    /// # Safety
    /// `state` is null or a snapshot of this model type.
    pub(crate) unsafe fn serialized(
        &self,
        function: &str,
        state: *mut c_void,
    ) -> Result<Vec<u8>, Status> {
        if state.is_null() {
            return Err(self.error(&format!("{function}: {} is NULL", state_arg(self.std))));
        }
        // SAFETY: our snapshot by contract.
        Ok(serialize_snapshot(unsafe {
            &*(state as *const Snapshot<M>)
        }))
    }

    /// Writes a new snapshot read from `data` into `*state`.
    ///
    /// # Safety
    /// `state` is valid for one write.
    pub(crate) unsafe fn deserialize_state(
        &self,
        function: &str,
        data: &[u8],
        state: *mut *mut c_void,
    ) -> Status {
        match parse_snapshot::<M>(&self.model, data) {
            // Bytes are not a snapshot we took: the phase they name must
            // be one this instance's interface can be in and a state can be
            // taken in (the fuzzer restored "fatal" into a Co-Simulation
            // instance, leaving it dead without a Fatal).
            Ok(snap) if snap.guid == self.guid && !self.restorable(snap.phase) => {
                self.unrestorable(function, snap.phase)
            }
            Ok(snap)
                if snap.guid == self.guid
                    && !(snap.time.is_finite() && snap.start_time.is_finite()) =>
            {
                self.error(&format!(
                    "{function}: the state's time is not a finite number"
                ))
            }
            Ok(snap) if snap.guid == self.guid => {
                // SAFETY: valid for one write by contract.
                unsafe { *state = Box::into_raw(Box::new(snap)) as *mut c_void };
                Status::Ok
            }
            Ok(_) => self.error(&format!(
                "{function}: the state belongs to an FMU with another GUID"
            )),
            Err(e) => self.error(&format!("{function}: {e}")),
        }
    }

    /// The refusal of a state in `phase`, which this instance's interface
    /// cannot be in.
    fn unrestorable(&self, function: &str, phase: Phase) -> Status {
        let interface = if self.model_exchange {
            "Model Exchange"
        } else {
            "Co-Simulation"
        };
        self.error(&format!(
            "{function}: the state is in the {} phase, which a {interface} instance cannot be restored to",
            phase.name(self.std),
        ))
    }

    /// Whether a deserialised state's phase is one this instance's
    /// interface can take a state in.
    fn restorable(&self, phase: Phase) -> bool {
        STATE_PHASES.contains(&phase) && self.in_interface(phase)
    }
}

/// Frees a snapshot in `*state` and nulls the pointer.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or our snapshot, given up by the master with this call.
pub(crate) unsafe fn free_state<M: Model>(state: *mut *mut c_void) {
    // SAFETY: valid for reading and writing one pointer when non-null.
    unsafe {
        if !state.is_null() && !(*state).is_null() {
            // SAFETY: made by Box::into_raw in get_state or
            // deserialize_state, and given up by the master here.
            drop(Box::from_raw(*state as *mut Snapshot<M>));
            *state = std::ptr::null_mut();
        }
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

/// Writes the serialized snapshot into a buffer of `size` bytes, or the
/// error saying how many it needs.
///
/// # Safety
/// `state` is null or our snapshot; `bytes` has room for `size` bytes.
pub(crate) unsafe fn copy_out<M: Model>(
    inst: &Instance<M>,
    function: &str,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Status {
    // SAFETY: forwarded contract.
    let data = match unsafe { inst.serialized(function, state) } {
        Ok(d) => d,
        Err(s) => return s,
    };
    if data.len() > size {
        return inst.error(&format!(
            "{function}: the buffer holds {size} bytes but the state needs {}",
            data.len()
        ));
    }
    // SAFETY: `bytes` has at least `size >= data.len()` bytes.
    unsafe { std::ptr::copy_nonoverlapping(data.as_ptr(), bytes, data.len()) };
    Status::Ok
}
