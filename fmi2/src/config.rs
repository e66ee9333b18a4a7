//! Helpers every configuration-driven FMU shares: the error that names the
//! file, the key and the reason, matrix parsing from TOML rows, and name
//! checks.

use thiserror::Error;

/// A configuration problem: which file, which key, and why.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{file}: {key}: {reason}")]
pub struct ConfigError {
    /// The configuration file (or `<defaults>`).
    pub file: String,
    /// The key at fault, e.g. `B` or `inputs[1].name`.
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

impl ConfigError {
    /// Builds an error.
    pub fn new(file: &str, key: &str, reason: impl Into<String>) -> Self {
        ConfigError {
            file: file.to_string(),
            key: key.to_string(),
            reason: reason.into(),
        }
    }
}

/// One named signal of a configuration file: a state, an input, an output
/// or a measurement.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Signal {
    /// Variable name.
    pub name: String,
    /// Unit, e.g. `rad/s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unit: Option<String>,
    /// Display unit, e.g. `deg` for `rad`: a catalogue unit of the same
    /// dimension (see [`crate::units`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub display_unit: Option<String>,
    /// The unit's definition, for a unit the catalogue lacks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_unit: Option<crate::units::BaseUnitSpec>,
    /// What it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
}

impl Signal {
    /// This signal's unit use, under `key` (e.g. `inputs[0]`).
    pub fn unit_use(&self, key: String) -> crate::units::Use<'_> {
        crate::units::Use::new(key, &self.unit, &self.display_unit, &self.base_unit)
    }
}

/// Checks a matrix given as rows: exactly `r x c`, every entry finite.
/// Returns the entries row by row. Entry keys in errors are 1-based,
/// `key[i][j]`.
pub fn matrix_rows(
    file: &str,
    key: &str,
    rows: &[Vec<f64>],
    r: usize,
    c: usize,
    shape: &str,
) -> Result<Vec<f64>, ConfigError> {
    let got_cols = rows.first().map_or(0, Vec::len);
    if rows.len() != r || rows.iter().any(|row| row.len() != c) {
        let ragged = rows.iter().any(|row| row.len() != got_cols);
        return Err(ConfigError::new(
            file,
            key,
            if ragged {
                format!("must be {r}x{c} ({shape}), but its rows have different lengths")
            } else {
                format!(
                    "must be {r}x{c} ({shape}), but is {}x{got_cols}",
                    rows.len()
                )
            },
        ));
    }
    for (i, row) in rows.iter().enumerate() {
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(ConfigError::new(
                file,
                &format!("{key}[{}][{}]", i + 1, j + 1),
                format!("is not a finite number ({})", row[j]),
            ));
        }
    }
    Ok(rows.iter().flatten().copied().collect())
}

/// Whether `s` is a C identifier (letters, digits, underscores, not
/// starting with a digit): model identifiers and our variable names.
pub fn is_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Checks a model name usable as an FMI model identifier.
pub fn check_model_name(file: &str, name: &str) -> Result<(), ConfigError> {
    if is_identifier(name) {
        Ok(())
    } else {
        Err(ConfigError::new(file, "name", format!("'{name}' must be a C identifier (letters, digits, underscores; not starting with a digit), as it names the FMU binary")))
    }
}

/// Checks the lengths of a config's lists (`("states", 4)`) against
/// [`crate::limits::MAX_SIGNALS`], before anything is built from them.
pub fn check_lists(file: &str, lists: &[(&str, usize)]) -> Result<(), ConfigError> {
    for &(key, len) in lists {
        crate::limits::check_len(len, crate::limits::MAX_SIGNALS)
            .map_err(|reason| ConfigError::new(file, key, reason))?;
    }
    Ok(())
}

/// Parses TOML text strictly (the types deny unknown keys); `file` names
/// the source in errors, which carry the line. A text longer than
/// [`crate::limits::MAX_CONFIG_BYTES`] is refused before it is parsed.
pub fn parse<T: serde::de::DeserializeOwned>(file: &str, text: &str) -> Result<T, ConfigError> {
    let limit = crate::limits::MAX_CONFIG_BYTES;
    if text.len() > limit {
        return Err(ConfigError::new(
            file,
            "(file)",
            format!(
                "is longer than the limit of {} for a config file",
                crate::limits::bytes(limit as u64)
            ),
        ));
    }
    toml::from_str(text).map_err(|e| {
        let key = e.span().map(|s| {
            format!(
                "line {}",
                text[..s.start.min(text.len())].matches('\n').count() + 1
            )
        });
        // The TOML parser names no key in this one; its span does.
        let mut reason = e.message().to_string();
        if reason == "duplicate key" {
            if let Some(name) = e.span().and_then(|s| text.get(s)) {
                reason = format!(
                    "duplicate key '{}' (a key is given once per table)",
                    name.trim()
                );
            }
        }
        ConfigError::new(file, key.as_deref().unwrap_or("(document)"), reason)
    })
}

/// Reads and parses a configuration file.
pub fn read<T: serde::de::DeserializeOwned>(path: &std::path::Path) -> Result<T, ConfigError> {
    let file = path.display().to_string();
    // Read at most one byte past the limit: a huge file is refused without
    // being read whole.
    let limit = crate::limits::MAX_CONFIG_BYTES as u64;
    let cannot =
        |e: std::io::Error| ConfigError::new(&file, "(file)", format!("cannot be read: {e}"));
    let f = std::fs::File::open(path).map_err(cannot)?;
    // Room for the whole file, so that it is read in one call.
    let size = f.metadata().map_or(0, |m| m.len()).min(limit + 1);
    let mut text = String::with_capacity(size as usize + 1);
    std::io::Read::read_to_string(&mut std::io::Read::take(f, limit + 1), &mut text)
        .map_err(cannot)?;
    parse(&file, &text)
}

/// A configuration as TOML text (what an FMU ships in resources/).
pub fn write<T: serde::Serialize>(config: &T) -> String {
    toml::to_string(config).unwrap_or_default()
}
