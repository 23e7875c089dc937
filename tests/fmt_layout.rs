//! `egc fmt` layout: snapshots of formatted fixtures (`tests/fmt/*.egraph`), each also
//! checked for idempotence, the same AST and the same comments; the shipped examples
//! are in canonical form.

mod fmt_common;

use std::path::Path;

use fmt_common::format_and_verify;

#[test]
fn fixtures() {
    insta::glob!("fmt/*.egraph", |path| {
        let source = std::fs::read_to_string(path).expect("fixture is readable");
        let formatted = format_and_verify(&source).expect("fixture has no syntax error");
        insta::assert_snapshot!(formatted);
    });
}

#[test]
fn examples_are_canonical() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut seen = 0;
    let entries = std::fs::read_dir(&root)
        .expect("examples/ exists")
        .chain(std::fs::read_dir(root.join("thesis")).expect("examples/thesis/ exists"));
    for entry in entries {
        let path = entry.expect("directory entry").path();
        if path.extension().and_then(|e| e.to_str()) != Some("egraph") {
            continue;
        }
        seen += 1;
        let source = std::fs::read_to_string(&path).expect("example is readable");
        let formatted = format_and_verify(&source).expect("example parses");
        assert!(
            formatted == source,
            "{} is not in canonical form: run `egc fmt` on it",
            path.display()
        );
    }
    assert!(seen >= 3, "only {seen} examples found");
}

#[test]
fn long_lines_break_within_the_limit() {
    // The fixtures' broken control nodes and objectives stay within 100 columns,
    // except for the line holding a label that alone is longer.
    insta::glob!("fmt/*.egraph", |path| {
        let source = std::fs::read_to_string(path).expect("fixture is readable");
        let formatted = format_and_verify(&source).expect("fixture has no syntax error");
        for line in formatted.lines() {
            if line.chars().count() > egc::fmt::MAX_WIDTH {
                assert!(
                    line.contains('"') || line.contains("//"),
                    "{}: overlong line {line:?}",
                    path.display()
                );
            }
        }
    });
}

#[test]
fn syntax_errors_are_refused() {
    let source = "port u1 -> J1\nstart Es;\nend Ee when ;\n";
    let errors = egc::fmt::format_source(source).expect_err("broken file");
    assert_eq!(errors.len(), 2, "{errors:?}");
}

#[test]
fn layout_rules() {
    // Independent of the printer: the expected text is written out by hand.
    let cases = [
        ("port   u1->J1 ;", "port u1 -> J1;\n"),
        (
            "start Es;end Ee when t>1;",
            "start Es;\nend Ee when t > 1;\n",
        ),
        ("E1->C1.peak by -(1+2)^2;", "E1 -> C1.peak by -(1 + 2)^2;\n"),
        ("E1 -> Ee predict 2^-x^2;", "E1 -> Ee predict 2^-x^2;\n"),
        ("maximize:1.50e0+.5;", "maximize: 1.50e0 + .5;\n"),
        // The running aggregates are calls like any other.
        (
            "end Ee when ever(contact(L3))&&!always(J1.q<1);",
            "end Ee when ever(contact(L3)) && !always(J1.q < 1);\n",
        ),
        (
            "maximize:max_ever(L0.z-min_ever(L0.z));",
            "maximize: max_ever(L0.z - min_ever(L0.z));\n",
        ),
        (
            "learn{runs=1;optimizer=mgg-spx;}",
            "learn {\n    runs = 1;\n    optimizer = mgg-spx;\n}\n",
        ),
        (
            "a -> b; // x\nc -> dd; // y\n",
            "a -> b;   // x\nc -> dd;  // y\n",
        ),
        ("a -> b;\n\n\n\nc -> d;", "a -> b;\n\nc -> d;\n"),
        (
            "a -> b; // x\r\n\r\nc -> d;\r\n",
            "a -> b;  // x\n\nc -> d;\n",
        ),
        ("\u{feff}start Es;", "start Es;\n"),
        ("", ""),
        ("// only a comment   ", "// only a comment\n"),
    ];
    for (source, expected) in cases {
        let formatted = format_and_verify(source).expect("case parses");
        assert_eq!(formatted, expected, "formatting {source:?}");
    }
}
