//! Multi-platform FMUs and SSPs from packagings made on several machines.
//!
//! Each machine (a Linux, a Windows and a macOS runner, say) packages the
//! same FMUs from the same sources with the binaries it can build, and
//! hands over its output folder. [`merge`] takes those folders and writes
//! each archive once with every platform's binaries: everything that is
//! not a binary (modelDescription.xml, resources, documentation, an SSP's
//! SystemStructure.ssd) must be byte for byte the same in every folder,
//! since a description that differs means the binaries were built from
//! different models, and a binary given by two folders must be the same
//! too. An SSP's nested FMUs are merged the same way, so the system
//! carries every platform as well. Nothing is written unless every archive
//! merges.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::PackageError;

/// One archive's entries, in its own order.
type Entries = Vec<(String, Vec<u8>)>;

/// Merges the `.fmu` and `.ssp` files of `dirs` (each one machine's
/// packaging) into `out`; returns the archives written.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<PathBuf>, PackageError> {
    let Some(first) = dirs.first() else {
        return Err(PackageError::Config(
            "--merge needs at least one folder of packaged FMUs".into(),
        ));
    };
    let listed: Vec<Vec<String>> = dirs
        .iter()
        .map(|d| archives_in(d))
        .collect::<Result<_, _>>()?;
    if listed[0].is_empty() {
        return Err(PackageError::Config(format!(
            "{}: no .fmu or .ssp file to merge",
            first.display()
        )));
    }
    for (dir, names) in dirs.iter().zip(&listed).skip(1) {
        if let Some(missing) = listed[0].iter().find(|n| !names.contains(n)) {
            return Err(PackageError::Config(format!(
                "{} lacks {missing}, which {} has",
                dir.display(),
                first.display()
            )));
        }
        if let Some(extra) = names.iter().find(|n| !listed[0].contains(n)) {
            return Err(PackageError::Config(format!(
                "{} has {extra}, which {} lacks",
                dir.display(),
                first.display()
            )));
        }
    }
    // Every archive is merged in memory before any is written.
    let mut merged = Vec::new();
    for name in &listed[0] {
        let parts: Vec<(String, Entries)> = dirs
            .iter()
            .map(|d| {
                let path = d.join(name);
                read_entries(&path).map(|e| (path.display().to_string(), e))
            })
            .collect::<Result<_, _>>()?;
        merged.push((name.clone(), merge_archives(name, &parts)?));
    }
    let mut written = Vec::new();
    for (name, entries) in merged {
        let path = out.join(&name);
        crate::write_archive(&path, |add| {
            for (entry, bytes) in &entries {
                add(entry, bytes)?;
            }
            Ok(())
        })?;
        written.push(path);
    }
    Ok(written)
}

/// The `.fmu` and `.ssp` file names in `dir`, sorted.
fn archives_in(dir: &Path) -> Result<Vec<String>, PackageError> {
    let read = std::fs::read_dir(dir).map_err(|source| PackageError::Io {
        what: format!("reading the folder {}", dir.display()),
        source,
    })?;
    let mut names: Vec<String> = read
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_file())
        .filter_map(|e| e.file_name().to_str().map(str::to_string))
        .filter(|n| n.ends_with(".fmu") || n.ends_with(".ssp"))
        .collect();
    names.sort();
    Ok(names)
}

/// Every entry of the archive at `path`, within the limits of
/// [`fmi2::limits`] (counted while inflating).
fn read_entries(path: &Path) -> Result<Entries, PackageError> {
    let file = std::fs::File::open(path).map_err(|source| PackageError::Io {
        what: format!("opening {}", path.display()),
        source,
    })?;
    read_zip(std::io::BufReader::new(file), &path.display().to_string())
}

fn read_zip<R: Read + std::io::Seek>(reader: R, what: &str) -> Result<Entries, PackageError> {
    let bad = |reason: String| PackageError::Config(format!("{what}: {reason}"));
    let mut zip =
        zip::ZipArchive::new(reader).map_err(|e| bad(format!("not a zip archive: {e}")))?;
    if zip.len() > fmi2::limits::MAX_ARCHIVE_ENTRIES {
        return Err(bad(format!(
            "{} entries is more than the limit of {}",
            zip.len(),
            fmi2::limits::MAX_ARCHIVE_ENTRIES
        )));
    }
    let mut out = Vec::with_capacity(zip.len());
    let mut total = 0u64;
    for i in 0..zip.len() {
        let entry = zip
            .by_index(i)
            .map_err(|e| bad(format!("entry {i}: {e}")))?;
        if entry.is_dir() {
            continue;
        }
        let name = entry.name().to_string();
        let mut bytes = Vec::new();
        entry
            .take(fmi2::limits::MAX_ENTRY_BYTES + 1)
            .read_to_end(&mut bytes)
            .map_err(|e| bad(format!("{name}: {e}")))?;
        total += bytes.len() as u64;
        if bytes.len() as u64 > fmi2::limits::MAX_ENTRY_BYTES
            || total > fmi2::limits::MAX_ARCHIVE_BYTES
        {
            return Err(bad(format!(
                "{name} inflates past the limit of {}",
                fmi2::limits::bytes(fmi2::limits::MAX_ENTRY_BYTES)
            )));
        }
        if out.iter().any(|(n, _)| *n == name) {
            return Err(bad(format!("{name} is in the archive twice")));
        }
        out.push((name, bytes));
    }
    Ok(out)
}

/// The GUID a description declares, for the error that says two differ.
fn guid_of(xml: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(xml).ok()?;
    let at = text.find("guid=\"")? + 6;
    let end = text[at..].find('"')?;
    Some(text[at..at + end].to_string())
}

/// Merges one archive given by several folders (`parts`: where each copy
/// is, and its entries): `name` for messages.
fn merge_archives(name: &str, parts: &[(String, Entries)]) -> Result<Entries, PackageError> {
    let (first_path, first) = &parts[0];
    let mut binaries: BTreeMap<String, (Vec<u8>, &str)> = BTreeMap::new();
    let mut others: Entries = Vec::new();
    let is_binary = |n: &str| n.starts_with("binaries/");
    for (path, entries) in parts {
        for (entry, bytes) in entries.iter().filter(|(n, _)| is_binary(n)) {
            match binaries.get(entry) {
                Some((seen, seen_in)) if seen != bytes => {
                    return Err(PackageError::Config(format!(
                        "{name}: {entry} differs between {seen_in} and {path} (the same platform built twice, differently)"
                    )));
                }
                Some(_) => {}
                None => {
                    binaries.insert(entry.clone(), (bytes.clone(), path));
                }
            }
        }
    }
    for (entry, bytes) in first.iter().filter(|(n, _)| !is_binary(n)) {
        let mut copies = vec![(first_path.as_str(), bytes)];
        for (path, entries) in &parts[1..] {
            let Some((_, b)) = entries.iter().find(|(n, _)| n == entry) else {
                return Err(PackageError::Config(format!(
                    "{name}: {path} lacks {entry}, which {first_path} has"
                )));
            };
            copies.push((path.as_str(), b));
        }
        if entry.ends_with(".fmu") {
            // A nested FMU of an SSP: merged in its turn.
            let nested: Vec<(String, Entries)> = copies
                .iter()
                .map(|(p, b)| {
                    let what = format!("{p}:{entry}");
                    read_zip(std::io::Cursor::new(b.as_slice()), &what).map(|e| (what, e))
                })
                .collect::<Result<_, _>>()?;
            let merged = merge_archives(&format!("{name}:{entry}"), &nested)?;
            others.push((entry.clone(), zip_bytes(&merged)?));
            continue;
        }
        for (path, b) in &copies[1..] {
            if *b != bytes {
                let mut why = String::new();
                if entry == "modelDescription.xml" {
                    if let (Some(a), Some(g)) = (guid_of(bytes), guid_of(b)) {
                        why = if a == g {
                            format!(" (the GUIDs are equal, {a}: the texts differ)")
                        } else {
                            format!(" (GUID {a} against {g}: built from different models)")
                        };
                    }
                }
                return Err(PackageError::Config(format!(
                    "{name}: {entry} differs between {first_path} and {path}{why}"
                )));
            }
        }
        others.push((entry.clone(), bytes.clone()));
    }
    for (path, entries) in &parts[1..] {
        if let Some((extra, _)) = entries
            .iter()
            .find(|(n, _)| !is_binary(n) && !first.iter().any(|(f, _)| f == n))
        {
            return Err(PackageError::Config(format!(
                "{name}: {path} has {extra}, which {first_path} lacks"
            )));
        }
    }
    // The description first, as packaging writes it, then the binaries by
    // platform, then the rest in the first archive's order.
    let mut out: Entries = Vec::new();
    let (head, rest): (Entries, Entries) = others
        .into_iter()
        .partition(|(n, _)| n == "modelDescription.xml");
    out.extend(head);
    let rank = |entry: &str| {
        crate::Platform::ALL
            .iter()
            .position(|p| entry.starts_with(&format!("binaries/{}/", p.folder())))
            .unwrap_or(usize::MAX)
    };
    let mut bins: Vec<(String, Vec<u8>)> = binaries.into_iter().map(|(n, (b, _))| (n, b)).collect();
    bins.sort_by(|a, b| (rank(&a.0), &a.0).cmp(&(rank(&b.0), &b.0)));
    out.extend(bins);
    out.extend(rest);
    Ok(out)
}

/// A zip archive of `entries` in memory (a nested FMU).
fn zip_bytes(entries: &Entries) -> Result<Vec<u8>, PackageError> {
    use std::io::Write;
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let zerr = |source| PackageError::Zip {
        what: "a nested FMU".into(),
        source,
    };
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), opts).map_err(zerr)?;
        zip.write_all(bytes).map_err(|source| PackageError::Io {
            what: format!("writing {name} into a nested FMU"),
            source,
        })?;
    }
    Ok(zip.finish().map_err(zerr)?.into_inner())
}
