//! The safe side of the boundary: the [`Model`] trait an FMU crate
//! implements, what it is given at instantiation, and the resource paths.
//!
//! Nothing here names a standard. Both export layers call the same trait
//! methods with values they have already checked, so a model behaves the
//! same whether a master loads it as FMI 2.0 or as FMI 3.0.

use std::path::PathBuf;

use fmi2::ModelDescription;

/// What a model gets at instantiation.
#[derive(Debug, Clone)]
pub struct InstantiateContext<'a> {
    /// The instance name the master chose.
    pub instance_name: &'a str,
    /// The FMU's `resources/` folder: from FMI 2.0's `file:` URI, or FMI
    /// 3.0's path as given.
    pub resource_dir: Option<PathBuf>,
}

/// A model behind the FMI interfaces. Implementations contain no `unsafe`
/// and never see a pointer: the framework has checked every value
/// reference (it exists, has this type, may be set now) and every value
/// (no NaN) before calling a setter.
pub trait Model: Clone + Send + 'static {
    /// Builds a fresh instance from the FMU's resources, with the
    /// description it implements; the framework checks the master's GUID
    /// (FMI 3.0: instantiation token) against `description.guid` and uses
    /// its variables for dispatch.
    fn instantiate(ctx: &InstantiateContext) -> Result<(Self, ModelDescription), String>;
    /// Value of a Real (FMI 3.0: Float64) variable.
    fn get_real(&self, vr: u32) -> f64;
    /// Sets a Real variable (not NaN, settable now).
    fn set_real(&mut self, vr: u32, value: f64);
    /// Value of an Integer (FMI 3.0: Int32) variable.
    fn get_integer(&self, _vr: u32) -> i32 {
        0
    }
    /// Sets an Integer variable.
    fn set_integer(&mut self, _vr: u32, _value: i32) {}
    /// Value of a Boolean variable.
    fn get_boolean(&self, _vr: u32) -> bool {
        false
    }
    /// Sets a Boolean variable.
    fn set_boolean(&mut self, _vr: u32, _value: bool) {}
    /// Value of a String variable.
    fn get_string(&self, _vr: u32) -> String {
        String::new()
    }
    /// Sets a String variable.
    fn set_string(&mut self, _vr: u32, _value: &str) {}
    /// Called on entering initialisation mode with the experiment start
    /// time.
    fn enter_initialization(&mut self, _start_time: f64) -> Result<(), String> {
        Ok(())
    }
    /// Called on leaving initialisation mode: validate the parameters and
    /// compute what the steps need. An error keeps the instance in
    /// initialisation mode so the master can correct the parameters.
    fn exit_initialization(&mut self) -> Result<(), String>;
    /// Advances from `t` to `t + h` (`h > 0`, `t` the current time).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;
    /// Appends the model's complete state to `out`.
    fn serialize(&self, out: &mut Vec<u8>);
    /// Rebuilds a model from bytes written by [`Model::serialize`], using
    /// `self` for whatever the bytes do not carry (configuration).
    fn deserialize(&self, bytes: &[u8]) -> Result<Self, String>;

    // FMI 3.0 clocks: a model whose description has clocks implements
    // these (`crate::clocks` says when each is called).

    /// Called once at instantiation when the importer runs the clocks in
    /// Event Mode (FMI 3.0's `eventModeUsed`): from then on only
    /// [`Model::update_clocks`] runs a clock's instants, and a step that
    /// would pass one not run is refused ([`Model::refuse_step`]). Without this call the model's steps run
    /// every instant they pass, as under FMI 2.0.
    fn use_clocks(&mut self) {}
    /// With [`Model::use_clocks`]: why a step from `t` by `h` may not be
    /// taken (it would pass an instant not run, see
    /// [`crate::missed_instant`]), checked before [`Model::do_step`]; a
    /// refused step changes nothing.
    fn refuse_step(&mut self, _t: f64, _h: f64) -> Option<String> {
        None
    }
    /// Whether input clock `k` (its position among the description's
    /// clocks) ticks at the current time with its instant not yet run.
    fn clock_due(&self, _k: usize) -> bool {
        false
    }
    /// Runs the current instant of the clocks with `active[k]`, with the
    /// inputs as set (fmi3UpdateDiscreteStates). Each active clock is
    /// due. An error changes nothing.
    fn update_clocks(&mut self, _active: &[bool]) -> Result<(), String> {
        Ok(())
    }

    // FMI 3.0 Scheduled Execution: a model whose description declares it
    // implements these (`crate::scheduled`).

    /// Called once at instantiation for Scheduled Execution: from then on
    /// the model runs its input clocks' partitions only when
    /// [`Model::activate_partition`] is called. The error says why this
    /// model cannot run so.
    fn use_partitions(&mut self) -> Result<(), String> {
        Err("this FMU declares no Scheduled Execution".to_string())
    }
    /// Runs the partition of input clock `k` at `time`, s, with the
    /// inputs as set; an error (a time that is not the clock's tick, or
    /// before the last activation) changes nothing.
    fn activate_partition(&mut self, _k: usize, _time: f64) -> Result<(), String> {
        Err("this FMU has no model partitions".to_string())
    }

    // Model Exchange: a model whose description declares ModelExchange
    // implements these; the framework checks every length and value first.

    /// Whether this instance can run as Model Exchange; the error says why
    /// not.
    fn model_exchange(&self) -> Result<(), String> {
        Err("this FMU implements Co-Simulation only".to_string())
    }
    /// The number of continuous states.
    fn continuous_states(&self) -> usize {
        0
    }
    /// Writes the continuous states (`x.len()` is their number).
    fn get_continuous_states(&self, _x: &mut [f64]) {}
    /// Sets the continuous states (finite, their number).
    fn set_continuous_states(&mut self, _x: &[f64]) {}
    /// Writes the state derivatives at the current time, states and inputs.
    fn get_derivatives(&self, _dx: &mut [f64]) {}
    /// Sets the independent variable (finite, not before the last
    /// accepted time).
    fn set_time(&mut self, _t: f64) {}
}

/// The path of `resources/config.toml` of an instance being created.
pub fn config_path(ctx: &InstantiateContext) -> Result<PathBuf, String> {
    let dir = ctx.resource_dir.as_ref().ok_or("the resource location is missing (FMI 2.0: not a file: URI), so resources/config.toml cannot be read")?;
    Ok(dir.join("config.toml"))
}
