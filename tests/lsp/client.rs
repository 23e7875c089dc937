//! A test client: runs `egc::lsp::serve` in a thread on a pair of pipes and speaks to
//! it as an editor would, in frames of bytes (so a test can also send broken ones).

#![allow(dead_code, reason = "each test file uses a part of the client")]

use std::io::{BufRead, BufReader, PipeWriter, Write};
use std::sync::mpsc::{self, Receiver};
use std::thread::JoinHandle;
use std::time::Duration;

use egc::lsp::Ended;
use lsp_server::Notification;
use serde_json::{Value, json};

/// How long a test waits for one message before it calls the server stuck.
const TIMEOUT: Duration = Duration::from_secs(20);

pub const URI: &str = "file:///test.egraph";

pub struct Client {
    /// The server's input; `None` once closed.
    input: Option<PipeWriter>,
    /// The server's messages, as JSON, in order.
    output: Receiver<Value>,
    server: Option<JoinHandle<Result<Ended, String>>>,
    next_id: i32,
    /// Notifications received while waiting for a response.
    pub notifications: Vec<Notification>,
}

impl Client {
    /// Start a server and do the initialize handshake.
    pub fn start() -> Self {
        let mut client = Client::unstarted();
        let init = client.request("initialize", json!({"capabilities": {}}));
        assert!(init.get("result").is_some(), "{init}");
        client.notify("initialized", json!({}));
        client
    }

    /// Start a server without the handshake.
    pub fn unstarted() -> Self {
        let (server_in, input) = std::io::pipe().expect("a pipe");
        let (output, server_out) = std::io::pipe().expect("a pipe");
        // The stack of the binary's main thread, where `egc lsp` serves.
        let server = std::thread::Builder::new()
            .stack_size(8 << 20)
            .spawn(move || egc::lsp::serve(server_in, server_out).map_err(|e| e.to_string()))
            .expect("a thread");
        let (sender, messages) = mpsc::channel();
        std::thread::spawn(move || {
            let mut output = BufReader::new(output);
            while let Some(message) = read_frame(&mut output) {
                if sender.send(message).is_err() {
                    break;
                }
            }
        });
        Client {
            input: Some(input),
            output: messages,
            server: Some(server),
            next_id: 0,
            notifications: Vec::new(),
        }
    }

    /// Send bytes as they are, broken frames included.
    pub fn send_raw(&mut self, bytes: &[u8]) {
        let input = self.input.as_mut().expect("the input is open");
        input.write_all(bytes).expect("server is gone");
        input.flush().expect("server is gone");
    }

    /// Send one message as a frame.
    pub fn send(&mut self, message: &Value) {
        self.send_raw(frame(message).as_bytes());
    }

    /// The next message from the server, whatever it is.
    pub fn next_message(&mut self) -> Value {
        self.output
            .recv_timeout(TIMEOUT)
            .unwrap_or_else(|e| panic!("no message from the server: {e}"))
    }

    /// Send a request and wait for its response (the whole JSON-RPC response).
    pub fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = self.next_id;
        let mut request = json!({"jsonrpc": "2.0", "id": id, "method": method});
        if !params.is_null() {
            request["params"] = params;
        }
        self.send(&request);
        self.response(id)
    }

    /// Wait for the response to request `id`, keeping notifications on the way.
    pub fn response(&mut self, id: i32) -> Value {
        loop {
            let message = self.next_message();
            if message.get("method").is_some() {
                let note = serde_json::from_value(message).expect("a notification");
                self.notifications.push(note);
            } else if message["id"] == id {
                return message;
            } else {
                panic!("unexpected message {message}");
            }
        }
    }

    pub fn notify(&mut self, method: &str, params: Value) {
        let mut note = json!({"jsonrpc": "2.0", "method": method});
        if !params.is_null() {
            note["params"] = params;
        }
        self.send(&note);
    }

    /// The next notification (one received earlier first).
    pub fn notification(&mut self) -> Notification {
        if !self.notifications.is_empty() {
            return self.notifications.remove(0);
        }
        let message = self.next_message();
        serde_json::from_value(message.clone())
            .unwrap_or_else(|_| panic!("expected a notification, got {message}"))
    }

    /// Open `text` as [`URI`] and return the diagnostics published for it.
    pub fn open(&mut self, text: &str) -> Value {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": URI, "languageId": "egraph", "version": 1,
                                    "text": text}}),
        );
        self.diagnostics()
    }

    /// Replace the whole text (version `version`) and return the published diagnostics.
    pub fn change(&mut self, version: i32, text: &str) -> Value {
        self.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": URI, "version": version},
                   "contentChanges": [{"text": text}]}),
        );
        self.diagnostics()
    }

    /// Wait for the next `publishDiagnostics` and return its params.
    pub fn diagnostics(&mut self) -> Value {
        let n = self.notification();
        assert_eq!(n.method, "textDocument/publishDiagnostics");
        n.params
    }

    /// A position request (`textDocument/hover`, ...) at (line, character).
    pub fn at(&mut self, method: &str, line: u32, character: u32) -> Value {
        self.request(
            method,
            json!({"textDocument": {"uri": URI}, "position": {"line": line, "character": character}}),
        )
    }

    /// Close the server's input and wait for it to end.
    pub fn hang_up(mut self) -> Result<Ended, String> {
        self.input = None;
        self.server
            .take()
            .expect("the server runs")
            .join()
            .expect("server thread panicked")
    }

    /// Shut the server down as an editor does and check that it ended cleanly.
    pub fn shutdown(mut self) {
        let r = self.request("shutdown", Value::Null);
        assert!(r.get("error").is_none(), "{r}");
        self.notify("exit", Value::Null);
        if let Some(server) = self.server.take() {
            let ended = server.join().expect("server thread panicked");
            assert_eq!(ended, Ok(Ended::AfterShutdown));
        }
    }
}

/// A message as a frame.
pub fn frame(message: &Value) -> String {
    let body = message.to_string();
    format!("Content-Length: {}\r\n\r\n{body}", body.len())
}

/// The next message of the server's output, without its `jsonrpc` member (the same
/// in every message); `None` when the output ends.
fn read_frame(output: &mut impl BufRead) -> Option<Value> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if output.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(n) = line.strip_prefix("Content-Length: ") {
            length = Some(n.parse::<usize>().expect("the server sends a length"));
        }
    }
    let mut body = vec![0; length.expect("the server sends a length")];
    output.read_exact(&mut body).ok()?;
    let mut message: Value = serde_json::from_slice(&body).expect("the server sends JSON");
    let version = message
        .as_object_mut()
        .and_then(|m| m.remove("jsonrpc"))
        .expect("every message says `jsonrpc`");
    assert_eq!(version, "2.0");
    Some(message)
}

/// The (line, UTF-16 character) of the `nth` character of the first `needle` in
/// `text`, counted by hand rather than through the server's line index.
pub fn position_of(text: &str, needle: &str, nth: usize) -> (u32, u32) {
    let start = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` is not in the text"));
    let offset = start
        + needle
            .char_indices()
            .nth(nth)
            .map_or(needle.len(), |(i, _)| i);
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let character: usize = before[line_start..].chars().map(char::len_utf16).sum();
    (line as u32, character as u32)
}
