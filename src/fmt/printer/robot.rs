//! The layout of robot statements: `robot NAME from "PATH";`, and the robot block with
//! one entry per line. A link's or joint's properties stay on the entry's line while it
//! fits in [`MAX_WIDTH`]; otherwise each property gets a line of its own, aligned after
//! the `(`.

use crate::fmt::{INDENT, MAX_WIDTH};
use crate::syntax::ast::{Property, PropertyValue, RobotBody, RobotDecl, RobotEntry, Vector};

use super::Printer;

impl Printer<'_> {
    pub(super) fn robot(&mut self, r: &RobotDecl) {
        self.token(r.span.start, "robot");
        self.space();
        self.ident(&r.name);
        match &r.body {
            RobotBody::Import(path) => {
                self.space();
                self.sym(r.name.span.end, path.span.start, "from");
                self.label(path);
                self.semi();
            }
            RobotBody::Block(entries) => self.block(
                r.span,
                r.name.span.end,
                entries,
                RobotEntry::span,
                Self::robot_entry,
            ),
        }
    }

    fn robot_entry(&mut self, e: &RobotEntry) {
        let (keyword, name, label, properties, span) = match e {
            RobotEntry::Setting(s) => return self.world_entry(s),
            RobotEntry::Link(l) => ("link", &l.name, &l.label, &l.properties, l.span),
            RobotEntry::Joint(j) => ("joint", &j.name, &j.label, &j.properties, j.span),
        };
        self.token(span.start, keyword);
        self.space();
        self.ident(name);
        let mut after = name.span.end;
        if let Some(l) = label {
            self.label(l);
            after = l.span.end;
        }
        if let RobotEntry::Joint(j) = e {
            self.sym(after, j.parent.span.start, ":");
            self.space();
            self.ident(&j.parent);
            self.space();
            self.sym(j.parent.span.end, j.child.span.start, "->");
            self.space();
            self.ident(&j.child);
            after = j.child.span.end;
        }
        self.space();
        let first = properties.first().map_or(span.end, |p| p.span.start);
        self.sym(after, first, "(");
        let last = properties.last().map_or(after, |p| p.span.end);
        let rparen = self.find(last, span.end, ")");
        let broken = !self.flat
            && properties.len() > 1
            && (self.measure_entry(e) > MAX_WIDTH || self.has_line_comment_in(after, rparen));
        let open = self.col();
        let col = if broken && open + 30 > MAX_WIDTH {
            2 * INDENT
        } else {
            open
        };
        self.cont = col;
        for (i, p) in properties.iter().enumerate() {
            if i > 0 {
                let comma = self.find(properties[i - 1].span.end, p.span.start, ",");
                self.token(comma, ",");
                if broken {
                    self.flush_same_line(comma + 1, p.span.start);
                    self.newline_to(col);
                } else {
                    self.space();
                }
            } else if broken && col != open {
                self.newline_to(col);
            }
            self.property(p);
        }
        self.token(rparen, ")");
        self.cont = INDENT;
        self.semi();
    }

    fn property(&mut self, p: &Property) {
        self.ident(&p.name);
        self.sym(p.name.span.end, p.value.span().start, ":");
        self.space();
        match &p.value {
            PropertyValue::Expr(e) => self.expr(e),
            PropertyValue::Vector(v) => self.vector(v),
        }
        if let Some(at) = &p.at {
            self.space();
            self.sym(p.value.span().end, at.span.start, "at");
            self.space();
            self.vector(at);
        }
    }

    fn vector(&mut self, v: &Vector) {
        self.token(v.span.start, "[");
        for (i, x) in v.items.iter().enumerate() {
            if i > 0 {
                self.sym(v.items[i - 1].span.end, x.span.start, ",");
                self.space();
            }
            self.expr(x);
        }
        self.token(v.span.end.saturating_sub(1), "]");
    }

    /// Width of an entry printed on one line without comments (from its indentation).
    fn measure_entry(&self, e: &RobotEntry) -> usize {
        let mut m = Printer::measuring(self.src, self.all);
        m.robot_entry(e);
        INDENT + m.col()
    }
}
