//! Multirate sampled-data models over one program period.
//!
//! Periods are integer multiples `N_l` of a base period `h_b`; the program
//! period is `h_p = lcm(N_l) h_b`, `rho = h_p / h_b` base frames, and every
//! sampler fires at the start of the program period.
//!
//! Two models live here:
//! - [`ProgramModel`], the open loop with inputs partitioned into groups,
//!   group `l` held for `N_l` frames (METHOD section 4):
//!   `x(rho) = Phi_P x(0) + Lambda_P u_rho`, with the stacked input order
//!   spelled out by [`ProgramModel::stacked`];
//! - [`ClosedLoopProgram`], the loop closed by a [`MultirateLaw`]: groups of
//!   state feedback `c_g = G_g v - H_g x`, each recomputed every `N_g`
//!   frames and held, summed onto the inputs (`u = v - H x` convention),
//!   optionally applied a whole number of frames late (computational
//!   delay). [`simulate_law`] steps the same loop frame by frame; the two
//!   must agree, which the tests check on random systems.

use nalgebra::{DMatrix, DVector};

use crate::c2d::phi_psi;
use crate::error::{Error, Result};
use crate::linalg::{check_finite, check_period, check_shape};
use crate::statespace::{check_vector, Continuous, Discrete};

mod frames;

pub use frames::ClosedLoopProgram;
pub(crate) use frames::{stack_end, unit_start, Frames};

/// Greatest common divisor.
fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Least common multiple of positive integers, refusing overflow.
fn lcm_all(mut ns: impl Iterator<Item = usize>) -> Result<usize> {
    ns.try_fold(1usize, |acc, n| {
        (acc / gcd(acc, n))
            .checked_mul(n)
            .ok_or_else(|| Error::invalid("multirate schedule", "the program period overflows"))
    })
}

/// The integer `N` with `period = N base`, or an error naming the period.
pub fn multiple_of(what: &str, period: f64, base: f64) -> Result<usize> {
    check_period("base period", base)?;
    check_period(what, period)?;
    let ratio = period / base;
    let n = ratio.round();
    // A relative tolerance of a few hundred ulps accepts periods written in
    // decimal (0.05 / 0.0125 = 4.000000000000001) and nothing coarser.
    if n >= 1.0 && (ratio - n).abs() <= 1e-9 * n && n <= u32::MAX as f64 {
        Ok(n as usize)
    } else {
        Err(Error::NonIntegerRatio {
            what: what.to_string(),
            period,
            base,
            // Rounded for the message: the point is that it is not an
            // integer, not its last binary digits.
            ratio: (ratio * 1e9).round() / 1e9,
        })
    }
}

/// One group of inputs sampled and held together.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputGroup {
    /// Period of the group in base periods, `N_l >= 1`.
    pub multiple: usize,
    /// Indices of the plant inputs in the group.
    pub inputs: Vec<usize>,
}

/// A partition of the plant inputs into groups at integer multiples of a
/// base period.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    base_period: f64,
    groups: Vec<InputGroup>,
    frames: usize,
}

/// One entry of the stacked input vector `u_rho`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StackedEntry {
    /// Group index (0-based, in schedule order).
    pub group: usize,
    /// Sample of that group within the program period, in time order.
    pub sample: usize,
    /// Plant input index.
    pub input: usize,
    /// First base frame during which this sample is held.
    pub first_frame: usize,
}

impl Schedule {
    /// A schedule over `inputs` plant inputs. Every input must belong to
    /// exactly one group, and every multiple must be at least 1.
    pub fn new(base_period: f64, groups: Vec<InputGroup>, inputs: usize) -> Result<Self> {
        check_period("base period", base_period)?;
        if groups.is_empty() {
            return Err(Error::invalid("multirate schedule", "has no groups"));
        }
        let mut owner = vec![None; inputs];
        for (g, group) in groups.iter().enumerate() {
            if group.multiple == 0 {
                return Err(Error::invalid(
                    format!("group {g} of the multirate schedule"),
                    "its multiple of the base period must be at least 1",
                ));
            }
            for &i in &group.inputs {
                let slot = owner.get_mut(i).ok_or_else(|| {
                    Error::invalid(
                        format!("group {g} of the multirate schedule"),
                        format!("input {i} does not exist (the plant has {inputs} inputs)"),
                    )
                })?;
                if let Some(other) = *slot {
                    return Err(Error::invalid(
                        format!("group {g} of the multirate schedule"),
                        format!("input {i} is already in group {other}"),
                    ));
                }
                *slot = Some(g);
            }
        }
        if let Some(i) = owner.iter().position(Option::is_none) {
            return Err(Error::invalid(
                "multirate schedule",
                format!("input {i} belongs to no group"),
            ));
        }
        let frames = lcm_all(groups.iter().map(|g| g.multiple))?;
        Ok(Schedule {
            base_period,
            groups,
            frames,
        })
    }

    /// A schedule from periods in seconds, each of which must be an integer
    /// multiple of `base_period`.
    pub fn from_periods(
        base_period: f64,
        groups: &[(f64, Vec<usize>)],
        inputs: usize,
    ) -> Result<Self> {
        let groups = groups
            .iter()
            .enumerate()
            .map(|(g, (period, ins))| {
                Ok(InputGroup {
                    multiple: multiple_of(&format!("period of group {g}"), *period, base_period)?,
                    inputs: ins.clone(),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Self::new(base_period, groups, inputs)
    }

    /// Base period `h_b` in seconds.
    pub fn base_period(&self) -> f64 {
        self.base_period
    }
    /// The groups, in the order given.
    pub fn groups(&self) -> &[InputGroup] {
        &self.groups
    }
    /// Base frames per program period, `rho = lcm(N_l)`.
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// Program period `h_p = rho h_b` in seconds.
    pub fn program_period(&self) -> f64 {
        self.frames as f64 * self.base_period
    }

    /// The stacked input vector's entries in order: group 0's samples in
    /// time order (each sample listing the group's inputs in the order
    /// given), then group 1's, and so on. For the F-4E policy this is
    /// `[eta(0), eta(1), eta(2), eta(3), thrust(0)]`.
    pub fn stacked(&self) -> Vec<StackedEntry> {
        let mut out = Vec::new();
        for (g, group) in self.groups.iter().enumerate() {
            for sample in 0..self.frames / group.multiple {
                for &input in &group.inputs {
                    out.push(StackedEntry {
                        group: g,
                        sample,
                        input,
                        first_frame: sample * group.multiple,
                    });
                }
            }
        }
        out
    }
}

/// The open-loop model over one program period.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgramModel {
    schedule: Schedule,
    stacked: Vec<StackedEntry>,
    /// `Phi_P = Phi(h_b)^rho`.
    pub phi_p: DMatrix<f64>,
    /// `Lambda_P`: stacked inputs to the state at the end of the period.
    pub lambda_p: DMatrix<f64>,
    /// `X_P = C Phi^(rho-1)`: state at the start to the output at the last
    /// base frame of the period.
    pub x_p: DMatrix<f64>,
    /// `Theta_P`: stacked inputs to the output at the last base frame.
    pub theta_p: DMatrix<f64>,
    c: DMatrix<f64>,
    d0: DMatrix<f64>,
}

/// `Psi B_k`: which stacked entries are held during frame `k`, as a map
/// from stacked inputs to plant inputs (`m x stacked`).
fn held_selection(
    stacked: &[StackedEntry],
    schedule: &Schedule,
    k: usize,
    m: usize,
) -> DMatrix<f64> {
    let mut sel = DMatrix::zeros(m, stacked.len());
    for (col, e) in stacked.iter().enumerate() {
        let n_l = schedule.groups[e.group].multiple;
        if k / n_l == e.sample {
            sel[(e.input, col)] = 1.0;
        }
    }
    sel
}

impl ProgramModel {
    /// Builds the program-period model of `plant` under `schedule`. The
    /// plant must have as many inputs as the schedule covers.
    pub fn new(plant: &Continuous, schedule: &Schedule) -> Result<Self> {
        let m = plant.inputs();
        let covered: usize = schedule.groups.iter().map(|g| g.inputs.len()).sum();
        if covered != m {
            return Err(Error::invalid(
                "multirate schedule",
                format!("covers {covered} inputs but the plant has {m}"),
            ));
        }
        let (phi, psi) = phi_psi(plant.a(), plant.b(), schedule.base_period)?;
        let n = plant.states();
        let stacked = schedule.stacked();
        let rho = schedule.frames;
        // Propagate x(k) = M_k x(0) + L_k u_rho one base frame at a time:
        // this is x(rho) = Phi^rho x(0) + Gamma [Phi^(rho-1) ... I] B_rho u_rho
        // written as a recurrence, with Gamma B folded into Psi.
        let mut mk = DMatrix::<f64>::identity(n, n);
        let mut lk = DMatrix::<f64>::zeros(n, stacked.len());
        let mut x_p = plant.c().clone();
        let mut theta_p = plant.d() * held_selection(&stacked, schedule, 0, m);
        let d0 = theta_p.clone();
        for k in 0..rho {
            if k == rho - 1 {
                x_p = plant.c() * &mk;
                theta_p = plant.c() * &lk + plant.d() * held_selection(&stacked, schedule, k, m);
            }
            let sel = held_selection(&stacked, schedule, k, m);
            lk = &phi * lk + &psi * sel;
            mk = &phi * mk;
        }
        Ok(ProgramModel {
            schedule: schedule.clone(),
            stacked,
            phi_p: mk,
            lambda_p: lk,
            x_p,
            theta_p,
            c: plant.c().clone(),
            d0,
        })
    }

    /// The stacked input order (see [`Schedule::stacked`]).
    pub fn stacked(&self) -> &[StackedEntry] {
        &self.stacked
    }

    /// The schedule the model was built for.
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// The program-period model as a discrete quadruple whose output is read
    /// at the program instants themselves: `(Phi_P, Lambda_P, C, D B_0, h_p)`,
    /// where `B_0` selects the samples held in frame 0. This is the form
    /// whose w-plane map reproduces the source study's multirate `A_w`,
    /// `B_w` and `D_w` (its `D_w` is `-(I + Phi_P)^-1 Lambda_P` for `C = I`).
    pub fn at_program_instants(&self) -> Result<Discrete> {
        Discrete::new(
            self.phi_p.clone(),
            self.lambda_p.clone(),
            self.c.clone(),
            self.d0.clone(),
            self.schedule.program_period(),
        )
    }

    /// The program-period model whose output is the one at the last base
    /// frame of the period: `(Phi_P, Lambda_P, X_P, Theta_P, h_p)` as
    /// METHOD section 4 writes it.
    pub fn at_last_frame(&self) -> Result<Discrete> {
        Discrete::new(
            self.phi_p.clone(),
            self.lambda_p.clone(),
            self.x_p.clone(),
            self.theta_p.clone(),
            self.schedule.program_period(),
        )
    }
}

/// One group of a multirate control law.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackGroup {
    /// Update period in base frames, `N_g >= 1`.
    pub multiple: usize,
    /// State feedback gain `H_g`, inputs x states.
    pub gain: DMatrix<f64>,
    /// Command mixing `G_g`, inputs x commands.
    pub mixing: DMatrix<f64>,
}

/// A multirate state-feedback law: at frame `k`, each group with
/// `k mod N_g = 0` recomputes `c_g = G_g v(k) - H_g x(k)` and holds it; the
/// plant input is the sum of the held contributions, applied
/// `delay_frames` frames after it was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct MultirateLaw {
    base_period: f64,
    groups: Vec<FeedbackGroup>,
    delay_frames: usize,
    hold: Vec<usize>,
    frames: usize,
    states: usize,
    inputs: usize,
    commands: usize,
}

impl MultirateLaw {
    /// Validates a law: at least one group, every multiple at least 1, all
    /// gains `inputs x states` and all mixings `inputs x commands` with the
    /// same shapes, finite entries.
    pub fn new(base_period: f64, groups: Vec<FeedbackGroup>, delay_frames: usize) -> Result<Self> {
        check_period("base period", base_period)?;
        let first = groups
            .first()
            .ok_or_else(|| Error::invalid("multirate law", "has no groups"))?;
        let (m, n) = first.gain.shape();
        let p = first.mixing.ncols();
        for (g, group) in groups.iter().enumerate() {
            if group.multiple == 0 {
                return Err(Error::invalid(
                    format!("group {g} of the multirate law"),
                    "its multiple of the base period must be at least 1",
                ));
            }
            check_shape(
                &format!("H of group {g}"),
                &group.gain,
                m,
                n,
                "inputs x states",
            )?;
            check_shape(
                &format!("G of group {g}"),
                &group.mixing,
                m,
                p,
                "inputs x commands",
            )?;
            check_finite(&format!("H of group {g}"), &group.gain)?;
            check_finite(&format!("G of group {g}"), &group.mixing)?;
        }
        let frames = lcm_all(groups.iter().map(|g| g.multiple))?;
        Ok(MultirateLaw {
            base_period,
            groups,
            delay_frames,
            hold: vec![1; m],
            frames,
            states: n,
            inputs: m,
            commands: p,
        })
    }

    /// The same law with each plant input sampled and held by its converter
    /// (DAC) every `hold[i]` base frames: input `i` takes the law's output
    /// at frames `k` with `k mod hold[i] = 0` and holds it in between. The
    /// default, 1 for every input, applies the law's output at every frame.
    pub fn with_input_hold(mut self, hold: Vec<usize>) -> Result<Self> {
        if hold.len() != self.inputs {
            return Err(Error::invalid(
                "input hold",
                format!("gives {} multiples for {} inputs", hold.len(), self.inputs),
            ));
        }
        if let Some(i) = hold.iter().position(|&h| h == 0) {
            return Err(Error::invalid(
                "input hold",
                format!("input {i} has a multiple of 0"),
            ));
        }
        self.frames = lcm_all(
            self.groups
                .iter()
                .map(|g| g.multiple)
                .chain(hold.iter().copied()),
        )?;
        self.hold = hold;
        Ok(self)
    }

    /// Base period in seconds.
    pub fn base_period(&self) -> f64 {
        self.base_period
    }
    /// The groups in order.
    pub fn groups(&self) -> &[FeedbackGroup] {
        &self.groups
    }
    /// Computational delay in base frames.
    pub fn delay_frames(&self) -> usize {
        self.delay_frames
    }
    /// Base frames per program period.
    pub fn frames(&self) -> usize {
        self.frames
    }
    /// Number of commands `v`.
    pub fn commands(&self) -> usize {
        self.commands
    }
    /// Base frames each plant input's converter holds its value (1: every
    /// frame).
    pub fn input_hold(&self) -> &[usize] {
        &self.hold
    }

    /// Whether some group feeds the state back to plant input `input`
    /// (a non-zero entry in its row of `H`): whether there is a loop to
    /// break there.
    pub fn feeds_back(&self, input: usize) -> bool {
        self.groups
            .iter()
            .any(|g| input < g.gain.nrows() && g.gain.row(input).iter().any(|v| *v != 0.0))
    }

    pub(crate) fn check_plant(&self, plant: &Continuous) -> Result<()> {
        if plant.states() != self.states || plant.inputs() != self.inputs {
            return Err(Error::Dimension {
                what: "gains of the multirate law".to_string(),
                expected: format!(
                    "{}x{} (plant inputs x plant states)",
                    plant.inputs(),
                    plant.states()
                ),
                rows: self.inputs,
                cols: self.states,
            });
        }
        Ok(())
    }
}

/// Steps the loop of `plant` and `law` frame by frame from `x0`, with no
/// input computed before the start (zero pending inputs), and returns the
/// plant state at every frame `0..=commands.len()`. `commands[k]` is `v(k)`.
pub fn simulate_law(
    plant: &Continuous,
    law: &MultirateLaw,
    x0: &DVector<f64>,
    commands: &[DVector<f64>],
) -> Result<Vec<DVector<f64>>> {
    law.check_plant(plant)?;
    check_vector("x0", x0, law.states)?;
    for (k, v) in commands.iter().enumerate() {
        check_vector(&format!("command v({k})"), v, law.commands)?;
    }
    let (phi, psi) = phi_psi(plant.a(), plant.b(), law.base_period)?;
    let m = law.inputs;
    let mut held = vec![DVector::<f64>::zeros(m); law.groups.len()];
    let mut pipeline =
        std::collections::VecDeque::from(vec![DVector::<f64>::zeros(m); law.delay_frames]);
    let mut x = x0.clone();
    let mut dac = DVector::<f64>::zeros(m);
    let mut out = Vec::with_capacity(commands.len() + 1);
    out.push(x.clone());
    for (k, v) in commands.iter().enumerate() {
        for (g, group) in law.groups.iter().enumerate() {
            if k % group.multiple == 0 {
                held[g] = &group.mixing * v - &group.gain * &x;
            }
        }
        let u = held.iter().fold(DVector::zeros(m), |acc, c| acc + c);
        pipeline.push_back(u);
        let applied = pipeline.pop_front().unwrap_or_else(|| DVector::zeros(m));
        for i in 0..m {
            if k % law.hold[i] == 0 {
                dac[i] = applied[i];
            }
        }
        x = &phi * &x + &psi * &dac;
        out.push(x.clone());
    }
    Ok(out)
}

/// The law of METHOD section 4 in its partitioned form, `u_l = v_l - H_l x`
/// for each input group `l` of `schedule`, as a [`MultirateLaw`] whose
/// commands are the plant inputs themselves. `gains[l]` is
/// `|group l| x states`.
pub fn partitioned_law(
    schedule: &Schedule,
    gains: &[DMatrix<f64>],
    states: usize,
) -> Result<MultirateLaw> {
    if gains.len() != schedule.groups.len() {
        return Err(Error::invalid(
            "partitioned feedback",
            format!(
                "{} gains given for {} input groups",
                gains.len(),
                schedule.groups.len()
            ),
        ));
    }
    let m: usize = schedule.groups.iter().map(|g| g.inputs.len()).sum();
    let groups = schedule
        .groups
        .iter()
        .zip(gains)
        .enumerate()
        .map(|(l, (group, h))| {
            check_shape(
                &format!("H_{l}"),
                h,
                group.inputs.len(),
                states,
                "group inputs x states",
            )?;
            let mut gain = DMatrix::zeros(m, states);
            let mut mixing = DMatrix::zeros(m, m);
            for (r, &i) in group.inputs.iter().enumerate() {
                gain.row_mut(i).copy_from(&h.row(r));
                mixing[(i, i)] = 1.0;
            }
            Ok(FeedbackGroup {
                multiple: group.multiple,
                gain,
                mixing,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    MultirateLaw::new(schedule.base_period, groups, 0)
}

/// The number of sample instants `offset + k period` (`k >= 0`) in the
/// tick interval `[a, b)`. A `period` of 0 means "at every communication
/// point", which this function counts as one instant at `a` when `a < b`.
/// Everything is in integer ticks, so no instant is lost or doubled by
/// floating-point time.
#[inline]
pub fn instants_in(a: u64, b: u64, offset: u64, period: u64) -> u64 {
    if b <= a {
        return 0;
    }
    if period == 0 {
        return 1;
    }
    // The count of instants below t is ceil((t - offset) / period) for
    // t > offset, zero otherwise.
    let below = |t: u64| {
        if t <= offset {
            0
        } else {
            (t - offset).div_ceil(period)
        }
    };
    below(b) - below(a)
}

/// Whether tick `t` is a sample instant `offset + k period` (always, for a
/// period of 0).
#[inline]
pub fn is_instant(t: u64, offset: u64, period: u64) -> bool {
    if period == 0 {
        true
    } else {
        t >= offset && (t - offset).is_multiple_of(period)
    }
}

/// The first instant `offset + k period` at or after `t` (`t` itself when
/// the period is 0: every instant is one). Samplers keep it between steps
/// so that a step without an instant costs a comparison, not a division.
#[inline]
pub fn next_instant(t: u64, offset: u64, period: u64) -> u64 {
    if period == 0 {
        t
    } else if t <= offset {
        offset
    } else {
        offset + (t - offset).div_ceil(period) * period
    }
}

/// How far, as a fraction of a tick, a step size or a step's end may lie
/// from a whole tick and still be taken as that tick (see [`StepTicks`]).
pub const TICK_TOLERANCE: f64 = 1e-3;

/// Converts the communication steps a master hands an FMU into whole ticks
/// of its clock, so that sample instants stay exact whatever the master's
/// arithmetic.
///
/// Masters keep time in many ways: an accumulated double (`t += h`, whose
/// drift reaches 1.7e-11 of `t`, over half a 1 us tick after 10^6 steps of
/// 50 ms), `t_k = k h`, integer nanoseconds converted to seconds, and a
/// final sliver step (`3.4e-14 s` to close a 10 s run). The rule, in this
/// order:
/// 1. the step covers `round(h / tick)` ticks when `h` lies within
///    [`TICK_TOLERANCE`] of a tick of that whole number (step sizes are what
///    masters keep exact; a sliver rounds to zero ticks, and a zero-tick
///    step is a no-op);
/// 2. otherwise, when the step's end `t + h` (seconds from the start) lies
///    within [`TICK_TOLERANCE`] of a tick (plus four units in the last place
///    of `t + h`) at or after the clock's current tick, the step ends on that
///    tick (a master that closes a drifted run at the exact stop time);
/// 3. otherwise the step is refused with both readings in the message.
///
/// The last step size seen is remembered, so the common case (one step
/// size for a whole run) costs a comparison, not a division.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepTicks {
    last: Option<(u64, u64)>,
}

impl StepTicks {
    /// The ticks covered by a step of `h` seconds from tick `now`, the step
    /// starting at `t` in an experiment that started at `start` (so that it
    /// ends `(t - start) + h` seconds after the start).
    #[inline]
    pub fn ticks(&mut self, h: f64, t: f64, start: f64, now: u64, tick: f64) -> Result<u64> {
        if let Some((bits, ticks)) = self.last {
            if bits == h.to_bits() {
                return Ok(ticks);
            }
        }
        self.convert(h, (t - start) + h, now, tick)
    }

    #[cold]
    fn convert(&mut self, h: f64, end: f64, now: u64, tick: f64) -> Result<u64> {
        check_period("tick", tick)?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(Error::invalid(
                "communicationStepSize",
                format!("must be a non-negative finite number of seconds, got {h}"),
            ));
        }
        let n = (h / tick).round();
        if (n * tick - h).abs() <= TICK_TOLERANCE * tick && n <= 9.0e15 {
            self.last = Some((h.to_bits(), n as u64));
            return Ok(n as u64);
        }
        let k = (end / tick).round();
        let slack = TICK_TOLERANCE * tick + 4.0 * f64::EPSILON * end.abs();
        if end.is_finite() && (k * tick - end).abs() <= slack && k <= 9.0e15 && k >= now as f64 {
            // Not remembered: the same h from another point need not end on
            // a tick.
            return Ok(k as u64 - now);
        }
        Err(Error::invalid(
            "communicationStepSize",
            format!(
                "{h} s is not a whole number of ticks of {tick} s, and the step would end at {end} s \
                 after the start, which is not a tick either (tolerance {TICK_TOLERANCE} of a tick)"
            ),
        ))
    }
}

/// A duration in seconds as a whole number of ticks, or an error naming
/// it when it is not one (to a relative 1e-9).
#[inline]
pub fn to_ticks(what: &str, seconds: f64, tick: f64) -> Result<u64> {
    check_period("tick", tick)?;
    if !(seconds.is_finite() && seconds >= 0.0) {
        return Err(Error::invalid(
            what,
            format!("must be a non-negative finite number of seconds, got {seconds}"),
        ));
    }
    let n = (seconds / tick).round();
    if (n * tick - seconds).abs() > 1e-9 * seconds.max(tick) || n > 9.0e15 {
        return Err(Error::invalid(
            what,
            format!("{seconds} s is not a whole number of ticks of {tick} s"),
        ));
    }
    Ok(n as u64)
}
