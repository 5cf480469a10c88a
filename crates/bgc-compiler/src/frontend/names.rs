//! Helpers for naming things in messages: "did you mean" matches and word lists.

/// Candidates within a small edit distance of `wanted`, closest first (at most 3). A
/// candidate that differs only in case is the one meant (`SIN` for `sin`, `r` for the
/// kind `R`), so it is given alone: by distance alone a one-letter `r` was as close to
/// `0` and `1` as to `R`, and `SIN` (three edits) got no hint at all.
pub fn close_matches<'a>(
    wanted: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Vec<String> {
    let limit = (wanted.chars().count() / 3).clamp(1, 3);
    let candidates: Vec<&str> = candidates.into_iter().filter(|c| *c != wanted).collect();
    let mut same_but_case: Vec<&str> = candidates
        .iter()
        .copied()
        .filter(|c| c.eq_ignore_ascii_case(wanted))
        .collect();
    if !same_but_case.is_empty() {
        same_but_case.sort_unstable();
        same_but_case.dedup();
        return same_but_case
            .iter()
            .take(3)
            .map(|c| format!("`{c}`"))
            .collect();
    }
    let mut scored: Vec<(usize, &str)> = candidates
        .into_iter()
        .map(|c| (edit_distance(wanted, c), c))
        .filter(|(d, _)| *d <= limit)
        .collect();
    scored.sort();
    scored.dedup();
    scored
        .into_iter()
        .take(3)
        .map(|(_, c)| format!("`{c}`"))
        .collect()
}

/// Levenshtein distance over chars (case differences count as one edit).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            let cost = usize::from(ca != *cb);
            row[j + 1] = (diagonal + cost).min(row[j] + 1).min(above + 1);
            diagonal = above;
        }
    }
    row[b.len()]
}

/// `a`, `a or b`, `a, b or c` — each name in backticks.
pub fn or_list<S: AsRef<str>>(names: &[S]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{}`", n.as_ref())).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// A hint "did you mean …?" when there are close matches.
pub fn did_you_mean<'a>(
    wanted: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    let matches = close_matches(wanted, candidates);
    (!matches.is_empty()).then(|| format!("did you mean {}?", matches.join(", ")))
}
