//! Continuous (CACT) and discrete (CADT) state-space quadruples, and the
//! assembly of a plant from implicit subsystem equations.
//!
//! Both types validate their dimensions and finiteness once, at
//! construction, and keep their matrices private so that every later
//! computation may rely on the shapes without checking them again. States
//! keep their physical meaning: nothing here changes coordinates.

use nalgebra::{DMatrix, DVector};

use crate::error::Result;
use crate::linalg::{check_finite, check_period, check_shape, check_square, solve};

/// `x' = A x + B u`, `y = C x + D u`.
#[derive(Debug, Clone, PartialEq)]
pub struct Continuous {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
}

/// Checks a quadruple's shapes and entries; `names` are the four matrices'
/// names as the caller's users know them.
fn check_quadruple(
    names: [&str; 4],
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
) -> Result<()> {
    check_square(names[0], a)?;
    let n = a.nrows();
    check_shape(names[1], b, n, b.ncols(), "states x inputs")?;
    check_shape(names[2], c, c.nrows(), n, "outputs x states")?;
    check_shape(names[3], d, c.nrows(), b.ncols(), "outputs x inputs")?;
    for (name, m) in names.iter().zip([a, b, c, d]) {
        check_finite(name, m)?;
    }
    Ok(())
}

impl Continuous {
    /// Validates and wraps a quadruple. `A` must be square and non-empty;
    /// `B`, `C`, `D` must agree with it; every entry must be finite. A plant
    /// with no inputs or no outputs is allowed (zero columns or rows).
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Result<Self> {
        check_quadruple(["A", "B", "C", "D"], &a, &b, &c, &d)?;
        Ok(Continuous { a, b, c, d })
    }

    /// The quadruple with `C = I` and `D = 0`: every state is an output.
    pub fn with_state_output(a: DMatrix<f64>, b: DMatrix<f64>) -> Result<Self> {
        let n = a.nrows();
        let m = b.ncols();
        Self::new(a, b, DMatrix::identity(n, n), DMatrix::zeros(n, m))
    }

    /// State matrix.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Input matrix.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Output matrix.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough matrix.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// Number of states.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }
    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }
}

/// `x(k+1) = Phi x(k) + Psi u(k)`, `y(k) = C_D x(k) + D_D u(k)`, period `h`.
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    phi: DMatrix<f64>,
    psi: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    h: f64,
}

impl Discrete {
    /// Validates and wraps a discrete quadruple with its period.
    pub fn new(
        phi: DMatrix<f64>,
        psi: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
        h: f64,
    ) -> Result<Self> {
        check_quadruple(["Phi", "Psi", "C_D", "D_D"], &phi, &psi, &c, &d)?;
        check_period("sampling period h", h)?;
        Ok(Discrete { phi, psi, c, d, h })
    }

    /// Transition matrix over one period.
    pub fn phi(&self) -> &DMatrix<f64> {
        &self.phi
    }
    /// Input matrix over one period (input held).
    pub fn psi(&self) -> &DMatrix<f64> {
        &self.psi
    }
    /// Output matrix.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// Feedthrough matrix.
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }
    /// Sampling period in seconds.
    pub fn period(&self) -> f64 {
        self.h
    }
    /// Number of states.
    pub fn states(&self) -> usize {
        self.phi.nrows()
    }
    /// Number of inputs.
    pub fn inputs(&self) -> usize {
        self.psi.ncols()
    }
    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    /// One step: the next state. Shapes are the caller's to get right; they
    /// are checked and reported as an error rather than a panic.
    pub fn step(&self, x: &DVector<f64>, u: &DVector<f64>) -> Result<DVector<f64>> {
        check_vector("x", x, self.states())?;
        check_vector("u", u, self.inputs())?;
        Ok(&self.phi * x + &self.psi * u)
    }

    /// The output at the current instant.
    pub fn output(&self, x: &DVector<f64>, u: &DVector<f64>) -> Result<DVector<f64>> {
        check_vector("x", x, self.states())?;
        check_vector("u", u, self.inputs())?;
        Ok(&self.c * x + &self.d * u)
    }

    /// The model with one period of computational delay on every input:
    /// the state is augmented with the input computed at the previous
    /// instant, `x_a = [x; u_prev]`,
    /// `x_a(n+1) = [[Phi, Psi], [0, 0]] x_a(n) + [[0], [I]] u(n)`, and the
    /// output sees the delayed input: `y = [C_D, D_D] x_a`.
    pub fn with_input_delay(&self) -> Discrete {
        let (n, m, p) = (self.states(), self.inputs(), self.outputs());
        let mut phi = DMatrix::zeros(n + m, n + m);
        phi.view_mut((0, 0), (n, n)).copy_from(&self.phi);
        phi.view_mut((0, n), (n, m)).copy_from(&self.psi);
        let mut psi = DMatrix::zeros(n + m, m);
        psi.view_mut((n, 0), (m, m)).fill_with_identity();
        let mut c = DMatrix::zeros(p, n + m);
        c.view_mut((0, 0), (p, n)).copy_from(&self.c);
        c.view_mut((0, n), (p, m)).copy_from(&self.d);
        Discrete {
            phi,
            psi,
            c,
            d: DMatrix::zeros(p, m),
            h: self.h,
        }
    }
}

/// Checks a vector's length and entries.
pub(crate) fn check_vector(what: &str, v: &DVector<f64>, len: usize) -> Result<()> {
    if v.len() != len {
        return Err(crate::Error::Dimension {
            what: what.to_string(),
            expected: format!("{len}x1 (a column vector)"),
            rows: v.len(),
            cols: 1,
        });
    }
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(i) => Err(crate::Error::NonFinite {
            what: what.to_string(),
            row: i,
            col: 0,
            value: v[i],
        }),
    }
}

/// A plant described by implicit subsystem equations (appendix 1 of the
/// source study):
///
/// `x' = Fxd x' + Fx x + Fy y + Fu u`, `y = Gxd x' + Gx x + Gy y + Gu u`.
///
/// Such descriptions arise when subsystems (airframe, actuators, sensors)
/// are written separately and their outputs feed each other's derivatives.
#[derive(Debug, Clone, PartialEq)]
pub struct Subsystems {
    /// Derivative feedback into the derivative, n x n.
    pub fxd: DMatrix<f64>,
    /// State into the derivative, n x n.
    pub fx: DMatrix<f64>,
    /// Output into the derivative, n x p.
    pub fy: DMatrix<f64>,
    /// Input into the derivative, n x m.
    pub fu: DMatrix<f64>,
    /// Derivative into the output, p x n.
    pub gxd: DMatrix<f64>,
    /// State into the output, p x n.
    pub gx: DMatrix<f64>,
    /// Output into the output, p x p.
    pub gy: DMatrix<f64>,
    /// Input into the output, p x m.
    pub gu: DMatrix<f64>,
}

impl Subsystems {
    /// Solves the implicit equations for the standard quadruple:
    /// `[[I - Fxd, -Fy], [-Gxd, I - Gy]] [x'; y] = [[Fx, Fu], [Gx, Gu]] [x; u]`.
    /// A singular left-hand block is an algebraic loop with no unique
    /// solution and is reported as such, never inverted approximately.
    pub fn assemble(&self) -> Result<Continuous> {
        check_square("Fxd", &self.fxd)?;
        let n = self.fxd.nrows();
        let p = self.gy.nrows();
        let m = self.fu.ncols();
        check_shape("Fx", &self.fx, n, n, "states x states")?;
        check_shape("Fy", &self.fy, n, p, "states x outputs")?;
        check_shape("Fu", &self.fu, n, m, "states x inputs")?;
        check_shape("Gxd", &self.gxd, p, n, "outputs x states")?;
        check_shape("Gx", &self.gx, p, n, "outputs x states")?;
        check_shape("Gy", &self.gy, p, p, "outputs x outputs")?;
        check_shape("Gu", &self.gu, p, m, "outputs x inputs")?;
        let named = [
            ("Fxd", &self.fxd),
            ("Fx", &self.fx),
            ("Fy", &self.fy),
            ("Fu", &self.fu),
            ("Gxd", &self.gxd),
            ("Gx", &self.gx),
            ("Gy", &self.gy),
            ("Gu", &self.gu),
        ];
        for (name, m) in named {
            check_finite(name, m)?;
        }
        let mut lhs = DMatrix::<f64>::identity(n + p, n + p);
        {
            let mut v = lhs.view_mut((0, 0), (n, n));
            v -= &self.fxd;
        }
        {
            let mut v = lhs.view_mut((0, n), (n, p));
            v -= &self.fy;
        }
        {
            let mut v = lhs.view_mut((n, 0), (p, n));
            v -= &self.gxd;
        }
        {
            let mut v = lhs.view_mut((n, n), (p, p));
            v -= &self.gy;
        }
        let mut rhs = DMatrix::zeros(n + p, n + m);
        rhs.view_mut((0, 0), (n, n)).copy_from(&self.fx);
        rhs.view_mut((0, n), (n, m)).copy_from(&self.fu);
        rhs.view_mut((n, 0), (p, n)).copy_from(&self.gx);
        rhs.view_mut((n, n), (p, m)).copy_from(&self.gu);
        let sol = solve(
            &lhs,
            &rhs,
            "[[I - Fxd, -Fy], [-Gxd, I - Gy]]",
            "the subsystems form an algebraic loop with no unique solution",
        )?;
        Continuous::new(
            sol.view((0, 0), (n, n)).into_owned(),
            sol.view((0, n), (n, m)).into_owned(),
            sol.view((n, 0), (p, n)).into_owned(),
            sol.view((n, n), (p, m)).into_owned(),
        )
    }
}
