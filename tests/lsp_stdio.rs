//! `egc lsp` as an editor starts it: framed JSON-RPC on stdin, answers on stdout, exit
//! status 0 after `shutdown` and `exit`, 1 without `shutdown`; and as a careless or
//! hostile client finds it: broken frames and bodies are answered with JSON-RPC errors
//! and the server goes on serving.

use std::process::Output;

use assert_cmd::Command;
use egc::lsp::MAX_CONTENT_LENGTH;
use serde_json::{Value, json};

fn frame(message: &Value) -> String {
    raw(&message.to_string())
}

/// A frame around any body, JSON or not.
fn raw(body: &str) -> String {
    format!("Content-Length: {}\r\n\r\n{body}", body.len())
}

/// The JSON bodies of a framed stream, read frame by frame (a body may itself say
/// `Content-Length: `).
fn bodies(mut stream: &[u8]) -> Vec<Value> {
    let mut out = Vec::new();
    while let Some(end) = stream.windows(4).position(|w| w == b"\r\n\r\n") {
        let header = String::from_utf8_lossy(&stream[..end]);
        let len: usize = header
            .strip_prefix("Content-Length: ")
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("not a frame's header: {header:?}"));
        let body = &stream[end + 4..end + 4 + len];
        out.push(serde_json::from_slice(body).expect("a JSON body"));
        stream = &stream[end + 4 + len..];
    }
    assert!(stream.is_empty(), "trailing output: {stream:?}");
    out
}

fn egc_lsp(input: impl Into<Vec<u8>>) -> (Output, Vec<Value>) {
    let out = Command::cargo_bin("egc")
        .expect("the binary is built")
        .arg("lsp")
        .write_stdin(input)
        .timeout(std::time::Duration::from_secs(60))
        .output()
        .expect("egc lsp runs");
    let messages = bodies(&out.stdout);
    (out, messages)
}

fn initialize() -> String {
    frame(&json!({"jsonrpc": "2.0", "id": 1, "method": "initialize",
                  "params": {"capabilities": {}}}))
        + &frame(&json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}))
}

fn hover(id: i64) -> String {
    frame(
        &json!({"jsonrpc": "2.0", "id": id, "method": "textDocument/hover", "params": {
        "textDocument": {"uri": "file:///a.egraph"}, "position": {"line": 1, "character": 16}}}),
    )
}

fn shutdown_and_exit() -> String {
    frame(&json!({"jsonrpc": "2.0", "id": 99, "method": "shutdown"}))
        + &frame(&json!({"jsonrpc": "2.0", "method": "exit"}))
}

/// The error responses, in order, as (id, code).
fn errors(messages: &[Value]) -> Vec<(Value, i64)> {
    messages
        .iter()
        .filter(|m| m.get("error").is_some())
        .map(|m| (m["id"].clone(), m["error"]["code"].as_i64().unwrap_or(0)))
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
    let (out, messages) = egc_lsp(input);
    assert!(out.status.success(), "{out:?}");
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

#[test]
fn broken_bodies_get_errors_and_the_server_goes_on() {
    let input = initialize()
        // Not JSON: a parse error, with no id to answer.
        + &raw("{\"jsonrpc\": \"2.0\", \"id\": 2, \"method\"")
        // JSON, but not a request: invalid request, with the id when there is one.
        + &raw("[1, 2, 3]")
        + &raw("\"hello\"")
        + &raw("{\"jsonrpc\": \"2.0\", \"id\": 3}")
        + &raw("{\"jsonrpc\": \"2.0\", \"id\": 4, \"method\": 17}");
    // Not UTF-8.
    let mut bytes = input.into_bytes();
    bytes.extend(b"Content-Length: 2\r\n\r\n\xff\xfe");
    bytes.extend((hover(5) + &shutdown_and_exit()).into_bytes());
    let (out, messages) = egc_lsp(bytes);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        errors(&messages),
        vec![
            (Value::Null, -32700),
            (Value::Null, -32600),
            (Value::Null, -32600),
            (json!(3), -32600),
            (json!(4), -32600),
            (Value::Null, -32700),
        ],
        "{messages:?}"
    );
    let answered = messages
        .iter()
        .find(|m| m["id"] == 5)
        .expect("hover after them");
    assert_eq!(answered["result"], Value::Null, "{answered}");
    assert!(
        messages
            .iter()
            .any(|m| m["id"] == 99 && m["result"].is_null())
    );
}

#[test]
fn broken_headers_get_errors_and_the_server_finds_the_next_frame() {
    let body = json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}).to_string();
    let input = initialize()
        // No Content-Length: the body's end is unknown; the next frame is found by its
        // header.
        + "Content-Type: application/vscode-jsonrpc; charset=utf-8\r\n\r\n"
        + &body
        + &hover(2)
        // A length that is not a number.
        + "Content-Length: twelve\r\n\r\n"
        + &body
        + &hover(3)
        // Junk before a frame, with and without a line break.
        + "hello\r\n"
        + &hover(4)
        + "junk"
        + &hover(5)
        + &shutdown_and_exit();
    let (out, messages) = egc_lsp(input);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        errors(&messages),
        vec![
            (Value::Null, -32700),
            (Value::Null, -32700),
            (Value::Null, -32700),
            (Value::Null, -32700),
        ],
        "{messages:?}"
    );
    for id in 2..=5 {
        let answered = messages.iter().find(|m| m["id"] == id);
        assert!(answered.is_some(), "request {id} is answered: {messages:?}");
    }
}

#[test]
fn a_length_beyond_the_cap_is_refused_without_allocating_it() {
    // 10^15 bytes cannot be allocated: a server that tried would abort. It answers, and
    // discarding the claimed body runs into the end of the input, which ends the session.
    let input = initialize() + "Content-Length: 1000000000000000\r\n\r\n{\"jsonrpc\": \"2.0\"}";
    let (out, messages) = egc_lsp(input);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    assert_eq!(
        errors(&messages),
        vec![(Value::Null, -32600)],
        "{messages:?}"
    );
    let message = messages
        .iter()
        .find_map(|m| m["error"]["message"].as_str())
        .unwrap_or("");
    assert!(message.contains("1000000000000000"), "{message}");
    assert!(message.contains("64 MiB"), "{message}");
}

#[test]
fn a_body_beyond_the_cap_is_skipped_and_the_next_frame_is_served() {
    let len = MAX_CONTENT_LENGTH as usize + 1;
    let mut input = initialize().into_bytes();
    input.extend(format!("Content-Length: {len}\r\n\r\n").bytes());
    input.resize(input.len() + len, b' ');
    input.extend((hover(2) + &shutdown_and_exit()).bytes());
    let (out, messages) = egc_lsp(input);
    assert!(out.status.success(), "{out:?}");
    assert_eq!(
        errors(&messages),
        vec![(Value::Null, -32600)],
        "{messages:?}"
    );
    assert!(messages.iter().any(|m| m["id"] == 2), "{messages:?}");
}

#[test]
fn after_shutdown_requests_are_invalid_and_only_exit_ends_the_server() {
    let input = initialize()
        + &frame(&json!({"jsonrpc": "2.0", "id": 2, "method": "shutdown"}))
        + &hover(3)
        + &frame(&json!({"jsonrpc": "2.0", "id": 4, "method": "shutdown"}))
        + &frame(&json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
            "textDocument": {"uri": "file:///a.egraph", "languageId": "egraph",
                             "version": 1, "text": "start Es;"}}}))
        + &frame(&json!({"jsonrpc": "2.0", "method": "exit"}))
        // Nothing after `exit` is read.
        + &hover(5);
    let (out, messages) = egc_lsp(input);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let shutdown = messages.iter().find(|m| m["id"] == 2).expect("answered");
    assert_eq!(shutdown["result"], Value::Null, "{shutdown}");
    assert!(shutdown.get("error").is_none(), "{shutdown}");
    assert_eq!(
        errors(&messages),
        vec![(json!(3), -32600), (json!(4), -32600)],
        "{messages:?}"
    );
    // No diagnostics for a document opened after shutdown, no answer after exit.
    assert!(
        messages.iter().all(|m| m.get("method").is_none()),
        "{messages:?}"
    );
    assert!(messages.iter().all(|m| m["id"] != 5), "{messages:?}");
}

#[test]
fn exit_without_shutdown_is_status_1() {
    let input = initialize() + &frame(&json!({"jsonrpc": "2.0", "method": "exit"}));
    let (out, _) = egc_lsp(input);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    // The input ending without `shutdown` is the client gone: the same.
    let (out, _) = egc_lsp(initialize());
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    // And after `shutdown` the end of the input is a clean end.
    let input = initialize() + &frame(&json!({"jsonrpc": "2.0", "id": 2, "method": "shutdown"}));
    let (out, _) = egc_lsp(input);
    assert_eq!(out.status.code(), Some(0), "{out:?}");
}

#[test]
fn requests_before_initialize_are_refused() {
    let input = hover(1)
        + &frame(&json!({"jsonrpc": "2.0", "id": 2, "method": "initialize",
                         "params": {"capabilities": {}}}))
        + &shutdown_and_exit();
    let (out, messages) = egc_lsp(input);
    assert!(out.status.success(), "{out:?}");
    // -32002: server not initialized.
    assert_eq!(errors(&messages), vec![(json!(1), -32002)], "{messages:?}");
    let init = messages.iter().find(|m| m["id"] == 2).expect("answered");
    assert!(init["result"]["capabilities"].is_object(), "{init}");
}

#[test]
fn help_lists_what_the_server_offers() {
    let out = Command::cargo_bin("egc")
        .expect("the binary is built")
        .args(["lsp", "--help"])
        .output()
        .expect("egc lsp --help runs");
    assert!(out.status.success(), "{out:?}");
    let help = String::from_utf8_lossy(&out.stdout);
    for offered in [
        "diagnostics",
        "hover",
        "go to definition",
        "find references",
        "rename",
        "completion",
        "formatting",
        "outline",
    ] {
        assert!(help.contains(offered), "`{offered}` is not in:\n{help}");
    }
    let cap = format!("{} MiB", MAX_CONTENT_LENGTH >> 20);
    assert!(help.contains(&cap), "the cap `{cap}` is not in:\n{help}");
    assert!(help.contains("Exit status"), "{help}");
}
