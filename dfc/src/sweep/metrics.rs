//! Per-case metrics, computed as the rows come: a run of a sweep keeps no
//! time history beyond what a metric needs (the settling time keeps its
//! variable's samples, since the band is relative to the final value).

use master::cosim::Sink;

use super::study::{CheckedMetric, MetricKind};

/// One metric's running state.
#[derive(Debug, Clone)]
struct Acc {
    /// The run's column it reads (none for `damping`).
    column: Option<usize>,
    kind: MetricKind,
    after: f64,
    n: u64,
    sum_sq: f64,
    max: f64,
    min: f64,
    max_abs: f64,
    first: f64,
    last: f64,
    /// `(time, value)`, for the settling time only.
    history: Vec<(f64, f64)>,
    start: f64,
}

/// A sink that measures a case: one accumulator per metric. When a
/// divergence metric passes its limit, the sink stops the run (an I/O
/// error the sweep recognises by [`MetricSink::diverged`]).
#[derive(Debug, Clone)]
pub struct MetricSink {
    accs: Vec<Acc>,
    /// The first divergence: (metric, time, value).
    diverged: Option<(usize, f64, f64)>,
}

/// The message of the error that stops a diverged case.
pub const DIVERGED: &str = "the case diverged";

impl MetricSink {
    /// A sink for `metrics`, whose variables are recorded in the run's
    /// columns `columns` (positions in the run's record list).
    pub fn new(metrics: &[CheckedMetric], columns: &[Option<usize>]) -> MetricSink {
        MetricSink {
            accs: metrics
                .iter()
                .zip(columns)
                .map(|(m, &c)| Acc {
                    column: c,
                    kind: m.kind.clone(),
                    after: m.after,
                    n: 0,
                    sum_sq: 0.0,
                    max: f64::NEG_INFINITY,
                    min: f64::INFINITY,
                    max_abs: 0.0,
                    first: f64::NAN,
                    last: f64::NAN,
                    history: Vec::new(),
                    start: f64::NAN,
                })
                .collect(),
            diverged: None,
        }
    }

    /// Whether (and where) a divergence limit stopped the run.
    pub fn diverged(&self) -> Option<(usize, f64, f64)> {
        self.diverged
    }

    /// One value per metric. A diverged case reports 1 for its divergence
    /// metrics and NaN for what the unfinished run cannot tell.
    pub fn values(&self) -> Vec<f64> {
        let stopped = self.diverged.is_some();
        self.accs
            .iter()
            .map(|a| {
                let diverged = matches!(a.kind, MetricKind::Diverged(_));
                if diverged {
                    return if stopped { 1.0 } else { 0.0 };
                }
                if stopped || a.n == 0 {
                    return f64::NAN;
                }
                match a.kind {
                    MetricKind::Diverged(_) | MetricKind::Damping { .. } => f64::NAN,
                    MetricKind::Peak => a.max_abs,
                    MetricKind::Rms => (a.sum_sq / a.n as f64).sqrt(),
                    MetricKind::PeakToPeak => a.max - a.min,
                    MetricKind::Final => a.last,
                    MetricKind::Saturations => a.last - a.first,
                    MetricKind::Overshoot => overshoot(a.first, a.last, a.min, a.max),
                    MetricKind::SettlingTime(band) => {
                        let tol = band * a.last.abs();
                        a.history
                            .iter()
                            .rev()
                            .find(|(_, x)| (x - a.last).abs() > tol)
                            .map_or(a.start, |(t, _)| *t)
                    }
                }
            })
            .collect()
    }
}

/// How far a response goes past its final value, as a fraction of its
/// change from the first value: `(max - final) / (final - first)` when it
/// rises, `(final - min) / (first - final)` when it falls (a step that
/// moves a variable down overshoots below). NaN when nothing changes:
/// there is no step to overshoot.
fn overshoot(first: f64, last: f64, min: f64, max: f64) -> f64 {
    let change = last - first;
    if change > 0.0 {
        (max - last) / change
    } else if change < 0.0 {
        (last - min) / -change
    } else {
        f64::NAN
    }
}

impl Sink for MetricSink {
    fn header(&mut self, _columns: &[String], _text_columns: &[usize]) -> std::io::Result<()> {
        Ok(())
    }

    fn row(&mut self, row: &[f64], _texts: &[String]) -> std::io::Result<()> {
        let t = row[0];
        for (k, a) in self.accs.iter_mut().enumerate() {
            let Some(column) = a.column else { continue };
            let x = row[column + 1];
            if let MetricKind::Diverged(limit) = a.kind {
                // NaN is past every limit.
                let within = x.abs() <= limit;
                if !within && self.diverged.is_none() {
                    self.diverged = Some((k, t, x));
                    return Err(std::io::Error::other(DIVERGED));
                }
            }
            if t < a.after {
                continue;
            }
            if a.n == 0 {
                a.first = x;
                a.start = t;
            }
            a.n += 1;
            a.sum_sq += x * x;
            a.max = a.max.max(x);
            a.min = a.min.min(x);
            a.max_abs = a.max_abs.max(x.abs());
            a.last = x;
            if matches!(a.kind, MetricKind::SettlingTime(_)) {
                a.history.push((t, x));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::overshoot;

    #[test]
    fn overshoot_is_measured_past_the_final_value_in_the_direction_of_the_move() {
        // 0 -> 1 peaking at 1.25: 25 % (binary fractions: exact).
        assert_eq!(overshoot(0.0, 1.0, 0.0, 1.25), 0.25);
        // 0 -> -2 dipping to -2.5 (a nose-down step): 25 %, although the
        // largest value (the start, 0) is far above the final one.
        assert_eq!(overshoot(0.0, -2.0, -2.5, 0.0), 0.25);
        // Monotone: none.
        assert_eq!(overshoot(1.0, -1.0, -1.0, 1.0), 0.0);
        // From a non-zero start: the move is what counts, not the level.
        assert_eq!(overshoot(10.0, 12.0, 10.0, 12.5), 0.25);
        // No move, no step to overshoot.
        assert!(overshoot(3.0, 3.0, 2.0, 4.0).is_nan());
    }
}
