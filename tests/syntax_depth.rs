//! No input overflows the stack: nesting past the parser's limits is one syntax error
//! (`TooDeep`), for the parser and for every command, however deep the input goes.

use std::process::Command;

use egc::syntax::ast::{Limit, SyntaxErrorKind};
use egc::syntax::{MAX_DEPTH, MAX_OPERATORS, parse, parse_expr};

/// Expressions nested `n` deep in each way the grammar nests (a `learn` inside a
/// `learn`'s initial value, brackets, calls, ranges, prefix operators), and the limit
/// each breaks.
fn nested(n: usize) -> Vec<(String, Limit)> {
    vec![
        (format!("{}1", "learn ".repeat(n)), Limit::Learn),
        (
            format!("{}1{}", "learn ".repeat(n), " in [0, 1]".repeat(n)),
            Limit::Learn,
        ),
        (
            format!("{}1{}", "(".repeat(n), ")".repeat(n)),
            Limit::Brackets,
        ),
        (format!("{}1", "(".repeat(n)), Limit::Brackets),
        (format!("{}1", "f(".repeat(n)), Limit::Brackets),
        (format!("{}1", "learn [".repeat(n)), Limit::Brackets),
        (format!("{}x", "-".repeat(n)), Limit::Operators),
        (format!("{}x", "!".repeat(n)), Limit::Operators),
        (format!("{}x", "- !".repeat(n)), Limit::Operators),
        (format!("{}x", "learn -".repeat(n)), Limit::Learn),
    ]
}

/// The deep expression in each kind of statement that holds an expression.
fn statements(expr: &str) -> [String; 6] {
    [
        format!("maximize: {expr};"),
        format!("event E when {expr};"),
        format!("E1 -> E2 by {expr};"),
        format!("control C on u = bell(a: {expr});"),
        format!("world w {{ gravity = {expr}; }}"),
        format!("learn {{ runs = {expr}; }}"),
    ]
}

#[test]
fn deep_nesting_is_one_too_deep_error() {
    for n in [8_000, 100_000] {
        for (expr, limit) in nested(n) {
            let short = &expr[..40];
            for statement in statements(&expr) {
                let source = format!("port u -> J1;\n{statement}\nstart Es;\n");
                let file = parse(&source);
                let kinds: Vec<_> = file.errors.iter().map(|e| e.kind).collect();
                assert_eq!(kinds, [SyntaxErrorKind::TooDeep(limit)], "{n}: {short}");
                // Only the deep statement is lost; in a block, only its deep entry (a
                // robot of many links is a long block of short entries).
                let kept = if statement.ends_with('}') { 3 } else { 2 };
                assert_eq!(
                    file.items.len(),
                    kept,
                    "{n}: {short} in {}",
                    &statement[..20]
                );
            }
            let Err(e) = parse_expr(&expr) else {
                panic!("{n}: {short} parsed");
            };
            assert_eq!(e.kind, SyntaxErrorKind::TooDeep(limit), "{n}: {short}");
        }
    }
}

#[test]
fn the_messages_name_the_limit() {
    let message = |expr: &str| {
        parse(&format!("maximize: {expr};"))
            .errors
            .first()
            .map(|e| e.message.clone())
    };
    let n = MAX_OPERATORS + 1;
    assert_eq!(
        message(&format!("{}1", "learn ".repeat(n))).as_deref(),
        Some("`learn` nested more than 64 deep")
    );
    assert_eq!(
        message(&format!("{}1", "(".repeat(n))).as_deref(),
        Some("brackets nested more than 64 deep")
    );
    assert_eq!(
        message(&format!("{}1", "-".repeat(n))).as_deref(),
        Some("statement too long: more than 1000 operators")
    );
}

/// Up to the limits, nesting is read, and checking it stays on a test thread's small
/// stack: the limits protect the later passes, not only the parser.
#[test]
fn nesting_up_to_the_limits_is_read_and_checked() {
    let d = MAX_DEPTH;
    let expr = format!(
        "{}{}1{}{}",
        "learn ".repeat(d),
        "(".repeat(d),
        ")".repeat(d),
        " in [0, 1]".repeat(d)
    );
    let file = parse(&format!("maximize: {expr};"));
    assert!(file.errors.is_empty(), "{:?}", file.errors.first());
    assert!(parse_expr(&expr).is_ok());
    let checked = egc::check::check_source(&format!("maximize: {expr};"));
    assert!(checked.diagnostics.iter().all(|d| d.code != "EG100"));
    // One more `learn` is too deep; many side by side are not nested.
    let file = parse(&format!("maximize: learn {expr} in [0, 1];"));
    let kinds: Vec<_> = file.errors.iter().map(|e| e.kind).collect();
    assert_eq!(kinds, [SyntaxErrorKind::TooDeep(Limit::Learn)]);
    let side_by_side = vec!["learn 1 in [0, 2]"; 2 * d].join(" + ");
    assert!(
        parse(&format!("maximize: {side_by_side};"))
            .errors
            .is_empty()
    );
    // A member named `in` closes no `learn`.
    let members = format!("{}1", "learn x.in + ".repeat(d + 1));
    let kinds: Vec<_> = parse(&format!("maximize: {members};"))
        .errors
        .iter()
        .map(|e| e.kind)
        .collect();
    assert_eq!(kinds, [SyntaxErrorKind::TooDeep(Limit::Learn)]);
}

/// Every command reads the file through the parser: `check` and `fmt` report the
/// error and exit 1, killed by no signal.
#[test]
fn commands_report_deep_nesting_and_exit_1() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    for n in [8_000, 100_000] {
        for (i, (expr, _)) in nested(n).into_iter().enumerate() {
            let path = dir.path().join(format!("deep_{n}_{i}.egraph"));
            std::fs::write(&path, format!("maximize: {expr};\n")).expect("written");
            for args in [
                &["check"][..],
                &["check", "--format", "short"],
                &["fmt", "--check"],
            ] {
                let out = Command::new(env!("CARGO_BIN_EXE_egc"))
                    .args(args)
                    .arg(&path)
                    .env("NO_COLOR", "1")
                    .output()
                    .expect("egc runs");
                // The short format goes to standard output, the report to standard error.
                let said =
                    String::from_utf8_lossy(&out.stdout) + String::from_utf8_lossy(&out.stderr);
                assert_eq!(out.status.code(), Some(1), "{args:?} {n} #{i}: {said:.300}");
                assert!(said.contains("EG100"), "{args:?} {n} #{i}: {said:.300}");
                assert!(
                    said.contains("nested more than") || said.contains("statement too long"),
                    "{args:?} {n} #{i}: {said:.300}"
                );
            }
        }
    }
}
