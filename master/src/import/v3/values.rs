//! FMI 3.0's types and arrays behind the importer's four value classes.
//!
//! The importer reads and sets Reals, Integers, Booleans and Strings by
//! reference, as FMI 2.0 does. A scalar of an FMI 3.0 FMU whose reference
//! the description's `access` lists is an element of a variable of
//! another type or shape (`fmi2::description::access` has the table);
//! this module reaches it: it reads each variable a call touches once,
//! with its own function and all its values (`nValues`), and converts
//! each element to its class. A set converts each value to the
//! variable's type first, and refuses the whole call, leaving the FMU as
//! it was, when one does not fit (300 for an Int8, 1.5 for a UInt32,
//! text that is not a number for an Int64, odd hexadecimal for a Binary),
//! with a message naming the variable.
//!
//! FMI 3.0 sets an array whole. To set some elements, the others are
//! what the FMU holds: read back once Initialization Mode is entered, and
//! before that (when FMI 3.0 allows no get) the start values with every
//! set since instantiation, which is what the FMU holds then.
//!
//! A call with no such scalar never comes here: the adapters forward it
//! directly (array elements are numbered above the FMU's references, so
//! one comparison per reference tells), and our own FMUs' step costs
//! nothing more.

use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::ffi::{CStr, CString};

use fmi2::description::access::{hex, unhex, ValueType};
use fmi3::types::*;

use super::{Adapter, Fns};
use crate::import::LogRecord;

/// The values of one FMI 3.0 variable, in its own type (an enumeration's
/// as Int64).
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Values {
    F32(Vec<f32>),
    F64(Vec<f64>),
    I8(Vec<i8>),
    U8(Vec<u8>),
    I16(Vec<i16>),
    U16(Vec<u16>),
    I32(Vec<i32>),
    U32(Vec<u32>),
    I64(Vec<i64>),
    U64(Vec<u64>),
    Bool(Vec<fmi3Boolean>),
    Str(Vec<CString>),
    Bin(Vec<Vec<u8>>),
}

impl Values {
    /// `len` zeros (false, empty texts) of type `ty`.
    pub(crate) fn zeros(ty: ValueType, len: usize) -> Values {
        match ty {
            ValueType::Float32 => Values::F32(vec![0.0; len]),
            ValueType::Float64 => Values::F64(vec![0.0; len]),
            ValueType::Int8 => Values::I8(vec![0; len]),
            ValueType::UInt8 => Values::U8(vec![0; len]),
            ValueType::Int16 => Values::I16(vec![0; len]),
            ValueType::UInt16 => Values::U16(vec![0; len]),
            ValueType::Int32 => Values::I32(vec![0; len]),
            ValueType::UInt32 => Values::U32(vec![0; len]),
            ValueType::Int64 | ValueType::Enumeration => Values::I64(vec![0; len]),
            ValueType::UInt64 => Values::U64(vec![0; len]),
            ValueType::Boolean => Values::Bool(vec![fmi3False; len]),
            ValueType::String => Values::Str(vec![CString::default(); len]),
            ValueType::Binary => Values::Bin(vec![Vec::new(); len]),
        }
    }

    /// Element `i` as a Real (the types of class Real).
    fn real(&self, i: usize) -> f64 {
        match self {
            Values::F32(v) => f64::from(v[i]),
            Values::F64(v) => v[i],
            Values::U32(v) => f64::from(v[i]),
            _ => f64::NAN,
        }
    }

    /// Element `i` as an Integer (the types of class Integer; an
    /// enumeration's Int64 must fit).
    fn integer(&self, i: usize) -> Result<i32, String> {
        Ok(match self {
            Values::I8(v) => v[i].into(),
            Values::U8(v) => v[i].into(),
            Values::I16(v) => v[i].into(),
            Values::U16(v) => v[i].into(),
            Values::I32(v) => v[i],
            Values::I64(v) => i32::try_from(v[i]).map_err(|_| {
                format!(
                    "the FMU gave {}, beyond the 32-bit range of its items",
                    v[i]
                )
            })?,
            _ => 0,
        })
    }

    /// Element `i` as a Boolean.
    fn boolean(&self, i: usize) -> bool {
        matches!(self, Values::Bool(v) if v[i] != fmi3False)
    }

    /// Element `i` as text (the types of class String).
    fn text(&self, i: usize) -> CString {
        let digits = |s: String| CString::new(s).unwrap_or_default();
        match self {
            Values::Str(v) => v[i].clone(),
            Values::I64(v) => digits(v[i].to_string()),
            Values::U64(v) => digits(v[i].to_string()),
            Values::Bin(v) => digits(hex(&v[i])),
            _ => CString::default(),
        }
    }

    /// Sets element `i` from a Real, or says why it does not fit.
    fn set_real(&mut self, i: usize, x: f64) -> Result<(), String> {
        match self {
            Values::F64(v) => v[i] = x,
            Values::F32(v) => {
                let y = x as f32;
                if x.is_finite() && !y.is_finite() {
                    return Err(format!("{x:?} is beyond the range of Float32"));
                }
                v[i] = y;
            }
            Values::U32(v) => {
                if x.fract() != 0.0 || !(0.0..=f64::from(u32::MAX)).contains(&x) {
                    return Err(format!(
                        "{x:?} is not a value of UInt32 (0 to {})",
                        u32::MAX
                    ));
                }
                v[i] = x as u32;
            }
            _ => {}
        }
        Ok(())
    }

    /// Sets element `i` from an Integer, or says why it does not fit.
    fn set_integer(&mut self, i: usize, n: i32, ty: ValueType) -> Result<(), String> {
        let out_of_range = || {
            let (lo, hi) = ty.integer_range().unwrap_or((0, 0));
            format!("{n} is not a value of {} ({lo} to {hi})", ty.name())
        };
        match self {
            Values::I8(v) => v[i] = n.try_into().map_err(|_| out_of_range())?,
            Values::U8(v) => v[i] = n.try_into().map_err(|_| out_of_range())?,
            Values::I16(v) => v[i] = n.try_into().map_err(|_| out_of_range())?,
            Values::U16(v) => v[i] = n.try_into().map_err(|_| out_of_range())?,
            Values::I32(v) => v[i] = n,
            Values::I64(v) => v[i] = n.into(),
            _ => {}
        }
        Ok(())
    }

    /// Sets element `i` from a Boolean.
    fn set_boolean(&mut self, i: usize, b: bool) {
        if let Values::Bool(v) = self {
            v[i] = b as fmi3Boolean;
        }
    }

    /// Sets element `i` from text, or says why it does not fit.
    fn set_text(&mut self, i: usize, t: &CStr) -> Result<(), String> {
        let text = t.to_string_lossy();
        match self {
            Values::Str(v) => v[i] = t.to_owned(),
            Values::I64(v) => {
                v[i] = text.trim().parse().map_err(|_| {
                    format!(
                        "\"{text}\" is not a value of Int64 ({} to {})",
                        i64::MIN,
                        i64::MAX
                    )
                })?
            }
            Values::U64(v) => {
                v[i] = text.trim().parse().map_err(|_| {
                    format!("\"{text}\" is not a value of UInt64 (0 to {})", u64::MAX)
                })?
            }
            Values::Bin(v) => v[i] = unhex(text.trim())?,
            _ => {}
        }
        Ok(())
    }

    fn len(&self) -> usize {
        match self {
            Values::F32(v) => v.len(),
            Values::F64(v) => v.len(),
            Values::I8(v) => v.len(),
            Values::U8(v) => v.len(),
            Values::I16(v) => v.len(),
            Values::U16(v) => v.len(),
            Values::I32(v) => v.len(),
            Values::U32(v) => v.len(),
            Values::I64(v) => v.len(),
            Values::U64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Str(v) => v.len(),
            Values::Bin(v) => v.len(),
        }
    }
}

/// The FMI 3.0 getter's and setter's names of a type, for errors.
pub(crate) fn function_names(ty: ValueType) -> (&'static str, &'static str) {
    match ty {
        ValueType::Float32 => ("fmi3GetFloat32", "fmi3SetFloat32"),
        ValueType::Float64 => ("fmi3GetFloat64", "fmi3SetFloat64"),
        ValueType::Int8 => ("fmi3GetInt8", "fmi3SetInt8"),
        ValueType::UInt8 => ("fmi3GetUInt8", "fmi3SetUInt8"),
        ValueType::Int16 => ("fmi3GetInt16", "fmi3SetInt16"),
        ValueType::UInt16 => ("fmi3GetUInt16", "fmi3SetUInt16"),
        ValueType::Int32 => ("fmi3GetInt32", "fmi3SetInt32"),
        ValueType::UInt32 => ("fmi3GetUInt32", "fmi3SetUInt32"),
        ValueType::Int64 | ValueType::Enumeration => ("fmi3GetInt64", "fmi3SetInt64"),
        ValueType::UInt64 => ("fmi3GetUInt64", "fmi3SetUInt64"),
        ValueType::Boolean => ("fmi3GetBoolean", "fmi3SetBoolean"),
        ValueType::String => ("fmi3GetString", "fmi3SetString"),
        ValueType::Binary => ("fmi3GetBinary", "fmi3SetBinary"),
    }
}

/// Reads all `len` values of the variable `vr` of type `ty`.
fn get(f: &Fns, c: fmi3Instance, ty: ValueType, vr: u32, len: usize) -> (fmi3Status, Values) {
    let mut out = Values::zeros(ty, len);
    let r = &vr as *const u32;
    macro_rules! call {
        ($field:ident, $v:expr) => {
            // SAFETY: one reference, and `len` writable values of the
            // variable's type, as the getter asks.
            unsafe { (f.$field)(c, r, 1, $v.as_mut_ptr(), len) }
        };
    }
    let s = match &mut out {
        Values::F32(v) => call!(get_float32, v),
        Values::F64(v) => call!(get_float64, v),
        Values::I8(v) => call!(get_int8, v),
        Values::U8(v) => call!(get_uint8, v),
        Values::I16(v) => call!(get_int16, v),
        Values::U16(v) => call!(get_uint16, v),
        Values::I32(v) => call!(get_int32, v),
        Values::U32(v) => call!(get_uint32, v),
        Values::I64(v) => call!(get_int64, v),
        Values::U64(v) => call!(get_uint64, v),
        Values::Bool(v) => call!(get_boolean, v),
        Values::Str(v) => {
            let mut ptrs: Vec<fmi3String> = vec![std::ptr::null(); len];
            let s = call!(get_string, ptrs);
            if s.0 <= fmi3Status::fmi3Warning.0 {
                for (slot, p) in v.iter_mut().zip(&ptrs) {
                    if !p.is_null() {
                        // SAFETY: the FMU gave NUL-terminated strings,
                        // valid until its next call; copied now.
                        *slot = unsafe { CStr::from_ptr(*p) }.to_owned();
                    }
                }
            }
            s
        }
        Values::Bin(v) => {
            let mut sizes = vec![0usize; len];
            let mut ptrs: Vec<fmi3Binary> = vec![std::ptr::null(); len];
            // SAFETY: one reference, `len` sizes and pointers to write.
            let s = unsafe { (f.get_binary)(c, r, 1, sizes.as_mut_ptr(), ptrs.as_mut_ptr(), len) };
            if s.0 <= fmi3Status::fmi3Warning.0 {
                for ((slot, p), n) in v.iter_mut().zip(&ptrs).zip(&sizes) {
                    if !p.is_null() {
                        // SAFETY: the FMU gave `n` readable bytes, valid
                        // until its next call; copied now.
                        *slot = unsafe { std::slice::from_raw_parts(*p, *n) }.to_vec();
                    }
                }
            }
            s
        }
    };
    (s, out)
}

/// Sets all values of the variable `vr` to `values`.
fn set(f: &Fns, c: fmi3Instance, vr: u32, values: &Values) -> fmi3Status {
    let r = &vr as *const u32;
    let len = values.len();
    macro_rules! call {
        ($field:ident, $v:expr) => {
            // SAFETY: one reference and `len` values of its type.
            unsafe { (f.$field)(c, r, 1, $v.as_ptr(), len) }
        };
    }
    match values {
        Values::F32(v) => call!(set_float32, v),
        Values::F64(v) => call!(set_float64, v),
        Values::I8(v) => call!(set_int8, v),
        Values::U8(v) => call!(set_uint8, v),
        Values::I16(v) => call!(set_int16, v),
        Values::U16(v) => call!(set_uint16, v),
        Values::I32(v) => call!(set_int32, v),
        Values::U32(v) => call!(set_uint32, v),
        Values::I64(v) => call!(set_int64, v),
        Values::U64(v) => call!(set_uint64, v),
        Values::Bool(v) => call!(set_boolean, v),
        Values::Str(v) => {
            let ptrs: Vec<fmi3String> = v.iter().map(|s| s.as_ptr()).collect();
            call!(set_string, ptrs)
        }
        Values::Bin(v) => {
            let sizes: Vec<usize> = v.iter().map(Vec::len).collect();
            let ptrs: Vec<fmi3Binary> = v.iter().map(|b| b.as_ptr()).collect();
            // SAFETY: one reference, `len` sizes and byte pointers alive
            // across the call.
            unsafe { (f.set_binary)(c, r, 1, sizes.as_ptr(), ptrs.as_ptr(), len) }
        }
    }
}

/// Where a scalar of the call lives: its element's place, or the
/// variable of its reference read with the class's direct type.
#[derive(Debug, Clone, Copy)]
struct Place {
    ty: ValueType,
    vr: u32,
    index: usize,
    len: usize,
}

fn place(a: &Adapter, r: u32, direct: ValueType) -> Place {
    match a.setup.access.get(r) {
        Some(e) => Place {
            ty: e.ty,
            vr: e.vr,
            index: e.index,
            len: e.len,
        },
        None => Place {
            ty: direct,
            vr: r,
            index: 0,
            len: 1,
        },
    }
}

impl Adapter {
    /// Reports an error of the adapter itself (a value that does not fit,
    /// an FMU that breaks the protocol): logged, and `function` named in
    /// the importer's error.
    pub(super) fn refuse(&mut self, function: &'static str, message: String) -> fmi3Status {
        self.failed = Some(function);
        if !self.sink.is_null() {
            // SAFETY: the sink outlives the instance (see `instantiate`).
            unsafe { &*self.sink }.record(LogRecord {
                status: fmi2::types::fmi2Status::fmi2Error,
                category: "importer".to_string(),
                message,
            });
        }
        fmi3Status::fmi3Error
    }

    /// Reads the scalars `refs` of one class: each variable they touch
    /// once, each element handed to `put(position in the call, values,
    /// index)`; the worst status.
    pub(super) fn read_each(
        &mut self,
        refs: &[u32],
        direct: ValueType,
        mut put: impl FnMut(usize, &Values, usize) -> Result<(), String>,
    ) -> fmi3Status {
        let mut worst = fmi3Status::fmi3OK;
        let mut read: HashMap<u32, Values> = HashMap::new();
        for (k, &r) in refs.iter().enumerate() {
            let e = place(self, r, direct);
            let values = match read.entry(e.vr) {
                Entry::Occupied(o) => o.into_mut(),
                Entry::Vacant(slot) => {
                    let (s, values) = get(&self.f, self.c, e.ty, e.vr, e.len);
                    if s.0 > fmi3Status::fmi3Warning.0 {
                        self.failed = Some(function_names(e.ty).0);
                        return s;
                    }
                    worst = fmi3Status(worst.0.max(s.0));
                    slot.insert(values)
                }
            };
            if let Err(why) = put(k, values, e.index) {
                let name = self.named(r, e);
                return self.refuse(function_names(e.ty).0, format!("{name}: {why}"));
            }
        }
        worst
    }

    /// Sets the scalars `refs` of one class: each variable they touch
    /// once, its values made by `take(position in the call, values,
    /// index)` on what it holds; nothing is set when one does not fit.
    pub(super) fn write_each(
        &mut self,
        refs: &[u32],
        direct: ValueType,
        mut take: impl FnMut(usize, &mut Values, usize, ValueType) -> Result<(), String>,
    ) -> fmi3Status {
        // The variables in the order the call first names them, each
        // with its values.
        let mut updated: Vec<(Place, Values)> = Vec::new();
        let mut slot_of: HashMap<u32, usize> = HashMap::new();
        for (k, &r) in refs.iter().enumerate() {
            let e = place(self, r, direct);
            let slot = match slot_of.entry(e.vr) {
                Entry::Occupied(o) => *o.get(),
                Entry::Vacant(v) => {
                    let current = if e.len == 1 {
                        Values::zeros(e.ty, 1)
                    } else if self.initialized {
                        let (s, values) = get(&self.f, self.c, e.ty, e.vr, e.len);
                        if s.0 > fmi3Status::fmi3Warning.0 {
                            self.failed = Some(function_names(e.ty).0);
                            return s;
                        }
                        values
                    } else {
                        // What was set since instantiation, else the starts.
                        self.shadow
                            .get(&e.vr)
                            .or_else(|| self.setup.starts.get(&e.vr))
                            .cloned()
                            .unwrap_or_else(|| Values::zeros(e.ty, e.len))
                    };
                    updated.push((e, current));
                    *v.insert(updated.len() - 1)
                }
            };
            if let Err(why) = take(k, &mut updated[slot].1, e.index, e.ty) {
                let name = self.named(r, e);
                return self.refuse(function_names(e.ty).1, format!("{name}: {why}"));
            }
        }
        let mut worst = fmi3Status::fmi3OK;
        for (e, values) in updated {
            let s = set(&self.f, self.c, e.vr, &values);
            if s.0 > fmi3Status::fmi3Warning.0 {
                self.failed = Some(function_names(e.ty).1);
                return s;
            }
            worst = fmi3Status(worst.0.max(s.0));
            if e.len > 1 && !self.initialized {
                self.shadow.insert(e.vr, values);
            }
        }
        worst
    }

    /// How a message names the variable of the scalar `r` at `e`: by its
    /// name when the description's access table has it, by reference
    /// otherwise.
    fn named(&self, r: u32, e: Place) -> String {
        match self.setup.access.get(r) {
            Some(element) => format!("{} '{}'", element.ty.name(), element.variable),
            None => format!("{} value reference {}", e.ty.name(), e.vr),
        }
    }
}

/// Reads Reals.
pub(super) fn get_real(a: &mut Adapter, refs: &[u32], out: &mut [f64]) -> fmi3Status {
    a.read_each(refs, ValueType::Float64, |k, v, i| {
        out[k] = v.real(i);
        Ok(())
    })
}

/// Sets Reals.
pub(super) fn set_real(a: &mut Adapter, refs: &[u32], values: &[f64]) -> fmi3Status {
    a.write_each(refs, ValueType::Float64, |k, v, i, _| {
        v.set_real(i, values[k])
    })
}

/// Reads Integers.
pub(super) fn get_integer(a: &mut Adapter, refs: &[u32], out: &mut [i32]) -> fmi3Status {
    a.read_each(refs, ValueType::Int32, |k, v, i| {
        out[k] = v.integer(i)?;
        Ok(())
    })
}

/// Sets Integers.
pub(super) fn set_integer(a: &mut Adapter, refs: &[u32], values: &[i32]) -> fmi3Status {
    a.write_each(refs, ValueType::Int32, |k, v, i, ty| {
        v.set_integer(i, values[k], ty)
    })
}

/// Reads Booleans.
pub(super) fn get_boolean(a: &mut Adapter, refs: &[u32], out: &mut [bool]) -> fmi3Status {
    a.read_each(refs, ValueType::Boolean, |k, v, i| {
        out[k] = v.boolean(i);
        Ok(())
    })
}

/// Sets Booleans.
pub(super) fn set_boolean(a: &mut Adapter, refs: &[u32], values: &[bool]) -> fmi3Status {
    a.write_each(refs, ValueType::Boolean, |k, v, i, _| {
        v.set_boolean(i, values[k]);
        Ok(())
    })
}

/// Reads Strings into the adapter's texts, valid until its next call.
pub(super) fn get_string(a: &mut Adapter, refs: &[u32]) -> (fmi3Status, Vec<CString>) {
    let mut texts = vec![CString::default(); refs.len()];
    let s = a.read_each(refs, ValueType::String, |k, v, i| {
        texts[k] = v.text(i);
        Ok(())
    });
    (s, texts)
}

/// Sets Strings.
pub(super) fn set_string(a: &mut Adapter, refs: &[u32], values: &[&CStr]) -> fmi3Status {
    a.write_each(refs, ValueType::String, |k, v, i, _| {
        v.set_text(i, values[k])
    })
}

/// The start values of every array a description declares, in each
/// variable's type: what an FMU holds before its first set.
pub(crate) fn array_starts(d: &fmi2::ModelDescription) -> HashMap<u32, Values> {
    use fmi2::description::VariableKind;
    let mut starts: HashMap<u32, Values> = HashMap::new();
    for v in &d.model_variables {
        let Some(e) = d.access.get(v.value_reference).filter(|e| e.len > 1) else {
            continue;
        };
        let values = starts
            .entry(e.vr)
            .or_insert_with(|| Values::zeros(e.ty, e.len));
        // The reader checked every start against its type: none fails.
        let _ = match &v.kind {
            VariableKind::Real { start: Some(x), .. } => values.set_real(e.index, *x),
            VariableKind::Integer { start: Some(n), .. }
            | VariableKind::Enumeration { start: Some(n), .. } => {
                values.set_integer(e.index, *n, e.ty)
            }
            VariableKind::Boolean { start: Some(b), .. } => {
                values.set_boolean(e.index, *b);
                Ok(())
            }
            VariableKind::String { start: Some(t), .. } => {
                let t = CString::new(t.as_str()).unwrap_or_default();
                values.set_text(e.index, &t)
            }
            _ => Ok(()),
        };
    }
    starts
}
