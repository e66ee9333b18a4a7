//! A compact binary form of a [`ModelDescription`], so that a master which
//! has read and checked a description once can keep it beside the unpacked
//! FMU and load it again without parsing XML (the unpack cache of
//! `master` does; reading the five descriptions of the case study was a
//! third of a one-step run's instructions).
//!
//! # Format
//!
//! Little-endian, no padding: integers at their width, `f64` as its bits
//! (so that every value, NaN payloads and signed zeros included, comes
//! back bit for bit), a string or list as a `u32` length and its items, an
//! `Option` as a byte 0 or 1 and the value, an enumeration as its
//! variant's index in one byte. [`encode`] adds a header: [`MAGIC`],
//! [`format()`] and a 64-bit checksum of the body.
//!
//! # Invariants
//!
//! - `decode(&encode(d)) == Some(d)` for every description (tested on
//!   every kind of variable and on the descriptions the FMUs write).
//! - [`decode`] never panics and never allocates beyond what its input
//!   can hold: a length is refused when fewer bytes remain than its items
//!   need, and anything damaged (a checksum, a tag, a length, a string not
//!   UTF-8, bytes left over) gives `None`, never a different description.
//! - Every field of every type is written: the impls are made by macros
//!   that destructure each struct exhaustively and name each field's type,
//!   so a field added, removed or retyped fails to compile until the codec
//!   says what to do with it, and [`SHAPE`] (the text of all those
//!   declarations, part of [`format()`]'s checksum) changes with it.

use super::access::{Access, Class, Element, ValueType};
use super::clocks::{Clock, Clocked, Clocks, IntervalVariability, Timing};
use super::*;

/// The first bytes of an encoded description.
pub const MAGIC: &[u8; 8] = b"dfcmd\0\0\x01";

/// Writes values; see the module's note for the layout.
pub struct Writer {
    out: Vec<u8>,
}

/// Reads what [`Writer`] wrote, refusing anything else.
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.pos.checked_add(n)?;
        let s = self.bytes.get(self.pos..end)?;
        self.pos = end;
        Some(s)
    }

    fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take(N)?.try_into().ok()
    }

    /// A length of items each at least `min` bytes long, refused when
    /// the rest of the input cannot hold them.
    fn len(&mut self, min: usize) -> Option<usize> {
        let n = u32::from_le_bytes(self.array()?) as usize;
        (n.checked_mul(min.max(1))? <= self.bytes.len() - self.pos).then_some(n)
    }
}

/// A value with a binary form.
pub trait Codec: Sized {
    /// The fewest bytes the value takes (for bounding list lengths).
    const MIN: usize;
    /// Appends the value.
    fn put(&self, w: &mut Writer);
    /// Reads a value; `None` for input this cannot have written.
    fn get(r: &mut Reader) -> Option<Self>;
}

macro_rules! number {
    ($($t:ty),*) => {$(
        impl Codec for $t {
            const MIN: usize = std::mem::size_of::<$t>();
            fn put(&self, w: &mut Writer) {
                w.out.extend_from_slice(&self.to_le_bytes());
            }
            fn get(r: &mut Reader) -> Option<Self> {
                Some(<$t>::from_le_bytes(r.array()?))
            }
        }
    )*};
}
number!(u16, u32, u64, i32);

impl Codec for usize {
    const MIN: usize = 8;
    fn put(&self, w: &mut Writer) {
        (*self as u64).put(w);
    }
    fn get(r: &mut Reader) -> Option<Self> {
        usize::try_from(u64::get(r)?).ok()
    }
}

impl Codec for f64 {
    const MIN: usize = 8;
    fn put(&self, w: &mut Writer) {
        self.to_bits().put(w);
    }
    fn get(r: &mut Reader) -> Option<Self> {
        Some(f64::from_bits(u64::get(r)?))
    }
}

impl Codec for bool {
    const MIN: usize = 1;
    fn put(&self, w: &mut Writer) {
        w.out.push(u8::from(*self));
    }
    fn get(r: &mut Reader) -> Option<Self> {
        match r.take(1)?[0] {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        }
    }
}

impl Codec for String {
    const MIN: usize = 4;
    fn put(&self, w: &mut Writer) {
        (self.len() as u32).put(w);
        w.out.extend_from_slice(self.as_bytes());
    }
    fn get(r: &mut Reader) -> Option<Self> {
        let n = r.len(1)?;
        std::str::from_utf8(r.take(n)?).ok().map(str::to_string)
    }
}

impl<T: Codec> Codec for Option<T> {
    const MIN: usize = 1;
    fn put(&self, w: &mut Writer) {
        match self {
            None => w.out.push(0),
            Some(v) => {
                w.out.push(1);
                v.put(w);
            }
        }
    }
    fn get(r: &mut Reader) -> Option<Self> {
        match r.take(1)?[0] {
            0 => Some(None),
            1 => T::get(r).map(Some),
            _ => None,
        }
    }
}

impl<T: Codec> Codec for Vec<T> {
    const MIN: usize = 4;
    fn put(&self, w: &mut Writer) {
        (self.len() as u32).put(w);
        for v in self {
            v.put(w);
        }
    }
    fn get(r: &mut Reader) -> Option<Self> {
        let n = r.len(T::MIN)?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(T::get(r)?);
        }
        Some(v)
    }
}

impl<T: Codec + Copy + Default, const N: usize> Codec for [T; N] {
    const MIN: usize = N * T::MIN;
    fn put(&self, w: &mut Writer) {
        for v in self {
            v.put(w);
        }
    }
    fn get(r: &mut Reader) -> Option<Self> {
        let mut a = [T::default(); N];
        for v in &mut a {
            *v = T::get(r)?;
        }
        Some(a)
    }
}

impl<A: Codec, B: Codec, C: Codec> Codec for (A, B, C) {
    const MIN: usize = A::MIN + B::MIN + C::MIN;
    fn put(&self, w: &mut Writer) {
        self.0.put(w);
        self.1.put(w);
        self.2.put(w);
    }
    fn get(r: &mut Reader) -> Option<Self> {
        Some((A::get(r)?, B::get(r)?, C::get(r)?))
    }
}

/// A struct, field by field. The destructuring is exhaustive and each
/// field's type is checked against the one named, so the list cannot
/// fall behind the struct. `$shape` collects the declaration's text.
macro_rules! record {
    ($t:ident { $($f:ident: $ty:ty),* $(,)? }) => {
        impl Codec for $t {
            const MIN: usize = 0 $(+ <$ty as Codec>::MIN)*;
            fn put(&self, w: &mut Writer) {
                let $t { $($f),* } = self;
                $( <$ty as Codec>::put($f, w); )*
            }
            fn get(r: &mut Reader) -> Option<Self> {
                Some($t { $($f: <$ty as Codec>::get(r)?),* })
            }
        }
    };
}

/// An enumeration of unit variants, as the variant's index.
macro_rules! unit_enum {
    ($t:ident { $($v:ident),+ $(,)? }) => {
        impl Codec for $t {
            const MIN: usize = 1;
            fn put(&self, w: &mut Writer) {
                const ALL: &[$t] = &[$($t::$v),+];
                // The match is exhaustive: a new variant fails to compile.
                match self { $($t::$v => {}),+ }
                let i = ALL.iter().position(|v| v == self).unwrap_or(0);
                w.out.push(i as u8);
            }
            fn get(r: &mut Reader) -> Option<Self> {
                const ALL: &[$t] = &[$($t::$v),+];
                ALL.get(usize::from(r.take(1)?[0])).copied()
            }
        }
    };
}

/// An enumeration whose variants have named fields (or none), as the
/// variant's index and then its fields.
macro_rules! data_enum {
    ($t:ident { $($v:ident { $($f:ident: $ty:ty),* $(,)? }),+ $(,)? }) => {
        impl Codec for $t {
            const MIN: usize = 1;
            fn put(&self, w: &mut Writer) {
                let mut _i = 0u8;
                $(
                    if let $t::$v { $($f),* } = self {
                        w.out.push(_i);
                        $( <$ty as Codec>::put($f, w); )*
                        return;
                    }
                    _i += 1;
                )+
            }
            fn get(r: &mut Reader) -> Option<Self> {
                let tag = r.take(1)?[0];
                let mut _i = 0u8;
                $(
                    if tag == _i {
                        return Some($t::$v { $($f: <$ty as Codec>::get(r)?),* });
                    }
                    _i += 1;
                )+
                None
            }
        }
    };
}

/// A declaration whose impl is written out by hand (its text still goes
/// into [`SHAPE`]).
macro_rules! by_hand {
    ($($t:tt)*) => {};
}

/// Every declaration below, once: the codec's [`SHAPE`], and its impls.
macro_rules! declarations {
    ($($kind:ident $t:ident { $($body:tt)* })*) => {
        /// The text of every type's declaration as the codec sees it: a
        /// change to any of them changes [`format()`].
        pub const SHAPE: &str = concat!($(stringify!($kind $t { $($body)* }), "\n"),*);
        $( $kind!($t { $($body)* }); )*
    };
}

declarations! {
    unit_enum Causality { Parameter, CalculatedParameter, Input, Output, Local, Independent }
    unit_enum Variability { Constant, Fixed, Tunable, Discrete, Continuous }
    unit_enum Initial { Exact, Approx, Calculated }
    unit_enum DependencyKind { Constant, Fixed, Tunable, Discrete, Dependent }
    unit_enum IntervalVariability { Constant, Fixed, Tunable, Changing, Countdown, Triggered }
    unit_enum ValueType {
        Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64,
        Boolean, String, Binary, Enumeration
    }
    unit_enum Class { Real, Integer, Boolean, String }
    record CoSimulation {
        model_identifier: String,
        needs_execution_tool: bool,
        can_handle_variable_communication_step_size: bool,
        can_interpolate_inputs: bool,
        max_output_derivative_order: u32,
        can_run_asynchronuously: bool,
        can_be_instantiated_only_once_per_process: bool,
        can_not_use_memory_management_functions: bool,
        can_get_and_set_fmu_state: bool,
        can_serialize_fmu_state: bool,
        provides_directional_derivative: bool,
        has_event_mode: bool,
        might_return_early_from_do_step: bool,
    }
    record ScheduledExecution {
        model_identifier: String,
        needs_execution_tool: bool,
        can_be_instantiated_only_once_per_process: bool,
        can_get_and_set_fmu_state: bool,
        can_serialize_fmu_state: bool,
    }
    record ModelExchange {
        model_identifier: String,
        needs_execution_tool: bool,
        completed_integrator_step_not_needed: bool,
        can_be_instantiated_only_once_per_process: bool,
        can_not_use_memory_management_functions: bool,
        can_get_and_set_fmu_state: bool,
        can_serialize_fmu_state: bool,
        provides_directional_derivative: bool,
    }
    record BaseUnit { exponents: [i32; 8], factor: f64, offset: f64 }
    record DisplayUnit { name: String, factor: f64, offset: f64 }
    record Unit { name: String, base_unit: Option<BaseUnit>, display_units: Vec<DisplayUnit> }
    record RealAttributes {
        quantity: Option<String>,
        unit: Option<String>,
        display_unit: Option<String>,
        relative_quantity: bool,
        min: Option<f64>,
        max: Option<f64>,
        nominal: Option<f64>,
        unbounded: bool,
    }
    // A tuple and two unit variants: written by hand below.
    by_hand TypeKind {
        Real(RealAttributes),
        Integer { quantity: Option<String>, min: Option<i32>, max: Option<i32> },
        Boolean,
        String,
        Enumeration { quantity: Option<String>, items: Vec<(String, i32, Option<String>)> },
    }
    record SimpleType { name: String, description: Option<String>, kind: TypeKind }
    record LogCategory { name: String, description: Option<String> }
    record DefaultExperiment {
        start_time: Option<f64>,
        stop_time: Option<f64>,
        tolerance: Option<f64>,
        step_size: Option<f64>,
    }
    record Sampling { period: f64, offset: f64 }
    data_enum VariableKind {
        Real {
            declared_type: Option<String>,
            attributes: RealAttributes,
            start: Option<f64>,
            derivative: Option<u32>,
            reinit: bool,
        },
        Integer {
            declared_type: Option<String>,
            quantity: Option<String>,
            min: Option<i32>,
            max: Option<i32>,
            start: Option<i32>,
        },
        Boolean { declared_type: Option<String>, start: Option<bool> },
        String { declared_type: Option<String>, start: Option<String> },
        Enumeration {
            declared_type: String,
            quantity: Option<String>,
            min: Option<i32>,
            max: Option<i32>,
            start: Option<i32>,
        },
    }
    record ScalarVariable {
        name: String,
        value_reference: u32,
        description: Option<String>,
        causality: Causality,
        variability: Variability,
        initial: Option<Initial>,
        can_handle_multiple_set_per_time_instant: Option<bool>,
        kind: VariableKind,
    }
    record Unknown {
        index: u32,
        dependencies: Option<Vec<u32>>,
        dependencies_kind: Option<Vec<DependencyKind>>,
    }
    record ModelStructure {
        outputs: Vec<Unknown>,
        derivatives: Vec<Unknown>,
        initial_unknowns: Vec<Unknown>,
    }
    record Element { ty: ValueType, vr: u32, index: usize, len: usize, variable: String }
    data_enum Timing {
        Decimal { interval: Option<f64>, shift: f64 },
        Fraction { interval: Option<u64>, shift: u64, resolution: u64 },
    }
    record Clock {
        name: String,
        value_reference: u32,
        description: Option<String>,
        causality: Causality,
        interval_variability: IntervalVariability,
        timing: Timing,
        can_be_deactivated: bool,
        priority: Option<u32>,
    }
    record Clocked { first: u32, count: u32, clocks: Vec<u32> }
    record Clocks { clocks: Vec<Clock>, clocked: Vec<Clocked> }
    record ModelDescription {
        fmi_version: String,
        model_name: String,
        guid: String,
        description: Option<String>,
        author: Option<String>,
        version: Option<String>,
        copyright: Option<String>,
        license: Option<String>,
        generation_tool: Option<String>,
        generation_date_and_time: Option<String>,
        variable_naming_convention: Option<String>,
        number_of_event_indicators: Option<u32>,
        model_exchange: Option<ModelExchange>,
        co_simulation: Option<CoSimulation>,
        scheduled_execution: Option<ScheduledExecution>,
        unit_definitions: Vec<Unit>,
        type_definitions: Vec<SimpleType>,
        log_categories: Vec<LogCategory>,
        default_experiment: Option<DefaultExperiment>,
        sampling: Vec<Sampling>,
        model_variables: Vec<ScalarVariable>,
        model_structure: ModelStructure,
        access: Access,
        clocks: Clocks,
    }
}

impl Codec for TypeKind {
    const MIN: usize = 1;
    fn put(&self, w: &mut Writer) {
        match self {
            TypeKind::Real(a) => {
                w.out.push(0);
                a.put(w);
            }
            TypeKind::Integer { quantity, min, max } => {
                w.out.push(1);
                quantity.put(w);
                min.put(w);
                max.put(w);
            }
            TypeKind::Boolean => w.out.push(2),
            TypeKind::String => w.out.push(3),
            TypeKind::Enumeration { quantity, items } => {
                w.out.push(4);
                quantity.put(w);
                items.put(w);
            }
        }
    }
    fn get(r: &mut Reader) -> Option<Self> {
        Some(match r.take(1)?[0] {
            0 => TypeKind::Real(RealAttributes::get(r)?),
            1 => TypeKind::Integer {
                quantity: Codec::get(r)?,
                min: Codec::get(r)?,
                max: Codec::get(r)?,
            },
            2 => TypeKind::Boolean,
            3 => TypeKind::String,
            4 => TypeKind::Enumeration {
                quantity: Codec::get(r)?,
                items: Codec::get(r)?,
            },
            _ => return None,
        })
    }
}

impl Codec for Access {
    const MIN: usize = 4;
    fn put(&self, w: &mut Writer) {
        // In reference order, so that one description always gives the
        // same bytes (a hash map's order differs between processes).
        let mut refs: Vec<(&u32, &Element)> = self.entries().collect();
        refs.sort_by_key(|(r, _)| **r);
        (refs.len() as u32).put(w);
        for (r, e) in refs {
            r.put(w);
            e.put(w);
        }
    }
    fn get(r: &mut Reader) -> Option<Self> {
        let n = r.len(<u32 as Codec>::MIN + <Element as Codec>::MIN)?;
        let mut a = Access::default();
        for _ in 0..n {
            let reference = u32::get(r)?;
            let e = Element::get(r)?;
            // A reference twice is not something `put` writes.
            if a.get(reference).is_some() {
                return None;
            }
            a.insert(reference, e);
        }
        Some(a)
    }
}

/// A 64-bit checksum, eight bytes at a time (the tail padded with zeros
/// and its length mixed in): detects damage, not forgery.
fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325 ^ bytes.len() as u64;
    let mut w = words(bytes).peekable();
    while let Some(x) = w.next() {
        h = (h ^ x).wrapping_mul(0x0000_0100_0000_01b3);
        if w.peek().is_some() {
            h ^= h >> 29;
        }
    }
    h ^ (h >> 32)
}

/// `bytes` as little-endian eight-byte words, the last one the tail
/// padded with zeros (a zero word when the length is a multiple of
/// eight): what [`checksum`] and [`super::guid_of`] hash.
pub(crate) fn words(bytes: &[u8]) -> impl Iterator<Item = u64> + '_ {
    let chunks = bytes.chunks_exact(8);
    let mut tail = [0u8; 8];
    tail[..chunks.remainder().len()].copy_from_slice(chunks.remainder());
    chunks
        .map(|c| {
            let mut w = [0u8; 8];
            w.copy_from_slice(c);
            u64::from_le_bytes(w)
        })
        .chain(std::iter::once(u64::from_le_bytes(tail)))
}

/// The format's identity: a checksum of [`SHAPE`]. An encoding written by
/// a build whose types differ is refused by this one.
pub fn format() -> u64 {
    checksum(SHAPE.as_bytes())
}

/// The binary form of `d`: [`MAGIC`], [`format()`], the body's length and
/// checksum, then the body.
pub fn encode(d: &ModelDescription) -> Vec<u8> {
    let mut w = Writer {
        out: Vec::with_capacity(4096),
    };
    d.put(&mut w);
    let body = w.out;
    let mut out = Vec::with_capacity(body.len() + 32);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&format().to_le_bytes());
    out.extend_from_slice(&(body.len() as u64).to_le_bytes());
    out.extend_from_slice(&checksum(&body).to_le_bytes());
    out.extend_from_slice(&body);
    out
}

/// The body [`encode`] writes for `d` (no header), but with an empty
/// `guid`: what [`super::guid_of`] hashes.
pub fn body_without_guid(d: &ModelDescription) -> Vec<u8> {
    let mut w = Writer {
        out: Vec::with_capacity(4096),
    };
    d.put(&mut w);
    let mut body = w.out;
    // The guid is the third field, after two strings: its bytes are
    // replaced by an empty string's, in place of copying the description.
    let at = 4 + d.fmi_version.len() + 4 + d.model_name.len();
    let mut empty = Writer { out: Vec::new() };
    d.guid.put(&mut empty);
    if body.get(at..at + empty.out.len()) == Some(&empty.out[..]) {
        body.splice(at..at + empty.out.len(), 0u32.to_le_bytes());
        body
    } else {
        // Not the layout assumed (cannot happen while the fields keep
        // their order): encode a copy instead.
        let mut copy = d.clone();
        copy.guid.clear();
        let mut w = Writer { out: Vec::new() };
        copy.put(&mut w);
        w.out
    }
}

/// The description [`encode`] wrote into `bytes`; `None` for anything
/// else: another format, a damaged or truncated text, bytes left over.
pub fn decode(bytes: &[u8]) -> Option<ModelDescription> {
    let mut r = Reader { bytes, pos: 0 };
    if r.take(MAGIC.len())? != MAGIC || u64::get(&mut r)? != format() {
        return None;
    }
    let len = usize::get(&mut r)?;
    let sum = u64::get(&mut r)?;
    let body = r.take(len)?;
    if r.pos != bytes.len() || checksum(body) != sum {
        return None;
    }
    let mut b = Reader {
        bytes: body,
        pos: 0,
    };
    let d = ModelDescription::get(&mut b)?;
    (b.pos == body.len()).then_some(d)
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::expect_used)]
mod tests;
