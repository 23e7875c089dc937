//! The layout of expressions: operators spaced, parentheses kept where written, and
//! `learn INIT in [LO, HI]`.

use crate::syntax::ast::{BinaryOp, Expr, ExprKind, UnaryOp};

use super::Printer;

impl Printer<'_> {
    pub(super) fn expr(&mut self, e: &Expr) {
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
    pub(super) fn learn_expr(&mut self, e: &Expr, init: &Expr, lo: &Expr, hi: &Expr, pad: usize) {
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
