//! Runs from Python: `simulate` (a whole run, the CLI's `dfc simulate`)
//! and `System` (build, set, get and step by hand, for users' own loops).
//!
//! Both take their arguments as `dfc simulate` does (`name=value` sets,
//! input tables with the CLI's semantics, the same names), through the
//! application crate's [`dfc::simulate::prepare`], so a Python run and a
//! CLI run of the same arguments are the same run.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use master::cosim::{Initial, Mode, Recording, Sink, Value};
use master::table::InputTable;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLike2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use dfc::simulate::{prepare, Prepared, SimulateArgs, SimulateError};

use crate::errors::{error, Kind};

/// How often a run looks for Ctrl-C.
const SIGNAL_CHECK: Duration = Duration::from_millis(100);

/// What kind of Python exception a preparation error is.
fn prepare_error(e: SimulateError) -> PyErr {
    match e {
        SimulateError::Argument(m) => error(Kind::Argument, m),
        SimulateError::System(e) => system_error(e),
        other => error(Kind::Simulation, other.to_string()),
    }
}

/// A system's error: a name it lacks is the caller's mistake, the rest is
/// the run's.
fn system_error(e: master::cosim::SystemError) -> PyErr {
    let kind = if matches!(e, master::cosim::SystemError::Variable { .. }) {
        Kind::Argument
    } else {
        Kind::Simulation
    };
    error(kind, e.to_string())
}

fn mode_of(mode: &str) -> PyResult<Mode> {
    match mode {
        "gauss-seidel" => Ok(Mode::GaussSeidel),
        "jacobi" => Ok(Mode::Jacobi),
        m => Err(error(
            Kind::Argument,
            format!("mode: '{m}' is not a mode (gauss-seidel, jacobi)"),
        )),
    }
}

fn initial_of(initial: &str) -> PyResult<Initial> {
    match initial {
        "propagated" => Ok(Initial::Propagated),
        "start" => Ok(Initial::StartValues),
        m => Err(error(
            Kind::Argument,
            format!("initial_inputs: '{m}' is not a choice (propagated, start)"),
        )),
    }
}

/// A sink that records and, every tenth of a second, takes the GIL back
/// to see whether the user pressed Ctrl-C.
struct Interruptible {
    rec: Recording,
    last: Instant,
    interrupted: Option<PyErr>,
}

impl Sink for Interruptible {
    fn header(&mut self, columns: &[String], text_columns: &[usize]) -> std::io::Result<()> {
        self.rec.header(columns, text_columns)
    }
    fn row(&mut self, row: &[f64], texts: &[String]) -> std::io::Result<()> {
        self.rec.row(row, texts)?;
        if self.last.elapsed() >= SIGNAL_CHECK {
            self.last = Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                self.interrupted = Some(e);
                return Err(std::io::Error::other("interrupted"));
            }
        }
        Ok(())
    }
    fn warning(&mut self, message: &str) {
        self.rec.warning(message);
    }
}

/// An input table from the Python layer: names and rows, time first.
fn table(
    names: Option<Vec<String>>,
    rows: Option<PyArrayLike2<'_, f64, AllowTypeChange>>,
) -> PyResult<Option<(String, InputTable)>> {
    match (names, rows) {
        (Some(names), Some(rows)) => {
            let v = rows.as_array();
            if v.ncols() != names.len() + 1 {
                return Err(error(
                    Kind::Argument,
                    format!(
                        "inputs: {} columns of values for {} names (time first, then one column per name)",
                        v.ncols(),
                        names.len()
                    ),
                ));
            }
            if v.nrows() > fmi2::limits::MAX_TABLE_ROWS {
                return Err(error(
                    Kind::Argument,
                    format!(
                        "inputs: {} rows is more than the limit of {} for an input table",
                        v.nrows(),
                        fmi2::limits::MAX_TABLE_ROWS
                    ),
                ));
            }
            let rows: Vec<Vec<f64>> = v.rows().into_iter().map(|r| r.to_vec()).collect();
            let t = InputTable::new(names, rows)
                .map_err(|e| error(Kind::Argument, format!("inputs: {e}")))?;
            Ok(Some(("inputs".to_string(), t)))
        }
        (None, None) => Ok(None),
        _ => Err(error(
            Kind::Argument,
            "inputs: give names and rows together",
        )),
    }
}

/// Runs a system file or one FMU. Returns a dict: `columns`, `data`
/// (rows: time then one column per numeric variable, NaN in a String
/// column), `texts` (String columns by name), `interrupted`, `steps`,
/// `step`, `notes`, `warnings`, `terminated_by`.
#[pyfunction]
#[pyo3(signature = (path, stop=None, step=None, start=None, interval=None, sets=Vec::new(), input_names=None, input_rows=None, record=Vec::new(), mode="gauss-seidel", initial_inputs="propagated", max_steps=fmi2::limits::DEFAULT_MAX_STEPS, allow_non_finite=false, interfaces=Vec::new(), solver="dopri5", tolerance=None))]
#[allow(clippy::too_many_arguments)]
fn simulate<'py>(
    py: Python<'py>,
    path: PathBuf,
    stop: Option<f64>,
    step: Option<f64>,
    start: Option<f64>,
    interval: Option<f64>,
    sets: Vec<String>,
    input_names: Option<Vec<String>>,
    input_rows: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    record: Vec<String>,
    mode: &str,
    initial_inputs: &str,
    max_steps: u64,
    allow_non_finite: bool,
    interfaces: Vec<String>,
    solver: &str,
    tolerance: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let method = master::me::Method::from_name(solver).ok_or_else(|| {
        error(
            Kind::Argument,
            format!("solver: '{solver}' is not a solver (dopri5 or rosenbrock23)"),
        )
    })?;
    if let Some(t) = tolerance.filter(|t| !master::me::is_valid_tolerance(*t)) {
        return Err(error(
            Kind::Argument,
            format!("tolerance: {t}: a relative tolerance must be in (0, 1)"),
        ));
    }
    let args = SimulateArgs {
        file: path,
        start,
        stop,
        step,
        interval,
        sets,
        input: None,
        table: table(input_names, input_rows)?,
        mode: mode_of(mode)?,
        record,
        initial: initial_of(initial_inputs)?,
        max_steps,
        allow_non_finite,
        interfaces,
        solver: master::me::SolverOptions { method, tolerance },
    };
    let mut prepared = py.detach(|| prepare(&args)).map_err(prepare_error)?;
    let mut sink = Interruptible {
        rec: Recording::default(),
        last: Instant::now(),
        interrupted: None,
    };
    let outcome = py.detach(|| prepared.run(&mut sink));
    let interrupted = sink.interrupted.is_some();
    let report = match outcome {
        Ok(r) => Some(r),
        Err(_) if interrupted => None,
        Err(e) => return Err(system_error(e)),
    };
    result_dict(py, sink.rec, interrupted, report, prepared.notes.clone())
}

fn result_dict<'py>(
    py: Python<'py>,
    rec: Recording,
    interrupted: bool,
    report: Option<master::cosim::RunReport>,
    notes: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let width = rec.columns.len() + 1;
    let mut data = Array2::<f64>::zeros((rec.rows.len(), width));
    for (i, r) in rec.rows.iter().enumerate() {
        for (j, v) in r.iter().enumerate().take(width) {
            data[[i, j]] = *v;
        }
    }
    let texts = PyDict::new(py);
    for &k in &rec.text_columns {
        let name = &rec.columns[k];
        texts.set_item(name, rec.text_column(name).unwrap_or_default())?;
    }
    d.set_item("columns", PyList::new(py, &rec.columns)?)?;
    d.set_item("data", data.into_pyarray(py))?;
    d.set_item("texts", texts)?;
    d.set_item("interrupted", interrupted)?;
    d.set_item("warnings", rec.warnings)?;
    d.set_item("notes", notes)?;
    match report {
        Some(r) => {
            d.set_item("steps", r.steps)?;
            d.set_item("step", r.step)?;
            d.set_item("terminated_by", r.terminated_by)?;
            let events: Vec<(String, f64, &str)> = r
                .events
                .iter()
                .map(|(c, e)| (c.clone(), e.time, e.kind.name()))
                .collect();
            d.set_item("events", events)?;
        }
        None => {
            d.set_item("steps", py.None())?;
            d.set_item("step", py.None())?;
            d.set_item("terminated_by", py.None())?;
            d.set_item("events", PyList::empty(py))?;
        }
    }
    Ok(d)
}

/// A Python value as one of ours, for a variable of `kind`.
fn value_for(
    kind: &fmi2::description::VariableKind,
    v: &Bound<'_, PyAny>,
    name: &str,
) -> PyResult<Value> {
    use fmi2::description::VariableKind as K;
    let bad = |what: &str| {
        error(
            Kind::Argument,
            format!(
                "{name}: expected {what}, got {}",
                v.repr().map_or_else(|_| "?".to_string(), |r| r.to_string())
            ),
        )
    };
    Ok(match kind {
        K::Real { .. } => Value::Real(v.extract::<f64>().map_err(|_| bad("a number"))?),
        K::Integer { .. } | K::Enumeration { .. } => {
            if v.is_instance_of::<pyo3::types::PyBool>() {
                return Err(bad("an integer"));
            }
            Value::Integer(
                v.extract::<i32>()
                    .map_err(|_| bad("an integer (32 bits)"))?,
            )
        }
        K::Boolean { .. } => Value::Boolean(v.extract::<bool>().map_err(|_| bad("a bool"))?),
        K::String { .. } => Value::String(v.extract::<String>().map_err(|_| bad("a str"))?),
    })
}

/// The elements of a nested sequence (or numpy array) of `shape`,
/// row-major, or the error naming the array and its shape.
fn flatten<'py>(
    v: &Bound<'py, PyAny>,
    shape: &[u64],
    name: &str,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let dims = shape
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join(" x ");
    let bad = || {
        error(
            Kind::Argument,
            format!(
                "{name}: expected a nested sequence of shape {dims}, got {}",
                v.repr().map_or_else(|_| "?".to_string(), |r| r.to_string())
            ),
        )
    };
    // A numpy array is taken as its nested lists.
    let v = if v.hasattr("tolist")? && !v.is_instance_of::<pyo3::types::PyString>() {
        v.call_method0("tolist")?
    } else {
        v.clone()
    };
    fn walk<'py>(
        v: &Bound<'py, PyAny>,
        shape: &[u64],
        out: &mut Vec<Bound<'py, PyAny>>,
    ) -> Result<(), ()> {
        let Some((&n, rest)) = shape.split_first() else {
            out.push(v.clone());
            return Ok(());
        };
        if v.is_instance_of::<pyo3::types::PyString>() {
            return Err(());
        }
        let items: Vec<Bound<'py, PyAny>> = v
            .try_iter()
            .map_err(|_| ())?
            .collect::<PyResult<_>>()
            .map_err(|_| ())?;
        if items.len() as u64 != n {
            return Err(());
        }
        items.iter().try_for_each(|i| walk(i, rest, out))
    }
    let mut out = Vec::new();
    walk(&v, shape, &mut out).map_err(|_| bad())?;
    Ok(out)
}

/// Nested lists of `shape` from row-major values.
fn nest(
    py: Python<'_>,
    shape: &[u64],
    values: &mut impl Iterator<Item = Py<PyAny>>,
) -> PyResult<Py<PyAny>> {
    let Some((&n, rest)) = shape.split_first() else {
        return Ok(values.next().unwrap_or_else(|| py.None()));
    };
    let mut items = Vec::with_capacity(n as usize);
    for _ in 0..n {
        items.push(nest(py, rest, values)?);
    }
    Ok(pyo3::types::PyList::new(py, items)?.into_any().unbind())
}

fn value_to_py(py: Python<'_>, v: Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::Real(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any().unbind(),
        Value::Boolean(b) => pyo3::types::PyBool::new(py, b)
            .to_owned()
            .into_any()
            .unbind(),
        Value::String(s) => s.into_pyobject(py)?.into_any().unbind(),
    })
}

/// Where a hand-stepped system is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Built,
    Running,
    Ended,
}

/// What a [`System`] holds, behind its lock.
struct Hand {
    prepared: Prepared,
    /// The system inputs' values, given to the FMUs at initialize.
    inputs: Vec<f64>,
    mode: Mode,
    time: f64,
    phase: Phase,
}

/// A system of FMUs to drive by hand: set values, initialize, step, get.
/// Calls from several Python threads take turns (FMI allows no two calls
/// into one instance at once).
#[pyclass(module = "dfc._native")]
pub struct System {
    hand: std::sync::Mutex<Hand>,
}

#[pymethods]
impl System {
    /// Opens a system file or one FMU; `sets` as `dfc simulate --set`.
    #[new]
    #[pyo3(signature = (path, sets=Vec::new(), mode="gauss-seidel"))]
    fn new(py: Python<'_>, path: PathBuf, sets: Vec<String>, mode: &str) -> PyResult<System> {
        let mode = mode_of(mode)?;
        let args = SimulateArgs {
            file: path,
            start: None,
            // A hand-driven system has no stop time of its own; the
            // grid check in prepare needs one, and each step() call gives
            // its own step.
            stop: Some(1.0),
            step: None,
            interval: None,
            sets,
            input: None,
            table: None,
            mode,
            record: Vec::new(),
            initial: Initial::Propagated,
            max_steps: u64::MAX,
            allow_non_finite: true,
            interfaces: Vec::new(),
            solver: master::me::SolverOptions::default(),
        };
        let mut prepared = py.detach(|| prepare(&args)).map_err(prepare_error)?;
        let inputs = prepared.input_values(0.0);
        Ok(System {
            hand: std::sync::Mutex::new(Hand {
                prepared,
                inputs,
                mode,
                time: 0.0,
                phase: Phase::Built,
            }),
        })
    }

    /// The components' names.
    #[getter]
    fn components(&self) -> Vec<String> {
        self.lock().components()
    }

    /// The system inputs' names.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        let mut guard = self.lock();
        let this = &mut *guard;
        this.prepared
            .system()
            .input_names()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    /// Every component output, `comp.var`.
    #[getter]
    fn outputs(&self) -> Vec<String> {
        let mut guard = self.lock();
        let this = &mut *guard;
        this.prepared.system().output_names()
    }

    /// The connections, `(from, to)`.
    #[getter]
    fn connections(&self) -> Vec<(String, String)> {
        let mut guard = self.lock();
        let this = &mut *guard;
        this.prepared.system().connections().to_vec()
    }

    /// The current time.
    #[getter]
    fn time(&self) -> f64 {
        let mut guard = self.lock();
        let this = &mut *guard;
        this.time
    }

    /// Sets a system input (any time), or a variable: before
    /// `initialize` a start value of any type, after it a Real input or
    /// tunable parameter. An FMI 3.0 array takes a nested sequence (or a
    /// numpy array) of its shape, every element checked before any is set.
    fn set(&self, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let mut guard = self.lock();
        let this = &mut *guard;
        this.check_open("set")?;
        let q = this.prepared.qualified(name);
        if let Some(i) = this.prepared.system().input_index(name) {
            let v: f64 = value.extract().map_err(|_| {
                error(
                    Kind::Argument,
                    format!("{name}: a system input takes a number"),
                )
            })?;
            this.inputs[i] = v;
            if this.phase == Phase::Running {
                this.prepared.system_mut().set_input(i, v);
            }
            return Ok(());
        }
        if let Some((shape, names)) = this.prepared.system().array_elements(&q) {
            // An FMI 3.0 array: a nested sequence (or a numpy array) of
            // its shape, each element checked before any is set.
            let flat = flatten(value, &shape, &q)?;
            let mut values = Vec::with_capacity(names.len());
            for (n, v) in names.iter().zip(&flat) {
                let kind = this
                    .prepared
                    .system()
                    .variable(n)
                    .map_err(|e| error(Kind::Argument, format!("{n}: {e}")))?
                    .kind
                    .clone();
                values.push((n.clone(), value_for(&kind, v, n)?));
            }
            let (phase, t) = (this.phase, this.time);
            let system = this.prepared.system_mut();
            if phase == Phase::Built {
                for (n, v) in &values {
                    system
                        .check_start(n, v)
                        .map_err(|e| error(Kind::Argument, e.to_string()))?;
                }
                for (n, v) in values {
                    system
                        .set_start(&n, v)
                        .map_err(|e| error(Kind::Argument, e.to_string()))?;
                }
                return Ok(());
            }
            if values.iter().any(|(_, v)| !matches!(v, Value::Real(_))) {
                return Err(error(
                    Kind::Argument,
                    format!("{q}: after initialize only Real values can be set"),
                ));
            }
            for (n, v) in values {
                if let Value::Real(x) = v {
                    system
                        .set(&n, x, t)
                        .map_err(|e| error(Kind::Simulation, e.to_string()))?;
                }
            }
            return Ok(());
        }
        let kind = this
            .prepared
            .system()
            .variable(&q)
            .map_err(|e| error(Kind::Argument, format!("{q}: {e}")))?
            .kind
            .clone();
        let v = value_for(&kind, value, &q)?;
        let system = this.prepared.system_mut();
        match (this.phase, v) {
            (Phase::Built, v) => system
                .set_start(&q, v)
                .map_err(|e| error(Kind::Argument, e.to_string())),
            (_, Value::Real(x)) => system
                .set(&q, x, this.time)
                .map_err(|e| error(Kind::Simulation, e.to_string())),
            _ => Err(error(
                Kind::Argument,
                format!("{q}: after initialize only Real values can be set"),
            )),
        }
    }

    /// The value of `comp.var` (a float, int, bool or str; an FMI 3.0
    /// array as nested lists), after `initialize`.
    fn get(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let mut guard = self.lock();
        let this = &mut *guard;
        if this.phase == Phase::Built {
            return Err(error(
                Kind::Argument,
                format!("get {name}: call initialize() first"),
            ));
        }
        let q = this.prepared.qualified(name);
        let t = this.time;
        if let Some((shape, names)) = this.prepared.system().array_elements(&q) {
            // An FMI 3.0 array: nested lists of its shape, row-major.
            let mut flat = Vec::with_capacity(names.len());
            for n in &names {
                let v = this
                    .prepared
                    .system_mut()
                    .get_value(n, t)
                    .map_err(|e| error(Kind::Argument, e.to_string()))?;
                flat.push(value_to_py(py, v)?);
            }
            return nest(py, &shape, &mut flat.into_iter());
        }
        let v = this
            .prepared
            .system_mut()
            .get_value(&q, t)
            .map_err(|e| error(Kind::Argument, e.to_string()))?;
        value_to_py(py, v)
    }

    /// Initialises every FMU at `start` (connected inputs take their
    /// sources' values in dependency order).
    #[pyo3(signature = (start=0.0))]
    fn initialize(&self, py: Python<'_>, start: f64) -> PyResult<()> {
        let mut guard = self.lock();
        let this = &mut *guard;
        if this.phase != Phase::Built {
            return Err(error(
                Kind::Argument,
                "initialize: the system is already initialised",
            ));
        }
        if !start.is_finite() {
            return Err(error(
                Kind::Argument,
                format!("initialize: start must be finite, got {start}"),
            ));
        }
        let inputs = this.inputs.clone();
        let system = this.prepared.system_mut();
        py.detach(|| system.initialize_with(start, Initial::Propagated, Some(&inputs)))
            .map_err(|e| error(Kind::Simulation, e.to_string()))?;
        this.time = start;
        this.phase = Phase::Running;
        Ok(())
    }

    /// One communication step of `h` seconds from the current time; `n`
    /// steps when given.
    #[pyo3(signature = (h, n=1))]
    fn step(&self, py: Python<'_>, h: f64, n: u64) -> PyResult<()> {
        let mut guard = self.lock();
        let this = &mut *guard;
        if this.phase != Phase::Running {
            return Err(error(
                Kind::Argument,
                "step: call initialize() first (and not after terminate())",
            ));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(error(
                Kind::Argument,
                format!("step: h must be a positive number of seconds, got {h}"),
            ));
        }
        let (mode, start) = (this.mode, this.time);
        let system = this.prepared.system_mut();
        let mut t = start;
        let r = py.detach(|| {
            for k in 0..n {
                system.step(t, h, mode)?;
                // Time as start + k h, not a running sum: no drift.
                t = start + (k + 1) as f64 * h;
            }
            Ok::<(), master::cosim::SystemError>(())
        });
        this.time = t;
        r.map_err(|e| error(Kind::Simulation, e.to_string()))
    }

    /// Ends the run (fmi2Terminate).
    fn terminate(&self) -> PyResult<()> {
        let mut guard = self.lock();
        let this = &mut *guard;
        if this.phase != Phase::Running {
            return Err(error(
                Kind::Argument,
                "terminate: the system is not running",
            ));
        }
        let t = this.time;
        this.phase = Phase::Ended;
        this.prepared
            .system_mut()
            .terminate(t)
            .map_err(|e| error(Kind::Simulation, e.to_string()))
    }

    /// Puts every FMU back as built (fmi2Reset), to run again from
    /// `initialize`; the start values given so far stay.
    fn reset(&self) -> PyResult<()> {
        let mut guard = self.lock();
        let this = &mut *guard;
        let mark = this.prepared.mark();
        this.prepared
            .reset(mark)
            .map_err(|e| error(Kind::Simulation, e.to_string()))?;
        this.time = 0.0;
        this.phase = Phase::Built;
        Ok(())
    }

    fn __repr__(&self) -> String {
        let mut guard = self.lock();
        let this = &mut *guard;
        format!(
            "<dfc.System of {} at t = {}>",
            this.components().join(", "),
            this.time
        )
    }
}

impl System {
    fn lock(&self) -> std::sync::MutexGuard<'_, Hand> {
        // A panic cannot leave a Hand half-changed in a way that matters:
        // its FMUs report their own state.
        self.hand.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Hand {
    fn components(&self) -> Vec<String> {
        self.prepared
            .system()
            .components()
            .iter()
            .map(|s| s.to_string())
            .collect()
    }

    fn check_open(&self, what: &str) -> PyResult<()> {
        if self.phase == Phase::Ended {
            return Err(error(
                Kind::Argument,
                format!("{what}: the system has been terminated (reset() to run again)"),
            ));
        }
        Ok(())
    }
}

/// Adds this module's functions and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_class::<System>()?;
    Ok(())
}
