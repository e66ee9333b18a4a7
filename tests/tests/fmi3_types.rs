//! FMI 3.0's types and arrays in the importer, on a C fixture written here
//! against the fmpy wheel's FMI 3.0 headers (`fixtures/types3`): a
//! variable of every type (Float32, Int8 .. UInt64, Boolean, String,
//! Binary, Enumeration) and Float64, Int16 and Boolean arrays.
//!
//! - `dfc simulate` with a `--set` for every input and array records
//!   every output at every point equal to fmpy's FMU3Slave run of the
//!   same sets (each number bit for bit, each text as it is), and to the
//!   values the fixture's equations give (y = A u, 2^53 + 1 + steps);
//! - a value that does not fit its type is refused with the variable, the
//!   type and the FMI 3.0 function named, and sets nothing; an array value
//!   of the wrong shape is refused before the run;
//! - some elements of an array set alone keep the others as the FMU holds
//!   them, before initialisation (the starts) and after it (read back).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use integration_tests::{csv_records, dfc, fmi3_fixture, run_python, scratch};
use master::cosim::{System, Value};

fn types3() -> PathBuf {
    fmi3_fixture("types3", "Types3")
}

/// Each `--set` as dfc takes it and as the fmpy script takes it.
const SETS: [(&str, &str, &str); 16] = [
    ("f32_in", "0.1", "0.1"),
    ("i8_in", "-128", "-128"),
    ("u8_in", "255", "255"),
    ("i16_in", "-32768", "-32768"),
    ("u16_in", "65535", "65535"),
    ("i32_in", "-2147483648", "-2147483648"),
    ("u32_in", "4294967295", "4294967295"),
    ("i64_in", "-9223372036854775807", "-9223372036854775807"),
    ("u64_in", "18446744073709551615", "18446744073709551615"),
    ("bool_in", "true", "true"),
    ("str_in", "a, \"b\" [c]", "a, \"b\" [c]"),
    ("bin_in", "00FF10", "00ff10"),
    ("mode_in", "3", "3"),
    ("u", "[0.5, -2, 3.25]", "0.5 -2 3.25"),
    ("A", "[[1, 0.1, 0], [-1e-3, 2, 7]]", "1 0.1 0 -1e-3 2 7"),
    ("k", "[30000, 2767]", "30000 2767"),
];

/// Equal cells: numbers bit for bit, texts as they are.
fn same(a: &str, b: &str) -> bool {
    match (a.parse::<f64>(), b.parse::<f64>()) {
        (Ok(x), Ok(y)) if !a.chars().all(|c| c.is_ascii_digit() || c == '-') => {
            x.to_bits() == y.to_bits()
        }
        _ => a == b,
    }
}

#[test]
fn every_type_and_array_matches_fmpy_and_the_fixtures_equations() {
    let dir = scratch("fmi3-types-run");
    let ours = dir.join("ours.csv");
    let mut args: Vec<String> = vec![
        "simulate".into(),
        types3().display().to_string(),
        "--stop".into(),
        "1".into(),
        "--output".into(),
        ours.display().to_string(),
    ];
    for (name, value, _) in SETS {
        args.push("--set".into());
        args.push(format!("{name}={value}"));
    }
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let (ok, _, err) = dfc(&refs);
    assert!(ok, "{err}");
    let theirs = dir.join("fmpy.csv");
    let mut py: Vec<String> = vec![
        types3().display().to_string(),
        theirs.display().to_string(),
        "0.25".into(),
        "4".into(),
    ];
    py.extend(SETS.iter().map(|(n, _, v)| format!("{n}={v}")));
    let out = run_python(
        "fmi3_types.py",
        &py.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    assert_eq!(out, "", "fmpy's validation found problems");
    let (a, b) = (csv_records(&ours), csv_records(&theirs));
    assert_eq!(a[0], b[0], "the same columns");
    assert_eq!(a.len(), 6, "the start and four steps");
    assert_eq!(a.len(), b.len());
    for (r, (x, y)) in a.iter().zip(&b).enumerate().skip(1) {
        for (c, (p, q)) in x.iter().zip(y).enumerate() {
            assert!(same(p, q), "row {r} column {}: dfc {p}, fmpy {q}", a[0][c]);
        }
    }
    // The equations, independently of both.
    let col = |name: &str| {
        let c = a[0]
            .iter()
            .position(|h| h == &format!("Types3.{name}"))
            .unwrap();
        a[2][c].clone()
    };
    let (u, m) = ([0.5, -2.0, 3.25], [[1.0, 0.1, 0.0], [-1e-3, 2.0, 7.0]]);
    for (r, row) in m.iter().enumerate() {
        let y: f64 = row.iter().zip(&u).fold(0.0, |s, (a, x)| s + a * x);
        assert_eq!(col(&format!("y[{}]", r + 1)), format!("{y:?}"));
    }
    assert_eq!(col("f32_out"), format!("{:?}", f64::from(2.0f32 * 0.1f32)));
    assert_eq!(col("u64_out"), "18446744073709551615");
    assert_eq!(col("i64_out"), "-9223372036854775807");
    // 2^53 + 1 + one step: no f64 holds it.
    assert_eq!(col("steps"), "9007199254740994");
    assert_eq!(col("bin_out"), "10ff00");
    assert_eq!(col("str_out"), "a, \"b\" [c]");
    assert_eq!(col("ksum"), "32767.0");
    assert_eq!(
        [col("pos[1]"), col("pos[2]"), col("pos[3]")],
        ["1.0", "0.0", "1.0"]
    );
    assert_eq!(col("mode_out"), "3.0");
}

#[test]
fn values_that_do_not_fit_their_type_are_refused_naming_the_variable() {
    let dir = scratch("fmi3-types-refused");
    let out = dir.join("r.csv");
    let cases = [
        ("i8_in=300", "fmi3SetInt8 returned fmi3Error: Int8 'i8_in': 300 is not a value of Int8 (-128 to 127)"),
        ("u16_in=-1", "fmi3SetUInt16 returned fmi3Error: UInt16 'u16_in': -1 is not a value of UInt16 (0 to 65535)"),
        ("u32_in=1.5", "fmi3SetUInt32 returned fmi3Error: UInt32 'u32_in': 1.5 is not a value of UInt32 (0 to 4294967295)"),
        ("f32_in=1e39", "fmi3SetFloat32 returned fmi3Error: Float32 'f32_in': 1e39 is beyond the range of Float32"),
        ("u64_in=-1", "fmi3SetUInt64 returned fmi3Error: UInt64 'u64_in': \"-1\" is not a value of UInt64 (0 to 18446744073709551615)"),
        ("i64_in=9223372036854775808", "fmi3SetInt64 returned fmi3Error: Int64 'i64_in': \"9223372036854775808\" is not a value of Int64 (-9223372036854775808 to 9223372036854775807)"),
        ("bin_in=abc", "fmi3SetBinary returned fmi3Error: Binary 'bin_in': \"abc\" has an odd number of hexadecimal digits (two make a byte)"),
        ("bin_in=zz", "fmi3SetBinary returned fmi3Error: Binary 'bin_in': \"zz\" holds 'z', not a hexadecimal digit"),
        ("k=[1, 40000]", "fmi3SetInt16 returned fmi3Error: Int16 'k': 40000 is not a value of Int16 (-32768 to 32767)"),
        // The fixture's own refusal, with its log line.
        ("mode_in=4", "fmi3SetInt64 returned fmi3Error: mode_in: not an item of Mode"),
    ];
    let refused = |set: &str| {
        let (ok, _, err) = dfc(&[
            "simulate",
            types3().to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--set",
            set,
        ]);
        assert!(!ok, "{set}");
        err.trim().to_string()
    };
    for (set, message) in cases {
        assert_eq!(
            refused(set),
            format!("error: component 'Types3' at t = 0: {message}"),
            "{set}"
        );
    }
    let shapes = [
        ("A=[[1, 2]]", "--set A=[[1, 2]]: the array is 2 x 3, the value given 1 x 2"),
        ("A=[[1, 2, 3], [4, 5]]", "--set A=[[1, 2, 3], [4, 5]]: the list is not rectangular: lists of 3 and 2 elements at depth 2 (an array takes a nested list such as [[1, 2], [3, 4]])"),
        ("A=7", "--set A=7: '7' at character 1: expected '[' (an array takes a nested list such as [[1, 2], [3, 4]])"),
        ("u=[1, x, 3]", "--set u=[1, x, 3]: Types3.u[2]: 'x' is not a number"),
    ];
    for (set, message) in shapes {
        assert_eq!(refused(set), format!("error: {message}"), "{set}");
    }
}

fn get_real(s: &mut System, name: &str) -> f64 {
    match s.get_value(&format!("Types3.{name}"), 0.0).unwrap() {
        Value::Real(x) => x,
        v => panic!("{name}: {v:?}"),
    }
}

#[test]
fn some_elements_set_alone_keep_the_others_and_a_refused_set_changes_nothing() {
    let mut s = System::new();
    s.add("Types3", &types3()).unwrap();
    // Before initialisation the others are the starts: u = [0, 5, 0],
    // A = [[1, 2, 3], [4, 5, 6]] but A[2,3] = 10.
    s.set_start("Types3.u[2]", Value::Real(5.0)).unwrap();
    s.set_start("Types3.A[2,3]", Value::Real(10.0)).unwrap();
    // A refused element leaves its array as it was: k stays [7, -7].
    s.set_start("Types3.k[1]", Value::Integer(40000)).unwrap();
    let err = s.initialize(0.0).unwrap_err().to_string();
    assert_eq!(
        err,
        "component 'Types3' at t = 0: fmi3SetInt16 returned fmi3Error: Int16 'k': 40000 is not a value of Int16 (-32768 to 32767)"
    );
    // Through the importer's own calls: the refused call set nothing, not
    // even its first element, which fitted.
    let fmu = master::import::Fmu::open(&types3()).unwrap();
    let k = fmu.value_references(&["k[1]", "k[2]"]).unwrap();
    let mut inst = fmu.instantiate("t", false).unwrap();
    let e = inst.set_integer(&k, &[1, 40000]).unwrap_err();
    assert_eq!(e.function, "fmi3SetInt16");
    inst.setup_experiment(0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    let mut got = [0; 2];
    inst.get_integer(&k, &mut got).unwrap();
    assert_eq!(got, [7, -7]);
    inst.set_integer(&k[1..], &[-8]).unwrap();
    inst.get_integer(&k, &mut got).unwrap();
    assert_eq!(got, [7, -8]);
    drop(inst);

    let mut s = System::new();
    s.add("Types3", &types3()).unwrap();
    s.set_start("Types3.u[2]", Value::Real(5.0)).unwrap();
    s.set_start("Types3.A[2,3]", Value::Real(10.0)).unwrap();
    s.initialize(0.0).unwrap();
    assert_eq!(get_real(&mut s, "y[1]"), 10.0);
    assert_eq!(get_real(&mut s, "y[2]"), 25.0);
    match s.get_value("Types3.ksum", 0.0).unwrap() {
        Value::Integer(n) => assert_eq!(n, 0),
        v => panic!("{v:?}"),
    }
    // After it, the others are read back: u[3] = 1 keeps u[2] = 5.
    s.set("Types3.u[3]", 1.0, 0.0).unwrap();
    assert_eq!(get_real(&mut s, "y[1]"), 13.0);
    assert_eq!(get_real(&mut s, "y[2]"), 35.0);
    // An Int64 above 2^53 crosses exactly as text.
    match s.get_value("Types3.steps", 0.0).unwrap() {
        Value::String(t) => assert_eq!(t, "9007199254740993"),
        v => panic!("{v:?}"),
    }
}

#[test]
fn dfc_info_shows_each_element_with_its_arrays_reference_and_type() {
    let (ok, out, err) = dfc(&["info", types3().to_str().unwrap()]);
    assert!(ok, "{err}");
    let rows: Vec<Vec<&str>> = out
        .lines()
        .map(|l| l.split_whitespace().collect())
        .filter(|f: &Vec<&str>| f.len() >= 4 && f[0].parse::<u32>().is_ok())
        .collect();
    let row = |name: &str| rows.iter().find(|r| r[1] == name).unwrap()[..4].to_vec();
    assert_eq!(row("A[2,3]"), ["27", "A[2,3]", "parameter", "Float64"]);
    assert_eq!(row("pos[1]"), ["33", "pos[1]", "output", "Boolean"]);
    assert_eq!(row("u64_in"), ["17", "u64_in", "input", "UInt64"]);
    assert_eq!(row("mode_out"), ["26", "mode_out", "output", "Enumeration"]);
    assert_eq!(row("time"), ["0", "time", "independent", "Float64"]);
    assert_eq!(rows.len(), 1 + 26 + 6 + 3 + 2 + 2 + 2 + 3);
}
