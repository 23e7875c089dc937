//! A test client: runs `egc::lsp::run` on an in-memory connection in a thread and
//! speaks to it as an editor would.

#![allow(dead_code, reason = "each test file uses a part of the client")]

use std::thread::JoinHandle;
use std::time::Duration;

use lsp_server::{Connection, Message, Notification, Request, RequestId};
use serde_json::{Value, json};

/// How long a test waits for one message before it calls the server stuck.
const TIMEOUT: Duration = Duration::from_secs(20);

pub const URI: &str = "file:///test.egraph";

pub struct Client {
    conn: Connection,
    server: Option<JoinHandle<Result<(), String>>>,
    next_id: i32,
    /// Notifications received while waiting for a response.
    pub notifications: Vec<Notification>,
}

impl Client {
    /// Start a server and do the initialize handshake.
    pub fn start() -> Self {
        let (server_side, client_side) = Connection::memory();
        let server =
            std::thread::spawn(move || egc::lsp::run(&server_side).map_err(|e| e.to_string()));
        let mut client = Client {
            conn: client_side,
            server: Some(server),
            next_id: 0,
            notifications: Vec::new(),
        };
        let init = client.request("initialize", json!({"capabilities": {}}));
        assert!(init.get("result").is_some(), "{init}");
        client.notify("initialized", json!({}));
        client
    }

    /// Send a request and wait for its response (the whole JSON-RPC response).
    pub fn request(&mut self, method: &str, params: Value) -> Value {
        self.next_id += 1;
        let id = RequestId::from(self.next_id);
        let req = Request::new(id.clone(), method.to_string(), params);
        self.conn
            .sender
            .send(Message::Request(req))
            .expect("server is gone");
        loop {
            match self.conn.receiver.recv_timeout(TIMEOUT) {
                Ok(Message::Response(r)) if r.id == id => {
                    return serde_json::to_value(r).expect("response serialises");
                }
                Ok(Message::Notification(n)) => self.notifications.push(n),
                Ok(other) => panic!("unexpected message {other:?}"),
                Err(e) => panic!("no response to `{method}`: {e}"),
            }
        }
    }

    pub fn notify(&self, method: &str, params: Value) {
        self.conn
            .sender
            .send(Message::Notification(Notification::new(
                method.to_string(),
                params,
            )))
            .expect("server is gone");
    }

    /// The next notification (one received earlier first).
    pub fn notification(&mut self) -> Notification {
        if !self.notifications.is_empty() {
            return self.notifications.remove(0);
        }
        match self.conn.receiver.recv_timeout(TIMEOUT) {
            Ok(Message::Notification(n)) => n,
            other => panic!("expected a notification, got {other:?}"),
        }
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

    /// Shut the server down as an editor does and check that it ended cleanly.
    pub fn shutdown(mut self) {
        let r = self.request("shutdown", Value::Null);
        assert!(r.get("error").is_none(), "{r}");
        self.notify("exit", Value::Null);
        if let Some(server) = self.server.take() {
            let ended = server.join().expect("server thread panicked");
            assert_eq!(ended, Ok(()));
        }
    }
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
