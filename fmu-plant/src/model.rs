//! The Aircraft's equations, with no FFI: `x' = A x + B u (+ B_N w)`,
//! `y = C x + D u`, advanced exactly over each communication step for the
//! input held at its value at the start of the step.
//!
//! `(Phi, Psi)` (and the noise factor) for a step size are computed once,
//! from one augmented exponential in the numerical core, and cached, so a
//! fixed-step run allocates nothing after its first step.

use std::sync::Arc;

use fmi2::description::ModelDescription;
use sampled_data::c2d::phi_psi;
use sampled_data::noise::{psd_factor, van_loan, Gaussian};
use sampled_data::{DMatrix, DVector};

use crate::config::Plant;
use crate::variables::{Entry, Matrix, Slot};

/// The step-size cache holds this many sizes (a master alternating a few
/// step sizes stays allocation-free).
const CACHE: usize = 4;

/// Discretisation for one step size.
#[derive(Debug, Clone)]
struct Step {
    h: f64,
    phi: DMatrix<f64>,
    psi: DMatrix<f64>,
    /// `L` with `L L^T = Qd(h)`, when noise is on.
    noise: Option<DMatrix<f64>>,
}

/// The plant's parameters as the master may have changed them.
#[derive(Debug, Clone, PartialEq)]
struct Params {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    x0: DVector<f64>,
    bn: DMatrix<f64>,
    qc: DMatrix<f64>,
    seed: u32,
    /// `C = I` and `D = 0` (the outputs are the states): outputs are then
    /// read without arithmetic. Kept true to C and D by `set_real`.
    state_output: bool,
}

fn is_state_output(c: &DMatrix<f64>, d: &DMatrix<f64>) -> bool {
    c.is_square() && c.is_identity(0.0) && d.iter().all(|v| *v == 0.0)
}

/// One Aircraft instance.
#[derive(Debug, Clone)]
pub struct Aircraft {
    slots: Arc<Vec<Slot>>,
    noisy: bool,
    p: Params,
    x: DVector<f64>,
    u: DVector<f64>,
    cache: Vec<Step>,
    next_victim: usize,
    scratch: DVector<f64>,
    white: DVector<f64>,
    rng: Gaussian,
}

impl Aircraft {
    /// A fresh instance of a validated plant, and its description.
    pub fn new(plant: &Plant) -> (Self, ModelDescription) {
        let entries: Vec<Entry> = crate::variables::table(plant);
        let description = crate::variables::description(plant, &entries);
        let sys = &plant.system;
        let (n, m) = (sys.states(), sys.inputs());
        let (bn, qc, seed) =
            plant
                .noise
                .clone()
                .unwrap_or((DMatrix::zeros(n, 0), DMatrix::zeros(0, 0), 0));
        let x0 = DVector::from_vec(plant.x0.clone());
        let model = Aircraft {
            slots: Arc::new(entries.iter().map(|e| e.slot).collect()),
            noisy: plant.noise.is_some(),
            p: Params {
                a: sys.a().clone(),
                b: sys.b().clone(),
                c: sys.c().clone(),
                d: sys.d().clone(),
                x0: x0.clone(),
                bn,
                qc,
                seed,
                state_output: is_state_output(sys.c(), sys.d()),
            },
            x: x0,
            u: DVector::zeros(m),
            cache: Vec::with_capacity(CACHE),
            next_victim: 0,
            scratch: DVector::zeros(n),
            white: DVector::zeros(n),
            rng: Gaussian::new(seed as u64),
        };
        (model, description)
    }

    /// The current state.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    fn slot(&self, vr: u32) -> Option<Slot> {
        // Reals are numbered in table order and the table lists all Reals
        // first; the seed (Integer 0) is looked up separately.
        self.slots.get(vr as usize).copied()
    }

    fn matrix_mut(&mut self, m: Matrix) -> &mut DMatrix<f64> {
        match m {
            Matrix::A => &mut self.p.a,
            Matrix::B => &mut self.p.b,
            Matrix::C => &mut self.p.c,
            Matrix::D => &mut self.p.d,
            Matrix::BN => &mut self.p.bn,
            Matrix::Qc => &mut self.p.qc,
        }
    }

    fn matrix(&self, m: Matrix) -> &DMatrix<f64> {
        match m {
            Matrix::A => &self.p.a,
            Matrix::B => &self.p.b,
            Matrix::C => &self.p.c,
            Matrix::D => &self.p.d,
            Matrix::BN => &self.p.bn,
            Matrix::Qc => &self.p.qc,
        }
    }

    /// Output `i`, `C[i,:] x + D[i,:] u`.
    pub fn output(&self, i: usize) -> f64 {
        // Plain loops over the column-major storage: no temporary and no
        // strided view machinery (this runs for every output read, at
        // every communication point).
        if self.p.state_output {
            return self.x[i];
        }
        let (c, d) = (&self.p.c, &self.p.d);
        let mut y = 0.0;
        for (k, x) in self.x.iter().enumerate() {
            y += c[(i, k)] * x;
        }
        for (k, u) in self.u.iter().enumerate() {
            y += d[(i, k)] * u;
        }
        y
    }

    /// Derivative `i`, `A[i,:] x + B[i,:] u` (Model Exchange).
    pub fn derivative(&self, i: usize) -> f64 {
        let (a, b) = (&self.p.a, &self.p.b);
        let mut dx = 0.0;
        for (k, x) in self.x.iter().enumerate() {
            dx += a[(i, k)] * x;
        }
        for (k, u) in self.u.iter().enumerate() {
            dx += b[(i, k)] * u;
        }
        dx
    }

    /// The discretisation for `h`, from the cache or computed now.
    fn step_for(&mut self, h: f64) -> Result<usize, String> {
        if let Some(i) = self.cache.iter().position(|s| s.h == h) {
            return Ok(i);
        }
        let (phi, psi) = phi_psi(&self.p.a, &self.p.b, h).map_err(|e| e.to_string())?;
        let noise = if self.noisy {
            let (_, qd) =
                van_loan(&self.p.a, &self.p.bn, &self.p.qc, h).map_err(|e| e.to_string())?;
            Some(psd_factor("Qd(h)", &qd).map_err(|e| e.to_string())?)
        } else {
            None
        };
        let step = Step { h, phi, psi, noise };
        if self.cache.len() < CACHE {
            self.cache.push(step);
            Ok(self.cache.len() - 1)
        } else {
            let i = self.next_victim;
            self.cache[i] = step;
            self.next_victim = (i + 1) % CACHE;
            Ok(i)
        }
    }

    /// Advances the state by `h` with the current input held. Public so
    /// that benchmarks and in-process loops can drive the model directly.
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        let i = self.step_for(h)?;
        let s = &self.cache[i];
        // x+ = Phi x + Psi u. Plants of up to 8 states take a path with the
        // dimension fixed at compile time (unrolled, no set-up cost); larger
        // ones the general product.
        if !sampled_data::linalg::affine_step_small(
            s.phi.as_slice(),
            s.psi.as_slice(),
            self.x.as_slice(),
            self.u.as_slice(),
            self.scratch.as_mut_slice(),
        ) {
            self.scratch.gemv(1.0, &s.phi, &self.x, 0.0);
            self.scratch.gemv(1.0, &s.psi, &self.u, 1.0);
        }
        if let Some(l) = &s.noise {
            // w ~ N(0, Qd(h)) as L z with z standard normal, drawn in place.
            for w in self.white.iter_mut() {
                *w = self.rng.sample();
            }
            self.scratch.gemv(1.0, l, &self.white, 1.0);
        }
        std::mem::swap(&mut self.x, &mut self.scratch);
        Ok(())
    }
}

impl fmi_export::Model for Aircraft {
    fn instantiate(
        ctx: &fmi_export::InstantiateContext,
    ) -> Result<(Self, ModelDescription), String> {
        let path = fmi_export::config_path(ctx)?;
        let cfg = crate::config::PlantConfig::from_file(&path).map_err(|e| e.to_string())?;
        let plant = cfg
            .validate(&path.display().to_string())
            .map_err(|e| e.to_string())?;
        Ok(Aircraft::new(&plant))
    }

    fn get_real(&self, vr: u32) -> f64 {
        match self.slot(vr) {
            Some(Slot::Input(i)) => self.u[i],
            Some(Slot::Output(i)) => self.output(i),
            Some(Slot::Entry(m, i, j)) => self.matrix(m)[(i, j)],
            Some(Slot::X0(i)) => self.p.x0[i],
            Some(Slot::State(i)) => self.x[i],
            Some(Slot::Derivative(i)) => self.derivative(i),
            Some(Slot::Seed) | None => 0.0,
        }
    }

    fn set_real(&mut self, vr: u32, value: f64) {
        match self.slot(vr) {
            Some(Slot::Input(i)) => self.u[i] = value,
            Some(Slot::Entry(m, i, j)) => {
                self.matrix_mut(m)[(i, j)] = value;
                self.cache.clear();
                self.p.state_output = is_state_output(&self.p.c, &self.p.d);
            }
            Some(Slot::X0(i)) => {
                self.p.x0[i] = value;
                self.x[i] = value;
            }
            _ => {}
        }
    }

    fn get_integer(&self, _vr: u32) -> i32 {
        self.p.seed as i32
    }

    fn set_integer(&mut self, _vr: u32, value: i32) {
        self.p.seed = value.max(0) as u32;
        self.rng = Gaussian::new(self.p.seed as u64);
    }

    fn enter_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        self.x = self.p.x0.clone();
        Ok(())
    }

    fn exit_initialization(&mut self) -> Result<(), String> {
        if self.noisy {
            psd_factor("Qc", &self.p.qc).map_err(|e| {
                format!("the noise intensity set by the parameters Qc[i,j] is invalid: {e}")
            })?;
        }
        self.x = self.p.x0.clone();
        self.rng = Gaussian::new(self.p.seed as u64);
        self.cache.clear();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        self.advance(h)
    }

    fn model_exchange(&self) -> Result<(), String> {
        if self.noisy {
            Err(
                "the plant has process noise, whose exact discrete covariance needs \
                 Co-Simulation steps; instantiate it as Co-Simulation"
                    .to_string(),
            )
        } else {
            Ok(())
        }
    }

    fn continuous_states(&self) -> usize {
        self.x.len()
    }

    fn get_continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(self.x.as_slice());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.x.as_mut_slice().copy_from_slice(x);
    }

    fn get_derivatives(&self, dx: &mut [f64]) {
        for (i, d) in dx.iter_mut().enumerate() {
            *d = self.derivative(i);
        }
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
        for m in [
            &self.p.a, &self.p.b, &self.p.c, &self.p.d, &self.p.bn, &self.p.qc,
        ] {
            m.iter().for_each(|v| put(*v));
        }
        self.p.x0.iter().for_each(|v| put(*v));
        self.x.iter().for_each(|v| put(*v));
        self.u.iter().for_each(|v| put(*v));
        let (s, spare) = self.rng.state();
        out.extend_from_slice(&self.p.seed.to_le_bytes());
        for w in s {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out.push(spare.is_some() as u8);
        out.extend_from_slice(&spare.unwrap_or(0.0).to_le_bytes());
    }

    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String> {
        let mut m = self.clone();
        let sizes = [
            m.p.a.len(),
            m.p.b.len(),
            m.p.c.len(),
            m.p.d.len(),
            m.p.bn.len(),
            m.p.qc.len(),
            m.p.x0.len(),
            m.x.len(),
            m.u.len(),
        ];
        let reals: usize = sizes.iter().sum();
        let want = reals * 8 + 4 + 32 + 1 + 8;
        if bytes.len() != want {
            return Err(format!(
                "the serialized state has {} bytes, but this plant's state takes {want}",
                bytes.len()
            ));
        }
        let mut pos = 0;
        let mut take = |k: usize| -> Vec<f64> {
            let v = (0..k)
                .map(|i| {
                    f64::from_le_bytes(
                        bytes[pos + 8 * i..pos + 8 * i + 8]
                            .try_into()
                            .unwrap_or([0; 8]),
                    )
                })
                .collect();
            pos += 8 * k;
            v
        };
        let vals: Vec<Vec<f64>> = sizes.iter().map(|&k| take(k)).collect();
        for (dst, src) in [
            &mut m.p.a,
            &mut m.p.b,
            &mut m.p.c,
            &mut m.p.d,
            &mut m.p.bn,
            &mut m.p.qc,
        ]
        .into_iter()
        .zip(&vals)
        {
            dst.as_mut_slice().copy_from_slice(src);
        }
        m.p.x0.as_mut_slice().copy_from_slice(&vals[6]);
        m.x.as_mut_slice().copy_from_slice(&vals[7]);
        m.u.as_mut_slice().copy_from_slice(&vals[8]);
        let mut p = reals * 8;
        let word = |p: usize| u64::from_le_bytes(bytes[p..p + 8].try_into().unwrap_or([0; 8]));
        m.p.seed = u32::from_le_bytes(bytes[p..p + 4].try_into().unwrap_or([0; 4]));
        p += 4;
        let s = [word(p), word(p + 8), word(p + 16), word(p + 24)];
        p += 32;
        let has_spare = bytes[p] != 0;
        let spare = f64::from_le_bytes(bytes[p + 1..p + 9].try_into().unwrap_or([0; 8]));
        m.rng = Gaussian::from_state(s, has_spare.then_some(spare));
        m.cache.clear();
        m.p.state_output = is_state_output(&m.p.c, &m.p.d);
        Ok(m)
    }
}
