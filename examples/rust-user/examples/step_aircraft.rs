//! Steps the packaged Aircraft FMU through an elevator step and prints the
//! pitch rate beside what the sampled model predicts.
//!
//! ```sh
//! cargo xtask fmu                                   # packages target/fmu/Aircraft.fmu
//! cargo run -p dfc-rust-user-example --example step_aircraft
//! ```

use master::import::Fmu;
use sampled_data::c2d::zoh;
use sampled_data::DVector;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = dfc_rust_user_example::fmu_dir().join("Aircraft.fmu");
    let fmu = Fmu::open(&path)?;
    let mut aircraft = fmu.instantiate("aircraft", false)?;
    let (eta, q) = (fmu.value_reference("eta")?, fmu.value_reference("q")?);

    let h = 0.0125;
    aircraft.setup_experiment(0.0, None)?;
    aircraft.enter_initialization_mode()?;
    aircraft.exit_initialization_mode()?;
    aircraft.set_real(&[eta], &[0.01])?;

    // The theory: x(k+1) = Phi x(k) + Psi u(k), the input held over each step.
    let model = zoh(&dfc_rust_user_example::f4e()?, h)?;
    let u = DVector::from_vec(vec![0.01, 0.0]);
    let mut x = DVector::zeros(4);
    println!("{:>8} {:>14} {:>14}", "t (s)", "q FMU", "q theory");
    for k in 1..=80 {
        aircraft.do_step((k - 1) as f64 * h, h)?;
        x = model.phi() * &x + model.psi() * &u;
        let mut out = [0.0];
        aircraft.get_real(&[q], &mut out)?;
        if k % 8 == 0 {
            println!("{:>8.4} {:>14.8} {:>14.8}", k as f64 * h, out[0], x[2]);
        }
    }
    aircraft.terminate()?;
    Ok(())
}
