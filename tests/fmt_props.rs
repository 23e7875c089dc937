//! Property tests of `egc fmt` on mutations of the shipped examples (comments inserted
//! anywhere, lines deleted and duplicated, line breaks and blanks changed): the
//! result parses to the same AST with the same comments in order, is a fixed point,
//! and `egc check` gives the same verdict (the same set of diagnostic codes).

mod fmt_common;

use std::collections::BTreeSet;

use fmt_common::format_and_verify;
use proptest::prelude::*;

const EXAMPLES: [&str; 3] = [
    include_str!("../examples/thesis/hop.egraph"),
    include_str!("../examples/thesis/hop_loose_hip.egraph"),
    include_str!("../examples/thesis/hop_loose_hip_balance.egraph"),
];

#[derive(Clone, Debug)]
enum Mutation {
    /// `// cN` and a line break before byte `at` (modulo the length).
    LineComment(usize),
    /// `/* cN */` before byte `at`.
    BlockComment(usize),
    /// A line break before byte `at`, if it is a blank.
    Break(usize),
    /// Several blanks (and blank lines) instead of one blank before byte `at`.
    Widen(usize),
    DeleteLine(usize),
    DuplicateLine(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => any::<usize>().prop_map(Mutation::LineComment),
        3 => any::<usize>().prop_map(Mutation::BlockComment),
        2 => any::<usize>().prop_map(Mutation::Break),
        2 => any::<usize>().prop_map(Mutation::Widen),
        1 => any::<usize>().prop_map(Mutation::DeleteLine),
        1 => any::<usize>().prop_map(Mutation::DuplicateLine),
    ]
}

/// A blank (space or line break) position derived from `at`, outside comments and
/// labels (a comment there would only change their text, or end a block comment
/// early), if the text has one.
fn blank_at(text: &str, at: usize) -> Option<usize> {
    let comments = egc::syntax::parse(text).comments;
    let mut in_label = false;
    let blanks: Vec<usize> = text
        .char_indices()
        .filter(|&(i, c)| {
            let in_comment = comments.iter().any(|k| k.span.start <= i && i < k.span.end);
            if c == '"' && !in_comment {
                in_label = !in_label;
            } else if c == '\n' {
                in_label = false;
            }
            (c == ' ' || c == '\n') && !in_comment && !in_label
        })
        .map(|(i, _)| i)
        .collect();
    (!blanks.is_empty()).then(|| blanks[at % blanks.len()])
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for (n, m) in mutations.iter().enumerate() {
        match *m {
            Mutation::LineComment(at) => {
                if let Some(i) = blank_at(&text, at) {
                    text.insert_str(i, &format!(" // c{n}\n"));
                }
            }
            Mutation::BlockComment(at) => {
                if let Some(i) = blank_at(&text, at) {
                    text.insert_str(i, &format!(" /* c{n} */ "));
                }
            }
            Mutation::Break(at) => {
                if let Some(i) = blank_at(&text, at) {
                    text.replace_range(i..i + 1, "\n");
                }
            }
            Mutation::Widen(at) => {
                if let Some(i) = blank_at(&text, at) {
                    text.replace_range(i..i + 1, "   \n\n\n  ");
                }
            }
            Mutation::DeleteLine(at) | Mutation::DuplicateLine(at) => {
                let mut lines: Vec<&str> = text.lines().collect();
                if lines.is_empty() {
                    continue;
                }
                let k = at % lines.len();
                if matches!(m, Mutation::DeleteLine(_)) {
                    lines.remove(k);
                } else {
                    lines.insert(k, lines[k]);
                }
                text = lines.join("\n");
            }
        }
    }
    text
}

fn codes(source: &str) -> BTreeSet<&'static str> {
    egc::check::check_source(source)
        .diagnostics
        .iter()
        .map(|d| d.code)
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn fmt_keeps_meaning_comments_and_verdict(
        example in 0..EXAMPLES.len(),
        mutations in proptest::collection::vec(mutation(), 1..8),
    ) {
        let source = apply(EXAMPLES[example], &mutations);
        if let Some(formatted) = format_and_verify(&source) {
            prop_assert_eq!(codes(&source), codes(&formatted));
        }
    }
}

#[test]
fn mutations_reach_comments_inside_statements() {
    // The strategy is worth something only if most mutants still parse and many get
    // comments inside statements, where the printer has the most to do. Seeded, so the
    // counts are the same on every run.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut parsed, mut inside) = (0, 0);
    let total = 200;
    for _ in 0..total {
        let n = rng.random_range(1..8);
        let mutations: Vec<Mutation> = (0..n)
            .map(|_| {
                let at = rng.random::<u32>() as usize;
                match rng.random_range(0..12) {
                    0..=2 => Mutation::LineComment(at),
                    3..=5 => Mutation::BlockComment(at),
                    6 | 7 => Mutation::Break(at),
                    8 | 9 => Mutation::Widen(at),
                    10 => Mutation::DeleteLine(at),
                    _ => Mutation::DuplicateLine(at),
                }
            })
            .collect();
        let source = apply(EXAMPLES[rng.random_range(0..EXAMPLES.len())], &mutations);
        let file = egc::syntax::parse(&source);
        if format_and_verify(&source).is_none() {
            continue;
        }
        parsed += 1;
        let within = file.comments.iter().any(|c| {
            file.items
                .iter()
                .any(|i| i.span().start < c.span.start && c.span.end < i.span().end)
        });
        inside += usize::from(within);
    }
    assert!(
        parsed * 2 >= total,
        "only {parsed} of {total} mutants parse"
    );
    assert!(
        inside * 4 >= total,
        "only {inside} of {total} mutants have inner comments"
    );
}

/// Statements as tokens; the test puts random blanks, line breaks and comments
/// between every two tokens.
const STATEMENTS: &[&[&str]] = &[
    &[
        "world",
        "hopper",
        "{",
        "dt",
        "=",
        "0.001",
        ";",
        "J1.range",
        "=",
        "[",
        "-",
        "pi",
        "/",
        "2",
        ",",
        "pi",
        "/",
        "2",
        "]",
        ";",
        "trampoline",
        "=",
        "off",
        ";",
        "}",
    ],
    &["port", "u1", "->", "J1", ";"],
    &["start", "Es", ";"],
    &[
        "event",
        "E1",
        "\"landing\"",
        "when",
        "contact",
        "(",
        "L3",
        ")",
        "&&",
        "!",
        "(",
        "L0.vz",
        ">=",
        "0",
        ")",
        ";",
    ],
    &["end", "Ee", "when", "L0.vz", "<=", "0", ";"],
    &[
        "Es",
        "->",
        "E1",
        "predict",
        "(",
        "sqrt",
        "(",
        "2",
        "*",
        "g",
        "*",
        "clearance",
        "+",
        "L0.vz",
        "^",
        "2",
        ")",
        "+",
        "L0.vz",
        ")",
        "/",
        "g",
        ";",
    ],
    &[
        "E1", "->", "C11.peak", "by", "learn", "-", "0.10", "in", "[", "-", "0.20", ",", "-",
        "0.001", "]", ";",
    ],
    &[
        "control",
        "C11",
        "\"hip bend\"",
        "on",
        "u1",
        "=",
        "bell",
        "(",
        "width_b",
        ":",
        "learn",
        "0.10",
        "in",
        "[",
        "0.01",
        ",",
        "0.15",
        "]",
        ",",
        "width_f",
        ":",
        "0.1",
        ",",
        "peak",
        ":",
        "-",
        "3e1",
        ")",
        ";",
    ],
    &[
        "maximize", "at", "Ee", ":", "2.5", "*", "height", "+", "2", "*", "(", "1", "+", "L0.R33",
        ")", "^", "2", "-", "max", "(", "t", ",", "1", ")", "+", "norm", "(", "L0.wx", ",",
        "L0.wy", ")", ";",
    ],
    &[
        "learn",
        "{",
        "runs",
        "=",
        "3",
        ";",
        "optimizer",
        "=",
        "mgg-spx",
        ";",
        "}",
    ],
];

const SEPARATORS: &[&str] = &[
    " ",
    " ",
    " ",
    "\n",
    "\n\n\n",
    "  /* b */ ",
    " // l\n",
    "\n// own\n",
    " /* m\n   n */ ",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn fmt_keeps_comments_between_any_tokens(
        statements in proptest::collection::vec(0..STATEMENTS.len(), 1..6),
        seps in proptest::collection::vec(0..SEPARATORS.len(), 200),
    ) {
        let mut source = String::new();
        let mut k = 0;
        for &s in &statements {
            for token in STATEMENTS[s] {
                source.push_str(token);
                source.push_str(SEPARATORS[seps[k % seps.len()]]);
                k += 1;
            }
        }
        let formatted = format_and_verify(&source);
        prop_assert!(formatted.is_some(), "does not parse:\n{}", source);
    }
}
