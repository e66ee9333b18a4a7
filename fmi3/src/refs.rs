//! Value references across the two standards.
//!
//! FMI 2.0 gives each base type its own value references (a Real and an
//! Integer may both be 0, and our FMUs' tables number each type from 0);
//! FMI 3.0 has a single space, every variable its own reference. The FMI
//! 3.0 reference of a variable is its FMI 2.0 reference with the base type
//! in the top bits: Real 0, Integer (and Enumeration, which FMI 2.0 reads
//! through fmi2GetInteger) 1, Boolean 2, String 3, and 4 for the
//! independent variable FMI 3.0 requires and FMI 2.0 leaves implicit, 5
//! for clocks (FMI 3.0's alone, numbered from 0 in each FMU). A
//! Real keeps its number; the mapping is its own inverse without a table.

use fmi2::description::BaseType;

/// How many low bits carry the FMI 2.0 reference.
pub const SHIFT: u32 = 28;

/// The largest FMI 2.0 reference that has an FMI 3.0 twin.
pub const MAX_FMI2: u32 = (1 << SHIFT) - 1;

/// The FMI 3.0 reference of the independent variable (time), when the
/// description has none of its own.
pub const TIME: u32 = 4 << SHIFT;

/// The FMI 3.0 reference of an FMU's clock number `k` (from 0): clocks
/// have no FMI 2.0 twin, so they take the tag 5, beside the types' and
/// the independent variable's.
pub fn clock(k: u32) -> u32 {
    (5 << SHIFT) | (k & MAX_FMI2)
}

/// The type tag of `base` (the top bits of its FMI 3.0 references).
pub fn tag(base: BaseType) -> u32 {
    match base {
        BaseType::Real => 0,
        BaseType::Integer => 1,
        BaseType::Boolean => 2,
        BaseType::String => 3,
    }
}

/// The FMI 3.0 reference of the FMI 2.0 variable `(base, vr)`; `None` for
/// a reference above [`MAX_FMI2`].
pub fn to_fmi3(base: BaseType, vr: u32) -> Option<u32> {
    (vr <= MAX_FMI2).then(|| (tag(base) << SHIFT) | vr)
}

/// The FMI 2.0 variable behind an FMI 3.0 reference: its base type and
/// reference; `None` for [`TIME`] and for a reference no FMI 2.0 variable
/// maps to.
pub fn from_fmi3(vr: u32) -> Option<(BaseType, u32)> {
    let base = match vr >> SHIFT {
        0 => BaseType::Real,
        1 => BaseType::Integer,
        2 => BaseType::Boolean,
        3 => BaseType::String,
        _ => return None,
    };
    Some((base, vr & MAX_FMI2))
}

#[cfg(test)]
#[allow(clippy::expect_used)]
mod tests {
    use super::*;

    #[test]
    fn every_type_and_reference_maps_there_and_back_and_types_never_share() {
        let bases = [
            BaseType::Real,
            BaseType::Integer,
            BaseType::Boolean,
            BaseType::String,
        ];
        let mut seen = std::collections::HashSet::new();
        for base in bases {
            for vr in [0, 1, 2, 65_535, MAX_FMI2 - 1, MAX_FMI2] {
                let v3 = to_fmi3(base, vr).expect("within range");
                assert_eq!(from_fmi3(v3), Some((base, vr)));
                assert!(seen.insert(v3), "{base:?} {vr} collides");
                assert_ne!(v3, TIME);
                assert_ne!(v3, clock(vr));
            }
            assert_eq!(to_fmi3(base, MAX_FMI2 + 1), None);
        }
        // A Real keeps its number.
        assert_eq!(to_fmi3(BaseType::Real, 17), Some(17));
        assert_eq!(from_fmi3(TIME), None);
        assert_eq!(from_fmi3(u32::MAX), None);
    }
}
