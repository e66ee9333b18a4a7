//! The C ABI proven by the C compiler and the dynamic symbol table: the
//! cbindgen header of our exports compiles together with the official
//! fmi2Functions.h (from the fmpy wheel, fetched by the test command) under
//! -Werror, every export is assigned to its official `fmi2...TYPE` pointer,
//! the object links against the FMU binary, and each binary exports exactly
//! the 34 FMI 2.0 common and Co-Simulation functions, and the plant the ten
//! Model Exchange functions beside them (44).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
use std::process::Command;

use fmi2::functions::{ME_SYMBOLS, SYMBOLS};
use integration_tests::{defined_functions, fmu_bin_root, header, official_headers, scratch};

#[test]
fn generated_header_agrees_with_the_official_one_under_werror() {
    let dir = scratch("header");
    let mut c = String::from("#include \"fmi2Functions.h\"\n#include \"dfc_fmi2.h\"\n\n");
    for name in SYMBOLS.iter().chain(&ME_SYMBOLS) {
        // fmi2EnterInitializationMode & co. share a TYPE name per function.
        c.push_str(&format!("{name}TYPE *const p_{name} = {name};\n"));
    }
    c.push_str("\nint main(void) { return p_fmi2DoStep == 0; }\n");
    let src = dir.join("check.c");
    std::fs::write(&src, c).unwrap();
    let include = header().parent().unwrap().to_path_buf();
    let out = Command::new("gcc")
        .args(["-std=c11", "-Wall", "-Wextra", "-Werror", "-pedantic"])
        .arg("-I")
        .arg(official_headers())
        .arg("-I")
        .arg(&include)
        .arg(&src)
        .arg("-o")
        .arg(dir.join("check"))
        .arg(
            fmu_bin_root()
                .join("linux64")
                .join("libfmu_plant_export.so"),
        )
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gcc rejected the header:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn exported(binary: &str) -> BTreeSet<String> {
    defined_functions(&fmu_bin_root().join("linux64").join(binary))
}

#[test]
fn each_binary_exports_exactly_its_fmi2_functions_and_all_of_fmi3() {
    // FMI 3.0: all 75 functions in every binary (importers load them all).
    use fmi3::functions as f3;
    let v3: BTreeSet<String> = f3::COMMON_SYMBOLS
        .iter()
        .chain(&f3::ME_SYMBOLS)
        .chain(&f3::CS_SYMBOLS)
        .chain(&f3::SE_SYMBOLS)
        .map(|s| s.to_string())
        .collect();
    assert_eq!(v3.len(), 75);
    // FMI 2.0: the 34 common and Co-Simulation ones, and the ten of Model
    // Exchange for the plant only.
    let cs: BTreeSet<String> = SYMBOLS.iter().map(|s| s.to_string()).collect();
    assert_eq!(cs.len(), 34);
    let me: BTreeSet<String> = cs
        .iter()
        .cloned()
        .chain(ME_SYMBOLS.iter().map(|s| s.to_string()))
        .collect();
    assert_eq!(me.len(), 44);
    let with_v3 = |s: &BTreeSet<String>| -> BTreeSet<String> { s.union(&v3).cloned().collect() };
    assert_eq!(exported("libfmu_plant_export.so"), with_v3(&me));
    assert_eq!(exported("libfmu_zoh_quantiser_export.so"), with_v3(&cs));
    assert_eq!(exported("libfmu_controller_export.so"), with_v3(&cs));
    assert_eq!(exported("libfmu_stimulus_export.so"), with_v3(&cs));
}
