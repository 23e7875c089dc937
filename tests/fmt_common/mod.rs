//! Helpers shared by the `fmt` tests: the AST without spans, the comment texts.

use egc::syntax::{self, ast};

/// The AST's debug form with every span removed, so that two files that differ only
/// in layout compare equal.
pub fn ast_without_spans(file: &ast::File) -> String {
    let text = format!("{:#?}", file.items);
    let mut out = String::with_capacity(text.len());
    let mut rest = text.as_str();
    // Spans print as `Span {\n start: N,\n end: N,\n }` in the pretty form; drop
    // every such group (and the `span: ` before it, if any).
    while let Some(i) = rest.find("Span {") {
        out.push_str(&rest[..i]);
        let after = &rest[i..];
        let close = after.find('}').map_or(after.len(), |j| j + 1);
        out.push_str("Span");
        rest = &after[close..];
    }
    out.push_str(rest);
    out
}

/// The comments' texts in order, each line without trailing blanks (the formatter
/// never leaves trailing whitespace, not even inside a block comment).
pub fn comment_texts(file: &ast::File) -> Vec<String> {
    file.comments
        .iter()
        .map(|c| {
            c.text
                .lines()
                .map(str::trim_end)
                .collect::<Vec<_>>()
                .join("\n")
        })
        .collect()
}

/// Format `source` and check what every formatted file must satisfy: it parses, to
/// the same AST modulo spans, with the same comments in the same order, and
/// formatting it again changes nothing. Returns the formatted text (None when the
/// source has syntax errors, which the formatter must refuse).
pub fn format_and_verify(source: &str) -> Option<String> {
    let before = syntax::parse(source);
    let formatted = match egc::fmt::format_source(source) {
        Ok(f) => f,
        Err(errors) => {
            assert!(!before.errors.is_empty(), "refused a file that parses");
            assert_eq!(errors, before.errors);
            return None;
        }
    };
    assert!(
        before.errors.is_empty(),
        "formatted a file with syntax errors"
    );
    let after = syntax::parse(&formatted);
    assert!(
        after.errors.is_empty(),
        "formatted text does not parse: {:?}\n{formatted}",
        after.errors
    );
    assert_eq!(
        ast_without_spans(&before),
        ast_without_spans(&after),
        "the AST changed:\n{formatted}"
    );
    assert_eq!(
        comment_texts(&before),
        comment_texts(&after),
        "comments lost or reordered:\n{formatted}"
    );
    let again = egc::fmt::format_source(&formatted).expect("formatted text parses");
    assert_eq!(formatted, again, "not idempotent");
    for line in formatted.lines() {
        assert_eq!(line, line.trim_end(), "trailing whitespace in {line:?}");
    }
    Some(formatted)
}
