//! The one variable table of the MultirateController FMU. Reals: the
//! measurements, the commands, the outputs, then every gain entry as a
//! fixed parameter `<group>.H[i,j]` and `<group>.G[i,j]`.

use fmi2::description::{
    matrix_parameters, sampled_signal, Causality, ModelDescription, ScalarVariable, Unknown,
};

use crate::config::{ControllerConfig, Law};

/// Which matrix of a group.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gain {
    /// State feedback H.
    H,
    /// Command mixing G.
    G,
}

/// Where a variable lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Measurement `i`.
    Measurement(usize),
    /// Command `i`.
    Command(usize),
    /// Output `i`.
    Output(usize),
    /// Entry `(i, j)` of a gain of group `g`.
    Entry(usize, Gain, usize, usize),
}

fn signal(
    name: &str,
    vr: usize,
    (unit, display): (&Option<String>, &Option<String>),
    description: &Option<String>,
    causality: Causality,
) -> ScalarVariable {
    sampled_signal(
        name,
        vr as u32,
        description.clone(),
        causality,
        (unit.clone(), display.clone()),
    )
}

/// The table.
pub fn table(cfg: &ControllerConfig, law: &Law) -> Vec<(ScalarVariable, Slot)> {
    let mut out = Vec::new();
    let mut vr = 0;
    for (i, s) in cfg.measurements.iter().enumerate() {
        out.push((
            signal(
                &s.name,
                vr,
                (&s.unit, &s.display_unit),
                &s.description,
                Causality::Input,
            ),
            Slot::Measurement(i),
        ));
        vr += 1;
    }
    for (i, s) in cfg.commands.iter().enumerate() {
        out.push((
            signal(
                &s.name,
                vr,
                (&s.unit, &s.display_unit),
                &s.description,
                Causality::Input,
            ),
            Slot::Command(i),
        ));
        vr += 1;
    }
    for (i, s) in cfg.outputs.iter().enumerate() {
        out.push((
            signal(
                &s.name,
                vr,
                (&s.unit, &s.display_unit),
                &s.description,
                Causality::Output,
            ),
            Slot::Output(i),
        ));
        vr += 1;
    }
    for (g, group) in law.groups.iter().enumerate() {
        for (which, mat, what) in [
            (Gain::H, &group.h, "state feedback gain"),
            (Gain::G, &group.g, "command mixing"),
        ] {
            let name = format!(
                "{}.{}",
                group.name,
                if which == Gain::H { "H" } else { "G" }
            );
            for (v, (i, j)) in matrix_parameters(
                &name,
                &format!("{} {what}", group.name),
                mat.nrows(),
                mat.ncols(),
                vr as u32,
                |i, j| mat[(i, j)],
            ) {
                out.push((v, Slot::Entry(g, which, i, j)));
            }
            vr += mat.len();
        }
    }
    out
}

/// The description, GUID included.
pub fn description(
    cfg: &ControllerConfig,
    law: &Law,
    table: &[(ScalarVariable, Slot)],
) -> ModelDescription {
    // Checked by `validate`, which every path to a description passes.
    let units = cfg.unit_definitions("").unwrap_or_default();
    let k = cfg.measurements.len();
    // Output i depends directly on what an undelayed group reads with a
    // non-zero coefficient onto it.
    let outputs: Vec<Unknown> = table
        .iter()
        .enumerate()
        .filter_map(|(idx, (_, slot))| {
            let Slot::Output(i) = slot else { return None };
            let mut deps = Vec::new();
            for (j, _) in cfg.measurements.iter().enumerate() {
                if law.groups.iter().any(|g| {
                    g.delay == 0
                        && g.inputs
                            .iter()
                            .enumerate()
                            .any(|(c, &m)| m == j && g.h[(*i, c)] != 0.0)
                }) {
                    deps.push(j as u32 + 1);
                }
            }
            for (c, _) in cfg.commands.iter().enumerate() {
                if law
                    .groups
                    .iter()
                    .any(|g| g.delay == 0 && g.g[(*i, c)] != 0.0)
                {
                    deps.push((k + c) as u32 + 1);
                }
            }
            Some(Unknown {
                index: idx as u32 + 1,
                dependencies: Some(deps),
                dependencies_kind: None,
            })
        })
        .collect();
    fmi_export::Parts {
        name: cfg.name.clone(),
        description: cfg.description.clone(),
        units,
        variables: table.iter().map(|(v, _)| v.clone()).collect(),
        outputs,
        stop_time: 10.0,
        step: Some(cfg.base_period),
        // Every group updates on a frame, so the frame schedule holds all
        // of the law's instants.
        sampling: vec![fmi2::description::Sampling {
            period: law.frame_ticks as f64 * cfg.tick,
            offset: 0.0,
        }],
        model_exchange: None,
    }
    .build()
}
