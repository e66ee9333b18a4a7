//! FMI 2.0 FMU states: the six calls over the neutral snapshots of
//! [`crate::snapshot`].

use fmi2::types::*;

use super::with;
use crate::model::Model;
use crate::snapshot::free_state;

/// `fmi2GetFMUstate`: a new snapshot, or an update of the one given.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or a snapshot from this FMU; `c` is null or a live instance of this layer's.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.get_state(F, state)) }
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `state` is null or a snapshot from this FMU type; `c` is null or a live instance of this layer's.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.set_state(F, state)) }
}

/// `fmi2FreeFMUstate`.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or our snapshot; `c` is null or a live instance of this layer's.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, "fmi2FreeFMUstate", |_| {
            free_state::<M>(state);
            crate::instance::Status::Ok
        })
    }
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
    const F: &str = "fmi2SerializedFMUstateSize";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if state.is_null() || size.is_null() {
                return inst.error(&format!("{F}: FMUstate or size is NULL"));
            }
            match inst.serialized(F, state) {
                Ok(data) => {
                    *size = data.len();
                    crate::instance::Status::Ok
                }
                Err(s) => s,
            }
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
    const F: &str = "fmi2SerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if state.is_null() || bytes.is_null() {
                return inst.error(&format!("{F}: FMUstate or serializedState is NULL"));
            }
            crate::snapshot::copy_out(inst, F, state, bytes as *mut u8, size)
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
    const F: &str = "fmi2DeSerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if bytes.is_null() || state.is_null() {
                return inst.error(&format!("{F}: serializedState or FMUstate is NULL"));
            }
            // SAFETY: `size` readable bytes by contract.
            let data = std::slice::from_raw_parts(bytes as *const u8, size);
            inst.deserialize_state(F, data, state)
        })
    }
}
