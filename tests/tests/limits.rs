//! Bounded resources: every size that comes from outside is checked
//! against its documented limit (`fmi2::limits`) before anything of that
//! size is allocated or looped over, with an error that names the key and
//! the limit. The cases the black-box run found (a controller delay of
//! 10^9 frames that killed the host inside fmi2Instantiate, 10^5 groups, a
//! DefaultExperiment stepSize of 1e-300) are here, with the others of the
//! same kind.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Read;
use std::path::{Path, PathBuf};

use fmi2::limits;
use integration_tests::{dfc, fmu_dir, lag_description, lag_variant, scratch, write_zip};
use master::import::Fmu;

/// A copy of the packaged FMU `name` with some entries replaced.
fn rezip(name: &str, dir: &Path, replace: &[(&str, String)]) -> PathBuf {
    let src = fmu_dir().join(name);
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&src).unwrap()).unwrap();
    let mut entries = Vec::new();
    for i in 0..zip.len() {
        let mut e = zip.by_index(i).unwrap();
        if e.is_dir() {
            continue;
        }
        let n = e.name().to_string();
        let mut bytes = Vec::new();
        e.read_to_end(&mut bytes).unwrap();
        if let Some((_, text)) = replace.iter().find(|(r, _)| *r == n) {
            bytes = text.clone().into_bytes();
        }
        entries.push((n, bytes));
    }
    let out = dir.join(name);
    let refs: Vec<(&str, Vec<u8>)> = entries
        .iter()
        .map(|(n, b)| (n.as_str(), b.clone()))
        .collect();
    write_zip(&out, &refs);
    out
}

/// The packaged controller's config text.
fn controller_config() -> String {
    let src = fmu_dir().join("MultirateController.fmu");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut text = String::new();
    zip.by_name("resources/config.toml")
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    text
}

/// What fmi2Instantiate of `fmu` says when it refuses.
fn refused_instantiation(fmu: &Path) -> String {
    let f = Fmu::open(fmu).unwrap();
    let e = f
        .instantiate("c", false)
        .err()
        .expect("refused")
        .to_string();
    e.strip_prefix(&format!("{}: fmi2Instantiate failed: ", fmu.display()))
        .unwrap_or(&e)
        .to_string()
}

#[test]
fn an_fmu_refuses_a_config_size_it_cannot_honour_and_its_host_lives() {
    let dir = scratch("limits-config");
    let text = controller_config();
    assert!(text.contains("delay = 0"), "{text}");
    // 10^9 frames of delay used to be allocated before it was checked: the
    // host died inside fmi2Instantiate.
    let fmu = rezip(
        "MultirateController.fmu",
        &dir,
        &[(
            "resources/config.toml",
            text.replacen("delay = 0", "delay = 1000000000", 1),
        )],
    );
    let e = refused_instantiation(&fmu);
    assert!(
        e.ends_with("groups[0].delay: 1000000000 base frames is more than the limit of 1000"),
        "{e}"
    );
    // The limit itself is accepted.
    let fmu = rezip(
        "MultirateController.fmu",
        &dir,
        &[(
            "resources/config.toml",
            text.replacen("delay = 0", "delay = 1000", 1),
        )],
    );
    assert!(Fmu::open(&fmu).unwrap().instantiate("c", false).is_ok());

    // 100 000 groups: refused at the file's size, before TOML parses it.
    let group = text[text.find("[[groups]]").unwrap()..].to_string();
    let many = format!("{text}{}", group.repeat(100_000 / 2));
    let fmu = rezip(
        "MultirateController.fmu",
        &dir,
        &[("resources/config.toml", many.clone())],
    );
    assert!(many.len() > limits::MAX_CONFIG_BYTES);
    // The FMU names its resource by the path it was given; the importer
    // says it as the user knows it.
    assert_eq!(
        refused_instantiation(&fmu),
        format!(
            "fmi2Instantiate: {}:resources/config.toml: (file): is longer than the limit of 4 MiB for a config file",
            fmu.display()
        )
    );
    // 101 groups fit in the file and are refused by count.
    let second = group[1..].find("[[groups]]").unwrap() + 1;
    assert_eq!(text.matches("[[groups]]").count(), 2);
    let some = format!("{text}{}", group[second..].repeat(99));
    let fmu = rezip(
        "MultirateController.fmu",
        &dir,
        &[("resources/config.toml", some)],
    );
    let e = refused_instantiation(&fmu);
    assert!(
        e.ends_with("resources/config.toml: groups: 101 groups is more than the limit of 100"),
        "{e}"
    );

    // Lists: 1001 converter channels.
    let src = fmu_dir().join("ADC.fmu");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(src).unwrap()).unwrap();
    let mut adc = String::new();
    zip.by_name("resources/config.toml")
        .unwrap()
        .read_to_string(&mut adc)
        .unwrap();
    let at = adc.find("[[channels]]").unwrap();
    let first_end = adc[at + 1..]
        .find("[[channels]]")
        .map_or(adc.len(), |k| at + 1 + k);
    let one = &adc[at..first_end];
    let mut channels = adc[..at].to_string();
    for i in 0..=limits::MAX_SIGNALS {
        channels.push_str(&one.replacen("name = \"", &format!("name = \"c{i}_"), 1));
    }
    let fmu = rezip("ADC.fmu", &dir, &[("resources/config.toml", channels)]);
    let e = refused_instantiation(&fmu);
    assert!(
        e.ends_with("channels: 1001 entries is more than the limit of 1000"),
        "{e}"
    );
}

#[test]
fn a_run_that_would_take_more_steps_than_the_limit_is_refused_up_front() {
    // A foreign FMU suggesting a step of 1e-300 s: dfc used to set out to
    // take 10^301 steps.
    let text = lag_description().replace("stepSize=\"0.01\"", "stepSize=\"1e-300\"");
    assert!(
        text.contains("stepSize=\"1e-300\""),
        "the fixture has a DefaultExperiment"
    );
    let fmu = lag_variant("limits-tiny-step", &[], Some(&text));
    let dir = scratch("limits-steps");
    let never = dir.join("never.csv");
    let (ok, out, err) = dfc(&[
        "simulate",
        fmu.to_str().unwrap(),
        "--stop",
        "1",
        "--output",
        never.to_str().unwrap(),
    ]);
    assert!(!ok && out.is_empty());
    assert_eq!(
        err,
        "error: communication grid: the run of 1.0 s would take 1.000e300 steps of 1e-300 s, more than the limit of 100000000 (give a larger step, or raise the limit with --max-steps)\n"
    );
    assert!(!never.exists());
    // The limit is the user's to change, both ways.
    let ok_fmu = lag_variant("limits-steps-ok", &[], None);
    let lag = ok_fmu.to_str().unwrap();
    let args = |max: &str| {
        dfc(&[
            "simulate",
            lag,
            "--stop",
            "1",
            "--step",
            "0.01",
            "--max-steps",
            max,
            "--output",
            never.to_str().unwrap(),
        ])
    };
    let (ok, _, err) = args("99");
    assert!(!ok);
    assert_eq!(
        err,
        "error: communication grid: the run of 1.0 s would take 100 steps of 0.01 s, more than the limit of 99 (give a larger step, or raise the limit with --max-steps)\n"
    );
    let (ok, _, err) = args("100");
    assert!(ok, "{err}");
}

#[test]
fn archives_are_bounded_and_their_entries_named() {
    let dir = scratch("limits-archives");
    let desc = lag_description();
    let open_err = |name: &str, entries: &[(&str, Vec<u8>)]| {
        let p = dir.join(name);
        write_zip(&p, entries);
        let e = Fmu::open(&p).err().expect("refused").to_string();
        e.replace(&p.display().to_string(), "X.fmu")
    };
    assert_eq!(
        open_err(
            "dotdot.fmu",
            &[("modelDescription.xml", desc.clone().into_bytes()), ("../evil.txt", b"x".to_vec())]
        ),
        "X.fmu: entry '../evil.txt': the name leads outside the archive's folder (absolute or with '..')"
    );
    // Two entries of one name: the zip writer will not make them, so the
    // second name is patched in place (local header and central directory).
    let twice = dir.join("twice.fmu");
    write_zip(
        &twice,
        &[
            ("modelDescription.xml", desc.clone().into_bytes()),
            ("resources/a.txt", b"1".to_vec()),
            ("resources/b.txt", b"2".to_vec()),
        ],
    );
    let bytes = std::fs::read(&twice).unwrap();
    let patched = String::from_utf8_lossy(&bytes).contains("resources/b.txt");
    assert!(patched);
    let mut out = bytes.clone();
    let (from, to) = (b"resources/b.txt", b"resources/a.txt");
    let mut k = 0;
    while let Some(at) = out[k..].windows(from.len()).position(|w| w == from) {
        out[k + at..k + at + from.len()].copy_from_slice(to);
        k += at + from.len();
    }
    std::fs::write(&twice, out).unwrap();
    let e = Fmu::open(&twice).err().expect("refused").to_string();
    assert_eq!(
        e.replace(&twice.display().to_string(), "X.fmu"),
        "X.fmu: entry 'resources/a.txt': the archive holds this name twice"
    );
    // A file where the archive later wants a folder.
    // (Sizes past the inflation limits are the importer's unit tests: a
    // real 2 GiB entry has no place in the suite.)
    assert_eq!(
        open_err(
            "clash.fmu",
            &[
                ("modelDescription.xml", desc.clone().into_bytes()),
                ("resources", b"1".to_vec()),
                ("resources/config.toml", b"2".to_vec())
            ]
        ),
        "X.fmu: entry 'resources/config.toml': File exists (os error 17)"
    );
}

#[test]
fn a_description_with_a_hundred_thousand_extra_variables_is_read_and_checked() {
    // The black-box case that did not finish in 10 s (the reader was
    // quadratic). Its time is in the benchmark; here, that it completes
    // and that every rule still holds.
    let dir = scratch("limits-many-vars");
    let mut extra = String::new();
    for i in 0..100_000 {
        extra.push_str(&format!(
            "    <ScalarVariable name=\"p{i}\" valueReference=\"{}\" causality=\"parameter\" variability=\"fixed\"><Real start=\"{i}\"/></ScalarVariable>\n",
            10_000 + i
        ));
    }
    let text = lag_description().replacen(
        "  </ModelVariables>",
        &format!("{extra}  </ModelVariables>"),
        1,
    );
    let p = dir.join("Many.fmu");
    integration_tests::lag_archive(&p, &text, None);
    let (ok, out, err) = dfc(&["info", "--check", p.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert_eq!(out, format!("{}: 0 errors, 0 warnings\n", p.display()));
    // Described, though the archive has no binary to run.
    let (ok, out, err) = dfc(&["info", p.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("platforms: none (this dfc loads linux64)"),
        "{}",
        &out[..400.min(out.len())]
    );
    assert!(
        out.lines()
            .any(|l| l.trim_start().starts_with("109999  p99999 ")),
        "the last variable is listed"
    );
    let (ok, _, err) = dfc(&["simulate", p.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("no binary for this platform (linux64)"),
        "{err}"
    );
}
