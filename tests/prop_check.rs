//! Property tests: the checker never panics, and every diagnostic's spans lie inside the
//! file, on random bytes and on random mutations of the shipped examples.

use std::path::Path;

use egc::check::check_source;
use proptest::prelude::*;

fn examples() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/thesis");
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
        for l in d.labels() {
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

/// A lead C-node hanging from E1, whose previous event `Es` comes exactly 0.3 s before.
fn lead_file(lead: (f64, f64, f64), width: (f64, f64, f64)) -> String {
    format!(
        "port u1 -> J1;\nstart Es;\nevent E1 when contact(L3);\nend Ee when L0.vz <= 0;\n\
         Es -> E1 by 0.3;\nE1 -> Ee by 0.1;\n\
         control C1 on u1 = bell(width_b: learn {} in [{}, {}], width_f: 0.1, peak: 1);\n\
         E1 -> C1.peak by learn {} in [{}, {}];\nmaximize at Ee: height;\n",
        width.1, width.0, width.2, lead.1, lead.0, lead.2
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Constraint 7 by hand: `C1.start` = E1 + lead - width_b must not come before `Es`
    /// (0.3 s before E1). At the initial values a violation is an error; over the bounds
    /// (the most negative lead with the widest width) only a warning.
    #[test]
    fn constraint_7_matches_the_hand_computation(
        l in prop::array::uniform3(1u32..400),
        w in prop::array::uniform3(1u32..400),
    ) {
        let mut l: Vec<f64> = l.iter().map(|&x| -f64::from(x) / 1000.0).collect();
        let mut w: Vec<f64> = w.iter().map(|&x| f64::from(x) / 1000.0).collect();
        l.sort_by(f64::total_cmp);
        w.sort_by(f64::total_cmp);
        let source = lead_file((l[0], l[1], l[2]), (w[0], w[1], w[2]));
        let checked = check_source(&source);
        let eg007: Vec<_> = checked.diagnostics.iter().filter(|d| d.code == "EG007").collect();
        let at_init = l[1] - w[1];
        let worst = l[0] - w[2];
        let margin = 1e-9;
        prop_assume!((at_init + 0.3).abs() > margin && (worst + 0.3).abs() > margin);
        let others: Vec<_> = checked.diagnostics.iter().filter(|d| d.code != "EG007").collect();
        prop_assert!(others.is_empty(), "{others:?}");
        if at_init < -0.3 {
            prop_assert_eq!(eg007.len(), 1);
            prop_assert!(eg007[0].is_error());
        } else if worst < -0.3 {
            prop_assert_eq!(eg007.len(), 1);
            prop_assert!(!eg007[0].is_error());
        } else {
            prop_assert!(eg007.is_empty(), "{eg007:?}");
        }
    }
}
