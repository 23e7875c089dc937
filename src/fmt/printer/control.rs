//! The layout of the statements with arguments: a `control` node's primitive and the
//! `maximize` objective, on one line when they fit, else one argument or term per line.

use crate::fmt::{INDENT, MAX_WIDTH};
use crate::syntax::ast::{self, BinaryOp, ControlDecl, Expr, ExprKind, Item, MaximizeDecl};

use super::{Printer, is_line_comment, width};

impl Printer<'_> {
    pub(super) fn has_line_comment_in(&self, from: usize, to: usize) -> bool {
        self.pending
            .iter()
            .any(|c| from <= c.span.start && c.span.start < to && is_line_comment(c))
    }

    /// `control NAME ["label"] on PORT = PRIM(ARG: EXPR, ...);`: on one line when it
    /// fits, else one argument per line aligned after the `(` (names padded to one
    /// width, and the INITs of `learn` values too, so that `in` lines up); when even
    /// that is too wide, one argument per line at one indentation level.
    pub(super) fn control(&mut self, c: &ControlDecl, item: &Item) {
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

    pub(super) fn measure_arg_value(&self, a: &ast::Arg, init_w: Option<usize>) -> usize {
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
    pub(super) fn arg(&mut self, a: &ast::Arg, name_w: usize, init_w: Option<usize>) {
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
    pub(super) fn maximize(&mut self, m: &MaximizeDecl, item: &Item) {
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
