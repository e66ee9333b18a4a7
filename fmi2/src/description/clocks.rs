//! FMI 3.0's clocks, beside the description's scalars: the `<Clock>`
//! variables and which variables each one clocks (their `clocks`
//! attribute).
//!
//! A clock has no value class of FMI 2.0's (it is active or not, at an
//! instant), so it is not a [`ScalarVariable`](super::ScalarVariable):
//! it lives here, and every reader and check that walks the scalars
//! leaves it alone. An FMI 2.0 description has none.

use std::fmt;
use std::str::FromStr;

/// `intervalVariability`: when a clock ticks, and who knows its interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntervalVariability {
    /// Periodic, with the interval the description gives.
    Constant,
    /// Periodic, the interval set (or read) before the run and kept.
    Fixed,
    /// Periodic, the interval may change at an event of the clock.
    Tunable,
    /// Ticks when the FMU says, each interval announced at the last tick.
    Changing,
    /// Ticks once, after an interval the FMU announces.
    Countdown,
    /// Ticks at events only the FMU (an output clock) or the importer (an
    /// input clock) knows.
    Triggered,
}

impl IntervalVariability {
    /// The attribute value.
    pub fn as_str(self) -> &'static str {
        match self {
            IntervalVariability::Constant => "constant",
            IntervalVariability::Fixed => "fixed",
            IntervalVariability::Tunable => "tunable",
            IntervalVariability::Changing => "changing",
            IntervalVariability::Countdown => "countdown",
            IntervalVariability::Triggered => "triggered",
        }
    }

    /// Whether the clock ticks with a period (constant, fixed, tunable).
    pub fn is_periodic(self) -> bool {
        matches!(
            self,
            IntervalVariability::Constant
                | IntervalVariability::Fixed
                | IntervalVariability::Tunable
        )
    }
}

impl FromStr for IntervalVariability {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "constant" => IntervalVariability::Constant,
            "fixed" => IntervalVariability::Fixed,
            "tunable" => IntervalVariability::Tunable,
            "changing" => IntervalVariability::Changing,
            "countdown" => IntervalVariability::Countdown,
            "triggered" => IntervalVariability::Triggered,
            other => {
                return Err(format!(
                "unknown intervalVariability '{other}' (constant, fixed, tunable, changing, countdown or triggered)"
            ))
            }
        })
    }
}

impl fmt::Display for IntervalVariability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A periodic clock's timing as the description gives it: in seconds
/// (`intervalDecimal`, `shiftDecimal`), or, for a clock that supports
/// fractions, in counts of `1 / resolution` seconds, which is exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Timing {
    /// `intervalDecimal` (if given) and `shiftDecimal` (default 0).
    Decimal {
        /// The interval in seconds, when the description gives one.
        interval: Option<f64>,
        /// The shift of the first tick in seconds.
        shift: f64,
    },
    /// `intervalCounter` (if given), `shiftCounter` (default 0) and
    /// `resolution` (ticks of the counter per second).
    Fraction {
        /// The interval in counts, when the description gives one.
        interval: Option<u64>,
        /// The shift in counts.
        shift: u64,
        /// Counts per second.
        resolution: u64,
    },
}

impl Timing {
    /// The interval in seconds, when the description gives one.
    pub fn interval(&self) -> Option<f64> {
        match *self {
            Timing::Decimal { interval, .. } => interval,
            Timing::Fraction {
                interval,
                resolution,
                ..
            } => interval.map(|n| n as f64 / resolution as f64),
        }
    }

    /// The shift in seconds.
    pub fn shift(&self) -> f64 {
        match *self {
            Timing::Decimal { shift, .. } => shift,
            Timing::Fraction {
                shift, resolution, ..
            } => shift as f64 / resolution as f64,
        }
    }
}

/// One `<Clock>` variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Clock {
    /// Its name.
    pub name: String,
    /// Its value reference (FMI 3.0's one space).
    pub value_reference: u32,
    /// Its description.
    pub description: Option<String>,
    /// Input (the importer activates it), output (the FMU does) or local.
    pub causality: super::Causality,
    /// `intervalVariability`.
    pub interval_variability: IntervalVariability,
    /// The timing the description gives (for a periodic clock).
    pub timing: Timing,
    /// `canBeDeactivated`.
    pub can_be_deactivated: bool,
    /// `priority` (Scheduled Execution: a lower number runs first).
    pub priority: Option<u32>,
}

/// The scalars of one clocked variable (an array's elements and its
/// aliases' included) and its clocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Clocked {
    /// The 1-based index of its first scalar among the model variables.
    pub first: u32,
    /// How many scalars, from `first` on.
    pub count: u32,
    /// The value references of its clocks, in the order of its `clocks`
    /// attribute.
    pub clocks: Vec<u32>,
}

impl Clocked {
    /// The 0-based positions of its scalars among `len` model variables
    /// (cut to them, should the data name more).
    pub fn range(&self, len: usize) -> std::ops::Range<usize> {
        let from = (self.first as usize).saturating_sub(1).min(len);
        from..(from + self.count as usize).min(len)
    }
}

/// The clocks of a description and the variables they clock.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Clocks {
    /// Every `<Clock>`, in document order.
    pub clocks: Vec<Clock>,
    /// Every clocked variable, in document order.
    pub clocked: Vec<Clocked>,
}

impl Clocks {
    /// Whether the description has no clock.
    pub fn is_empty(&self) -> bool {
        self.clocks.is_empty()
    }

    /// The clock with value reference `vr`.
    pub fn by_reference(&self, vr: u32) -> Option<&Clock> {
        self.clocks.iter().find(|c| c.value_reference == vr)
    }
}
