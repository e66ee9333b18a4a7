//! CSV as RFC 4180 writes it: fields separated by commas, records by line
//! ends (LF or CRLF), and a field that holds a comma, a double quote or a
//! line end written in double quotes with its quotes doubled. Results are
//! written this way and input tables read this way, so that any name (a
//! component `pl,ant`, a variable `A[1,1]`) survives the round trip.
//!
//! Reading is strict where a mistake would shift columns (a stray quote
//! inside an unquoted field, an unterminated quote) and lenient where it
//! cannot: spaces around a field are dropped, blank lines skipped.

use std::borrow::Cow;

/// `s` as one CSV field: quoted (quotes doubled) when it holds a comma, a
/// double quote, a line end, or leading or trailing spaces (which a reader
/// would drop); as it is otherwise.
pub fn field(s: &str) -> Cow<'_, str> {
    let needs = s.contains([',', '"', '\n', '\r'])
        || s.starts_with([' ', '\t'])
        || s.ends_with([' ', '\t']);
    if needs {
        Cow::Owned(format!("\"{}\"", s.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(s)
    }
}

/// Appends one record (fields joined by commas, then LF) to `out`.
pub fn write_record<'a>(out: &mut String, fields: impl IntoIterator<Item = &'a str>) {
    for (i, f) in fields.into_iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&field(f));
    }
    out.push('\n');
}

/// One record read, with the line it starts on (1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Record {
    /// The line the record starts on.
    pub line: usize,
    /// Its fields, unquoted.
    pub fields: Vec<String>,
}

/// Splits `text` into records. Errors name the line and the field
/// (1-based) at fault.
pub fn records(text: &str) -> Result<Vec<Record>, String> {
    let mut out = Vec::new();
    let mut chars = text.chars().peekable();
    let mut line = 1;
    while chars.peek().is_some() {
        let start = line;
        let mut fields = Vec::new();
        loop {
            // One field: skip leading blanks, then quoted or bare.
            while matches!(chars.peek(), Some(' ' | '\t')) {
                chars.next();
            }
            let mut f = String::new();
            if chars.peek() == Some(&'"') {
                chars.next();
                loop {
                    match chars.next() {
                        None => {
                            return Err(format!(
                                "line {start}, field {}: the quoted field is never closed",
                                fields.len() + 1
                            ))
                        }
                        Some('"') if chars.peek() == Some(&'"') => {
                            chars.next();
                            f.push('"');
                        }
                        Some('"') => break,
                        Some(c) => {
                            if c == '\n' {
                                line += 1;
                            }
                            f.push(c);
                        }
                    }
                }
                while matches!(chars.peek(), Some(' ' | '\t')) {
                    chars.next();
                }
                if !matches!(chars.peek(), None | Some(',' | '\n' | '\r')) {
                    return Err(format!(
                        "line {line}, field {}: text after the closing quote (a quote inside a quoted field is written twice)",
                        fields.len() + 1
                    ));
                }
            } else {
                while let Some(&c) = chars.peek() {
                    if matches!(c, ',' | '\n' | '\r') {
                        break;
                    }
                    if c == '"' {
                        return Err(format!(
                            "line {line}, field {}: a double quote inside an unquoted field (quote the field and write the quote twice)",
                            fields.len() + 1
                        ));
                    }
                    f.push(c);
                    chars.next();
                }
                f.truncate(f.trim_end_matches([' ', '\t']).len());
            }
            fields.push(f);
            match chars.next() {
                Some(',') => continue,
                Some('\r') => {
                    if chars.peek() == Some(&'\n') {
                        chars.next();
                    }
                    line += 1;
                    break;
                }
                Some('\n') => {
                    line += 1;
                    break;
                }
                _ => break,
            }
        }
        // A blank line is no record.
        if !(fields.len() == 1 && fields[0].is_empty()) {
            out.push(Record {
                line: start,
                fields,
            });
        }
    }
    Ok(out)
}

/// Splits a list of names given on the command line (`--record a.x,b.y`)
/// at its commas, except inside brackets (`m.A[1,1]` is one name) and
/// inside double quotes (`"pl,ant.q"`: the quotes are removed, a quote in
/// them is written twice, as in a CSV field). Empty names are dropped.
pub fn split_names(list: &str) -> Result<Vec<String>, String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut depth = 0usize;
    let mut chars = list.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' => loop {
                match chars.next() {
                    None => return Err(format!("'{list}': a quote is never closed")),
                    Some('"') if chars.peek() == Some(&'"') => {
                        chars.next();
                        cur.push('"');
                    }
                    Some('"') => break,
                    Some(c) => cur.push(c),
                }
            },
            '[' => {
                depth += 1;
                cur.push(c);
            }
            ']' => {
                depth = depth.saturating_sub(1);
                cur.push(c);
            }
            ',' if depth == 0 => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    let names: Vec<String> = out.into_iter().map(|n| n.trim().to_string()).collect();
    if let Some(k) = names.iter().position(String::is_empty) {
        return Err(format!(
            "'{list}': name {} of {} is empty; names are separated by single commas",
            k + 1,
            names.len()
        ));
    }
    Ok(names)
}

/// Appends the shortest text that reads back to exactly `v` (Schubfach,
/// by the zmij crate: several times faster than `{:?}`): `0.1`, `1.0`,
/// `1e-7`, `1.5e+300`; `NaN`, `inf` and `-inf` as Rust and numpy read
/// them. The text differs from `{:?}` in the form of large and small
/// exponents only (`1e+16`, `0.00001`); every reader of CSV takes both.
pub fn push_number(out: &mut String, buffer: &mut zmij::Buffer, v: f64) {
    out.push_str(buffer.format(v));
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn rec(text: &str) -> Vec<Vec<String>> {
        records(text)
            .unwrap()
            .into_iter()
            .map(|r| r.fields)
            .collect()
    }

    #[test]
    fn fields_are_quoted_only_when_needed() {
        assert_eq!(field("plant.q"), "plant.q");
        assert_eq!(field("A[1,1]"), "\"A[1,1]\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(field("two\nlines"), "\"two\nlines\"");
        assert_eq!(field(" padded"), "\" padded\"");
        assert_eq!(field(""), "");
    }

    #[test]
    fn what_is_written_reads_back() {
        let names = [
            "time",
            "pl,ant.q",
            "m.A[1,1]",
            "say \"hi\"",
            "a\r\nb",
            " x ",
        ];
        let mut text = String::new();
        write_record(&mut text, names);
        write_record(&mut text, ["0", "1.5", "", "x,y", "\"", "z"]);
        let back = rec(&text);
        assert_eq!(back[0], names);
        assert_eq!(back[1], ["0", "1.5", "", "x,y", "\"", "z"]);
        // The second record starts on line 3: the header spans two.
        assert_eq!(records(&text).unwrap()[1].line, 3);
    }

    #[test]
    fn numbers_read_back_bit_for_bit() {
        let mut b = zmij::Buffer::new();
        let mut text = String::new();
        // Every class: zero and its sign, subnormals, the extremes, round
        // decimals, integers, and a million pseudo-random bit patterns.
        let mut values = vec![
            0.0,
            -0.0,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            0.1,
            0.3,
            1.0,
            -2.5,
            1e-7,
            1e16,
            123_456_789.0,
            0.000_012_5,
        ];
        let mut s: u64 = 0x2545_f491_4f6c_dd1d;
        for _ in 0..1_000_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            values.push(f64::from_bits(s));
        }
        for v in values {
            text.clear();
            push_number(&mut text, &mut b, v);
            let back: f64 = text.parse().unwrap();
            if v.is_nan() {
                assert_eq!(text, "NaN");
                assert!(back.is_nan());
            } else {
                assert_eq!(back.to_bits(), v.to_bits(), "{v:?} written as {text}");
            }
        }
        for (v, t) in [
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (0.5, "0.5"),
            (2.0, "2.0"),
        ] {
            text.clear();
            push_number(&mut text, &mut b, v);
            assert_eq!(text, t);
        }
    }

    #[test]
    fn name_lists_split_outside_brackets_and_quotes() {
        assert_eq!(
            split_names("a.x, m.A[1,1],\"pl,ant.q\", \"say \"\"hi\"\"\"").unwrap(),
            ["a.x", "m.A[1,1]", "pl,ant.q", "say \"hi\""]
        );
        // An empty name is a mistake (a doubled comma, a stray one), never
        // dropped in silence.
        assert_eq!(
            split_names(",,,").unwrap_err(),
            "',,,': name 1 of 4 is empty; names are separated by single commas"
        );
        assert_eq!(
            split_names("a.x,,b.y").unwrap_err(),
            "'a.x,,b.y': name 2 of 3 is empty; names are separated by single commas"
        );
        assert_eq!(
            split_names("a.x,").unwrap_err(),
            "'a.x,': name 2 of 2 is empty; names are separated by single commas"
        );
        assert_eq!(
            split_names("a.x,\"b").unwrap_err(),
            "'a.x,\"b': a quote is never closed"
        );
    }

    #[test]
    fn crlf_blank_lines_and_spaces() {
        assert_eq!(
            rec("time, u\r\n\r\n0 , 1\r\n1,\"2\" \n"),
            [vec!["time", "u"], vec!["0", "1"], vec!["1", "2"]]
        );
    }

    #[test]
    fn malformed_quotes_are_located() {
        assert_eq!(
            records("time,u\n0,1\"2\n").unwrap_err(),
            "line 2, field 2: a double quote inside an unquoted field (quote the field and write the quote twice)"
        );
        assert_eq!(
            records("time,\"u\n0,1\n").unwrap_err(),
            "line 1, field 2: the quoted field is never closed"
        );
        assert_eq!(
            records("time,\"u\"x\n").unwrap_err(),
            "line 1, field 2: text after the closing quote (a quote inside a quoted field is written twice)"
        );
    }
}
