//! "Did you mean": the help line for a misspelt name, with the closest known name or,
//! failing that, what the valid names are.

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

/// What the help line says when no candidate is close enough.
pub enum Otherwise<'a> {
    /// This text, then every candidate in backticks: `the functions are` gives
    /// "the functions are `sqrt`, `abs`, ...".
    List(&'a str),
    /// This text alone (the candidates are too many, or not what the user should read).
    Say(String),
}

/// The help line for the unknown `name`: "did you mean `X`?" if a candidate is close
/// enough, else what `otherwise` says.
pub fn help<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    otherwise: Otherwise<'_>,
) -> String {
    let candidates: Vec<&str> = candidates.into_iter().collect();
    match closest(name, candidates.iter().copied()) {
        Some(c) => format!("did you mean `{c}`?"),
        None => match otherwise {
            Otherwise::List(lead) => format!("{lead} {}", code_list(candidates)),
            Otherwise::Say(text) => text,
        },
    }
}

/// Names in backticks, separated by commas: "`a`, `b`, `c`".
pub fn code_list<T: std::fmt::Display>(names: impl IntoIterator<Item = T>) -> String {
    names
        .into_iter()
        .map(|n| format!("`{n}`"))
        .collect::<Vec<_>>()
        .join(", ")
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

    #[test]
    fn help_suggests_or_lists() {
        let names = ["start", "peak", "end"];
        assert_eq!(
            help("paek", names, Otherwise::List("a `bell` has the points")),
            "did you mean `peak`?"
        );
        assert_eq!(
            help("top", names, Otherwise::List("a `bell` has the points")),
            "a `bell` has the points `start`, `peak`, `end`"
        );
        assert_eq!(
            help("top", names, Otherwise::Say("declare it".into())),
            "declare it"
        );
    }
}
