//! One FMI 3.0 variable element as scalars of the description data.
//!
//! Each of the fourteen types becomes the class that holds its values
//! exactly (`fmi2::description::access` has the table); an array becomes
//! one scalar per element, named `A[i,j]` (1-based, row-major), each with
//! a value reference of its own above every reference of the FMU. Start
//! values are read by the variable's own type, so an Int8 start of 300 or
//! a UInt32 start of 1.5 is refused at its element, as is a start list
//! whose length is not the array's. A `<Clock>` is read by `clock.rs`,
//! not here. What is not supported is refused with the reason: clocked
//! states (`previous`), structural parameters and the dimensions that
//! name them (this master does not enter Configuration Mode).

use fmi2::description::access::{
    element_name, hex, unhex, Access, Class, Element as Slot, ValueType,
};
use fmi2::description::read::variable_kind;
use fmi2::description::{Causality, ReadError, ScalarVariable, Variability, VariableKind};
use fmi2::xml::Element;

/// A variable element read.
pub(super) struct Variable {
    /// The FMU's value reference.
    pub(super) vr: u32,
    /// The element scalars (one for a scalar), then each alias's.
    pub(super) scalars: Vec<ScalarVariable>,
    /// How many elements (the first `len` of `scalars`).
    pub(super) len: usize,
    /// The value reference `derivative` names, if any.
    pub(super) derivative: Option<u32>,
    /// The value references of its clocks (`clocks`), if it is clocked.
    pub(super) clocks: Option<Vec<u32>>,
}

/// Hands out the references of array elements: consecutive, above every
/// reference the FMU uses.
pub(super) struct Refs {
    next: u64,
}

impl Refs {
    /// References from one above `max`, the largest the FMU uses.
    pub(super) fn above(max: u32) -> Refs {
        Refs {
            next: u64::from(max) + 1,
        }
    }

    fn take(&mut self, at: &Element) -> Result<u32, ReadError> {
        let r = u32::try_from(self.next).map_err(|_| {
            at.err("the array elements need more value references than remain above the FMU's largest (every element gets one of its own)")
        })?;
        self.next += 1;
        Ok(r)
    }
}

pub(super) fn unsupported(e: &Element, what: &str) -> ReadError {
    e.err(format!(
        "<{} name=\"{}\">: {what} is not supported yet",
        e.name,
        e.attr("name").unwrap_or("?")
    ))
}

/// One start value, as the class of its type holds it.
enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    Text(String),
}

/// The lengths of the `<Dimension>` children, outermost first, and the
/// number of elements they make (bounded by the variable limit).
fn dimensions(v: &Element) -> Result<(Vec<u64>, usize), ReadError> {
    let limit = fmi2::limits::MAX_VARIABLES;
    let mut dims = Vec::new();
    let mut len: usize = 1;
    for d in v.children_named("Dimension") {
        if d.attr("valueReference").is_some() {
            return Err(unsupported(
                v,
                "a dimension given by a structural parameter (<Dimension valueReference>)",
            ));
        }
        let n: u64 = d
            .parse("start")?
            .ok_or_else(|| d.err("<Dimension> has neither 'start' nor 'valueReference'"))?;
        len = usize::try_from(n)
            .ok()
            .and_then(|n| len.checked_mul(n))
            .filter(|&l| l <= limit)
            .ok_or_else(|| {
                v.err(format!(
                    "<{} name=\"{}\">: the array has more elements than the limit of {limit} variables",
                    v.name,
                    v.attr("name").unwrap_or("?")
                ))
            })?;
        dims.push(n);
    }
    Ok((dims, len))
}

/// The 1-based multi-index of element `k` of an array of `dims`,
/// row-major (the last index runs fastest).
fn multi_index(mut k: u64, dims: &[u64]) -> Vec<u64> {
    let mut index = vec![0; dims.len()];
    for (i, &d) in dims.iter().enumerate().rev() {
        index[i] = k % d + 1;
        k /= d;
    }
    index
}

/// The element without its `start`, which is read by type here (an
/// array's is a list).
fn without_start<'a>(v: &Element<'a>) -> Element<'a> {
    Element {
        name: v.name.clone(),
        namespace: v.namespace.clone(),
        attrs: v
            .attrs
            .iter()
            .filter(|(k, _)| k != "start")
            .cloned()
            .collect(),
        children: Vec::new(),
        line: v.line,
        column: v.column,
    }
}

/// `min` and `max` checked as values of an integer type the class does
/// not bound itself.
fn check_bounds(v: &Element, ty: ValueType) -> Result<(), ReadError> {
    for bound in ["min", "max"] {
        if let Some(text) = v.attr(bound) {
            parse_start(v, ty, text).map_err(|_| {
                v.err(format!(
                    "<{} name=\"{}\">: {bound} '{text}' is not a value of {}",
                    v.name,
                    v.attr("name").unwrap_or("?"),
                    type_text(ty)
                ))
            })?;
        }
    }
    Ok(())
}

/// The type as messages name it, with its range for an integer.
fn type_text(ty: ValueType) -> String {
    match (ty, ty.integer_range()) {
        (ValueType::Int64, _) => format!("Int64 ({} to {})", i64::MIN, i64::MAX),
        (ValueType::UInt64, _) => format!("UInt64 (0 to {})", u64::MAX),
        (_, Some((lo, hi))) => format!("{} ({lo} to {hi})", ty.name()),
        _ => ty.name().to_string(),
    }
}

/// One start value of type `ty` from its text.
fn parse_start(v: &Element, ty: ValueType, text: &str) -> Result<Start, ReadError> {
    let bad = || {
        v.err(format!(
            "<{} name=\"{}\">: start value '{text}' is not a value of {}",
            v.name,
            v.attr("name").unwrap_or("?"),
            type_text(ty)
        ))
    };
    Ok(match ty {
        ValueType::Float64 => Start::Real(text.parse().map_err(|_| bad())?),
        ValueType::Float32 => Start::Real(f64::from(text.parse::<f32>().map_err(|_| bad())?)),
        ValueType::UInt32 => Start::Real(f64::from(text.parse::<u32>().map_err(|_| bad())?)),
        ValueType::Int64 => Start::Text(text.parse::<i64>().map_err(|_| bad())?.to_string()),
        ValueType::UInt64 => Start::Text(text.parse::<u64>().map_err(|_| bad())?.to_string()),
        ValueType::Boolean => Start::Boolean(match text {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad()),
        }),
        ValueType::String => Start::Text(text.to_string()),
        ValueType::Binary => Start::Text(hex(&unhex(text).map_err(|_| bad())?)),
        _ => {
            let (lo, hi) = ty.integer_range().unwrap_or((0, 0));
            let n: i64 = text.parse().map_err(|_| bad())?;
            if n < lo || n > hi {
                return Err(bad());
            }
            Start::Integer(i32::try_from(n).map_err(|_| bad())?)
        }
    })
}

/// The start values, one per element, when the variable has them: the
/// `start` list, or a String's or Binary's `<Start>` children.
fn starts(v: &Element, ty: ValueType, len: usize) -> Result<Option<Vec<Start>>, ReadError> {
    let texts: Vec<String> = if matches!(ty, ValueType::String | ValueType::Binary) {
        v.children_named("Start")
            .map(|s| s.required("value"))
            .collect::<Result<_, _>>()?
    } else {
        match v.attr("start") {
            Some(list) => list.split_whitespace().map(str::to_string).collect(),
            None => Vec::new(),
        }
    };
    if texts.is_empty() && v.attr("start").is_none() {
        return Ok(None);
    }
    if texts.len() != len {
        return Err(v.err(format!(
            "<{} name=\"{}\">: {} start values for {len} element{}",
            v.name,
            v.attr("name").unwrap_or("?"),
            texts.len(),
            if len == 1 { "" } else { "s" }
        )));
    }
    texts
        .iter()
        .map(|t| parse_start(v, ty, t))
        .collect::<Result<_, _>>()
        .map(Some)
}

/// The class's part of a scalar of type `ty`, without a start value.
fn template(v: &Element, ty: ValueType) -> Result<VariableKind, ReadError> {
    let bare = without_start(v);
    let kind = match ty {
        ValueType::Float64 | ValueType::Float32 | ValueType::UInt32 => {
            if ty == ValueType::UInt32 {
                check_bounds(v, ty)?;
            }
            variable_kind(&bare, "Real")?
        }
        ValueType::Boolean => variable_kind(&bare, "Boolean")?,
        ValueType::String => variable_kind(&bare, "String")?,
        ValueType::Int64 | ValueType::UInt64 | ValueType::Binary => {
            if ty != ValueType::Binary {
                check_bounds(v, ty)?;
            }
            // These types' declared types hold nothing a text needs.
            VariableKind::String {
                declared_type: None,
                start: None,
            }
        }
        ValueType::Enumeration => variable_kind(&bare, "Enumeration")?,
        _ => {
            check_bounds(v, ty)?;
            variable_kind(&bare, "Integer")?
        }
    };
    Ok(kind)
}

/// `kind` with `start`.
fn with_start(mut kind: VariableKind, start: Option<&Start>) -> VariableKind {
    match (&mut kind, start) {
        (VariableKind::Real { start: s, .. }, Some(Start::Real(x))) => *s = Some(*x),
        (
            VariableKind::Integer { start: s, .. } | VariableKind::Enumeration { start: s, .. },
            Some(Start::Integer(n)),
        ) => *s = Some(*n),
        (VariableKind::Boolean { start: s, .. }, Some(Start::Boolean(b))) => *s = Some(*b),
        (VariableKind::String { start: s, .. }, Some(Start::Text(t))) => *s = Some(t.clone()),
        _ => {}
    }
    kind
}

/// Reads one variable element into its scalars, recording in `access`
/// every scalar that is not its variable read directly.
pub(super) fn read(
    v: &Element,
    refs: &mut Refs,
    access: &mut Access,
) -> Result<Variable, ReadError> {
    let tag = &*v.name;
    let Some(ty) = ValueType::from_name(tag) else {
        // Every element FMI 3.0 allows here is a variable: a misspelt one
        // would otherwise drop a variable silently.
        return Err(v.err(format!(
            "<{tag}> is not an FMI 3.0 variable element (Float32, Float64, Int8 .. UInt64, Boolean, String, Binary, Clock, Enumeration)"
        )));
    };
    if v.attr("previous").is_some() {
        return Err(unsupported(v, "a clocked state (previous)"));
    }
    let clocks = super::clock::clocks_of(v, matches!(ty, ValueType::Float32 | ValueType::Float64))?;
    if v.attr("causality") == Some("structuralParameter") {
        return Err(unsupported(v, "a structural parameter"));
    }
    let name = v.required("name")?;
    let vr: u32 = v.parse("valueReference")?.ok_or_else(|| {
        v.err(format!(
            "<{tag}> lacks the required attribute 'valueReference'"
        ))
    })?;
    let (dims, len) = dimensions(v)?;
    let mut kind = template(v, ty)?;
    // FMI 3.0 names a derivative's state by value reference, resolved once
    // every variable is known.
    let derivative = match &mut kind {
        VariableKind::Real { derivative, .. } => derivative.take(),
        _ => None,
    };
    let starts = starts(v, ty, len)?;
    // A rule of FMI 3.0 the data cannot show once UInt32 is a Real.
    if v.attr("variability") == Some("continuous")
        && !matches!(ty, ValueType::Float32 | ValueType::Float64)
    {
        return Err(v.err(format!(
            "<{tag} name=\"{name}\">: variability continuous is for Float32 and Float64 variables only"
        )));
    }
    let base = ScalarVariable {
        name: String::new(),
        value_reference: vr,
        description: v.string("description"),
        causality: v.enumerated("causality")?.unwrap_or(Causality::Local),
        variability: v.enumerated("variability")?.unwrap_or(match ty {
            ValueType::Float64 | ValueType::Float32 => Variability::Continuous,
            _ => Variability::Discrete,
        }),
        initial: v.enumerated("initial")?,
        can_handle_multiple_set_per_time_instant: v
            .attr("canHandleMultipleSetPerTimeInstant")
            .map(|_| v.boolean("canHandleMultipleSetPerTimeInstant", false))
            .transpose()?,
        kind: VariableKind::Boolean {
            declared_type: None,
            start: None,
        },
    };
    let slot = |index: usize| Slot {
        ty,
        vr,
        index,
        len,
        variable: name.clone(),
    };
    let mut scalars = Vec::with_capacity(len);
    if dims.is_empty() {
        let mut s = base.clone();
        s.name = name.clone();
        s.kind = with_start(kind.clone(), starts.as_ref().and_then(|s| s.first()));
        if !ty.is_direct() {
            access.insert(vr, slot(0));
        }
        scalars.push(s);
    } else {
        for k in 0..len {
            let reference = refs.take(v)?;
            let mut s = base.clone();
            s.name = element_name(&name, &multi_index(k as u64, &dims));
            s.value_reference = reference;
            s.kind = with_start(kind.clone(), starts.as_ref().and_then(|s| s.get(k)));
            access.insert(reference, slot(k));
            scalars.push(s);
        }
    }
    for a in v.children_named("Alias") {
        let alias = a.required("name")?;
        let description = a.string("description");
        let display = a.string("displayUnit");
        for k in 0..len {
            let mut s = scalars[k].clone();
            s.name = if dims.is_empty() {
                alias.clone()
            } else {
                element_name(&alias, &multi_index(k as u64, &dims))
            };
            s.description = description.clone();
            if let (VariableKind::Real { attributes, .. }, Some(d)) = (&mut s.kind, &display) {
                attributes.display_unit = Some(d.clone());
            }
            scalars.push(s);
        }
    }
    debug_assert!(ty.class() != Class::Real || matches!(kind, VariableKind::Real { .. }));
    Ok(Variable {
        vr,
        scalars,
        len,
        derivative,
        clocks,
    })
}

/// The largest value reference among the variable elements (0 when none
/// has one that reads), so that array elements can be numbered above it.
pub(super) fn largest_reference(vars: &Element) -> u32 {
    vars.children
        .iter()
        .filter_map(|v| v.parse::<u32>("valueReference").ok().flatten())
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_are_numbered_row_major_from_one() {
        let dims = [2, 3];
        let names: Vec<Vec<u64>> = (0..6).map(|k| multi_index(k, &dims)).collect();
        assert_eq!(
            names,
            [[1, 1], [1, 2], [1, 3], [2, 1], [2, 2], [2, 3]]
                .map(Vec::from)
                .to_vec()
        );
    }
}
