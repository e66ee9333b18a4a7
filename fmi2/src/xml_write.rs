//! Writing XML attribute lists, for the modelDescription.xml writers of
//! both standards (this crate's, and the FMI 3.0 one in `fmi3`): values
//! escaped and numbers written to read back bit for bit, appended in place
//! (the FMUs write their description at every instantiation to check the
//! GUID, so the writer allocates once per element, not per attribute).

use std::fmt::Write as _;

/// Whether a byte must be escaped in an attribute value.
pub fn special(b: u8) -> bool {
    matches!(b, b'&' | b'<' | b'>' | b'"' | b'\n' | b'\t' | b'\r')
}

/// Appends `s` escaped for an attribute value. Most values need no
/// escaping and are copied whole.
pub fn escape_into(out: &mut String, s: &str) {
    if !s.bytes().any(special) {
        out.push_str(s);
        return;
    }
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' => out.push_str("&#10;"),
            '\t' => out.push_str("&#9;"),
            '\r' => out.push_str("&#13;"),
            c => out.push(c),
        }
    }
}

/// Appends a double so that it parses back to the same bits.
pub fn real_into(out: &mut String, v: f64) {
    if v.is_finite() {
        let _ = write!(out, "{v:?}");
    } else if v.is_nan() {
        out.push_str("NaN");
    } else if v > 0.0 {
        out.push_str("INF");
    } else {
        out.push_str("-INF");
    }
}

/// Builds one element's attribute list, writing each value in place
/// (the GUID is a hash of this text, computed at every instantiation, so
/// the writer allocates once per element, not once per attribute).
pub struct Attrs(pub String);

impl Default for Attrs {
    fn default() -> Self {
        Attrs::new()
    }
}

impl Attrs {
    /// An empty list.
    pub fn new() -> Self {
        Attrs(String::with_capacity(128))
    }
    /// Writes ` name="` + what `value` appends + `"`.
    pub fn with(mut self, name: &str, value: impl FnOnce(&mut String)) -> Self {
        self.0.push(' ');
        self.0.push_str(name);
        self.0.push_str("=\"");
        value(&mut self.0);
        self.0.push('"');
        self
    }
    /// A string value, escaped.
    pub fn s(self, name: &str, v: &str) -> Self {
        self.with(name, |out| escape_into(out, v))
    }
    /// A string value when there is one.
    pub fn opt(self, name: &str, v: &Option<String>) -> Self {
        match v {
            Some(v) => self.s(name, v),
            None => self,
        }
    }
    /// A double when there is one.
    pub fn f(self, name: &str, v: Option<f64>) -> Self {
        match v {
            Some(v) => self.with(name, |out| real_into(out, v)),
            None => self,
        }
    }
    /// Anything displayable when there is one (escaped if need be).
    pub fn i<T: std::fmt::Display>(self, name: &str, v: Option<T>) -> Self {
        match v {
            Some(v) => self.with(name, |out| {
                let at = out.len();
                let _ = write!(out, "{v}");
                if out.as_bytes()[at..].iter().any(|&b| special(b)) {
                    let raw = out.split_off(at);
                    escape_into(out, &raw);
                }
            }),
            None => self,
        }
    }
    /// A boolean written only when it differs from the schema default.
    pub fn b(self, name: &str, v: bool, default: bool) -> Self {
        if v == default {
            self
        } else {
            self.s(name, if v { "true" } else { "false" })
        }
    }
}

/// Appends value references or indices separated by spaces.
pub fn indices_into(out: &mut String, v: &[u32]) {
    for (k, i) in v.iter().enumerate() {
        if k > 0 {
            out.push(' ');
        }
        let _ = write!(out, "{i}");
    }
}
