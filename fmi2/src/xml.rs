//! A small element tree over quick-xml that keeps the line and column of
//! every start tag, so that readers of XML written by other tools (the
//! model description, SSP system files) can say where a fault is. Text
//! content is dropped: the schemas we read keep everything in attributes.

use std::str::FromStr;

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use crate::description::ReadError;

/// An element of the parsed document.
#[derive(Debug)]
pub struct Element {
    /// Qualified name as written (`ssd:System`).
    pub name: String,
    /// Attributes, unescaped, in document order.
    pub attrs: Vec<(String, String)>,
    /// Child elements.
    pub children: Vec<Element>,
    /// 1-based line of the start tag.
    pub line: usize,
    /// 1-based column of the start tag.
    pub column: usize,
}

impl Element {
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
            .map(|(_, v)| v.as_str())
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
    pub fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }
    /// The local name (without a namespace prefix).
    pub fn local_name(&self) -> &str {
        self.name.rsplit(':').next().unwrap_or(&self.name)
    }

    /// The children whose local name is `name`, whatever their prefix.
    pub fn children_local<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.local_name() == name)
    }

    /// The children named `name`.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..pos.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let column = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, column)
}

fn element(
    text: &str,
    reader: &Reader<&[u8]>,
    start: &BytesStart,
    pos: usize,
) -> Result<Element, ReadError> {
    let (line, column) = line_col(text, pos);
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in start.attributes() {
        let a = a.map_err(|e| ReadError {
            line,
            column,
            message: format!("bad attribute in <{name}>: {e}"),
        })?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .decode_and_unescape_value(reader.decoder())
            .map_err(|e| ReadError {
                line,
                column,
                message: format!("bad value of {key} in <{name}>: {e}"),
            })?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element {
        name,
        attrs,
        children: Vec::new(),
        line,
        column,
    })
}

/// Parses the XML text into a tree of elements (text content is ignored:
/// the FMI 2.0 schema keeps everything in attributes).
pub fn parse_tree(text: &str) -> Result<Element, ReadError> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Element> = Vec::new();
    let mut root = None;
    loop {
        let pos = reader.buffer_position() as usize;
        let ev = reader.read_event().map_err(|e| {
            let (line, column) = line_col(text, reader.error_position() as usize);
            ReadError {
                line,
                column,
                message: format!("XML error: {e}"),
            }
        })?;
        // The event starts after any whitespace consumed before it.
        let start_pos = pos + text[pos.min(text.len())..].len()
            - text[pos.min(text.len())..].trim_start().len();
        match ev {
            Event::Start(s) => stack.push(element(text, &reader, &s, start_pos)?),
            Event::Empty(s) => {
                let e = element(text, &reader, &s, start_pos)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            }
            Event::End(_) => {
                let e = stack.pop().ok_or_else(|| {
                    let (line, column) = line_col(text, pos);
                    ReadError {
                        line,
                        column,
                        message: "unbalanced closing tag".to_string(),
                    }
                })?;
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
