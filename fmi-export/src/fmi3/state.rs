//! FMI 3.0 FMU states: the six calls over the neutral snapshots (FMI 3.0
//! renames them and takes bytes as `fmi3Byte`; the rest is FMI 2.0's).

use ::fmi3::types::*;

use super::with;
use crate::instance::Status;
use crate::model::Model;
use crate::snapshot::{copy_out, free_state};

/// `fmi3GetFMUState`.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or a snapshot from this FMU; `c` is null or a live instance of this layer's.
pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.get_state(F, state)) }
}

/// `fmi3SetFMUState`.
///
/// # Safety
/// `state` is null or a snapshot from this FMU type; `c` is null or a live instance of this layer's.
pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
    // SAFETY: forwarded contract.
    unsafe { with::<M>(c, F, |inst| inst.set_state(F, state)) }
}

/// `fmi3FreeFMUState`.
///
/// # Safety
/// `state` is null or valid for reading and writing one pointer, which is
/// null or our snapshot; `c` is null or a live instance of this layer's.
pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, "fmi3FreeFMUState", |_| {
            free_state::<M>(state);
            Status::Ok
        })
    }
}

/// `fmi3SerializedFMUStateSize`.
///
/// # Safety
/// `state` is our snapshot; `size` is valid for one write.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if state.is_null() || size.is_null() {
                return inst.error(&format!("{F}: FMUState or size is NULL"));
            }
            match inst.serialized(F, state) {
                Ok(data) => {
                    *size = data.len();
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    }
}

/// `fmi3SerializeFMUState`.
///
/// # Safety
/// `state` is our snapshot; `bytes` has room for `size` bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if state.is_null() || bytes.is_null() {
                return inst.error(&format!("{F}: FMUState or serializedState is NULL"));
            }
            copy_out(inst, F, state, bytes, size)
        })
    }
}

/// `fmi3DeserializeFMUState`.
///
/// # Safety
/// `bytes` has `size` readable bytes; `state` is valid for one write.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    // SAFETY: forwarded contract.
    unsafe {
        with::<M>(c, F, |inst| {
            if bytes.is_null() || state.is_null() {
                return inst.error(&format!("{F}: serializedState or FMUState is NULL"));
            }
            // SAFETY: `size` readable bytes by contract.
            let data = std::slice::from_raw_parts(bytes, size);
            inst.deserialize_state(F, data, state)
        })
    }
}
