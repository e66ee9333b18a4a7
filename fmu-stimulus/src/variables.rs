//! The one variable table of the Stimulus FMU, source of both the
//! description and the dispatch. Reals: the outputs (value references
//! 0..N), then each signal's numeric settings as fixed parameters
//! `<signal>.<field>`, in signal order.

use fmi2::description::{
    Causality, Initial, ModelDescription, RealAttributes, ScalarVariable, Unknown, Variability,
    VariableKind,
};

use crate::config::{Field, Kind, StimulusConfig};

/// Where a variable lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Signal `i`'s output.
    Output(usize),
    /// A setting of signal `i`.
    Setting(usize, Field),
}

/// The table: each variable with its slot.
pub fn table(cfg: &StimulusConfig) -> Vec<(ScalarVariable, Slot)> {
    let mut out = Vec::new();
    for (i, s) in cfg.signals.iter().enumerate() {
        // Piecewise-constant signals change only at instants; ramps, sines
        // and linear tables change continuously.
        let continuous = matches!(s.kind, Kind::Ramp | Kind::Sine)
            || (s.kind == Kind::Table
                && s.interpolation != Some(crate::config::Interpolation::Hold));
        out.push((
            ScalarVariable {
                name: s.name.clone(),
                value_reference: i as u32,
                description: s.description.clone(),
                causality: Causality::Output,
                variability: if continuous {
                    Variability::Continuous
                } else {
                    Variability::Discrete
                },
                initial: Some(Initial::Calculated),
                can_handle_multiple_set_per_time_instant: None,
                kind: VariableKind::Real {
                    declared_type: None,
                    attributes: RealAttributes {
                        unit: s.unit.clone(),
                        display_unit: s.display_unit.clone(),
                        ..RealAttributes::default()
                    },
                    start: None,
                    derivative: None,
                    reinit: false,
                },
            },
            Slot::Output(i),
        ));
    }
    for (i, s) in cfg.signals.iter().enumerate() {
        for (f, _) in s.kind.fields() {
            let vr = out.len() as u32;
            let unit = if f.is_time() {
                Some("s".to_string())
            } else if matches!(f, Field::Value | Field::Amplitude | Field::Offset) {
                s.unit.clone()
            } else {
                None
            };
            out.push((
                ScalarVariable {
                    name: format!("{}.{}", s.name, f.name()),
                    value_reference: vr,
                    description: Some(format!(
                        "{} of {} ({} signal)",
                        f.name(),
                        s.name,
                        s.kind.name()
                    )),
                    causality: Causality::Parameter,
                    variability: Variability::Fixed,
                    initial: Some(Initial::Exact),
                    can_handle_multiple_set_per_time_instant: None,
                    kind: VariableKind::Real {
                        declared_type: None,
                        attributes: RealAttributes {
                            unit,
                            ..RealAttributes::default()
                        },
                        start: Some(s.value_of(*f)),
                        derivative: None,
                        reinit: false,
                    },
                },
                Slot::Setting(i, *f),
            ));
        }
    }
    out
}

/// The description, GUID included.
pub fn description(cfg: &StimulusConfig, table: &[(ScalarVariable, Slot)]) -> ModelDescription {
    // Checked by `validate`, which every path to a description passes.
    let units = cfg.unit_definitions("").unwrap_or_default();
    // No inputs: no output depends on anything directly.
    let outputs = table
        .iter()
        .enumerate()
        .filter(|(_, (_, slot))| matches!(slot, Slot::Output(_)))
        .map(|(k, _)| Unknown {
            index: k as u32 + 1,
            dependencies: Some(Vec::new()),
            dependencies_kind: None,
        })
        .collect();
    fmi_export::Parts {
        name: cfg.name.clone(),
        description: cfg.description.clone(),
        units,
        variables: table.iter().map(|(v, _)| v.clone()).collect(),
        outputs,
        stop_time: cfg.stop_time,
        step: Some(cfg.step),
        // Outputs are exact at any communication point: no instant needs
        // to be on the grid.
        sampling: Vec::new(),
        model_exchange: None,
        clocks: Default::default(),
        scheduled_execution: false,
    }
    .build()
}
