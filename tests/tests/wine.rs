//! The Windows builds, run under Wine: each shipped FMU's win64 DLL stepped
//! alone by a C host (compiled with mingw-w64 against the official
//! headers) against its linux64 shared object stepped by the same host
//! (compiled with gcc); `dfc.exe`, the master cross-built for Windows,
//! running the closed case study against the Linux `dfc`; and a missing
//! or broken Windows binary reported with its platform and path.
//!
//! Wine 8.0 lacks `bcryptprimitives.dll!ProcessPrng`, which every Rust
//! binary for Windows imports (Windows 10 has it): the tests put the shim
//! of `fixtures/wine-shim` beside the programs they run and tell Wine to
//! prefer it. The shim is test-only; no FMU carries it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use fmi2::description::{Causality, VariableKind};
use integration_tests::{
    fmu_binaries, fmu_dir, official_headers, scratch, win64_dir, wine, wine_path,
};
use packaging::Platform;

/// The Windows programs' folder: the C host, `dfc.exe` and the shim; and
/// the Wine prefix, made once (its first start takes seconds).
struct WinBin {
    dir: PathBuf,
    prefix: PathBuf,
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures")
}

fn compile(compiler: &str, args: &[&str], src: &Path, out: &Path, libs: &[&str]) {
    let o = Command::new(compiler)
        .args(["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror"])
        .args(args)
        .arg("-I")
        .arg(official_headers())
        .arg(src)
        .arg("-o")
        .arg(out)
        .args(libs)
        .output()
        .unwrap_or_else(|e| panic!("{compiler} must be installed: {e}"));
    assert!(
        o.status.success(),
        "{compiler} failed on {}:\n{}",
        src.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn winbin() -> &'static WinBin {
    static ONCE: OnceLock<WinBin> = OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = scratch("winbin");
        compile(
            "x86_64-w64-mingw32-gcc",
            &[],
            &fixtures().join("host").join("fmu_host.c"),
            &dir.join("fmu_host.exe"),
            &[],
        );
        compile(
            "x86_64-w64-mingw32-gcc",
            &["-shared"],
            &fixtures().join("wine-shim").join("bcryptprimitives.c"),
            &dir.join("bcryptprimitives.dll"),
            &["-ladvapi32"],
        );
        compile(
            "gcc",
            &[],
            &fixtures().join("host").join("fmu_host.c"),
            &dir.join("fmu_host"),
            &["-ldl"],
        );
        std::fs::copy(win64_dir().join("dfc.exe"), dir.join("dfc.exe")).unwrap();
        // One prefix for every run of this checkout's tests.
        let prefix = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join("target")
            .join("wine-prefix");
        let boot = wine_command(&prefix, Path::new("wineboot"))
            .arg("-i")
            .output()
            .unwrap_or_else(|e| {
                panic!(
                    "{} must be installed (Debian package wine64): {e}",
                    wine().display()
                )
            });
        assert!(
            boot.status.success(),
            "wineboot failed: {}",
            String::from_utf8_lossy(&boot.stderr)
        );
        WinBin { dir, prefix }
    })
}

fn wine_command(prefix: &Path, program: &Path) -> Command {
    let mut c = Command::new(wine());
    c.arg(program)
        .env("WINEPREFIX", prefix)
        .env("WINEDEBUG", "-all")
        // No Mono or Gecko installer dialogs; the shim before Wine's own.
        .env("WINEDLLOVERRIDES", "mscoree,mshtml=;bcryptprimitives=n,b");
    c
}

/// Runs a program of the Windows folder under Wine.
fn run_windows(program: &str, args: &[String]) -> Output {
    let w = winbin();
    wine_command(&w.prefix, &w.dir.join(program))
        .args(args)
        .output()
        .unwrap()
}

/// The host's rows: step index, then each output's bits.
fn host_rows(out: &Output, what: &str) -> Vec<Vec<f64>> {
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            l.split_whitespace()
                .skip(1)
                .map(|h| f64::from_bits(u64::from_str_radix(h, 16).unwrap()))
                .collect()
        })
        .collect()
}

/// Relative agreement to 1e-12 (an absolute floor of 1e-300 for zeros),
/// then bit for bit.
///
/// Why bits: every number these FMUs and the master compute comes from
/// IEEE-754 additions, multiplications, divisions and square roots, which
/// both platforms round alike, and Rust's own float formatting; no C
/// runtime function (`exp`, `sin`, `log`, whose last bits differ between
/// glibc and msvcrt) is on their path. A sine stimulus or a noisy plant
/// would call one, and would agree to 1e-12 only: the first check says by
/// how much, the second that nothing else crept in.
fn assert_close(a: &[Vec<f64>], b: &[Vec<f64>], what: &str) -> (usize, usize) {
    assert_eq!(a.len(), b.len(), "{what}: row counts differ");
    let (mut same, mut all) = (0, 0);
    for (i, (ra, rb)) in a.iter().zip(b).enumerate() {
        assert_eq!(ra.len(), rb.len(), "{what}: row {i}");
        for (x, y) in ra.iter().zip(rb) {
            all += 1;
            if x.to_bits() == y.to_bits() {
                same += 1;
                continue;
            }
            let scale = x.abs().max(y.abs()).max(1e-300);
            assert!(
                (x - y).abs() <= 1e-12 * scale,
                "{what}: row {i}: linux {x:e} against windows {y:e}"
            );
        }
    }
    (same, all)
}

fn real_refs(fmu: &master::import::Fmu, causality: Causality) -> String {
    let refs: Vec<String> = fmu
        .description
        .model_variables
        .iter()
        .filter(|v| v.causality == causality && matches!(v.kind, VariableKind::Real { .. }))
        .map(|v| v.value_reference.to_string())
        .collect();
    if refs.is_empty() {
        "-".into()
    } else {
        refs.join(",")
    }
}

/// Every shipped FMU, stepped alone for 2 s at 0.5 ms with the same inputs
/// on both platforms: the Windows DLL agrees with the Linux shared object
/// at every communication point.
#[test]
fn each_win64_fmu_steps_as_its_linux64_twin() {
    let w = winbin();
    let mut files: Vec<PathBuf> = std::fs::read_dir(fmu_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fmu"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 6, "{files:?}");
    for path in files {
        let fmu = master::import::Fmu::open(&path).unwrap();
        let id = fmu
            .description
            .co_simulation
            .as_ref()
            .unwrap()
            .model_identifier
            .clone();
        // Every platform's binary, as the archive holds them: the
        // importer extracts only this system's (a Linux unpack has no DLL).
        let root = scratch(&format!("wine-twin-{id}"));
        zip::ZipArchive::new(std::fs::File::open(&path).unwrap())
            .unwrap()
            .extract(&root)
            .unwrap();
        let resources = root.join("resources");
        let (ins, outs) = (
            real_refs(&fmu, Causality::Input),
            real_refs(&fmu, Causality::Output),
        );
        let common = |binary: String, uri: String| -> Vec<String> {
            vec![
                binary,
                uri,
                fmu.description.guid.clone(),
                "0.0005".into(),
                "4000".into(),
                ins.clone(),
                outs.clone(),
            ]
        };
        let linux = Command::new(w.dir.join("fmu_host"))
            .args(common(
                root.join(Platform::Linux64.entry(&id))
                    .display()
                    .to_string(),
                master::import::uri_of_path_text(&resources.display().to_string(), false),
            ))
            .output()
            .unwrap();
        let windows = run_windows(
            "fmu_host.exe",
            &common(
                wine_path(&root.join(Platform::Win64.entry(&id))),
                master::import::uri_of_path_text(&wine_path(&resources), true),
            ),
        );
        let what = path.display().to_string();
        let a = host_rows(&linux, &format!("{what} on linux64"));
        let b = host_rows(&windows, &format!("{what} on win64 under Wine"));
        assert_eq!(a.len(), 4001, "{what}");
        assert!(
            a.iter().flatten().any(|x| *x != a[0][0]) || a[0].is_empty(),
            "{what}: the outputs never move"
        );
        let (same, all) = assert_close(&a, &b, &what);
        assert_eq!(
            same, all,
            "{what}: {same} of {all} values bit for bit equal on win64 and linux64"
        );
    }
}

/// One CSV's rows as numbers (the header separately).
fn csv_numbers(text: &str) -> (String, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let rows = lines
        .map(|l| l.split(',').map(|f| f.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Runs `linux` with dfc and `windows` with dfc.exe under Wine, into the
/// two CSVs, both with the unpack cache `cache` when given; panics with
/// the failing program's stderr.
fn simulate_both(linux: &Path, windows: &Path, csv: (&Path, &Path), cache: Option<&Path>) {
    let mut lin = Command::new(integration_tests::binary_dir().join("dfc"));
    lin.args([
        "simulate",
        linux.to_str().unwrap(),
        "--output",
        csv.0.to_str().unwrap(),
    ]);
    let w = winbin();
    let mut win = wine_command(&w.prefix, &w.dir.join("dfc.exe"));
    win.args([
        "simulate".to_string(),
        wine_path(windows),
        "--output".into(),
        wine_path(csv.1),
    ]);
    if let Some(c) = cache {
        lin.env(master::import::cache::CACHE_VAR, c);
        win.env(master::import::cache::CACHE_VAR, wine_path(c));
    }
    let out = lin.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = win.output().unwrap();
    assert!(
        out.status.success(),
        "dfc.exe failed under Wine on {} ({}):\n{}",
        windows.display(),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

/// dfc.exe runs the closed 10 s doublet with the win64 binaries, every
/// row equal to the Linux run's to 1e-12 relative. The two share one
/// unpack cache folder, the Linux run first, as one user's two systems
/// might: an entry holds its system's binaries only, so each system has
/// entries of its own (a Linux entry served to Windows would have no DLL).
#[test]
fn dfc_exe_runs_the_case_study_under_wine_as_dfc_does_on_linux() {
    let dir = scratch("wine-case-study");
    let cache = dir.join("cache");
    let ssp = fmu_dir().join("CaseStudyDoublet.ssp");
    let (lin, win) = (dir.join("linux.csv"), dir.join("windows.csv"));
    simulate_both(&ssp, &ssp, (&lin, &win), Some(&cache));
    // Six archives (the SSP and its five FMUs), each unpacked once per
    // system: twelve entries, each with its lock file.
    let entries = std::fs::read_dir(&cache)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().is_dir())
        .count();
    assert_eq!(entries, 12, "entries in the shared cache");
    let (ha, a) = csv_numbers(&std::fs::read_to_string(&lin).unwrap());
    let (hb, b) = csv_numbers(&std::fs::read_to_string(&win).unwrap());
    assert_eq!(ha, hb);
    assert_eq!(a.len(), 20_001, "one row per 0.5 ms step and the start");
    let q = ha.split(',').position(|c| c == "plant.q").unwrap();
    assert!(a.iter().any(|r| r[q].abs() > 0.01), "q never moves");
    let (same, all) = assert_close(&a, &b, "CaseStudyDoublet.ssp");
    assert_eq!(
        same, all,
        "CaseStudyDoublet.ssp: {same} of {all} values bit for bit equal on win64 and linux64"
    );
}

/// An FMU without a Windows binary, and one whose Windows binary is not a
/// DLL: dfc.exe names the platform and the path it looked for, and the C
/// host the file and the system's error.
#[test]
fn a_missing_or_broken_win64_binary_is_named() {
    let dir = scratch("wine-bad-binary");
    let linux_only = packaging::package_plant(None, None, &fmu_binaries(), &dir).unwrap();
    let out = run_windows("dfc.exe", &["simulate".into(), wine_path(&linux_only)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no binary for this platform (win64): binaries/win64/Aircraft.dll is missing from the archive (it carries linux64)"),
        "{err}"
    );

    let broken_dir = dir.join("broken");
    std::fs::create_dir_all(&broken_dir).unwrap();
    let garbage = dir.join("garbage.dll");
    std::fs::write(&garbage, b"MZ but not a DLL at all").unwrap();
    let mut binaries = fmu_binaries().of(packaging::Export::Plant);
    binaries.push((Platform::Win64, garbage.clone()));
    let cfg = fmu_plant::config::PlantConfig::default();
    let description = packaging::Packable::describe(&cfg, "<defaults>").unwrap();
    let broken = broken_dir.join("Aircraft.fmu");
    packaging::write_fmu(
        &broken,
        &description,
        &binaries,
        &[("config.toml", cfg.to_toml().into_bytes())],
        "",
    )
    .unwrap();
    let out = run_windows("dfc.exe", &["simulate".into(), wine_path(&broken)]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{}: cannot load its win64 binary binaries/win64/Aircraft.dll: ",
            wine_path(&broken)
        )),
        "{err}"
    );
    let out = run_windows(
        "fmu_host.exe",
        &[
            wine_path(&garbage),
            "file:///Z:/nowhere".into(),
            "guid".into(),
            "0.01".into(),
            "1".into(),
            "-".into(),
            "-".into(),
        ],
    );
    assert_eq!(out.status.code(), Some(3));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "fmu_host: cannot load {} (system error 193)",
            wine_path(&garbage)
        )),
        "{err}"
    );
}

/// dfc.exe runs the FMI 3.0 doublet system with the FMUs' x86_64-windows
/// binaries (the same DLLs their FMI 2.0 twins carry in win64), every
/// value bit for bit the Linux dfc's on the FMI 2.0 system.
#[test]
fn dfc_exe_runs_the_fmi3_case_study_under_wine_as_dfc_runs_the_fmi2_one_on_linux() {
    let dir = scratch("wine-fmi3");
    let (lin, win) = (dir.join("linux.csv"), dir.join("windows.csv"));
    simulate_both(
        &fmu_dir().join("CaseStudyDoublet.ssp"),
        &fmu_dir().join("fmi3").join("CaseStudyDoublet.ssp"),
        (&lin, &win),
        None,
    );
    let (ha, a) = csv_numbers(&std::fs::read_to_string(&lin).unwrap());
    let (hb, b) = csv_numbers(&std::fs::read_to_string(&win).unwrap());
    assert_eq!(ha, hb);
    assert_eq!(a.len(), 20_001);
    let (same, all) = assert_close(&a, &b, "fmi3/CaseStudyDoublet.ssp");
    assert_eq!(same, all, "{same} of {all} values bit for bit equal");
}
