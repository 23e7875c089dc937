//! The printer behind `egc fmt`: lines and the comment cursor. The layout of each kind
//! of statement and of expressions is in the child modules (`statements`, `control`,
//! `robot`, `expr`).

use crate::syntax::ast::{self, Comment, Expr, Item};

use super::INDENT;

mod control;
mod expr;
mod robot;
mod statements;

/// One output line: its code, and a one-line trailing comment to align.
#[derive(Default)]
struct Line {
    text: String,
    trailing: Option<String>,
}

struct Printer<'a> {
    src: &'a str,
    /// Every comment of the file (to skip them when looking for a token).
    all: &'a [Comment],
    /// The comments to write (empty when only measuring a one-line form).
    pending: &'a [Comment],
    /// Cursor into `pending`: the comments before it are written.
    next: usize,
    lines: Vec<Line>,
    /// Column where text continues after a line comment forced a break.
    cont: usize,
    /// A line comment (or trailing comment) ended the current line: the next text
    /// starts a new line at `cont`.
    break_pending: bool,
    /// A block comment was just written inline: the next token is set off by a space.
    space_pending: bool,
    /// Measuring: every statement on one line, whatever its width.
    flat: bool,
}

/// An expression on one line, without comments, as `fmt` prints it (labels of
/// `egc graph`, width measurements).
pub fn expr_to_string(source: &str, expr: &Expr) -> String {
    let mut p = Printer::measuring(source, &[]);
    p.expr(expr);
    p.lines.pop().map(|l| l.text).unwrap_or_default()
}

pub fn print_file(source: &str, file: &ast::File) -> String {
    let mut p = Printer {
        src: source,
        all: &file.comments,
        pending: &file.comments,
        next: 0,
        lines: Vec::new(),
        cont: INDENT,
        break_pending: false,
        space_pending: false,
        flat: false,
    };
    let mut prev_end = None;
    for (i, item) in file.items.iter().enumerate() {
        let span = item.span();
        let last = p.own_line_comments(prev_end, span.start, 0);
        p.open_line(last, span.start, 0);
        p.cont = INDENT;
        p.item(item);
        let limit = file
            .items
            .get(i + 1)
            .map_or(source.len(), |next| next.span().start);
        p.trailing(span.end, limit);
        prev_end = Some(span.end.max(p.written_until()));
    }
    p.own_line_comments(prev_end, source.len(), 0);
    p.render()
}

fn width(s: &str) -> usize {
    s.chars().count()
}

fn is_line_comment(c: &Comment) -> bool {
    c.text.starts_with("//")
}

fn comment_text(c: &Comment) -> &str {
    // A line comment's text may end in `\r` or blanks: never keep trailing whitespace.
    if is_line_comment(c) {
        c.text.trim_end()
    } else {
        &c.text
    }
}

impl<'a> Printer<'a> {
    fn measuring(src: &'a str, all: &'a [Comment]) -> Self {
        Printer {
            src,
            all,
            pending: &[],
            next: 0,
            lines: vec![Line::default()],
            cont: INDENT,
            break_pending: false,
            space_pending: false,
            flat: true,
        }
    }

    /// Width of an expression printed on one line without comments.
    fn measure_expr(&self, e: &Expr) -> usize {
        let mut m = Printer::measuring(self.src, self.all);
        m.expr(e);
        m.col()
    }

    /// Width of a statement printed on one line without comments.
    fn measure_item(&self, item: &Item) -> usize {
        let mut m = Printer::measuring(self.src, self.all);
        m.item(item);
        m.col()
    }

    /// The end of the last comment written (0 if none).
    fn written_until(&self) -> usize {
        self.next
            .checked_sub(1)
            .and_then(|i| self.pending.get(i))
            .map_or(0, |c| c.span.end)
    }

    fn cur(&mut self) -> &mut Line {
        if self.lines.is_empty() {
            self.lines.push(Line::default());
        }
        let last = self.lines.len() - 1;
        &mut self.lines[last]
    }

    fn col(&self) -> usize {
        self.lines.last().map_or(0, |l| width(&l.text))
    }

    /// Start a new line indented to `col`.
    fn newline_to(&mut self, col: usize) {
        if let Some(l) = self.lines.last_mut() {
            let kept = l.text.trim_end().len();
            l.text.truncate(kept);
        }
        self.lines.push(Line {
            text: " ".repeat(col),
            trailing: None,
        });
        self.break_pending = false;
        self.space_pending = false;
    }

    /// Start the line of a statement, block entry or own-line comment.
    fn start_line(&mut self, indent: usize, blank_before: bool) {
        if self.lines.is_empty() {
            self.lines.push(Line {
                text: " ".repeat(indent),
                trailing: None,
            });
            self.break_pending = false;
            return;
        }
        if blank_before {
            self.newline_to(0);
        }
        self.newline_to(indent);
    }

    /// Append text (which may hold line breaks: a block comment, written verbatim).
    fn text(&mut self, s: &str) {
        if self.break_pending {
            let cont = self.cont;
            self.newline_to(cont);
        }
        if self.space_pending {
            self.space_pending = false;
            if !s.starts_with([',', ')', ']', ';', ':']) {
                self.space();
            }
        }
        let mut parts = s.split('\n');
        if let Some(first) = parts.next() {
            self.cur().text.push_str(first);
        }
        for part in parts {
            if let Some(l) = self.lines.last_mut() {
                let kept = l.text.trim_end().len();
                l.text.truncate(kept);
            }
            self.lines.push(Line {
                text: part.to_string(),
                trailing: None,
            });
        }
    }

    /// `pad` spaces and one more, to align what follows (only one after a comment).
    fn pad(&mut self, pad: usize) {
        if self.break_pending || self.space_pending || self.cur().text.ends_with(' ') {
            self.space();
            return;
        }
        let l = self.cur();
        l.text.push_str(&" ".repeat(pad + 1));
    }

    /// One space, unless at the start of a line or after one.
    fn space(&mut self) {
        if self.break_pending {
            return;
        }
        let l = self.cur();
        if !l.text.is_empty() && !l.text.ends_with(' ') {
            l.text.push(' ');
        }
    }

    fn comment_inline(&mut self, c: &Comment) {
        if self.break_pending {
            let cont = self.cont;
            self.newline_to(cont);
        }
        let l = self.cur();
        if !l.text.is_empty() && !l.text.ends_with([' ', '(', '[']) {
            l.text.push(' ');
        }
        self.space_pending = false;
        self.text(comment_text(c));
        if is_line_comment(c) {
            self.break_pending = true;
        } else {
            self.space_pending = true;
        }
    }

    /// Write, inline, every comment that starts before `pos`.
    fn flush_before(&mut self, pos: usize) {
        while let Some(c) = self.pending.get(self.next) {
            if c.span.start >= pos {
                break;
            }
            self.next += 1;
            self.comment_inline(c);
        }
    }

    /// Write, inline, the comments before `limit` on the same source line as `after`.
    fn flush_same_line(&mut self, mut after: usize, limit: usize) {
        while let Some(c) = self.pending.get(self.next) {
            if c.span.start >= limit
                || self
                    .src
                    .get(after..c.span.start)
                    .is_none_or(|g| g.contains('\n'))
            {
                break;
            }
            self.next += 1;
            after = c.span.end;
            self.comment_inline(c);
        }
    }

    /// A token at source position `pos`: the comments before it first.
    fn token(&mut self, pos: usize, s: &str) {
        self.flush_before(pos);
        self.text(s);
    }

    /// The position of `sym` in `[from, to)`, outside comments (`from` if absent: the
    /// parser guarantees it is there, this only keeps a bad span from panicking).
    fn find(&self, from: usize, to: usize, sym: &str) -> usize {
        let bytes = self.src.as_bytes();
        let to = to.min(bytes.len());
        let mut k = self.all.partition_point(|c| c.span.end <= from);
        let mut i = from;
        while i < to {
            if let Some(c) = self.all.get(k)
                && c.span.start <= i
            {
                i = i.max(c.span.end);
                k += 1;
                continue;
            }
            if bytes[i..].starts_with(sym.as_bytes()) {
                return i;
            }
            i += 1;
        }
        from
    }

    /// A keyword or punctuation found in `[from, to)`.
    fn sym(&mut self, from: usize, to: usize, sym: &str) {
        let pos = self.find(from, to, sym);
        self.token(pos, sym);
    }

    fn blank_between(&self, a: usize, b: usize) -> bool {
        // A line of the gap that is blank, between its first and last (partial) lines;
        // not just two line breaks, since the gap may hold a `;` (see `semi`).
        self.src.get(a..b).is_some_and(|gap| {
            let lines: Vec<&str> = gap.split('\n').collect();
            lines.len() > 2
                && lines[1..lines.len() - 1]
                    .iter()
                    .any(|l| l.trim().is_empty())
        })
    }

    /// Comments before `limit` on lines of their own at `indent`, each after a blank
    /// line if the source has one there. Returns where the last one ends (`prev_end`
    /// if none).
    fn own_line_comments(
        &mut self,
        prev_end: Option<usize>,
        limit: usize,
        indent: usize,
    ) -> Option<usize> {
        let mut last = prev_end;
        while let Some(c) = self.pending.get(self.next) {
            if c.span.start >= limit {
                break;
            }
            self.next += 1;
            let blank = last.is_some_and(|e| self.blank_between(e, c.span.start));
            self.start_line(indent, blank);
            self.text(comment_text(c));
            last = Some(c.span.end);
        }
        last
    }

    /// The line for what starts at `at`, after a blank line if the source has one
    /// between `last` and `at` (blank lines collapse to one).
    fn open_line(&mut self, last: Option<usize>, at: usize, indent: usize) {
        let blank = last.is_some_and(|e| self.blank_between(e, at));
        self.start_line(indent, blank);
    }

    /// Comments after `end` on its source line (before `limit`): trailing comments of
    /// the current line.
    fn trailing(&mut self, end: usize, limit: usize) {
        let mut after = end;
        let mut collected: Vec<&str> = Vec::new();
        while let Some(c) = self.pending.get(self.next) {
            let same_line = if c.span.start < end {
                // Written before the `;` in the source (see `semi`).
                !self.starts_line(c.span.start)
            } else {
                self.src
                    .get(after..c.span.start)
                    .is_some_and(|g| !g.contains('\n'))
            };
            if c.span.start >= limit || !same_line {
                break;
            }
            self.next += 1;
            after = c.span.end.max(end);
            if c.text.contains('\n') || self.break_pending {
                // A block comment over several lines is written as is, not aligned.
                for t in collected.drain(..) {
                    self.space();
                    self.text(t);
                }
                self.comment_inline(c);
            } else {
                collected.push(comment_text(c));
            }
            if is_line_comment(c) {
                // It ends the line, even where the source has a `;` after it.
                break;
            }
        }
        if !collected.is_empty() {
            let joined = collected.join(" ");
            let l = self.cur();
            l.trailing = Some(joined);
            self.break_pending = true;
        }
    }

    /// The text: trailing comments of consecutive lines aligned two columns after the
    /// longest code among them; one final newline.
    fn render(mut self) -> String {
        for l in &mut self.lines {
            let kept = l.text.trim_end().len();
            l.text.truncate(kept);
        }
        let mut out = String::new();
        let mut i = 0;
        while i < self.lines.len() {
            let mut j = i;
            while j < self.lines.len() && self.lines[j].trailing.is_some() {
                j += 1;
            }
            if j == i {
                out.push_str(&self.lines[i].text);
                out.push('\n');
                i += 1;
                continue;
            }
            let col = self.lines[i..j]
                .iter()
                .map(|l| width(&l.text))
                .max()
                .unwrap_or(0)
                + 2;
            for l in &self.lines[i..j] {
                out.push_str(&l.text);
                let w = width(&l.text);
                let pad = if w == 0 { 0 } else { col - w };
                out.push_str(&" ".repeat(pad));
                out.push_str(l.trailing.as_deref().unwrap_or_default());
                out.push('\n');
            }
            i = j;
        }
        let trimmed = out.trim_end_matches('\n').len();
        out.truncate(trimmed);
        if !out.is_empty() {
            out.push('\n');
        }
        out
    }
}
