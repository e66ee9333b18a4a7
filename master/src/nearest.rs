//! Name suggestions for typos: the closest names by edit distance, for
//! the errors that say "unknown X (nearest: ...)".

/// The three names nearest to `want` (Levenshtein distance), quoted, to
/// help with a typo.
pub fn nearest<'a>(want: &str, options: impl Iterator<Item = &'a str>) -> String {
    fn dist(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut prev = row[0];
            row[0] = i + 1;
            for (j, cb) in b.iter().enumerate() {
                let cur = row[j + 1];
                row[j + 1] = (row[j + 1] + 1)
                    .min(row[j] + 1)
                    .min(prev + usize::from(ca != *cb));
                prev = cur;
            }
        }
        row[b.len()]
    }
    let mut v: Vec<(usize, &str)> = options.map(|o| (dist(want, o), o)).collect();
    v.sort();
    v.iter()
        .take(3)
        .map(|(_, o)| format!("'{o}'"))
        .collect::<Vec<_>>()
        .join(", ")
}
