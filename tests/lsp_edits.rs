//! The server never crashes on a half-typed file: random edits of the examples through
//! `didChange` (whole texts, and ranges that may lie outside the text), each followed
//! by requests at random positions; every request gets its response, every change its
//! diagnostics, and every published range lies inside the text.

#[path = "lsp/client.rs"]
mod client;

use client::{Client, URI};
use proptest::prelude::*;
use serde_json::{Value, json};

const EXAMPLES: [&str; 3] = [
    include_str!("../examples/thesis/hop.egraph"),
    include_str!("../examples/thesis/hop_loose_hip.egraph"),
    include_str!("../examples/thesis/hop_loose_hip_balance.egraph"),
];

/// What a typist inserts: pieces of the language, brackets left open, non-ASCII text.
const FRAGMENTS: &[&str] = &[
    "",
    ";",
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    "\"",
    "learn ",
    "learn 0.1 in [",
    "C11.",
    "L0.",
    "->",
    " -> ",
    "by -",
    "predict ",
    "é",
    "着地",
    "🦘",
    "\n",
    "/*",
    "*/",
    "//",
    " ",
    "E1",
    "event E9 \"",
    "control C9 on ",
    "maximize at ",
    "0.1",
    "^",
    "!",
    "&&",
    "\r\n",
];

#[derive(Clone, Debug)]
struct Edit {
    /// Where, as a fraction of the text's length.
    at: f64,
    delete: usize,
    insert: &'static str,
}

fn edit() -> impl Strategy<Value = Edit> {
    (0.0..=1.0f64, 0usize..40, prop::sample::select(FRAGMENTS))
        .prop_map(|(at, delete, insert)| Edit { at, delete, insert })
}

/// Apply an edit at character boundaries; returns the offset just after the insertion.
fn apply(text: &mut String, e: &Edit) -> usize {
    let mut start = ((text.len() as f64) * e.at) as usize;
    start = start.min(text.len());
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut end = (start + e.delete).min(text.len());
    while !text.is_char_boundary(end) {
        end += 1;
    }
    text.replace_range(start..end, e.insert);
    start + e.insert.len()
}

/// (line, UTF-16 character) of a byte offset at a character boundary.
fn position(text: &str, offset: usize) -> (u32, u32) {
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let character = before[start..].encode_utf16().count();
    (line as u32, character as u32)
}

/// Each line's length in UTF-16 units (what a position's character may reach).
fn line_lengths(text: &str) -> Vec<usize> {
    text.split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l).encode_utf16().count())
        .collect()
}

fn assert_inside(range: &Value, lines: &[usize], text: &str) {
    for end in ["start", "end"] {
        let line = range[end]["line"].as_u64().unwrap_or(u64::MAX) as usize;
        let character = range[end]["character"].as_u64().unwrap_or(u64::MAX) as usize;
        assert!(
            line < lines.len() && character <= lines[line],
            "{range} outside the text:\n{text}"
        );
    }
}

fn ask_everything(client: &mut Client, line: u32, character: u32) {
    for method in [
        "textDocument/hover",
        "textDocument/definition",
        "textDocument/completion",
    ] {
        let r = client.at(method, line, character);
        assert!(r.get("error").is_none(), "{method}: {r}");
    }
    let r = client.request(
        "textDocument/formatting",
        json!({"textDocument": {"uri": URI},
               "options": {"tabSize": 4, "insertSpaces": true}}),
    );
    assert!(r.get("error").is_none(), "formatting: {r}");
    let r = client.request(
        "textDocument/documentSymbol",
        json!({"textDocument": {"uri": URI}}),
    );
    assert!(r.get("error").is_none(), "documentSymbol: {r}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn random_edits_of_the_examples_are_answered(
        example in 0usize..EXAMPLES.len(),
        edits in prop::collection::vec(edit(), 1..12),
        cursors in prop::collection::vec((0u32..200, 0u32..120), 12),
    ) {
        let mut text = EXAMPLES[example].to_string();
        let mut client = Client::start();
        client.open(&text);
        for (i, e) in edits.iter().enumerate() {
            let typed = apply(&mut text, e);
            let version = i32::try_from(i + 2).unwrap_or(i32::MAX);
            let published = client.change(version, &text);
            prop_assert_eq!(&published["version"], &json!(version));
            let lines = line_lengths(&text);
            for d in published["diagnostics"].as_array().into_iter().flatten() {
                assert_inside(&d["range"], &lines, &text);
                for r in d["relatedInformation"].as_array().into_iter().flatten() {
                    assert_inside(&r["location"]["range"], &lines, &text);
                }
            }
            let (line, character) = cursors[i];
            ask_everything(&mut client, line, character);
            // And right after the edit, where a typist's cursor is.
            let (line, character) = position(&text, typed);
            ask_everything(&mut client, line, character);
        }
        client.shutdown();
    }

    #[test]
    fn range_changes_anywhere_are_answered(
        example in 0usize..EXAMPLES.len(),
        changes in prop::collection::vec(
            ((0u32..200, 0u32..200), (0u32..200, 0u32..200), prop::sample::select(FRAGMENTS)),
            1..12,
        ),
    ) {
        let mut client = Client::start();
        client.open(EXAMPLES[example]);
        for (i, ((l0, c0), (l1, c1), insert)) in changes.iter().enumerate() {
            let version = i32::try_from(i + 2).unwrap_or(i32::MAX);
            client.notify(
                "textDocument/didChange",
                json!({"textDocument": {"uri": URI, "version": version},
                       "contentChanges": [{
                           "range": {"start": {"line": l0, "character": c0},
                                     "end": {"line": l1, "character": c1}},
                           "text": insert}]}),
            );
            let published = client.diagnostics();
            prop_assert_eq!(&published["version"], &json!(version));
            ask_everything(&mut client, *l0, *c1);
        }
        client.shutdown();
    }
}
