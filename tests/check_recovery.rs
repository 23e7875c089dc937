//! One mistake, one diagnostic: each test makes a mistake in a copy of
//! `examples/hop.egraph` and counts what `check` reports. Also the renderings of files
//! with lone carriage returns and control characters.

use std::path::Path;

use egc::check::check_source;
use egc::diag::{self, Diagnostic, HumanStyle};

fn hop() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/hop.egraph"))
        .expect("examples/hop.egraph")
}

/// hop.egraph with `from` replaced by `to` (exactly once).
fn hop_with(from: &str, to: &str) -> String {
    let source = hop();
    assert_eq!(source.matches(from).count(), 1, "`{from}` is not unique");
    source.replacen(from, to, 1)
}

fn errors(source: &str) -> Vec<Diagnostic> {
    check_source(source)
        .diagnostics
        .into_iter()
        .filter(Diagnostic::is_error)
        .collect()
}

fn codes(ds: &[Diagnostic]) -> Vec<&'static str> {
    ds.iter().map(|d| d.code).collect()
}

#[test]
fn the_example_is_clean() {
    assert!(check_source(&hop()).diagnostics.is_empty());
}

/// Today's worst case: 23 errors (EG100, 8 EG101, 13 EG001, EG002) for one `;`.
#[test]
fn a_declaration_without_its_semicolon_is_one_error() {
    let source = hop_with(
        "event E1 \"landing\" when contact(L3);",
        "event E1 \"landing\" when contact(L3)",
    );
    let found = errors(&source);
    assert!(found.len() <= 2, "{:?}", codes(&found));
    assert_eq!(found[0].code, "EG100", "{:?}", codes(&found));
    assert!(
        found.iter().all(|d| d.code == "EG100"),
        "{:?}",
        codes(&found)
    );
}

/// Every kind of broken statement declares its name (or times its to-point): one
/// syntax error, nothing else.
#[test]
fn every_broken_statement_is_one_error() {
    for (from, to) in [
        ("port u1 -> J1;", "port u1 -> J1"),
        ("start Es;", "start Es"),
        (
            "event E2 \"take-off\" when",
            "event E2 \"take-off\" when when",
        ),
        (
            "end Ee \"touch-down\" when contact();",
            "end Ee \"touch-down\" when contact() +;",
        ),
        (
            "control C11 \"hip bend\" on u1 = bell(",
            "control C11 \"hip bend\" on u1 = bell((",
        ),
        ("E1 -> E2;", "E1 -> E2 by;"),
        ("E1 -> E2;", "E1 -> E2"),
        ("Es -> E1 predict", "Es -> E1 predict predict"),
        ("C12.end -> C13.start by", "C12.end -> C13.start by by"),
    ] {
        let found = errors(&hop_with(from, to));
        assert_eq!(codes(&found), ["EG100"], "{to}");
    }
}

/// A misspelt reference is EG101 alone: the node it places is not also unreachable.
#[test]
fn a_misspelt_reference_is_one_error() {
    let found = errors(&hop_with(
        "E1 -> C11.peak by learn -0.10",
        "E7 -> C11.peak by learn -0.10",
    ));
    assert_eq!(codes(&found), ["EG101"]);
}

/// A stray bracket breaks its own statement only: the scan for the statement's end
/// stops at the line that starts the next one, an edge or a block entry included.
#[test]
fn a_stray_bracket_is_one_error() {
    for (from, to) in [
        (
            "event E1 \"landing\" when contact(L3);",
            "event E1 \"landing\" when contact(L3) [;",
        ),
        ("E1 -> E2;", "E1 -> E2 [;"),
        ("E1 -> E2;", "E1 -> E2 (;"),
        ("Es -> E1 predict (sqrt", "Es -> E1 predict [(sqrt"),
        ("E1 -> C11.peak by learn", "E1 -> C11.peak by [learn"),
        (
            "E2 -> C34.start by learn 0.05 in [0, 0.50];",
            "E2 -> C34.start by learn 0.05 in [0, 0.50;",
        ),
        ("    J3.stiffness = 10000;", "    J3.stiffness = [10000;"),
        ("    J1.stiffness = 10000;", "    J1.stiffness = (10000;"),
    ] {
        let found = errors(&hop_with(from, to));
        assert_eq!(codes(&found), ["EG100"], "{to}");
    }
}

/// A misspelt to-point is one error too, wherever it stands: what the edge was meant to
/// reach (the name "did you mean" offers) is not also unreachable.
#[test]
fn a_misspelt_to_point_is_one_error() {
    for (from, to, code) in [
        ("E1 -> E2;", "E1 -> e2;", "EG101"),
        ("E2 -> Ea predict", "E2 -> EA predict", "EG101"),
        ("E1 -> C11.peak by", "E1 -> C1l.peak by", "EG101"),
        ("C12.end -> C13.start", "C12.end -> Cl3.start", "EG101"),
        ("E1 -> C11.peak by", "E1 -> C11.paek by", "EG103"),
        ("E1 -> C11.peak by", "E1 -> C11 by", "EG104"),
        // In a statement that does not parse, the syntax error alone.
        ("E1 -> C21.peak by", "E1 -> C2l.peak by by", "EG100"),
    ] {
        let found = errors(&hop_with(from, to));
        assert_eq!(codes(&found), [code], "{to}");
    }
}

/// Comparing two conditions is one mistake, whatever the operator: one EG110 on the
/// comparison, none more where a chain repeats it.
#[test]
fn a_comparison_of_two_conditions_is_one_error() {
    for to in [
        "contact(L3) == true",
        "contact(L3) != false",
        "false == contact(L3)",
        "contact(L3) >= contact()",
        "(L3.z < 0.1) == contact(L3)",
        "contact(L3) == true == true",
    ] {
        let found = errors(&hop_with("when contact(L3);", &format!("when {to};")));
        assert_eq!(codes(&found), ["EG110"], "{to}");
        assert!(
            found[0].message.contains("both sides are conditions"),
            "{to}"
        );
    }
}

/// A control node that does not parse may be written `on` any port: no port is unused
/// (EG200) for it.
#[test]
fn a_broken_control_node_leaves_the_ports_alone() {
    let source = "world hopper { }\nport u1 -> J1;\nstart Es;\nend Ee when t > 1;\nEs -> Ee;\n\
                  control C1 on u1 = bell(width_b: 0.1, width_f: 0.1, peak: 1 +);\n\
                  Es -> C1.start;\nmaximize at Ee: height;\n";
    assert_eq!(codes(&check_source(source).diagnostics), ["EG100"]);
}

/// An edge left out for an error does not make what it places unreachable.
#[test]
fn an_edge_rejected_for_its_form_is_one_error() {
    let found = errors(&hop_with("E2 -> Ea predict", "E2.peak -> Ea predict"));
    assert_eq!(codes(&found), ["EG104"]);
}

/// `learn` in a prediction is EG116; the prediction is still there, so the leads from
/// its event are not reported as leading an unpredicted event (EG003).
#[test]
fn learn_in_a_prediction_is_one_error() {
    let found = errors(&hop_with(
        "Es -> E1 predict (sqrt(2 * g * clearance + L0.vz^2) + L0.vz) / g;",
        "Es -> E1 predict learn 0.3 in [0.1, 0.5];",
    ));
    assert_eq!(codes(&found), ["EG116"]);
}

fn short(source: &str) -> String {
    diag::render_short(&check_source(source).diagnostics, "f", source)
}

fn json(source: &str) -> String {
    let d = check_source(source).diagnostics;
    diag::render_json(vec![diag::json_file(&d, "f", source)], false)
}

fn human(source: &str) -> String {
    let style = HumanStyle {
        color: false,
        width: Some(100),
    };
    diag::render_human(&check_source(source).diagnostics, "f", source, style)
}

/// A file whose lines end in a lone `\r` reads as the same file with `\n`: `//`
/// comments end at the `\r`, and every rendering counts the same lines and columns.
#[test]
fn a_lone_carriage_return_is_a_line_break() {
    let lf = hop_with("E1 -> E2;", "E9 -> E2;");
    let cr = lf.replace('\n', "\r");
    assert_eq!(short(&cr), short(&lf));
    assert_eq!(short(&lf), "f:61:1: error[EG101]: unknown node `E9`\n");
    assert_eq!(json(&cr), json(&lf));
    assert_eq!(human(&cr), human(&lf));
    assert!(
        check_source(&hop().replace('\n', "\r"))
            .diagnostics
            .is_empty()
    );
}

/// Control characters read from the file never reach the terminal raw.
#[test]
fn control_characters_are_escaped_in_every_rendering() {
    let source = hop_with("E1 -> E2;", "E1 -> E2 \u{1b}\u{7};");
    let found = check_source(&source).diagnostics;
    assert!(!found.is_empty());
    assert!(found[0].message.contains('\u{1b}'), "{}", found[0].message);
    for (what, out) in [
        ("short", short(&source)),
        ("human", human(&source)),
        ("json", json(&source)),
    ] {
        assert!(!out.contains(['\u{1b}', '\u{7}']), "{what}: {out}");
    }
    assert!(
        short(&source).contains("found `\\u{1b}`"),
        "{}",
        short(&source)
    );
    assert!(
        json(&source).contains("found `\\u001b`"),
        "{}",
        json(&source)
    );
}
