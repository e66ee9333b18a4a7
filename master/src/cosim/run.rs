//! A whole experiment: options, initialisation, the loop over
//! communication points with inputs from a driver and rows to a sink, and
//! how a run ends (stop time, an FMU asking to terminate, a failure).

use super::grid::is_multiple;
use super::*;

/// What [`System::run`] does.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Start time.
    pub start: f64,
    /// Stop time.
    pub stop: f64,
    /// Communication step; `None` derives it ([`System::grid`]).
    pub step: Option<f64>,
    /// Output interval (a multiple of the step); `None` records every step.
    pub interval: Option<f64>,
    /// Gauss-Seidel or Jacobi.
    pub mode: Mode,
    /// Columns `comp.var`; empty records every output.
    pub record: Vec<String>,
    /// What connected inputs hold during Initialization Mode.
    pub initial: Initial,
}

/// What connected inputs hold while the FMUs are in Initialization Mode.
/// Masters differ: libcosim and OMSimulator propagate connected values
/// before leaving it, fmpy's `simulate_ssp` leaves every input at its start
/// value through the first step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Initial {
    /// Each connected input takes its source's value in dependency order
    /// (system inputs their values at the start) before
    /// fmi2ExitInitializationMode.
    #[default]
    Propagated,
    /// Inputs keep their start values in Initialization Mode and through
    /// the first communication step; connections carry values from the end
    /// of the first step on (fmpy's `simulate_ssp`).
    StartValues,
}

/// What a finished run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// The communication step used.
    pub step: f64,
    /// Steps taken.
    pub steps: u64,
    /// Rows written.
    pub rows: u64,
    /// The step came from fmpy's rule ([`fmpy_step`]): nothing else gave one.
    pub default_step_rule: bool,
    /// The component that asked to terminate (fmi2Discard from
    /// fmi2DoStep, then fmi2Terminated true; or terminateSimulation from
    /// a Model Exchange component) and the time it asked: the run ended
    /// at the last communication point before or at that time.
    pub terminated_by: Option<(String, f64)>,
    /// The events the Model Exchange components handled, in time order,
    /// each with its component (the first [`crate::me::EVENTS_LISTED`] of
    /// each).
    pub events: Vec<(String, crate::me::Event)>,
    /// Events handled beyond those listed.
    pub events_not_listed: u64,
}

impl System {
    /// The events the Model Exchange components handled in the run under
    /// way or the last one (also after it failed), in time order, each
    /// with its component, and how many more were not listed.
    pub fn events(&self) -> (Vec<(String, crate::me::Event)>, u64) {
        let mut events = Vec::new();
        let mut not_listed = 0;
        for c in &self.comps {
            if let Some(me) = &c.me {
                let (list, more) = me.events();
                events.extend(list.iter().map(|e| (c.name.clone(), *e)));
                not_listed += more;
            }
        }
        events.sort_by(|a, b| a.1.time.total_cmp(&b.1.time));
        (events, not_listed)
    }

    /// Whether component `name` asks to stop (fmi2GetBooleanStatus with
    /// fmi2Terminated is true); an FMU that cannot say does not.
    pub(super) fn asks_to_terminate(&mut self, name: &str) -> bool {
        self.comps
            .iter_mut()
            .find(|c| c.name == name)
            .is_some_and(|c| c.inst.terminated().unwrap_or(false))
    }

    /// Runs from `opts.start` to `opts.stop`: inputs from `drive` (called at
    /// every communication point with the time and the system inputs'
    /// values to fill; a system without inputs never calls it), rows to
    /// `sink` at the output interval (and at the
    /// stop time). On failure the sink is finished (a file is flushed)
    /// before the error returns, so every row up to the failure is kept.
    pub fn run(
        &mut self,
        opts: &RunOptions,
        drive: &mut dyn FnMut(f64, &mut [f64]),
        sink: &mut dyn Sink,
    ) -> Result<RunReport, SystemError> {
        let span = opts.stop - opts.start;
        if !(span > 0.0 && span.is_finite()) {
            return Err(SystemError::Grid(format!(
                "the stop time {} must be after the start time {}",
                opts.stop, opts.start
            )));
        }
        let (h, default_rule) = self.choose_step(opts.step, span)?;
        let steps = (span / h).round();
        if !is_multiple(span, h) {
            return Err(SystemError::Grid(format!(
                "the run of {span} s is not a whole number of steps of {h} s"
            )));
        }
        let every = match opts.interval {
            None => 1,
            Some(i) if i > 0.0 && is_multiple(i, h) => ((i / h).round() as u64).max(1),
            Some(i) => {
                return Err(SystemError::Grid(format!(
                    "the output interval {i} s is not a whole number of steps of {h} s"
                )))
            }
        };
        let columns = if opts.record.is_empty() {
            self.output_names()
        } else {
            opts.record.clone()
        };
        let mut cols = Vec::with_capacity(columns.len());
        for name in &columns {
            let (c, v) = self.lookup(name).map_err(|reason| SystemError::Variable {
                what: name.clone(),
                reason,
            })?;
            cols.push((c, v.value_reference, VarType::of(v)));
        }
        let mut first = vec![0.0; self.inputs.len()];
        drive(opts.start, &mut first);
        self.horizon = Some(opts.stop);
        self.initialize_with(opts.start, opts.initial, Some(&first))?;
        // In Gauss-Seidel the slots hold every connected output's value at
        // this instant (an output never depends on an input set after it
        // was read), so those columns are copied from there; the other
        // Real columns are read in one call per component.
        let slot_of = |c: usize, vr: u32| -> Option<usize> {
            let p = self.plan.as_ref()?;
            let (vrs, first) = &p.outputs[c];
            vrs.iter().position(|&v| v == vr).map(|k| first + k)
        };
        let mut from_slots = Vec::new();
        // Per component: value references, column positions, read buffer.
        type RealBatch = (usize, Vec<u32>, Vec<usize>, Vec<f64>);
        let mut reals: Vec<RealBatch> = Vec::new();
        let mut others = Vec::new();
        // String columns: component, value reference; their values go to
        // the sink beside the row.
        let mut strings = Vec::new();
        let mut text_at = Vec::new();
        for (k, &(c, vr, ty)) in cols.iter().enumerate() {
            if ty == VarType::String {
                strings.push((c, vr));
                text_at.push(k);
                continue;
            }
            if ty == VarType::Real && opts.mode == Mode::GaussSeidel {
                if let Some(slot) = slot_of(c, vr) {
                    from_slots.push((slot, k + 1));
                    continue;
                }
            }
            if ty == VarType::Real {
                match reals.iter_mut().find(|r| r.0 == c) {
                    Some(r) => {
                        r.1.push(vr);
                        r.2.push(k + 1);
                        r.3.push(0.0);
                    }
                    None => reals.push((c, vec![vr], vec![k + 1], vec![0.0])),
                }
            } else {
                others.push((c, vr, ty, k + 1));
            }
        }
        let mut values = vec![0.0; self.inputs.len()];
        let mut row = vec![0.0; cols.len() + 1];
        for &k in &text_at {
            row[k + 1] = f64::NAN;
        }
        let mut texts = vec![String::new(); strings.len()];
        let output = |e: std::io::Error| SystemError::Output(e.to_string());
        sink.header(&columns, &text_at).map_err(output)?;
        let total = steps as u64;
        let mut rows = 0u64;
        let mut ended: Option<(String, f64)> = None;
        let mut stopped: Option<(f64, usize)> = None;
        let mut taken = total;
        // Steps until the next row: a count down, not a division per step.
        let mut until_row = 0u64;
        // A Model Exchange component asked to terminate at the end of the
        // last step: its row is the run's last.
        let mut finishing = false;
        // A system whose inputs are all unconnected has nothing to resolve.
        let resolves = self
            .plan
            .as_ref()
            .is_some_and(|p| !p.actions(opts.mode).is_empty());
        let result = (|| -> Result<(), SystemError> {
            for k in 0..=total {
                // `k` stays far below 2^53 in any run that ends (that many
                // steps would take years): as a signed integer it converts
                // in one instruction, to the same value as unsigned.
                let t = opts.start + (k as i64) as f64 * h;
                if !values.is_empty() {
                    drive(t, &mut values);
                    for (i, v) in values.iter().enumerate() {
                        self.set_input(i, *v);
                    }
                }
                // Gauss-Seidel records the resolved instant. A Jacobi master's
                // outputs at t are those it reads before setting any input
                // at t (what libcosim and fmpy record): with direct
                // feedthrough, reading after the inputs were set would show
                // values no Jacobi master sees.
                let jacobi = opts.mode == Mode::Jacobi;
                // With start values, the first step runs on them.
                let resolve = resolves && (k > 0 || opts.initial == Initial::Propagated);
                if resolve && !jacobi {
                    self.resolve_inputs(t, opts.mode)?;
                }
                let row_due = until_row == 0 || k == total || finishing;
                until_row = if until_row == 0 {
                    every - 1
                } else {
                    until_row - 1
                };
                if row_due {
                    row[0] = t;
                    if let Some(p) = &self.plan {
                        for &(slot, j) in &from_slots {
                            row[j] = p.slots[slot];
                        }
                    }
                    for (c, vrs, at, buf) in reals.iter_mut() {
                        let r = self.comps[*c].inst.get_real(vrs, buf);
                        self.call(*c, t, r)?;
                        for (j, v) in at.iter().zip(buf.iter()) {
                            row[*j] = *v;
                        }
                    }
                    for &(c, vr, ty, j) in &others {
                        row[j] = self.read(c, vr, ty, t)?;
                    }
                    for (text, &(c, vr)) in texts.iter_mut().zip(&strings) {
                        *text = self.read_text(c, vr, t)?;
                    }
                    sink.row(&row, &texts).map_err(output)?;
                    rows += 1;
                    // The row is written (it is what the FMU said), then the
                    // run stops.
                    if !self.allow_non_finite {
                        let bad =
                            cols.iter().zip(&row[1..]).zip(&columns).find(
                                |(((_, _, ty), v), _)| *ty == VarType::Real && !v.is_finite(),
                            );
                        if let Some((((c, _, _), v), name)) = bad {
                            let component = self.comps[*c].name.clone();
                            let variable = name
                                .strip_prefix(&format!("{component}."))
                                .unwrap_or(name)
                                .to_string();
                            return Err(SystemError::NonFinite {
                                component,
                                variable,
                                value: *v,
                                time: t,
                            });
                        }
                    }
                }
                if resolve && jacobi {
                    self.resolve_inputs(t, opts.mode)?;
                }
                if finishing {
                    return Ok(());
                }
                if k < total {
                    if let Some(code) = self.stop.as_ref().and_then(StopRequest::requested) {
                        stopped = Some((t, code));
                        taken = k;
                        return Ok(());
                    }
                    match self.step_components(t, h) {
                        // fmi2Discard with fmi2Terminated: the FMU ends the
                        // run at t, normally (the Reference FMUs' Stair).
                        Err(SystemError::Call {
                            component, source, ..
                        }) if source.status == fmi2Status::fmi2Discard
                            && self.asks_to_terminate(&component) =>
                        {
                            ended = Some((component, t));
                            taken = k;
                            return Ok(());
                        }
                        // A Model Exchange component set terminateSimulation
                        // at `te`, in this step: the run ends normally at
                        // the last communication point, `t`.
                        Ok(Some((c, te))) => {
                            ended = Some((self.comps[c].name.clone(), te));
                            taken = k;
                            // Asked at the communication point itself: the
                            // step is complete, and its row is written.
                            let next = opts.start + (k as i64 + 1) as f64 * h;
                            if te >= next {
                                finishing = true;
                                taken = k + 1;
                            } else {
                                return Ok(());
                            }
                        }
                        r => {
                            r?;
                        }
                    }
                    if k % 1024 == 0 {
                        sink.progress(k as f64 / total as f64);
                    }
                }
                if !self.warnings.is_empty() {
                    for w in self.take_warnings() {
                        sink.warning(&w);
                    }
                }
            }
            Ok(())
        })();
        for w in self.take_warnings() {
            sink.warning(&w);
        }
        let finished = sink.finish().map_err(output);
        if result.is_err() {
            // A failed run still ends every instance it may: not one that
            // returned fmi2Error (FMI 2.0 then allows only fmi2Reset and
            // fmi2FreeInstance), nor any of an FMU that returned fmi2Fatal
            // (never called again, abandoned on drop).
            for c in &mut self.comps {
                if !c.inst.is_errored() {
                    let _ = c.inst.terminate();
                }
            }
        }
        result?;
        finished?;
        if let Some((time, code)) = stopped {
            self.terminate(time)?;
            return Err(SystemError::Stopped { time, code, rows });
        }
        let end = ended.as_ref().map_or(opts.stop, |e| e.1);
        self.terminate(end)?;
        let (events, events_not_listed) = self.events();
        Ok(RunReport {
            step: h,
            steps: taken,
            rows,
            default_step_rule: default_rule,
            terminated_by: ended,
            events,
            events_not_listed,
        })
    }
}
