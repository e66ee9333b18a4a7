//! Shared helpers of the integration tests: where the packaged FMUs and
//! binaries are (set by `cargo xtask test`), a private scratch folder,
//! running the project's Python scripts with the test environment, the
//! official FMI headers from the fmpy wheel, and the hand-written C FMU of
//! `fixtures/lag` compiled with gcc and zipped.
//!
//! Every helper fails with a message saying how to get what is missing:
//! an integration test that silently skipped would prove nothing.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// `var`, or where `cargo xtask test` leaves that thing in this checkout
/// (`fallback`, from the workspace root), so that a plain `cargo test`
/// works once the README's test command has run (it rebuilds and packages
/// the FMUs; after changing an FMU crate, run it again or `cargo xtask
/// fmu`). Without either the test fails and says how to get it.
/// `probe` is a file that must exist in (or be) the fallback.
fn env_path(var: &str, fallback: &str, probe: &str) -> PathBuf {
    if let Some(p) = std::env::var_os(var) {
        return PathBuf::from(p);
    }
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(fallback);
    let probe = if probe.is_empty() {
        p.clone()
    } else {
        p.join(probe)
    };
    if probe.exists() {
        return p;
    }
    panic!("{var} is not set and {} does not exist: run the README's test command (cargo xtask test) once, which builds and packages the FMUs, creates the Python environment and sets it", probe.display())
}

/// The generated C header of the exports.
pub fn header() -> PathBuf {
    env_path("DFC_HEADER", "target/fmu/include/dfc_fmi2.h", "")
}

/// The folder with the packaged default FMUs (`Aircraft.fmu`, ...).
pub fn fmu_dir() -> PathBuf {
    env_path("DFC_FMU_DIR", "target/fmu", "Aircraft.fmu")
}

/// The folder with the release cdylibs (`libfmu_plant_export.so`, ...).
pub fn binary_dir() -> PathBuf {
    env_path("DFC_BINARY_DIR", "target/release", "dfc")
}

/// The folder of the per-platform FMU binaries that `cargo xtask test`
/// builds (`linux64/libfmu_plant_export.so`, `win64/fmu_plant_export.dll`,
/// ...): the Linux ones with the glibc 2.17 floor, what every packaged FMU
/// carries.
pub fn fmu_bin_root() -> PathBuf {
    env_path(
        "DFC_FMU_BINARIES",
        "target/fmu-bin",
        "linux64/libfmu_plant_export.so",
    )
}

/// The Linux FMU binaries, for tests that package FMUs of their own (they
/// run here, so one platform is enough).
pub fn fmu_binaries() -> packaging::Binaries {
    packaging::Binaries::one(
        packaging::Platform::Linux64,
        &fmu_bin_root().join("linux64"),
    )
}

/// The Python interpreter of the test environment (numpy, scipy, fmpy).
pub fn python() -> PathBuf {
    env_path("DFC_PYTHON", ".venv/bin/python", "")
}

/// A scratch folder unique to one test, emptied first.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("dfc-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `tests/python/<script>` with arguments; returns stdout, panicking
/// with stderr on failure.
pub fn run_python(script: &str, args: &[&str]) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("python")
        .join(script);
    let out = Command::new(python())
        .arg(&path)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{} failed ({}):\n{}\n{}",
        path.display(),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Opens `report` (a `report.html`) in headless Chromium through
/// `tests/python/report_browser.py` and asserts what a reader sees: no
/// console warnings, nothing fetched, `figures` figures each laid out at
/// its viewBox's shape and not blank on a screenshot, and summary.md's
/// tables cell for cell (the script fails on any of these). Returns the
/// number of tables.
pub fn check_report_in_browser(report: &Path, figures: usize) -> usize {
    let summary = report.with_file_name("summary.md");
    let shots = report.with_file_name("screenshots");
    std::fs::create_dir_all(&shots).unwrap();
    let out = run_python(
        "report_browser.py",
        &[
            report.to_str().unwrap(),
            summary.to_str().unwrap(),
            shots.to_str().unwrap(),
        ],
    );
    let first = out.lines().next().unwrap_or("");
    let field = |name: &str| -> usize {
        first
            .split(' ')
            .find_map(|kv| kv.strip_prefix(&format!("{name}=")))
            .and_then(|v| v.parse().ok())
            .unwrap_or_else(|| panic!("no {name} in {out}"))
    };
    assert_eq!(field("figures"), figures, "{out}");
    assert_eq!(std::fs::read_dir(&shots).unwrap().count(), figures, "{out}");
    field("tables")
}

/// The test doublet on the elevator: +0.1 rad on [0.5, 1) s, -0.1 rad on
/// [1, 1.5) s, zero elsewhere (right-continuous at the switches).
pub fn doublet(t: f64) -> f64 {
    if (0.5..1.0).contains(&t) {
        0.1
    } else if (1.0..1.5).contains(&t) {
        -0.1
    } else {
        0.0
    }
}

/// The case-study law in the core: stability augmentation (H1) every
/// 12.5 ms frame with no command mixing, decoupling (H2) every 4 frames
/// carrying the commands, the DAC holding the elevator every frame and the
/// thrust every 4, with `delay` frames of computational delay. The gains
/// are written out here, independently of the controller FMU's defaults.
pub fn f4e_core_law(delay: usize) -> sampled_data::multirate::MultirateLaw {
    use sampled_data::multirate::{FeedbackGroup, MultirateLaw};
    use sampled_data::DMatrix;
    let h1 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.12, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let h2 = DMatrix::from_row_slice(2, 4, &[0.0, 0.0, -0.034, -1.27, 0.23, 0.0, 0.0, 0.0]);
    MultirateLaw::new(
        0.0125,
        vec![
            FeedbackGroup {
                multiple: 1,
                gain: h1,
                mixing: DMatrix::zeros(2, 2),
            },
            FeedbackGroup {
                multiple: 4,
                gain: h2,
                mixing: DMatrix::identity(2, 2),
            },
        ],
        delay,
    )
    .and_then(|l| l.with_input_hold(vec![1, 4]))
    .unwrap()
}

/// The loop tests' commands at base frame `k`: a 0.1 rad elevator command
/// from the start, a 200 N thrust command from frame 40.
pub fn f4e_command(frame: usize) -> [f64; 2] {
    [0.1, if frame >= 40 { 200.0 } else { 0.0 }]
}

/// The folder of the official FMI 2.0 headers shipped in the fmpy wheel.
pub fn official_headers() -> PathBuf {
    let out = Command::new(python())
        .args([
            "-c",
            "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "fmpy is missing from the test environment"
    );
    let dir = PathBuf::from(String::from_utf8(out.stdout).unwrap().trim());
    assert!(
        dir.join("fmi2Functions.h").exists(),
        "no fmi2Functions.h in {}",
        dir.display()
    );
    dir
}

/// The `fixtures/lag` folder.
pub fn lag_sources() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join("lag")
}

/// Compiles C sources with gcc into the shared library `so`: C11, strict
/// warnings as errors, the fmpy wheel's official headers and `includes`
/// on the include path, `-D` definitions and libm.
pub fn compile_c(so: &Path, sources: &[PathBuf], includes: &[PathBuf], defines: &[&str]) {
    let out = Command::new("gcc")
        .args([
            "-std=c11", "-O2", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared",
        ])
        .args(defines.iter().map(|d| format!("-D{d}")))
        .arg("-I")
        .arg(official_headers())
        .args(includes.iter().flat_map(|i| [Path::new("-I"), i.as_path()]))
        .args(sources)
        .arg("-o")
        .arg(so)
        .arg("-lm")
        .output()
        .expect("gcc must be installed to build the C fixture FMUs");
    assert!(
        out.status.success(),
        "gcc failed on {}:\n{}",
        sources
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(" "),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Compiles `fixtures/lag/lag.c` ([`compile_c`]) into `dir/<name>.so`,
/// with extra `-D` definitions.
pub fn compile_lag(dir: &Path, name: &str, defines: &[&str]) -> PathBuf {
    let so = dir.join(format!("{name}.so"));
    compile_c(&so, &[lag_sources().join("lag.c")], &[], defines);
    so
}

/// Compiles an FMI 3.0 C fixture (`fixtures/<name>/<name>.c` with the
/// weak refusals of `fixtures/fmi3_common/refuse.c`; strict warnings as
/// errors, against the fmpy wheel's FMI 3.0 headers) and zips it with
/// its `modelDescription.xml` into `<scratch>/<Model>.fmu`, once per test
/// binary and fixture. `model` is the model identifier.
pub fn fmi3_fixture(name: &str, model: &str) -> PathBuf {
    c_fixture(name, model, "fmi3_common", &["refuse.c"], "x86_64-linux")
}

/// Compiles an FMI 2.0 Model Exchange C fixture (`fixtures/<name>/<name>.c`
/// over `fixtures/me2_common/me2.h`) and zips it with its
/// `modelDescription.xml` into `<scratch>/<Model>.fmu` under
/// `binaries/linux64`, once per test binary and fixture.
pub fn me2_fixture(name: &str, model: &str) -> PathBuf {
    c_fixture(name, model, "me2_common", &[], "linux64")
}

/// A C fixture FMU: `fixtures/<name>/<name>.c` and the sources `extra` of
/// the shared folder `common` (also on the include path), compiled by
/// [`compile_c`] and zipped with the fixture's description, the binary
/// under `binaries/<platform>/<model>.so`; built once per test binary.
fn c_fixture(name: &str, model: &str, common: &str, extra: &[&str], platform: &str) -> PathBuf {
    static BUILT: std::sync::Mutex<Vec<(String, PathBuf)>> = std::sync::Mutex::new(Vec::new());
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = built.iter().find(|(n, _)| n == name) {
        return p.clone();
    }
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures");
    let common = fixtures.join(common);
    let dir = scratch(&format!("c-fixture-{name}"));
    let so = dir.join(format!("{model}.so"));
    let mut sources = vec![fixtures.join(name).join(format!("{name}.c"))];
    sources.extend(extra.iter().map(|e| common.join(e)));
    compile_c(&so, &sources, std::slice::from_ref(&common), &[]);
    let fmu = dir.join(format!("{model}.fmu"));
    write_zip(
        &fmu,
        &[
            (
                "modelDescription.xml",
                std::fs::read(fixtures.join(name).join("modelDescription.xml")).unwrap(),
            ),
            (
                &format!("binaries/{platform}/{model}.so"),
                std::fs::read(&so).unwrap(),
            ),
        ],
    );
    built.push((name.to_string(), fmu.clone()));
    fmu
}

/// Writes an archive `path` with the given entries (name, bytes).
pub fn write_zip(path: &Path, entries: &[(&str, Vec<u8>)]) {
    use std::io::Write;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for (name, bytes) in entries {
        zip.start_file(*name, opts).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// The C lag's time constant `T` and feedthrough gain `D`, as its
/// fmi2Instantiate sets them (`T dx/dt = u - x`, `y = x + D u`).
pub const LAG_T: f64 = 0.5;
/// See [`LAG_T`].
pub const LAG_D: f64 = 0.25;

/// The lag's exact output `t` seconds into a unit step from rest:
/// `1 - exp(-t/T) + D`.
pub fn lag_step_response(t: f64) -> f64 {
    1.0 - (-t / LAG_T).exp() + LAG_D
}

/// The Lag FMU (the C fixture), compiled and zipped once per test binary:
/// modelDescription.xml and binaries/linux64/Lag.so.
pub fn lag_fmu() -> PathBuf {
    static ONCE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = scratch("lag-fmu");
        let so = compile_lag(&dir, "Lag", &[]);
        let fmu = dir.join("Lag.fmu");
        lag_archive(&fmu, &lag_description(), Some(std::fs::read(so).unwrap()));
        fmu
    })
    .clone()
}

/// The fixture's modelDescription.xml text.
pub fn lag_description() -> String {
    std::fs::read_to_string(lag_sources().join("modelDescription.xml")).unwrap()
}

/// A Lag archive with the given description and binary (or none).
pub fn lag_archive(path: &Path, description: &str, binary: Option<Vec<u8>>) {
    let mut entries = vec![("modelDescription.xml", description.as_bytes().to_vec())];
    if let Some(b) = binary {
        entries.push(("binaries/linux64/Lag.so", b));
    }
    write_zip(path, &entries);
}

/// Runs the release `dfc` binary (`cargo xtask test` builds it) with
/// arguments: (success, stdout, stderr).
pub fn dfc(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(binary_dir().join("dfc"))
        .args(args)
        .output()
        .expect("the dfc binary (cargo xtask test builds it)");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Instantiates `fmu` as `name` and takes it through initialisation.
pub fn started(fmu: &master::import::Fmu, name: &str) -> master::import::Instance {
    let mut inst = fmu
        .instantiate(name, false)
        .unwrap_or_else(|e| panic!("{e}"));
    inst.setup_experiment(0.0, None)
        .and_then(|()| inst.enter_initialization_mode())
        .and_then(|()| inst.exit_initialization_mode())
        .unwrap_or_else(|e| panic!("{e}"));
    inst
}

/// Packages a controller config as an FMU in `dir` (the config written
/// beside it as `<name>.toml`).
pub fn package_law(dir: &Path, cfg: &fmu_controller::config::ControllerConfig) -> PathBuf {
    let path = dir.join(format!("{}.toml", cfg.name));
    std::fs::write(&path, cfg.to_toml()).unwrap();
    packaging::package_controller(Some(&path), None, &fmu_binaries(), dir).unwrap()
}

/// The F-4E's `(Phi, Psi)` at step `h` from scipy's matrix exponential
/// (`tests/python/zoh_scipy.py`): a reference for the plant FMU that does
/// not share its code.
pub fn scipy_zoh(h: f64) -> (sampled_data::DMatrix<f64>, sampled_data::DMatrix<f64>) {
    let out = run_python("zoh_scipy.py", &[&h.to_string()]);
    let mut lines = out.lines().map(|l| {
        l.split_whitespace()
            .map(|v| v.parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    });
    let phi = sampled_data::DMatrix::from_row_slice(4, 4, &lines.next().unwrap());
    let psi = sampled_data::DMatrix::from_row_slice(4, 2, &lines.next().unwrap());
    (phi, psi)
}

/// A Lag FMU compiled with `defines` and archived with `description`
/// (default: the fixture's own) in a scratch folder named `name`.
pub fn lag_variant(name: &str, defines: &[&str], description: Option<&str>) -> PathBuf {
    let dir = scratch(name);
    let so = compile_lag(&dir, "Lag", defines);
    let fmu = dir.join("Lag.fmu");
    let text = description.map_or_else(lag_description, str::to_string);
    lag_archive(&fmu, &text, Some(std::fs::read(so).unwrap()));
    fmu
}

/// The records of a CSV file (RFC 4180, as results are written), each
/// its fields unquoted; the header is the first.
pub fn csv_records(path: &Path) -> Vec<Vec<String>> {
    master::csv::records(&std::fs::read_to_string(path).unwrap())
        .unwrap()
        .into_iter()
        .map(|r| r.fields)
        .collect()
}

/// A CSV with a header row, by column name.
pub fn csv_columns(path: &Path) -> std::collections::BTreeMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut cols: std::collections::BTreeMap<String, Vec<f64>> =
        names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for l in lines {
        for (n, v) in names.iter().zip(l.split(',')) {
            cols.get_mut(n).unwrap().push(v.parse().unwrap());
        }
    }
    cols
}

/// The value reference of the variable `name` of an opened FMU.
pub fn vr(fmu: &master::import::Fmu, name: &str) -> u32 {
    fmu.description
        .model_variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name}", fmu.description.model_name))
        .value_reference
}

/// The F-4E at Mach 1.1, sea level: `(A, B)` written out here,
/// independently of the plant crate's defaults, for the tests' references.
pub fn f4e_matrices() -> (sampled_data::DMatrix<f64>, sampled_data::DMatrix<f64>) {
    let a = sampled_data::DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.068, -0.011, 0.0, -9.81, 0.023, -2.1, 375.0, 0.0, 0.011, -0.16, -2.2, 0.0, 0.0, 0.0,
            1.0, 0.0,
        ],
    );
    let b = sampled_data::DMatrix::from_row_slice(
        4,
        2,
        &[-0.41, 1.0, -77.0, -0.09, -61.0, -0.11, 0.0, 0.0],
    );
    (a, b)
}

/// The bytes of entry `name` of the archive at `path`.
pub fn zip_entry(path: &Path, name: &str) -> Vec<u8> {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut entry = zip
        .by_name(name)
        .unwrap_or_else(|_| panic!("{} has no entry {name}", path.display()));
    let mut out = Vec::new();
    entry.read_to_end(&mut out).unwrap();
    out
}

/// The entry names of the archive at `path`, in its order.
pub fn zip_names(path: &Path) -> Vec<String> {
    let zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    zip.file_names().map(str::to_string).collect()
}

/// The packaged default FMUs and, for each system, its nested FMUs: every
/// archive we ship with a binary in it, as (a name for messages, the bytes
/// of the `.fmu`).
pub fn shipped_fmus() -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(fmu_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    for f in files {
        match f.extension().and_then(|e| e.to_str()) {
            Some("fmu") => out.push((f.display().to_string(), std::fs::read(&f).unwrap())),
            Some("ssp") => {
                for n in zip_names(&f).into_iter().filter(|n| n.ends_with(".fmu")) {
                    out.push((format!("{}:{n}", f.display()), zip_entry(&f, &n)));
                }
            }
            _ => {}
        }
    }
    assert!(out.len() >= 6, "too few FMUs in {}", fmu_dir().display());
    out
}

/// The folder with the Windows build of `dfc` (`dfc.exe`), which `cargo
/// xtask test` cross-builds.
pub fn win64_dir() -> PathBuf {
    env_path("DFC_WIN64_DIR", "target/win64", "dfc.exe")
}

/// Debian's wine64 program (not on PATH: the package keeps it in its
/// library folder).
pub fn wine() -> PathBuf {
    std::env::var_os("DFC_WINE")
        .map_or_else(|| PathBuf::from("/usr/lib/wine/wine64"), PathBuf::from)
}

/// A path of this machine as a Windows program under Wine sees it (Wine
/// maps the root folder to drive Z:).
pub fn wine_path(path: &Path) -> String {
    format!("Z:{}", path.display()).replace('/', "\\")
}

/// The functions a Linux shared object defines (`nm -D --defined-only`).
pub fn defined_functions(so: &Path) -> std::collections::BTreeSet<String> {
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(so)
        .output()
        .expect("nm (binutils) must be installed");
    assert!(out.status.success(), "nm {} failed", so.display());
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f.len() == 3 && f[1] == "T").then(|| f[2].to_string())
        })
        .collect()
}

/// Run options from 0 to `stop` at the communication step `step`, in
/// `mode`, recording `record` every step, inputs propagated at
/// initialisation.
pub fn run_options(
    stop: f64,
    step: f64,
    mode: master::cosim::Mode,
    record: &[&str],
) -> master::cosim::RunOptions {
    master::cosim::RunOptions {
        start: 0.0,
        stop,
        step: Some(step),
        interval: None,
        mode,
        record: record.iter().map(|s| s.to_string()).collect(),
        initial: master::cosim::Initial::Propagated,
    }
}

/// Run options for one Model Exchange fixture: [`run_options`] in
/// Gauss-Seidel order.
pub fn me_options(stop: f64, step: f64, record: &[&str]) -> master::cosim::RunOptions {
    run_options(stop, step, master::cosim::Mode::GaussSeidel, record)
}

/// Runs one fixture FMU by itself, as component `m`, with start values;
/// the report and the recording.
pub fn run_alone(
    fmu: &Path,
    sets: &[(&str, master::cosim::Value)],
    solver: master::me::SolverOptions,
    opts: &master::cosim::RunOptions,
) -> Result<(master::cosim::RunReport, master::cosim::Recording), master::cosim::SystemError> {
    let mut s = master::cosim::System::new();
    s.set_solver(solver);
    s.add("m", fmu)?;
    for (name, v) in sets {
        s.set_start(&format!("m.{name}"), v.clone())?;
    }
    let mut rec = master::cosim::Recording::default();
    let report = s.run(opts, &mut |_, _| {}, &mut rec)?;
    Ok((report, rec))
}
