//! Property tests: the checker never panics, and every diagnostic's spans lie inside the
//! file, on random bytes and on random mutations of the shipped examples.

use std::path::Path;

use egc::check::check_source;
use proptest::prelude::*;

fn examples() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    [
        "hop.egraph",
        "hop_loose_hip.egraph",
        "hop_loose_hip_balance.egraph",
    ]
    .iter()
    .map(|f| std::fs::read_to_string(root.join(f)).expect("example"))
    .collect()
}

fn assert_spans_inside(source: &str) {
    let checked = check_source(source);
    for d in &checked.diagnostics {
        assert!(!d.labels.is_empty(), "{d:?}");
        assert_eq!(d.labels.iter().filter(|l| l.primary).count(), 1, "{d:?}");
        for l in &d.labels {
            assert!(
                l.span.start <= l.span.end && l.span.end <= source.len(),
                "{d:?} in {} bytes",
                source.len()
            );
        }
    }
    assert_eq!(checked.program.is_some(), !checked.has_errors());
    if let Some(p) = &checked.program {
        assert_eq!(p.graph.params.len(), checked.param_spans.len());
    }
    // Rendering never panics either.
    let _ = egc::diag::render_human(
        &checked.diagnostics,
        "f.egraph",
        source,
        egc::diag::HumanStyle {
            color: false,
            width: Some(100),
        },
    );
    let _ = egc::diag::render_short(&checked.diagnostics, "f.egraph", source);
}

/// One edit of a source: delete, duplicate or replace a byte range.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, String),
}

fn apply(source: &str, edits: &[Edit]) -> String {
    let mut s = source.as_bytes().to_vec();
    for e in edits {
        let n = s.len().max(1);
        match e {
            Edit::Delete(a, len) => {
                let a = a % n;
                let b = (a + len).min(s.len());
                s.drain(a.min(s.len())..b);
            }
            Edit::Duplicate(a, len) => {
                let a = (a % n).min(s.len());
                let b = (a + len).min(s.len());
                let piece = s[a..b].to_vec();
                s.splice(b..b, piece);
            }
            Edit::Insert(a, t) => {
                let a = (a % n).min(s.len());
                s.splice(a..a, t.bytes());
            }
        }
    }
    String::from_utf8_lossy(&s).into_owned()
}

fn edit() -> impl Strategy<Value = Edit> {
    let token = prop::sample::select(vec![
        "-",
        "->",
        ";",
        "learn 0 in [1, -1]",
        "E1",
        "C11.peak",
        "by -0.5",
        "predict t",
        "(",
        ")",
        "{",
        "}",
        "0",
        "control C99 on u1 = bell(width_b: 0.1, width_f: 0.1, peak: 1);",
        "end Ex when true;",
        "\"",
        "/*",
        "é",
        "E2 -> E1;",
        "C11.end -> C11.start;",
        "maximize: t;",
        "world hopper { dt = 0; }",
    ]);
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, l)| Edit::Delete(a, l)),
        (any::<usize>(), 0usize..80).prop_map(|(a, l)| Edit::Duplicate(a, l)),
        (any::<usize>(), token).prop_map(|(a, t)| Edit::Insert(a, t.to_string())),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        assert_spans_inside(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_examples_never_panic(which in 0usize..3, edits in prop::collection::vec(edit(), 1..6)) {
        let ex = examples();
        assert_spans_inside(&apply(&ex[which], &edits));
    }
}
