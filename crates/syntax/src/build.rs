//! The AST builder: pest's pairs for one statement -> AST nodes with byte spans, the
//! operators by precedence (Pratt).

use std::sync::LazyLock;

use pest::iterators::Pair;
use pest::pratt_parser::{Assoc, Op, PrattParser};

use super::ast::{
    Arg, BinaryOp, ControlDecl, EdgeDecl, EventDecl, Expr, ExprKind, Ident, Item, JointEntry,
    LearnBlock, LearnEntry, LinkEntry, LoopExit, MaximizeDecl, PointRef, PortDecl, Property,
    PropertyValue, Repeat, RobotBody, RobotDecl, RobotEntry, Span, Spread, StartDecl, StopDecl,
    StrLit, SyntaxError, SyntaxErrorKind, UnaryOp, Until, Vector, WorldBlock, WorldEntry,
    WorldValue,
};
use super::parser::{Rule, internal};

/// The precedence table of language.md: `||` < `&&` < comparisons < `+ -` < `* /` <
/// unary `- !` < `^` (right-associative), so `-x^2` is `-(x^2)`.
static PRATT: LazyLock<PrattParser<Rule>> = LazyLock::new(|| {
    PrattParser::new()
        .op(Op::infix(Rule::or, Assoc::Left))
        .op(Op::infix(Rule::and, Assoc::Left))
        .op(Op::infix(Rule::eq, Assoc::Left)
            | Op::infix(Rule::ne, Assoc::Left)
            | Op::infix(Rule::lt, Assoc::Left)
            | Op::infix(Rule::le, Assoc::Left)
            | Op::infix(Rule::gt, Assoc::Left)
            | Op::infix(Rule::ge, Assoc::Left))
        .op(Op::infix(Rule::add, Assoc::Left) | Op::infix(Rule::sub, Assoc::Left))
        .op(Op::infix(Rule::mul, Assoc::Left) | Op::infix(Rule::div, Assoc::Left))
        .op(Op::prefix(Rule::neg) | Op::prefix(Rule::not))
        .op(Op::infix(Rule::pow, Assoc::Right))
});

type Built<T> = Result<T, SyntaxError>;

pub(super) fn span_of(pair: &Pair<'_, Rule>, base: usize) -> Span {
    let s = pair.as_span();
    Span::new(base + s.start(), base + s.end())
}

pub(super) fn ident(pair: &Pair<'_, Rule>, base: usize) -> Ident {
    Ident {
        name: pair.as_str().to_string(),
        span: span_of(pair, base),
    }
}

/// The children that carry meaning (punctuation and keyword tokens dropped).
fn parts<'i>(pair: Pair<'i, Rule>) -> impl Iterator<Item = Pair<'i, Rule>> {
    pair.into_inner().filter(|p| {
        !matches!(
            p.as_rule(),
            Rule::semi
                | Rule::comma
                | Rule::colon
                | Rule::assign
                | Rule::arrow
                | Rule::lparen
                | Rule::rparen
                | Rule::lbrack
                | Rule::rbrack
                | Rule::lbrace
                | Rule::rbrace
                | Rule::kw_world
                | Rule::kw_robot
                | Rule::kw_from
                | Rule::ctx_link
                | Rule::ctx_joint
                | Rule::ctx_until
                | Rule::ctx_stop
                | Rule::ctx_or
                | Rule::ctx_laps
                | Rule::ctx_after
                | Rule::plus_minus
                | Rule::kw_port
                | Rule::kw_start
                | Rule::kw_event
                | Rule::kw_end
                | Rule::kw_control
                | Rule::kw_on
                | Rule::kw_maximize
                | Rule::kw_at
                | Rule::kw_learn
                | Rule::kw_in
                | Rule::kw_by
                | Rule::kw_predict
                | Rule::kw_when
        )
    })
}

/// The next meaningful child, or an internal error if the grammar and this builder
/// disagree (never expected, but never a panic).
fn next<'i>(it: &mut impl Iterator<Item = Pair<'i, Rule>>, span: Span) -> Built<Pair<'i, Rule>> {
    it.next().ok_or_else(|| internal(span))
}

pub(super) fn build_item(pair: Pair<'_, Rule>, base: usize) -> Built<Item> {
    let span = span_of(&pair, base);
    let rule = pair.as_rule();
    let mut it = parts(pair).peekable();
    Ok(match rule {
        Rule::world_block | Rule::world_import => {
            let name = ident(&next(&mut it, span)?, base);
            let model = it
                .next_if(|p| p.as_rule() == Rule::world_model)
                .map(|p| world_model(p, base))
                .transpose()?;
            let entries = it
                .map(|e| build_world_entry(e, base))
                .collect::<Built<Vec<_>>>()?;
            Item::World(WorldBlock {
                name,
                model,
                entries,
                span,
            })
        }
        Rule::robot_import => {
            let name = ident(&next(&mut it, span)?, base);
            let path = build_label(next(&mut it, span)?, base);
            Item::Robot(RobotDecl {
                name,
                body: RobotBody::Import(path),
                span,
            })
        }
        Rule::robot_block => {
            let name = ident(&next(&mut it, span)?, base);
            let entries = it
                .map(|e| build_robot_entry(e, base))
                .collect::<Built<Vec<_>>>()?;
            Item::Robot(RobotDecl {
                name,
                body: RobotBody::Block(entries),
                span,
            })
        }
        Rule::port_decl => {
            let name = ident(&next(&mut it, span)?, base);
            let joint = ident(&next(&mut it, span)?, base);
            Item::Port(PortDecl { name, joint, span })
        }
        Rule::start_decl => {
            let name = ident(&next(&mut it, span)?, base);
            Item::Start(StartDecl { name, span })
        }
        Rule::event_decl | Rule::end_decl => {
            let name = ident(&next(&mut it, span)?, base);
            let label = match it.peek() {
                Some(p) if p.as_rule() == Rule::label => {
                    Some(build_label(next(&mut it, span)?, base))
                }
                _ => None,
            };
            let condition = build_expr(next(&mut it, span)?, base)?;
            let decl = EventDecl {
                name,
                label,
                condition,
                span,
            };
            if rule == Rule::event_decl {
                Item::Event(decl)
            } else {
                Item::End(decl)
            }
        }
        Rule::control_decl => {
            let name = ident(&next(&mut it, span)?, base);
            let label = match it.peek() {
                Some(p) if p.as_rule() == Rule::label => {
                    Some(build_label(next(&mut it, span)?, base))
                }
                _ => None,
            };
            let port = ident(&next(&mut it, span)?, base);
            let primitive = ident(&next(&mut it, span)?, base);
            let args = it
                .map(|a| {
                    let aspan = span_of(&a, base);
                    let mut ai = parts(a);
                    let name = ident(&next(&mut ai, aspan)?, base);
                    let value = build_expr(next(&mut ai, aspan)?, base)?;
                    Ok(Arg {
                        name,
                        value,
                        span: aspan,
                    })
                })
                .collect::<Built<Vec<_>>>()?;
            Item::Control(ControlDecl {
                name,
                label,
                port,
                primitive,
                args,
                span,
            })
        }
        Rule::edge_decl => {
            let mut first = next(&mut it, span)?;
            let mut repeat = None;
            if first.as_rule() == Rule::ctx_repeat {
                repeat = Some(Box::new(Repeat {
                    span: span_of(&first, base),
                    until: None,
                }));
                first = next(&mut it, span)?;
            }
            let from = build_point(first, base);
            let to = build_point(next(&mut it, span)?, base);
            let (mut by, mut predict, mut after) = (None, None, None);
            for clause in it {
                let cspan = span_of(&clause, base);
                let crule = clause.as_rule();
                if crule == Rule::until_clause {
                    let until = build_until(clause, base)?;
                    if let Some(r) = repeat.as_mut() {
                        r.until = Some(until);
                    }
                    continue;
                }
                let e = build_expr(next(&mut parts(clause), cspan)?, base)?;
                match crule {
                    Rule::by_clause => by = Some(e),
                    Rule::after_clause => after = Some(Box::new(e)),
                    _ => predict = Some(e),
                }
            }
            Item::Edge(EdgeDecl {
                from,
                to,
                by,
                predict,
                after,
                repeat,
                span,
            })
        }
        Rule::maximize_decl => {
            let first = next(&mut it, span)?;
            let (at, at_stop, expr) = match first.as_rule() {
                Rule::name => (Some(ident(&first, base)), None, next(&mut it, span)?),
                Rule::at_stop => (None, Some(span_of(&first, base)), next(&mut it, span)?),
                _ => (None, None, first),
            };
            Item::Maximize(MaximizeDecl {
                at,
                at_stop,
                expr: build_expr(expr, base)?,
                span,
            })
        }
        Rule::stop_decl => Item::Stop(StopDecl {
            condition: build_expr(next(&mut it, span)?, base)?,
            span,
        }),
        Rule::learn_block => {
            let entries = it
                .map(|e| build_learn_entry(e, base))
                .collect::<Built<Vec<_>>>()?;
            Item::Learn(LearnBlock { entries, span })
        }
        _ => return Err(internal(span)),
    })
}

/// An entry that gives a name a value (`NAME VALUE ...`): its span, the name, the value's
/// pair, and the parts after it.
fn named_value<'i>(
    pair: Pair<'i, Rule>,
    base: usize,
) -> Built<(
    Span,
    Ident,
    Pair<'i, Rule>,
    impl Iterator<Item = Pair<'i, Rule>>,
)> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let name = ident(&next(&mut it, span)?, base);
    let value = next(&mut it, span)?;
    Ok((span, name, value, it))
}

pub(super) fn build_learn_entry(pair: Pair<'_, Rule>, base: usize) -> Built<LearnEntry> {
    let (span, key, v, _) = named_value(pair, base)?;
    let value = if v.as_rule() == Rule::word {
        let id = ident(&v, base);
        Expr {
            span: id.span,
            kind: ExprKind::Name(vec![id]),
        }
    } else {
        build_expr(v, base)?
    };
    Ok(LearnEntry { key, value, span })
}

pub(super) fn build_world_entry(pair: Pair<'_, Rule>, base: usize) -> Built<WorldEntry> {
    let span = span_of(&pair, base);
    let mut it = parts(pair);
    let key_pair = next(&mut it, span)?;
    let key_span = span_of(&key_pair, base);
    let key: Vec<Ident> = key_pair.into_inner().map(|p| ident(&p, base)).collect();
    if key.is_empty() {
        return Err(internal(span));
    }
    let v = next(&mut it, span)?;
    let build_spread = |p: Pair<'_, Rule>| -> Built<Spread> {
        let sspan = span_of(&p, base);
        let mut si = parts(p);
        let amount = build_expr(next(&mut si, sspan)?, base)?;
        let percent = si.next().is_some_and(|p| p.as_rule() == Rule::percent);
        Ok(Spread {
            amount,
            percent,
            span: sspan,
        })
    };
    if v.as_rule() == Rule::spread {
        let spread = Some(build_spread(v)?);
        return Ok(WorldEntry {
            key,
            value: WorldValue::Unset(key_span),
            spread,
            span,
        });
    }
    let value = match v.as_rule() {
        Rule::off => WorldValue::Off(span_of(&v, base)),
        Rule::range => {
            let rspan = span_of(&v, base);
            let mut ri = parts(v);
            let lo = build_expr(next(&mut ri, rspan)?, base)?;
            let hi = build_expr(next(&mut ri, rspan)?, base)?;
            WorldValue::Range(lo, hi, rspan)
        }
        _ => WorldValue::Expr(build_expr(v, base)?),
    };
    let spread = it.next().map(build_spread).transpose()?;
    Ok(WorldEntry {
        key,
        value,
        spread,
        span,
    })
}

/// One entry of a robot block (the `robot_entry` pair).
pub(super) fn build_robot_entry(pair: Pair<'_, Rule>, base: usize) -> Built<RobotEntry> {
    let outer = span_of(&pair, base);
    let pair = next(&mut pair.into_inner(), outer)?;
    let span = span_of(&pair, base);
    let rule = pair.as_rule();
    if rule == Rule::world_entry {
        return build_world_entry(pair, base).map(RobotEntry::Setting);
    }
    let mut it = parts(pair).peekable();
    let name = ident(&next(&mut it, span)?, base);
    let label = match it.peek() {
        Some(p) if p.as_rule() == Rule::label => Some(build_label(next(&mut it, span)?, base)),
        _ => None,
    };
    let ends = if rule == Rule::joint_entry {
        let parent = ident(&next(&mut it, span)?, base);
        let child = ident(&next(&mut it, span)?, base);
        Some((parent, child))
    } else {
        None
    };
    let properties = parts(next(&mut it, span)?)
        .map(|p| build_property(p, base))
        .collect::<Built<Vec<_>>>()?;
    Ok(match ends {
        Some((parent, child)) => RobotEntry::Joint(JointEntry {
            name,
            label,
            parent,
            child,
            properties,
            span,
        }),
        None => RobotEntry::Link(LinkEntry {
            name,
            label,
            properties,
            span,
        }),
    })
}

fn build_property(pair: Pair<'_, Rule>, base: usize) -> Built<Property> {
    let (span, name, v, mut it) = named_value(pair, base)?;
    let value = if v.as_rule() == Rule::vector {
        PropertyValue::Vector(build_vector(v, base)?)
    } else {
        PropertyValue::Expr(build_expr(v, base)?)
    };
    let at = it.next().map(|v| build_vector(v, base)).transpose()?;
    Ok(Property {
        name,
        value,
        at,
        span,
    })
}

fn build_vector(pair: Pair<'_, Rule>, base: usize) -> Built<Vector> {
    let span = span_of(&pair, base);
    let items = parts(pair)
        .map(|e| build_expr(e, base))
        .collect::<Built<Vec<_>>>()?;
    Ok(Vector { items, span })
}

/// `until EXIT or EXIT ...` of a `repeat` edge.
fn build_until(pair: Pair<'_, Rule>, base: usize) -> Built<Until> {
    let span = span_of(&pair, base);
    let mut exits = Vec::new();
    for exit in parts(pair) {
        let espan = span_of(&exit, base);
        let inner = next(&mut exit.into_inner(), espan)?;
        exits.push(match inner.as_rule() {
            Rule::until_duration => LoopExit::Duration(espan),
            Rule::lap_count => {
                let number = next(&mut parts(inner), espan)?;
                LoopExit::Laps {
                    count: number.as_str().parse().unwrap_or(f64::INFINITY),
                    span: espan,
                }
            }
            _ => LoopExit::Event(ident(&inner, base)),
        });
    }
    Ok(Until { exits, span })
}

pub(super) fn build_point(pair: Pair<'_, Rule>, base: usize) -> PointRef {
    let span = span_of(&pair, base);
    let mut it = pair.into_inner();
    // INVARIANT: `point` always holds a `name` (the grammar requires it); an empty
    // identifier here would only come from a grammar change.
    let node = it.next().map_or_else(
        || Ident {
            name: String::new(),
            span,
        },
        |p| ident(&p, base),
    );
    let point = it.next().map(|p| ident(&p, base));
    PointRef { node, point, span }
}

/// `from "PATH"` after a world's name: the path.
pub(super) fn world_model(pair: Pair<'_, Rule>, base: usize) -> Built<StrLit> {
    let span = span_of(&pair, base);
    Ok(build_label(next(&mut parts(pair), span)?, base))
}

fn build_label(pair: Pair<'_, Rule>, base: usize) -> StrLit {
    let span = span_of(&pair, base);
    let raw = pair.into_inner().next().map_or("", |p| p.as_str());
    StrLit {
        value: unescape(raw),
        span,
    }
}

/// A label's text without its escapes (`string_inner` in the grammar).
pub(super) fn unescape(raw: &str) -> String {
    let mut value = String::with_capacity(raw.len());
    let mut chars = raw.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            match chars.next() {
                Some('n') => value.push('\n'),
                Some('t') => value.push('\t'),
                Some(other) => value.push(other),
                None => {}
            }
        } else {
            value.push(c);
        }
    }
    value
}

fn number(pair: &Pair<'_, Rule>, base: usize) -> Built<f64> {
    let span = span_of(pair, base);
    let text = pair.as_str();
    // A mantissa with a non-zero digit names a non-zero number, which must not read as 0.
    let mantissa = text.split(['e', 'E']).next().unwrap_or(text);
    let nonzero = mantissa.bytes().any(|b| matches!(b, b'1'..=b'9'));
    match text.parse::<f64>() {
        Ok(v) if v == 0.0 && nonzero => Err(SyntaxError::new(
            SyntaxErrorKind::NumberTooSmall,
            format!("number `{text}` is too small: it would be read as 0"),
            span,
            span,
        )),
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(SyntaxError::new(
            SyntaxErrorKind::NumberTooLarge,
            format!("number `{text}` is too large"),
            span,
            span,
        )),
    }
}

pub(super) fn build_expr(pair: Pair<'_, Rule>, base: usize) -> Built<Expr> {
    PRATT
        .map_primary(|p| build_primary(p, base))
        .map_prefix(|op, rhs| {
            let rhs = rhs?;
            let op_span = span_of(&op, base);
            let op = if op.as_rule() == Rule::neg {
                UnaryOp::Neg
            } else {
                UnaryOp::Not
            };
            Ok(Expr {
                span: op_span.to(rhs.span),
                kind: ExprKind::Unary(op, Box::new(rhs)),
            })
        })
        .map_infix(|lhs, op, rhs| {
            let (lhs, rhs) = (lhs?, rhs?);
            let op = match op.as_rule() {
                Rule::or => BinaryOp::Or,
                Rule::and => BinaryOp::And,
                Rule::eq => BinaryOp::Eq,
                Rule::ne => BinaryOp::Ne,
                Rule::lt => BinaryOp::Lt,
                Rule::le => BinaryOp::Le,
                Rule::gt => BinaryOp::Gt,
                Rule::ge => BinaryOp::Ge,
                Rule::add => BinaryOp::Add,
                Rule::sub => BinaryOp::Sub,
                Rule::mul => BinaryOp::Mul,
                Rule::div => BinaryOp::Div,
                _ => BinaryOp::Pow,
            };
            Ok(Expr {
                span: lhs.span.to(rhs.span),
                kind: ExprKind::Binary(op, Box::new(lhs), Box::new(rhs)),
            })
        })
        .parse(pair.into_inner())
}

fn build_primary(pair: Pair<'_, Rule>, base: usize) -> Built<Expr> {
    let span = span_of(&pair, base);
    let kind = match pair.as_rule() {
        Rule::number => ExprKind::Number(number(&pair, base)?),
        Rule::boolean => ExprKind::Bool(pair.as_str() == "true"),
        Rule::dotted => ExprKind::Name(pair.into_inner().map(|p| ident(&p, base)).collect()),
        Rule::sampled => {
            let mut inner = pair.into_inner();
            let dotted = next(&mut inner, span)?;
            let state = dotted.into_inner().map(|p| ident(&p, base)).collect();
            let event = ident(&next(&mut inner, span)?, base);
            ExprKind::Sampled { state, event }
        }
        Rule::paren => ExprKind::Paren(Box::new(build_expr(next(&mut parts(pair), span)?, base)?)),
        Rule::call => {
            let mut it = parts(pair);
            let name = ident(&next(&mut it, span)?, base);
            let args = it.map(|a| build_expr(a, base)).collect::<Built<Vec<_>>>()?;
            ExprKind::Call(name, args)
        }
        Rule::learn_expr => {
            let mut it = parts(pair);
            let init = build_expr(next(&mut it, span)?, base)?;
            let lo = build_expr(next(&mut it, span)?, base)?;
            let hi = build_expr(next(&mut it, span)?, base)?;
            ExprKind::Learn {
                init: Box::new(init),
                lo: Box::new(lo),
                hi: Box::new(hi),
            }
        }
        _ => return Err(internal(span)),
    };
    Ok(Expr { kind, span })
}
