//! A small element tree over quick-xml that keeps the line and column of
//! every start tag, so that readers of XML written by other tools (the
//! model description, SSP system files) can say where a fault is. Text
//! content is dropped: the schemas we read keep everything in attributes.
//!
//! The document must be well-formed XML 1.0 with namespaces, checked here
//! because quick-xml leaves part of it to its caller: characters XML
//! forbids (NUL and the other C0 controls but tab and line ends), element
//! and attribute names, comments (`--` inside, an unclosed `<!--`), entity
//! references (the five predefined ones and character references only),
//! a raw `<` in an attribute value, prefixes bound by an `xmlns:` in scope,
//! one root element, nothing but white space, comments and processing
//! instructions around it, and an XML declaration only at the very start.
//! A document type declaration is refused: nothing we read has one, and
//! entity declarations are the classic way to make a reader blow up.
//!
//! Resources are bounded: nesting deeper than [`MAX_DEPTH`] is an error
//! (the tree is dropped recursively, so an unbounded depth would overflow
//! the stack), and line and column are tracked incrementally, so that a
//! document is read in time linear in its length.

use std::borrow::Cow;
use std::str::FromStr;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::description::ReadError;

/// The deepest nesting of elements accepted. The FMI and SSP schemas need
/// fewer than ten levels; vendor annotations get the rest.
pub const MAX_DEPTH: usize = 256;

/// An element of the parsed document. Names and attribute values borrow
/// from the document's text wherever they appear in it as they are (a
/// value with a character reference is the one kind that must be owned):
/// a description of a few hundred variables is read with a few hundred
/// allocations, not thousands.
#[derive(Debug)]
pub struct Element<'a> {
    /// Qualified name as written (`ssd:System`).
    pub name: Cow<'a, str>,
    /// The namespace name (URI) its prefix, or the default namespace in
    /// scope, binds; `None` for an element in no namespace.
    pub namespace: Option<Cow<'a, str>>,
    /// Attributes, unescaped, in document order.
    pub attrs: Vec<(Cow<'a, str>, Cow<'a, str>)>,
    /// Child elements.
    pub children: Vec<Element<'a>>,
    /// 1-based line of the start tag.
    pub line: usize,
    /// 1-based column of the start tag.
    pub column: usize,
}

impl<'a> Element<'a> {
    /// An error located at this element.
    pub fn err(&self, message: impl Into<String>) -> ReadError {
        ReadError {
            line: self.line,
            column: self.column,
            message: message.into(),
        }
    }
    /// The attribute `name`, as written.
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| &**v)
    }
    /// The attribute `name`, owned.
    pub fn string(&self, name: &str) -> Option<String> {
        self.attr(name).map(str::to_string)
    }
    /// The attribute `name`, or an error naming the element.
    pub fn required(&self, name: &str) -> Result<String, ReadError> {
        self.string(name).ok_or_else(|| {
            self.err(format!(
                "<{}> lacks the required attribute '{name}'",
                self.name
            ))
        })
    }
    /// The attribute `name` parsed as `T`.
    pub fn parse<T: FromStr>(&self, name: &str) -> Result<Option<T>, ReadError> {
        match self.attr(name) {
            None => Ok(None),
            Some(v) => v.trim().parse().map(Some).map_err(|_| {
                self.err(format!(
                    "attribute {name}=\"{v}\" of <{}> is not a valid value",
                    self.name
                ))
            }),
        }
    }
    /// The attribute `name` as a number (`INF` and `-INF` included).
    pub fn real(&self, name: &str) -> Result<Option<f64>, ReadError> {
        match self.attr(name).map(str::trim) {
            None => Ok(None),
            Some("INF") => Ok(Some(f64::INFINITY)),
            Some("-INF") => Ok(Some(f64::NEG_INFINITY)),
            Some(_) => self.parse(name),
        }
    }
    /// The attribute `name` as a boolean (`true`/`false`/`1`/`0`).
    pub fn boolean(&self, name: &str, default: bool) -> Result<bool, ReadError> {
        match self.attr(name).map(str::trim) {
            None => Ok(default),
            Some("true") | Some("1") => Ok(true),
            Some("false") | Some("0") => Ok(false),
            Some(v) => Err(self.err(format!(
                "attribute {name}=\"{v}\" of <{}> is not a boolean",
                self.name
            ))),
        }
    }
    /// The attribute `name` parsed by its enumeration's `FromStr`.
    pub fn enumerated<T: FromStr<Err = String>>(&self, name: &str) -> Result<Option<T>, ReadError> {
        self.attr(name)
            .map(|v| v.parse::<T>().map_err(|e| self.err(e)))
            .transpose()
    }
    /// The first child named `name`.
    pub fn child(&self, name: &str) -> Option<&Element<'a>> {
        self.children.iter().find(|c| c.name == name)
    }
    /// The local name (without a namespace prefix).
    pub fn local_name(&self) -> &str {
        self.name.rsplit(':').next().unwrap_or(&self.name)
    }

    /// The children whose local name is `name`, whatever their prefix.
    pub fn children_local<'s>(
        &'s self,
        name: &'s str,
    ) -> impl Iterator<Item = &'s Element<'a>> + 's {
        self.children.iter().filter(move |c| c.local_name() == name)
    }

    /// The children named `name`.
    pub fn children_named<'s>(
        &'s self,
        name: &'s str,
    ) -> impl Iterator<Item = &'s Element<'a>> + 's {
        self.children.iter().filter(move |c| c.name == name)
    }
}

/// Line and column (1-based, column in bytes) of byte offsets, walked
/// forward incrementally: the whole document costs one pass.
struct Lines<'a> {
    text: &'a [u8],
    pos: usize,
    line: usize,
    line_start: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            text: text.as_bytes(),
            pos: 0,
            line: 1,
            line_start: 0,
        }
    }

    fn at(&mut self, pos: usize) -> (usize, usize) {
        let pos = pos.min(self.text.len());
        if pos < self.pos {
            // Only an error looks back; start over.
            *self = Lines {
                text: self.text,
                pos: 0,
                line: 1,
                line_start: 0,
            };
        }
        // Counted a chunk at a time (the count vectorises); the last line
        // end found is where the current line starts.
        let chunk = &self.text[self.pos..pos];
        if let Some(last) = chunk.iter().rposition(|&b| b == b'\n') {
            self.line += chunk.iter().filter(|&&b| b == b'\n').count();
            self.line_start = self.pos + last + 1;
        }
        self.pos = pos;
        (self.line, pos - self.line_start + 1)
    }

    fn err(&mut self, pos: usize, message: impl Into<String>) -> ReadError {
        let (line, column) = self.at(pos);
        ReadError {
            line,
            column,
            message: message.into(),
        }
    }
}

/// Whether XML 1.0 allows `c` in a document.
fn allowed_char(c: char) -> bool {
    matches!(c, '\t' | '\n' | '\r' | '\u{20}'..='\u{D7FF}' | '\u{E000}'..='\u{FFFD}' | '\u{10000}'..)
}

fn name_start(c: char) -> bool {
    c.is_ascii_alphabetic() || c == '_' || c == ':' || (!c.is_ascii() && c.is_alphabetic())
}

fn name_char(c: char) -> bool {
    name_start(c)
        || c.is_ascii_digit()
        || c == '-'
        || c == '.'
        || (!c.is_ascii() && (c.is_alphanumeric() || c == '\u{B7}'))
}

/// Whether `name` is an element or attribute name: an XML name with at
/// most one colon, neither first nor last. (Called for every name of the
/// document: the message is built by the caller, only on failure.)
fn valid_name(name: &str) -> bool {
    let bytes = name.as_bytes();
    let Some(&first) = bytes.first() else {
        return false;
    };
    // Nearly every name is ASCII: one pass over its bytes, without
    // decoding characters; any other byte sends the name to the general
    // test.
    let mut colons = 0;
    for &b in bytes {
        match b {
            b'a'..=b'z' | b'A'..=b'Z' | b'0'..=b'9' | b'_' | b'-' | b'.' => {}
            b':' => colons += 1,
            0x80.. => return valid_unicode_name(name),
            _ => return false,
        }
    }
    (first.is_ascii_alphabetic() || first == b'_') && colons <= 1 && bytes[bytes.len() - 1] != b':'
}

/// [`valid_name`] for a name with characters beyond ASCII.
#[cold]
fn valid_unicode_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(name_start)
        && chars.all(name_char)
        && name.bytes().filter(|&b| b == b':').count() <= 1
        && !name.starts_with(':')
        && !name.ends_with(':')
}

/// The first character XML forbids, with its byte offset. ASCII is
/// checked a byte at a time; only a document with other characters is
/// decoded.
fn forbidden_char(text: &str) -> Option<(usize, char)> {
    let bytes = text.as_bytes();
    let ascii_ok = |b: u8| b >= 0x20 || matches!(b, b'\t' | b'\n' | b'\r');
    let first = bytes.iter().position(|&b| !(b < 0x80 && ascii_ok(b)))?;
    text[first..]
        .char_indices()
        .find(|&(_, c)| !allowed_char(c))
        .map(|(i, c)| (first + i, c))
}

/// Namespace declarations in scope: in declaration order (prefix; the
/// default namespace under the prefix ""), per open element how many it
/// added, and per prefix its namespace names, innermost last, so that a
/// lookup costs the same however many declarations are in scope (a list
/// searched per name was quadratic in a document of many declarations).
#[derive(Default)]
struct Scopes<'a> {
    order: Vec<Cow<'a, str>>,
    added: Vec<usize>,
    by_prefix: std::collections::HashMap<Cow<'a, str>, Vec<Cow<'a, str>>>,
}

impl<'a> Scopes<'a> {
    fn bind(&mut self, prefix: Cow<'a, str>, uri: Cow<'a, str>) {
        self.by_prefix.entry(prefix.clone()).or_default().push(uri);
        self.order.push(prefix);
    }

    /// The namespace name bound to `prefix` now, "" included.
    fn innermost(&self, prefix: &str) -> Option<&Cow<'a, str>> {
        if self.order.is_empty() {
            return None;
        }
        self.by_prefix.get(prefix).and_then(|uris| uris.last())
    }

    fn is_bound(&self, prefix: &str) -> bool {
        prefix == "xml" || prefix == "xmlns" || self.innermost(prefix).is_some()
    }

    /// The namespace name of `prefix` ("" for the default namespace);
    /// `None` when unbound, or when the default namespace is undeclared or
    /// undeclared again (`xmlns=""`).
    fn resolve(&self, prefix: &str) -> Option<Cow<'a, str>> {
        self.innermost(prefix)
            .filter(|uri| !uri.is_empty())
            .cloned()
    }
}

fn prefix_of(name: &str) -> Option<&str> {
    // A byte search: names are short, and a char searcher's set-up
    // costs more than the search.
    name.bytes().position(|b| b == b':').map(|i| &name[..i])
}

/// `bytes` as the slice of `text` it is, when it lies inside it on
/// character boundaries (quick-xml hands out slices of the document it
/// reads from a `&str`). The test is on addresses, so no `unsafe` is
/// needed: the slice is re-taken from `text` with its bounds checked.
fn within<'a>(text: &'a str, bytes: &[u8]) -> Option<&'a str> {
    (bytes.as_ptr() as usize)
        .checked_sub(text.as_ptr() as usize)
        .and_then(|start| text.get(start..start.checked_add(bytes.len())?))
        .filter(|s| s.as_ptr() == bytes.as_ptr())
}

/// The text of `bytes` (a name or value of the document), borrowed from
/// `text` wherever it can be, else owned; `None` if it is not UTF-8 (a
/// piece of `text` is UTF-8 already, so only another is validated).
fn text_of<'a>(text: &'a str, bytes: &[u8]) -> Option<Cow<'a, str>> {
    match within(text, bytes) {
        Some(s) => Some(Cow::Borrowed(s)),
        None => std::str::from_utf8(bytes)
            .ok()
            .map(|s| Cow::Owned(s.to_string())),
    }
}

/// The first attribute name given twice, if any: pairwise for the few
/// attributes an element usually has, through a hash set beyond that, so
/// that an element with very many stays linear.
fn repeated_key<'k>(attrs: &'k [(Cow<'_, str>, Cow<'_, str>)]) -> Option<&'k str> {
    if attrs.len() <= 16 {
        return (1..attrs.len())
            .find(|&i| attrs[..i].iter().any(|(k, _)| *k == attrs[i].0))
            .map(|i| &*attrs[i].0);
    }
    let mut seen = std::collections::HashSet::with_capacity(attrs.len());
    attrs.iter().map(|(k, _)| &**k).find(|k| !seen.insert(*k))
}

/// What one start tag's reading reuses from the last: the attribute
/// list is built here and copied out at its exact length.
#[derive(Default)]
struct Scratch<'a> {
    attrs: Vec<(Cow<'a, str>, Cow<'a, str>)>,
}

fn element<'a>(
    text: &'a str,
    lines: &mut Lines,
    scopes: &mut Scopes<'a>,
    scratch: &mut Scratch<'a>,
    reader: &Reader<&[u8]>,
    start: &BytesStart,
    pos: usize,
) -> Result<Element<'a>, ReadError> {
    let (line, column) = lines.at(pos);
    let here = |message: String| ReadError {
        line,
        column,
        message,
    };
    let name = text_of(text, start.name().as_ref())
        .ok_or_else(|| here("an element name is not UTF-8".to_string()))?;
    if !valid_name(&name) {
        return Err(here(format!(
            "the element name '{name}' is not a valid XML name"
        )));
    }
    let attrs = &mut scratch.attrs;
    attrs.clear();
    let mut added = 0;
    // quick-xml's own duplicate check compares each attribute with every
    // one before it (quadratic in one element's attributes: 60 000 of them
    // took seconds); the check below is linear.
    for a in start.attributes().with_checks(false) {
        let a = a.map_err(|e| here(format!("bad attribute in <{name}>: {e}")))?;
        let key = text_of(text, a.key.as_ref())
            .unwrap_or_else(|| Cow::Owned(String::from_utf8_lossy(a.key.as_ref()).into_owned()));
        if !valid_name(&key) {
            return Err(here(format!(
                "the attribute name in <{name}> '{key}' is not a valid XML name"
            )));
        }
        if a.value.contains(&b'<') {
            return Err(here(format!(
                "the value of {key} in <{name}> holds a '<' (write &lt;)"
            )));
        }
        let value = match a
            .decode_and_unescape_value(reader.decoder())
            .map_err(|e| here(format!("bad value of {key} in <{name}>: {e}")))?
        {
            Cow::Borrowed(v) => {
                text_of(text, v.as_bytes()).unwrap_or_else(|| Cow::Owned(v.to_string()))
            }
            Cow::Owned(v) => Cow::Owned(v),
        };
        if let Some(p) = key.strip_prefix("xmlns:") {
            if value.is_empty() {
                return Err(here(format!(
                    "<{name}> binds the prefix '{p}' to an empty namespace name"
                )));
            }
            let prefix = match &key {
                Cow::Borrowed(k) => Cow::Borrowed(&k["xmlns:".len()..]),
                Cow::Owned(_) => Cow::Owned(p.to_string()),
            };
            scopes.bind(prefix, value.clone());
            added += 1;
        } else if key == "xmlns" {
            scopes.bind(Cow::Borrowed(""), value.clone());
            added += 1;
        }
        attrs.push((key, value));
    }
    if let Some(twice) = repeated_key(attrs) {
        return Err(here(format!(
            "<{name}> gives the attribute '{twice}' twice (an attribute appears once per element)"
        )));
    }
    scopes.added.push(added);
    for n in std::iter::once(&*name).chain(attrs.iter().map(|(k, _)| &**k)) {
        if let Some(p) = prefix_of(n) {
            if !scopes.is_bound(p) {
                return Err(here(format!(
                    "the namespace prefix '{p}' of '{n}' is not declared (no xmlns:{p} in scope)"
                )));
            }
        }
    }
    let namespace = scopes.resolve(prefix_of(&name).unwrap_or(""));
    // Copied out at its exact length, the scratch keeping its capacity
    // for the next tag (taking the vector would give both up).
    #[allow(clippy::drain_collect)]
    let attrs = attrs.drain(..).collect();
    Ok(Element {
        attrs,
        name,
        namespace,
        children: Vec::new(),
        line,
        column,
    })
}

/// Leaves an element's namespace scope.
fn close_scope(scopes: &mut Scopes<'_>) {
    for _ in 0..scopes.added.pop().unwrap_or(0) {
        if let Some(prefix) = scopes.order.pop() {
            if let Some(uris) = scopes.by_prefix.get_mut(&*prefix) {
                uris.pop();
            }
        }
    }
}

/// Checks an XML declaration (`<?xml version="1.0" encoding="UTF-8"?>`,
/// given whole) against XML 1.0's production: `version`, then optionally
/// `encoding` and `standalone`, in that order, each after white space,
/// with a quoted value of its own form, and nothing else. (The XML reader
/// takes whatever follows `<?xml` as the declaration.)
fn check_declaration(decl: &[u8]) -> Result<(), String> {
    let decl = decl.strip_prefix("\u{FEFF}".as_bytes()).unwrap_or(decl);
    let inner = decl
        .strip_prefix(b"<?xml")
        .and_then(|d| d.strip_suffix(b"?>"))
        .ok_or("it does not have the form <?xml ... ?>")?;
    let mut rest = inner;
    let mut seen: Vec<&str> = Vec::new();
    const ORDER: [&str; 3] = ["version", "encoding", "standalone"];
    loop {
        let trimmed = rest.trim_ascii_start();
        if trimmed.is_empty() {
            break;
        }
        if trimmed.len() == rest.len() {
            return Err("white space is needed before each pseudo-attribute".into());
        }
        rest = trimmed;
        let name_len = rest
            .iter()
            .position(|b| !b.is_ascii_alphabetic())
            .unwrap_or(rest.len());
        let name = std::str::from_utf8(&rest[..name_len]).unwrap_or("");
        let Some(k) = ORDER.iter().position(|n| *n == name) else {
            return Err(format!(
                "'{}' where version, encoding or standalone belongs",
                String::from_utf8_lossy(&rest[..rest.len().min(12)])
            ));
        };
        if seen
            .iter()
            .any(|s| ORDER.iter().position(|n| n == s) >= Some(k))
        {
            return Err(format!(
                "{name} is out of order or given twice (version, encoding, standalone)"
            ));
        }
        rest = rest[name_len..].trim_ascii_start();
        rest = rest
            .strip_prefix(b"=")
            .ok_or_else(|| format!("{name} has no '='"))?
            .trim_ascii_start();
        let quote = *rest.first().ok_or_else(|| format!("{name} has no value"))?;
        if quote != b'"' && quote != b'\'' {
            return Err(format!("the value of {name} is not quoted"));
        }
        let close = rest[1..]
            .iter()
            .position(|&b| b == quote)
            .ok_or_else(|| format!("the value of {name} is not closed"))?;
        let value = std::str::from_utf8(&rest[1..1 + close]).unwrap_or("\u{FFFD}");
        let ok = match name {
            "version" => value
                .strip_prefix("1.")
                .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit())),
            "encoding" => {
                value
                    .bytes()
                    .next()
                    .is_some_and(|b| b.is_ascii_alphabetic())
                    && value
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b))
            }
            _ => value == "yes" || value == "no",
        };
        if !ok {
            return Err(format!("{name}=\"{value}\" is not a valid {name}"));
        }
        seen.push(name);
        rest = &rest[close + 2..];
    }
    if seen.first() != Some(&"version") {
        return Err("it has no version".into());
    }
    Ok(())
}

/// Parses the XML text into a tree of elements (text content is ignored:
/// the FMI 2.0 schema keeps everything in attributes), refusing any text
/// that is not well-formed (see the module's note) with its line and
/// column.
pub fn parse_tree(text: &str) -> Result<Element<'_>, ReadError> {
    let mut lines = Lines::new(text);
    if let Some((i, c)) = forbidden_char(text) {
        return Err(lines.err(
            i,
            format!("the character U+{:04X} is not allowed in XML", u32::from(c)),
        ));
    }
    let mut reader = Reader::from_str(text);
    reader.config_mut().check_comments = true;
    let mut stack: Vec<Element> = Vec::new();
    let mut scopes = Scopes::default();
    let mut scratch = Scratch::default();
    let mut root = None;
    let mut first = true;
    loop {
        let pos = reader.buffer_position() as usize;
        // The event starts after any whitespace consumed before it. (In
        // bytes: quick-xml's position need not fall on a char boundary,
        // as the fuzzer found with a Cyrillic letter after a bad name.)
        let bytes = text.as_bytes();
        let mut start_pos = pos.min(bytes.len());
        while bytes.get(start_pos).is_some_and(u8::is_ascii_whitespace) {
            start_pos += 1;
        }
        let ev = match reader.read_event() {
            Ok(ev) => ev,
            // Said at the start of the markup that failed (a comment, a
            // tag), which is where a reader looks.
            Err(e) => return Err(lines.err(start_pos, format!("XML error: {e}"))),
        };
        let top = stack.is_empty();
        match &ev {
            Event::Decl(_)
                if !(first
                    && text
                        .get(..pos)
                        .is_some_and(|b| b.trim_start_matches('\u{FEFF}').is_empty())) =>
            {
                return Err(lines.err(
                    start_pos,
                    "an XML declaration is only allowed at the very start of the document",
                ))
            }
            Event::Decl(_) => {
                // The declaration ends at its first `?>` (no value of its
                // pseudo-attributes can hold one).
                let end = text
                    .get(start_pos..)
                    .and_then(|t| t.find("?>"))
                    .map_or(bytes.len(), |k| start_pos + k + 2);
                if let Err(why) = check_declaration(&bytes[start_pos..end]) {
                    return Err(lines.err(start_pos, format!("malformed XML declaration: {why}")));
                }
            }
            Event::DocType(_) => {
                return Err(lines.err(
                    start_pos,
                    "a document type declaration (<!DOCTYPE>) is not accepted",
                ))
            }
            Event::Start(_) | Event::Empty(_) if top && root.is_some() => {
                return Err(lines.err(
                    start_pos,
                    "a second root element (a document has exactly one)",
                ))
            }
            Event::Text(t) if top && !t.iter().all(u8::is_ascii_whitespace) => {
                return Err(lines.err(start_pos, "text outside the root element"))
            }
            Event::CData(_) | Event::GeneralRef(_) if top => {
                return Err(lines.err(start_pos, "text outside the root element"))
            }
            Event::GeneralRef(r) => {
                let known = if r.is_char_ref() {
                    matches!(r.resolve_char_ref(), Ok(Some(c)) if allowed_char(c))
                } else {
                    matches!(&**r, b"lt" | b"gt" | b"amp" | b"apos" | b"quot")
                };
                if !known {
                    return Err(lines.err(
                        start_pos,
                        format!(
                            "unknown or forbidden reference &{};",
                            String::from_utf8_lossy(r.as_ref())
                        ),
                    ));
                }
            }
            _ => {}
        }
        first = false;
        match ev {
            Event::Start(s) => {
                if stack.len() >= MAX_DEPTH {
                    return Err(lines.err(
                        start_pos,
                        format!("elements nest deeper than {MAX_DEPTH} levels"),
                    ));
                }
                stack.push(element(
                    text,
                    &mut lines,
                    &mut scopes,
                    &mut scratch,
                    &reader,
                    &s,
                    start_pos,
                )?);
            }
            Event::Empty(s) => {
                let e = element(
                    text,
                    &mut lines,
                    &mut scopes,
                    &mut scratch,
                    &reader,
                    &s,
                    start_pos,
                )?;
                close_scope(&mut scopes);
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            }
            Event::End(_) => {
                let e = stack
                    .pop()
                    .ok_or_else(|| lines.err(pos, "unbalanced closing tag"))?;
                close_scope(&mut scopes);
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(open.err(format!("<{}> is never closed", open.name)));
    }
    root.ok_or_else(|| ReadError {
        line: 1,
        column: 1,
        message: "the document has no root element".to_string(),
    })
}
