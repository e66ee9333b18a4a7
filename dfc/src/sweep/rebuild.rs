//! Factors that change what an FMU is, not a value it takes: a
//! converter's wordlength, a law's or a converter's periods. Those live in
//! the FMU's shipped `resources/config.toml` (they size its variable
//! table and its sample schedule), so a case with another value needs
//! another FMU. A variant is the system file with those components
//! rebuilt: the same binary, the edited configuration, and the
//! description generated from it by the packager. Each distinct variant
//! is built once into the study's `variants/` folder, under a name that
//! depends on its edits alone, and reused by every worker and run.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// One edit of a component's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Edit {
    /// The component (in an `.ssp`), or the model (a single `.fmu`).
    pub component: String,
    /// A path in its config.toml: `bits`, `channels.bits` (every
    /// channel), `channels[1].period`, `groups[0].multiple`.
    pub key: String,
    /// The value, as TOML (`8`, `0.0125`, `"ideal"`); a text that is no
    /// TOML value is a string.
    pub value: String,
}

/// A level's text as a TOML value.
fn toml_value(text: &str) -> toml::Value {
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Sets `path` in `v` to `value`; an array on the way without an index
/// means each of its elements. Returns how many places were set; a key
/// the configuration lacks is an error naming the keys it has.
fn set_path(v: &mut toml::Value, path: &str, value: &toml::Value) -> Result<usize, String> {
    let (head, rest) = match path.split_once('.') {
        Some((h, r)) => (h, Some(r)),
        None => (path, None),
    };
    let (name, index) = match head.split_once('[') {
        Some((n, i)) => {
            let i = i
                .strip_suffix(']')
                .and_then(|i| i.parse::<usize>().ok())
                .ok_or_else(|| format!("'{head}' is not name[index]"))?;
            (n, Some(i))
        }
        None => (head, None),
    };
    let table = v
        .as_table_mut()
        .ok_or_else(|| format!("'{name}' is inside a value, not a table"))?;
    let keys: Vec<String> = table.keys().cloned().collect();
    let slot = table.get_mut(name).ok_or_else(|| {
        format!(
            "no key '{name}' (the configuration has {})",
            keys.join(", ")
        )
    })?;
    let mut targets: Vec<&mut toml::Value> = match (slot, index) {
        (toml::Value::Array(a), Some(i)) => {
            let n = a.len();
            vec![a
                .get_mut(i)
                .ok_or_else(|| format!("'{name}' has {n} elements; there is no [{i}]"))?]
        }
        (toml::Value::Array(a), None) if rest.is_some() => a.iter_mut().collect(),
        (_, Some(_)) => return Err(format!("'{name}' is not an array")),
        (s, None) => vec![s],
    };
    match rest {
        None => {
            for t in &mut targets {
                **t = value.clone();
            }
            Ok(targets.len())
        }
        Some(r) => {
            let mut n = 0;
            for t in targets {
                n += set_path(t, r, value)?;
            }
            Ok(n)
        }
    }
}

/// Whether a zip archive has an entry called `name`.
fn has_entry(archive: &Path, name: &str) -> Result<bool, String> {
    let file = std::fs::File::open(archive).map_err(|e| format!("{}: {e}", archive.display()))?;
    let zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", archive.display()))?;
    Ok(zip.index_for_name(name).is_some())
}

/// Reads a named entry of a zip archive, at most `limit` bytes.
fn entry(archive: &Path, name: &str, limit: u64) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(archive).map_err(|e| format!("{}: {e}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", archive.display()))?;
    let mut f = zip
        .by_name(name)
        .map_err(|_| format!("{}: no entry {name}", archive.display()))?;
    let mut out = Vec::new();
    f.by_ref()
        .take(limit + 1)
        .read_to_end(&mut out)
        .map_err(|e| format!("{}: {name}: {e}", archive.display()))?;
    if out.len() as u64 > limit {
        return Err(format!(
            "{}: {name} is larger than the limit of {}",
            archive.display(),
            fmi2::limits::bytes(limit)
        ));
    }
    Ok(out)
}

/// FNV-1a: a hash that is the same in every process and release, for the
/// variant's file name.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Rebuilds the FMU `fmu` with `edits` into `out`.
fn rebuild_fmu(fmu: &Path, edits: &[&Edit], out: &Path, work: &Path) -> Result<(), String> {
    let limit = fmi2::limits::MAX_CONFIG_BYTES as u64;
    let text = String::from_utf8(entry(fmu, "resources/config.toml", limit)?)
        .map_err(|_| format!("{}: resources/config.toml is not UTF-8", fmu.display()))?;
    let md = String::from_utf8(entry(
        fmu,
        "modelDescription.xml",
        fmi2::limits::MAX_XML_BYTES,
    )?)
    .map_err(|_| format!("{}: modelDescription.xml is not UTF-8", fmu.display()))?;
    let description = fmi2::description::ModelDescription::from_xml(&md)
        .map_err(|e| format!("{}: modelDescription.xml: {e}", fmu.display()))?;
    let id = description
        .co_simulation
        .as_ref()
        .map(|c| c.model_identifier.clone())
        .ok_or_else(|| format!("{}: not a Co-Simulation FMU", fmu.display()))?;
    // The rebuilt FMU carries every platform's binary the original does.
    let mut binaries = Vec::new();
    for platform in packaging::Platform::ALL {
        let name = platform.entry(&id);
        if !has_entry(fmu, &name)? {
            continue;
        }
        let bytes = entry(fmu, &name, fmi2::limits::MAX_ENTRY_BYTES)?;
        let path = work.join(format!(
            "{id}.{}.{}",
            platform.folder(),
            platform.extension()
        ));
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        binaries.push((platform, path));
    }
    if binaries.is_empty() {
        return Err(format!(
            "{}: no binary to rebuild with (looked for {})",
            fmu.display(),
            packaging::Platform::ALL.map(|p| p.entry(&id)).join(", ")
        ));
    }
    let mut config: toml::Value = toml::from_str(&text)
        .map_err(|e| format!("{}: resources/config.toml: {e}", fmu.display()))?;
    for e in edits {
        set_path(&mut config, &e.key, &toml_value(&e.value))
            .map_err(|m| format!("{}: {}: {m}", e.component, e.key))?;
    }
    let edited = toml::to_string(&config).map_err(|e| e.to_string())?;
    let name = edits
        .first()
        .map_or_else(String::new, |e| format!("{} (edited)", e.component));
    packaging::rebuild(fmu, &name, &edited, &binaries, out).map_err(|e| e.to_string())
}

/// The variant of `system` (an `.ssp` or one `.fmu`) with `edits`, in
/// `dir`: built the first time, reused after.
pub fn variant(system: &Path, edits: &[Edit], dir: &Path) -> Result<PathBuf, String> {
    let ext = system.extension().and_then(|e| e.to_str()).unwrap_or("");
    let key: String = edits
        .iter()
        .map(|e| format!("{}\u{1}{}\u{1}{}\u{2}", e.component, e.key, e.value))
        .collect();
    let stem = system
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("system");
    let out = dir.join(format!(
        "{stem}-{:016x}.{ext}",
        fnv(&format!("{}\u{3}{key}", system.display()))
    ));
    if out.exists() {
        return Ok(out);
    }
    std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    // Built under a name of this process's, then renamed: two workers
    // building the same variant never see half a file.
    let work = dir.join(format!("work-{}-{:016x}", std::process::id(), fnv(&key)));
    std::fs::create_dir_all(&work).map_err(|e| format!("creating {}: {e}", work.display()))?;
    let result = build(system, ext, edits, &work, &out);
    let _ = std::fs::remove_dir_all(&work);
    result.map(|()| out)
}

fn build(system: &Path, ext: &str, edits: &[Edit], work: &Path, out: &Path) -> Result<(), String> {
    let tmp = work.join(format!("variant.{ext}"));
    match ext {
        "fmu" => {
            let all: Vec<&Edit> = edits.iter().collect();
            rebuild_fmu(system, &all, &tmp, work)?;
        }
        "ssp" => {
            let file = master::ssp::read_file(system).map_err(|e| e.to_string())?;
            let mut replaced: Vec<(String, PathBuf)> = Vec::new();
            for (name, source) in &file.components {
                let mine: Vec<&Edit> = edits.iter().filter(|e| &e.component == name).collect();
                if mine.is_empty() {
                    continue;
                }
                let original = work.join(format!("{name}.original.fmu"));
                std::fs::write(
                    &original,
                    entry(system, source, fmi2::limits::MAX_ENTRY_BYTES)?,
                )
                .map_err(|e| format!("{}: {e}", original.display()))?;
                let rebuilt = work.join(format!("{name}.fmu"));
                rebuild_fmu(&original, &mine, &rebuilt, work)?;
                replaced.push((source.clone(), rebuilt));
            }
            if let Some(e) = edits
                .iter()
                .find(|e| !file.components.iter().any(|(n, _)| *n == e.component))
            {
                let names: Vec<&str> = file.components.iter().map(|(n, _)| n.as_str()).collect();
                return Err(format!(
                    "no component '{}' to rebuild (the system has {})",
                    e.component,
                    names.join(", ")
                ));
            }
            copy_replacing(system, &tmp, &replaced)?;
        }
        _ => {
            return Err(format!(
                "{}: a factor that rebuilds an FMU needs an .ssp or .fmu system",
                system.display()
            ))
        }
    }
    std::fs::rename(&tmp, out).map_err(|e| format!("{}: {e}", out.display()))
}

/// A copy of the archive `from` at `to`, with the entries named in
/// `replaced` taken from those files instead.
fn copy_replacing(from: &Path, to: &Path, replaced: &[(String, PathBuf)]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", to.display());
    let src = std::fs::File::open(from).map_err(|e| format!("{}: {e}", from.display()))?;
    let mut zip = zip::ZipArchive::new(src).map_err(|e| format!("{}: {e}", from.display()))?;
    let dst = std::fs::File::create(to).map_err(|e| err(&e))?;
    let mut w = zip::ZipWriter::new(dst);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    for i in 0..zip.len() {
        let f = zip
            .by_index_raw(i)
            .map_err(|e| format!("{}: {e}", from.display()))?;
        let name = f.name().to_string();
        match replaced.iter().find(|(n, _)| *n == name) {
            Some((_, path)) => {
                let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
                drop(f);
                w.start_file(name, options).map_err(|e| err(&e))?;
                w.write_all(&bytes).map_err(|e| err(&e))?;
            }
            None => w.raw_copy_file(f).map_err(|e| err(&e))?,
        }
    }
    w.finish().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_set_every_element_of_an_array_or_one() {
        let mut v: toml::Value =
            toml::from_str("name = \"ADC\"\n[[channels]]\nbits = 12\n[[channels]]\nbits = 12\n")
                .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(set_path(&mut v, "channels.bits", &toml_value("8")), Ok(2));
        assert_eq!(v["channels"][1]["bits"].as_integer(), Some(8));
        assert_eq!(
            set_path(&mut v, "channels[0].bits", &toml_value("10")),
            Ok(1)
        );
        assert_eq!(v["channels"][0]["bits"].as_integer(), Some(10));
        assert_eq!(v["channels"][1]["bits"].as_integer(), Some(8));
        assert_eq!(
            set_path(&mut v, "chanels.bits", &toml_value("8")),
            Err("no key 'chanels' (the configuration has channels, name)".to_string())
        );
        assert_eq!(
            set_path(&mut v, "channels[5].bits", &toml_value("8")),
            Err("'channels' has 2 elements; there is no [5]".to_string())
        );
        assert_eq!(toml_value("ideal"), toml::Value::String("ideal".into()));
        assert_eq!(toml_value("0.0125"), toml::Value::Float(0.0125));
    }
}
