//! The printer behind `egc fmt`: lines, the comment cursor, and the layout of every
//! statement and expression.

use crate::syntax::ast::{
    self, BinaryOp, Comment, ControlDecl, EdgeDecl, EventDecl, Expr, ExprKind, Item, LearnBlock,
    MaximizeDecl, PointRef, Span, UnaryOp, WorldBlock, WorldEntry, WorldValue,
};

use super::{INDENT, MAX_WIDTH};

mod robot;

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

/// The left operands of a chain of `+` and `-` (not through parentheses), with the
/// operator before every term but the first.
fn sum_terms(e: &Expr) -> Vec<(Option<BinaryOp>, &Expr)> {
    match &e.kind {
        ExprKind::Binary(op @ (BinaryOp::Add | BinaryOp::Sub), l, r) => {
            let mut terms = sum_terms(l);
            terms.push((Some(*op), r));
            terms
        }
        _ => vec![(None, e)],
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

    // ---- statements ------------------------------------------------------------

    fn item(&mut self, item: &Item) {
        match item {
            Item::World(w) => self.world(w),
            Item::Robot(r) => self.robot(r),
            Item::Port(p) => {
                self.token(p.span.start, "port");
                self.space();
                self.ident(&p.name);
                self.space();
                self.sym(p.name.span.end, p.joint.span.start, "->");
                self.space();
                self.ident(&p.joint);
                self.semi();
            }
            Item::Start(s) => {
                self.token(s.span.start, "start");
                self.space();
                self.ident(&s.name);
                self.semi();
            }
            Item::Event(e) => self.event("event", e),
            Item::End(e) => self.event("end", e),
            Item::Control(c) => self.control(c, item),
            Item::Edge(e) => self.edge(e),
            Item::Maximize(m) => self.maximize(m, item),
            Item::Learn(l) => self.learn(l),
            Item::Stop(s) => {
                self.token(s.span.start, "stop");
                self.space();
                self.sym(s.span.start + "stop".len(), s.condition.span.start, "when");
                self.space();
                self.expr(&s.condition);
                self.semi();
            }
        }
    }

    fn ident(&mut self, i: &ast::Ident) {
        self.token(i.span.start, &i.name);
    }

    /// The `;` that ends the statement `span`. Comments between the last token and the
    /// `;` are left for [`Printer::trailing`] and [`Printer::own_line_comments`]: they
    /// end up after the `;`, where a reader looks for them.
    fn semi(&mut self) {
        self.text(";");
    }

    /// Whether only blanks precede `pos` on its source line.
    fn starts_line(&self, pos: usize) -> bool {
        self.src
            .get(..pos)
            .and_then(|before| before.rsplit('\n').next())
            .is_some_and(|line| line.trim().is_empty())
    }

    fn label(&mut self, l: &ast::StrLit) {
        let text = self.src.get(l.span.start..l.span.end).unwrap_or_default();
        self.space();
        self.token(l.span.start, text);
    }

    fn event(&mut self, kw: &str, e: &EventDecl) {
        self.token(e.span.start, kw);
        self.space();
        self.ident(&e.name);
        let mut after = e.name.span.end;
        if let Some(l) = &e.label {
            self.label(l);
            after = l.span.end;
        }
        self.space();
        self.sym(after, e.condition.span.start, "when");
        self.space();
        self.expr(&e.condition);
        self.semi();
    }

    fn point(&mut self, p: &PointRef) {
        let text = match &p.point {
            Some(member) => format!("{}.{}", p.node.name, member.name),
            None => p.node.name.clone(),
        };
        self.token(p.span.start, &text);
    }

    fn edge(&mut self, e: &EdgeDecl) {
        if let Some(r) = &e.repeat {
            self.token(r.span.start, "repeat");
            self.space();
        }
        self.point(&e.from);
        self.space();
        self.sym(e.from.span.end, e.to.span.start, "->");
        self.space();
        self.point(&e.to);
        let mut after = e.to.span.end;
        if let Some(by) = &e.by {
            self.space();
            self.sym(after, by.span.start, "by");
            self.space();
            self.expr(by);
            after = by.span.end;
        }
        if let Some(predict) = &e.predict {
            self.space();
            self.sym(after, predict.span.start, "predict");
            self.space();
            self.expr(predict);
            after = predict.span.end;
        }
        if let Some(hold) = &e.after {
            self.space();
            self.sym(after, hold.span.start, "after");
            self.space();
            self.expr(hold);
            after = hold.span.end;
        }
        if let Some(until) = e.repeat.as_ref().and_then(|r| r.until.as_ref()) {
            self.space();
            self.token(until.span.start, "until");
            for (i, exit) in until.exits.iter().enumerate() {
                let span = exit.span();
                if i > 0 {
                    self.space();
                    self.sym(after, span.start, "or");
                }
                self.space();
                // As written (`20 laps`), with its spacing made one space.
                let written = self.src.get(span.start..span.end).unwrap_or_default();
                let text = written.split_whitespace().collect::<Vec<_>>().join(" ");
                self.token(span.start, &text);
                after = span.end;
            }
        }
        self.semi();
    }

    /// `{`, the entries one per line at one indentation level, `}`.
    fn block<T>(
        &mut self,
        span: Span,
        open_from: usize,
        entries: &[T],
        entry_span: impl Fn(&T) -> Span,
        mut entry: impl FnMut(&mut Self, &T),
    ) {
        let first = entries.first().map_or(span.end, |e| entry_span(e).start);
        let lbrace = self.find(open_from, first, "{");
        let rbrace = span.end.saturating_sub(1);
        self.space();
        self.token(lbrace, "{");
        let inner_comments = self
            .pending
            .get(self.next)
            .is_some_and(|c| c.span.start < rbrace);
        if entries.is_empty() && !inner_comments {
            self.token(rbrace, "}");
            return;
        }
        self.trailing(lbrace + 1, first);
        let mut prev = None;
        for (i, e) in entries.iter().enumerate() {
            let s = entry_span(e);
            let last = self.own_line_comments(prev, s.start, INDENT);
            self.open_line(last, s.start, INDENT);
            self.cont = 2 * INDENT;
            entry(self, e);
            let limit = entries.get(i + 1).map_or(rbrace, |n| entry_span(n).start);
            self.trailing(s.end, limit);
            prev = Some(s.end.max(self.written_until()));
        }
        self.own_line_comments(prev, rbrace, INDENT);
        self.start_line(0, false);
        self.cont = INDENT;
        self.token(rbrace, "}");
    }

    fn world(&mut self, w: &WorldBlock) {
        self.token(w.span.start, "world");
        self.space();
        self.ident(&w.name);
        let mut head_end = w.name.span.end;
        if let Some(path) = &w.model {
            self.space();
            self.sym(w.name.span.end, path.span.start, "from");
            self.label(path);
            head_end = path.span.end;
            // `world NAME from "PATH";`: no block to lay out.
            if self.src[..w.span.end].trim_end().ends_with(';') {
                self.semi();
                return;
            }
        }
        self.block(w.span, head_end, &w.entries, |e| e.span, Self::world_entry);
    }

    fn world_entry(&mut self, e: &WorldEntry) {
        let key = e.key_text();
        self.token(e.span.start, &key);
        let value_start = match &e.value {
            WorldValue::Expr(x) => Some(x.span.start),
            WorldValue::Range(_, _, s) | WorldValue::Off(s) => Some(s.start),
            WorldValue::Unset(_) => None,
        };
        let mut end = e.key_span().end;
        if let Some(value_start) = value_start {
            self.space();
            self.sym(end, value_start, "=");
            self.space();
        }
        match &e.value {
            WorldValue::Expr(x) => {
                self.expr(x);
                end = x.span.end;
            }
            WorldValue::Range(lo, hi, s) => {
                self.token(s.start, "[");
                self.expr(lo);
                self.sym(lo.span.end, hi.span.start, ",");
                self.space();
                self.expr(hi);
                self.token(s.end.saturating_sub(1), "]");
                end = s.end;
            }
            WorldValue::Off(s) => {
                self.token(s.start, "off");
                end = s.end;
            }
            WorldValue::Unset(_) => {}
        }
        // `+/-` (or `±`, written as `+/-`) and the spread.
        if let Some(spread) = &e.spread {
            self.space();
            self.sym(end, spread.amount.span.start, "+/-");
            self.space();
            self.expr(&spread.amount);
            if spread.percent {
                self.token(spread.amount.span.end, "%");
            }
        }
        self.semi();
    }

    fn learn(&mut self, l: &LearnBlock) {
        self.token(l.span.start, "learn");
        self.block(
            l.span,
            l.span.start,
            &l.entries,
            |e| e.span,
            |p, e| {
                p.ident(&e.key);
                p.space();
                p.sym(e.key.span.end, e.value.span.start, "=");
                p.space();
                p.expr(&e.value);
                p.semi();
            },
        );
    }

    fn has_line_comment_in(&self, from: usize, to: usize) -> bool {
        self.pending
            .iter()
            .any(|c| from <= c.span.start && c.span.start < to && is_line_comment(c))
    }

    /// `control NAME ["label"] on PORT = PRIM(ARG: EXPR, ...);`: on one line when it
    /// fits, else one argument per line aligned after the `(` (names padded to one
    /// width, and the INITs of `learn` values too, so that `in` lines up); when even
    /// that is too wide, one argument per line at one indentation level.
    fn control(&mut self, c: &ControlDecl, item: &Item) {
        self.token(c.span.start, "control");
        self.space();
        self.ident(&c.name);
        let mut after = c.name.span.end;
        if let Some(l) = &c.label {
            self.label(l);
            after = l.span.end;
        }
        self.space();
        self.sym(after, c.port.span.start, "on");
        self.space();
        self.ident(&c.port);
        self.space();
        self.sym(c.port.span.end, c.primitive.span.start, "=");
        self.space();
        self.ident(&c.primitive);
        let first = c.args.first().map_or(c.span.end, |a| a.span.start);
        self.sym(c.primitive.span.end, first, "(");
        let rparen = c.args.last().map_or(c.primitive.span.end, |a| a.span.end);
        let rparen = self.find(rparen, c.span.end, ")");
        let broken = !self.flat
            && !c.args.is_empty()
            && (self.measure_item(item) > MAX_WIDTH
                || self.has_line_comment_in(c.primitive.span.end, rparen));
        if !broken {
            for (i, a) in c.args.iter().enumerate() {
                if i > 0 {
                    self.sym(c.args[i - 1].span.end, a.span.start, ",");
                    self.space();
                }
                self.arg(a, 0, None);
            }
        } else {
            let name_w = c
                .args
                .iter()
                .map(|a| width(&a.name.name) + 1)
                .max()
                .unwrap_or(0);
            let all_learn = c
                .args
                .iter()
                .all(|a| matches!(a.value.kind, ExprKind::Learn { .. }));
            let init_w = all_learn.then(|| {
                c.args
                    .iter()
                    .filter_map(|a| match &a.value.kind {
                        ExprKind::Learn { init, .. } => Some(self.measure_expr(init)),
                        _ => None,
                    })
                    .max()
                    .unwrap_or(0)
            });
            let open = self.col();
            let widest = c
                .args
                .iter()
                .map(|a| name_w + 1 + self.measure_arg_value(a, init_w))
                .max()
                .unwrap_or(0);
            // `,` or `);` after the widest argument.
            let aligned = open + widest + 2 <= MAX_WIDTH;
            let col = if aligned { open } else { INDENT };
            self.cont = col;
            for (i, a) in c.args.iter().enumerate() {
                if i > 0 || !aligned {
                    if i > 0 {
                        let comma = self.find(c.args[i - 1].span.end, a.span.start, ",");
                        self.token(comma, ",");
                        self.flush_same_line(comma + 1, a.span.start);
                    }
                    self.newline_to(col);
                }
                self.arg(a, name_w, init_w);
            }
            if !aligned {
                self.text(",");
                if let Some(last) = c.args.last() {
                    self.flush_same_line(last.span.end, rparen);
                }
                if self
                    .pending
                    .get(self.next)
                    .is_some_and(|x| x.span.start < rparen)
                {
                    self.newline_to(col);
                    self.flush_before(rparen);
                }
                self.newline_to(0);
            }
        }
        self.token(rparen, ")");
        self.cont = INDENT;
        self.semi();
    }

    fn measure_arg_value(&self, a: &ast::Arg, init_w: Option<usize>) -> usize {
        match (&a.value.kind, init_w) {
            (ExprKind::Learn { lo, hi, .. }, Some(w)) => {
                // `learn INIT in [LO, HI]` with INIT padded to `w`.
                "learn ".len()
                    + w
                    + " in [".len()
                    + self.measure_expr(lo)
                    + 2
                    + self.measure_expr(hi)
                    + 1
            }
            _ => self.measure_expr(&a.value),
        }
    }

    /// `NAME: VALUE`, the name padded to `name_w` columns (with its colon) in the
    /// broken form.
    fn arg(&mut self, a: &ast::Arg, name_w: usize, init_w: Option<usize>) {
        self.ident(&a.name);
        self.sym(a.name.span.end, a.value.span.start, ":");
        let pad = name_w.saturating_sub(width(&a.name.name) + 1);
        self.pad(pad);
        match (&a.value.kind, init_w) {
            (ExprKind::Learn { init, lo, hi }, Some(w)) => {
                let pad = w.saturating_sub(self.measure_expr(init));
                self.learn_expr(&a.value, init, lo, hi, pad);
            }
            _ => self.expr(&a.value),
        }
    }

    /// `maximize [at EVENT]: EXPR;`. A sum that does not fit on the line, or whose
    /// terms the source breaks over lines, is broken before `+` and `-`: the first term
    /// indented, the others after `  + ` so the terms line up; a line holds the terms
    /// the source puts on it, as long as they fit.
    fn maximize(&mut self, m: &MaximizeDecl, item: &Item) {
        self.token(m.span.start, "maximize");
        let mut after = m.span.start + "maximize".len();
        if let Some(at) = &m.at {
            self.space();
            self.sym(after, at.span.start, "at");
            self.space();
            self.ident(at);
            after = at.span.end;
        }
        if let Some(stop) = m.at_stop {
            self.space();
            self.sym(after, stop.start, "at");
            self.space();
            self.token(stop.start, "stop");
            after = stop.end;
        }
        let colon = self.find(after, m.expr.span.start, ":");
        self.token(colon, ":");
        let terms = sum_terms(&m.expr);
        let mut ops = Vec::with_capacity(terms.len());
        let mut prev_end = None::<usize>;
        for (op, t) in &terms {
            if let (Some(op), Some(p)) = (op, prev_end) {
                ops.push(self.find(p, t.span.start, op.symbol()));
            }
            prev_end = Some(t.span.end);
        }
        let source_breaks =
            terms
                .iter()
                .skip(1)
                .zip(&terms)
                .zip(&ops)
                .any(|(((_, _), (_, prev)), &pos)| {
                    self.src
                        .get(prev.span.end..pos)
                        .is_some_and(|g| g.contains('\n'))
                });
        let broken =
            !self.flat && terms.len() > 1 && (source_breaks || self.measure_item(item) > MAX_WIDTH);
        if !broken {
            self.space();
            self.expr(&m.expr);
            self.semi();
            return;
        }
        let first = terms[0].1;
        self.flush_same_line(colon + 1, first.span.start);
        self.newline_to(INDENT);
        self.cont = INDENT;
        self.expr(first);
        let mut prev = first;
        let last = terms.len() - 1;
        for (i, ((op, t), &pos)) in terms.iter().skip(1).zip(&ops).enumerate() {
            let op = op.map_or("+", BinaryOp::symbol);
            self.flush_same_line(prev.span.end, pos);
            let semi = usize::from(i + 1 == last);
            let fits = self.col() + 1 + op.len() + 1 + self.measure_expr(t) + semi <= MAX_WIDTH;
            let source_break = self
                .src
                .get(prev.span.end..pos)
                .is_some_and(|g| g.contains('\n'));
            if source_break || !fits || self.break_pending {
                self.newline_to(INDENT - 2);
                self.cont = INDENT - 2;
                self.flush_before(pos);
            } else {
                self.space();
            }
            self.token(pos, op);
            self.cont = INDENT;
            self.space();
            self.expr(t);
            prev = t;
        }
        self.semi();
    }

    // ---- expressions -----------------------------------------------------------

    fn expr(&mut self, e: &Expr) {
        match &e.kind {
            ExprKind::Number(_) => {
                // Numbers keep their source text (`0.10`, `5e-3`).
                let text = self.src.get(e.span.start..e.span.end).unwrap_or("0");
                self.token(e.span.start, text);
            }
            ExprKind::Bool(b) => self.token(e.span.start, if *b { "true" } else { "false" }),
            ExprKind::Name(parts) => {
                let text = parts
                    .iter()
                    .map(|i| i.name.as_str())
                    .collect::<Vec<_>>()
                    .join(".");
                self.token(e.span.start, &text);
            }
            ExprKind::Sampled { state, event } => {
                let text = state
                    .iter()
                    .map(|i| i.name.as_str())
                    .collect::<Vec<_>>()
                    .join(".");
                self.token(e.span.start, &format!("{text}@{}", event.name));
            }
            ExprKind::Unary(op, inner) => {
                self.token(e.span.start, if *op == UnaryOp::Neg { "-" } else { "!" });
                self.expr(inner);
            }
            ExprKind::Binary(op, l, r) => {
                self.expr(l);
                let pos = self.find(l.span.end, r.span.start, op.symbol());
                if *op == BinaryOp::Pow {
                    // `^` binds tightest: written without spaces (`L0.vz^2`).
                    self.token(pos, "^");
                } else {
                    self.space();
                    self.token(pos, op.symbol());
                    self.space();
                }
                self.expr(r);
            }
            ExprKind::Call(name, args) => {
                self.ident(name);
                let first = args.first().map_or(e.span.end, |a| a.span.start);
                self.sym(name.span.end, first, "(");
                for (i, a) in args.iter().enumerate() {
                    if i > 0 {
                        self.sym(args[i - 1].span.end, a.span.start, ",");
                        self.space();
                    }
                    self.expr(a);
                }
                self.token(e.span.end.saturating_sub(1), ")");
            }
            ExprKind::Learn { init, lo, hi } => self.learn_expr(e, init, lo, hi, 0),
            ExprKind::Paren(inner) => {
                self.token(e.span.start, "(");
                self.expr(inner);
                self.token(e.span.end.saturating_sub(1), ")");
            }
        }
    }

    /// `learn INIT in [LO, HI]`, with `pad` spaces after INIT.
    fn learn_expr(&mut self, e: &Expr, init: &Expr, lo: &Expr, hi: &Expr, pad: usize) {
        self.token(e.span.start, "learn");
        self.space();
        self.expr(init);
        self.pad(pad);
        let kw_in = self.find(init.span.end, lo.span.start, "in");
        self.token(kw_in, "in");
        self.space();
        self.sym(kw_in + 2, lo.span.start, "[");
        self.expr(lo);
        self.sym(lo.span.end, hi.span.start, ",");
        self.space();
        self.expr(hi);
        self.token(e.span.end.saturating_sub(1), "]");
    }
}
