//! The unpack cache's rules, each on real archives in a cache folder of
//! the test's own.

#![allow(clippy::unwrap_used)]

use super::*;

#[test]
fn sizes_read_with_binary_suffixes() {
    assert_eq!(parse_size("123"), Some(123));
    assert_eq!(parse_size("64K"), Some(64 << 10));
    assert_eq!(parse_size("512m"), Some(512 << 20));
    assert_eq!(parse_size("2G"), Some(2 << 30));
    assert_eq!(parse_size("2T"), None);
    assert_eq!(parse_size(""), None);
    assert_eq!(parse_size("99999999999999G"), None);
}

#[test]
fn the_key_names_every_entry_and_a_change_changes_it() {
    let e = |name: &str, crc32| CentralEntry {
        name: name.to_string(),
        crc32,
        size: 10,
        method: 8,
    };
    let a = key_text(
        "linux64",
        &[e("modelDescription.xml", 1), e("binaries/x.so", 2)],
    );
    assert_eq!(
        a,
        "dfc unpack cache 3\nplatform \"linux64\"\n00000001 10 8 \"modelDescription.xml\"\n\
         00000002 10 8 \"binaries/x.so\"\n"
    );
    let b = key_text(
        "linux64",
        &[e("modelDescription.xml", 1), e("binaries/x.so", 3)],
    );
    assert_ne!(fnv1a(a.as_bytes()), fnv1a(b.as_bytes()));
    // The same archive unpacked for another system is another entry: an
    // entry holds one platform's binaries (a Linux entry has no DLL).
    let w = key_text(
        "win64",
        &[e("modelDescription.xml", 1), e("binaries/x.so", 2)],
    );
    assert_ne!(fnv1a(a.as_bytes()), fnv1a(w.as_bytes()));
    // A name cannot forge a line of its own.
    let c = key_text("linux64", &[e("a\"\n00000002 10 8 \"b", 1)]);
    assert_eq!(c.lines().count(), 3);
}

use crate::import::archive::tests::zip_at;
use crate::import::archive::unzip_in;

/// A fresh cache folder (and a folder for archives) of the test's own.
fn scratch(test: &str) -> (PathBuf, PathBuf) {
    let base = std::env::temp_dir().join(format!("dfc-cache-{}-{test}", std::process::id()));
    if base.exists() {
        set_writable(&base, true);
        std::fs::remove_dir_all(&base).unwrap();
    }
    let root = base.join("cache");
    let zips = base.join("zips");
    std::fs::create_dir_all(&zips).unwrap();
    (root, zips)
}

/// The archive most tests use: a description, a binary and a resource.
fn fmu(zips: &Path, name: &str, binary: &[u8]) -> PathBuf {
    let p = zips.join(name);
    zip_at(
        &p,
        &[
            ("modelDescription.xml", b"<fmiModelDescription/>"),
            ("binaries/linux64/m.so", binary),
            ("resources/config.toml", b"gain = 2\n"),
        ],
    );
    p
}

fn cached(u: &Unpacked) -> &Path {
    match u {
        Unpacked::Cached(l) => &l.dir,
        Unpacked::Private(t) => panic!("a private unpack in {}", t.path().display()),
    }
}

fn binary_of(u: &Unpacked) -> Vec<u8> {
    std::fs::read(u.path().join("binaries/linux64/m.so")).unwrap()
}

/// The entry folders and other names in a cache folder, sorted.
fn listing(root: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn inode_and_time(p: &Path) -> (u64, std::time::SystemTime) {
    let m = std::fs::metadata(p).unwrap();
    #[cfg(unix)]
    let ino = std::os::unix::fs::MetadataExt::ino(&m);
    #[cfg(not(unix))]
    let ino = 0;
    (ino, m.modified().unwrap())
}

#[test]
fn a_second_use_is_served_from_the_first_unpack() {
    let (root, zips) = scratch("reuse");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let first = unzip_in(&a, Some(&root)).unwrap();
    let dir = cached(&first).to_path_buf();
    assert_eq!(binary_of(&first), b"binary one");
    let before = inode_and_time(&dir.join("binaries/linux64/m.so"));
    drop(first);
    // A copy of the archive elsewhere is the same content: the same entry.
    let copy = zips.join("copy of a.fmu");
    std::fs::copy(&a, &copy).unwrap();
    let second = unzip_in(&copy, Some(&root)).unwrap();
    assert_eq!(cached(&second), dir);
    assert_eq!(inode_and_time(&dir.join("binaries/linux64/m.so")), before);
    assert_eq!(
        std::fs::read_to_string(second.path().join("resources/config.toml")).unwrap(),
        "gain = 2\n"
    );
    // One entry and its lock; no staging folder stays.
    let name = dir.file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(listing(&root), vec![name.clone(), format!("{name}.lock")]);
}

#[test]
fn a_use_writes_the_time_of_last_use_only_when_it_is_a_minute_old() {
    let (root, zips) = scratch("touch");
    let a = fmu(&zips, "a.fmu", b"binary");
    let first = unzip_in(&a, Some(&root)).unwrap();
    let name = cached(&first)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    drop(first);
    let lock = root.join(format!("{name}.lock"));
    let set = |ago: u64| {
        let when = std::time::SystemTime::now() - std::time::Duration::from_secs(ago);
        let f = std::fs::File::options().write(true).open(&lock).unwrap();
        f.set_modified(when).unwrap();
        when
    };
    let time = || std::fs::metadata(&lock).unwrap().modified().unwrap();
    // Ten seconds ago is recent enough: left as it is.
    let recent = set(10);
    drop(unzip_in(&a, Some(&root)).unwrap());
    assert_eq!(time(), recent);
    // Two hours ago is not: the use is the new time.
    let old = set(7200);
    drop(unzip_in(&a, Some(&root)).unwrap());
    let now = time();
    assert!(
        now > old + std::time::Duration::from_secs(7000),
        "{now:?} {old:?}"
    );
}

#[test]
fn a_changed_archive_gets_an_entry_of_its_own() {
    let (root, zips) = scratch("changed");
    let a = fmu(&zips, "m.fmu", b"binary one");
    let one = unzip_in(&a, Some(&root)).unwrap();
    // The same file name, rebuilt with one byte changed.
    let a = fmu(&zips, "m.fmu", b"binary two");
    let two = unzip_in(&a, Some(&root)).unwrap();
    assert_ne!(cached(&one), cached(&two));
    assert_eq!(binary_of(&one), b"binary one");
    assert_eq!(binary_of(&two), b"binary two");
}

#[test]
fn a_corrupt_entry_is_found_and_unpacked_again() {
    let (root, zips) = scratch("corrupt");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let dir = cached(&unzip_in(&a, Some(&root)).unwrap()).to_path_buf();
    let so = dir.join("binaries/linux64/m.so");
    // What a damage may add, none of which a fresh unpack has.
    let extras = [
        "resources/extra.txt",
        "extra.txt",
        "binaries/win64",
        "resources/cfg.toml",
    ];
    let damages: [(&str, &dyn Fn()); 9] = [
        ("a file rewritten", &|| {
            std::fs::write(&so, b"binary 1ne").unwrap()
        }),
        ("a file truncated", &|| std::fs::write(&so, b"bin").unwrap()),
        ("a file removed", &|| std::fs::remove_file(&so).unwrap()),
        ("a file added", &|| {
            std::fs::write(dir.join("resources/extra.txt"), b"x").unwrap()
        }),
        // The manifest names no file here: only the folder's time tells.
        ("a file added beside the description", &|| {
            std::fs::write(dir.join("extra.txt"), b"x").unwrap()
        }),
        ("a folder added", &|| {
            std::fs::create_dir(dir.join("binaries/win64")).unwrap()
        }),
        ("a file renamed", &|| {
            std::fs::rename(
                dir.join("resources/config.toml"),
                dir.join("resources/cfg.toml"),
            )
            .unwrap()
        }),
        ("the manifest removed", &|| {
            std::fs::remove_file(dir.join(MANIFEST)).unwrap()
        }),
        ("the manifest of another archive", &|| {
            let m = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
            std::fs::write(dir.join(MANIFEST), m.replacen("00", "11", 1)).unwrap()
        }),
    ];
    for (what, damage) in damages {
        set_writable(&dir, true);
        damage();
        let again = unzip_in(&a, Some(&root)).unwrap();
        assert_eq!(cached(&again), dir, "{what}");
        assert_eq!(binary_of(&again), b"binary one", "{what}");
        for extra in extras {
            assert!(!again.path().join(extra).exists(), "{what}: {extra}");
        }
        assert!(
            again.path().join("resources/config.toml").exists(),
            "{what}"
        );
        assert!(
            verify(
                &dir,
                &key_text(
                    crate::import::HOST_PLATFORM.0,
                    &crate::import::archive::central_directory(&a).unwrap()
                )
            ),
            "{what}"
        );
    }
}

#[test]
fn a_corrupt_entry_in_use_is_left_alone_and_the_run_unpacks_privately() {
    let (root, zips) = scratch("in-use");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let held = unzip_in(&a, Some(&root)).unwrap();
    let dir = cached(&held).to_path_buf();
    set_writable(&dir, true);
    std::fs::write(dir.join("resources/config.toml"), b"gain = 3\n").unwrap();
    let other = unzip_in(&a, Some(&root)).unwrap();
    let Unpacked::Private(t) = &other else {
        panic!("served the corrupt entry");
    };
    assert_eq!(
        std::fs::read_to_string(t.path().join("resources/config.toml")).unwrap(),
        "gain = 2\n"
    );
    // Still there for whoever holds it.
    assert_eq!(
        std::fs::read_to_string(dir.join("resources/config.toml")).unwrap(),
        "gain = 3\n"
    );
}

#[test]
fn an_entry_opened_twice_in_a_process_says_so() {
    let (root, zips) = scratch("twice");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let one = unzip_in(&a, Some(&root)).unwrap();
    assert!(!one.shared_in_process());
    let two = unzip_in(&a, Some(&root)).unwrap();
    assert!(one.shared_in_process() && two.shared_in_process());
    drop(two);
    assert!(!one.shared_in_process());
}

#[test]
fn eviction_removes_the_entries_used_longest_ago_but_never_one_in_use() {
    let (root, zips) = scratch("evict");
    let mut dirs = Vec::new();
    let mut held = Vec::new();
    for (k, byte) in [b'a', b'b', b'c', b'd'].into_iter().enumerate() {
        let a = fmu(&zips, &format!("{k}.fmu"), &[byte; 1000]);
        let u = unzip_in(&a, Some(&root)).unwrap();
        dirs.push(cached(&u).to_path_buf());
        // Used k hours ago... in reverse: the first one longest ago.
        let name = dirs[k].file_name().unwrap().to_string_lossy().into_owned();
        let lock = std::fs::File::options()
            .write(true)
            .open(root.join(format!("{name}.lock")))
            .unwrap();
        let when =
            std::time::SystemTime::now() - std::time::Duration::from_secs(3600 * (10 - k as u64));
        lock.set_modified(when).unwrap();
        held.push(u);
    }
    let one = tree_bytes(&dirs[0]);
    // The oldest is in use: it stays, and the next oldest goes instead.
    let oldest = held.remove(0);
    drop(held);
    evict(&root, 3 * one, "");
    let exists: Vec<bool> = dirs.iter().map(|d| d.exists()).collect();
    assert_eq!(exists, [true, false, true, true]);
    drop(oldest);
    evict(&root, 2 * one, "");
    let exists: Vec<bool> = dirs.iter().map(|d| d.exists()).collect();
    assert_eq!(exists, [false, false, true, true]);
    // The entry just made is kept even when it alone is over the bound.
    let keep = dirs[3].file_name().unwrap().to_string_lossy().into_owned();
    evict(&root, 0, &keep);
    let exists: Vec<bool> = dirs.iter().map(|d| d.exists()).collect();
    assert_eq!(exists, [false, false, false, true]);
}

#[test]
fn a_killed_unpack_is_never_used_and_its_leftovers_go() {
    let (root, zips) = scratch("killed");
    std::fs::create_dir_all(&root).unwrap();
    #[cfg(unix)]
    std::fs::set_permissions(&root, std::os::unix::fs::PermissionsExt::from_mode(0o700)).unwrap();
    // What a process killed while extracting leaves: a staging folder
    // with part of the files, its lock file no longer held.
    let staging = root.join("dfc-fmu-999999-0-1");
    std::fs::create_dir_all(staging.join("binaries/linux64")).unwrap();
    std::fs::write(staging.join("binaries/linux64/m.so"), b"bina").unwrap();
    let lock = std::fs::File::create(root.join("dfc-fmu-999999-0-1.lock")).unwrap();
    lock.set_modified(std::time::SystemTime::now() - std::time::Duration::from_secs(60))
        .unwrap();
    drop(lock);
    let a = fmu(&zips, "a.fmu", b"binary one");
    let u = unzip_in(&a, Some(&root)).unwrap();
    assert_eq!(binary_of(&u), b"binary one");
    let name = cached(&u)
        .file_name()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    assert_eq!(listing(&root), vec![name.clone(), format!("{name}.lock")]);
}

#[test]
fn unpacks_at_once_make_one_entry_that_all_use() {
    let (root, zips) = scratch("at-once");
    let a = fmu(&zips, "a.fmu", &[7; 200_000]);
    let barrier = std::sync::Barrier::new(6);
    let dirs: Vec<PathBuf> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..6)
            .map(|_| {
                s.spawn(|| {
                    barrier.wait();
                    let u = unzip_in(&a, Some(&root)).unwrap();
                    assert_eq!(binary_of(&u), vec![7; 200_000]);
                    cached(&u).to_path_buf()
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(dirs.iter().all(|d| d == &dirs[0]));
    let name = dirs[0].file_name().unwrap().to_string_lossy().into_owned();
    assert_eq!(listing(&root), vec![name.clone(), format!("{name}.lock")]);
}

#[test]
fn an_unusable_cache_folder_means_a_private_unpack() {
    let (root, zips) = scratch("unusable");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let private = |r: &Path| {
        let u = unzip_in(&a, Some(r)).unwrap();
        assert!(matches!(u, Unpacked::Private(_)), "{}", r.display());
        assert_eq!(binary_of(&u), b"binary one");
    };
    // A folder that cannot be made, and one that exists but cannot be
    // written (procfs refuses even root).
    private(Path::new("/proc/self/dfc-cache"));
    private(Path::new("/proc/self"));
    // A file where the folder should be.
    let file = zips.join("a file");
    std::fs::write(&file, b"").unwrap();
    private(&file);
    // A folder that others may write to.
    std::fs::create_dir_all(&root).unwrap();
    std::fs::set_permissions(&root, std::os::unix::fs::PermissionsExt::from_mode(0o777)).unwrap();
    private(&root);
    // A folder of another user's: made so when we may (as root), else
    // one that is not ours already.
    let theirs = zips.join("theirs");
    std::fs::create_dir_all(&theirs).unwrap();
    let c = std::ffi::CString::new(theirs.to_string_lossy().as_bytes()).unwrap();
    // SAFETY: a NUL-terminated path that lives across the call.
    let given = unsafe { libc::chown(c.as_ptr(), 65534, 65534) } == 0;
    private(if given { &theirs } else { Path::new("/") });
}

#[test]
fn an_archive_refused_privately_is_refused_the_same_way_with_the_cache() {
    let (root, zips) = scratch("refused");
    let bad = zips.join("bad.fmu");
    zip_at(
        &bad,
        &[("modelDescription.xml", b"x"), ("../outside.txt", b"y")],
    );
    let without = unzip_in(&bad, None).err().unwrap().to_string();
    let with = unzip_in(&bad, Some(&root)).err().unwrap().to_string();
    assert_eq!(with, without);
    assert!(with.ends_with("entry '../outside.txt': the name leads outside the archive's folder (absolute or with '..')"), "{with}");
    // Nothing of it stays in the cache.
    assert_eq!(
        listing(&root)
            .iter()
            .filter(|n| !n.ends_with(".lock"))
            .count(),
        0
    );
}

#[test]
fn a_manifest_path_is_one_field_and_reads_back_as_written() {
    for rel in [
        "",
        "a",
        "binaries/linux64/m.so",
        "a b/c%d",
        "t\tab\nline",
        "Zürich/ü.txt",
    ] {
        let field = escape(rel);
        assert!(!field.contains([' ', '\n', '\t']), "{field}");
        assert_eq!(unescape(&field).as_deref(), Some(rel), "{field}");
    }
    assert_eq!(escape("a b/%"), "a%20b/%25");
    // What escape never writes is refused, not guessed.
    for bad in ["%", "%2", "%zz", "%FF"] {
        assert_eq!(unescape(bad), None, "{bad}");
    }
}

#[test]
fn a_manifest_with_a_line_changed_or_none_is_corrupt() {
    let (root, zips) = scratch("manifest-lines");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let dir = cached(&unzip_in(&a, Some(&root)).unwrap()).to_path_buf();
    let key = key_text(
        crate::import::HOST_PLATFORM.0,
        &crate::import::archive::central_directory(&a).unwrap(),
    );
    assert!(verify(&dir, &key));
    let manifest = std::fs::read_to_string(dir.join(MANIFEST)).unwrap();
    // Every folder and file is listed, the entry's own folder too.
    let files = manifest.strip_prefix(key.as_str()).unwrap();
    let paths: Vec<&str> = files
        .lines()
        .skip(1)
        .map(|l| l.rsplit(' ').next().unwrap())
        .collect();
    for p in [
        ".",
        "binaries",
        "binaries/linux64",
        "binaries/linux64/m.so",
        "modelDescription.xml",
    ] {
        assert!(paths.contains(&p), "{p} in {files}");
    }
    set_writable(&dir, true);
    let write = |text: &str| std::fs::write(dir.join(MANIFEST), text).unwrap();
    // A size, a time, an inode changed; a path moved; no line at all.
    let first_file = files
        .lines()
        .find(|l| l.ends_with(" binaries/linux64/m.so"))
        .unwrap();
    let fields: Vec<&str> = first_file.split(' ').collect();
    for (i, what) in [(1, "size"), (2, "time"), (3, "inode")] {
        let mut changed = fields.clone();
        let bumped = format!("{}1", fields[i]);
        changed[i] = &bumped;
        write(&manifest.replace(first_file, &changed.join(" ")));
        assert!(!verify(&dir, &key), "{what}");
    }
    let elsewhere = first_file.replacen(" binaries/", " binaries/x", 1);
    write(&manifest.replace(first_file, &elsewhere));
    assert!(
        !verify(&dir, &key),
        "a file where there is none: {elsewhere}"
    );
    write(&format!("{key}files\n"));
    assert!(!verify(&dir, &key), "an empty listing");
    write(&manifest);
    assert!(verify(&dir, &key), "the manifest as written");
}

#[test]
fn a_key_line_of_the_longest_fields_fits_the_manifest_bound() {
    // The manifest's bound allows a kilobyte an entry for the key's line
    // and the tree's: a name of 400 bytes with the widest numbers fits.
    let e = CentralEntry {
        name: "n".repeat(400),
        crc32: u32::MAX,
        size: u64::MAX,
        method: u16::MAX,
    };
    let head = key_text("linux64", &[]).len();
    let line = key_text("linux64", &[e]).len() - head;
    assert!(2 * line < 1024, "{line}");
}

/// A description as a run would have read it from an entry.
fn some_description(name: &str) -> fmi2::ModelDescription {
    fmi2::ModelDescription {
        fmi_version: "2.0".into(),
        model_name: name.into(),
        guid: "{g}".into(),
        sampling: vec![fmi2::description::Sampling {
            period: 0.0125,
            offset: -0.0,
        }],
        ..Default::default()
    }
}

#[test]
fn a_kept_description_serves_the_next_use_of_its_entry_only() {
    let (root, zips) = scratch("kept");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let b = fmu(&zips, "b.fmu", b"binary two");
    let one = unzip_in(&a, Some(&root)).unwrap();
    assert_eq!(one.kept_description(), None, "nothing kept yet");
    let d = some_description("a");
    one.keep_description(&d);
    let desc = kept::path_of(cached(&one));
    assert!(desc.is_file(), "beside the entry: {}", desc.display());
    assert!(!cached(&one).join("desc").exists(), "not inside it");
    let again = unzip_in(&a, Some(&root)).unwrap();
    assert_eq!(again.kept_description(), Some(d.clone()));
    // Another archive's entry has nothing kept, even with a's file copied
    // over: the file names the key of the entry it was read from.
    let other = unzip_in(&b, Some(&root)).unwrap();
    assert_eq!(other.kept_description(), None);
    std::fs::copy(&desc, kept::path_of(cached(&other))).unwrap();
    assert_eq!(
        other.kept_description(),
        None,
        "a's description for b's entry"
    );
    // A private unpack keeps nothing and finds nothing.
    let private = unzip_in(&a, None).unwrap();
    private.keep_description(&d);
    assert_eq!(private.kept_description(), None);
    // No staging folder is left behind by keeping.
    assert!(
        listing(&root).iter().all(|n| !n.starts_with("dfc-fmu-")),
        "{:?}",
        listing(&root)
    );
}

#[test]
fn a_damaged_or_foreign_kept_description_is_not_used_and_is_written_again() {
    let (root, zips) = scratch("kept-damaged");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let u = unzip_in(&a, Some(&root)).unwrap();
    let d = some_description("a");
    u.keep_description(&d);
    let desc = kept::path_of(cached(&u));
    let good = std::fs::read(&desc).unwrap();
    let text = String::from_utf8_lossy(&good).into_owned();
    let build_line = text.lines().nth(1).unwrap().to_string();
    let damages: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("cut short", good[..good.len() - 3].to_vec()),
        ("one byte changed", {
            let mut b = good.clone();
            let last = b.len() - 1;
            b[last] ^= 0x10;
            b
        }),
        (
            "another build's",
            text.replacen(&build_line, "0123456789abcdef", 1)
                .into_bytes(),
        ),
        ("not ours at all", b"<fmiModelDescription/>".to_vec()),
    ];
    for (what, bytes) in damages {
        std::fs::write(&desc, &bytes).unwrap();
        assert_eq!(u.kept_description(), None, "{what}");
        // What a run does then: read the XML, and keep what it read.
        u.keep_description(&d);
        assert_eq!(
            u.kept_description(),
            Some(d.clone()),
            "{what}: written again"
        );
    }
}

#[test]
fn a_kept_description_goes_with_its_entry() {
    let (root, zips) = scratch("kept-removed");
    let a = fmu(&zips, "a.fmu", b"binary one");
    let dir = {
        let u = unzip_in(&a, Some(&root)).unwrap();
        u.keep_description(&some_description("a"));
        cached(&u).to_path_buf()
    };
    let desc = kept::path_of(&dir);
    assert!(desc.exists());
    let name = dir.file_name().unwrap().to_string_lossy().into_owned();
    assert!(remove_entry(&dir, &root.join(format!("{name}.lock"))));
    assert!(!dir.exists() && !desc.exists());
}
