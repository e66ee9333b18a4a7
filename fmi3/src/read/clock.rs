//! One FMI 3.0 `<Clock>` element, and the `clocks` attribute of the
//! variables a clock clocks.
//!
//! The attributes are the schema's (`fmi3ClockAttributes`), with the
//! rules the standard's text adds, each refused at its element:
//! - a clock's causality is input, output or local, and its variability
//!   discrete (the default);
//! - `intervalVariability` is required;
//! - a periodic clock's timing is in seconds (`intervalDecimal`,
//!   `shiftDecimal`), or, with `supportsFraction`, in counts of
//!   `1/resolution` seconds (`intervalCounter`, `shiftCounter`,
//!   `resolution` required); an interval is positive, a shift not
//!   negative and smaller than the interval;
//! - a `constant` clock gives its interval (nobody could set it);
//! - an aperiodic clock (changing, countdown, triggered) gives no
//!   interval or shift: its ticks are not in the description.
//!
//! Not supported, and refused with the reason: a clock of a declared
//! type (`<ClockType>`), an array of clocks, a clock clocked by another.
//! A clocked variable's clocks must be clocks of the description and its
//! variability discrete; `previous` (clocked states) is not supported.

use fmi2::description::clocks::{Clock, IntervalVariability, Timing};
use fmi2::description::{Causality, ReadError};
use fmi2::xml::Element;

use super::variable::unsupported;

/// Reads one `<Clock>`.
pub(super) fn read(v: &Element) -> Result<Clock, ReadError> {
    let name = v.required("name")?;
    let here = |what: String| v.err(format!("<Clock name=\"{name}\">: {what}"));
    let value_reference: u32 = v
        .parse("valueReference")?
        .ok_or_else(|| v.err("<Clock> lacks the required attribute 'valueReference'"))?;
    if v.attr("declaredType").is_some() {
        return Err(unsupported(v, "a clock of a declared type (<ClockType>)"));
    }
    if v.child("Dimension").is_some() {
        return Err(unsupported(v, "an array of clocks"));
    }
    if v.attr("clocks").is_some() {
        return Err(unsupported(v, "a clock clocked by another clock"));
    }
    let causality = v
        .enumerated::<Causality>("causality")?
        .unwrap_or(Causality::Local);
    if !matches!(
        causality,
        Causality::Input | Causality::Output | Causality::Local
    ) {
        return Err(here(format!(
            "causality {} is not a clock's (input, output or local)",
            causality.as_str()
        )));
    }
    if let Some(variability) = v.attr("variability") {
        if variability != "discrete" {
            return Err(here(format!(
                "variability {variability} is not a clock's (discrete)"
            )));
        }
    }
    let interval_variability: IntervalVariability =
        v.enumerated("intervalVariability")?.ok_or_else(|| {
            here("the required attribute 'intervalVariability' is missing".to_string())
        })?;
    let timing = timing(v, &here)?;
    if !interval_variability.is_periodic() {
        let given = [
            "intervalDecimal",
            "shiftDecimal",
            "intervalCounter",
            "shiftCounter",
        ]
        .into_iter()
        .find(|a| v.attr(a).is_some());
        if let Some(first) = given {
            return Err(here(format!(
                "{first} is for periodic clocks (constant, fixed, tunable); a {interval_variability} clock's ticks are not in the description"
            )));
        }
    }
    if interval_variability == IntervalVariability::Constant && timing.interval().is_none() {
        return Err(here(format!(
            "a constant clock gives its interval ({})",
            if matches!(timing, Timing::Fraction { .. }) {
                "intervalCounter, as it supports fractions"
            } else {
                "intervalDecimal"
            }
        )));
    }
    if let Some(interval) = timing.interval() {
        if timing.shift() >= interval {
            return Err(here(format!(
                "the shift ({} s) is not smaller than the interval ({interval} s)",
                timing.shift()
            )));
        }
    }
    Ok(Clock {
        name: name.clone(),
        value_reference,
        description: v.string("description"),
        causality,
        interval_variability,
        timing,
        can_be_deactivated: v.boolean("canBeDeactivated", false)?,
        priority: v.parse("priority")?,
    })
}

/// The timing attributes: in counts with `supportsFraction`, in seconds
/// otherwise.
fn timing(v: &Element, here: &dyn Fn(String) -> ReadError) -> Result<Timing, ReadError> {
    if v.boolean("supportsFraction", false)? {
        let resolution: u64 = v.parse("resolution")?.ok_or_else(|| {
            here(
                "a clock that supports fractions gives its resolution (counts per second)"
                    .to_string(),
            )
        })?;
        if resolution == 0 {
            return Err(here(
                "resolution 0 is not a number of counts per second".to_string(),
            ));
        }
        let interval: Option<u64> = v.parse("intervalCounter")?;
        if interval == Some(0) {
            return Err(here("intervalCounter 0 is not an interval".to_string()));
        }
        return Ok(Timing::Fraction {
            interval,
            shift: v.parse("shiftCounter")?.unwrap_or(0),
            resolution,
        });
    }
    for counter in ["intervalCounter", "shiftCounter", "resolution"] {
        if v.attr(counter).is_some() {
            return Err(here(format!(
                "{counter} is for a clock that supports fractions (supportsFraction=\"true\")"
            )));
        }
    }
    let interval = v.real("intervalDecimal")?;
    if let Some(t) = interval.filter(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(here(format!("intervalDecimal {t} is not a positive time")));
    }
    let shift = v.real("shiftDecimal")?.unwrap_or(0.0);
    if !(shift.is_finite() && shift >= 0.0) {
        return Err(here(format!("shiftDecimal {shift} is not a time from 0")));
    }
    Ok(Timing::Decimal { interval, shift })
}

/// The `clocks` attribute of a variable element: the value references of
/// its clocks (checked against the description's clocks once all are
/// read), or none. `float` is whether the variable is a Float32 or
/// Float64, whose variability is continuous unless it says otherwise.
pub(super) fn clocks_of(v: &Element, float: bool) -> Result<Option<Vec<u32>>, ReadError> {
    let Some(list) = v.attr("clocks") else {
        return Ok(None);
    };
    let name = v.attr("name").unwrap_or("?");
    let here = |what: String| v.err(format!("<{} name=\"{name}\">: {what}", v.name));
    let refs = list
        .split_ascii_whitespace()
        .map(|r| {
            r.parse::<u32>().map_err(|_| {
                here(format!(
                    "clocks lists '{r}', which is not a value reference"
                ))
            })
        })
        .collect::<Result<Vec<u32>, _>>()?;
    if refs.is_empty() {
        return Err(here("clocks lists no clock".to_string()));
    }
    let variability =
        v.attr("variability")
            .unwrap_or(if float { "continuous" } else { "discrete" });
    if variability != "discrete" {
        return Err(here(format!(
            "a clocked variable's variability is discrete, not {variability}"
        )));
    }
    Ok(Some(refs))
}
