//! `egc lsp`: a language server over stdio (diagnostics, hover, go to definition, find
//! references, rename, completion, formatting) on top of the parser, the checker and
//! `egc fmt`.
//!
//! Synchronous: one loop reads a message, answers it, and reads the next; a change
//! re-parses and re-checks the whole file, which takes about a millisecond for the
//! thesis' graphs (see `benches/lsp.rs`).

pub mod analysis;
pub mod completion;
pub mod hover;
pub mod rename;
pub mod symbols;
pub mod text;

use std::collections::HashMap;
use std::error::Error;
use std::panic::AssertUnwindSafe;

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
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
        DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _,
        PublishDiagnostics,
    },
    request::{
        Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest,
        PrepareRenameRequest, References, Rename, Request as _,
    },
};
use serde_json::Value;

use crate::diag::{self, Severity};
use analysis::Document;

/// Errors that end the server: the connection broke or the client broke the protocol.
pub type ServerError = Box<dyn Error + Send + Sync>;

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

/// Run the server on a connection until the client shuts it down (or the connection
/// closes): the initialize handshake, then the main loop.
pub fn run(connection: &Connection) -> Result<(), ServerError> {
    let caps = serde_json::to_value(capabilities())?;
    connection.initialize(caps)?;
    let mut server = Server::default();
    for message in &connection.receiver {
        match message {
            Message::Request(req) => {
                if connection.handle_shutdown(&req)? {
                    return Ok(());
                }
                let id = req.id.clone();
                let method = req.method.clone();
                // A bug in one answer must not end the session.
                let response = std::panic::catch_unwind(AssertUnwindSafe(|| server.request(req)))
                    .unwrap_or_else(|_| {
                        Response::new_err(
                            id,
                            ErrorCode::InternalError as i32,
                            format!("internal error while answering `{method}`"),
                        )
                    });
                connection.sender.send(Message::Response(response))?;
            }
            Message::Notification(note) if note.method == "exit" => {
                // `exit` without `shutdown`: stop all the same (the editor is leaving).
                return Ok(());
            }
            Message::Notification(note) => {
                for out in server.notification(note) {
                    connection.sender.send(Message::Notification(out))?;
                }
            }
            Message::Response(_) => {}
        }
    }
    Ok(())
}

/// The open documents, by URI.
#[derive(Default)]
pub struct Server {
    documents: HashMap<String, Document>,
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
    /// refuses, as `egc fmt` does.
    fn format(&self, uri: &str) -> Option<Vec<TextEdit>> {
        let doc = self.documents.get(uri)?;
        if !doc.file.errors.is_empty() {
            return None;
        }
        let formatted = crate::fmt::format_file(&doc.text, &doc.file);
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

    /// Handle one notification; returns the notifications to send back (diagnostics).
    pub fn notification(&mut self, note: Notification) -> Vec<Notification> {
        match note.method.as_str() {
            DidOpenTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidOpenTextDocumentParams>(note.params) else {
                    return Vec::new();
                };
                let doc = Document::new(p.text_document.text, p.text_document.version);
                let out = publish(&p.text_document.uri, &doc);
                self.documents
                    .insert(p.text_document.uri.as_str().to_string(), doc);
                vec![out]
            }
            DidChangeTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidChangeTextDocumentParams>(note.params)
                else {
                    return Vec::new();
                };
                let key = p.text_document.uri.as_str();
                let mut text = self
                    .documents
                    .remove(key)
                    .map(|d| d.text)
                    .unwrap_or_default();
                for change in p.content_changes {
                    text::apply_change(&mut text, change);
                }
                let doc = Document::new(text, p.text_document.version);
                let out = publish(&p.text_document.uri, &doc);
                self.documents.insert(key.to_string(), doc);
                vec![out]
            }
            DidCloseTextDocument::METHOD => {
                let Ok(p) = serde_json::from_value::<DidCloseTextDocumentParams>(note.params)
                else {
                    return Vec::new();
                };
                self.documents.remove(p.text_document.uri.as_str());
                // Clear the closed file's problems in the client.
                vec![Notification::new(
                    PublishDiagnostics::METHOD.to_string(),
                    PublishDiagnosticsParams::new(p.text_document.uri, Vec::new(), None),
                )]
            }
            _ => Vec::new(),
        }
    }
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
    let mut out: Vec<LspDiagnostic> = doc
        .diagnostics
        .iter()
        .map(|d| to_lsp(uri, doc, d))
        .collect();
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
    let range = doc.lines.range(&doc.text, d.primary_span());
    // The primary label's text is what an editor shows at the range: the message alone
    // reads whole (the checker writes it so), with the help line after it.
    let mut message = d.message.clone();
    if let Some(help) = &d.help {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let related: Vec<DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .map(|l| DiagnosticRelatedInformation {
            location: Location::new(uri.clone(), doc.lines.range(&doc.text, l.span)),
            message: l.message.clone(),
        })
        .collect();
    LspDiagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.to_string())),
        source: Some("egc".into()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..LspDiagnostic::default()
    }
}
