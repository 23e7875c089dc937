//! A hand-written reader for well-formed statements: the fast path in front of the
//! pest grammar.
//!
//! pest pays per rule attempt (stack probe, call counting, error tracking and
//! backtracking), which made parsing a large generated file take half a second. This
//! reader walks the bytes of one statement once, with the grammar's own rules
//! (`grammar/eventgraph.pest`), and builds the AST pest's builder would build, spans
//! included. It gives up (`None`) at the first thing it does not expect, and the
//! caller then parses the statement with pest, so every error message, and every
//! construct rare enough not to be read here, still comes from the grammar. The rule
//! it keeps: if it returns an item, pest would have returned the same item.

use super::ast::{
    Arg, BinaryOp, ControlDecl, EdgeDecl, EventDecl, Expr, ExprKind, Ident, Item, MaximizeDecl,
    PointRef, PortDecl, Span, StartDecl, StrLit, UnaryOp,
};
use super::keywords::is_keyword;
use super::parser::unescape;

/// Binding powers of the Pratt parser in `parser.rs` (pest gives each `.op(..)` level
/// 10 more than the one before): `||` < `&&` < comparisons < `+ -` < `* /` < unary
/// `- !` < `^`.
const PREFIX_PREC: u32 = 60;

fn infix_prec(op: BinaryOp) -> u32 {
    match op {
        BinaryOp::Or => 10,
        BinaryOp::And => 20,
        BinaryOp::Eq | BinaryOp::Ne | BinaryOp::Lt | BinaryOp::Le | BinaryOp::Gt | BinaryOp::Ge => {
            30
        }
        BinaryOp::Add | BinaryOp::Sub => 40,
        BinaryOp::Mul | BinaryOp::Div => 50,
        BinaryOp::Pow => 70,
    }
}

fn is_ident_start(b: u8) -> bool {
    b.is_ascii_alphabetic() || b == b'_'
}

fn is_ident_char(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// The statement at the start of `text` (which begins at byte `base` of the file):
/// the item and the file position just after it, or `None` to leave it to pest.
pub(crate) fn statement(text: &str, base: usize) -> Option<(Item, usize)> {
    let mut r = Reader {
        text,
        bytes: text.as_bytes(),
        pos: 0,
        base,
    };
    r.skip()?;
    let item = r.item()?;
    Some((item, base + r.pos))
}

/// A position in one statement's text; every method leaves `pos` just after what it
/// read (trivia after it not skipped), or returns `None`.
struct Reader<'s> {
    text: &'s str,
    bytes: &'s [u8],
    pos: usize,
    /// Where `text` starts in the file: spans are file positions.
    base: usize,
}

impl<'s> Reader<'s> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn at(&self, lit: &[u8]) -> bool {
        self.bytes[self.pos..].starts_with(lit)
    }

    fn span(&self, start: usize, end: usize) -> Span {
        Span::new(self.base + start, self.base + end)
    }

    /// The grammar's implicit `WHITESPACE` and `COMMENT` between tokens. An unclosed
    /// `/*` is left to pest.
    fn skip(&mut self) -> Option<()> {
        loop {
            match self.peek() {
                Some(b' ' | b'\t' | b'\r' | b'\n') => self.pos += 1,
                Some(b'/') if self.at(b"//") => {
                    self.pos = self.bytes[self.pos..]
                        .iter()
                        .position(|&b| b == b'\n')
                        .map_or(self.bytes.len(), |n| self.pos + n);
                }
                Some(b'/') if self.at(b"/*") => {
                    let body = self.pos + 2;
                    let n = self.bytes[body..].windows(2).position(|w| w == b"*/")?;
                    self.pos = body + n + 2;
                }
                _ => return Some(()),
            }
        }
    }

    /// Skip trivia, then expect the punctuation `lit`.
    fn punct(&mut self, lit: &[u8]) -> Option<()> {
        self.skip()?;
        if self.at(lit) {
            self.pos += lit.len();
            Some(())
        } else {
            None
        }
    }

    /// The identifier at `pos` (`ident` in the grammar), keyword or not.
    fn word(&mut self) -> Option<(usize, &'s str)> {
        let start = self.pos;
        if !self.peek().is_some_and(is_ident_start) {
            return None;
        }
        let len = self.bytes[start..]
            .iter()
            .position(|&b| !is_ident_char(b))
            .unwrap_or(self.bytes.len() - start);
        self.pos = start + len;
        Some((start, &self.text[start..self.pos]))
    }

    fn ident(&self, start: usize, name: &str) -> Ident {
        Ident {
            name: name.to_string(),
            span: self.span(start, start + name.len()),
        }
    }

    /// `name` (also `node_name`, `arg_name`): an identifier that is not a keyword.
    fn name(&mut self) -> Option<Ident> {
        let (start, word) = self.word()?;
        if is_keyword(word) {
            return None;
        }
        Some(self.ident(start, word))
    }

    /// `member`: any identifier, keywords included (`C11.start`).
    fn member(&mut self) -> Option<Ident> {
        let (start, word) = self.word()?;
        Some(self.ident(start, word))
    }

    /// Skip trivia, then expect the keyword `kw`.
    fn keyword(&mut self, kw: &str) -> Option<()> {
        self.skip()?;
        let save = self.pos;
        match self.word() {
            Some((_, w)) if w == kw => Some(()),
            _ => {
                self.pos = save;
                None
            }
        }
    }

    /// Whether the keyword `kw` comes next (after trivia); consumed if so.
    fn optional_keyword(&mut self, kw: &str) -> Option<bool> {
        let save = self.pos;
        self.skip()?;
        let found = matches!(self.word(), Some((_, w)) if w == kw);
        if !found {
            self.pos = save;
        }
        Some(found)
    }

    fn item(&mut self) -> Option<Item> {
        let start = self.pos;
        let (_, first) = self.word()?;
        // The first word decides the statement: every alternative but `edge_decl`
        // starts with its keyword, and an edge cannot start with a keyword.
        let item = match first {
            "port" => {
                self.skip()?;
                let name = self.name()?;
                self.punct(b"->")?;
                self.skip()?;
                let joint = self.name()?;
                self.punct(b";")?;
                let span = self.span(start, self.pos);
                Item::Port(PortDecl { name, joint, span })
            }
            "start" => {
                self.skip()?;
                let name = self.name()?;
                self.punct(b";")?;
                let span = self.span(start, self.pos);
                Item::Start(StartDecl { name, span })
            }
            "event" | "end" => {
                self.skip()?;
                let name = self.name()?;
                let label = self.optional_label()?;
                self.keyword("when")?;
                self.skip()?;
                let (condition, _) = self.expr()?;
                self.punct(b";")?;
                let decl = EventDecl {
                    name,
                    label,
                    condition,
                    span: self.span(start, self.pos),
                };
                if first == "event" {
                    Item::Event(decl)
                } else {
                    Item::End(decl)
                }
            }
            "control" => self.control(start)?,
            "maximize" => {
                let at = if self.optional_keyword("at")? {
                    self.skip()?;
                    Some(self.name()?)
                } else {
                    None
                };
                self.punct(b":")?;
                self.skip()?;
                let (expr, _) = self.expr()?;
                self.punct(b";")?;
                Item::Maximize(MaximizeDecl {
                    at,
                    expr,
                    span: self.span(start, self.pos),
                })
            }
            w if is_keyword(w) => return None,
            _ => {
                self.pos = start;
                let from = self.point()?;
                self.punct(b"->")?;
                self.skip()?;
                let to = self.point()?;
                let by = if self.optional_keyword("by")? {
                    self.skip()?;
                    Some(self.expr()?.0)
                } else {
                    None
                };
                let predict = if self.optional_keyword("predict")? {
                    self.skip()?;
                    Some(self.expr()?.0)
                } else {
                    None
                };
                self.punct(b";")?;
                Item::Edge(EdgeDecl {
                    from,
                    to,
                    by,
                    predict,
                    span: self.span(start, self.pos),
                })
            }
        };
        Some(item)
    }

    /// `control NAME LABEL? on PORT = PRIMITIVE(ARG, ...);`, after `control`.
    fn control(&mut self, start: usize) -> Option<Item> {
        self.skip()?;
        let name = self.name()?;
        let label = self.optional_label()?;
        self.keyword("on")?;
        self.skip()?;
        let port = self.name()?;
        self.assign()?;
        self.skip()?;
        let primitive = self.name()?;
        self.punct(b"(")?;
        self.skip()?;
        let mut args = Vec::new();
        // `(arg ~ (comma ~ arg)* ~ comma?)?`
        if self.peek() != Some(b')') {
            loop {
                args.push(self.arg()?);
                self.skip()?;
                if self.peek() != Some(b',') {
                    break;
                }
                self.pos += 1;
                self.skip()?;
                if self.peek() == Some(b')') {
                    break;
                }
            }
        }
        self.punct(b")")?;
        self.punct(b";")?;
        Some(Item::Control(ControlDecl {
            name,
            label,
            port,
            primitive,
            args,
            span: self.span(start, self.pos),
        }))
    }

    /// `assign = { "=" ~ !"=" }` (trivia allowed between the two).
    fn assign(&mut self) -> Option<()> {
        self.punct(b"=")?;
        let save = self.pos;
        self.skip()?;
        let ok = self.peek() != Some(b'=');
        self.pos = save;
        ok.then_some(())
    }

    /// `arg = { arg_name ~ colon ~ expr }`, at the argument's name. Its span ends
    /// where pest's `expr` pair does.
    fn arg(&mut self) -> Option<Arg> {
        let name = self.name()?;
        self.punct(b":")?;
        self.skip()?;
        let (value, end) = self.expr()?;
        let span = Span::new(name.span.start, end);
        Some(Arg { name, value, span })
    }

    /// `label?` after a declaration's name (trivia before it skipped only if present,
    /// which changes no position the caller keeps).
    fn optional_label(&mut self) -> Option<Option<StrLit>> {
        self.skip()?;
        if self.peek() != Some(b'"') {
            return Some(None);
        }
        let open = self.pos;
        let mut i = open + 1;
        // `string_inner`: no line breaks; escapes `\"`, `\\`, `\n`, `\t`.
        loop {
            match self.bytes.get(i)? {
                b'"' => break,
                b'\n' => return None,
                b'\\' => match self.bytes.get(i + 1)? {
                    b'"' | b'\\' | b'n' | b't' => i += 2,
                    _ => return None,
                },
                _ => i += 1,
            }
        }
        self.pos = i + 1;
        Some(Some(StrLit {
            value: unescape(&self.text[open + 1..i]),
            span: self.span(open, self.pos),
        }))
    }

    /// `point = ${ node_name ~ ("." ~ member)? }`.
    fn point(&mut self) -> Option<PointRef> {
        let start = self.pos;
        let node = self.name()?;
        let point = if self.peek() == Some(b'.')
            && self
                .bytes
                .get(self.pos + 1)
                .is_some_and(|&b| is_ident_start(b))
        {
            self.pos += 1;
            Some(self.member()?)
        } else {
            None
        };
        Some(PointRef {
            node,
            point,
            span: self.span(start, self.pos),
        })
    }

    // ---- expressions ----------------------------------------------------------------

    /// `expr`, at its first token: the expression, and the file position where pest's
    /// `expr` pair ends. That pair takes in the trivia after its first operand when no
    /// operator follows (the grammar skips trivia before looking for one), which an
    /// argument's span inherits.
    fn expr(&mut self) -> Option<(Expr, usize)> {
        let mut infixes = 0;
        let e = self.pratt(0, &mut infixes)?;
        let end = if infixes == 0 {
            let save = self.pos;
            self.skip()?;
            let end = self.pos;
            self.pos = save;
            end
        } else {
            self.pos
        };
        Some((e, self.base + end))
    }

    /// The Pratt loop of pest's `PrattParserMap::expr`, over tokens read as it goes.
    fn pratt(&mut self, rbp: u32, infixes: &mut usize) -> Option<Expr> {
        let mut lhs = self.nud(infixes)?;
        loop {
            let save = self.pos;
            self.skip()?;
            let Some((op, len)) = self.infix() else {
                self.pos = save;
                return Some(lhs);
            };
            let prec = infix_prec(op);
            if prec <= rbp {
                self.pos = save;
                return Some(lhs);
            }
            self.pos += len;
            *infixes += 1;
            self.skip()?;
            // `^` is right-associative.
            let next = if op == BinaryOp::Pow { prec - 1 } else { prec };
            let rhs = self.pratt(next, infixes)?;
            lhs = Expr {
                span: lhs.span.to(rhs.span),
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
            };
        }
    }

    /// A prefix operator and its operand, or a primary.
    fn nud(&mut self, infixes: &mut usize) -> Option<Expr> {
        let op = match self.peek()? {
            b'-' => Some(UnaryOp::Neg),
            b'!' if !self.at(b"!=") => Some(UnaryOp::Not),
            _ => None,
        };
        let Some(op) = op else {
            return self.primary();
        };
        let op_span = self.span(self.pos, self.pos + 1);
        self.pos += 1;
        self.skip()?;
        let rhs = self.pratt(PREFIX_PREC - 1, infixes)?;
        Some(Expr {
            span: op_span.to(rhs.span),
            kind: ExprKind::Unary(op, Box::new(rhs)),
        })
    }

    /// The infix operator at `pos` and its length, in the grammar's order of trial.
    fn infix(&self) -> Option<(BinaryOp, usize)> {
        let two = |a: &[u8]| self.at(a);
        Some(match self.peek()? {
            b'|' if two(b"||") => (BinaryOp::Or, 2),
            b'&' if two(b"&&") => (BinaryOp::And, 2),
            b'=' if two(b"==") => (BinaryOp::Eq, 2),
            b'!' if two(b"!=") => (BinaryOp::Ne, 2),
            b'<' if two(b"<=") => (BinaryOp::Le, 2),
            b'>' if two(b">=") => (BinaryOp::Ge, 2),
            b'<' => (BinaryOp::Lt, 1),
            b'>' => (BinaryOp::Gt, 1),
            b'+' => (BinaryOp::Add, 1),
            b'-' if !two(b"->") => (BinaryOp::Sub, 1),
            b'*' => (BinaryOp::Mul, 1),
            b'/' => (BinaryOp::Div, 1),
            b'^' => (BinaryOp::Pow, 1),
            _ => return None,
        })
    }

    /// `primary = _{ number | boolean | learn_expr | call | dotted | paren }`.
    fn primary(&mut self) -> Option<Expr> {
        let start = self.pos;
        let b = self.peek()?;
        if b.is_ascii_digit()
            || (b == b'.' && self.bytes.get(start + 1).is_some_and(u8::is_ascii_digit))
        {
            return self.number();
        }
        if b == b'(' {
            self.pos += 1;
            self.skip()?;
            let (inner, _) = self.expr()?;
            self.punct(b")")?;
            return Some(Expr {
                kind: ExprKind::Paren(Box::new(inner)),
                span: self.span(start, self.pos),
            });
        }
        let (_, word) = self.word()?;
        let kind = match word {
            "true" => ExprKind::Bool(true),
            "false" => ExprKind::Bool(false),
            "learn" => {
                self.skip()?;
                let (init, _) = self.expr()?;
                self.keyword("in")?;
                self.punct(b"[")?;
                self.skip()?;
                let (lo, _) = self.expr()?;
                self.punct(b",")?;
                self.skip()?;
                let (hi, _) = self.expr()?;
                self.punct(b"]")?;
                ExprKind::Learn {
                    init: Box::new(init),
                    lo: Box::new(lo),
                    hi: Box::new(hi),
                }
            }
            w if is_keyword(w) => return None,
            w => {
                let name = self.ident(start, w);
                let after_name = self.pos;
                self.skip()?;
                if self.peek() == Some(b'(') {
                    // `call`: `name ~ lparen ~ (expr ~ (comma ~ expr)*)? ~ rparen`.
                    self.pos += 1;
                    self.skip()?;
                    let mut args = Vec::new();
                    if self.peek() != Some(b')') {
                        loop {
                            args.push(self.expr()?.0);
                            self.skip()?;
                            if self.peek() != Some(b',') {
                                break;
                            }
                            self.pos += 1;
                            self.skip()?;
                        }
                    }
                    self.punct(b")")?;
                    ExprKind::Call(name, args)
                } else {
                    // `dotted = ${ name ~ ("." ~ member)* }`: no trivia inside.
                    self.pos = after_name;
                    let mut parts = vec![name];
                    while self.peek() == Some(b'.')
                        && self
                            .bytes
                            .get(self.pos + 1)
                            .is_some_and(|&b| is_ident_start(b))
                    {
                        self.pos += 1;
                        parts.push(self.member()?);
                    }
                    ExprKind::Name(parts)
                }
            }
        };
        Some(Expr {
            kind,
            span: self.span(start, self.pos),
        })
    }

    /// `number = @{ (DIGIT+ ("." DIGIT+)? | "." DIGIT+) (("e" | "E") ("+" | "-")? DIGIT+)? }`;
    /// one too large for an `f64` is left to pest's builder, which reports it.
    fn number(&mut self) -> Option<Expr> {
        let start = self.pos;
        let digits = |bytes: &[u8], i: usize| {
            bytes[i.min(bytes.len())..]
                .iter()
                .take_while(|b| b.is_ascii_digit())
                .count()
        };
        let mut i = start + digits(self.bytes, start);
        if self.bytes.get(i) == Some(&b'.') {
            let frac = digits(self.bytes, i + 1);
            if frac > 0 {
                i += 1 + frac;
            }
        }
        if matches!(self.bytes.get(i), Some(b'e' | b'E')) {
            let mut j = i + 1;
            if matches!(self.bytes.get(j), Some(b'+' | b'-')) {
                j += 1;
            }
            let exp = digits(self.bytes, j);
            if exp > 0 {
                i = j + exp;
            }
        }
        self.pos = i;
        let value = self.text[start..i].parse::<f64>().ok()?;
        value.is_finite().then(|| Expr {
            kind: ExprKind::Number(value),
            span: self.span(start, i),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::syntax::ast::File;
    use crate::syntax::parser::parse_with;
    use proptest::prelude::*;

    /// The whole file read with the fast path and by pest alone.
    fn both(source: &str) -> (File, File) {
        (parse_with(source, true), parse_with(source, false))
    }

    const EXAMPLES: [&str; 3] = [
        include_str!("../../examples/thesis/hop.egraph"),
        include_str!("../../examples/thesis/hop_loose_hip.egraph"),
        include_str!("../../examples/thesis/hop_loose_hip_balance.egraph"),
    ];

    /// Statements where pest's rules are easy to get subtly wrong: trivia inside and
    /// after expressions (an argument's span takes in trivia after a lone operand),
    /// trailing commas, prefix chains, `^` associativity, keywords as members, labels
    /// with escapes, and near-misses the fast path must leave to pest.
    const TRICKY: [&str; 30] = [
        "control C on u = bell(a: 1 , b: 2 /*x*/ );",
        "control C \"a \\\"b\\\" \\n\" on u = bell(a: 1 + 2 , b: -x ^ 2 ^ -3, );",
        "control C on u = bell ( ) ;",
        "control C on u = bell(a: f (1, g()) // c\n);",
        "E1 -> C1.peak by learn -0.05 in [-0.1, -0.01] predict 1 - - 2;",
        "C1.end -> C2.start by (1 + 2) * 3 / 4 - 5 ^ 2;",
        "event E1 \"landing\" when !contact() && L0.vz <= 0 || x != 1;",
        "end Ee when a == b >= c < d > e;",
        "maximize at Ee: 2.5 * height + 2 * (1 + L0.R33)^2;",
        "maximize: .5e-3 + 1.e2 + 1E+4;",
        "port u1 -> J1; start Es;",
        "E1->E2;",
        "E1 -> E2 by 1e400;",
        "E1 -> E2 by 1 = 2;",
        "control C on u == bell();",
        "control C on u = = bell();",
        "event E when x /* open",
        "event E \"bad \\q\" when x;",
        "E1 -> E2 by a.;",
        "E1 -> on;",
        "E1 -> E2 by f(1,);",
        "event E when -!-!x^y^z;",
        "control C on u = bell(a: x\n,\n);",
        "end.x -> E2;",
        "event E \"é ü\" when x.y.z > f (x) ;",
        "E1 -> E2 by learn 1 in [0,2] predict x;\r\nport u -> J1;\r\n",
        "maximize: 1. + 2;",
        "maximize\t:\u{c}1;",
        "event E when (((1)));",
        "control C on u = bell(a: learn 0 in [-60, 60]);",
    ];

    #[test]
    fn fast_path_agrees_with_pest_on_known_files() {
        let mut sources: Vec<String> = EXAMPLES.iter().map(|s| s.to_string()).collect();
        sources.extend(TRICKY.iter().map(|s| s.to_string()));
        sources.extend([0, 1, 57].map(crate::check::testgen::graph));
        for source in &sources {
            let (fast, slow) = both(source);
            assert_eq!(fast, slow, "{source}");
        }
    }

    /// The fast path must really read the statements of a well-formed file, or the
    /// speed comes from nowhere: every statement of the examples and of a generated
    /// graph but the blocks, read alone, gives pest's item.
    #[test]
    fn fast_path_reads_every_plain_statement() {
        let graph = crate::check::testgen::graph(57);
        for source in EXAMPLES.iter().copied().chain([graph.as_str()]) {
            let slow = parse_with(source, false);
            assert!(slow.errors.is_empty());
            for item in &slow.items {
                if matches!(item, Item::World(_) | Item::Learn(_)) {
                    continue;
                }
                let start = item.span().start;
                let read = statement(&source[start..], start);
                assert_eq!(read, Some((item.clone(), item.span().end)));
            }
        }
    }

    /// Pieces of the language, for random text that often gets deep into statements.
    fn fragment() -> impl Strategy<Value = String> {
        prop_oneof![
            Just(";".to_string()),
            Just("(".to_string()),
            Just(")".to_string()),
            Just("[".to_string()),
            Just("]".to_string()),
            Just(",".to_string()),
            Just("->".to_string()),
            Just("\"".to_string()),
            Just("/*".to_string()),
            Just("*/".to_string()),
            Just("//".to_string()),
            Just("\n".to_string()),
            Just(" ".to_string()),
            Just("learn 1 in [0, 2]".to_string()),
            Just("event E when".to_string()),
            Just("end Ee \"apex\" when".to_string()),
            Just("control C on u = bell(".to_string()),
            Just("a: ".to_string()),
            Just("E1 -> C1.peak by".to_string()),
            Just("predict".to_string()),
            Just("maximize at E:".to_string()),
            Just("port u -> J1;".to_string()),
            Just("f(".to_string()),
            Just("é".to_string()),
            "[a-z0-9 .,:=+*^!<>&|-]{0,8}",
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn fast_path_agrees_with_pest_on_random_text(
            parts in prop::collection::vec(fragment(), 0..30)
        ) {
            let source = parts.concat();
            let (fast, slow) = both(&source);
            prop_assert_eq!(fast, slow);
        }

        /// One byte-level edit of an example: mostly still well-formed statements,
        /// some a near-miss.
        #[test]
        fn fast_path_agrees_with_pest_on_edited_examples(
            which in 0..EXAMPLES.len(),
            at in any::<prop::sample::Index>(),
            edit in prop_oneof![
                Just(String::new()),
                "[ ;,()\\[\\]\n.:=+*^!<>&|\"/-]",
                "[a-z0-9_]{1,3}",
            ],
            cut in 0usize..3,
        ) {
            let src = EXAMPLES[which];
            let mut i = at.index(src.len());
            while !src.is_char_boundary(i) {
                i -= 1;
            }
            let mut j = (i + cut).min(src.len());
            while !src.is_char_boundary(j) {
                j -= 1;
            }
            let source = format!("{}{edit}{}", &src[..i], &src[j..]);
            let (fast, slow) = both(&source);
            prop_assert_eq!(fast, slow);
        }
    }
}
