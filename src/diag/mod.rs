//! Diagnostics: one type for every problem the compiler or the interpreter reports, its
//! stable codes, and the three renderings (miette's graphical report, one line per
//! problem, and the JSON shape of the language reference).

pub mod codes;
mod span;

use std::fmt;

use serde::Serialize;

pub use span::Span;

/// How bad a problem is: an error stops the file from running, a warning does not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// A labelled span of the source.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

impl Label {
    pub fn new(span: Span, message: impl Into<String>) -> Self {
        Label {
            span,
            message: message.into(),
        }
    }
}

/// One problem: a stable code (see [`codes`]), a lower-case message without a final
/// period, an optional help line, the primary label on the offending place and secondary
/// labels that give context.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub code: &'static str,
    pub severity: Severity,
    pub message: String,
    pub help: Option<String>,
    pub primary: Label,
    pub secondary: Vec<Label>,
}

impl Diagnostic {
    /// A diagnostic whose primary label is `span`.
    pub fn new(
        severity: Severity,
        code: &'static str,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic {
            code,
            severity,
            message: message.into(),
            help: None,
            primary: Label::new(span, label),
            secondary: Vec::new(),
        }
    }

    /// An error whose primary label is `span`.
    pub fn error(
        code: &'static str,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic::new(Severity::Error, code, message, span, label)
    }

    /// A warning whose primary label is `span`.
    pub fn warning(
        code: &'static str,
        message: impl Into<String>,
        span: Span,
        label: impl Into<String>,
    ) -> Self {
        Diagnostic::new(Severity::Warning, code, message, span, label)
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Self {
        self.help = Some(help.into());
        self
    }

    pub fn with_help_opt(mut self, help: Option<String>) -> Self {
        self.help = help;
        self
    }

    pub fn with_secondary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label::new(span, message));
        self
    }

    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }

    /// The primary label's span.
    pub fn primary_span(&self) -> Span {
        self.primary.span
    }

    /// Every label, the primary one first.
    pub fn labels(&self) -> impl Iterator<Item = &Label> {
        std::iter::once(&self.primary).chain(&self.secondary)
    }

    /// `error[EG001]: message`, the head line of every rendering.
    fn headline(&self) -> String {
        format!(
            "{}[{}]: {}",
            self.severity.as_str(),
            self.code,
            self.message
        )
    }
}

/// Sort diagnostics by position (primary span), then by code, for stable output.
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by(|a, b| {
        let (sa, sb) = (a.primary_span(), b.primary_span());
        (sa.start, sa.end, a.code, &a.message).cmp(&(sb.start, sb.end, b.code, &b.message))
    });
}

/// Byte offset -> 1-based line and column (columns count characters).
pub struct LineIndex<'a> {
    source: &'a str,
    /// Byte offset of the start of every line.
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub fn new(source: &'a str) -> Self {
        let mut starts = vec![0];
        starts.extend(source.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { source, starts }
    }

    /// 1-based (line, column) of a byte offset, clamped into the source.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.source.len());
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let column = self
            .source
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count());
        (line + 1, column + 1)
    }
}

/// Clamp a span into the source, on character boundaries, so a renderer never panics.
fn clamp_span(source: &str, span: Span) -> Span {
    let fix = |mut i: usize| {
        i = i.min(source.len());
        while !source.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    let start = fix(span.start);
    Span::new(start, fix(span.end).max(start))
}

/// A diagnostic with its source, as miette wants it.
struct Report<'a> {
    diagnostic: &'a Diagnostic,
    source: miette::NamedSource<String>,
    /// The primary label first, clamped into the source.
    labels: Vec<miette::LabeledSpan>,
}

impl fmt::Debug for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.diagnostic, f)
    }
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.diagnostic.message)
    }
}

impl std::error::Error for Report<'_> {}

impl miette::Diagnostic for Report<'_> {
    fn code<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        Some(Box::new(self.diagnostic.code))
    }
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.diagnostic.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.diagnostic
            .help
            .as_ref()
            .map(|h| Box::new(h) as Box<dyn fmt::Display>)
    }
    fn source_code(&self) -> Option<&dyn miette::SourceCode> {
        Some(&self.source)
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = miette::LabeledSpan> + '_>> {
        Some(Box::new(self.labels.iter().cloned()))
    }
}

/// One label as miette draws it, clamped into the source.
fn miette_label(source: &str, label: &Label, primary: bool) -> miette::LabeledSpan {
    let text = (!label.message.is_empty()).then(|| label.message.clone());
    let s = clamp_span(source, label.span);
    let span = miette::SourceSpan::new(s.start.into(), s.len());
    if primary {
        miette::LabeledSpan::new_primary_with_span(text, span)
    } else {
        miette::LabeledSpan::new_with_span(text, span)
    }
}

/// How to draw human-readable reports.
#[derive(Clone, Copy, Debug)]
pub struct HumanStyle {
    pub color: bool,
    /// Line width; `None` = miette's default (80).
    pub width: Option<usize>,
}

/// miette's graphical report of every diagnostic, one after the other.
pub fn render_human(
    diagnostics: &[Diagnostic],
    file_name: &str,
    source: &str,
    style: HumanStyle,
) -> String {
    let theme = if style.color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    let mut handler = miette::GraphicalReportHandler::new_themed(theme).with_links(false);
    if let Some(w) = style.width {
        handler = handler.with_width(w);
    }
    let mut out = String::new();
    for d in diagnostics {
        let report = Report {
            diagnostic: d,
            source: miette::NamedSource::new(file_name, source.to_string()),
            labels: std::iter::once(miette_label(source, &d.primary, true))
                .chain(d.secondary.iter().map(|l| miette_label(source, l, false)))
                .collect(),
        };
        if handler.render_report(&mut out, &report).is_err() {
            // Rendering into a String cannot fail; keep the message if it ever does.
            out.push_str(&d.headline());
            out.push('\n');
        }
    }
    out
}

/// One `file:line:column: severity[code]: message` line per diagnostic.
pub fn render_short(diagnostics: &[Diagnostic], file_name: &str, source: &str) -> String {
    let index = LineIndex::new(source);
    let mut out = String::new();
    for d in diagnostics {
        let (line, column) = index.line_column(d.primary_span().start);
        out.push_str(&format!("{file_name}:{line}:{column}: {}\n", d.headline()));
    }
    out
}

/// The JSON document of `egc check --format json` (docs/diagnostics.md, "Output formats of `egc check`"; outside tools rely on its shape).
#[derive(Clone, Debug, Serialize)]
pub struct JsonReport {
    pub version: u32,
    pub files: Vec<JsonFile>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JsonFile {
    pub file: String,
    pub diagnostics: Vec<JsonDiagnostic>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JsonDiagnostic {
    pub code: String,
    pub severity: String,
    pub message: String,
    pub help: Option<String>,
    pub labels: Vec<JsonLabel>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JsonLabel {
    pub message: String,
    pub offset: usize,
    pub length: usize,
    pub line: usize,
    pub column: usize,
}

/// The JSON entry of one file.
pub fn json_file(diagnostics: &[Diagnostic], file_name: &str, source: &str) -> JsonFile {
    let index = LineIndex::new(source);
    JsonFile {
        file: file_name.to_string(),
        diagnostics: diagnostics
            .iter()
            .map(|d| JsonDiagnostic {
                code: d.code.to_string(),
                severity: d.severity.as_str().to_string(),
                message: d.message.clone(),
                help: d.help.clone(),
                labels: d
                    .labels()
                    .map(|l| {
                        let s = clamp_span(source, l.span);
                        let (line, column) = index.line_column(s.start);
                        JsonLabel {
                            message: l.message.clone(),
                            offset: s.start,
                            length: s.len(),
                            line,
                            column,
                        }
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// The whole JSON document, pretty or compact.
pub fn render_json(files: Vec<JsonFile>, pretty: bool) -> String {
    let report = JsonReport { version: 1, files };
    let text = if pretty {
        serde_json::to_string_pretty(&report)
    } else {
        serde_json::to_string(&report)
    };
    // Serialising plain strings and numbers cannot fail.
    text.unwrap_or_else(|e| format!("{{\"version\": 1, \"error\": \"{e}\"}}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        let idx = LineIndex::new("ab\ncdé\nx");
        assert_eq!(idx.line_column(0), (1, 1));
        assert_eq!(idx.line_column(3), (2, 1));
        // `x` is after a two-byte character: column counts characters.
        assert_eq!(idx.line_column(8), (3, 1));
        assert_eq!(idx.line_column(7), (2, 4));
        assert_eq!(idx.line_column(5), (2, 3));
    }

    #[test]
    fn clamp_span_stays_on_char_boundaries() {
        let s = "é";
        assert_eq!(clamp_span(s, Span::new(1, 10)), Span::new(0, 2));
    }
}
