//! The sizes the readers and the FMUs accept, in one place.
//!
//! Every size that comes from outside (a config file, a modelDescription,
//! an archive, an input table, a master's step) is checked against one of
//! these before anything of that size is allocated or looped over, and a
//! size beyond its limit is an error naming the key and the limit. An FMU
//! must never abort its host: an allocation the machine cannot honour is
//! an abort in Rust, so the check has to come first.
//!
//! The limits are far above what the flight-control models need (the F-4E
//! has 4 states, 2 inputs, 2 groups, a delay of 0 or 1 frame) and far
//! below what would exhaust a workstation: the largest products they allow
//! (a controller's delay line, `MAX_DELAY_FRAMES x MAX_SIGNALS` values) are
//! tens of megabytes.

/// Bytes of one configuration file (`resources/config.toml`).
pub const MAX_CONFIG_BYTES: usize = 4 << 20;

/// Entries of one list in a config: states, inputs, outputs, measurements,
/// commands, converter channels, stimulus signals.
pub const MAX_SIGNALS: usize = 1000;

/// Groups (update rates) of a multirate law.
pub const MAX_GROUPS: usize = 100;

/// A group's computational delay, in base frames.
pub const MAX_DELAY_FRAMES: u32 = 1000;

/// Rows of a table (a stimulus table, an input table of `dfc simulate`).
pub const MAX_TABLE_ROWS: usize = 1_000_000;

/// Bytes of an XML file read from an archive or a folder
/// (modelDescription.xml, SystemStructure.ssd, an .ssv).
pub const MAX_XML_BYTES: u64 = 256 << 20;

/// Variables of one modelDescription.
pub const MAX_VARIABLES: usize = 1_000_000;

/// Entries of one archive (`.fmu`, `.ssp`).
pub const MAX_ARCHIVE_ENTRIES: usize = 100_000;

/// Bytes of one archive entry once inflated (what a reader writes to disk
/// is counted while it inflates, whatever the entry's header claims).
pub const MAX_ENTRY_BYTES: u64 = 2 << 30;

/// Bytes of all of an archive's entries once inflated.
pub const MAX_ARCHIVE_BYTES: u64 = 8 << 30;

/// Communication steps of one run, unless the user raises it.
pub const DEFAULT_MAX_STEPS: u64 = 100_000_000;

/// Cases of one sweep study (each is listed before the first runs).
pub const MAX_SWEEP_CASES: usize = 10_000_000;

/// `n` as a short size for messages: `4 MiB`, `2 GiB`, `1000`.
pub fn bytes(n: u64) -> String {
    match n {
        n if n >= 1 << 30 && n % (1 << 30) == 0 => format!("{} GiB", n >> 30),
        n if n >= 1 << 20 && n % (1 << 20) == 0 => format!("{} MiB", n >> 20),
        n => format!("{n} bytes"),
    }
}

/// Checks a list's length against `limit`: the error text for its key.
pub fn check_len(len: usize, limit: usize) -> Result<(), String> {
    if len > limit {
        Err(format!("{len} entries is more than the limit of {limit}"))
    } else {
        Ok(())
    }
}
