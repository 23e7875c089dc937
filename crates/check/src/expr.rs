//! Typing and lowering of expressions: names to state signals, `pi`/`g` to constants,
//! calls to functions, `learn INIT in [LO, HI]` to entries of the parameter vector.

use std::collections::HashMap;

use egc_diag::Diagnostic;
use egc_diag::problems::expr::{
    Arity, ContactNotLink, CountNotEvent, EmptyLearnRange, InfiniteLearnRange, LearnInitOutside,
    LearnNotAllowed, NotConstant, OperatorMismatch, SampleAtControl, SampleAtUnknown,
    SampleInSetting, SampledConstant, TypeMismatch, UnknownFunction, UnknownName,
};
use egc_graph::{AggKind, BinOp, Expr, Func, ParamSite, Recorded, State};
use egc_sim::Signal;
use egc_sim::names::Names;
use egc_syntax::ast::{self, BinaryOp, ExprKind, Span, UnaryOp};

use super::ParamSpans;
use super::suggest::{self, Otherwise};

/// The two types of the language.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Ty {
    Real,
    Bool,
}

impl Ty {
    fn describe(self) -> &'static str {
        match self {
            Ty::Real => "a number",
            Ty::Bool => "a condition",
        }
    }
}

/// Where an expression stands, which decides whether `learn` may appear in it.
#[derive(Clone, Debug)]
pub(crate) enum LearnRule {
    /// A metric's `by` or a primitive argument: `learn` makes a parameter named `name`.
    Allowed { name: String, site: ParamSite },
    /// Anywhere else; the text says where ("an event condition").
    Forbidden(&'static str),
}

/// One `learn` found while lowering.
#[derive(Clone, Debug)]
pub(crate) struct LearnParam {
    pub name: String,
    pub init: f64,
    pub lo: f64,
    pub hi: f64,
    pub site: ParamSite,
    pub spans: ParamSpans,
}

/// A state that reads nothing: for evaluating constant expressions.
struct NoState;

impl State for NoState {
    fn signal(&self, _: Signal) -> f64 {
        0.0
    }
    fn contact(&self, _: Option<egc_sim::PartIndex>) -> bool {
        false
    }
}

/// True when `e` reads neither the state nor a parameter.
pub(crate) fn is_constant(e: &Expr) -> bool {
    match e {
        Expr::Const(_) => true,
        Expr::Param(_) | Expr::Signal(_) | Expr::Contact(_) => false,
        Expr::Neg(a) | Expr::Not(a) => is_constant(a),
        Expr::Bin(_, a, b) => is_constant(a) && is_constant(b),
        Expr::Call(_, args) => args.iter().all(is_constant),
        // A value of the run so far, never a setting.
        Expr::Aggregate { .. } | Expr::Sampled { .. } | Expr::Count { .. } => false,
    }
}

/// The value of a constant expression.
pub(crate) fn eval_constant(e: &Expr) -> f64 {
    e.eval(&[], &NoState)
}

/// Every state name, and the constants, for "did you mean".
fn state_names(names: &Names) -> Vec<String> {
    let mut v = names.all_names();
    v.extend(["pi".to_string(), "g".to_string()]);
    v
}

/// A condition on `names`' robot for an example in a help: the hopper's body falling
/// (`L0.vz <= 0`) in the hopper's world, the centre of mass falling on any other robot.
pub(crate) fn example_condition(names: &Names) -> String {
    if names == Names::hopper() {
        "L0.vz <= 0".to_string()
    } else {
        "com.vz <= 0".to_string()
    }
}

/// How to write a contact on `names`' robot, for a help: the foot (a link whose role is
/// "foot", else the last link), then every link.
pub(crate) fn contact_help(names: &Names) -> String {
    let foot = names
        .links
        .iter()
        .find(|l| l.role.as_deref() == Some("foot") || l.name == "foot")
        .or(names.links.last());
    let Some(foot) = foot else {
        return "write `contact()` for any link".to_string();
    };
    let links = names
        .links
        .iter()
        .map(|l| format!("`{}`", l.name))
        .collect::<Vec<_>>()
        .join(", ");
    let what = if foot.role.as_deref() == Some("foot") || foot.name == "foot" {
        "the foot".to_string()
    } else {
        format!("the link `{}`", foot.name)
    };
    format!(
        "write `contact({})` for {what}, or `contact()` for any link ({}'s links are {links})",
        foot.name,
        names.robot_phrase()
    )
}

/// The help for the hopper's numbered names (`L0.z`, `J1.q`) written for another
/// robot: the link or joint of the file's robot at that place, if it has one.
fn hopper_name_elsewhere(names: &Names, text: &[&str]) -> Option<String> {
    if names == Names::hopper() {
        return None;
    }
    let [owner, quantity] = text else {
        return None;
    };
    let index = |prefix: char| {
        owner
            .strip_prefix(prefix)
            .and_then(|k| k.parse::<usize>().ok())
    };
    let robot = names.robot_phrase();
    // Links count from 0 (the root), joints from 1, as the hopper's do.
    let (what, k, part) = if let Some(k) = index('L') {
        ("link", k, names.links.get(k).map(|l| l.name.as_str()))
    } else if let Some(k) = index('J') {
        let joint = k.checked_sub(1).and_then(|i| names.joints.get(i));
        ("joint", k, joint.map(|j| j.name.as_str()))
    } else {
        return None;
    };
    let fixed = part.filter(|p| names.resolve(&format!("{p}.{quantity}")).is_some());
    Some(match fixed {
        Some(p) => format!(
            "`{owner}` is the hopper's name for its {what} {k}; {robot}'s {what} {k} is `{p}`: write `{p}.{quantity}`"
        ),
        None => format!(
            "`{owner}` is the hopper's name for its {what} {k}; {robot} names its {what}s by their own names"
        ),
    })
}

/// What the state names are, in one line, for a help.
fn state_name_summary(names: &Names) -> String {
    if names == Names::hopper() {
        return "state names are `t`, `Lk.x`..`Lk.R33`, `Jk.q`, `Jk.dq`, `Jk.u`, `tramp.z`, `tramp.vz`, `height`, `top`, `clearance`, `com.x`..`com.vz`, `mom.wx`..`mom.wz`".to_string();
    }
    let list = |parts: &[egc_sim::names::Part]| {
        parts
            .iter()
            .map(|p| format!("`{}`", p.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "state names are `t`, `LINK.x`..`LINK.R33`, `JOINT.q`, `JOINT.dq`, `JOINT.u`, `tramp.z`, `tramp.vz`, `height`, `top`, `clearance`, `com.x`..`com.vz`, `mom.wx`..`mom.wz`, for the links {} and the joints {}",
        list(&names.links),
        list(&names.joints)
    )
}

const FUNCTIONS: &[&str] = &[
    "sqrt", "abs", "sin", "cos", "tan", "exp", "ln", "min", "max", "clamp", "norm", "contact",
    "if", "ever", "always", "max_ever", "min_ever", "integral", "count",
];

/// The running aggregates: name, kind, and the type of the argument (the result has
/// the same type).
const AGGREGATES: &[(&str, AggKind, Ty)] = &[
    ("ever", AggKind::Ever, Ty::Bool),
    ("always", AggKind::Always, Ty::Bool),
    ("max_ever", AggKind::MaxEver, Ty::Real),
    ("min_ever", AggKind::MinEver, Ty::Real),
    ("integral", AggKind::Integral, Ty::Real),
];

/// What `op` lowers to, the type of its operands, and the type of its result.
fn signature(op: BinaryOp) -> (BinOp, Ty, Ty) {
    match op {
        BinaryOp::Or => (BinOp::Or, Ty::Bool, Ty::Bool),
        BinaryOp::And => (BinOp::And, Ty::Bool, Ty::Bool),
        // Comparisons take numbers (language.md), so `a == b == c` and
        // `(x > 0) == (y > 0)` are type errors: a condition is combined with `&&`,
        // `||` and `!`.
        BinaryOp::Eq => (BinOp::Eq, Ty::Real, Ty::Bool),
        BinaryOp::Ne => (BinOp::Ne, Ty::Real, Ty::Bool),
        BinaryOp::Lt => (BinOp::Lt, Ty::Real, Ty::Bool),
        BinaryOp::Le => (BinOp::Le, Ty::Real, Ty::Bool),
        BinaryOp::Gt => (BinOp::Gt, Ty::Real, Ty::Bool),
        BinaryOp::Ge => (BinOp::Ge, Ty::Real, Ty::Bool),
        BinaryOp::Add => (BinOp::Add, Ty::Real, Ty::Real),
        BinaryOp::Sub => (BinOp::Sub, Ty::Real, Ty::Real),
        BinaryOp::Mul => (BinOp::Mul, Ty::Real, Ty::Real),
        BinaryOp::Div => (BinOp::Div, Ty::Real, Ty::Real),
        BinaryOp::Pow => (BinOp::Pow, Ty::Real, Ty::Real),
    }
}

/// The type `e` has as written, whatever errors lowering it finds (`None`: a call of
/// an unknown function). The same types as [`Lowerer::lower`] gives.
fn written_type(e: &ast::Expr) -> Option<Ty> {
    match &e.kind {
        ExprKind::Number(_)
        | ExprKind::Name(_)
        | ExprKind::Learn { .. }
        | ExprKind::Sampled { .. } => Some(Ty::Real),
        ExprKind::Bool(_) => Some(Ty::Bool),
        ExprKind::Paren(inner) => written_type(inner),
        ExprKind::Unary(UnaryOp::Neg, _) => Some(Ty::Real),
        ExprKind::Unary(UnaryOp::Not, _) => Some(Ty::Bool),
        ExprKind::Binary(op, _, _) => Some(signature(*op).2),
        ExprKind::Call(f, _) => match f.name.as_str() {
            "contact" => Some(Ty::Bool),
            name => match AGGREGATES.iter().find(|(n, _, _)| *n == name) {
                Some(&(_, _, ty)) => Some(ty),
                None => FUNCTIONS.contains(&name).then_some(Ty::Real),
            },
        },
    }
}

/// The literal `true` or `false` that `e` is, parentheses aside.
fn bool_literal(e: &ast::Expr) -> Option<bool> {
    match &e.kind {
        ExprKind::Bool(b) => Some(*b),
        ExprKind::Paren(inner) => bool_literal(inner),
        _ => None,
    }
}

/// How to write `a == b` or `a != b` of two conditions without comparing them.
fn equality_help(op: BinaryOp, a: &ast::Expr, b: &ast::Expr) -> String {
    let sym = op.symbol();
    let written = match (bool_literal(a), bool_literal(b)) {
        (_, Some(lit)) => Some((format!("`{sym} {lit}`"), lit)),
        (Some(lit), None) => Some((format!("`{lit} {sym}`"), lit)),
        (None, None) => None,
    };
    match written {
        // `c == true`, `c != false`: the condition itself.
        Some((part, lit)) if lit == (op == BinaryOp::Eq) => {
            format!("a condition holds or not by itself: drop {part} and write the condition alone")
        }
        Some((part, _)) => {
            format!("a condition holds or not by itself: drop {part} and write `!` before the condition")
        }
        None if op == BinaryOp::Eq => "conditions are combined with `&&`, `||` and `!`: both or neither is `(a && b) || (!a && !b)`".to_string(),
        None => "conditions are combined with `&&`, `||` and `!`: exactly one is `(a && !b) || (!a && b)`".to_string(),
    }
}

/// Lowers expressions, reporting every problem into `diagnostics`.
pub(crate) struct Lowerer<'a> {
    pub diagnostics: &'a mut Vec<Diagnostic>,
    pub params: &'a mut Vec<LearnParam>,
    /// `g`, from the world.
    pub gravity: f64,
    /// The state names of the world's robot.
    pub names: &'a Names,
    /// How many parameters each base name has had (the second is `name#2`).
    name_counts: HashMap<String, usize>,
    /// Where `X@E` may stand (a graph's expressions): the events it may name and the
    /// samples made so far. `None` elsewhere (settings).
    sampling: Option<Sampling<'a>>,
}

impl Sampling<'_> {
    /// The slot recording `what` at `event`, made on first use.
    fn slot(&mut self, what: Recorded, event: usize) -> usize {
        let key = (what, event);
        match self.samples.iter().position(|s| *s == key) {
            Some(i) => i,
            None => {
                self.samples.push(key);
                self.samples.len() - 1
            }
        }
    }
}

/// What lowering `X@E` needs: the file's nodes, and the sampled values so far, as
/// (what is recorded, event), a slot each.
pub(super) struct Sampling<'a> {
    pub nodes: &'a HashMap<String, (super::NodeRef, Span)>,
    pub samples: &'a mut Vec<(Recorded, usize)>,
}

impl<'a> Lowerer<'a> {
    /// Whether `key` is set at `span` for the first time in its block (`seen` holds
    /// the block's keys so far, where each was first set); a second setting is
    /// reported, pointing at the first, and is to be skipped.
    pub(crate) fn first_setting(
        &mut self,
        seen: &mut HashMap<String, Span>,
        key: &str,
        span: Span,
    ) -> bool {
        if let Some(&first) = seen.get(key) {
            self.diagnostics.push(
                egc_diag::problems::settings::SetTwice {
                    key: key.to_string(),
                    span,
                    first,
                }
                .into(),
            );
            return false;
        }
        seen.insert(key.to_string(), span);
        true
    }

    pub fn new(
        diagnostics: &'a mut Vec<Diagnostic>,
        params: &'a mut Vec<LearnParam>,
        gravity: f64,
        names: &'a Names,
    ) -> Self {
        Lowerer {
            diagnostics,
            params,
            gravity,
            names,
            name_counts: HashMap::new(),
            sampling: None,
        }
    }

    /// Allow `X@E` in what this lowerer lowers.
    pub(super) fn sampling(
        mut self,
        nodes: &'a HashMap<String, (super::NodeRef, Span)>,
        samples: &'a mut Vec<(Recorded, usize)>,
    ) -> Self {
        self.sampling = Some(Sampling { nodes, samples });
        self
    }

    /// `count(E)`: how many times the event E has occurred so far.
    fn count(&mut self, args: &[ast::Expr], span: Span) -> Option<Expr> {
        let event = match args {
            [a] => match &a.kind {
                ExprKind::Name(p) if p.len() == 1 => Some(&p[0]),
                _ => None,
            },
            _ => None,
        };
        let found = event.and_then(|ev| {
            let sampling = self.sampling.as_ref()?;
            match sampling.nodes.get(&ev.name) {
                Some((super::NodeRef::Event(e), _)) => Some(*e),
                _ => None,
            }
        });
        match (event, found, self.sampling.as_mut()) {
            (Some(_), Some(e), Some(sampling)) => {
                let slot = sampling.slot(Recorded::Count, e);
                Some(Expr::Count { slot, index: 0 })
            }
            _ => {
                let what = event.map_or("its argument".to_string(), |e| format!("`{}`", e.name));
                self.diagnostics.push(CountNotEvent { what, span }.into());
                None
            }
        }
    }

    /// `X@E`: a slot of the samples, for a state name and an event.
    fn sampled(&mut self, state: &[ast::Ident], event: &ast::Ident, span: Span) -> Option<Expr> {
        let x = self.name(state, span)?;
        let Expr::Signal(signal) = x else {
            let written: Vec<&str> = state.iter().map(|i| i.name.as_str()).collect();
            let name = written.join(".");
            self.diagnostics.push(SampledConstant { name, span }.into());
            return None;
        };
        let Some(sampling) = self.sampling.as_mut() else {
            self.diagnostics.push(SampleInSetting { span }.into());
            return None;
        };
        match sampling.nodes.get(&event.name) {
            Some((super::NodeRef::Event(ev), _)) => {
                let slot = sampling.slot(Recorded::Value(signal), *ev);
                Some(Expr::Sampled {
                    signal,
                    slot,
                    index: 0,
                })
            }
            Some((super::NodeRef::Unknown, _)) => None,
            Some((super::NodeRef::Control(_), _)) => {
                self.diagnostics.push(
                    SampleAtControl {
                        node: event.name.clone(),
                        span: event.span,
                    }
                    .into(),
                );
                None
            }
            None => {
                let events = sampling
                    .nodes
                    .iter()
                    .filter(|(_, (r, _))| matches!(r, super::NodeRef::Event(_)))
                    .map(|(n, _)| n.as_str());
                let help = suggest::help(
                    &event.name,
                    events,
                    Otherwise::Say("name an event declared with `event`, `start` or `end`".into()),
                );
                self.diagnostics.push(
                    SampleAtUnknown {
                        event: event.name.clone(),
                        span: event.span,
                        suggestion: help,
                    }
                    .into(),
                );
                None
            }
        }
    }

    /// Lower `e` and require type `ty`; `what` names the place ("an event condition").
    pub fn expect(&mut self, e: &ast::Expr, ty: Ty, rule: &LearnRule, what: &str) -> Option<Expr> {
        let (x, t) = self.lower(e, rule)?;
        if t != ty {
            self.mismatch(e.span, ty, t, what);
            return None;
        }
        Some(x)
    }

    /// Lower a constant real (a world or learning setting): no state, no `learn`.
    pub fn constant(&mut self, e: &ast::Expr, what: &'static str) -> Option<f64> {
        let x = self.expect(e, Ty::Real, &LearnRule::Forbidden(what), what)?;
        if !is_constant(&x) {
            self.diagnostics.push(
                NotConstant {
                    what: what.to_string(),
                    span: e.span,
                }
                .into(),
            );
            return None;
        }
        Some(eval_constant(&x))
    }

    fn mismatch(&mut self, span: Span, want: Ty, got: Ty, what: &str) {
        let condition = (want == Ty::Bool).then(|| example_condition(self.names));
        self.diagnostics.push(
            TypeMismatch {
                what: what.to_string(),
                want: want.describe(),
                got: got.describe(),
                condition,
                span,
            }
            .into(),
        );
    }

    fn operand(&mut self, e: &ast::Expr, ty: Ty, rule: &LearnRule, op: &str) -> Option<Expr> {
        let (x, t) = self.lower(e, rule)?;
        if t != ty {
            self.mismatch(e.span, ty, t, &format!("an operand of `{op}`"));
            return None;
        }
        Some(x)
    }

    /// Lower and type one expression; `None` after reporting a problem.
    pub fn lower(&mut self, e: &ast::Expr, rule: &LearnRule) -> Option<(Expr, Ty)> {
        match &e.kind {
            ExprKind::Number(x) => Some((Expr::Const(*x), Ty::Real)),
            ExprKind::Bool(b) => Some((Expr::Const(if *b { 1.0 } else { 0.0 }), Ty::Bool)),
            ExprKind::Paren(inner) => self.lower(inner, rule),
            ExprKind::Name(parts) => self.name(parts, e.span).map(|x| (x, Ty::Real)),
            ExprKind::Unary(UnaryOp::Neg, a) => {
                let x = self.operand(a, Ty::Real, rule, "-")?;
                Some((
                    match x {
                        Expr::Const(c) => Expr::Const(-c),
                        x => Expr::Neg(Box::new(x)),
                    },
                    Ty::Real,
                ))
            }
            ExprKind::Unary(UnaryOp::Not, a) => {
                let x = self.operand(a, Ty::Bool, rule, "!")?;
                Some((Expr::Not(Box::new(x)), Ty::Bool))
            }
            ExprKind::Binary(op, a, b) => self.binary(*op, a, b, e.span, rule),
            ExprKind::Call(f, args) => self.call(f, args, e.span, rule),
            ExprKind::Learn { init, lo, hi } => self.learn(e.span, init, lo, hi, rule),
            ExprKind::Sampled { state, event } => {
                self.sampled(state, event, e.span).map(|x| (x, Ty::Real))
            }
        }
    }

    fn binary(
        &mut self,
        op: BinaryOp,
        a: &ast::Expr,
        b: &ast::Expr,
        span: Span,
        rule: &LearnRule,
    ) -> Option<(Expr, Ty)> {
        let (bop, operand_ty, result_ty) = signature(op);
        let x = self.lower(a, rule);
        let y = self.lower(b, rule);
        // The type of each side as written, also where lowering it failed.
        let wrong = |lowered: &Option<(Expr, Ty)>, e: &ast::Expr| {
            lowered
                .as_ref()
                .map(|&(_, t)| t)
                .or_else(|| written_type(e))
                .is_some_and(|t| t != operand_ty)
        };
        let (wrong_x, wrong_y) = (wrong(&x, a), wrong(&y, b));
        if wrong_x && wrong_y {
            // One mistake (`contact(L3) == true`, `L0.vz && t`), one message on the
            // whole. A side that failed to lower has said its own, of the same kind
            // (the inner `==` of `c == true == false`): nothing more.
            if x.is_some() && y.is_some() {
                self.both_sides_wrong(op, a, b, span, operand_ty);
            }
            return None;
        }
        let sym = op.symbol();
        for (wrong, lowered, e) in [(wrong_x, &x, a), (wrong_y, &y, b)] {
            if let (true, Some((_, t))) = (wrong, lowered) {
                self.mismatch(e.span, operand_ty, *t, &format!("an operand of `{sym}`"));
            }
        }
        if wrong_x || wrong_y {
            return None;
        }
        let ((x, _), (y, _)) = (x?, y?);
        // Fold constants so `pi / 2` and `-0.1 * 2` stay plain numbers.
        let folded = Expr::Bin(bop, Box::new(x), Box::new(y));
        if is_constant(&folded) && result_ty == Ty::Real {
            return Some((Expr::Const(eval_constant(&folded)), result_ty));
        }
        Some((folded, result_ty))
    }

    /// Both operands of `op` are of the type it does not take.
    fn both_sides_wrong(
        &mut self,
        op: BinaryOp,
        a: &ast::Expr,
        b: &ast::Expr,
        span: Span,
        want: Ty,
    ) {
        let sym = op.symbol();
        let (message, label, help) = match (want, op) {
            (Ty::Bool, _) => (
                format!("`{sym}` combines conditions; both sides are numbers"),
                "two numbers",
                format!("compare the values, e.g. `{}`", example_condition(self.names)),
            ),
            (Ty::Real, BinaryOp::Eq | BinaryOp::Ne) => (
                format!("`{sym}` compares numbers; both sides are conditions"),
                "two conditions",
                equality_help(op, a, b),
            ),
            (Ty::Real, BinaryOp::Lt | BinaryOp::Le | BinaryOp::Gt | BinaryOp::Ge) => (
                format!("`{sym}` compares numbers; both sides are conditions"),
                "two conditions",
                "conditions have no order: combine them with `&&`, `||` and `!`".to_string(),
            ),
            (Ty::Real, _) => (
                format!("`{sym}` takes numbers; both sides are conditions"),
                "two conditions",
                "a condition has no numeric value; `if(c, 1, 0)` is 1 where `c` holds and 0 elsewhere".to_string(),
            ),
        };
        self.diagnostics.push(
            OperatorMismatch {
                message,
                label,
                help,
                span,
            }
            .into(),
        );
    }

    fn name(&mut self, parts: &[ast::Ident], span: Span) -> Option<Expr> {
        let text: Vec<&str> = parts.iter().map(|i| i.name.as_str()).collect();
        let found = match text.as_slice() {
            ["pi"] => Some(Expr::Const(std::f64::consts::PI)),
            ["g"] => Some(Expr::Const(self.gravity)),
            _ => self.names.resolve(&text.join(".")).map(Expr::Signal),
        };
        if found.is_none() && !self.names.unknown {
            let written = text.join(".");
            let names = state_names(self.names);
            let help = match hopper_name_elsewhere(self.names, &text) {
                Some(help) => help,
                None => suggest::help(
                    &written,
                    names.iter().map(String::as_str),
                    Otherwise::Say(state_name_summary(self.names)),
                ),
            };
            self.diagnostics.push(
                UnknownName {
                    name: written,
                    span,
                    help,
                }
                .into(),
            );
        }
        found
    }

    fn call(
        &mut self,
        f: &ast::Ident,
        args: &[ast::Expr],
        span: Span,
        rule: &LearnRule,
    ) -> Option<(Expr, Ty)> {
        let name = f.name.as_str();
        if name == "count" {
            return self.count(args, span).map(|x| (x, Ty::Real));
        }
        if name == "contact" {
            return match args {
                [] => Some((Expr::Contact(None), Ty::Bool)),
                [a] => {
                    let link = match &a.kind {
                        ExprKind::Name(p) if p.len() == 1 => self.names.link(&p[0].name),
                        _ => None,
                    };
                    match link {
                        Some(k) => Some((Expr::Contact(Some(k)), Ty::Bool)),
                        None if self.names.unknown => None,
                        None => {
                            let help = match &a.kind {
                                ExprKind::Name(p) if p.len() == 1 => suggest::help(
                                    &p[0].name,
                                    self.names.links.iter().map(|l| l.name.as_str()),
                                    Otherwise::Say(contact_help(self.names)),
                                ),
                                _ => contact_help(self.names),
                            };
                            let span = a.span;
                            self.diagnostics.push(ContactNotLink { span, help }.into());
                            None
                        }
                    }
                }
                _ => {
                    self.arity(f, span, "0 or 1", args.len());
                    None
                }
            };
        }
        if let Some(&(_, kind, ty)) = AGGREGATES.iter().find(|(n, _, _)| *n == name) {
            return self.aggregate(f, kind, ty, args, span, rule);
        }
        let (func, arity): (Func, (usize, usize)) = match name {
            "sqrt" => (Func::Sqrt, (1, 1)),
            "abs" => (Func::Abs, (1, 1)),
            "sin" => (Func::Sin, (1, 1)),
            "cos" => (Func::Cos, (1, 1)),
            "tan" => (Func::Tan, (1, 1)),
            "exp" => (Func::Exp, (1, 1)),
            "ln" => (Func::Ln, (1, 1)),
            "min" => (Func::Min, (2, usize::MAX)),
            "max" => (Func::Max, (2, usize::MAX)),
            "clamp" => (Func::Clamp, (3, 3)),
            "if" => (Func::If, (3, 3)),
            "norm" => (Func::Norm, (1, usize::MAX)),
            _ => {
                let suggestion = suggest::help(
                    name,
                    FUNCTIONS.iter().copied(),
                    Otherwise::List("the functions are"),
                );
                self.diagnostics.push(
                    UnknownFunction {
                        name: name.to_string(),
                        span: f.span,
                        suggestion,
                    }
                    .into(),
                );
                // Still check the arguments.
                for a in args {
                    self.lower(a, rule);
                }
                return None;
            }
        };
        let mut lowered = Vec::with_capacity(args.len());
        let mut ok = true;
        for (i, a) in args.iter().enumerate() {
            // Every argument is a number, except the condition that `if(c, a, b)` starts with.
            let ty = if func == Func::If && i == 0 {
                Ty::Bool
            } else {
                Ty::Real
            };
            match self.operand(a, ty, rule, name) {
                Some(x) => lowered.push(x),
                None => ok = false,
            }
        }
        if args.len() < arity.0 || args.len() > arity.1 {
            let want = match arity {
                (a, b) if a == b => format!("{a}"),
                (a, _) => format!("at least {a}"),
            };
            self.arity(f, span, &want, args.len());
            return None;
        }
        if !ok {
            return None;
        }
        if func == Func::Clamp {
            // clamp(x, lo, hi) = min(max(x, lo), hi): the same where lo <= hi, and no
            // panic (f64::clamp's) where a state-dependent lo exceeds hi at run time.
            let mut it = lowered.into_iter();
            let (x, lo, hi) = (it.next()?, it.next()?, it.next()?);
            let inner = Expr::Call(Func::Max, vec![x, lo]);
            return Some((Expr::Call(Func::Min, vec![inner, hi]), Ty::Real));
        }
        Some((Expr::Call(func, lowered), Ty::Real))
    }

    /// `ever(c)`, `always(c)`, `max_ever(x)`, `min_ever(x)`: one argument of type `ty`,
    /// lowered under the rule of the place the call stands in (so `learn` inside follows
    /// that place's rule). The slot is numbered when the graph is built.
    fn aggregate(
        &mut self,
        f: &ast::Ident,
        kind: AggKind,
        ty: Ty,
        args: &[ast::Expr],
        span: Span,
        rule: &LearnRule,
    ) -> Option<(Expr, Ty)> {
        let name = kind.name();
        let mut lowered = None;
        let mut ok = true;
        for a in args {
            let Some((x, t)) = self.lower(a, rule) else {
                ok = false;
                continue;
            };
            if t != ty {
                ok = false;
                self.mismatch(a.span, ty, t, &format!("the argument of `{name}`"));
                // Point to the aggregate of the other type, which is what was meant.
                if let Some(d) = self.diagnostics.last_mut() {
                    d.help = Some(match ty {
                        Ty::Bool => format!(
                            "`{name}` takes a condition, e.g. `{name}({})`; for a number use `max_ever(..)` or `min_ever(..)`",
                            example_condition(self.names)
                        ),
                        Ty::Real => format!(
                            "`{name}` takes a number; for a condition use `ever(..)` or `always(..)`"
                        ),
                    });
                }
            }
            lowered = Some(x);
        }
        if args.len() != 1 {
            self.arity(f, span, "1", args.len());
            return None;
        }
        if !ok {
            return None;
        }
        let arg = Box::new(lowered?);
        Some((Expr::Aggregate { kind, slot: 0, arg }, ty))
    }

    fn arity(&mut self, f: &ast::Ident, span: Span, want: &str, got: usize) {
        self.diagnostics.push(
            Arity {
                function: f.name.clone(),
                want: want.to_string(),
                got,
                span,
                function_span: f.span,
            }
            .into(),
        );
    }

    fn learn(
        &mut self,
        span: Span,
        init: &ast::Expr,
        lo: &ast::Expr,
        hi: &ast::Expr,
        rule: &LearnRule,
    ) -> Option<(Expr, Ty)> {
        let (name, site) = match rule {
            LearnRule::Allowed { name, site } => (name.clone(), *site),
            LearnRule::Forbidden(what) => {
                let what = what.to_string();
                self.diagnostics.push(LearnNotAllowed { what, span }.into());
                return None;
            }
        };
        let v_init = self.constant(init, "a `learn` initial value");
        let v_lo = self.constant(lo, "a `learn` bound");
        let v_hi = self.constant(hi, "a `learn` bound");
        let (v_init, v_lo, v_hi) = (v_init?, v_lo?, v_hi?);
        if v_lo.is_infinite() || v_hi.is_infinite() {
            self.diagnostics.push(
                InfiniteLearnRange {
                    lo: super::fmt_num(v_lo),
                    hi: super::fmt_num(v_hi),
                    span: lo.span.to(hi.span),
                }
                .into(),
            );
            return None;
        }
        if v_lo
            .partial_cmp(&v_hi)
            .is_none_or(|o| o == std::cmp::Ordering::Greater)
        {
            self.diagnostics.push(
                EmptyLearnRange {
                    lo: v_lo,
                    hi: v_hi,
                    span: lo.span.to(hi.span),
                }
                .into(),
            );
            return None;
        }
        if !(v_lo..=v_hi).contains(&v_init) {
            self.diagnostics.push(
                LearnInitOutside {
                    init: v_init,
                    lo: v_lo,
                    hi: v_hi,
                    span: init.span,
                    range: lo.span.to(hi.span),
                }
                .into(),
            );
            return None;
        }
        let count = self.name_counts.entry(name.clone()).or_insert(0);
        *count += 1;
        let name = if *count == 1 {
            name
        } else {
            format!("{name}#{count}")
        };
        self.params.push(LearnParam {
            name,
            init: v_init,
            lo: v_lo,
            hi: v_hi,
            site,
            spans: ParamSpans {
                learn: span,
                init: init.span,
            },
        });
        Some((Expr::Param(self.params.len() - 1), Ty::Real))
    }
}
