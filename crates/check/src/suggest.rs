//! "Did you mean": the help line for a misspelt name, with the closest known name or,
//! failing that, what the valid names are.

/// The candidate closest to `name`: an exact case-insensitive match first, otherwise the
/// best similarity (the weighted similarity of `similarity_of`) if it is at least 0.6 (the first of equals wins).
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    const LEAST: f64 = 0.6;
    let lower = name.to_lowercase();
    let chars: Vec<char> = name.chars().collect();
    let mut best: Option<(f64, &'a str)> = None;
    for c in candidates {
        if c.to_lowercase() == lower {
            return Some(c);
        }
        let other: Vec<char> = c.chars().collect();
        // Each character of difference in length costs at least one edit (a half for
        // `rn`/`m`): a candidate too long or too short cannot reach `LEAST`.
        let longest = chars.len().max(other.len()) as f64;
        if (chars.len().abs_diff(other.len()) as f64) / 2.0 > (1.0 - LEAST) * longest {
            continue;
        }
        let s = similarity_of(&chars, &other);
        if s >= LEAST && best.is_none_or(|(b, _)| s > b) {
            best = Some((s, c));
        }
    }
    best.map(|(_, c)| c)
}

/// Whether `a` and `b` are easily typed or read for one another (`O`/`0`, `l`/`1`/`I`,
/// `S`/`5`, `B`/`8`, `Z`/`2`, in either order): a substitution between them costs half
/// of another one.
fn look_alike(a: char, b: char) -> bool {
    let pair = |x: char, y: char| {
        matches!(
            (x, y),
            ('O' | 'o', '0')
                | ('l' | 'I', '1')
                | ('l', 'I')
                | ('S' | 's', '5')
                | ('B', '8')
                | ('Z' | 'z', '2')
        )
    };
    pair(a, b) || pair(b, a)
}

/// What replacing `a` by `b` costs, in quarters of an edit: nothing for the same
/// character, a quarter for a change of case, a half for look-alikes
/// ([`look_alike`]), a whole edit otherwise.
fn substitution(a: char, b: char) -> u32 {
    if a == b {
        0
    } else if a.eq_ignore_ascii_case(&b) || (!a.is_ascii() && a.to_lowercase().eq(b.to_lowercase()))
    {
        1
    } else if look_alike(a, b) {
        2
    } else {
        4
    }
}

/// 1 minus the weighted optimal-string-alignment distance over the longer length:
/// insertions, deletions and transpositions cost 1, substitutions [`substitution`],
/// and `rn` for `m` (or back) a half.
#[cfg(test)]
fn similarity(a: &str, b: &str) -> f64 {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    similarity_of(&a, &b)
}

fn similarity_of(a: &[char], b: &[char]) -> f64 {
    let longest = a.len().max(b.len());
    if longest == 0 {
        return 1.0;
    }
    // Costs in quarters of an edit, so the table is whole numbers.
    let width = b.len() + 1;
    let mut d = vec![0u32; (a.len() + 1) * width];
    for i in 0..=a.len() {
        for j in 0..=b.len() {
            let at = i * width + j;
            if i == 0 || j == 0 {
                d[at] = 4 * (i + j) as u32;
                continue;
            }
            let mut best = (d[at - width] + 4)
                .min(d[at - 1] + 4)
                .min(d[at - width - 1] + substitution(a[i - 1], b[j - 1]));
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                best = best.min(d[at - 2 * width - 2] + 4);
            }
            if b[j - 1] == 'm' && i > 1 && a[i - 1] == 'n' && a[i - 2] == 'r' {
                best = best.min(d[at - 2 * width - 1] + 2);
            }
            if a[i - 1] == 'm' && j > 1 && b[j - 1] == 'n' && b[j - 2] == 'r' {
                best = best.min(d[at - width - 2] + 2);
            }
            d[at] = best;
        }
    }
    1.0 - f64::from(d[a.len() * width + b.len()]) / (4 * longest) as f64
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
pub(crate) fn code_list<T: std::fmt::Display>(names: impl IntoIterator<Item = T>) -> String {
    egc_diag::problems::ticked_all(&names.into_iter().collect::<Vec<_>>())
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
