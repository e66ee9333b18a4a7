//! The one variable table of the ZohQuantiser FMU, source of both the
//! description and the dispatch. Reals: the inputs (value references
//! 0..N), then the held outputs `<name>_out` (N..2N). Integers: the codes
//! `<name>_code` (0..N), then `saturations` (N).

use fmi2::description::{
    sampled_signal, Causality, Initial, ModelDescription, ScalarVariable, Unknown, Variability,
    VariableKind,
};

use crate::config::ZohConfig;

/// Where a variable lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// Channel input.
    Input(usize),
    /// Channel held output.
    Output(usize),
    /// Channel code.
    Code(usize),
    /// Count of overflowed samples.
    Saturations,
}

/// The table: each variable with its slot.
pub fn table(cfg: &ZohConfig) -> Vec<(ScalarVariable, Slot)> {
    let n = cfg.channels.len();
    let real = |name: String,
                vr: usize,
                description: Option<String>,
                causality: Causality,
                c: &crate::config::ChannelConfig| {
        sampled_signal(
            &name,
            vr as u32,
            description,
            causality,
            (c.unit.clone(), c.display_unit.clone()),
        )
    };
    let integer = |name: String, vr: usize, description: String| ScalarVariable {
        name,
        value_reference: vr as u32,
        description: Some(description),
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        can_handle_multiple_set_per_time_instant: None,
        kind: VariableKind::Integer {
            declared_type: None,
            quantity: None,
            min: Some(0),
            max: None,
            start: None,
        },
    };
    let mut out = Vec::new();
    for (i, c) in cfg.channels.iter().enumerate() {
        out.push((
            real(
                c.name.clone(),
                i,
                c.description.clone(),
                Causality::Input,
                c,
            ),
            Slot::Input(i),
        ));
    }
    for (i, c) in cfg.channels.iter().enumerate() {
        out.push((
            real(
                format!("{}_out", c.name),
                n + i,
                Some(format!("sampled, quantised and held {}", c.name)),
                Causality::Output,
                c,
            ),
            Slot::Output(i),
        ));
    }
    for (i, c) in cfg.channels.iter().enumerate() {
        out.push((
            integer(
                format!("{}_code", c.name),
                i,
                format!("converter code of {} (0 for an ideal channel)", c.name),
            ),
            Slot::Code(i),
        ));
    }
    out.push((
        integer(
            "saturations".to_string(),
            n,
            "samples that fell outside a channel's range (saturated or wrapped)".to_string(),
        ),
        Slot::Saturations,
    ));
    out
}

/// The FMI 3.0 clocks: one periodic input clock per distinct (period,
/// offset) of the channels that have a period, in the order the channels
/// first name them, and each channel's clock (none for a channel that
/// samples every step).
pub fn clock_plan(cfg: &ZohConfig) -> (Vec<(f64, f64)>, Vec<Option<usize>>) {
    let mut clocks: Vec<(f64, f64)> = Vec::new();
    let of = cfg
        .channels
        .iter()
        .map(|c| {
            (c.period > 0.0).then(|| {
                let key = (c.period, c.offset);
                clocks.iter().position(|&k| k == key).unwrap_or_else(|| {
                    clocks.push(key);
                    clocks.len() - 1
                })
            })
        })
        .collect();
    (clocks, of)
}

/// A clock's name: `sample_<period>` and, with an offset,
/// `_from_<offset>` (times as [`fmi_export::parts::time_name`]).
pub fn clock_name((period, offset): (f64, f64)) -> String {
    use fmi_export::parts::time_name;
    if offset > 0.0 {
        format!("sample_{}_from_{}", time_name(period), time_name(offset))
    } else {
        format!("sample_{}", time_name(period))
    }
}

/// The clocks and what they clock: channel `i`'s input, held output and
/// code, by its clock.
fn clocks(cfg: &ZohConfig) -> fmi2::description::clocks::Clocks {
    use fmi_export::parts::{clocked, periodic_clock};
    let (plan, of) = clock_plan(cfg);
    let n = cfg.channels.len();
    let clocks = plan
        .iter()
        .enumerate()
        .map(|(k, &(period, offset))| {
            let names: Vec<&str> = cfg
                .channels
                .iter()
                .zip(&of)
                .filter(|(_, c)| **c == Some(k))
                .map(|(ch, _)| ch.name.as_str())
                .collect();
            periodic_clock(
                k,
                clock_name((period, offset)),
                format!(
                    "the sample instants of {}: every {period} s from {offset} s",
                    names.join(", ")
                ),
                period,
                offset,
            )
        })
        .collect();
    let mut clocked_vars = Vec::new();
    for base in [0, n, 2 * n] {
        for (i, k) in of.iter().enumerate() {
            if let Some(k) = k {
                clocked_vars.push(clocked(base + i, &[*k]));
            }
        }
    }
    fmi2::description::clocks::Clocks {
        clocks,
        clocked: clocked_vars,
    }
}

/// The description, GUID included.
pub fn description(cfg: &ZohConfig, table: &[(ScalarVariable, Slot)]) -> ModelDescription {
    // Checked by `validate`, which every path to a description passes.
    let units = cfg.unit_definitions("").unwrap_or_default();
    // The held output and the code of channel i depend directly on input i
    // (a sample instant on a communication point takes that instant's
    // input); the saturation count only on committed samples.
    let outputs: Vec<Unknown> = table
        .iter()
        .enumerate()
        .filter_map(|(k, (_, slot))| {
            let deps = match slot {
                Slot::Output(i) | Slot::Code(i) => vec![*i as u32 + 1],
                Slot::Saturations => vec![],
                Slot::Input(_) => return None,
            };
            Some(Unknown {
                index: k as u32 + 1,
                dependencies: Some(deps),
                dependencies_kind: None,
            })
        })
        .collect();
    // Every channel with a period declares its schedule; the default step
    // is the largest one that holds all sample instants (the greatest
    // common divisor of the periods and offsets, in ticks).
    let mut sampling: Vec<fmi2::description::Sampling> = Vec::new();
    let mut gcd_ticks = 0u64;
    for c in cfg.channels.iter().filter(|c| c.period > 0.0) {
        let sm = fmi2::description::Sampling {
            period: c.period,
            offset: c.offset,
        };
        if !sampling.contains(&sm) {
            sampling.push(sm);
        }
        for v in [c.period, c.offset] {
            gcd_ticks = gcd(gcd_ticks, (v / cfg.tick).round() as u64);
        }
    }
    // The step in seconds from a declared value divided by a whole number,
    // so that 12 500 ticks of 1 us prints as 0.0125, not 0.012499999999999999.
    let step = cfg
        .channels
        .iter()
        .filter(|c| c.period > 0.0)
        .flat_map(|c| [c.period, c.offset])
        .filter(|v| *v > 0.0)
        .map(|v| v / ((v / cfg.tick).round() / gcd_ticks as f64).round())
        .next()
        .unwrap_or(gcd_ticks as f64 * cfg.tick);
    fmi_export::Parts {
        name: cfg.name.clone(),
        description: cfg.description.clone(),
        units,
        variables: table.iter().map(|(v, _)| v.clone()).collect(),
        outputs,
        stop_time: 10.0,
        step: (gcd_ticks > 0).then_some(step),
        sampling,
        model_exchange: None,
        clocks: clocks(cfg),
        scheduled_execution: false,
    }
    .build()
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
