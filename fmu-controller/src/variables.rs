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

/// The FMI 3.0 clocks: one periodic input clock per distinct update
/// period of the rate groups, fastest first (its `priority` is its
/// place: 0 runs first, rate-monotonic).
#[derive(Debug, Clone, PartialEq)]
pub struct ClockPlan {
    /// Each clock's period as a multiple of the base frame.
    pub multiples: Vec<u64>,
    /// Each group's clock.
    pub of: Vec<usize>,
    /// Each clock's name: the rate groups it runs, joined by `_`, then
    /// `.clock` (`stability_augmentation.clock`).
    pub names: Vec<String>,
}

impl ClockPlan {
    /// The clocks of `law`.
    pub fn of(law: &Law) -> ClockPlan {
        let multiples = crate::config::clock_multiples(&law.groups);
        let of: Vec<usize> = law
            .groups
            .iter()
            .map(|g| multiples.iter().position(|&m| m == g.multiple).unwrap_or(0))
            .collect();
        let names = (0..multiples.len())
            .map(|k| {
                let names: Vec<&str> = law
                    .groups
                    .iter()
                    .zip(&of)
                    .filter(|(_, c)| **c == k)
                    .map(|(g, _)| g.name.as_str())
                    .collect();
                format!("{}.clock", names.join("_"))
            })
            .collect();
        ClockPlan {
            multiples,
            of,
            names,
        }
    }
}

/// The clocks and what they clock: a measurement by the clocks of the
/// groups that read it, a command and an output by every clock (each
/// group mixes every command and adds to every output).
fn clocks(cfg: &ControllerConfig, law: &Law) -> fmi2::description::clocks::Clocks {
    use fmi_export::parts::{clocked, periodic_clock};
    let ClockPlan {
        multiples,
        of,
        names,
    } = ClockPlan::of(law);
    let clocks = multiples
        .iter()
        .zip(names)
        .enumerate()
        .map(|(k, (&m, name))| {
            // The period as the decimal a user writes: m base periods,
            // printed to 12 places (whole microseconds and finer).
            let period = m as f64 * cfg.base_period;
            let period = format!("{period:.12}").parse().unwrap_or(period);
            let mut c = periodic_clock(
                k,
                name,
                format!(
                    "the rate group(s) updated every {m} base frame(s) of {} s",
                    cfg.base_period
                ),
                period,
                0.0,
            );
            c.priority = Some(k as u32);
            c
        })
        .collect();
    let every: Vec<usize> = (0..multiples.len()).collect();
    let (k, c, m) = (
        cfg.measurements.len(),
        cfg.commands.len(),
        cfg.outputs.len(),
    );
    let mut clocked_vars = Vec::new();
    for j in 0..k {
        let mut by: Vec<usize> = law
            .groups
            .iter()
            .zip(&of)
            .filter(|(g, _)| g.inputs.contains(&j))
            .map(|(_, &c)| c)
            .collect();
        by.sort_unstable();
        by.dedup();
        if !by.is_empty() {
            clocked_vars.push(clocked(j, &by));
        }
    }
    for position in (k..k + c).chain(k + c..k + c + m) {
        clocked_vars.push(clocked(position, &every));
    }
    fmi2::description::clocks::Clocks {
        clocks,
        clocked: clocked_vars,
    }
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
        // The configured base period, which `validate` checked is whole
        // ticks: 12 500 ticks of 1 us is written 0.0125, not as their
        // product 0.012499999999999999.
        sampling: vec![fmi2::description::Sampling {
            period: cfg.base_period,
            offset: 0.0,
        }],
        model_exchange: None,
        clocks: clocks(cfg, law),
        // Each rate group is a model partition, for a scheduler that runs
        // them as tasks.
        scheduled_execution: true,
    }
    .build()
}
