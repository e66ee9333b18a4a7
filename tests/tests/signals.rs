//! SIGTERM, SIGINT and SIGHUP end `dfc simulate` and `dfc sweep` the way
//! Ctrl-C should: the rows so far flushed (every line whole), every
//! unpacked FMU folder removed, the exit status 128 plus the signal's
//! number; a sweep keeps its finished cases and a rerun resumes. SIGKILL
//! cannot be caught: its leftovers are removed by the next run, which can
//! take their locks.
//!
//! Each test waits for an event (the results file has rows) before it
//! signals, never for a time; each run gets a TMPDIR of its own, so the
//! folders counted are that run's alone, and the unpack cache is off, so
//! that every archive is unpacked into such a folder.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use integration_tests::{binary_dir, fmu_dir, scratch};

/// Our folders and lock files in `tmp`.
fn leftovers(tmp: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(tmp)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("dfc-fmu-"))
        .collect();
    names.sort();
    names
}

/// Waits until `path` holds at least `lines` whole lines (an event the
/// run makes; the bound only keeps a broken build from hanging the suite).
fn wait_for_lines(path: &Path, lines: usize, child: &mut Child) {
    let start = Instant::now();
    loop {
        let n = std::fs::read_to_string(path)
            .map(|t| t.matches('\n').count())
            .unwrap_or(0);
        if n >= lines {
            return;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!(
                "dfc ended ({status}) before {} had {lines} lines",
                path.display()
            );
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "{} never reached {lines} lines",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn send(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(ok.success(), "kill -{signal}");
}

/// A long run of the closed doublet (10^5 s at 0.5 ms: far longer than
/// any test waits), one row a second.
fn long_simulation(tmp: &Path, csv: &Path) -> Child {
    Command::new(binary_dir().join("dfc"))
        .arg("simulate")
        .arg(fmu_dir().join("CaseStudyDoublet.ssp"))
        .args([
            "--stop",
            "100000",
            "--interval",
            "1",
            "--max-steps",
            "1000000000",
        ])
        .arg("--output")
        .arg(csv)
        .env("TMPDIR", tmp)
        .env("DFC_FMU_CACHE", "off")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn each_signal_ends_a_simulation_with_its_rows_flushed_and_nothing_left_behind() {
    for (signal, number) in [("TERM", 15), ("INT", 2), ("HUP", 1)] {
        let dir = scratch(&format!("signal-{signal}"));
        let tmp = dir.join("tmp");
        std::fs::create_dir_all(&tmp).unwrap();
        let csv = dir.join("run.csv");
        let mut child = long_simulation(&tmp, &csv);
        wait_for_lines(&csv, 3, &mut child);
        // The system and its five FMUs are unpacked, each with its lock.
        assert_eq!(leftovers(&tmp).len(), 12, "{:?}", leftovers(&tmp));
        send(&child, signal);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(128 + number),
            "SIG{signal}: {stderr}"
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let rows: Vec<&str> = text.lines().collect();
        // The run stops at the communication point it reached, after the
        // last row (one a second) and before the next.
        let line = stderr
            .lines()
            .find(|l| l.starts_with(&format!("stopped by SIG{signal} at t = ")))
            .unwrap_or_else(|| panic!("SIG{signal}: {stderr}"));
        let (t, rest) = line
            .strip_prefix(&format!("stopped by SIG{signal} at t = "))
            .unwrap()
            .split_once(": ")
            .unwrap();
        let t: f64 = t.parse().unwrap();
        let last: f64 = rows
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((last..last + 1.0).contains(&t), "{line}");
        assert_eq!(
            rest,
            format!("{} rows written to {}", rows.len() - 1, csv.display())
        );
        // Every line whole, one a second from 0.
        assert!(text.ends_with('\n'));
        let width = rows[0].split(',').count();
        for (k, r) in rows[1..].iter().enumerate() {
            assert_eq!(r.split(',').count(), width, "row {k}: {r}");
            assert_eq!(
                r.split(',').next().unwrap().parse::<f64>().unwrap(),
                k as f64
            );
        }
        assert_eq!(leftovers(&tmp), Vec::<String>::new(), "SIG{signal}");
    }
}

/// The run a SIGKILL leaves behind is cleared by the next run, and only
/// once its owner is gone: a live run's folders are never touched.
#[test]
fn a_killed_runs_folders_are_removed_by_the_next_run_a_live_ones_are_not() {
    let dir = scratch("signal-kill");
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    let mut killed = long_simulation(&tmp, &a);
    wait_for_lines(&a, 3, &mut killed);
    send(&killed, "KILL");
    killed.wait().unwrap();
    let left = leftovers(&tmp);
    assert_eq!(left.len(), 12, "{left:?}");
    // A live run beside them.
    let mut live = long_simulation(&tmp, &b);
    wait_for_lines(&b, 3, &mut live);
    assert_eq!(leftovers(&tmp).len(), 24);
    // Leftovers are taken only once their locks are older than a moment
    // (a lock is made and taken at once): age them, then run again.
    for name in leftovers(&tmp).iter().filter(|n| n.ends_with(".lock")) {
        let ok = Command::new("touch")
            .args(["-d", "1 hour ago"])
            .arg(tmp.join(name))
            .status()
            .unwrap();
        assert!(ok.success());
    }
    let info = Command::new(binary_dir().join("dfc"))
        .arg("info")
        .arg(fmu_dir().join("Aircraft.fmu"))
        .env("TMPDIR", &tmp)
        .env("DFC_FMU_CACHE", "off")
        .output()
        .unwrap();
    assert!(info.status.success());
    let now = leftovers(&tmp);
    assert_eq!(now.len(), 12, "the live run's twelve stay: {now:?}");
    assert!(
        now.iter().all(|n| !left.contains(n)),
        "{now:?} against {left:?}"
    );
    send(&live, "TERM");
    assert_eq!(live.wait().unwrap().code(), Some(143));
    assert_eq!(leftovers(&tmp), Vec::<String>::new());
}

fn sweep_study(dir: &Path) -> PathBuf {
    let ssp = fmu_dir().join("CaseStudyStep.ssp");
    let text = format!(
        r#"system = "{}"
stop = 300.0
seed = 5
workers = 1

[design]
kind = "grid"

[[factors]]
name = "pilot.eta_cmd.amplitude"
values = [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10]

[[metrics]]
name = "q_peak"
kind = "peak"
variable = "plant.q"
"#,
        ssp.display()
    );
    let p = dir.join("long.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_signalled_sweep_keeps_its_finished_cases_and_a_rerun_resumes() {
    let dir = scratch("signal-sweep");
    let tmp = dir.join("tmp");
    std::fs::create_dir_all(&tmp).unwrap();
    let study = sweep_study(&dir);
    let results = dir.join("long").join("results.csv");
    let sweep = |tmp: &Path| {
        Command::new(binary_dir().join("dfc"))
            .arg("sweep")
            .arg(&study)
            .env("TMPDIR", tmp)
            .env("DFC_FMU_CACHE", "off")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let mut child = sweep(&tmp);
    // The header and the first finished case.
    wait_for_lines(&results, 2, &mut child);
    send(&child, "TERM");
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{stderr}");
    let kept = std::fs::read_to_string(&results).unwrap();
    let done = kept.lines().count() - 1;
    assert!((1..10).contains(&done), "{kept}");
    assert!(
        stderr.contains(&format!(
            "stopped by SIGTERM: {}: stopped: {done} of the 10 cases this run had to do finished and are kept in {}; run the study again to resume",
            study.display(),
            results.display()
        )),
        "{stderr}"
    );
    assert_eq!(leftovers(&tmp), Vec::<String>::new());
    // The rerun runs the rest; the kept rows stay as they were.
    let again = sweep(&tmp).wait_with_output().unwrap();
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let all = std::fs::read_to_string(&results).unwrap();
    assert_eq!(all.lines().count(), 11, "{all}");
    assert!(all.starts_with(&kept), "the kept rows are untouched");
}
