//! Typed expressions of a compiled graph, ready to evaluate against a state.
//!
//! The checker has already typed every expression, so one `f64` evaluator serves both
//! types: a bool is `1.0` (true) or `0.0` (false). No names are looked up here.
//!
//! Running aggregates (`ever`, `always`, `max_ever`, `min_ever`) summarise the run so
//! far. An expression cannot keep them itself, since it is evaluated against one state:
//! whoever runs the graph keeps one value per aggregate slot, folds every instant into it
//! ([`AggKind::fold`], in the order of [`EventGraph::aggregates`]) and answers
//! [`State::aggregate`]. A state that keeps none (the checker's initial observation)
//! answers `None`, and the aggregate is its argument at that state, which is exactly its
//! value at t = 0.
//!
//! [`EventGraph::aggregates`]: crate::EventGraph::aggregates

use egc_sim::{Observation, Signal};

/// What an expression can read: the observed state Q.
pub trait State {
    fn signal(&self, signal: Signal) -> f64;
    /// `contact(Lk)` for `Some(k)`, `contact()` for `None`.
    fn contact(&self, link: Option<egc_sim::PartIndex>) -> bool;
    /// The running value of aggregate `slot` over the run so far, or `None` when this
    /// state keeps no history: the aggregate then evaluates its argument at this state.
    fn aggregate(&self, _slot: usize) -> Option<f64> {
        None
    }
}

/// A state together with the running values of a graph's aggregates (indexed by slot):
/// what the executor evaluates every expression of an instant against.
#[derive(Clone, Copy, Debug)]
pub struct WithAggregates<'a, S: ?Sized> {
    pub state: &'a S,
    pub values: &'a [f64],
}

impl<S: State + ?Sized> State for WithAggregates<'_, S> {
    #[inline]
    fn signal(&self, signal: Signal) -> f64 {
        self.state.signal(signal)
    }
    #[inline]
    fn contact(&self, link: Option<egc_sim::PartIndex>) -> bool {
        self.state.contact(link)
    }
    #[inline]
    fn aggregate(&self, slot: usize) -> Option<f64> {
        // A slot past the end (a graph whose aggregates were not numbered) falls back
        // to the argument rather than panicking.
        self.values.get(slot).copied()
    }
}

impl State for Observation {
    fn signal(&self, signal: Signal) -> f64 {
        self.get(signal)
    }
    fn contact(&self, link: Option<egc_sim::PartIndex>) -> bool {
        Observation::contact(self, link)
    }
}

pub use egc_ops::BinaryOp as BinOp;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func {
    Sqrt,
    Abs,
    Sin,
    Cos,
    Tan,
    Exp,
    Ln,
    Min,
    Max,
    Clamp,
    /// `if(c, a, b)`: a where c holds, else b (c is the first argument, a bool).
    If,
    Norm,
}

/// A running aggregate: what it keeps of its argument over the run so far.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AggKind {
    /// `ever(c)`: `c` held at some instant so far.
    Ever,
    /// `always(c)`: `c` held at every instant so far.
    Always,
    /// `max_ever(x)`: the largest value of `x` so far.
    MaxEver,
    /// `min_ever(x)`: the smallest value of `x` so far.
    MinEver,
    /// `integral(x)`: the integral of `x` over the run so far [unit of x times s], by
    /// the rectangle rule over the instants (each value held over the step after it).
    Integral,
}

impl AggKind {
    /// The function's name in the language.
    pub fn name(self) -> &'static str {
        match self {
            AggKind::Ever => "ever",
            AggKind::Always => "always",
            AggKind::MaxEver => "max_ever",
            AggKind::MinEver => "min_ever",
            AggKind::Integral => "integral",
        }
    }

    /// The value at the first instant, where the argument is `v`: an integral starts
    /// at 0, every other kind at its argument.
    #[inline]
    pub fn initial(self, v: f64) -> f64 {
        match self {
            AggKind::Integral => 0.0,
            _ => v,
        }
    }

    /// The running value after one more instant whose argument value is `v`. Every kind
    /// is idempotent (folding the same state twice changes nothing), so an instant seen
    /// twice, like t = 0 at the start of a run and at its first step, counts once.
    /// `max_ever`/`min_ever` skip a NaN, as `max`/`min` do: one bad instant does not
    /// poison the rest of the run.
    ///
    /// `held` is how long the previous instant's value was held (the step, 0 when the
    /// same instant is seen again): only the integral reads it, and adds the previous
    /// value `prev` times it (rectangle rule), so that an instant seen twice adds 0.
    #[inline]
    pub fn fold_over(self, acc: f64, v: f64, prev: f64, held: f64) -> f64 {
        match self {
            AggKind::Integral => {
                if prev.is_nan() {
                    acc
                } else {
                    acc + prev * held
                }
            }
            _ => self.fold(acc, v),
        }
    }

    /// [`AggKind::fold_over`] for the kinds that keep no time (every kind but the
    /// integral, which this leaves unchanged).
    #[inline]
    pub fn fold(self, acc: f64, v: f64) -> f64 {
        match self {
            AggKind::Integral => acc,
            AggKind::Ever => truth(acc != 0.0 || v != 0.0),
            AggKind::Always => truth(acc != 0.0 && v != 0.0),
            AggKind::MaxEver => acc.max(v),
            AggKind::MinEver => acc.min(v),
        }
    }
}

/// A typed expression tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Const(f64),
    /// A `learn` parameter: index into the parameter vector.
    Param(usize),
    Signal(Signal),
    Contact(Option<egc_sim::PartIndex>),
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
    /// A running aggregate of `arg`; `slot` indexes the graph's aggregate list (and the
    /// executor's running values). `arg` is kept here too, for states with no history.
    Aggregate {
        kind: AggKind,
        slot: usize,
        arg: Box<Expr>,
    },
    /// `X@E`: the value of `signal` when event E last occurred, kept by the executor in
    /// the parameter vector at `index` (after the `learn` parameters; numbered by
    /// [`EventGraph::number_samples`]). Where the vector does not hold it (the checker's
    /// initial state), the signal now: its value at the start, before E occurs.
    ///
    /// [`EventGraph::number_samples`]: crate::graph::EventGraph::number_samples
    Sampled {
        signal: Signal,
        slot: usize,
        index: usize,
    },
    /// `count(E)`: how many times event E has occurred so far, kept as `Sampled` is
    /// (0 where the vector does not hold it).
    Count {
        slot: usize,
        index: usize,
    },
}

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// An aggregate's running value, or without history its argument at `state`. Kept out
/// of [`Expr::eval`]'s body: inlined there it makes every evaluation of every expression
/// a little dearer, aggregates or not.
#[inline(never)]
fn aggregate_value<S: State + ?Sized>(slot: usize, arg: &Expr, params: &[f64], state: &S) -> f64 {
    match state.aggregate(slot) {
        Some(v) => v,
        None => arg.eval(params, state),
    }
}

impl Expr {
    /// Evaluate; bools come out as 1.0 / 0.0.
    pub fn eval<S: State + ?Sized>(&self, params: &[f64], state: &S) -> f64 {
        match self {
            Expr::Const(c) => *c,
            Expr::Param(i) => params[*i],
            Expr::Signal(s) => state.signal(*s),
            Expr::Contact(l) => truth(state.contact(*l)),
            Expr::Neg(a) => -a.eval(params, state),
            Expr::Not(a) => truth(a.eval(params, state) == 0.0),
            Expr::Bin(op, a, b) => {
                // `||` and `&&` short-circuit, as users expect of a condition.
                match op {
                    BinOp::Or => {
                        return truth(a.eval(params, state) != 0.0 || b.eval(params, state) != 0.0);
                    }
                    BinOp::And => {
                        return truth(a.eval(params, state) != 0.0 && b.eval(params, state) != 0.0);
                    }
                    _ => {}
                }
                let (x, y) = (a.eval(params, state), b.eval(params, state));
                match op {
                    BinOp::Or | BinOp::And => unreachable!("handled above"),
                    BinOp::Eq => truth(x == y),
                    BinOp::Ne => truth(x != y),
                    BinOp::Lt => truth(x < y),
                    BinOp::Le => truth(x <= y),
                    BinOp::Gt => truth(x > y),
                    BinOp::Ge => truth(x >= y),
                    BinOp::Add => x + y,
                    BinOp::Sub => x - y,
                    BinOp::Mul => x * y,
                    BinOp::Div => x / y,
                    BinOp::Pow => x.powf(y),
                }
            }
            Expr::Call(f, args) => {
                let v = |i: usize| args[i].eval(params, state);
                match f {
                    Func::Sqrt => v(0).sqrt(),
                    Func::Abs => v(0).abs(),
                    Func::Sin => v(0).sin(),
                    Func::Cos => v(0).cos(),
                    Func::Tan => v(0).tan(),
                    Func::Exp => v(0).exp(),
                    Func::Ln => v(0).ln(),
                    Func::Min => args
                        .iter()
                        .map(|a| a.eval(params, state))
                        .fold(f64::INFINITY, f64::min),
                    Func::Max => args
                        .iter()
                        .map(|a| a.eval(params, state))
                        .fold(f64::NEG_INFINITY, f64::max),
                    // Not `f64::clamp`, which panics when lo > hi or either is NaN.
                    Func::Clamp => v(0).max(v(1)).min(v(2)),
                    Func::If => {
                        if v(0) != 0.0 {
                            v(1)
                        } else {
                            v(2)
                        }
                    }
                    Func::Norm => args
                        .iter()
                        .map(|a| {
                            let x = a.eval(params, state);
                            x * x
                        })
                        .sum::<f64>()
                        .sqrt(),
                }
            }
            Expr::Aggregate { slot, arg, .. } => aggregate_value(*slot, arg, params, state),
            Expr::Sampled { signal, index, .. } => match params.get(*index) {
                Some(v) => *v,
                None => state.signal(*signal),
            },
            Expr::Count { index, .. } => params.get(*index).copied().unwrap_or(0.0),
        }
    }

    /// Evaluate a condition.
    pub fn holds<S: State + ?Sized>(&self, params: &[f64], state: &S) -> bool {
        self.eval(params, state) != 0.0
    }

    /// True when the expression reads no state (constants and parameters only).
    pub fn is_state_free(&self) -> bool {
        match self {
            Expr::Const(_) | Expr::Param(_) => true,
            Expr::Signal(_) | Expr::Contact(_) => false,
            Expr::Neg(a) | Expr::Not(a) => a.is_state_free(),
            Expr::Bin(_, a, b) => a.is_state_free() && b.is_state_free(),
            Expr::Call(_, args) => args.iter().all(Expr::is_state_free),
            // Even of a constant: its value is the run's history, not known at the start.
            Expr::Aggregate { .. } | Expr::Sampled { .. } | Expr::Count { .. } => false,
        }
    }

    /// Whether this expression reads a signal that `wanted` picks, anywhere in it
    /// (sampled values and the aggregates' arguments included).
    pub fn reads(&self, wanted: &impl Fn(Signal) -> bool) -> bool {
        match self {
            Expr::Const(_) | Expr::Param(_) | Expr::Contact(_) | Expr::Count { .. } => false,
            Expr::Signal(s) | Expr::Sampled { signal: s, .. } => wanted(*s),
            Expr::Neg(a) | Expr::Not(a) => a.reads(wanted),
            Expr::Bin(_, a, b) => a.reads(wanted) || b.reads(wanted),
            Expr::Call(_, args) => args.iter().any(|a| a.reads(wanted)),
            Expr::Aggregate { arg, .. } => arg.reads(wanted),
        }
    }

    /// Every `X@E` in this expression, with mutable access to number them.
    pub(crate) fn visit_samples_mut(&mut self, f: &mut impl FnMut(&mut Expr)) {
        match self {
            Expr::Const(_) | Expr::Param(_) | Expr::Signal(_) | Expr::Contact(_) => {}
            Expr::Sampled { .. } | Expr::Count { .. } => f(self),
            Expr::Neg(a) | Expr::Not(a) => a.visit_samples_mut(f),
            Expr::Bin(_, a, b) => {
                a.visit_samples_mut(f);
                b.visit_samples_mut(f);
            }
            Expr::Call(_, args) => args.iter_mut().for_each(|a| a.visit_samples_mut(f)),
            Expr::Aggregate { arg, .. } => arg.visit_samples_mut(f),
        }
    }

    /// Every aggregate in this expression, inner ones before the outer ones that read
    /// them (post-order), with mutable access to number their slots.
    pub(crate) fn visit_aggregates_mut(&mut self, f: &mut impl FnMut(&mut Expr)) {
        match self {
            Expr::Const(_)
            | Expr::Param(_)
            | Expr::Signal(_)
            | Expr::Contact(_)
            | Expr::Sampled { .. }
            | Expr::Count { .. } => {}
            Expr::Neg(a) | Expr::Not(a) => a.visit_aggregates_mut(f),
            Expr::Bin(_, a, b) => {
                a.visit_aggregates_mut(f);
                b.visit_aggregates_mut(f);
            }
            Expr::Call(_, args) => args.iter_mut().for_each(|a| a.visit_aggregates_mut(f)),
            Expr::Aggregate { arg, .. } => {
                arg.visit_aggregates_mut(f);
                f(self);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egc_sim::LinkQuantity;

    /// One state: the trunk's height, and whether the foot touches.
    struct At {
        z: f64,
        foot: bool,
    }

    impl State for At {
        fn signal(&self, _: Signal) -> f64 {
            self.z
        }
        fn contact(&self, link: Option<egc_sim::PartIndex>) -> bool {
            self.foot && link.is_none_or(|k| k == 3)
        }
    }

    fn agg(kind: AggKind, slot: usize, arg: Expr) -> Expr {
        Expr::Aggregate {
            kind,
            slot,
            arg: Box::new(arg),
        }
    }

    #[test]
    fn if_picks_its_second_argument_where_the_condition_holds() {
        let pick = Expr::Call(
            Func::If,
            vec![
                Expr::Contact(Some(3)),
                Expr::Signal(Signal::Link(0, LinkQuantity::Z)),
                Expr::Const(-1.0),
            ],
        );
        assert_eq!(pick.eval(&[], &At { z: 1.5, foot: true }), 1.5);
        assert_eq!(
            pick.eval(
                &[],
                &At {
                    z: 1.5,
                    foot: false
                }
            ),
            -1.0
        );
    }

    #[test]
    fn without_history_an_aggregate_is_its_argument() {
        let z = Expr::Signal(Signal::Link(0, LinkQuantity::Z));
        let here = At { z: 1.5, foot: true };
        assert_eq!(agg(AggKind::MaxEver, 0, z.clone()).eval(&[], &here), 1.5);
        assert_eq!(agg(AggKind::MinEver, 7, z).eval(&[], &here), 1.5);
        assert!(agg(AggKind::Ever, 0, Expr::Contact(Some(3))).holds(&[], &here));
        assert!(!agg(AggKind::Always, 0, Expr::Contact(Some(0))).holds(&[], &here));
    }

    #[test]
    fn with_history_an_aggregate_reads_its_slot() {
        let z = Expr::Signal(Signal::Link(0, LinkQuantity::Z));
        let here = At {
            z: 1.5,
            foot: false,
        };
        let view = WithAggregates {
            state: &here,
            values: &[2.0, 1.0],
        };
        assert_eq!(agg(AggKind::MaxEver, 0, z.clone()).eval(&[], &view), 2.0);
        assert!(agg(AggKind::Ever, 1, Expr::Contact(Some(3))).holds(&[], &view));
        // The state itself still reads through.
        assert_eq!(z.eval(&[], &view), 1.5);
        // A slot the executor does not keep falls back to the argument.
        assert_eq!(agg(AggKind::MaxEver, 5, z).eval(&[], &view), 1.5);
    }

    #[test]
    fn folding_is_idempotent_and_skips_nan() {
        for kind in [AggKind::Ever, AggKind::Always] {
            for acc in [0.0, 1.0] {
                for v in [0.0, 1.0] {
                    let once = kind.fold(acc, v);
                    assert_eq!(kind.fold(once, v), once);
                }
            }
        }
        assert_eq!(AggKind::Ever.fold(0.0, 1.0), 1.0);
        assert_eq!(AggKind::Ever.fold(1.0, 0.0), 1.0);
        assert_eq!(AggKind::Always.fold(1.0, 0.0), 0.0);
        assert_eq!(AggKind::Always.fold(0.0, 1.0), 0.0);
        assert_eq!(AggKind::MaxEver.fold(2.0, 3.0), 3.0);
        assert_eq!(AggKind::MaxEver.fold(2.0, f64::NAN), 2.0);
        assert_eq!(AggKind::MinEver.fold(f64::NAN, 3.0), 3.0);
        assert_eq!(AggKind::MinEver.fold(2.0, 2.0), 2.0);
    }

    #[test]
    fn aggregates_are_state_reads() {
        let c = agg(AggKind::MaxEver, 0, Expr::Const(1.0));
        assert!(!c.is_state_free());
        let mut order = Vec::new();
        let mut nested = agg(
            AggKind::MaxEver,
            0,
            Expr::Bin(
                BinOp::Sub,
                Box::new(Expr::Const(1.0)),
                Box::new(agg(AggKind::MinEver, 0, Expr::Const(2.0))),
            ),
        );
        nested.visit_aggregates_mut(&mut |x| {
            if let Expr::Aggregate { kind, .. } = x {
                order.push(*kind);
            }
        });
        assert_eq!(order, [AggKind::MinEver, AggKind::MaxEver]);
    }
}
