//! "Did you mean": the help line for a misspelt name, with the closest known name or,
//! failing that, what the valid names are.

/// The candidate closest to `name`: an exact case-insensitive match first, otherwise the
/// best similarity ([`similarity`]) if it is at least 0.6 (the first of equals wins).
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lower = name.to_lowercase();
    let mut best: Option<(f64, &'a str)> = None;
    for c in candidates {
        if c.to_lowercase() == lower {
            return Some(c);
        }
        let s = similarity(name, c);
        if s >= 0.6 && best.is_none_or(|(b, _)| s > b) {
            best = Some((s, c));
        }
    }
    best.map(|(_, c)| c)
}

/// Characters that are easily typed or read for one another: a substitution between
/// them costs half of another one.
const LOOK_ALIKE: [(char, char); 10] = [
    ('O', '0'),
    ('o', '0'),
    ('l', '1'),
    ('I', '1'),
    ('l', 'I'),
    ('S', '5'),
    ('s', '5'),
    ('B', '8'),
    ('Z', '2'),
    ('z', '2'),
];

/// What replacing `a` by `b` costs: nothing for the same character, a quarter for a
/// change of case, a half for look-alikes ([`LOOK_ALIKE`]), one otherwise.
fn substitution(a: char, b: char) -> f64 {
    if a == b {
        0.0
    } else if a.to_lowercase().eq(b.to_lowercase()) {
        0.25
    } else if LOOK_ALIKE.contains(&(a, b)) || LOOK_ALIKE.contains(&(b, a)) {
        0.5
    } else {
        1.0
    }
}

/// 1 minus the weighted optimal-string-alignment distance over the longer length:
/// insertions, deletions and transpositions cost 1, substitutions [`substitution`],
/// and `rn` for `m` (or back) a half.
pub fn similarity(a: &str, b: &str) -> f64 {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let longest = a.len().max(b.len());
    if longest == 0 {
        return 1.0;
    }
    let width = b.len() + 1;
    let mut d = vec![0.0f64; (a.len() + 1) * width];
    for i in 0..=a.len() {
        for j in 0..=b.len() {
            let at = i * width + j;
            if i == 0 || j == 0 {
                d[at] = (i + j) as f64;
                continue;
            }
            let mut best = (d[at - width] + 1.0)
                .min(d[at - 1] + 1.0)
                .min(d[at - width - 1] + substitution(a[i - 1], b[j - 1]));
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[at - 2 * width - 2] + 1.0);
            }
            if i > 1 && a[i - 2..i] == ['r', 'n'] && b[j - 1] == 'm' {
                best = best.min(d[at - 2 * width - 1] + 0.5);
            }
            if j > 1 && b[j - 2..j] == ['r', 'n'] && a[i - 1] == 'm' {
                best = best.min(d[at - width - 2] + 0.5);
            }
            d[at] = best;
        }
    }
    1.0 - d[a.len() * width + b.len()] / longest as f64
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

    /// A look-alike character is the likelier slip: `O` for `0` before `O` for `7`,
    /// whichever candidate comes first.
    #[test]
    fn look_alikes_rank_first() {
        assert_eq!(closest("C1O01", ["C1701", "C1001"]), Some("C1001"));
        assert_eq!(closest("C1O01", ["C1001", "C1701"]), Some("C1001"));
        assert_eq!(closest("Cl2", ["C32", "C12"]), Some("C12"));
        assert_eq!(closest("S1", ["E1", "51"]), Some("51"));
        assert_eq!(closest("tum", ["tun", "turn"]), Some("turn"));
        assert_eq!(closest("tirne", ["tine", "time"]), Some("time"));
        // A change of case is lighter still than a look-alike.
        assert!(similarity("e1x", "E1x") > similarity("O1x", "01x"));
        assert!(similarity("aB", "ab") > similarity("aB", "a8"));
    }

    /// Without weights the distance is the plain one (strsim's, an independent count).
    #[test]
    fn unweighted_edits_agree_with_strsim() {
        for (a, b) in [
            ("widht_b", "width_b"),
            ("peak", "paek"),
            ("abc", "xyz"),
            ("", "ab"),
        ] {
            let plain = strsim::osa_distance(a, b) as f64;
            let longest = a.chars().count().max(b.chars().count()) as f64;
            assert!(
                (similarity(a, b) - (1.0 - plain / longest)).abs() < 1e-12,
                "{a} {b}"
            );
        }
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
