//! Running a system again: a second system over the same unpacked FMUs
//! (for another thread), and putting a system back as it was built (for
//! the next case of a sweep).

use super::*;

impl System {
    /// A second system like this one: the same FMUs (their unpacked files
    /// and loaded binaries shared, not unpacked again), each with a new
    /// instance, the same connections, system inputs, start values and
    /// settings. A sweep gives each worker thread one.
    pub fn duplicate(&self) -> Result<System, SystemError> {
        let mut comps = Vec::with_capacity(self.comps.len());
        for c in &self.comps {
            let (inst, me) = instantiate(&c.fmu, &c.name, c.interface, self.solver)?;
            comps.push(Component {
                name: c.name.clone(),
                fmu: c.fmu.clone(),
                inst,
                me,
                interface: c.interface,
            });
        }
        Ok(System {
            comps,
            conns: self.conns.clone(),
            names: self.names.clone(),
            inputs: self.inputs.clone(),
            input_by_name: self.input_by_name.clone(),
            fed: self.fed.clone(),
            starts: self.starts.clone(),
            plan: None,
            warnings: Vec::new(),
            max_steps: self.max_steps,
            allow_non_finite: self.allow_non_finite,
            stop: self.stop.clone(),
            solver: self.solver,
            horizon: None,
        })
    }

    /// Where the list of start values stands now, to come back to with
    /// [`System::reset`].
    pub fn start_mark(&self) -> StartMark {
        StartMark(self.starts.len())
    }

    /// Puts every instance back where fmi2Instantiate left it (fmi2Reset)
    /// and forgets the start values given since `mark`, so the system runs
    /// again as it was built: a sweep reuses one set of instances for
    /// every case. An instance that cannot be reset (one that reported
    /// fmi2Fatal) is an error; the caller builds a new system.
    pub fn reset(&mut self, mark: StartMark) -> Result<(), SystemError> {
        for c in 0..self.comps.len() {
            let r = self.comps[c].inst.reset();
            self.call(c, 0.0, r)?;
            if let Some(me) = &mut self.comps[c].me {
                me.reset();
            }
            // What the FMU logged before is another run's: an error of the
            // next run must carry its own lines only, whatever ran before.
            drop(self.comps[c].inst.take_warnings());
            drop(self.comps[c].inst.take_log());
        }
        self.starts.truncate(mark.0);
        self.warnings.clear();
        Ok(())
    }
}
