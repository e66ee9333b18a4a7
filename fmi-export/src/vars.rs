//! The variable table: what the framework knows of each variable, found
//! by base type and value reference, and the rule of when each may be set.
//!
//! The table is built from the FMI 2.0 view of the description (a
//! reference per base type); the FMI 3.0 layer maps its single reference
//! space onto it with `fmi3::refs`, so both standards consult the same
//! entries.

use std::collections::HashMap;

use fmi2::description::{
    BaseType, Causality, Initial, ModelDescription, Variability, VariableKind,
};

use crate::clocks::InstanceClocks;
use crate::instance::Phase;

/// What the framework knows of one variable.
#[derive(Debug, Clone)]
pub(crate) struct VarInfo {
    pub(crate) name: String,
    pub(crate) causality: Causality,
    pub(crate) variability: Variability,
    pub(crate) initial: Option<Initial>,
    /// An Enumeration: FMI 2.0 reads it as an Integer, FMI 3.0 as Int64.
    pub(crate) enumeration: bool,
    /// How many values its FMI 3.0 reference takes: 1 for a scalar, an
    /// array's length for the first entry of a matrix (`fmi3::arrays`),
    /// 0 for its other entries, which FMI 3.0 does not name.
    pub(crate) fmi3_len: u32,
    /// The array's name, for the first entry of one.
    pub(crate) fmi3_name: Option<String>,
    /// The bits of its FMI 3.0 clocks (`crate::clocks`), 0 if unclocked.
    pub(crate) clocks: u64,
}

impl VarInfo {
    /// Whether the variable may be set in `phase` (FMI 2.0, section 4.2.4;
    /// FMI 3.0, section 2.2.7: the same rules for the phases we have).
    #[inline]
    pub(crate) fn settable(&self, phase: Phase) -> bool {
        let exact_or_approx = matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx));
        let not_constant = self.variability != Variability::Constant;
        match phase {
            Phase::Instantiated => {
                not_constant && (exact_or_approx || self.causality == Causality::Input)
            }
            Phase::InitializationMode => {
                not_constant
                    && (self.initial == Some(Initial::Exact) || self.causality == Causality::Input)
            }
            Phase::StepComplete | Phase::EventMode | Phase::ClockActivationMode => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
            // Between events only continuous inputs change.
            Phase::ContinuousTimeMode => {
                self.causality == Causality::Input && self.variability == Variability::Continuous
            }
            _ => false,
        }
    }
}

/// The variables by base type and value reference. Every get and set
/// looks each value reference up, so the common case (references numbered
/// densely from 0, as the generated descriptions do) is a vector index;
/// references beyond [`VarTable::DENSE`] go to a map.
#[derive(Default)]
pub(crate) struct VarTable {
    dense: [Vec<Option<VarInfo>>; 4],
    sparse: HashMap<(BaseType, u32), VarInfo>,
    /// Some variable is an FMI 3.0 array: without one, FMI 3.0's value
    /// access takes the scalar path FMI 2.0's does.
    arrays: bool,
}

impl VarTable {
    const DENSE: u32 = 1 << 16;

    /// The table of a description's variables, with `clocks` (the
    /// instance's, built from the same description) for the clocked ones.
    pub(crate) fn of(description: &ModelDescription, clocks: &InstanceClocks) -> Self {
        let mut vars = VarTable::default();
        let mut fmi3_len = vec![1u32; description.model_variables.len()];
        let mut fmi3_name = vec![None; description.model_variables.len()];
        for a in fmi3::arrays::arrays(description) {
            vars.arrays = true;
            fmi3_len[a.first..a.first + a.len].fill(0);
            fmi3_len[a.first] = a.len as u32;
            fmi3_name[a.first] = Some(a.name);
        }
        let masks = clocks.masks(description);
        for (k, ((v, len), name)) in description
            .model_variables
            .iter()
            .zip(fmi3_len)
            .zip(fmi3_name)
            .enumerate()
        {
            vars.insert(
                v.kind.base_type(),
                v.value_reference,
                VarInfo {
                    name: v.name.clone(),
                    causality: v.causality,
                    variability: v.variability,
                    // As declared, else the standard's default for the
                    // causality and variability (a parameter without
                    // `initial` is exact, so settable before
                    // initialisation).
                    initial: v
                        .initial
                        .or_else(|| fmi2::check::default_initial(v.causality, v.variability)),
                    enumeration: matches!(v.kind, VariableKind::Enumeration { .. }),
                    fmi3_len: len,
                    fmi3_name: name,
                    clocks: masks.get(k).copied().unwrap_or(0),
                },
            );
        }
        vars
    }

    /// Whether some variable is an FMI 3.0 array.
    #[inline]
    pub(crate) fn has_arrays(&self) -> bool {
        self.arrays
    }

    #[inline]
    fn slot(base: BaseType) -> usize {
        match base {
            BaseType::Real => 0,
            BaseType::Integer => 1,
            BaseType::Boolean => 2,
            BaseType::String => 3,
        }
    }

    fn insert(&mut self, base: BaseType, vr: u32, info: VarInfo) {
        if vr < Self::DENSE {
            let v = &mut self.dense[Self::slot(base)];
            if v.len() <= vr as usize {
                v.resize(vr as usize + 1, None);
            }
            v[vr as usize] = Some(info);
        } else {
            self.sparse.insert((base, vr), info);
        }
    }

    /// The entry of `vr`: the dense path inline in every getter's and
    /// setter's loop, the hash map out of line. (With the hash lookup in
    /// it the compiler kept this function out of line, and the loops
    /// saved and restored their registers around a call per reference.)
    #[inline(always)]
    pub(crate) fn get(&self, base: BaseType, vr: u32) -> Option<&VarInfo> {
        if vr < Self::DENSE {
            self.dense[Self::slot(base)]
                .get(vr as usize)
                .and_then(Option::as_ref)
        } else {
            self.sparse_get(base, vr)
        }
    }

    #[inline(never)]
    fn sparse_get(&self, base: BaseType, vr: u32) -> Option<&VarInfo> {
        self.sparse.get(&(base, vr))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use fmi2::description::ScalarVariable;

    fn variable(
        name: &str,
        vr: u32,
        causality: Causality,
        initial: Option<Initial>,
    ) -> ScalarVariable {
        ScalarVariable {
            name: name.to_string(),
            value_reference: vr,
            description: None,
            causality,
            variability: Variability::Fixed,
            initial,
            can_handle_multiple_set_per_time_instant: None,
            kind: VariableKind::Real {
                declared_type: None,
                attributes: Default::default(),
                start: Some(1.0),
                derivative: None,
                reinit: false,
            },
        }
    }

    #[test]
    fn an_omitted_initial_takes_the_standards_default() {
        // A parameter without `initial` is exact (FMI 2.0, 2.2.7), so it
        // may be set before and during initialisation; a calculated
        // parameter without one is calculated, so it may not.
        let d = ModelDescription {
            model_variables: vec![
                variable("p", 0, Causality::Parameter, None),
                variable("c", 1, Causality::CalculatedParameter, None),
            ],
            ..ModelDescription::default()
        };
        let t = VarTable::of(&d, &InstanceClocks::of(&d));
        let p = t.get(BaseType::Real, 0).unwrap();
        assert_eq!(p.initial, Some(Initial::Exact));
        assert!(p.settable(Phase::Instantiated) && p.settable(Phase::InitializationMode));
        let c = t.get(BaseType::Real, 1).unwrap();
        assert_eq!(c.initial, Some(Initial::Calculated));
        assert!(!c.settable(Phase::Instantiated));
    }
}
