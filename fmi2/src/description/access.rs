//! How the scalars of the description data reach the variables of an FMI
//! 3.0 FMU whose types or shapes FMI 2.0 does not have.
//!
//! The data is FMI 2.0-shaped: every variable is a scalar of one of four
//! classes (Real, Integer, Boolean, String). FMI 3.0 adds eleven types and
//! arrays. Its reader (`fmi3::read`) gives each array one scalar per
//! element (`A[1,2]`, 1-based, row-major as FMI 3.0 stores arrays) and
//! each variable the class that holds every value of its type exactly:
//!
//! | FMI 3.0 type | class | how a value travels |
//! |---|---|---|
//! | Float64, Float32 | Real | an `f64` (every `f32` is one; a set rounds to nearest) |
//! | Int8, UInt8, Int16, UInt16, Int32, Enumeration | Integer | an `i32` (a set out of the type's range is refused) |
//! | UInt32 | Real | an `f64` holding the integer exactly (a set that is not one is refused) |
//! | Int64, UInt64 | String | decimal digits (exact over the whole range) |
//! | Boolean | Boolean | |
//! | String | String | |
//! | Binary | String | lowercase hexadecimal, two digits a byte |
//!
//! [`Access`] lists, by the reference the data gives the scalar, every
//! scalar that is not simply "the variable of that reference, read with
//! the FMI 3.0 function of its class" (Float64, Int32, Boolean or String
//! scalars): the FMI 3.0 type, the FMU's value reference, and the element
//! within its array. Array elements get references of their own above
//! every reference of the FMU, so that no two scalars of one class share
//! one. An FMI 2.0 description has an empty `Access`.

use std::collections::HashMap;

/// An FMI 3.0 variable type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// `fmi3Float32`.
    Float32,
    /// `fmi3Float64`.
    Float64,
    /// `fmi3Int8`.
    Int8,
    /// `fmi3UInt8`.
    UInt8,
    /// `fmi3Int16`.
    Int16,
    /// `fmi3UInt16`.
    UInt16,
    /// `fmi3Int32`.
    Int32,
    /// `fmi3UInt32`.
    UInt32,
    /// `fmi3Int64`.
    Int64,
    /// `fmi3UInt64`.
    UInt64,
    /// `fmi3Boolean`.
    Boolean,
    /// `fmi3String`.
    String,
    /// `fmi3Binary`.
    Binary,
    /// An enumeration, read and set as `fmi3Int64`.
    Enumeration,
}

impl ValueType {
    /// Every type, in the order of the standard's list.
    pub const ALL: [ValueType; 14] = [
        ValueType::Float32,
        ValueType::Float64,
        ValueType::Int8,
        ValueType::UInt8,
        ValueType::Int16,
        ValueType::UInt16,
        ValueType::Int32,
        ValueType::UInt32,
        ValueType::Int64,
        ValueType::UInt64,
        ValueType::Boolean,
        ValueType::String,
        ValueType::Binary,
        ValueType::Enumeration,
    ];

    /// The element name FMI 3.0 gives the type (`Float32`, ...).
    pub fn name(self) -> &'static str {
        match self {
            ValueType::Float32 => "Float32",
            ValueType::Float64 => "Float64",
            ValueType::Int8 => "Int8",
            ValueType::UInt8 => "UInt8",
            ValueType::Int16 => "Int16",
            ValueType::UInt16 => "UInt16",
            ValueType::Int32 => "Int32",
            ValueType::UInt32 => "UInt32",
            ValueType::Int64 => "Int64",
            ValueType::UInt64 => "UInt64",
            ValueType::Boolean => "Boolean",
            ValueType::String => "String",
            ValueType::Binary => "Binary",
            ValueType::Enumeration => "Enumeration",
        }
    }

    /// The type an element name stands for.
    pub fn from_name(name: &str) -> Option<ValueType> {
        ValueType::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The class of the data that holds every value of the type exactly.
    pub fn class(self) -> Class {
        match self {
            ValueType::Float32 | ValueType::Float64 | ValueType::UInt32 => Class::Real,
            ValueType::Int8
            | ValueType::UInt8
            | ValueType::Int16
            | ValueType::UInt16
            | ValueType::Int32
            | ValueType::Enumeration => Class::Integer,
            ValueType::Boolean => Class::Boolean,
            ValueType::String | ValueType::Int64 | ValueType::UInt64 | ValueType::Binary => {
                Class::String
            }
        }
    }

    /// The inclusive range of an integer type held as Integer or Real.
    pub fn integer_range(self) -> Option<(i64, i64)> {
        Some(match self {
            ValueType::Int8 => (i8::MIN.into(), i8::MAX.into()),
            ValueType::UInt8 => (0, u8::MAX.into()),
            ValueType::Int16 => (i16::MIN.into(), i16::MAX.into()),
            ValueType::UInt16 => (0, u16::MAX.into()),
            ValueType::Int32 | ValueType::Enumeration => (i32::MIN.into(), i32::MAX.into()),
            ValueType::UInt32 => (0, u32::MAX.into()),
            _ => return None,
        })
    }

    /// Whether a scalar of this type is its variable read with its class's
    /// function (no [`Element`] needed).
    pub fn is_direct(self) -> bool {
        matches!(
            self,
            ValueType::Float64 | ValueType::Int32 | ValueType::Boolean | ValueType::String
        )
    }
}

/// The four classes of the FMI 2.0-shaped data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Real.
    Real,
    /// Integer (and Enumeration).
    Integer,
    /// Boolean.
    Boolean,
    /// String.
    String,
}

/// Where one scalar of the data lives in an FMI 3.0 FMU.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// The FMI 3.0 type of the variable.
    pub ty: ValueType,
    /// The FMU's value reference of the variable.
    pub vr: u32,
    /// The element's position in the variable's values (row-major; 0 for a
    /// scalar).
    pub index: usize,
    /// How many values the variable has (1 for a scalar).
    pub len: usize,
    /// The variable's name, for messages.
    pub variable: String,
}

/// Every scalar of the data that is not its variable of the same
/// reference read directly, by the reference the data gives it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Access {
    by_ref: HashMap<u32, Element>,
    /// The lowest reference with an entry, per class in [`Class`] order:
    /// a call whose references are all below it is read and set
    /// directly, with nothing looked up (array elements are numbered
    /// above the FMU's references, so a model's scalars stay direct).
    lowest: [Option<u32>; 4],
}

fn slot(c: Class) -> usize {
    match c {
        Class::Real => 0,
        Class::Integer => 1,
        Class::Boolean => 2,
        Class::String => 3,
    }
}

impl Access {
    /// Records that the scalar with reference `reference` is `element`.
    pub fn insert(&mut self, reference: u32, element: Element) {
        let low = &mut self.lowest[slot(element.ty.class())];
        *low = Some(low.map_or(reference, |l| l.min(reference)));
        self.by_ref.insert(reference, element);
    }

    /// Where the scalar with reference `reference` lives, when it is not
    /// its variable read directly.
    pub fn get(&self, reference: u32) -> Option<&Element> {
        self.by_ref.get(&reference)
    }

    /// Whether some scalar of class `c` needs its [`Element`].
    pub fn has(&self, c: Class) -> bool {
        self.lowest[slot(c)].is_some()
    }

    /// Whether every scalar of `refs`, of class `c`, is its variable read
    /// directly (a comparison per reference, no lookup).
    #[inline]
    pub fn direct(&self, c: Class, refs: &[u32]) -> bool {
        match self.lowest[slot(c)] {
            None => true,
            Some(low) => refs.iter().all(|&r| r < low),
        }
    }

    /// Whether every scalar is its variable read directly.
    pub fn is_empty(&self) -> bool {
        self.by_ref.is_empty()
    }

    /// How many scalars need their [`Element`].
    pub fn len(&self) -> usize {
        self.by_ref.len()
    }

    /// Every scalar that needs its [`Element`], by reference, in no
    /// particular order.
    pub fn entries(&self) -> impl Iterator<Item = (&u32, &Element)> {
        self.by_ref.iter()
    }
}

/// The name of one array element: `name[i]` or `name[i,j,...]`, 1-based.
pub fn element_name(name: &str, index: &[u64]) -> String {
    let mut out = String::with_capacity(name.len() + 2 + 4 * index.len());
    out.push_str(name);
    out.push('[');
    for (k, i) in index.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        out.push_str(&i.to_string());
    }
    out.push(']');
    out
}

/// Lowercase hexadecimal text of bytes, two digits a byte.
pub fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789abcdef";
    let mut out = String::with_capacity(2 * bytes.len());
    for b in bytes {
        out.push(DIGITS[usize::from(b >> 4)] as char);
        out.push(DIGITS[usize::from(b & 15)] as char);
    }
    out
}

/// The bytes of hexadecimal text (either case, two digits a byte), or why
/// not.
pub fn unhex(text: &str) -> Result<Vec<u8>, String> {
    if !text.len().is_multiple_of(2) {
        return Err(format!(
            "\"{text}\" has an odd number of hexadecimal digits (two make a byte)"
        ));
    }
    let digit = |c: u8| -> Result<u8, String> {
        (c as char)
            .to_digit(16)
            .map(|d| d as u8)
            .ok_or_else(|| format!("\"{text}\" holds '{}', not a hexadecimal digit", c as char))
    };
    text.as_bytes()
        .chunks(2)
        .map(|p| Ok(digit(p[0])? << 4 | digit(p[1])?))
        .collect()
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn hex_reads_back_and_bad_text_is_named() {
        let bytes: Vec<u8> = (0..=255).collect();
        assert_eq!(unhex(&hex(&bytes)).unwrap(), bytes);
        assert_eq!(unhex("0A").unwrap(), vec![10]);
        assert_eq!(
            unhex("abc").unwrap_err(),
            "\"abc\" has an odd number of hexadecimal digits (two make a byte)"
        );
        assert_eq!(
            unhex("0g").unwrap_err(),
            "\"0g\" holds 'g', not a hexadecimal digit"
        );
    }

    #[test]
    fn names_and_classes() {
        assert_eq!(element_name("A", &[1, 2]), "A[1,2]");
        assert_eq!(element_name("v", &[3]), "v[3]");
        for t in ValueType::ALL {
            assert_eq!(ValueType::from_name(t.name()), Some(t));
        }
        assert_eq!(ValueType::UInt32.class(), Class::Real);
        assert_eq!(ValueType::UInt64.class(), Class::String);
        assert_eq!(ValueType::Int8.integer_range(), Some((-128, 127)));
    }
}
