//! The `damping` metric: the exact closed-loop damping of the ideal law
//! a case runs, from the core rather than the co-simulation. Defined
//! where the system holds one of our plants and one of our controllers
//! whose measurements are the plant's states (state feedback, the study's
//! `u = v - H x`) and whose groups share one computational delay: the
//! plant's A and B and the law's gains are the start values the case
//! gives them (so scale and set factors count), the law's structure is
//! its shipped configuration (so rebuilt periods count), each plant input
//! is held one base frame, and the converters are ideal. The value is the
//! smallest damping ratio of the closed loop's poles at the program
//! period, mapped to the s plane (a real stable pole counts 1, an
//! unstable one below 0).

use master::cosim::{System, Value};
use sampled_data::analysis::damping_and_frequency;
use sampled_data::c2d::{continuous_poles, eigenvalues};
use sampled_data::multirate::{ClosedLoopProgram, FeedbackGroup, MultirateLaw};
use sampled_data::{Continuous, DMatrix};

fn config_text(system: &System, component: &str) -> Result<(String, String), String> {
    let dir = system
        .resources_of(component)
        .ok_or_else(|| format!("no component '{component}'"))?;
    let path = dir.join("config.toml");
    let text = std::fs::read_to_string(&path).map_err(|_| {
        format!("component '{component}' has no resources/config.toml: it is not one of our FMUs")
    })?;
    Ok((format!("{component}:resources/config.toml"), text))
}

fn real(system: &System, name: &str) -> Result<f64, String> {
    match system.start_value(name)? {
        Some(Value::Real(v)) => Ok(v),
        _ => Err(format!("'{name}' has no Real start value")),
    }
}

/// The smallest closed-loop damping ratio of plant `plant` under law
/// `law`, as the system's start values stand.
pub fn ideal_damping(system: &System, plant: &str, law: &str) -> Result<f64, String> {
    let (pf, pt) = config_text(system, plant)?;
    let p = fmu_plant::config::PlantConfig::from_toml(&pf, &pt)
        .and_then(|c| c.validate(&pf))
        .map_err(|e| format!("component '{plant}' is not one of our plants: {e}"))?;
    let (n, m) = (p.system.states(), p.system.inputs());
    let a = DMatrix::from_fn(n, n, |i, j| (i, j));
    let b = DMatrix::from_fn(n, m, |i, j| (i, j));
    let get = |what: &str, (i, j): (usize, usize)| {
        real(system, &format!("{plant}.{what}[{},{}]", i + 1, j + 1))
    };
    let a: DMatrix<f64> = DMatrix::from_iterator(
        n,
        n,
        a.iter()
            .map(|&ij| get("A", ij))
            .collect::<Result<Vec<_>, _>>()?,
    );
    let b: DMatrix<f64> = DMatrix::from_iterator(
        n,
        m,
        b.iter()
            .map(|&ij| get("B", ij))
            .collect::<Result<Vec<_>, _>>()?,
    );
    let (lf, lt) = config_text(system, law)?;
    let cfg = fmu_controller::config::ControllerConfig::from_toml(&lf, &lt)
        .map_err(|e| format!("component '{law}' is not one of our controllers: {e}"))?;
    let validated = cfg
        .validate(&lf)
        .map_err(|e| format!("component '{law}': {e}"))?;
    if cfg.measurements.len() != n || cfg.outputs.len() != m {
        return Err(format!(
            "the law measures {} signals and drives {} inputs; the plant has {n} states and {m} inputs (the damping is defined for state feedback)",
            cfg.measurements.len(),
            cfg.outputs.len()
        ));
    }
    let delay = validated.groups.first().map_or(0, |g| g.delay);
    if validated.groups.iter().any(|g| g.delay != delay) {
        return Err("the law's groups have different delays".to_string());
    }
    let commands = cfg.commands.len();
    let mut groups = Vec::new();
    for g in &validated.groups {
        // The group's gains as the case gives them, spread over every
        // state (a group reads some measurements only).
        let mut gain = DMatrix::zeros(m, n);
        for (k, &state) in g.inputs.iter().enumerate() {
            for i in 0..m {
                gain[(i, state)] =
                    real(system, &format!("{law}.{}.H[{},{}]", g.name, i + 1, k + 1))?;
            }
        }
        let mut mixing = DMatrix::zeros(m, commands);
        for i in 0..m {
            for j in 0..commands {
                mixing[(i, j)] = real(system, &format!("{law}.{}.G[{},{}]", g.name, i + 1, j + 1))?;
            }
        }
        groups.push(FeedbackGroup {
            multiple: g.multiple as usize,
            gain,
            mixing,
        });
    }
    let plant_model = Continuous::with_state_output(a, b).map_err(|e| e.to_string())?;
    let core = MultirateLaw::new(cfg.base_period, groups, delay).map_err(|e| e.to_string())?;
    let cl = ClosedLoopProgram::new(&plant_model, &core).map_err(|e| e.to_string())?;
    let z = eigenvalues(&cl.phi_cl, "Phi_cl").map_err(|e| e.to_string())?;
    // Poles at the origin (the delay states) have no s-plane equivalent.
    let z: Vec<_> = z.into_iter().filter(|p| p.norm() > 1e-12).collect();
    let s = continuous_poles(&z, cl.period).map_err(|e| e.to_string())?;
    Ok(s.iter()
        .map(|&p| damping_and_frequency(p).0)
        .fold(f64::INFINITY, f64::min))
}
