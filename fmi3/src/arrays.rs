//! The matrices of the description data, as FMI 3.0 arrays.
//!
//! The data is FMI 2.0-shaped: a matrix parameter is one scalar per entry,
//! `A[1,1]`, `A[1,2]`, ... (`fmi2::description::matrix_parameters`), with
//! consecutive value references. FMI 3.0 can say what it is: one
//! `<Float64 name="A">` with a `<Dimension>` per index. [`arrays`] finds
//! the runs of scalars that are one array, by a rule the FMI 3.0 writer
//! and the FMI 3.0 export layer both apply (so the description and the
//! functions agree on every reference):
//!
//! - consecutive variables named `base[i,j,...]` (1-based, same base,
//!   same number of indices) whose indices run through the whole box
//!   row-major from `[1,...,1]`, the shape being the last one's indices;
//! - consecutive value references, one base type (Real, Integer or
//!   Boolean), parameters (a matrix of the model, not a state or a
//!   signal), and everything but the start value and the description the
//!   same;
//! - no other variable of the description carries the base name with
//!   indices (FMI 3.0 would see `A` beside a scalar `A[2,1]`).
//!
//! The array takes the first entry's reference and the first entry's
//! description without its " entry (i, j)" suffix; the other entries'
//! references have no FMI 3.0 variable.

use fmi2::description::{Causality, ModelDescription, ScalarVariable, VariableKind};

/// One array: a run of the description's variables.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Array {
    /// The index in `model_variables` of its first entry (0-based).
    pub first: usize,
    /// How many entries.
    pub len: usize,
    /// The extent of each index, outermost first.
    pub dims: Vec<u64>,
    /// The name without the indices.
    pub name: String,
    /// The description the array gets.
    pub description: Option<String>,
}

/// `base` and the indices of a name `base[i,j,...]`.
fn split(name: &str) -> Option<(&str, Vec<u64>)> {
    let open = name.find('[')?;
    let inner = name[open + 1..].strip_suffix(']')?;
    let index = inner
        .split(',')
        .map(|t| t.trim().parse::<u64>().ok().filter(|&i| i >= 1))
        .collect::<Option<Vec<u64>>>()?;
    Some((&name[..open], index))
}

/// The kind without its start value, to compare entries.
fn shape_of(kind: &VariableKind) -> Option<VariableKind> {
    let mut k = kind.clone();
    match &mut k {
        VariableKind::Real {
            start, derivative, ..
        } => {
            if derivative.is_some() {
                return None;
            }
            *start = None;
        }
        VariableKind::Integer { start, .. } => *start = None,
        VariableKind::Boolean { start, .. } => *start = None,
        VariableKind::String { .. } | VariableKind::Enumeration { .. } => return None,
    }
    Some(k)
}

/// Whether `b` can follow `a` in one array (all but name, reference,
/// start and description equal).
fn same_kind(a: &ScalarVariable, b: &ScalarVariable) -> bool {
    a.causality == b.causality
        && a.variability == b.variability
        && a.initial == b.initial
        && a.can_handle_multiple_set_per_time_instant == b.can_handle_multiple_set_per_time_instant
        && shape_of(&a.kind).is_some()
        && shape_of(&a.kind) == shape_of(&b.kind)
}

/// The row-major successor of `index` in a box of `dims`.
fn next_index(index: &[u64], dims: &[u64]) -> Vec<u64> {
    let mut n = index.to_vec();
    for k in (0..n.len()).rev() {
        if n[k] < dims[k] {
            n[k] += 1;
            return n;
        }
        n[k] = 1;
    }
    n
}

/// Every array of the description, in variable order.
pub fn arrays(d: &ModelDescription) -> Vec<Array> {
    let vars = &d.model_variables;
    // How many variables carry each base name: an array must hold them
    // all, or FMI 3.0 would see `A` beside scalars named `A[2,1]`.
    let mut named: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    for v in vars {
        if let Some((base, _)) = split(&v.name) {
            *named.entry(base).or_default() += 1;
        }
    }
    let mut out = Vec::new();
    let mut i = 0;
    while i < vars.len() {
        let v = &vars[i];
        let start = split(&v.name).filter(|(_, idx)| idx.iter().all(|&k| k == 1));
        let Some((base, first_index)) = start else {
            i += 1;
            continue;
        };
        if v.causality != Causality::Parameter || shape_of(&v.kind).is_none() {
            i += 1;
            continue;
        }
        // The run of same-base entries with consecutive references.
        let mut j = i + 1;
        while j < vars.len() {
            let w = &vars[j];
            let fits = split(&w.name)
                .is_some_and(|(b, idx)| b == base && idx.len() == first_index.len())
                && w.value_reference == v.value_reference.wrapping_add((j - i) as u32)
                && w.kind.base_type() == v.kind.base_type()
                && same_kind(v, w);
            if !fits {
                break;
            }
            j += 1;
        }
        // The last entry's indices are the shape; the run must be the
        // whole box in row-major order.
        let dims = split(&vars[j - 1].name)
            .map(|(_, idx)| idx)
            .unwrap_or_default();
        let count: u64 = dims.iter().product();
        let mut index = first_index.clone();
        let whole = count == (j - i) as u64
            && named.get(base) == Some(&(j - i))
            && (i..j).all(|k| {
                let ok = split(&vars[k].name).is_some_and(|(_, idx)| idx == index);
                index = next_index(&index, &dims);
                ok
            });
        if !whole {
            i += 1;
            continue;
        }
        out.push(Array {
            first: i,
            len: j - i,
            dims,
            name: base.to_string(),
            description: v.description.as_ref().map(|t| match t.rfind(" entry (") {
                Some(at) if t.ends_with(')') => t[..at].to_string(),
                _ => t.clone(),
            }),
        });
        i = j;
    }
    out
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use fmi2::description::matrix_parameters;

    fn description(vars: Vec<ScalarVariable>) -> ModelDescription {
        ModelDescription {
            model_variables: vars,
            ..ModelDescription::default()
        }
    }

    #[test]
    fn matrix_parameters_are_arrays_and_broken_runs_are_not() {
        let mut vars: Vec<ScalarVariable> =
            matrix_parameters("A", "state matrix", 2, 3, 10, |i, j| (i * 3 + j) as f64)
                .into_iter()
                .map(|(v, _)| v)
                .collect();
        vars.extend(
            matrix_parameters("D", "feedthrough", 1, 1, 16, |_, _| 0.5)
                .into_iter()
                .map(|(v, _)| v),
        );
        let found = arrays(&description(vars.clone()));
        assert_eq!(
            found,
            [
                Array {
                    first: 0,
                    len: 6,
                    dims: vec![2, 3],
                    name: "A".into(),
                    description: Some("state matrix".into()),
                },
                Array {
                    first: 6,
                    len: 1,
                    dims: vec![1, 1],
                    name: "D".into(),
                    description: Some("feedthrough".into()),
                },
            ]
        );
        // A gap in the references, a missing entry, an output: no array.
        let mut gap = vars.clone();
        gap[3].value_reference = 99;
        assert_eq!(arrays(&description(gap[..6].to_vec())), []);
        let mut missing = vars[..6].to_vec();
        missing.remove(4);
        assert_eq!(arrays(&description(missing)), []);
        let mut output = vars[..6].to_vec();
        output
            .iter_mut()
            .for_each(|v| v.causality = Causality::Output);
        assert_eq!(arrays(&description(output)), []);
        let mut unit = vars[..6].to_vec();
        if let VariableKind::Real { attributes, .. } = &mut unit[2].kind {
            attributes.unit = Some("m".into());
        }
        // The entries before the odd one are not the whole box either.
        assert_eq!(arrays(&description(unit)), []);
    }
}
