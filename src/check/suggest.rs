//! "Did you mean": the closest known name to a misspelt one.

/// The candidate closest to `name`: an exact case-insensitive match first, otherwise the
/// best normalised Damerau-Levenshtein similarity if it is at least 0.6.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = name.to_lowercase();
    let mut best: Option<(f64, &'a str)> = None;
    for c in candidates {
        if c.to_lowercase() == lower {
            return Some(c);
        }
        let s = strsim::normalized_damerau_levenshtein(name, c);
        if s >= 0.6 && best.is_none_or(|(b, _)| s > b) {
            best = Some((s, c));
        }
    }
    best.map(|(_, c)| c)
}

/// A help line "did you mean `X`?", if a candidate is close enough.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<String> {
    closest(name, candidates).map(|c| format!("did you mean `{c}`?"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_insensitive_match_wins() {
        // `e1` is closer to `E2` by edit distance than nothing, but `E1` matches exactly.
        assert_eq!(closest("e1", ["E2", "E1"]), Some("E1"));
    }

    #[test]
    fn far_names_get_no_suggestion() {
        assert_eq!(closest("width_b", ["peak"]), None);
        assert_eq!(
            closest("widht_b", ["peak", "width_b", "width_f"]),
            Some("width_b")
        );
    }
}
