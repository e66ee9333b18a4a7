//! Array values as a user writes them: `[[1, 2, 3], [4, 5, 6]]`.
//!
//! FMI 3.0 arrays reach the master as one scalar per element, named
//! `A[1,2]` (1-based, row-major). A value for the whole array is a nested
//! list, one level per dimension, which [`parse`] turns into its shape and
//! its element texts in row-major order; each text is then parsed by the
//! element's type, as a scalar's would be. A list that is not rectangular,
//! an empty element or an unclosed bracket is refused with the place.
//! Elements are separated by commas; an element in double quotes may hold
//! commas and brackets (`\"` and `\\` inside stand for `"` and `\`), for
//! String arrays.

/// The shape (outermost first) and the element texts, row-major, of a
/// nested list; or why it is not one.
pub fn parse(text: &str) -> Result<(Vec<u64>, Vec<String>), String> {
    let mut p = Parser {
        chars: text.char_indices().peekable(),
        text,
    };
    p.skip_spaces();
    let node = p.list()?;
    p.skip_spaces();
    if let Some((at, c)) = p.chars.next() {
        return Err(format!(
            "'{c}' at character {} after the closing ']'",
            at + 1
        ));
    }
    let shape = node.first_shape();
    node.check(&shape, 0)?;
    let mut out = Vec::new();
    node.flatten(&mut out);
    Ok((shape, out))
}

enum Node {
    Leaf(String),
    List(Vec<Node>),
}

impl Node {
    /// The shape the first element at every depth gives.
    fn first_shape(&self) -> Vec<u64> {
        let mut shape = Vec::new();
        let mut node = self;
        while let Node::List(items) = node {
            shape.push(items.len() as u64);
            match items.first() {
                Some(first) => node = first,
                None => break,
            }
        }
        shape
    }

    /// Checks that every list at depth `depth` has `shape[depth]`
    /// elements and that elements stand only below the last dimension.
    fn check(&self, shape: &[u64], depth: usize) -> Result<(), String> {
        match (self, shape.get(depth)) {
            (Node::Leaf(_), None) => Ok(()),
            (Node::Leaf(_), Some(_)) => Err(
                "the list is not rectangular: an element stands where a list should".to_string(),
            ),
            (Node::List(_), None) => Err(
                "the list is not rectangular: a list stands where an element should".to_string(),
            ),
            (Node::List(items), Some(&m)) => {
                if items.len() as u64 != m {
                    return Err(format!(
                        "the list is not rectangular: lists of {m} and {} elements at depth {}",
                        items.len(),
                        depth + 1
                    ));
                }
                items.iter().try_for_each(|i| i.check(shape, depth + 1))
            }
        }
    }

    fn flatten(&self, out: &mut Vec<String>) {
        match self {
            Node::Leaf(t) => out.push(t.clone()),
            Node::List(items) => items.iter().for_each(|i| i.flatten(out)),
        }
    }
}

struct Parser<'a> {
    chars: std::iter::Peekable<std::str::CharIndices<'a>>,
    text: &'a str,
}

impl Parser<'_> {
    fn skip_spaces(&mut self) {
        while self.chars.next_if(|(_, c)| c.is_whitespace()).is_some() {}
    }

    fn list(&mut self) -> Result<Node, String> {
        match self.chars.next() {
            Some((_, '[')) => {}
            Some((at, c)) => return Err(format!("'{c}' at character {}: expected '['", at + 1)),
            None => return Err("an empty value: expected '['".to_string()),
        }
        let mut items = Vec::new();
        self.skip_spaces();
        if self.chars.next_if(|(_, c)| *c == ']').is_some() {
            return Ok(Node::List(items));
        }
        loop {
            self.skip_spaces();
            let item = match self.chars.peek() {
                Some((_, '[')) => self.list()?,
                Some((_, '"')) => self.quoted()?,
                _ => self.bare()?,
            };
            items.push(item);
            self.skip_spaces();
            match self.chars.next() {
                Some((_, ',')) => continue,
                Some((_, ']')) => return Ok(Node::List(items)),
                Some((at, c)) => {
                    return Err(format!(
                        "'{c}' at character {}: expected ',' or ']'",
                        at + 1
                    ))
                }
                None => return Err(format!("'{}' ends before its ']'", self.text)),
            }
        }
    }

    fn bare(&mut self) -> Result<Node, String> {
        let mut t = String::new();
        let start = self.chars.peek().map_or(self.text.len(), |(i, _)| *i);
        while let Some((_, c)) = self.chars.next_if(|(_, c)| !matches!(c, ',' | ']' | '[')) {
            t.push(c);
        }
        let t = t.trim().to_string();
        if t.is_empty() {
            return Err(format!("an empty element at character {}", start + 1));
        }
        Ok(Node::Leaf(t))
    }

    fn quoted(&mut self) -> Result<Node, String> {
        let (start, _) = self.chars.next().unwrap_or((0, '"'));
        let mut t = String::new();
        loop {
            match self.chars.next() {
                Some((_, '"')) => return Ok(Node::Leaf(t)),
                Some((_, '\\')) => match self.chars.next() {
                    Some((_, c @ ('"' | '\\'))) => t.push(c),
                    Some((at, c)) => {
                        return Err(format!(
                            "'\\{c}' at character {}: only \\\" and \\\\ stand for a character",
                            at
                        ))
                    }
                    None => break,
                },
                Some((_, c)) => t.push(c),
                None => break,
            }
        }
        Err(format!(
            "the text opened with '\"' at character {} is not closed",
            start + 1
        ))
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn nested_lists_give_their_shape_and_elements_row_major() {
        let (shape, items) = parse(" [[1, 2, 3], [4,5 ,6]] ").unwrap();
        assert_eq!(shape, [2, 3]);
        assert_eq!(items, ["1", "2", "3", "4", "5", "6"]);
        assert_eq!(
            parse("[true]").unwrap(),
            (vec![1], vec!["true".to_string()])
        );
        assert_eq!(
            parse(r#"["a, b", "[c]", "q\"\\"]"#).unwrap().1,
            ["a, b", "[c]", "q\"\\"]
        );
        assert_eq!(parse("[]").unwrap(), (vec![0], vec![]));
    }

    #[test]
    fn what_is_not_a_rectangular_list_is_refused_with_the_place() {
        let cases = [
            (
                "[[1, 2], [3]]",
                "the list is not rectangular: lists of 2 and 1 elements at depth 2",
            ),
            (
                "[[1, 2], 3]",
                "the list is not rectangular: an element stands where a list should",
            ),
            (
                "[1, [2]]",
                "the list is not rectangular: a list stands where an element should",
            ),
            ("[1, , 2]", "an empty element at character 5"),
            ("[1, 2", "'[1, 2' ends before its ']'"),
            ("1, 2", "'1' at character 1: expected '['"),
            ("[1] x", "'x' at character 5 after the closing ']'"),
            (
                "[\"a]",
                "the text opened with '\"' at character 2 is not closed",
            ),
            ("", "an empty value: expected '['"),
        ];
        for (text, message) in cases {
            assert_eq!(parse(text).unwrap_err(), message, "{text}");
        }
    }
}
