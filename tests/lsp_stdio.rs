//! `egc lsp` as an editor starts it: framed JSON-RPC on stdin, answers on stdout, exit
//! status 0 after `shutdown` and `exit`.

use assert_cmd::Command;
use serde_json::{Value, json};

fn frame(message: &Value) -> String {
    let body = message.to_string();
    format!("Content-Length: {}\r\n\r\n{body}", body.len())
}

/// The JSON bodies of a framed stream.
fn bodies(stream: &str) -> Vec<Value> {
    stream
        .split("Content-Length: ")
        .filter_map(|part| part.split_once("\r\n\r\n"))
        .filter_map(|(len, rest)| {
            let len: usize = len.trim().parse().ok()?;
            serde_json::from_str(rest.get(..len)?).ok()
        })
        .collect()
}

#[test]
fn a_session_over_stdio() {
    let text = "start Es;\nend Ee when L0.vz <= 0;\nEs -> Ee;\nEs -> E7;\n";
    let input = [
        json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}}),
        json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}),
        json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument":
            {"uri": "file:///a.egraph", "languageId": "egraph", "version": 1, "text": text}}}),
        json!({"jsonrpc": "2.0", "id": 2, "method": "textDocument/hover", "params": {
            "textDocument": {"uri": "file:///a.egraph"}, "position": {"line": 1, "character": 16}}}),
        json!({"jsonrpc": "2.0", "id": 3, "method": "shutdown"}),
        json!({"jsonrpc": "2.0", "method": "exit"}),
    ]
    .iter()
    .map(frame)
    .collect::<String>();
    let out = Command::cargo_bin("egc")
        .expect("the binary is built")
        .arg("lsp")
        .write_stdin(input)
        .timeout(std::time::Duration::from_secs(20))
        .output()
        .expect("egc lsp runs");
    assert!(out.status.success(), "{out:?}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let messages = bodies(&stdout);
    let by_id = |id: i64| messages.iter().find(|m| m["id"] == id).cloned();
    let init = by_id(1).expect("initialize is answered");
    assert_eq!(init["result"]["capabilities"]["hoverProvider"], true);
    let published = messages
        .iter()
        .find(|m| m["method"] == "textDocument/publishDiagnostics")
        .expect("diagnostics are published");
    assert_eq!(published["params"]["diagnostics"][0]["code"], "EG101");
    let hover = by_id(2).expect("hover is answered");
    let shown = hover["result"]["contents"]["value"].as_str().unwrap_or("");
    assert!(shown.starts_with("`L0.vz`: vertical velocity"), "{hover}");
    assert!(by_id(3).is_some());
}
