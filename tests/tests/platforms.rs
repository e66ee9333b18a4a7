//! What every shipped FMU carries for the platforms it promises, read off
//! the binaries themselves: a Linux shared object that needs nothing newer
//! than glibc 2.17 and no library beyond the C runtime's, a Windows DLL
//! that imports only what Windows 10 ships, both exporting the same FMI
//! functions; and the packager's merge of per-platform packagings into
//! multi-platform FMUs and SSPs, on folders laid out like the hosted
//! runners' artifacts.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use integration_tests::{
    defined_functions, dfc, fmu_bin_root, fmu_dir, run_python, scratch, shipped_fmus, zip_entry,
    zip_names,
};
use packaging::{Binaries, Platform};

/// The model identifier of an FMU, from its description.
fn identifier(fmu_bytes: &[u8], what: &str) -> String {
    use std::io::Read;
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(fmu_bytes)).unwrap();
    let mut md = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut md)
        .unwrap();
    let d = fmi2::description::ModelDescription::from_xml(&md)
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    d.co_simulation.unwrap().model_identifier
}

/// Each shipped FMU's binary for `platform`, written to a scratch folder:
/// (what, path).
fn binaries_of(platform: Platform) -> Vec<(String, PathBuf)> {
    // Tests run in parallel: each call its own folder.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = scratch(&format!("shipped-{platform}-{n}"));
    let mut out = Vec::new();
    for (i, (what, bytes)) in shipped_fmus().into_iter().enumerate() {
        let id = identifier(&bytes, &what);
        let fmu = dir.join(format!("{i}.fmu"));
        std::fs::write(&fmu, &bytes).unwrap();
        let entry = platform.entry(&id);
        assert!(
            zip_names(&fmu).contains(&entry),
            "{what} lacks {entry}: every FMU we ship carries linux64 and win64"
        );
        let bin = dir.join(format!("{i}-{id}.{}", platform.extension()));
        std::fs::write(&bin, zip_entry(&fmu, &entry)).unwrap();
        out.push((format!("{what}:{entry}"), bin));
    }
    out
}

fn objdump(program: &str, path: &Path) -> String {
    let out = Command::new(program)
        .arg("-p")
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("{program} must be installed: {e}"));
    assert!(
        out.status.success(),
        "{program} -p {} failed: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// `GLIBC_2.14` as (2, 14).
fn glibc_version(tag: &str) -> Option<(u32, u32)> {
    let v = tag.strip_prefix("GLIBC_")?;
    let mut parts = v.split('.');
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next().map_or(Some(0), |m| m.parse().ok())?;
    Some((major, minor))
}

#[test]
fn glibc_version_tags_parse() {
    assert_eq!(glibc_version("GLIBC_2.17"), Some((2, 17)));
    assert_eq!(glibc_version("GLIBC_2.2.5"), Some((2, 2)));
    assert_eq!(glibc_version("GLIBC_2.3"), Some((2, 3)));
    assert!(glibc_version("GLIBC_2.33") > Some((2, 17)));
    assert_eq!(glibc_version("GCC_3.0"), None);
}

/// manylinux2014: glibc 2.17 at most, and no library beyond the C
/// runtime's own (libc, libm, libdl, libpthread, libgcc_s, the loader).
#[test]
fn linux_binaries_need_glibc_2_17_at_most_and_only_the_c_runtime() {
    let allowed = [
        "libc.so.6",
        "libm.so.6",
        "libdl.so.2",
        "libpthread.so.0",
        "libgcc_s.so.1",
        "ld-linux-x86-64.so.2",
    ];
    for (what, so) in binaries_of(Platform::Linux64) {
        let text = objdump("objdump", &so);
        let needed: Vec<&str> = text
            .lines()
            .filter_map(|l| l.trim().strip_prefix("NEEDED"))
            .map(str::trim)
            .collect();
        assert!(!needed.is_empty(), "{what}: objdump shows no NEEDED entry");
        for n in &needed {
            assert!(
                allowed.contains(n),
                "{what} needs {n}, beyond the C runtime"
            );
        }
        let versions: Vec<(u32, u32)> = text.split_whitespace().filter_map(glibc_version).collect();
        assert!(!versions.is_empty(), "{what}: no GLIBC_ version references");
        let max = versions.iter().max().unwrap();
        assert!(
            *max <= (2, 17),
            "{what} needs GLIBC_{}.{}, past the 2.17 floor",
            max.0,
            max.1
        );
    }
}

/// The DLLs every Windows from 10 on has; nothing of mingw's own runtime
/// (libgcc_s_seh-1, libwinpthread-1, libstdc++-6) may appear.
#[test]
fn windows_binaries_import_only_what_windows_10_ships() {
    let system = [
        "kernel32.dll",
        "ntdll.dll",
        "msvcrt.dll",
        "userenv.dll",
        "ws2_32.dll",
        "advapi32.dll",
        "bcryptprimitives.dll",
        "api-ms-win-core-synch-l1-2-0.dll",
    ];
    for (what, dll) in binaries_of(Platform::Win64) {
        let text = objdump("x86_64-w64-mingw32-objdump", &dll);
        let imports: Vec<String> = text
            .lines()
            .filter_map(|l| l.trim().strip_prefix("DLL Name:"))
            .map(|n| n.trim().to_ascii_lowercase())
            .collect();
        assert!(
            imports.contains(&"kernel32.dll".to_string()),
            "{what}: {imports:?}"
        );
        for i in &imports {
            assert!(
                system.contains(&i.as_str()),
                "{what} imports {i}, which Windows does not ship"
            );
        }
    }
}

/// The names in a DLL's export table.
fn dll_exports(dll: &Path) -> BTreeSet<String> {
    let text = objdump("x86_64-w64-mingw32-objdump", dll);
    let table = text
        .split("[Ordinal/Name Pointer] Table")
        .nth(1)
        .unwrap_or_else(|| panic!("{}: no export table", dll.display()));
    table
        .lines()
        .skip(1)
        .take_while(|l| l.trim_start().starts_with('['))
        .filter_map(|l| l.split(']').nth(1).map(|n| n.trim().to_string()))
        .collect()
}

#[test]
fn windows_binaries_export_what_the_linux_ones_do() {
    let linux = binaries_of(Platform::Linux64);
    let windows = binaries_of(Platform::Win64);
    for ((what, so), (_, dll)) in linux.iter().zip(&windows) {
        let (l, w) = (defined_functions(so), dll_exports(dll));
        let fmi: BTreeSet<String> = l
            .iter()
            .filter(|n| n.starts_with("fmi2"))
            .cloned()
            .collect();
        assert!(
            fmi.len() == 34 || fmi.len() == 44,
            "{what}: {} fmi2 functions",
            fmi.len()
        );
        assert_eq!(
            fmi,
            w.iter()
                .filter(|n| n.starts_with("fmi2"))
                .cloned()
                .collect(),
            "{what}: the DLL exports other FMI functions than the shared object"
        );
    }
}

/// `dfc info` names the platforms an FMU carries.
#[test]
fn dfc_info_lists_the_platforms() {
    let (ok, out, err) = dfc(&["info", fmu_dir().join("Aircraft.fmu").to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(
        out.contains("platforms: linux64, win64 (this dfc loads linux64)"),
        "{out}"
    );
}

/// A hosted runner's artifact: one platform's packaging of the defaults.
fn runner_artifact(root: &Path, name: &str, binaries: &Binaries) -> PathBuf {
    let dir = root.join(name);
    packaging::package_defaults(binaries, &dir).unwrap();
    dir
}

/// A stand-in for a macOS runner's build: the Linux shared objects renamed
/// into cargo's darwin names. Only the merge looks at them (their bytes
/// are carried, never run), and fmpy validate checks the archive's layout.
fn fake_darwin(root: &Path) -> PathBuf {
    let dir = root.join("darwin-binaries");
    std::fs::create_dir_all(&dir).unwrap();
    for e in packaging::Export::ALL {
        let from = fmu_bin_root()
            .join("linux64")
            .join(Platform::Linux64.cdylib_file(e.crate_name()));
        let mut bytes = b"darwin stand-in\n".to_vec();
        bytes.extend(std::fs::read(from).unwrap());
        std::fs::write(
            dir.join(Platform::Darwin64.cdylib_file(e.crate_name())),
            bytes,
        )
        .unwrap();
    }
    dir
}

#[test]
fn merge_assembles_every_platform_into_each_fmu_and_system() {
    let root = scratch("merge");
    let bin = fmu_bin_root();
    let linux = runner_artifact(
        &root,
        "fmus-linux64",
        &Binaries::one(Platform::Linux64, &bin.join("linux64")),
    );
    let windows = runner_artifact(
        &root,
        "fmus-win64",
        &Binaries::one(Platform::Win64, &bin.join("win64")),
    );
    let mac = runner_artifact(
        &root,
        "fmus-darwin64",
        &Binaries::one(Platform::Darwin64, &fake_darwin(&root)),
    );
    let out = root.join("merged");
    let written = packaging::merge::merge(&[linux, windows, mac], &out).unwrap();
    assert_eq!(written.len(), 9, "{written:?}");
    let mut merged_fmus = Vec::new();
    // Each merged archive holds the shipped one's entries plus darwin64,
    // and the shared entries byte for byte.
    for path in &written {
        let name = path.file_name().unwrap().to_str().unwrap();
        let shipped = fmu_dir().join(name);
        let merged_names = zip_names(path);
        let shipped_names = zip_names(&shipped);
        for n in &shipped_names {
            assert!(merged_names.contains(n), "{name}: merged lacks {n}");
            if n.ends_with(".fmu") {
                // Nested FMUs: the same entries plus darwin64.
                let m = root.join("nested-m.fmu");
                let s = root.join("nested-s.fmu");
                std::fs::write(&m, zip_entry(path, n)).unwrap();
                std::fs::write(&s, zip_entry(&shipped, n)).unwrap();
                let (mn, sn) = (zip_names(&m), zip_names(&s));
                assert!(
                    sn.iter().all(|e| mn.contains(e)),
                    "{name}:{n}: {mn:?} against {sn:?}"
                );
                assert!(
                    mn.iter().any(|e| e.starts_with("binaries/darwin64/")),
                    "{name}:{n}"
                );
                for e in &sn {
                    assert_eq!(zip_entry(&m, e), zip_entry(&s, e), "{name}:{n}:{e}");
                }
            } else {
                assert_eq!(zip_entry(path, n), zip_entry(&shipped, n), "{name}: {n}");
            }
        }
        if name.ends_with(".fmu") {
            let darwin: Vec<&String> = merged_names
                .iter()
                .filter(|n| n.starts_with("binaries/darwin64/") && n.ends_with(".dylib"))
                .collect();
            assert_eq!(darwin.len(), 1, "{name}: {merged_names:?}");
            merged_fmus.push(path.to_str().unwrap().to_string());
            let (ok, info, err) = dfc(&["info", path.to_str().unwrap()]);
            assert!(ok, "{err}");
            assert!(
                info.contains("platforms: darwin64, linux64, win64"),
                "{info}"
            );
        }
    }
    // fmpy validate accepts every three-platform FMU.
    let mut args = vec!["--validate"];
    args.extend(merged_fmus.iter().map(String::as_str));
    let validated = run_python("fmpy_lag.py", &args);
    assert_eq!(validated.lines().count(), 6, "{validated}");
    for line in validated.lines() {
        assert!(line.ends_with(" 0"), "fmpy validate found problems: {line}");
    }
    // The merged system runs here as the shipped one does.
    let a = root.join("a.csv");
    let b = root.join("b.csv");
    for (ssp, csv) in [
        (out.join("CaseStudyStep.ssp"), &a),
        (fmu_dir().join("CaseStudyStep.ssp"), &b),
    ] {
        let (ok, _, err) = dfc(&[
            "simulate",
            ssp.to_str().unwrap(),
            "--output",
            csv.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn merge_refuses_what_does_not_fit_and_names_the_files() {
    let root = scratch("merge-bad");
    let bin = fmu_bin_root();
    let linux = Binaries::one(Platform::Linux64, &bin.join("linux64"));
    let windows = Binaries::one(Platform::Win64, &bin.join("win64"));
    let a = runner_artifact(&root, "a", &linux);
    let b = runner_artifact(&root, "b", &windows);
    let out = root.join("out");
    let err = |dirs: &[PathBuf]| packaging::merge::merge(dirs, &out).unwrap_err().to_string();

    // A folder that lacks an FMU.
    let lacking = root.join("lacking");
    std::fs::create_dir_all(&lacking).unwrap();
    for e in std::fs::read_dir(&b).unwrap() {
        let p = e.unwrap().path();
        if p.file_name().unwrap() != "ADC.fmu" {
            std::fs::copy(&p, lacking.join(p.file_name().unwrap())).unwrap();
        }
    }
    assert_eq!(
        err(&[a.clone(), lacking.clone()]),
        format!(
            "{} lacks ADC.fmu, which {} has",
            lacking.display(),
            a.display()
        )
    );
    // A folder with a description built from another model.
    let other = root.join("other");
    std::fs::create_dir_all(&other).unwrap();
    for e in std::fs::read_dir(&b).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, other.join(p.file_name().unwrap())).unwrap();
    }
    let mut cfg = fmu_plant::config::PlantConfig::default();
    cfg.a[0][0] *= 1.5;
    let toml = root.join("plant.toml");
    std::fs::write(&toml, cfg.to_toml()).unwrap();
    packaging::package_plant(Some(&toml), None, &windows, &other).unwrap();
    let message = err(&[a.clone(), other.clone()]);
    assert!(
        message.starts_with(&format!(
            "Aircraft.fmu: modelDescription.xml differs between {}/Aircraft.fmu and {}/Aircraft.fmu (GUID ",
            a.display(),
            other.display()
        )),
        "{message}"
    );
    assert!(
        message.ends_with(": built from different models)"),
        "{message}"
    );
    // The same platform built twice, differently.
    let twice = root.join("twice");
    std::fs::create_dir_all(&twice).unwrap();
    let fake = root.join("fake-linux");
    std::fs::create_dir_all(&fake).unwrap();
    for e in packaging::Export::ALL {
        let f = Platform::Linux64.cdylib_file(e.crate_name());
        std::fs::write(fake.join(&f), b"not the same build").unwrap();
    }
    packaging::package_defaults(&Binaries::one(Platform::Linux64, &fake), &twice).unwrap();
    assert_eq!(
        err(&[a.clone(), twice.clone()]),
        format!(
            "ADC.fmu: binaries/linux64/ADC.so differs between {0}/ADC.fmu and {1}/ADC.fmu (the same platform built twice, differently)",
            a.display(),
            twice.display()
        )
    );
    // Nothing was written by the refused merges.
    assert!(!out.exists());
    // An empty folder and no folder at all.
    let empty = root.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert_eq!(
        err(std::slice::from_ref(&empty)),
        format!("{}: no .fmu or .ssp file to merge", empty.display())
    );
    assert_eq!(
        err(&[]),
        "--merge needs at least one folder of packaged FMUs"
    );
    assert!(err(&[root.join("missing")]).starts_with(&format!(
        "reading the folder {}: ",
        root.join("missing").display()
    )));
}

#[test]
fn platform_names_are_checked() {
    assert_eq!(
        Platform::parse_list("win64,linux64,win64").unwrap(),
        vec![Platform::Linux64, Platform::Win64]
    );
    assert_eq!(
        Platform::parse_list("linux64,amiga")
            .unwrap_err()
            .to_string(),
        "unknown platform 'amiga' (platforms: linux64, win64, darwin64)"
    );
    assert_eq!(
        Platform::parse_list("linux64,,win64").unwrap_err().to_string(),
        "--platforms 'linux64,,win64': an empty platform name (platforms: linux64, win64, darwin64)"
    );
    assert_eq!(
        Platform::Win64.entry("Aircraft"),
        "binaries/win64/Aircraft.dll"
    );
    assert_eq!(
        Platform::Darwin64.cdylib_file("fmu-plant-export"),
        "libfmu_plant_export.dylib"
    );
}

/// The resource URI a Windows master hands an FMU, and back: the master's
/// writer and the FMUs' reader agree on the Windows forms.
#[test]
fn windows_file_uris_round_trip() {
    let uri = master::import::uri_of_path_text(r"C:\Users\a b\AppData\Temp\fmu#1\resources", true);
    assert_eq!(uri, "file:///C:/Users/a%20b/AppData/Temp/fmu%231/resources");
    assert_eq!(
        fmi_export::fmi2::path_text_from_uri(&uri, true).unwrap(),
        "C:/Users/a b/AppData/Temp/fmu#1/resources"
    );
    assert_eq!(
        master::import::uri_of_path_text(r"\\?\Z:\tmp\x", true),
        "file:///Z:/tmp/x"
    );
    // Forms other Windows tools write.
    for (uri, path) in [
        ("file:/C:/x/y", "C:/x/y"),
        ("file://C:/x/y", "C:/x/y"),
        ("file://localhost/C:/x%20y", "C:/x y"),
    ] {
        assert_eq!(
            fmi_export::fmi2::path_text_from_uri(uri, true).unwrap(),
            path,
            "{uri}"
        );
    }
    // Linux rules are untouched.
    assert_eq!(
        fmi_export::fmi2::path_text_from_uri("file:///tmp/a%20b", false).unwrap(),
        "/tmp/a b"
    );
    assert_eq!(
        fmi_export::fmi2::path_text_from_uri("file://C:/x", false),
        None
    );
    assert_eq!(
        master::import::uri_of_path_text("/tmp/C:x", false),
        "file:///tmp/C%3Ax"
    );
}
