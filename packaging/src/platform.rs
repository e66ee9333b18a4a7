//! The platforms an FMU carries binaries for, and where each FMU crate's
//! binary for a platform is found.
//!
//! This is the one place that knows the FMI platform folders (`linux64`,
//! `win64`, `darwin64`), their file names (`<id>.so`, `<id>.dll`,
//! `<id>.dylib`) and how each Rust target names a cdylib (`lib` prefix or
//! not). The FMU crates know nothing of platforms; the builds that make the
//! binaries (xtask's) hand a [`Binaries`] to the packager, which puts every
//! platform it was given into every archive.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::PackageError;

/// A platform an FMU can carry a binary for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Platform {
    /// 64-bit Linux on x86-64 (`binaries/linux64/<id>.so`).
    Linux64,
    /// 64-bit Windows on x86-64 (`binaries/win64/<id>.dll`).
    Win64,
    /// 64-bit macOS (`binaries/darwin64/<id>.dylib`); built elsewhere and
    /// merged in.
    Darwin64,
}

impl Platform {
    /// Every platform, in the order archives list them.
    pub const ALL: [Platform; 3] = [Platform::Linux64, Platform::Win64, Platform::Darwin64];

    /// The FMI 2.0 folder under `binaries/`.
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    /// The extension of a shared library on the platform (no dot).
    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    /// The Rust target triple that builds the platform's binaries.
    pub fn rust_target(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-unknown-linux-gnu",
            Platform::Win64 => "x86_64-pc-windows-gnu",
            Platform::Darwin64 => "x86_64-apple-darwin",
        }
    }

    /// The file name cargo gives the cdylib of `crate_name` on this
    /// platform (`libfmu_plant_export.so`, `fmu_plant_export.dll`).
    pub fn cdylib_file(self, crate_name: &str) -> String {
        let stem = crate_name.replace('-', "_");
        match self {
            Platform::Win64 => format!("{stem}.dll"),
            _ => format!("lib{stem}.{}", self.extension()),
        }
    }

    /// The FMI 3.0 platform tuple, its folder under `binaries/` (FMI 3.0,
    /// 2.5.1.1: architecture and operating system).
    pub fn tuple(self) -> &'static str {
        match self {
            Platform::Linux64 => "x86_64-linux",
            Platform::Win64 => "x86_64-windows",
            Platform::Darwin64 => "x86_64-darwin",
        }
    }

    /// The path of the binary of model `id` inside an FMI 2.0 archive.
    pub fn entry(self, id: &str) -> String {
        self.entry_in(Standard::Fmi2, id)
    }

    /// The path of the binary of model `id` inside an archive of `std`.
    pub fn entry_in(self, std: Standard, id: &str) -> String {
        let folder = match std {
            Standard::Fmi2 => self.folder(),
            Standard::Fmi3 => self.tuple(),
        };
        format!("binaries/{folder}/{id}.{}", self.extension())
    }

    /// The platform whose folder is `name`; an error lists the known ones.
    pub fn parse(name: &str) -> Result<Platform, PackageError> {
        Platform::ALL
            .into_iter()
            .find(|p| p.folder() == name)
            .ok_or_else(|| {
                PackageError::Config(format!(
                    "unknown platform '{name}' (platforms: {})",
                    Platform::ALL.map(Platform::folder).join(", ")
                ))
            })
    }

    /// A comma-separated list of platforms (`linux64,win64`), each once.
    pub fn parse_list(list: &str) -> Result<Vec<Platform>, PackageError> {
        let mut out = Vec::new();
        for name in list.split(',').map(str::trim) {
            if name.is_empty() {
                return Err(PackageError::Config(format!(
                    "--platforms '{list}': an empty platform name (platforms: {})",
                    Platform::ALL.map(Platform::folder).join(", ")
                )));
            }
            let p = Platform::parse(name)?;
            if !out.contains(&p) {
                out.push(p);
            }
        }
        out.sort();
        Ok(out)
    }
}

/// The FMI standard an archive follows. Our binaries export both, so one
/// build serves the archives of either.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Standard {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl Standard {
    /// `--fmi`'s choice: `2`, `3` or `both` (FMI 2.0 first).
    pub fn parse_choice(choice: &str) -> Result<Vec<Standard>, PackageError> {
        match choice {
            "2" => Ok(vec![Standard::Fmi2]),
            "3" => Ok(vec![Standard::Fmi3]),
            "both" => Ok(vec![Standard::Fmi2, Standard::Fmi3]),
            other => Err(PackageError::Config(format!(
                "--fmi '{other}': choose 2, 3 or both"
            ))),
        }
    }

    /// The standard's version as its descriptions write it.
    pub fn version(self) -> &'static str {
        match self {
            Standard::Fmi2 => "2.0",
            Standard::Fmi3 => "3.0",
        }
    }
}

impl std::fmt::Display for Platform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.folder())
    }
}

/// One of the four FMU binaries we build (each FMU crate's `export/`
/// cdylib); every FMU we package is one of these with a configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Export {
    /// `fmu-plant-export`: the Aircraft.
    Plant,
    /// `fmu-zoh-quantiser-export`: ADCs and DACs.
    Quantiser,
    /// `fmu-controller-export`: the multirate controller.
    Controller,
    /// `fmu-stimulus-export`: test signals.
    Stimulus,
}

impl Export {
    /// All four.
    pub const ALL: [Export; 4] = [
        Export::Plant,
        Export::Quantiser,
        Export::Controller,
        Export::Stimulus,
    ];

    /// The cargo package name of the cdylib.
    pub fn crate_name(self) -> &'static str {
        match self {
            Export::Plant => "fmu-plant-export",
            Export::Quantiser => "fmu-zoh-quantiser-export",
            Export::Controller => "fmu-controller-export",
            Export::Stimulus => "fmu-stimulus-export",
        }
    }
}

/// Where the built cdylibs of each platform are: one folder per platform,
/// holding the four binaries under cargo's names for that platform.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Binaries {
    dirs: BTreeMap<Platform, PathBuf>,
}

impl Binaries {
    /// No platform yet.
    pub fn new() -> Binaries {
        Binaries::default()
    }

    /// The binaries of one platform in `dir`.
    pub fn one(platform: Platform, dir: &Path) -> Binaries {
        Binaries::new().with(platform, dir)
    }

    /// Adds (or replaces) the folder of `platform`.
    pub fn with(mut self, platform: Platform, dir: &Path) -> Binaries {
        self.dirs.insert(platform, dir.to_path_buf());
        self
    }

    /// The platforms given, in archive order.
    pub fn platforms(&self) -> Vec<Platform> {
        self.dirs.keys().copied().collect()
    }

    /// The folder of `platform`, if given.
    pub fn dir(&self, platform: Platform) -> Option<&Path> {
        self.dirs.get(&platform).map(PathBuf::as_path)
    }

    /// The binary of `export` for every platform given.
    pub fn of(&self, export: Export) -> Vec<(Platform, PathBuf)> {
        self.dirs
            .iter()
            .map(|(&p, dir)| (p, dir.join(p.cdylib_file(export.crate_name()))))
            .collect()
    }
}
