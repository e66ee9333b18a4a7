//! Bad plant configurations are rejected by `cargo xtask fmu --plant` (the
//! packaging library behind it) with the file, the key and the reason, and
//! no `.fmu` is left behind.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use integration_tests::{fmu_binaries, scratch};

const GOOD: &str = r#"
name = "P"
states = [{ name = "a" }, { name = "b" }]
inputs = [{ name = "u" }]
outputs = [{ name = "y" }]
A = [[0.0, 1.0], [-1.0, -0.5]]
B = [[0.0], [1.0]]
C = [[1.0, 0.0]]
D = [[0.0]]
"#;

/// Packages `text` and returns the error message; asserts nothing was
/// written.
fn reject(name: &str, text: &str) -> String {
    let dir = scratch(&format!("config-{name}"));
    let cfg = dir.join("plant.toml");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.join("out");
    let err = packaging::package_plant(Some(&cfg), None, &fmu_binaries(), &out)
        .unwrap_err()
        .to_string();
    let left: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.filter_map(|e| e.ok()).map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "{name}: files left behind: {left:?}");
    let prefix = format!("{}: ", cfg.display());
    assert!(
        err.starts_with(&prefix),
        "{name}: the message must start with the file: {err}"
    );
    err[prefix.len()..].to_string()
}

#[test]
fn the_good_config_packages() {
    let dir = scratch("config-good");
    let cfg = dir.join("plant.toml");
    std::fs::write(&cfg, GOOD).unwrap();
    let fmu = packaging::package_plant(Some(&cfg), Some("Renamed"), &fmu_binaries(), &dir).unwrap();
    assert!(fmu.ends_with("Renamed.fmu"));
    let opened = master::import::Fmu::open(&fmu).unwrap();
    assert_eq!(
        opened
            .description
            .co_simulation
            .as_ref()
            .unwrap()
            .model_identifier,
        "Renamed"
    );
    // The archive holds exactly the four parts, with documentation that
    // lists every variable and states the equations.
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
    let mut names: Vec<String> = zip.file_names().map(str::to_string).collect();
    names.sort();
    assert_eq!(
        names,
        [
            "binaries/linux64/Renamed.so",
            "documentation/index.html",
            "modelDescription.xml",
            "resources/config.toml"
        ]
    );
    let mut html = String::new();
    std::io::Read::read_to_string(
        &mut zip.by_name("documentation/index.html").unwrap(),
        &mut html,
    )
    .unwrap();
    assert!(
        html.contains("<h2>Equations</h2>") && html.contains("x(t+h) = Phi(h) x(t) + Psi(h) u(t)")
    );
    for v in &opened.description.model_variables {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{} missing from the documentation",
            v.name
        );
    }
    // The binary rebuilds the same description from the shipped config.
    let mut i = opened.instantiate("r", false).unwrap();
    i.setup_experiment(0.0, None).unwrap();
}

#[test]
fn wrong_dimensions_name_the_matrix_and_both_shapes() {
    assert_eq!(
        reject(
            "dims",
            &GOOD.replace("B = [[0.0], [1.0]]", "B = [[0.0, 1.0], [1.0, 2.0]]")
        ),
        "B: must be 2x1 (states x inputs), but is 2x2"
    );
    assert_eq!(
        reject(
            "ragged",
            &GOOD.replace("A = [[0.0, 1.0], [-1.0, -0.5]]", "A = [[0.0, 1.0], [-1.0]]")
        ),
        "A: must be 2x2 (states x states), but its rows have different lengths"
    );
    assert_eq!(
        reject("x0", &format!("{GOOD}x0 = [1.0]\n")),
        "x0: has 1 entries but there are 2 states"
    );
}

#[test]
fn non_finite_numbers_name_the_entry() {
    assert_eq!(
        reject("nan", &GOOD.replace("[-1.0, -0.5]", "[-1.0, nan]")),
        "A[2][2]: is not a finite number (NaN)"
    );
    assert_eq!(
        reject("inf", &GOOD.replace("D = [[0.0]]", "D = [[inf]]")),
        "D[1][1]: is not a finite number (inf)"
    );
}

#[test]
fn unknown_keys_and_duplicate_names_are_errors() {
    let e = reject("unknown", &format!("{GOOD}gain = 3\n"));
    assert!(
        e.starts_with("line 10: unknown field `gain`, expected one of `name`"),
        "{e}"
    );
    assert_eq!(
        reject(
            "dup",
            &GOOD.replace(
                "outputs = [{ name = \"y\" }]",
                "outputs = [{ name = \"u\" }]"
            )
        ),
        "outputs[0].name: duplicate name 'u' (also inputs[0].name)"
    );
    // TOML's own duplicate: the key is named (the parser's message alone
    // does not).
    assert_eq!(
        reject("dupkey", &format!("{GOOD}D = [[1.0]]\n")),
        "line 10: duplicate key 'D' (a key is given once per table)"
    );
    assert_eq!(
        reject(
            "badname",
            &GOOD.replace("name = \"P\"", "name = \"9lives\"")
        )
        .split(':')
        .next()
        .unwrap(),
        "name"
    );
    assert_eq!(
        reject("display", &GOOD.replace("inputs = [{ name = \"u\" }]", "inputs = [{ name = \"u\", unit = \"m\", display_unit = \"deg\" }]")),
        "inputs[0].display_unit: 'deg' is not a known unit of the dimension of 'm' (known: km, ft, nmi)"
    );
    assert_eq!(
        reject("unit", &GOOD.replace("inputs = [{ name = \"u\" }]", "inputs = [{ name = \"u\", unit = \"furlong\" }]")),
        format!("inputs[0].unit: 'furlong' is not a known unit (known: {}); give its base_unit (SI exponents kg, m, s, A, K, mol, cd, rad, and factor, offset) to define it", fmi2::units::known().join(", "))
    );
    // A unit the catalogue lacks, defined in the config, is packaged.
    let slug = GOOD.replace(
        "inputs = [{ name = \"u\" }]",
        "inputs = [{ name = \"u\", unit = \"slug\", base_unit = { kg = 1, factor = 14.593903 } }]",
    );
    let plant = fmu_plant::config::PlantConfig::from_toml("p.toml", &slug)
        .unwrap()
        .validate("p.toml")
        .unwrap();
    assert_eq!(plant.units[0].name, "slug");
    assert_eq!(plant.units[0].base_unit.as_ref().unwrap().factor, 14.593903);
}

#[test]
fn noise_covariance_must_be_symmetric_positive_semidefinite() {
    let noisy = |qc: &str| {
        format!("{GOOD}\n[noise]\nB_N = [[0.0, 0.0], [1.0, 0.5]]\nQc = {qc}\nseed = 1\n")
    };
    assert_eq!(
        reject("asym", &noisy("[[1.0, 0.5], [0.0, 1.0]]")),
        "noise.Qc: must be symmetric"
    );
    assert_eq!(
        reject("indef", &noisy("[[1.0, 2.0], [2.0, 1.0]]")),
        "noise.Qc: must be positive semidefinite, but has the eigenvalue -1e0"
    );
    assert_eq!(
        reject(
            "bn",
            &format!(
                "{GOOD}\n[noise]\nB_N = [[0.0], [1.0]]\nQc = [[1.0, 0.0], [0.0, 1.0]]\nseed = 1\n"
            )
        ),
        "noise.B_N: must be 2x2 (states x noise channels (as many as the rows of Qc)), but is 2x1"
    );
}
