//! The protocol's frames on a byte stream: `Content-Length: N\r\n\r\n` and N bytes of
//! JSON-RPC, read from whatever the client sends, careless or hostile.
//!
//! Reading never gives up on the stream while it can find the next frame:
//!
//! - a body that is not JSON is a parse error (-32700), JSON that is not a request, a
//!   notification or a response is an invalid request (-32600, with the body's `id`
//!   when it has a usable one); the frame around it was whole, so the next one follows;
//! - a `Content-Length` beyond [`MAX_CONTENT_LENGTH`] is refused (-32600) without
//!   allocating it: the body is read and discarded in chunks, after which the next
//!   frame follows (a claimed length longer than the input discards the rest of it);
//! - a header block without a usable `Content-Length` (missing, not a number), or a
//!   line that is not a header (junk before a frame), is a parse error (-32700): where
//!   the body ends is then unknown, so the input is skipped up to the next
//!   `Content-Length:`, which starts the next frame.
//!
//! A deeply nested body cannot overflow the stack: `serde_json` refuses nesting beyond
//! 128 levels, which is a parse error like any other.

use std::io::{self, BufRead, Read, Write};

use lsp_server::{ErrorCode, Message, Notification, Request, RequestId, Response};
use serde_json::{Value, json};

/// The largest body the server reads: 64 MiB, far beyond any `.egraph` file, small
/// enough to hold.
pub const MAX_CONTENT_LENGTH: u64 = 64 << 20;

/// Header lines are short (`Content-Length: 123`); a longer one is junk, and is not
/// held whole.
const MAX_HEADER_LINE: usize = 1024;

/// The header that starts every frame, as the stream is searched for it.
const LENGTH_HEADER: &[u8] = b"content-length:";

/// What one frame of the input is.
#[derive(Debug)]
pub(crate) enum Incoming {
    Message(Message),
    /// Not a message: answered with this error.
    Refused(Refusal),
}

/// A JSON-RPC error for input that is not a message.
#[derive(Debug, Clone)]
pub(crate) struct Refusal {
    /// The body's `id`, when it had a usable one (else the error's `id` is null).
    pub id: Option<RequestId>,
    pub code: ErrorCode,
    pub message: String,
}

impl Refusal {
    fn parse_error(message: String) -> Incoming {
        Incoming::Refused(Refusal {
            id: None,
            code: ErrorCode::ParseError,
            message,
        })
    }

    fn invalid_request(id: Option<RequestId>, message: String) -> Incoming {
        Incoming::Refused(Refusal {
            id,
            code: ErrorCode::InvalidRequest,
            message,
        })
    }
}

/// Reads frames off a byte stream, one [`Incoming`] at a time.
pub(crate) struct FrameReader<R> {
    input: R,
    /// Bytes still to discard from the body of a refused frame.
    skip: u64,
    /// The frame boundary is lost: search for the next `Content-Length:` first.
    lost: bool,
    /// The start of the current line, already read (the found `Content-Length:`).
    carry: Vec<u8>,
}

impl<R: BufRead> FrameReader<R> {
    pub fn new(input: R) -> Self {
        FrameReader {
            input,
            skip: 0,
            lost: false,
            carry: Vec::new(),
        }
    }

    /// The next frame; `None` when the input ends (or cannot be read).
    pub(crate) fn next_incoming(&mut self) -> Option<Incoming> {
        loop {
            match self.frame() {
                Ok(Frame::Body(body)) => {
                    if let Some(incoming) = classify(&body) {
                        return Some(incoming);
                    }
                }
                Ok(Frame::Refused(incoming)) => return Some(incoming),
                Ok(Frame::End) | Err(_) => return None,
            }
        }
    }

    fn frame(&mut self) -> io::Result<Frame> {
        if self.skip > 0 {
            let skipped = io::copy(&mut (&mut self.input).take(self.skip), &mut io::sink())?;
            if skipped < self.skip {
                return Ok(Frame::End);
            }
            self.skip = 0;
        }
        if self.lost && !self.find_length_header()? {
            return Ok(Frame::End);
        }
        self.lost = false;
        let mut length: Option<Result<u64, String>> = None;
        let mut headers = 0;
        loop {
            let line = match self.header_line()? {
                Line::End => return Ok(Frame::End),
                Line::TooLong => {
                    self.lost = true;
                    return Ok(Frame::Refused(Refusal::parse_error(format!(
                        "a header line longer than {MAX_HEADER_LINE} bytes"
                    ))));
                }
                Line::Text(line) => line,
            };
            if line.is_empty() {
                if headers == 0 {
                    // A stray line break between frames.
                    continue;
                }
                break;
            }
            headers += 1;
            let header = std::str::from_utf8(&line)
                .ok()
                .and_then(|l| l.split_once(':'));
            // A header glued to junk (`junkContent-Length: 5`) is junk before a frame:
            // the search finds the frame from the line's start.
            let glued = find_length_header(&line).is_some_and(|at| at > 0);
            match header {
                Some((name, value)) if is_token(name) && !glued => {
                    if name.eq_ignore_ascii_case("content-length") {
                        let value = value.trim();
                        length = Some(value.parse().map_err(|_| value.to_string()));
                    }
                }
                _ => {
                    self.lost = true;
                    self.carry = line;
                    self.carry.push(b'\n');
                    return Ok(Frame::Refused(Refusal::parse_error(
                        "a line that is not a header where a frame should start".into(),
                    )));
                }
            }
        }
        let length = match length {
            Some(Ok(n)) => n,
            Some(Err(value)) => {
                self.lost = true;
                return Ok(Frame::Refused(Refusal::parse_error(format!(
                    "`Content-Length: {value}` is not a number of bytes"
                ))));
            }
            None => {
                self.lost = true;
                return Ok(Frame::Refused(Refusal::parse_error(
                    "a header without `Content-Length`".into(),
                )));
            }
        };
        if length > MAX_CONTENT_LENGTH {
            self.skip = length;
            return Ok(Frame::Refused(Refusal::invalid_request(
                None,
                format!(
                    "a body of {length} bytes is beyond the server's cap of {} MiB; it is skipped",
                    MAX_CONTENT_LENGTH >> 20
                ),
            )));
        }
        // Read what arrives rather than allocating the claimed length up front.
        let mut body = Vec::new();
        (&mut self.input).take(length).read_to_end(&mut body)?;
        if (body.len() as u64) < length {
            return Ok(Frame::End);
        }
        Ok(Frame::Body(body))
    }

    /// One header line without its line break (`\r\n`, or a bare `\n`), the carried
    /// start of it first.
    fn header_line(&mut self) -> io::Result<Line> {
        let mut line = std::mem::take(&mut self.carry);
        if let Some(i) = line.iter().position(|&b| b == b'\n') {
            self.carry = line.split_off(i + 1);
            return Ok(Line::Text(without_line_break(line)));
        }
        loop {
            let available = self.input.fill_buf()?;
            if available.is_empty() {
                return Ok(Line::End);
            }
            let newline = available.iter().position(|&b| b == b'\n');
            let take = newline.map_or(available.len(), |i| i + 1);
            line.extend_from_slice(&available[..take]);
            self.input.consume(take);
            if line.len() > MAX_HEADER_LINE + 2 {
                // Carried, as a `Content-Length:` may start in it.
                self.carry = line;
                return Ok(Line::TooLong);
            }
            if newline.is_some() {
                return Ok(Line::Text(without_line_break(line)));
            }
        }
    }

    /// Skip the input (the carried bytes first) up to and including the next
    /// `Content-Length:` (any case), and carry that header's name into the next line;
    /// false when the input ends first.
    fn find_length_header(&mut self) -> io::Result<bool> {
        let carried = std::mem::take(&mut self.carry);
        // The carried line was refused: a header at its very start is the one that was
        // (too long), so the search starts after it.
        let carried = carried.get(1..).unwrap_or_default();
        if let Some(at) = find_length_header(carried) {
            self.carry = carried[at..].to_vec();
            return Ok(true);
        }
        // How much of the header the bytes so far end with.
        let mut matched = carried.iter().fold(0, |m, &b| advance(m, b));
        loop {
            let available = self.input.fill_buf()?;
            if available.is_empty() {
                return Ok(false);
            }
            let mut found = None;
            for (i, &b) in available.iter().enumerate() {
                matched = advance(matched, b);
                if matched == LENGTH_HEADER.len() {
                    found = Some(i + 1);
                    break;
                }
            }
            let used = found.unwrap_or(available.len());
            self.input.consume(used);
            if found.is_some() {
                self.carry = LENGTH_HEADER.to_vec();
                return Ok(true);
            }
        }
    }
}

enum Frame {
    Body(Vec<u8>),
    Refused(Incoming),
    End,
}

enum Line {
    Text(Vec<u8>),
    TooLong,
    End,
}

/// How much of `Content-Length:` the bytes read end with, after one more byte.
fn advance(matched: usize, b: u8) -> usize {
    if b.eq_ignore_ascii_case(&LENGTH_HEADER[matched]) {
        matched + 1
    } else {
        // The header's first letter occurs in it only once: no partial match overlaps.
        usize::from(b.eq_ignore_ascii_case(&LENGTH_HEADER[0]))
    }
}

fn without_line_break(mut line: Vec<u8>) -> Vec<u8> {
    if line.last() == Some(&b'\n') {
        line.pop();
    }
    if line.last() == Some(&b'\r') {
        line.pop();
    }
    line
}

/// Where `Content-Length:` (any case) starts in a line.
fn find_length_header(line: &[u8]) -> Option<usize> {
    line.windows(LENGTH_HEADER.len())
        .position(|w| w.eq_ignore_ascii_case(LENGTH_HEADER))
}

/// A header name: letters, digits and `-`.
fn is_token(name: &str) -> bool {
    !name.is_empty() && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-')
}

/// What a body is: a message, an error to answer, or nothing to answer (a response
/// the server cannot read: responses are never answered).
fn classify(body: &[u8]) -> Option<Incoming> {
    let value: Value = match serde_json::from_slice(body) {
        Ok(value) => value,
        Err(e) => return Some(Refusal::parse_error(format!("the body is not JSON: {e}"))),
    };
    let Value::Object(mut fields) = value else {
        let what = if value.is_array() {
            "a batch (an array), which the protocol does not use"
        } else {
            "not a JSON object"
        };
        return Some(Refusal::invalid_request(
            None,
            format!("not a request: the body is {what}"),
        ));
    };
    let id = match fields.get("id") {
        None | Some(Value::Null) => None,
        Some(id) => match serde_json::from_value::<RequestId>(id.clone()) {
            Ok(id) => Some(id),
            Err(_) => {
                return Some(Refusal::invalid_request(
                    None,
                    format!("not a request: the id {id} is not an integer or a string"),
                ));
            }
        },
    };
    let params = fields.remove("params").unwrap_or(Value::Null);
    match fields.remove("method") {
        Some(Value::String(method)) => Some(Incoming::Message(match id {
            Some(id) => Message::Request(Request { id, method, params }),
            None => Message::Notification(Notification { method, params }),
        })),
        Some(method) => Some(Refusal::invalid_request(
            id,
            format!("not a request: the method {method} is not a string"),
        )),
        None if fields.contains_key("result") || fields.contains_key("error") => {
            let response = serde_json::from_value::<Response>(Value::Object(fields)).ok()?;
            Some(Incoming::Message(Message::Response(response)))
        }
        None => Some(Refusal::invalid_request(
            id,
            "not a request: the object has no `method`".into(),
        )),
    }
}

/// Write one message as a frame.
pub(crate) fn write_message(out: &mut impl Write, message: &Message) -> io::Result<()> {
    let mut value = serde_json::to_value(message)?;
    if let Value::Object(fields) = &mut value {
        fields.insert("jsonrpc".into(), "2.0".into());
    }
    write_frame(out, &value)
}

/// Write the error answering a refused frame.
pub(crate) fn write_refusal(out: &mut impl Write, refusal: &Refusal) -> io::Result<()> {
    let value = json!({
        "jsonrpc": "2.0",
        "id": refusal.id,
        "error": {"code": refusal.code as i32, "message": refusal.message},
    });
    write_frame(out, &value)
}

fn write_frame(out: &mut impl Write, value: &Value) -> io::Result<()> {
    let body = value.to_string();
    write!(out, "Content-Length: {}\r\n\r\n{body}", body.len())?;
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read_all(input: &[u8]) -> Vec<Incoming> {
        let mut reader = FrameReader::new(input);
        std::iter::from_fn(|| reader.next_incoming()).collect()
    }

    fn methods(incoming: &[Incoming]) -> Vec<String> {
        incoming
            .iter()
            .map(|i| match i {
                Incoming::Message(Message::Notification(n)) => n.method.clone(),
                Incoming::Message(Message::Request(r)) => format!("{}#{}", r.method, r.id),
                Incoming::Message(Message::Response(r)) => format!("response#{}", r.id),
                Incoming::Refused(r) => format!("error {}", r.code as i32),
            })
            .collect()
    }

    fn frame(body: &str) -> String {
        format!("Content-Length: {}\r\n\r\n{body}", body.len())
    }

    #[test]
    fn frames_follow_each_other_and_headers_are_read_leniently() {
        let input = frame(r#"{"method":"a"}"#)
            + "content-length: 14\n\n{\"method\":\"b\"}"
            + "Content-Type: application/vscode-jsonrpc; charset=utf-8\r\n"
            + &frame(r#"{"id":3,"method":"c"}"#)
            + "\r\n"
            + &frame(r#"{"id":"x","result":null}"#);
        assert_eq!(
            methods(&read_all(input.as_bytes())),
            ["a", "b", "c#3", "response#\"x\""]
        );
    }

    #[test]
    fn a_header_line_of_any_length_is_not_held() {
        // A megabyte without a line break, then a frame glued to it.
        let input = "x".repeat(1 << 20) + &frame(r#"{"method":"a"}"#);
        assert_eq!(methods(&read_all(input.as_bytes())), ["error -32700", "a"]);
        // The frame's header straddling the point where the line became too long.
        let junk = "x".repeat(MAX_HEADER_LINE - 3);
        let input = junk + &frame(r#"{"method":"a"}"#);
        assert_eq!(methods(&read_all(input.as_bytes())), ["error -32700", "a"]);
    }

    #[test]
    fn the_header_search_ignores_near_misses() {
        let input = "CContent-LengthContent-Length: 14\r\n\r\n{\"method\":\"a\"}";
        assert_eq!(methods(&read_all(input.as_bytes())), ["error -32700", "a"]);
    }

    #[test]
    fn a_truncated_body_ends_the_input() {
        assert_eq!(
            methods(&read_all(b"Content-Length: 50\r\n\r\n{}")),
            Vec::<String>::new()
        );
    }

    #[test]
    fn deep_nesting_is_a_parse_error() {
        let body = "[".repeat(100_000) + &"]".repeat(100_000);
        assert_eq!(
            methods(&read_all(frame(&body).as_bytes())),
            ["error -32700"]
        );
    }

    #[test]
    fn ids_of_invalid_requests_are_kept_when_usable() {
        let input = frame(r#"{"id":7,"method":[]}"#)
            + &frame(r#"{"id":1.5,"method":"a"}"#)
            + &frame(r#"{"id":"k"}"#);
        let ids: Vec<Option<RequestId>> = read_all(input.as_bytes())
            .into_iter()
            .map(|i| match i {
                Incoming::Refused(r) => r.id,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(ids, [Some(7.into()), None, Some("k".to_string().into())]);
    }

    #[test]
    fn a_refusal_is_a_json_rpc_error_with_a_null_id() {
        let mut out = Vec::new();
        let refusal = Refusal {
            id: None,
            code: ErrorCode::ParseError,
            message: "m".into(),
        };
        write_refusal(&mut out, &refusal).expect("written");
        let text = String::from_utf8(out).expect("UTF-8");
        let body = r#"{"error":{"code":-32700,"message":"m"},"id":null,"jsonrpc":"2.0"}"#;
        assert_eq!(text, frame(body));
    }
}
