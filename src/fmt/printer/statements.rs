//! The layout of the statements that are one line or a block: `world`, `port`,
//! `start`, `event`, `end`, edges, `learn { ... }` and `stop`, and the block (`{`, one
//! entry per line, `}`) that world, robot and learn blocks share.

use crate::fmt::INDENT;
use crate::syntax::ast::{
    self, EdgeDecl, EventDecl, Item, LearnBlock, PointRef, Span, WorldBlock, WorldEntry, WorldValue,
};

use super::Printer;

impl Printer<'_> {
    pub(super) fn item(&mut self, item: &Item) {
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

    pub(super) fn ident(&mut self, i: &ast::Ident) {
        self.token(i.span.start, &i.name);
    }

    /// The `;` that ends the statement `span`. Comments between the last token and the
    /// `;` are left for [`Printer::trailing`] and [`Printer::own_line_comments`]: they
    /// end up after the `;`, where a reader looks for them.
    pub(super) fn semi(&mut self) {
        self.text(";");
    }

    /// Whether only blanks precede `pos` on its source line.
    pub(super) fn starts_line(&self, pos: usize) -> bool {
        self.src
            .get(..pos)
            .and_then(|before| before.rsplit('\n').next())
            .is_some_and(|line| line.trim().is_empty())
    }

    pub(super) fn label(&mut self, l: &ast::StrLit) {
        let text = self.src.get(l.span.start..l.span.end).unwrap_or_default();
        self.space();
        self.token(l.span.start, text);
    }

    pub(super) fn event(&mut self, kw: &str, e: &EventDecl) {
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

    pub(super) fn point(&mut self, p: &PointRef) {
        let text = match &p.point {
            Some(member) => format!("{}.{}", p.node.name, member.name),
            None => p.node.name.clone(),
        };
        self.token(p.span.start, &text);
    }

    pub(super) fn edge(&mut self, e: &EdgeDecl) {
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
    pub(super) fn block<T>(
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

    pub(super) fn world(&mut self, w: &WorldBlock) {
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

    pub(super) fn world_entry(&mut self, e: &WorldEntry) {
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

    pub(super) fn learn(&mut self, l: &LearnBlock) {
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
}
