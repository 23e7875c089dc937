//! Recorded request/response pairs: each `tests/lsp/*.json` fixture opens a file and
//! sends requests at positions given as a needle in the text; the snapshot shows the
//! published diagnostics, and for every request the line with the cursor, the request
//! and the server's response.

#[path = "lsp/client.rs"]
mod client;

use client::{Client, URI, position_of};
use serde::Deserialize;
use serde_json::{Value, json};

#[derive(Deserialize)]
struct Fixture {
    /// A file of the package (`examples/thesis/hop.egraph`), or the text itself.
    file: Option<String>,
    text: Option<String>,
    requests: Vec<FixtureRequest>,
}

#[derive(Deserialize)]
struct FixtureRequest {
    method: String,
    /// The cursor: before the `nth` character of the first occurrence of `at`.
    at: String,
    nth: usize,
    /// `textDocument/rename`: the new name.
    #[serde(default)]
    new_name: Option<String>,
}

/// The cursor's line, with `‸` where the cursor is.
fn cursor_line(text: &str, line: u32, character: u32) -> String {
    let line_text = text.lines().nth(line as usize).unwrap_or("");
    let mut out = String::new();
    let mut units = 0;
    for c in line_text.chars() {
        if units == character as usize {
            out.push('‸');
        }
        out.push(c);
        units += c.len_utf16();
    }
    if units <= character as usize {
        out.push('‸');
    }
    out
}

#[test]
fn fixtures() {
    insta::glob!("lsp/*.json", |path| {
        let fixture: Fixture =
            serde_json::from_str(&std::fs::read_to_string(path).expect("fixture is readable"))
                .expect("fixture parses");
        let text = match (&fixture.file, &fixture.text) {
            (Some(file), _) => {
                std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file))
                    .expect("file is readable")
            }
            (None, Some(text)) => text.clone(),
            (None, None) => panic!("a fixture needs `file` or `text`"),
        };
        let mut client = Client::start();
        let diagnostics = client.open(&text);
        let mut exchanges = Vec::new();
        for r in &fixture.requests {
            let (line, character) = position_of(&text, &r.at, r.nth);
            let params = if r.method == "textDocument/documentSymbol" {
                json!({"textDocument": {"uri": URI}})
            } else if r.method == "textDocument/formatting" {
                json!({"textDocument": {"uri": URI},
                       "options": {"tabSize": 4, "insertSpaces": true}})
            } else if r.method == "textDocument/references" {
                json!({"textDocument": {"uri": URI},
                       "position": {"line": line, "character": character},
                       "context": {"includeDeclaration": true}})
            } else if r.method == "textDocument/rename" {
                json!({"textDocument": {"uri": URI},
                       "position": {"line": line, "character": character},
                       "newName": r.new_name.as_deref().expect("a rename needs `new_name`")})
            } else {
                json!({"textDocument": {"uri": URI},
                       "position": {"line": line, "character": character}})
            };
            let response = client.request(&r.method, params.clone());
            exchanges.push(json!({
                "cursor": cursor_line(&text, line, character),
                "request": {"method": r.method, "params": params},
                "response": response,
            }));
        }
        client.shutdown();
        let transcript: Value = json!({"diagnostics": diagnostics, "exchanges": exchanges});
        insta::assert_json_snapshot!(transcript);
    });
}
