//! `egc lsp`: a language server over stdio (diagnostics, hover, go to definition, find
//! references, rename, completion, document outline, formatting) on top of the parser,
//! the checker and `egc fmt`.
//!
//! Synchronous: one loop takes a message, answers it, and takes the next; a change
//! re-parses and re-checks the whole file, which takes about a millisecond for the
//! thesis' graphs (see `benches/lsp.rs`). A thread of its own reads the frames
//! ([`transport`]), so the loop sees what is already waiting: a burst of `didChange`
//! (an editor sends one a keystroke) is analysed once, at its last version, when
//! nothing more is waiting or a request needs the document.
//!
//! The client may be careless or hostile: a frame or body that is not a message gets a
//! JSON-RPC error and the server goes on ([`transport`] says how it finds the next
//! frame); a body beyond [`transport::MAX_CONTENT_LENGTH`] (64 MiB) is skipped unread.
//! The lifecycle is the protocol's: requests before `initialize` get -32002 (server
//! not initialized), requests after `shutdown` -32600 (invalid request), and only
//! `exit` (or the end of the input) ends the server, with exit status 0 after
//! `shutdown` and 1 without.

pub(crate) mod analysis;
pub(crate) mod completion;
pub(crate) mod hover;
pub(crate) mod imports;
pub(crate) mod rename;
pub(crate) mod symbols;
pub(crate) mod text;
pub(crate) mod transport;

use std::collections::HashMap;
use std::error::Error;
use std::io::{Read, Write};
use std::panic::AssertUnwindSafe;
use std::sync::mpsc::{self, Receiver, TryRecvError};

use lsp_server::{ErrorCode, Message, Notification, Request, Response};
use lsp_types::{
    CompletionOptions, CompletionResponse, Diagnostic as LspDiagnostic,
    DiagnosticRelatedInformation, DiagnosticSeverity, DidChangeTextDocumentParams,
    DidCloseTextDocumentParams, DidOpenTextDocumentParams, DocumentFormattingParams,
    DocumentSymbolParams, DocumentSymbolResponse, GotoDefinitionParams, GotoDefinitionResponse,
    HoverParams, HoverProviderCapability, Location, NumberOrString, OneOf, PositionEncodingKind,
    PrepareRenameResponse, PublishDiagnosticsParams, ReferenceParams, RenameOptions, RenameParams,
    ServerCapabilities, TextDocumentPositionParams, TextDocumentSyncCapability,
    TextDocumentSyncKind, TextEdit, Uri, WorkspaceEdit,
    notification::{
        DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Exit, Notification as _,
        PublishDiagnostics,
    },
    request::{
        Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest, Initialize,
        PrepareRenameRequest, References, Rename, Request as _, Shutdown,
    },
};
use serde_json::{Value, json};

use crate::diag::{self, Severity};
use transport::{FrameReader, Incoming};

// What a caller without a client uses (the tests, an embedder): a document's analysis,
// its completions and hovers, and the largest body the framing reads.
pub use analysis::Document;
pub use completion::complete;
pub use hover::hover;
pub use transport::MAX_CONTENT_LENGTH;

/// Errors that end the server: the client's end of the connection broke.
pub(crate) type ServerError = Box<dyn Error + Send + Sync>;

/// How many frames the reader reads ahead of the loop: enough to hold a burst of
/// keystrokes, few enough that a flood waits in the pipe rather than in memory.
const READ_AHEAD: usize = 1024;

/// What the server offers, sent in answer to `initialize`.
pub fn capabilities() -> ServerCapabilities {
    ServerCapabilities {
        position_encoding: Some(PositionEncodingKind::UTF16),
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        references_provider: Some(OneOf::Left(true)),
        rename_provider: Some(OneOf::Right(RenameOptions {
            prepare_provider: Some(true),
            work_done_progress_options: Default::default(),
        })),
        document_formatting_provider: Some(OneOf::Left(true)),
        document_symbol_provider: Some(OneOf::Left(true)),
        completion_provider: Some(CompletionOptions {
            trigger_characters: Some(vec![".".into()]),
            ..CompletionOptions::default()
        }),
        ..ServerCapabilities::default()
    }
}

/// How a session ended, which decides the exit status (the protocol's: 0 when
/// `shutdown` came first, 1 when it did not).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// `exit`, or the end of the input, after `shutdown`.
    AfterShutdown,
    /// `exit`, or the end of the input, without `shutdown`: the client went away.
    WithoutShutdown,
}

/// Where the session is in the protocol's lifecycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Before `initialize`: requests are refused, notifications dropped.
    Uninitialized,
    Running,
    /// After `shutdown`: requests are refused, notifications dropped, until `exit`.
    ShutDown,
}

impl Phase {
    fn ended(self) -> Ended {
        match self {
            Phase::ShutDown => Ended::AfterShutdown,
            Phase::Uninitialized | Phase::Running => Ended::WithoutShutdown,
        }
    }
}

/// Serve one session: frames are read from `input` (on a thread of their own), the
/// answers written to `output`, until `exit` or the end of the input. An error is the
/// output failing (the client is gone).
pub fn serve(
    input: impl Read + Send + 'static,
    mut output: impl Write,
) -> Result<Ended, ServerError> {
    let incoming = spawn_reader(input)?;
    let mut server = Server::default();
    let mut phase = Phase::Uninitialized;
    loop {
        let next = match incoming.try_recv() {
            Ok(next) => Some(next),
            Err(TryRecvError::Empty) => {
                // Nothing more is waiting: now the changes read so far are analysed.
                publish_all(&mut output, server.analyse_changed())?;
                incoming.recv().ok()
            }
            Err(TryRecvError::Disconnected) => None,
        };
        let Some(next) = next else {
            return Ok(phase.ended());
        };
        match next {
            Incoming::Refused(refusal) => transport::write_refusal(&mut output, &refusal)?,
            Incoming::Message(Message::Request(req)) => {
                let response = match (phase, req.method.as_str()) {
                    (Phase::Uninitialized, Initialize::METHOD) => {
                        phase = Phase::Running;
                        Response::new_ok(req.id, json!({"capabilities": capabilities()}))
                    }
                    (Phase::Uninitialized, _) => Response::new_err(
                        req.id,
                        ErrorCode::ServerNotInitialized as i32,
                        format!("`{}` before `initialize`", req.method),
                    ),
                    (Phase::ShutDown, _) => Response::new_err(
                        req.id,
                        ErrorCode::InvalidRequest as i32,
                        format!("`{}` after `shutdown`: only `exit` is expected", req.method),
                    ),
                    (Phase::Running, Initialize::METHOD) => Response::new_err(
                        req.id,
                        ErrorCode::InvalidRequest as i32,
                        "`initialize` a second time".into(),
                    ),
                    (Phase::Running, Shutdown::METHOD) => {
                        phase = Phase::ShutDown;
                        Response::new_ok(req.id, Value::Null)
                    }
                    (Phase::Running, _) => {
                        // Answers are about the text as it is now.
                        publish_all(&mut output, server.analyse_changed())?;
                        answer(&mut server, req)
                    }
                };
                transport::write_message(&mut output, &Message::Response(response))?;
            }
            Incoming::Message(Message::Notification(note)) if note.method == Exit::METHOD => {
                return Ok(phase.ended());
            }
            Incoming::Message(Message::Notification(note)) => {
                if phase == Phase::Running {
                    publish_all(&mut output, server.notification(note))?;
                }
            }
            // The server sends no requests, so no response is awaited.
            Incoming::Message(Message::Response(_)) => {}
        }
    }
}

/// Answer a request; a bug in one answer must not end the session.
fn answer(server: &mut Server, req: Request) -> Response {
    let id = req.id.clone();
    let method = req.method.clone();
    std::panic::catch_unwind(AssertUnwindSafe(|| server.request(req))).unwrap_or_else(|_| {
        Response::new_err(
            id,
            ErrorCode::InternalError as i32,
            format!("internal error while answering `{method}`"),
        )
    })
}

fn publish_all(output: &mut impl Write, notes: Vec<Notification>) -> Result<(), ServerError> {
    for note in notes {
        transport::write_message(output, &Message::Notification(note))?;
    }
    Ok(())
}

/// Read frames on a thread of their own, so that the loop can see what is already
/// waiting without blocking. The thread ends at the end of the input, after `exit`,
/// or when the loop is gone.
fn spawn_reader(input: impl Read + Send + 'static) -> std::io::Result<Receiver<Incoming>> {
    let (sender, receiver) = mpsc::sync_channel(READ_AHEAD);
    std::thread::Builder::new()
        .name("lsp-reader".into())
        .spawn(move || {
            let mut frames = FrameReader::new(std::io::BufReader::new(input));
            while let Some(incoming) = frames.next_incoming() {
                let exit = matches!(&incoming,
                    Incoming::Message(Message::Notification(n)) if n.method == Exit::METHOD);
                if sender.send(incoming).is_err() || exit {
                    break;
                }
            }
        })?;
    Ok(receiver)
}

/// The open documents, by URI, and the texts changed since they were analysed.
#[derive(Default)]
pub(crate) struct Server {
    documents: HashMap<String, Document>,
    /// Opened or changed, not yet analysed, in the order of their first change.
    changed: Vec<Changed>,
    /// The robot files the documents import, read once while they stay as they are.
    files: std::sync::Arc<imports::KeptFiles>,
}

/// A document's latest text, waiting to be analysed.
struct Changed {
    uri: Uri,
    text: String,
    version: i32,
}

impl Server {
    /// Answer one request; a request the server cannot read gets an error response,
    /// never a crash.
    pub fn request(&mut self, req: Request) -> Response {
        let id = req.id.clone();
        let result = match req.method.as_str() {
            HoverRequest::METHOD => self.with_params(req.params, |s, p: HoverParams| {
                s.at(&p.text_document_position_params)
                    .and_then(|(doc, offset)| hover::hover(doc, offset))
            }),
            GotoDefinition::METHOD => self.with_params(req.params, |s, p: GotoDefinitionParams| {
                s.definition(&p.text_document_position_params)
            }),
            Completion::METHOD => {
                self.with_params(req.params, |s, p: lsp_types::CompletionParams| {
                    s.at(&p.text_document_position).map(|(doc, offset)| {
                        CompletionResponse::Array(completion::complete(doc, offset))
                    })
                })
            }
            DocumentSymbolRequest::METHOD => {
                self.with_params(req.params, |s, p: DocumentSymbolParams| {
                    s.documents
                        .get(p.text_document.uri.as_str())
                        .map(|doc| DocumentSymbolResponse::Nested(symbols::outline(doc)))
                })
            }
            Formatting::METHOD => self.with_params(req.params, |s, p: DocumentFormattingParams| {
                s.format(p.text_document.uri.as_str())
            }),
            References::METHOD => self.with_params(req.params, |s, p: ReferenceParams| {
                s.references(&p.text_document_position, p.context.include_declaration)
            }),
            PrepareRenameRequest::METHOD => {
                self.with_params(req.params, |s, p: TextDocumentPositionParams| {
                    let (doc, offset) = s.at(&p)?;
                    let (span, _) = rename::renameable(doc, offset)?;
                    Some(PrepareRenameResponse::Range(
                        doc.lines.range(&doc.text, span),
                    ))
                })
            }
            Rename::METHOD => match serde_json::from_value::<RenameParams>(req.params) {
                Err(e) => Err(format!("bad parameters: {e}")),
                Ok(p) => match self.rename(&p) {
                    Ok(edit) => serde_json::to_value(edit).map_err(|e| e.to_string()),
                    Err(message) => {
                        return Response::new_err(id, ErrorCode::RequestFailed as i32, message);
                    }
                },
            },
            _ => {
                return Response::new_err(
                    id,
                    ErrorCode::MethodNotFound as i32,
                    format!("unknown request `{}`", req.method),
                );
            }
        };
        match result {
            Ok(value) => Response::new_ok(id, value),
            Err(message) => Response::new_err(id, ErrorCode::InvalidParams as i32, message),
        }
    }

    fn with_params<P, R>(
        &self,
        params: Value,
        f: impl FnOnce(&Self, P) -> Option<R>,
    ) -> Result<Value, String>
    where
        P: serde::de::DeserializeOwned,
        R: serde::Serialize,
    {
        let p: P = serde_json::from_value(params).map_err(|e| format!("bad parameters: {e}"))?;
        serde_json::to_value(f(self, p)).map_err(|e| e.to_string())
    }

    /// The document and byte offset a position names.
    fn at(&self, p: &TextDocumentPositionParams) -> Option<(&Document, usize)> {
        let doc = self.documents.get(p.text_document.uri.as_str())?;
        let offset = doc.lines.offset(&doc.text, p.position);
        Some((doc, offset))
    }

    /// `egc fmt`'s layout as one edit over the whole text; none when the text is already
    /// canonical, and no answer (null) when it has syntax errors, which the formatter
    /// refuses, as `egc fmt` does. The layout's lines end as the document's first line
    /// does: a CRLF file stays CRLF.
    fn format(&self, uri: &str) -> Option<Vec<TextEdit>> {
        let doc = self.documents.get(uri)?;
        if !doc.file.errors.is_empty() {
            return None;
        }
        let mut formatted = crate::fmt::format_file(&doc.text, &doc.file);
        let crlf = doc
            .text
            .find('\n')
            .is_some_and(|i| doc.text[..i].ends_with('\r'));
        if crlf {
            formatted = formatted.replace("\r\n", "\n").replace('\n', "\r\n");
        }
        if formatted == doc.text {
            return Some(Vec::new());
        }
        let whole = doc
            .lines
            .range(&doc.text, crate::syntax::ast::Span::new(0, doc.text.len()));
        Some(vec![TextEdit::new(whole, formatted)])
    }

    fn definition(&self, p: &TextDocumentPositionParams) -> Option<GotoDefinitionResponse> {
        let (doc, offset) = self.at(p)?;
        let (_, target) = doc.target_at(offset)?;
        let span = doc.definition(&target)?;
        Some(GotoDefinitionResponse::Scalar(Location::new(
            p.text_document.uri.clone(),
            doc.lines.range(&doc.text, span),
        )))
    }

    fn references(
        &self,
        p: &TextDocumentPositionParams,
        include_declaration: bool,
    ) -> Option<Vec<Location>> {
        let (doc, offset) = self.at(p)?;
        let (_, target) = rename::renameable(doc, offset)?;
        let spans = rename::references(doc, &target, include_declaration);
        Some(
            spans
                .into_iter()
                .map(|s| Location::new(p.text_document.uri.clone(), doc.lines.range(&doc.text, s)))
                .collect(),
        )
    }

    /// The edits of a rename (none when nothing renameable is under the cursor), or why
    /// the rename is refused.
    fn rename(&self, p: &RenameParams) -> Result<Option<WorkspaceEdit>, String> {
        let Some((doc, offset)) = self.at(&p.text_document_position) else {
            return Ok(None);
        };
        let Some((_, target)) = rename::renameable(doc, offset) else {
            return Ok(None);
        };
        let spans = rename::rename(doc, &target, &p.new_name)?;
        let edits = spans
            .into_iter()
            .map(|s| TextEdit::new(doc.lines.range(&doc.text, s), p.new_name.clone()))
            .collect();
        let uri = p.text_document_position.text_document.uri.clone();
        Ok(Some(WorkspaceEdit::new(HashMap::from([(uri, edits)]))))
    }

    /// Handle one notification; returns the notifications to send back (a closed
    /// document's cleared diagnostics). Opened and changed texts wait for
    /// [`Server::analyse_changed`].
    pub fn notification(&mut self, note: Notification) -> Vec<Notification> {
        match note.method.as_str() {
            DidOpenTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(note.params) else {
                    return Vec::new();
                };
                let doc = p.text_document;
                self.set_text(doc.uri, doc.text, doc.version);
                Vec::new()
            }
            DidChangeTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(note.params)
                else {
                    return Vec::new();
                };
                let mut text = self.take_text(&p.text_document.uri);
                for change in p.content_changes {
                    text::apply_change(&mut text, change);
                }
                self.set_text(p.text_document.uri, text, p.text_document.version);
                Vec::new()
            }
            DidCloseTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(note.params)
                else {
                    return Vec::new();
                };
                let uri = p.text_document.uri;
                self.documents.remove(uri.as_str());
                self.changed.retain(|c| c.uri != uri);
                // Clear the closed file's problems in the client.
                vec![Notification::new(
                    PublishDiagnostics::METHOD.to_string(),
                    PublishDiagnosticsParams::new(uri, Vec::new(), None),
                )]
            }
            _ => Vec::new(),
        }
    }

    /// A document's latest text (changed or analysed), to be edited.
    fn take_text(&mut self, uri: &Uri) -> String {
        if let Some(i) = self.changed.iter().position(|c| &c.uri == uri) {
            return self.changed.remove(i).text;
        }
        // The analysed document stays whole until its new text is analysed.
        self.documents
            .get(uri.as_str())
            .map(|d| d.text.clone())
            .unwrap_or_default()
    }

    fn set_text(&mut self, uri: Uri, text: String, version: i32) {
        match self.changed.iter_mut().find(|c| c.uri == uri) {
            Some(c) => {
                c.text = text;
                c.version = version;
            }
            None => self.changed.push(Changed { uri, text, version }),
        }
    }

    /// Analyse every changed document at its latest version; returns their
    /// diagnostics, one `publishDiagnostics` each.
    pub(crate) fn analyse_changed(&mut self) -> Vec<Notification> {
        std::mem::take(&mut self.changed)
            .into_iter()
            .flat_map(|c| {
                let path = file_path(&c.uri);
                let doc =
                    Document::open_with(c.text, c.version, path.as_deref(), self.files.clone());
                let mut out = vec![publish(&c.uri, &doc)];
                out.extend(publish_imports(&doc));
                self.documents.insert(c.uri.as_str().to_string(), doc);
                out
            })
            .collect()
    }
}

/// The path of a `file:` URI (`None` for another scheme, an unsaved document).
pub(crate) fn file_path(uri: &Uri) -> Option<std::path::PathBuf> {
    let rest = uri.as_str().strip_prefix("file://")?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%'
            && let Some(b) = rest
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
        {
            out.push(b);
            i += 3;
            continue;
        }
        out.push(bytes[i]);
        i += 1;
    }
    let path = std::path::PathBuf::from(String::from_utf8(out).ok()?);
    path.is_absolute().then_some(path)
}

/// The `file:` URI of an absolute path.
fn file_uri(path: &std::path::Path) -> Option<Uri> {
    let mut text = String::from("file://");
    for b in path.to_str()?.bytes() {
        if b.is_ascii_alphanumeric() || b"/-_.~".contains(&b) {
            text.push(b as char);
        } else {
            text.push_str(&format!("%{b:02X}"));
        }
    }
    text.parse().ok()
}

/// The problems of the files a document imports (a URDF's EG203), each published on
/// its own file, as `egc check` prints them under it.
fn publish_imports(doc: &Document) -> Vec<Notification> {
    doc.imports
        .iter()
        .filter_map(|import| {
            let path = std::path::absolute(&import.name).ok()?;
            let uri = file_uri(&path)?;
            let lines = text::LineIndex::new(&import.text);
            let diagnostics = import
                .diagnostics
                .iter()
                .map(|d| lsp_diagnostic(lines.range(&import.text, d.primary_span()), d))
                .collect();
            Some(Notification::new(
                PublishDiagnostics::METHOD.to_string(),
                PublishDiagnosticsParams::new(uri, diagnostics, None),
            ))
        })
        .collect()
}

/// The `publishDiagnostics` notification for a document.
fn publish(uri: &Uri, doc: &Document) -> Notification {
    let diagnostics = diagnostics(uri, doc);
    Notification::new(
        PublishDiagnostics::METHOD.to_string(),
        PublishDiagnosticsParams::new(uri.clone(), diagnostics, Some(doc.version)),
    )
}

/// The checker's diagnostics in the protocol's shape: the code (`EG006`), the primary
/// label's range, the help line after the message, secondary labels as related
/// information.
pub fn diagnostics(uri: &Uri, doc: &Document) -> Vec<LspDiagnostic> {
    // As many as `egc check` shows, errors first, and a word on the rest at the top.
    let (shown, not_shown) = diag::shown(&doc.diagnostics);
    let mut out: Vec<LspDiagnostic> = shown.into_iter().map(|d| to_lsp(uri, doc, d)).collect();
    if let Some(sentence) = not_shown.sentence() {
        out.push(LspDiagnostic {
            severity: Some(DiagnosticSeverity::INFORMATION),
            source: Some("egc".into()),
            message: sentence,
            ..LspDiagnostic::default()
        });
    }
    if doc.internal_error {
        out.push(LspDiagnostic {
            severity: Some(DiagnosticSeverity::ERROR),
            source: Some("egc".into()),
            message: "internal error: the checker failed on this text (a bug in egc)".into(),
            ..LspDiagnostic::default()
        });
    }
    out
}

fn to_lsp(uri: &Uri, doc: &Document, d: &diag::Diagnostic) -> LspDiagnostic {
    let related: Vec<DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .map(|l| DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), doc.lines.range(&doc.text, l.span)),
            message: l.message.clone(),
        })
        .collect();
    LspDiagnostic {
        related_information: (!related.is_empty()).then_some(related),
        ..lsp_diagnostic(doc.lines.range(&doc.text, d.primary_span()), d)
    }
}

/// A diagnostic at `range` in the protocol's shape, its secondary labels left out.
fn lsp_diagnostic(range: lsp_types::Range, d: &diag::Diagnostic) -> LspDiagnostic {
    // The primary label's text is what an editor shows at the range: the message alone
    // reads whole (the checker writes it so), with the help line after it.
    let mut message = d.message.clone();
    if let Some(help) = &d.help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    LspDiagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.to_string())),
        source: Some("egc".into()),
        message,
        ..LspDiagnostic::default()
    }
}
