//! Diagnostics: one type for every problem the compiler or the interpreter reports, its
//! stable codes, and the three renderings (miette's graphical report, one line per
//! problem, and the JSON shape of the language reference).

pub mod codes;
pub mod problem;
pub mod problems;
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
            escape_controls(&self.message)
        )
    }
}

/// `n` things in a message: "1 run", "2 runs", "0 runs" (`noun` is the singular, and
/// its plural takes an `s`).
pub fn count(n: usize, noun: &str) -> String {
    if n == 1 {
        format!("1 {noun}")
    } else {
        format!("{n} {noun}s")
    }
}

/// A file's diagnostics counted, as `egc check` ends its report on them: "2 errors, 1
/// warning"; `None` when there are none.
pub fn tally(diagnostics: &[Diagnostic]) -> Option<String> {
    let errors = diagnostics
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .count();
    match (errors, diagnostics.len() - errors) {
        (0, 0) => None,
        (0, w) => Some(count(w, "warning")),
        (e, 0) => Some(count(e, "error")),
        (e, w) => Some(format!("{}, {}", count(e, "error"), count(w, "warning"))),
    }
}

/// How many diagnostics of one file are shown, in every rendering and by the language
/// server: past a hundred, more of them help no one (a minified file or a wrong one can
/// make tens of thousands), and drawing each costs time and output. Errors are shown
/// before warnings; what is left out is counted ([`NotShown`]).
pub(crate) const MAX_SHOWN: usize = 100;

/// How many diagnostics of a file were left out of its rendering.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct NotShown {
    pub errors: usize,
    pub warnings: usize,
}

impl NotShown {
    pub fn is_empty(&self) -> bool {
        self.errors + self.warnings == 0
    }

    /// "9,900 more errors and 1 more warning are not shown", or `None` when every
    /// diagnostic is.
    pub fn sentence(&self) -> Option<String> {
        let more = |n: usize, noun: &str| match n {
            1 => format!("1 more {noun}"),
            n => format!("{} more {noun}s", thousands(n)),
        };
        let (e, w) = (self.errors, self.warnings);
        let what = match (e, w) {
            (0, 0) => return None,
            (e, 0) => more(e, "error"),
            (0, w) => more(w, "warning"),
            (e, w) => format!("{} and {}", more(e, "error"), more(w, "warning")),
        };
        let verb = if e + w == 1 { "is" } else { "are" };
        Some(format!(
            "{what} {verb} not shown: only the first {MAX_SHOWN} problems of a file are, \
             errors first"
        ))
    }
}

/// `n` with a comma every three digits: 12,345.
pub fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The diagnostics of one file that are shown, in their order: the errors first, then
/// the warnings, [`MAX_SHOWN`] in all; and how many of each are not.
pub fn shown(diagnostics: &[Diagnostic]) -> (Vec<&Diagnostic>, NotShown) {
    let errors = diagnostics.iter().filter(|d| d.is_error()).count();
    let warnings = diagnostics.len() - errors;
    let shown_errors = errors.min(MAX_SHOWN);
    let shown_warnings = warnings.min(MAX_SHOWN - shown_errors);
    let (mut e, mut w) = (0, 0);
    let kept = diagnostics
        .iter()
        .filter(|d| {
            let (count, limit) = if d.is_error() {
                (&mut e, shown_errors)
            } else {
                (&mut w, shown_warnings)
            };
            *count += 1;
            *count <= limit
        })
        .collect();
    let not_shown = NotShown {
        errors: errors - shown_errors,
        warnings: warnings - shown_warnings,
    };
    (kept, not_shown)
}

/// Sort diagnostics by position (primary span), then by code, for stable output.
pub fn sort(diagnostics: &mut [Diagnostic]) {
    diagnostics.sort_by(|a, b| {
        let (sa, sb) = (a.primary_span(), b.primary_span());
        (sa.start, sa.end, a.code, &a.message).cmp(&(sb.start, sb.end, b.code, &b.message))
    });
}

/// Byte offset -> 1-based line and column (columns count characters). A line ends at
/// `\n`, `\r\n` or a lone `\r`, as in the scanner, in every rendering.
pub struct LineIndex<'a> {
    source: &'a str,
    /// Byte offset of the start of every line.
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub fn new(source: &'a str) -> Self {
        let bytes = source.as_bytes();
        let mut starts = vec![0];
        for (i, &b) in bytes.iter().enumerate() {
            let lone_cr = b == b'\r' && bytes.get(i + 1) != Some(&b'\n');
            if b == b'\n' || lone_cr {
                starts.push(i + 1);
            }
        }
        LineIndex { source, starts }
    }

    /// 0-based line of a byte offset (clamped into the source).
    fn line_of(&self, offset: usize) -> usize {
        self.starts
            .partition_point(|&s| s <= offset.min(self.source.len()))
            - 1
    }

    /// Byte offset just past line `line` (0-based), its line break included.
    fn line_end(&self, line: usize) -> usize {
        self.starts
            .get(line + 1)
            .copied()
            .unwrap_or(self.source.len())
    }

    /// 1-based (line, column) of a byte offset, clamped into the source.
    pub(crate) fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.source.len());
        let line = self.line_of(offset);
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

/// Whether a character of a message is shown escaped: every control character, so
/// that a name, label or token quoted from a hostile file can neither move the cursor
/// nor colour the terminal, nor break the one-line-per-problem short format.
fn is_escaped(c: char) -> bool {
    c.is_control()
}

/// `text` with every control character written as a Rust escape (`\u{1b}`, `\0`,
/// `\n`); the text itself when it has none.
pub(crate) fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(is_escaped) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '\0' => out.push_str("\\0"),
            c if is_escaped(c) => out.extend(c.escape_default()),
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// The source as miette draws it: a lone `\r` becomes `\n` (miette reads it as a line
/// break in one place and not in another), and every other control character but a tab
/// becomes `?`, so the snippet cannot drive the terminal. Both keep every byte offset.
fn display_source(source: &str) -> std::borrow::Cow<'_, str> {
    let bytes = source.as_bytes();
    let shown = |i: usize, c: char| match c {
        '\r' if bytes.get(i + 1) != Some(&b'\n') => Some("\n".to_string()),
        '\t' | '\n' | '\r' => None,
        c if c.is_control() => Some("?".repeat(c.len_utf8())),
        _ => None,
    };
    if !source.char_indices().any(|(i, c)| shown(i, c).is_some()) {
        return std::borrow::Cow::Borrowed(source);
    }
    let mut out = String::with_capacity(source.len());
    for (i, c) in source.char_indices() {
        match shown(i, c) {
            Some(s) => out.push_str(&s),
            None => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// The source as miette reads it: every read goes to the few lines around the span,
/// found through the line index, so drawing one report costs the size of its snippet,
/// not of the file (miette's own `str` source scans from the file's start each time).
struct Window<'a> {
    name: &'a str,
    text: &'a str,
    index: &'a LineIndex<'a>,
    /// When `text` is a [`Cut`] of the source: the cut and the source's own index, for
    /// the line and column the report names.
    cut: Option<(&'a Cut, &'a LineIndex<'a>)>,
}

/// Lines longer than this (bytes) are cut around the spans drawn on them: miette pads
/// with a column as a format width, which panics past 65,535, and a minified file's one
/// line would otherwise be drawn whole under every diagnostic.
const LONG_LINE: usize = 1000;
/// Bytes of a cut line kept on each side of a span's start and end.
const KEEP: usize = 80;
/// What stands for the cut parts of a line.
const ELIDED: &str = "…";

/// The lines a diagnostic is drawn with (the spans' lines, one line of context on each
/// side), the long ones cut around the spans' ends; for mapping between the two texts,
/// where each piece kept from the source starts in both.
struct Cut {
    text: String,
    /// The source's line of the cut's first line.
    first_line: usize,
    /// (offset in the cut, offset in the source, length) of each piece kept.
    pieces: Vec<(usize, usize, usize)>,
}

impl Cut {
    /// The cut of `source` (indexed by `index`) for `spans`, if one of their lines is
    /// long; `None` when the source can be drawn as it is.
    fn of(source: &str, index: &LineIndex, spans: &[Span]) -> Option<Cut> {
        let lo = spans.iter().map(|s| s.start).min()?;
        let hi = spans.iter().map(|s| s.end).max()?;
        let first = index.line_of(lo).saturating_sub(1);
        let last = (index.line_of(hi) + 1).min(index.starts.len() - 1);
        let content_end = |line: usize| {
            let end = index.line_end(line);
            let text = &source[index.starts[line]..end];
            end - (text.len() - text.trim_end_matches(['\n', '\r']).len())
        };
        if (first..=last).all(|l| content_end(l) - index.starts[l] <= LONG_LINE) {
            return None;
        }
        let boundary = |i: usize| {
            let mut i = i.min(source.len());
            while !source.is_char_boundary(i) {
                i -= 1;
            }
            i
        };
        let mut cut = Cut {
            text: String::new(),
            first_line: first,
            pieces: Vec::new(),
        };
        for line in first..=last {
            let (start, end) = (index.starts[line], content_end(line));
            let mut keep: Vec<(usize, usize)> = if end - start <= LONG_LINE {
                vec![(start, end)]
            } else {
                let ends = spans.iter().flat_map(|s| [s.start, s.end]);
                let mut around: Vec<(usize, usize)> = ends
                    .filter(|&b| start <= b && b <= end)
                    .map(|b| {
                        let from = boundary(b.saturating_sub(KEEP).max(start));
                        (from, boundary((b + KEEP).min(end)))
                    })
                    .collect();
                if around.is_empty() {
                    around.push((start, boundary(start + 2 * KEEP)));
                }
                around
            };
            keep.sort_unstable();
            let mut at = start;
            for (from, to) in merged(keep) {
                if from > at {
                    cut.text.push_str(ELIDED);
                }
                cut.pieces.push((cut.text.len(), from, to - from));
                cut.text.push_str(&source[from..to]);
                at = to;
            }
            if at < end {
                cut.text.push_str(ELIDED);
            }
            cut.text.push_str(&source[end..index.line_end(line)]);
        }
        Some(cut)
    }

    /// Where a source offset kept in the cut is in the cut (a span's ends always are).
    fn to_cut(&self, offset: usize) -> usize {
        self.pieces
            .iter()
            .find(|&&(_, from, len)| from <= offset && offset <= from + len)
            .map_or(self.text.len(), |&(at, from, _)| at + offset - from)
    }

    /// Where an offset of the cut is in the source (the next piece's start for one in
    /// an elided part).
    fn to_source(&self, offset: usize) -> usize {
        self.pieces
            .iter()
            .find(|&&(at, _, len)| offset <= at + len)
            .map_or_else(
                || self.pieces.last().map_or(0, |&(_, from, len)| from + len),
                |&(at, from, _)| from + offset.saturating_sub(at),
            )
    }
}

/// Sorted ranges with the overlapping and touching ones merged.
fn merged(ranges: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (from, to) in ranges {
        match out.last_mut() {
            Some(last) if from <= last.1 => last.1 = last.1.max(to),
            _ => out.push((from, to)),
        }
    }
    out
}

impl miette::SourceCode for Window<'_> {
    fn read_span<'b>(
        &'b self,
        span: &miette::SourceSpan,
        before: usize,
        after: usize,
    ) -> Result<Box<dyn miette::SpanContents<'b> + 'b>, miette::MietteError> {
        let first = self.index.line_of(span.offset()).saturating_sub(before);
        let last_byte = (span.offset() + span.len())
            .saturating_sub(1)
            .max(span.offset());
        let last = (self.index.line_of(last_byte) + after).min(self.index.starts.len() - 1);
        let base = self.index.starts[first];
        let end = self.index.line_end(last).max(base);
        let window = self.text.get(base..end).unwrap_or("");
        let local = miette::SourceSpan::new(span.offset().saturating_sub(base).into(), span.len());
        let contents = miette::SourceCode::read_span(window, &local, before, after)?;
        // A cut names the source's line, and for the location (read without context)
        // the source's column.
        let (lines, column) = match self.cut {
            None => (first, contents.column()),
            Some((cut, source)) => {
                let at = cut.to_source(contents.span().offset() + base);
                let column = at - source.starts[source.line_of(at)];
                (first + cut.first_line, if before == 0 { column } else { 0 })
            }
        };
        Ok(Box::new(miette::MietteSpanContents::new_named(
            self.name.to_string(),
            contents.data(),
            miette::SourceSpan::new(
                (contents.span().offset() + base).into(),
                contents.span().len(),
            ),
            contents.line() + lines,
            column,
            // miette's own `str` source counts the lines from the file's start, and
            // merges two labels' snippets by that count: keep its count, and its merging.
            contents.line_count() + lines,
        )))
    }
}

/// A diagnostic with its source, as miette wants it.
struct Report<'a> {
    headline: String,
    help: Option<String>,
    severity: Severity,
    source: Window<'a>,
    /// The primary label first, clamped into the source.
    labels: Vec<miette::LabeledSpan>,
}

impl fmt::Debug for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline)
    }
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.headline)
    }
}

impl std::error::Error for Report<'_> {}

impl miette::Diagnostic for Report<'_> {
    // No `code`: the headline carries it, `error[EG101]: ...`, as rustc writes it.
    fn severity(&self) -> Option<miette::Severity> {
        Some(match self.severity {
            Severity::Error => miette::Severity::Error,
            Severity::Warning => miette::Severity::Warning,
        })
    }
    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.help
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

/// The spans the labels of `d` are drawn on. miette draws the labels of one line left
/// to right and cannot nest them: a label around another one is pushed past its span.
/// So a one-line label that contains others is drawn on its part outside them (the
/// longer side, the left one on a tie), e.g. `E1 -> Ee by` around `-0.2`.
fn drawn_spans(source: &str, d: &Diagnostic) -> Vec<Span> {
    let spans: Vec<Span> = d.labels().map(|l| clamp_span(source, l.span)).collect();
    spans
        .iter()
        .enumerate()
        .map(|(i, &outer)| {
            let text = &source[outer.start..outer.end];
            if text.contains(['\n', '\r']) {
                return outer;
            }
            let inner = spans.iter().enumerate().filter(|&(j, s)| {
                j != i && *s != outer && outer.start <= s.start && s.end <= outer.end
            });
            let Some((lo, hi)) = inner.fold(None, |acc: Option<(usize, usize)>, (_, s)| {
                Some(acc.map_or((s.start, s.end), |(a, b)| (a.min(s.start), b.max(s.end))))
            }) else {
                return outer;
            };
            let left = &source[outer.start..lo];
            let right = &source[hi..outer.end];
            let left = Span::new(outer.start, outer.start + left.trim_end().len());
            let right = Span::new(hi + (right.len() - right.trim_start().len()), outer.end);
            match (left.is_empty(), right.is_empty()) {
                (true, true) => outer,
                (false, true) => left,
                (true, false) => right,
                (false, false) if left.len() >= right.len() => left,
                (false, false) => right,
            }
        })
        .collect()
}

/// How to draw human-readable reports.
#[derive(Clone, Copy, Debug)]
pub struct HumanStyle {
    pub color: bool,
    /// Line width; `None` = miette's default (80).
    pub width: Option<usize>,
}

/// miette's graphical report of every diagnostic, one after the other, each under a
/// headline `error[EG101]: message` (a blank line between two). The source is indexed
/// once, so the work is linear in the number of diagnostics and their snippets.
pub fn render_human(
    diagnostics: &[Diagnostic],
    file_name: &str,
    source: &str,
    style: HumanStyle,
) -> String {
    let mut theme = if style.color {
        miette::GraphicalTheme::unicode()
    } else {
        miette::GraphicalTheme::unicode_nocolor()
    };
    // The headline says the severity in words; no icon before it.
    theme.characters.error = String::new();
    theme.characters.warning = String::new();
    let mut handler = miette::GraphicalReportHandler::new_themed(theme).with_links(false);
    if let Some(w) = style.width {
        handler = handler.with_width(w);
    }
    let text = display_source(source);
    let index = LineIndex::new(&text);
    let mut out = String::new();
    let (diagnostics, not_shown) = shown(diagnostics);
    for (n, d) in diagnostics.into_iter().enumerate() {
        let spans = drawn_spans(&text, d);
        let cut = Cut::of(&text, &index, &spans);
        let cut_index = cut.as_ref().map(|c| LineIndex::new(&c.text));
        let labels = d
            .labels()
            .zip(spans)
            .enumerate()
            .map(|(i, (l, s))| {
                let message =
                    (!l.message.is_empty()).then(|| escape_controls(&l.message).into_owned());
                let s = match &cut {
                    Some(c) => Span::new(c.to_cut(s.start), c.to_cut(s.end)),
                    None => s,
                };
                let span = miette::SourceSpan::new(s.start.into(), s.len());
                if i == 0 {
                    miette::LabeledSpan::new_primary_with_span(message, span)
                } else {
                    miette::LabeledSpan::new_with_span(message, span)
                }
            })
            .collect();
        let headline = d.headline();
        let report = Report {
            headline: headline.clone(),
            help: d.help.as_deref().map(|h| escape_controls(h).into_owned()),
            severity: d.severity,
            source: match (&cut, &cut_index) {
                (Some(c), Some(ci)) => Window {
                    name: file_name,
                    text: &c.text,
                    index: ci,
                    cut: Some((c, &index)),
                },
                _ => Window {
                    name: file_name,
                    text: &text,
                    index: &index,
                    cut: None,
                },
            },
            labels,
        };
        if n > 0 {
            out.push('\n');
        }
        let mut drawn = String::new();
        if handler.render_report(&mut drawn, &report).is_err() {
            // Rendering into a String cannot fail; keep the message if it ever does.
            drawn = format!("{headline}\n");
        }
        // miette indents the headline past the (empty) icon: start it at the margin.
        let word = d.severity.as_str();
        let at = drawn.find(word).filter(|&i| !drawn[..i].contains('\n'));
        let drawn = at.map_or(drawn.as_str(), |i| &drawn[i..]);
        if style.color {
            let colour = match d.severity {
                Severity::Error => "\u{1b}[1;31m",
                Severity::Warning => "\u{1b}[1;33m",
            };
            let head = word.len() + d.code.len() + 2;
            out.push_str(&format!(
                "{colour}{}\u{1b}[0m",
                &drawn[..head.min(drawn.len())]
            ));
            out.push_str(&drawn[head.min(drawn.len())..]);
        } else {
            out.push_str(drawn);
        }
    }
    if let Some(sentence) = not_shown.sentence() {
        out.push_str(&format!("\nnote: {file_name}: {sentence}\n"));
    }
    out
}

/// One `file:line:column: severity[code]: message` line per diagnostic.
pub fn render_short(diagnostics: &[Diagnostic], file_name: &str, source: &str) -> String {
    let index = LineIndex::new(source);
    let mut out = String::new();
    let (diagnostics, not_shown) = shown(diagnostics);
    for d in diagnostics {
        let (line, column) = index.line_column(d.primary_span().start);
        out.push_str(&format!("{file_name}:{line}:{column}: {}\n", d.headline()));
    }
    // Without a line and column: a tool that reads `file:line:column:` lines skips it.
    if let Some(sentence) = not_shown.sentence() {
        out.push_str(&format!("{file_name}: note: {sentence}\n"));
    }
    out
}

/// The JSON document of `egc check --format json` (docs/diagnostics.md, "Output formats of `egc check`"; outside tools rely on its shape).
#[derive(Clone, Debug, Serialize)]
pub(crate) struct JsonReport {
    pub version: u32,
    pub files: Vec<JsonFile>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JsonFile {
    pub file: String,
    pub diagnostics: Vec<JsonDiagnostic>,
    /// Why the file could not be read (then it has no diagnostics); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// What the checker proved of the file's loops (their lap-time and lap-count
    /// bounds); absent for a file without loops.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub loops: Vec<serde_json::Value>,
    /// How many diagnostics were left out ([`MAX_SHOWN`]); absent when none were.
    #[serde(skip_serializing_if = "NotShown::is_empty")]
    pub not_shown: NotShown,
}

/// The JSON entry of a file that could not be read.
pub fn json_unreadable(file_name: &str, error: impl Into<String>) -> JsonFile {
    JsonFile {
        loops: Vec::new(),
        file: file_name.to_string(),
        diagnostics: Vec::new(),
        error: Some(error.into()),
        not_shown: NotShown::default(),
    }
}

/// A file's bytes as text, or why they are not UTF-8, with the byte position of the
/// first invalid byte ("invalid UTF-8 at byte 12").
pub fn source_text(bytes: Vec<u8>) -> Result<String, String> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        format!("invalid UTF-8 at byte {at}: the file must be UTF-8 text")
    })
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
    let (diagnostics, not_shown) = shown(diagnostics);
    JsonFile {
        loops: Vec::new(),
        file: file_name.to_string(),
        error: None,
        not_shown,
        diagnostics: diagnostics
            .into_iter()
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
    fn a_lone_carriage_return_ends_a_line() {
        let idx = LineIndex::new("a\rb\r\nc\nd");
        assert_eq!(idx.line_column(2), (2, 1));
        assert_eq!(idx.line_column(5), (3, 1));
        assert_eq!(idx.line_column(7), (4, 1));
    }

    /// The window gives miette what its own `str` source gives (the same bytes, span,
    /// line and column), from the few lines around the span only.
    #[test]
    fn a_window_reads_what_the_whole_source_reads() {
        use miette::SourceCode;
        let source: String = (0..3_000).map(|i| format!("line {i} é\n")).collect();
        let index = LineIndex::new(&source);
        let window = Window {
            name: "f",
            text: &source,
            index: &index,
            cut: None,
        };
        for (at, len, ctx) in [
            (0, 4, 1),
            (30, 0, 2),
            (20_000, 30, 1),
            (source.len() - 5, 5, 3),
        ] {
            let at = (0..=at)
                .rev()
                .find(|&i| source.is_char_boundary(i))
                .unwrap_or(0);
            let span = miette::SourceSpan::new(at.into(), len);
            let (Ok(w), Ok(full)) = (
                window.read_span(&span, ctx, ctx),
                source.read_span(&span, ctx, ctx),
            ) else {
                panic!("both read {at}");
            };
            assert_eq!(w.data(), full.data(), "{at}");
            assert_eq!(w.span(), full.span(), "{at}");
            assert_eq!((w.line(), w.column()), (full.line(), full.column()), "{at}");
            assert!(
                w.data().len() <= 20 * (2 * ctx + 3),
                "{at}: read {}",
                w.data().len()
            );
        }
    }

    #[test]
    fn control_characters_are_escaped_in_messages() {
        assert_eq!(escape_controls("a\u{1b}[31mb\0c\n"), "a\\u{1b}[31mb\\0c\\n");
        assert!(matches!(
            escape_controls("plain `x`"),
            std::borrow::Cow::Borrowed(_)
        ));
        let d = Diagnostic::error("EG100", "found `\u{7}`", Span::new(0, 1), "here\u{1b}");
        let short = render_short(std::slice::from_ref(&d), "f", "\u{7}");
        assert_eq!(short, "f:1:1: error[EG100]: found `\\u{7}`\n");
        let style = HumanStyle {
            color: false,
            width: Some(80),
        };
        let human = render_human(&[d], "f", "\u{7}\u{1b}", style);
        assert!(!human.contains(['\u{7}', '\u{1b}']), "{human}");
        assert!(
            human.starts_with("error[EG100]: found `\\u{7}`\n"),
            "{human}"
        );
    }

    /// A label around another one on the same line is drawn beside it.
    #[test]
    fn nested_labels_are_drawn_apart() {
        let source = "E1 -> Ee by -0.2;";
        let d = Diagnostic::error("EG003", "m", Span::new(12, 16), "low")
            .with_secondary(Span::new(0, 16), "edge");
        assert_eq!(
            drawn_spans(source, &d),
            [Span::new(12, 16), Span::new(0, 11)]
        );
        let d = Diagnostic::error("EG112", "m", Span::new(0, 9), "called")
            .with_secondary(Span::new(0, 4), "fn");
        assert_eq!(
            drawn_spans("sqrt(1, 2)", &d),
            [Span::new(4, 9), Span::new(0, 4)]
        );
    }

    #[test]
    fn clamp_span_stays_on_char_boundaries() {
        let s = "é";
        assert_eq!(clamp_span(s, Span::new(1, 10)), Span::new(0, 2));
    }
}
