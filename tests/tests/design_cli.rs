//! `dfc design` as a user runs it: the F-4E policy is the study's, the
//! root-locus factors of the study's example equal scipy's, the multirate
//! w-plane closed loop equals an independent computation, and every bad
//! argument is refused with its message.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use fmu_plant::config::PlantConfig;
use integration_tests::{dfc, fmu_binaries, python, scratch};
use sampled_data::Complex;

/// The table row whose first cell is `key`, split into cells.
fn row<'a>(text: &'a str, key: &str) -> Vec<&'a str> {
    text.lines()
        .find(|l| l.starts_with(&format!("| {key} |")))
        .unwrap_or_else(|| panic!("no row {key} in:\n{text}"))
        .trim_matches('|')
        .split('|')
        .map(str::trim)
        .collect()
}

#[test]
fn the_f4e_policy_comes_out_as_the_studys() {
    let dir = scratch("design-policy");
    let (ok, out, err) = dfc(&["design", "policy", "--out", dir.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("- every 0.0125 s: w, q, eta\n- every 0.05 s: u, theta, thrust\n"),
        "{out}"
    );
    for (state, multiple) in [("u", "4"), ("w", "1"), ("q", "1"), ("theta", "4")] {
        let r = row(&out, state);
        assert_eq!(r[4], multiple, "{state}: {r:?}");
        // Exact and Euler agree to the table's five decimals here.
        assert_eq!(r[2], r[3], "{state}: exact vs Euler {r:?}");
    }
    assert_eq!(err, format!("wrote {}\n", dir.join("policy.svg").display()));
    let svg = std::fs::read_to_string(dir.join("policy.svg")).unwrap();
    for l in [
        "open loop, exact",
        "open loop, Euler",
        "under the policy",
        "accepted",
    ] {
        assert!(svg.contains(l), "{l}");
    }
    // The same thresholds given explicitly with the plant's own file.
    let plant = dir.join("f4e.toml");
    std::fs::write(&plant, PlantConfig::default().to_toml()).unwrap();
    let (ok, out2, err) = dfc(&[
        "design",
        "policy",
        plant.to_str().unwrap(),
        "--threshold",
        "u=0.01",
        "--threshold",
        "w=200",
        "--threshold",
        "q=7",
        "--threshold",
        "theta=0.04",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(out, out2);
}

fn example_plant(dir: &Path) -> PathBuf {
    // (s + 10) / (s (s^2 + 4 s + 25)) in controllable form.
    let mut cfg = PlantConfig {
        name: "Example".into(),
        ..PlantConfig::default()
    };
    let ch = |n: &str| fmu_plant::config::Channel {
        name: n.into(),
        unit: None,
        display_unit: None,
        base_unit: None,
        description: None,
    };
    cfg.states = vec![ch("x1"), ch("x2"), ch("x3")];
    cfg.inputs = vec![ch("u")];
    cfg.outputs = vec![ch("y")];
    cfg.a = vec![
        vec![0.0, 1.0, 0.0],
        vec![0.0, 0.0, 1.0],
        vec![0.0, -25.0, -4.0],
    ];
    cfg.b = vec![vec![0.0], vec![0.0], vec![1.0]];
    cfg.c = vec![vec![10.0, 1.0, 0.0]];
    cfg.d = vec![vec![0.0]];
    cfg.x0 = None;
    let p = dir.join("example.toml");
    std::fs::write(&p, cfg.to_toml()).unwrap();
    p
}

fn parse_roots(cell: &str) -> Vec<Complex<f64>> {
    cell.split(", ")
        .map(|s| {
            let parts: Vec<&str> = s.split(' ').collect();
            match parts[..] {
                [re] => Complex::new(re.parse().unwrap(), 0.0),
                [re, sign, im] => {
                    let im: f64 = im.trim_end_matches('j').parse().unwrap();
                    Complex::new(re.parse().unwrap(), if sign == "-" { -im } else { im })
                }
                _ => panic!("{s}"),
            }
        })
        .collect()
}

#[test]
fn root_locus_factors_of_the_studys_example_equal_scipys() {
    let dir = scratch("design-rootlocus");
    let plant = example_plant(&dir);
    let (ok, out, err) = dfc(&[
        "design",
        "rootlocus",
        plant.to_str().unwrap(),
        "--input",
        "u",
        "--output",
        "y",
        "--periods",
        "0.2,0.3,0.4",
        "--gains",
        "0:10:0.5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let script =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../sampled-data/tests/python/design_peer.py");
    for (k, h) in ["0.2", "0.3", "0.4"].iter().enumerate() {
        let section = out.split(&format!("## h = {h} s")).nth(1).unwrap();
        let z = row(section, "z");
        let theirs = Command::new(python())
            .arg(&script)
            .args(["factors", h])
            .output()
            .unwrap();
        let text = String::from_utf8(theirs.stdout).unwrap();
        let mut lines = text.lines();
        let gain: f64 = lines.next().unwrap().parse().unwrap();
        let list = |l: &str| -> Vec<Complex<f64>> {
            let v: Vec<f64> = l.split(' ').skip(1).map(|x| x.parse().unwrap()).collect();
            v.chunks(2).map(|c| Complex::new(c[0], c[1])).collect()
        };
        let (zeros, poles) = (list(lines.next().unwrap()), list(lines.next().unwrap()));
        let ours_gain: f64 = z[1].parse().unwrap();
        assert!(
            (ours_gain - gain).abs() < 1e-6 * gain.abs(),
            "h = {h}: {ours_gain} vs {gain}"
        );
        // The table prints six decimals.
        for (ours, theirs) in [(parse_roots(z[2]), zeros), (parse_roots(z[3]), poles)] {
            assert_eq!(ours.len(), theirs.len());
            for o in &ours {
                assert!(
                    theirs.iter().any(|t| (t - o).norm() < 2e-6),
                    "h = {h}: {o} not in {theirs:?}"
                );
            }
        }
        // w' factors: one zero at 2/h from the zero at infinity in z.
        let wp = row(section, "w'");
        let two_over_h = 2.0 / [0.2, 0.3, 0.4][k];
        assert!(parse_roots(wp[2])
            .iter()
            .any(|z| (z.re - two_over_h).abs() < 1e-5));
    }
    for f in [
        "rootlocus_z.svg",
        "rootlocus_w.svg",
        "rootlocus_w_prime.svg",
    ] {
        let svg = std::fs::read_to_string(dir.join(f)).unwrap();
        assert!(svg.contains("h = 0.3 s"), "{f}");
    }
}

#[test]
fn the_wplane_closed_loop_equals_an_independent_computation() {
    // The default law: its exact closed-loop short period is the case
    // study's (zeta 0.457); a unirate law also shows the study's
    // approximation beside the exact w-plane loop.
    let (ok, out, err) = dfc(&["design", "wplane"]);
    assert!(ok, "{err}");
    assert!(out.contains("| 0.457 |"), "{out}");
    assert!(
        out.contains("Every oscillatory closed-loop mode is inside the damping band 0.35..1.3.")
    );
    let dir = scratch("design-wplane");
    let mut law = fmu_controller::config::ControllerConfig::default();
    for g in &mut law.groups {
        g.multiple = Some(1);
    }
    let p = dir.join("uni12.toml");
    std::fs::write(&p, law.to_toml()).unwrap();
    // `--feedback` is the name for `--law`.
    let (ok, out, err) = dfc(&[
        "design",
        "wplane",
        "--feedback",
        p.to_str().unwrap(),
        "--band",
        "0.6,1.3",
    ]);
    assert!(ok, "{err}");
    // Independent: Phi - Psi (H1 + H2) at 12.5 ms, its short period.
    let plant = PlantConfig::default().validate("<test>").unwrap().system;
    let d = sampled_data::c2d::zoh(&plant, 0.0125).unwrap();
    let h = sampled_data::DMatrix::from_row_slice(
        2,
        4,
        &[0.0, 0.0, -0.154, -1.27, 0.23, 0.0, 0.0, 0.0],
    );
    let z = sampled_data::c2d::eigenvalues(&(d.phi() - d.psi() * h), "cl").unwrap();
    let s = sampled_data::c2d::continuous_poles(&z, 0.0125).unwrap();
    let sp = s
        .iter()
        .copied()
        .filter(|p| p.im > 0.0)
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    let (zeta, _) = sampled_data::analysis::damping_and_frequency(sp);
    assert!(
        out.contains(&format!("| {zeta:.3} |")),
        "{zeta:.3} in {out}"
    );
    assert!(
        out.contains("exact (with D_w) and the study's A_w - B_w H"),
        "{out}"
    );
    // 0.516 is below the band asked for: flagged.
    assert!(
        out.contains("| OUTSIDE |") && out.contains("Outside the damping band 0.6..1.3: "),
        "{out}"
    );
}

#[test]
fn bad_design_arguments_are_refused_with_a_message() {
    let dir = scratch("design-bad");
    let plant = example_plant(&dir);
    let plant = plant.to_str().unwrap();
    let out = dir.to_str().unwrap();
    let bad = |args: &[&str]| {
        let (ok, stdout, err) = dfc(args);
        assert!(!ok && stdout.is_empty(), "{args:?}: {stdout}");
        err
    };
    assert_eq!(
        bad(&["design", "policy", "--threshold", "ww=1", "--out", out]),
        "error: unknown state 'ww' (nearest: 'w', 'q', 'u')\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "policy",
            plant,
            "--threshold",
            "x1=1",
            "--out",
            out
        ]),
        "error: no threshold for state 'x2': give --threshold x2=VARIANCE for every state\n"
    );
    let e = bad(&["design", "policy", "--threshold", "theta=1e6", "--out", out]);
    assert!(
        e.starts_with(
            "error: threshold of state 'theta': is never reached within the horizon of 0.5 s"
        ),
        "{e}"
    );
    assert_eq!(
        bad(&["design", "policy", "--horizon=-1", "--out", out]),
        "error: --horizon must be a positive number of seconds, got -1\n"
    );
    assert_eq!(
        bad(&["design", "policy", "--qc", "0.1,0", "--out", out]),
        "error: --qc 0.1,0: give one number or a 2 x 2 matrix (rows separated by ';')\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "rootlocus",
            "--input",
            "elevator",
            "--output",
            "q",
            "--periods",
            "0.1",
            "--out",
            out
        ]),
        "error: unknown input 'elevator' (nearest: 'eta', 'thrust')\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "rootlocus",
            "--input",
            "eta",
            "--output",
            "q",
            "--periods",
            "0,0.1",
            "--out",
            out
        ]),
        "error: --periods must be a positive number of seconds, got 0\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "rootlocus",
            "--input",
            "eta",
            "--output",
            "q",
            "--periods",
            "0.1",
            "--gains",
            "0:1:-1",
            "--out",
            out
        ]),
        "error: --gains 0:1:-1: expected start:stop:step with stop >= start and step > 0\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "wordlength",
            "--sigma-x",
            "0",
            "--period",
            "0.01",
            "--out",
            out
        ]),
        "error: --sigma-x must be a positive number, got 0\n"
    );
    assert_eq!(
        bad(&["design", "wplane", "--schedule", "thrust=0.03"]),
        "error: --schedule thrust=0.03: not a whole multiple of the base period 0.0125 s\n"
    );
    let e = bad(&["design", "boundary", "/nonexistent/plant.toml"]);
    assert!(e.starts_with("error: /nonexistent/plant.toml"), "{e}");
}

fn law_gains(path: &Path) -> (sampled_data::DMatrix<f64>, sampled_data::DMatrix<f64>) {
    let cfg = fmu_controller::config::ControllerConfig::from_file(path).unwrap();
    let law = cfg.validate("<test>").unwrap();
    assert_eq!(law.groups.len(), 1);
    (law.groups[0].h.clone(), law.groups[0].g.clone())
}

#[test]
fn place_writes_a_law_the_controller_fmu_takes_and_its_exact_design_hits_the_targets() {
    let dir = scratch("design-place");
    let law = dir.join("placed.toml");
    let (ok, out, err) = dfc(&[
        "design",
        "place",
        "--period",
        "0.0125",
        "--poles",
        "-4+3j,-4-3j,-0.8,-1.1",
        "--exact",
        "--law",
        law.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    // The exact design achieves the targets; the w'-plane one (D_w' left
    // out) misses them, which the table shows.
    for target in ["-4.000000 + 3.000000j", "-0.800000", "-1.100000"] {
        let r = row(&out, target);
        assert_eq!(r[3], target, "{r:?}");
        assert_ne!(r[2], target, "{r:?}");
    }
    // The law is the core's exact placement, and the controller FMU takes it.
    let plant = PlantConfig::default().validate("<test>").unwrap().system;
    let d = sampled_data::c2d::zoh(&plant, 0.0125).unwrap();
    let targets: Vec<Complex<f64>> = [(-4.0, 3.0), (-4.0, -3.0), (-0.8, 0.0), (-1.1, 0.0)]
        .iter()
        .map(|&(re, im)| (Complex::new(re, im) * 0.0125).exp())
        .collect();
    let h = sampled_data::design::place_poles(d.phi(), d.psi(), &targets).unwrap();
    let (got, g) = law_gains(&law);
    assert!((&got - &h).norm() < 1e-12 * h.norm(), "{got} vs {h}");
    assert_eq!(g, sampled_data::DMatrix::identity(2, 2));
    let fmu = packaging::package_controller(Some(&law), None, &fmu_binaries(), &dir).unwrap();
    assert!(master::import::Fmu::open(&fmu).is_ok());
}

/// The worst `|T_ij| / |T_ii|` of `C (z I - A)^-1 B` over a few points.
fn coupling(
    a: &sampled_data::DMatrix<f64>,
    b: &sampled_data::DMatrix<f64>,
    c: &sampled_data::DMatrix<f64>,
    points: &[Complex<f64>],
) -> f64 {
    let mut worst: f64 = 0.0;
    for &p in points {
        let m = a.map(|v| Complex::new(-v, 0.0))
            + sampled_data::DMatrix::identity(a.nrows(), a.nrows()) * p;
        let t = c.map(|v| Complex::new(v, 0.0))
            * m.try_inverse().unwrap()
            * b.map(|v| Complex::new(v, 0.0));
        let scale = t[(0, 0)].norm().min(t[(1, 1)].norm());
        worst = worst.max(t[(0, 1)].norm().max(t[(1, 0)].norm()) / scale);
    }
    worst
}

#[test]
fn decouple_refuses_to_cancel_an_unstable_zero_and_offers_the_exact_z_plane_law() {
    let dir = scratch("design-decouple");
    let law = dir.join("dec.toml");
    let base = [
        "design",
        "decouple",
        "--period",
        "0.0125",
        "--outputs",
        "theta,u",
        "--poles",
        "theta=-2",
        "--poles",
        "u=-1",
    ];
    let with = |extra: &[&str]| {
        let mut v: Vec<&str> = base.to_vec();
        v.extend_from_slice(extra);
        v.push("--law");
        v.push(law.to_str().unwrap());
        dfc(&v)
    };
    // The F-4E theta/u case: the w'-plane law cancels the zero the hold
    // puts near w' = 2/h, which leaves the sampled loop a pole at
    // s = +87. Refused, with the exact design offered, and no law written.
    let (ok, out, err) = with(&[]);
    assert!(!ok && out.is_empty(), "{out}");
    assert_eq!(
        err,
        "error: the w'-plane decoupling of theta, u at h = 0.0125 s cancels transmission zeros of the w' model outside the stable region: w' = 160.819579, which leaves the sampled loop unstable (poles at s = 87.414057); the exact z-plane decoupling is stable here (sampled-loop poles, s equivalents: -1.000000, -1.897548, z = -0.990032 (no s equivalent: at the Nyquist frequency), -2.000000): give --exact for it; or give --insist to write this law anyway\n"
    );
    assert!(!law.exists());
    let h = 0.0125;
    let plant = PlantConfig::default().validate("<test>").unwrap().system;
    let d = sampled_data::c2d::zoh(&plant, h).unwrap();
    let wp = sampled_data::wplane::to_w_prime(&d).unwrap();
    // The zero is a zero: the Rosenbrock matrix of (A_w', B_w', C) loses
    // rank there (checked without the core's decoupling).
    let c = sampled_data::DMatrix::from_fn(2, 4, |i, j| wp.c[([3, 0][i], j)]);
    let rosenbrock = |w: f64| {
        let mut r = sampled_data::DMatrix::zeros(6, 6);
        r.view_mut((0, 0), (4, 4))
            .copy_from(&(sampled_data::DMatrix::identity(4, 4) * w - &wp.a));
        r.view_mut((0, 4), (4, 2)).copy_from(&(-&wp.b));
        r.view_mut((4, 0), (2, 4)).copy_from(&c);
        r.determinant()
    };
    let (at, near) = (rosenbrock(160.819579), rosenbrock(150.0));
    assert!(at.abs() < 1e-5 * near.abs(), "{at} vs {near}");
    // With --insist the w' law is written, diagonal in the w' model and
    // with the warning.
    let (ok, out, err) = with(&["--insist"]);
    assert!(ok, "{err}");
    assert!(out.contains("Relative degrees: theta 1, u 1."), "{out}");
    assert!(
        out.contains("| 160.819579 | -391.444154 | - (negative real z) | NO |"),
        "{out}"
    );
    assert!(out.contains("WARNING: unstable: 87.414057"), "{out}");
    let (f, g) = law_gains(&law);
    let w_points = [
        Complex::new(0.0, 0.0),
        Complex::new(0.0, 0.3),
        Complex::new(0.0, 3.0),
        Complex::new(-0.5, 10.0),
    ];
    assert!(coupling(&(&wp.a - &wp.b * &f), &(&wp.b * &g), &c, &w_points) < 1e-9);
    // --exact: the law decouples the sampled loop itself, with the chosen
    // poles at z = exp(s h), unit steady-state gains, and a stable loop.
    let (ok, out, err) = with(&["--exact"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("| -0.990032 | - (negative real z) | yes |"),
        "{out}"
    );
    assert!(out.contains("intersample ripple"), "{out}");
    let (f, g) = law_gains(&law);
    let cz = sampled_data::DMatrix::from_fn(2, 4, |i, j| d.c()[([3, 0][i], j)]);
    let (phi_cl, psi_cl) = (d.phi() - d.psi() * &f, d.psi() * &g);
    let z_points: Vec<Complex<f64>> = [0.0, 0.5, 2.0, 20.0]
        .iter()
        .map(|w: &f64| Complex::new(0.0, w * h).exp())
        .collect();
    assert!(coupling(&phi_cl, &psi_cl, &cz, &z_points) < 1e-9);
    let poles = sampled_data::c2d::eigenvalues(&phi_cl, "x").unwrap();
    assert!(poles.iter().all(|z| z.norm() < 1.0), "{poles:?}");
    for s in [-2.0f64, -1.0] {
        let z = (s * h).exp();
        assert!(
            poles.iter().any(|p| (p - z).norm() < 1e-9),
            "{z} in {poles:?}"
        );
    }
    let dc = &cz
        * (sampled_data::DMatrix::identity(4, 4) - &phi_cl)
            .try_inverse()
            .unwrap()
        * &psi_cl;
    assert!(
        (dc.clone() - sampled_data::DMatrix::identity(2, 2)).amax() < 1e-9,
        "{dc}"
    );
}

#[test]
fn bad_place_and_decouple_arguments_are_refused() {
    let bad = |args: &[&str]| {
        let (ok, stdout, err) = dfc(args);
        assert!(!ok && stdout.is_empty(), "{args:?}: {stdout}");
        err
    };
    assert_eq!(
        bad(&[
            "design",
            "place",
            "--period",
            "0.0125",
            "--poles",
            "-4+3j,-4-3j,-0.8"
        ]),
        "error: poles: 3 poles for 4 states\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "place",
            "--period",
            "0.0125",
            "--poles",
            "-4+3j,-4,-0.8,fast"
        ]),
        "error: --poles -4+3j,-4,-0.8,fast: 'fast' is not a number like -3, -3+2j or -3-2j\n"
    );
    assert_eq!(
        bad(&["design", "place", "--period=0", "--poles", "-1,-2,-3,-4"]),
        "error: --period must be a positive number of seconds, got 0\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "decouple",
            "--period",
            "0.0125",
            "--outputs",
            "theta"
        ]),
        "error: --outputs: give 2 outputs (one per input), got 1\n"
    );
    assert_eq!(
        bad(&[
            "design",
            "decouple",
            "--period",
            "0.0125",
            "--outputs",
            "theta,speed"
        ]),
        "error: unknown output 'speed' (nearest: 'theta', 'q', 'u')\n"
    );
    assert_eq!(
        bad(&["design", "decouple", "--period", "0.0125", "--outputs", "theta,u", "--poles", "theta=-2,-3", "--poles", "u=-1"]),
        "error: poles: output 'theta' has relative degree 1: give it 1 pole(s), got 2 (in the w' model at h = 0.0125 s)\n"
    );
    assert_eq!(
        bad(&["design", "decouple", "--period", "0.0125", "--outputs", "theta,u", "--poles", "theta=-2+1j", "--poles", "u=-1"]),
        "error: --poles theta=-2+1j: -2.000000 + 1.000000j is complex; each channel takes real poles\n"
    );
}
