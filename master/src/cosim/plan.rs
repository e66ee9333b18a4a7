//! The plan a system makes at initialisation, and the communication step
//! it drives: per component the connected outputs read into slots and the
//! inputs set from them, early or late in the Gauss-Seidel order (Real
//! connections in one batch per call; Integer, Boolean and String ones
//! apart), and Jacobi.

use super::*;
use crate::me::Outcome;

/// Inputs of one component set in one batch from slots.
#[derive(Default)]
pub(super) struct Batch {
    pub(super) vrs: Vec<u32>,
    pub(super) src: Vec<usize>,
    pub(super) vals: Vec<f64>,
}

/// One thing resolving the inputs does: set a component's early or late
/// inputs from the slots, or read its connected outputs into them; Real
/// values apart from the others, so that each action is one batch of
/// calls with nothing to decide.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Action {
    SetReal { comp: usize, late: bool },
    SetDiscrete { comp: usize, late: bool },
    FetchReal(usize),
    FetchDiscrete(usize),
}

/// What a step does, resolved once.
pub(super) struct Plan {
    pub(super) order: Vec<usize>,
    /// What resolving the inputs does in Gauss-Seidel and in Jacobi mode,
    /// in order: only the sets and reads that move a value (a component
    /// with nothing connected costs nothing per step).
    pub(super) gauss_seidel: Vec<Action>,
    pub(super) jacobi: Vec<Action>,
    /// The connected outputs' values (grouped per component), then the
    /// system inputs' values.
    pub(super) slots: Vec<f64>,
    /// Per component: the value references read into `slots[first..]`.
    pub(super) outputs: Vec<(Vec<u32>, usize)>,
    /// Per component: inputs whose source comes earlier in the order (or
    /// from outside); then those whose source comes later.
    pub(super) early: Vec<Batch>,
    pub(super) late: Vec<Batch>,
    /// First system-input slot.
    pub(super) input_slot: usize,
    /// Per component: its Integer, Boolean and String connections, apart
    /// so that the Real path (nearly every connection) stays one batch per
    /// call.
    pub(super) discrete: Vec<Discrete>,
    /// The String connections' values, at the same slot numbers as
    /// `slots` (the other entries stay empty, which costs no allocation).
    pub(super) texts: Vec<String>,
}

/// The Integer, Boolean and String connections of one component. Integer
/// and Boolean values travel through the same `f64` slots as Reals (an
/// `i32` and a bool are exact in an `f64`); String values through `texts`.
#[derive(Default)]
pub(super) struct Discrete {
    /// [Integer, Boolean, String]: outputs read into `slots[first..]`.
    pub(super) outputs: [(Vec<u32>, usize); 3],
    /// [Integer, Boolean, String]: inputs set early and late, as the Real
    /// ones.
    pub(super) early: [Batch; 3],
    pub(super) late: [Batch; 3],
    pub(super) ints: Vec<i32>,
    pub(super) bools: Vec<bool>,
    pub(super) strs: Vec<String>,
}

/// The index of a discrete type in [`Discrete`]'s arrays.
pub(super) fn discrete_index(ty: VarType) -> Option<usize> {
    match ty {
        VarType::Integer => Some(0),
        VarType::Boolean => Some(1),
        VarType::String => Some(2),
        VarType::Real => None,
    }
}

impl Plan {
    /// What resolving the inputs does in `mode`, in order.
    pub(super) fn actions(&self, mode: Mode) -> &[Action] {
        match mode {
            Mode::GaussSeidel => &self.gauss_seidel,
            Mode::Jacobi => &self.jacobi,
        }
    }
}

impl System {
    pub(super) fn plan(&self) -> Result<Plan, SystemError> {
        let order = self.order()?;
        let n = self.comps.len();
        let mut position = vec![0; n];
        for (i, &c) in order.iter().enumerate() {
            position[c] = i;
        }
        // One slot per distinct connected output, grouped per component and
        // type: the Reals of every component, then the Integers, Booleans
        // and Strings.
        let mut outputs: Vec<(Vec<u32>, usize)> = vec![(Vec::new(), 0); n];
        let mut discrete: Vec<Discrete> = (0..n).map(|_| Discrete::default()).collect();
        let mut slot_of = Vec::with_capacity(self.conns.len());
        let mut next = 0;
        let mut gather = |c: usize, ty: VarType, out: &mut (Vec<u32>, usize)| {
            out.1 = next;
            for (from, _) in self.conns.iter().filter(|(f, _)| f.comp == c && f.ty == ty) {
                if !out.0.contains(&from.vr) {
                    out.0.push(from.vr);
                    next += 1;
                }
            }
        };
        for (c, out) in outputs.iter_mut().enumerate() {
            gather(c, VarType::Real, out);
        }
        for (c, d) in discrete.iter_mut().enumerate() {
            gather(c, VarType::Integer, &mut d.outputs[0]);
            gather(c, VarType::Boolean, &mut d.outputs[1]);
            gather(c, VarType::String, &mut d.outputs[2]);
        }
        for (from, _) in &self.conns {
            let (vrs, first) = match discrete_index(from.ty) {
                None => &outputs[from.comp],
                Some(t) => &discrete[from.comp].outputs[t],
            };
            let k = vrs.iter().position(|&v| v == from.vr).unwrap_or(0);
            slot_of.push(first + k);
        }
        let input_slot = next;
        let mut early: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        let mut late: Vec<Batch> = (0..n).map(|_| Batch::default()).collect();
        for ((from, to), &slot) in self.conns.iter().zip(&slot_of) {
            let is_early = position[from.comp] < position[to.comp];
            let b = match (discrete_index(to.ty), is_early) {
                (None, true) => &mut early[to.comp],
                (None, false) => &mut late[to.comp],
                (Some(t), true) => &mut discrete[to.comp].early[t],
                (Some(t), false) => &mut discrete[to.comp].late[t],
            };
            b.vrs.push(to.vr);
            b.src.push(slot);
        }
        for d in &mut discrete {
            let most = d
                .outputs
                .iter()
                .map(|o| o.0.len())
                .chain(d.early.iter().chain(&d.late).map(|b| b.vrs.len()))
                .max()
                .unwrap_or(0);
            d.ints = vec![0; most];
            d.bools = vec![false; most];
            d.strs = vec![String::new(); most];
        }
        for (i, input) in self.inputs.iter().enumerate() {
            for t in &input.targets {
                early[t.comp].vrs.push(t.vr);
                early[t.comp].src.push(input_slot + i);
            }
        }
        for b in early.iter_mut().chain(late.iter_mut()) {
            b.vals = vec![0.0; b.vrs.len()];
        }
        // What moves a value, per component, in the order `apply` and
        // `fetch` take them (the discrete values first).
        let sets = |c: usize, late_set: bool, out: &mut Vec<Action>| {
            let (b, d) = if late_set {
                (&late[c], &discrete[c].late)
            } else {
                (&early[c], &discrete[c].early)
            };
            if d.iter().any(|b| !b.vrs.is_empty()) {
                out.push(Action::SetDiscrete {
                    comp: c,
                    late: late_set,
                });
            }
            if !b.vrs.is_empty() {
                out.push(Action::SetReal {
                    comp: c,
                    late: late_set,
                });
            }
        };
        let reads = |c: usize, out: &mut Vec<Action>| {
            if discrete[c].outputs.iter().any(|o| !o.0.is_empty()) {
                out.push(Action::FetchDiscrete(c));
            }
            if !outputs[c].0.is_empty() {
                out.push(Action::FetchReal(c));
            }
        };
        let mut gauss_seidel = Vec::new();
        for &c in &order {
            sets(c, false, &mut gauss_seidel);
            reads(c, &mut gauss_seidel);
        }
        for c in 0..n {
            sets(c, true, &mut gauss_seidel);
        }
        let mut jacobi = Vec::new();
        for c in 0..n {
            reads(c, &mut jacobi);
        }
        for c in 0..n {
            sets(c, false, &mut jacobi);
            sets(c, true, &mut jacobi);
        }
        Ok(Plan {
            gauss_seidel,
            jacobi,
            order,
            slots: vec![0.0; input_slot + self.inputs.len()],
            outputs,
            early,
            late,
            input_slot,
            discrete,
            texts: vec![String::new(); input_slot],
        })
    }

    /// Sets component `c`'s connected Real inputs.
    fn apply_real(&mut self, c: usize, late: bool, t: f64) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let b = if late {
            &mut p.late[c]
        } else {
            &mut p.early[c]
        };
        if b.vrs.is_empty() {
            return Ok(());
        }
        for (v, &s) in b.vals.iter_mut().zip(&b.src) {
            *v = p.slots[s];
        }
        let r = self.comps[c].inst.set_real(&b.vrs, &b.vals);
        self.call(c, t, r)
    }

    /// Sets component `c`'s connected Integer, Boolean and String inputs.
    #[cold]
    pub(super) fn apply_discrete(
        &mut self,
        c: usize,
        late: bool,
        t: f64,
    ) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let d = &mut p.discrete[c];
        let batches = if late { &d.late } else { &d.early };
        let inst = &mut self.comps[c].inst;
        let [ib, bb, sb] = batches;
        let mut r = Ok(());
        if !ib.vrs.is_empty() {
            for (v, &s) in d.ints.iter_mut().zip(&ib.src) {
                *v = p.slots[s] as i32;
            }
            r = inst.set_integer(&ib.vrs, &d.ints[..ib.vrs.len()]);
        }
        if r.is_ok() && !bb.vrs.is_empty() {
            for (v, &s) in d.bools.iter_mut().zip(&bb.src) {
                *v = p.slots[s] != 0.0;
            }
            r = inst.set_boolean(&bb.vrs, &d.bools[..bb.vrs.len()]);
        }
        if r.is_ok() && !sb.vrs.is_empty() {
            for (v, &s) in d.strs.iter_mut().zip(&sb.src) {
                v.clone_from(&p.texts[s]);
            }
            r = inst.set_string(&sb.vrs, &d.strs[..sb.vrs.len()]);
        }
        self.call(c, t, r)
    }

    /// Reads component `c`'s connected Integer, Boolean and String outputs.
    #[cold]
    pub(super) fn fetch_discrete(&mut self, c: usize, t: f64) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let d = &mut p.discrete[c];
        let inst = &mut self.comps[c].inst;
        let [(ivrs, ifirst), (bvrs, bfirst), (svrs, sfirst)] = &d.outputs;
        let mut r = Ok(());
        if !ivrs.is_empty() {
            r = inst.get_integer(ivrs, &mut d.ints[..ivrs.len()]);
            for (k, v) in d.ints[..ivrs.len()].iter().enumerate() {
                p.slots[ifirst + k] = f64::from(*v);
            }
        }
        if r.is_ok() && !bvrs.is_empty() {
            r = inst.get_boolean(bvrs, &mut d.bools[..bvrs.len()]);
            for (k, v) in d.bools[..bvrs.len()].iter().enumerate() {
                p.slots[bfirst + k] = f64::from(u8::from(*v));
            }
        }
        if r.is_ok() && !svrs.is_empty() {
            r = inst.get_string(svrs, &mut d.strs[..svrs.len()]);
            for (k, v) in d.strs[..svrs.len()].iter().enumerate() {
                p.texts[sfirst + k].clone_from(v);
            }
        }
        self.call(c, t, r)
    }

    /// Reads component `c`'s connected Real outputs into the slots.
    fn fetch_real(&mut self, c: usize, t: f64) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_mut() else {
            return Ok(());
        };
        let (vrs, first) = &p.outputs[c];
        if vrs.is_empty() {
            return Ok(());
        }
        let out = &mut p.slots[*first..first + vrs.len()];
        let r = self.comps[c].inst.get_real(vrs, out);
        // A NaN fed on would spread through every FMU downstream.
        let bad = (r.is_ok() && !self.allow_non_finite)
            .then(|| {
                out.iter()
                    .position(|v| !v.is_finite())
                    .map(|k| (vrs[k], out[k]))
            })
            .flatten();
        self.call(c, t, r)?;
        match bad {
            Some((vr, value)) => Err(self.non_finite(c, vr, value, t)),
            None => Ok(()),
        }
    }

    /// Sets every input at communication point `t` (without stepping).
    pub fn resolve_inputs(&mut self, t: f64, mode: Mode) -> Result<(), SystemError> {
        let Some(p) = self.plan.as_ref() else {
            return Err(SystemError::Usage(
                "the system must be initialised before it is stepped".to_string(),
            ));
        };
        // By index: each action needs the system mutably.
        for k in 0..p.actions(mode).len() {
            let Some(&action) = self.plan.as_ref().and_then(|p| p.actions(mode).get(k)) else {
                break;
            };
            match action {
                Action::SetReal { comp, late } => self.apply_real(comp, late, t)?,
                Action::SetDiscrete { comp, late } => self.apply_discrete(comp, late, t)?,
                Action::FetchReal(comp) => self.fetch_real(comp, t)?,
                Action::FetchDiscrete(comp) => self.fetch_discrete(comp, t)?,
            }
        }
        Ok(())
    }

    /// One communication step from `t` to `t + h`: inputs resolved at `t`,
    /// then every component stepped.
    /// A Model Exchange component that asks to terminate is
    /// [`SystemError::Terminated`].
    pub fn step(&mut self, t: f64, h: f64, mode: Mode) -> Result<(), SystemError> {
        self.resolve_inputs(t, mode)?;
        match self.step_components(t, h)? {
            None => Ok(()),
            Some((c, time)) => Err(SystemError::Terminated {
                component: self.comps[c].name.clone(),
                time,
            }),
        }
    }

    /// Steps every component from `t` to `t + h`; a Model Exchange
    /// component that asked to terminate, and when, if one did (the
    /// others are stepped all the same).
    pub(super) fn step_components(
        &mut self,
        t: f64,
        h: f64,
    ) -> Result<Option<(usize, f64)>, SystemError> {
        let mut warned = false;
        let mut ended = None;
        for c in 0..self.comps.len() {
            let comp = &mut self.comps[c];
            if let Some(me) = comp.me.as_deref_mut() {
                let r = me.advance(&mut comp.inst, t, h);
                if let Outcome::Terminated(te) = self.me_call(c, t, r)? {
                    ended = ended.or(Some((c, te)));
                }
            } else {
                let r = comp.inst.do_step(t, h);
                self.call(c, t, r)?;
            }
            warned |= self.comps[c].inst.has_warnings();
        }
        if warned {
            self.collect_warnings(t);
        }
        Ok(ended)
    }
}
