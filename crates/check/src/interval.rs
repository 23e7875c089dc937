//! Interval arithmetic over expressions: what the checker can prove about a metric's
//! or a width's sign from the parameters' bounds and what is known of the state.

use egc_graph::{AggKind, BinOp, Expr, Func};
use egc_sim::{LinkQuantity, Signal};

/// A closed interval `[lo, hi]` of reals; infinite ends mean "unbounded".
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Interval {
    pub lo: f64,
    pub hi: f64,
}

impl Interval {
    pub const ALL: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    pub(crate) const BOOL: Interval = Interval { lo: 0.0, hi: 1.0 };

    pub fn new(lo: f64, hi: f64) -> Self {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            Interval::ALL
        } else {
            Interval { lo, hi }
        }
    }
    pub fn point(x: f64) -> Self {
        Interval::new(x, x)
    }
    pub fn non_negative() -> Self {
        Interval::new(0.0, f64::INFINITY)
    }
    pub fn hull(self, o: Interval) -> Self {
        Interval::new(self.lo.min(o.lo), self.hi.max(o.hi))
    }
    pub fn plus(self, o: Interval) -> Self {
        Interval::new(self.lo + o.lo, self.hi + o.hi)
    }
    pub fn negate(self) -> Self {
        Interval::new(-self.hi, -self.lo)
    }
    pub fn minus(self, o: Interval) -> Self {
        self.plus(o.negate())
    }
    pub fn times(self, o: Interval) -> Self {
        // 0 * inf counts as 0: a zero factor is exactly zero here.
        let m = |a: f64, b: f64| if a == 0.0 || b == 0.0 { 0.0 } else { a * b };
        let c = [
            m(self.lo, o.lo),
            m(self.lo, o.hi),
            m(self.hi, o.lo),
            m(self.hi, o.hi),
        ];
        Interval::new(
            c.iter().copied().fold(f64::INFINITY, f64::min),
            c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    }
    pub fn over(self, o: Interval) -> Self {
        if o.lo > 0.0 || o.hi < 0.0 {
            self.times(Interval::new(1.0 / o.hi, 1.0 / o.lo))
        } else {
            Interval::ALL
        }
    }
    /// Apply a non-decreasing function to both ends.
    fn monotone(self, f: impl Fn(f64) -> f64) -> Self {
        Interval::new(f(self.lo), f(self.hi))
    }
    fn square(self) -> Self {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.lo <= 0.0 && self.hi >= 0.0 {
            Interval::new(0.0, a.max(b))
        } else {
            Interval::new(a.min(b), a.max(b))
        }
    }
    fn pow(self, e: Interval) -> Self {
        if e.lo == e.hi && e.lo.fract() == 0.0 && e.lo.abs() < 64.0 {
            let n = e.lo as i32;
            if n == 0 {
                return Interval::point(1.0);
            }
            if n > 0 {
                if n % 2 == 0 {
                    // x^(2k) = (x^2)^k, monotone on [0, inf).
                    return self.square().monotone(|x| x.powi(n / 2));
                }
                return self.monotone(|x| x.powi(n));
            }
        }
        if self.lo >= 0.0 && e.lo >= 0.0 {
            // x^y with x >= 0, y >= 0: non-negative; increasing in x for y > 0.
            let c = [
                self.lo.powf(e.lo),
                self.lo.powf(e.hi),
                self.hi.powf(e.lo),
                self.hi.powf(e.hi),
            ];
            let lo = c.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if self.lo > 0.0 {
                return Interval::new(lo, hi);
            }
            return Interval::new(0.0, hi.max(1.0));
        }
        Interval::ALL
    }
    fn abs(self) -> Self {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.negate()
        } else {
            Interval::new(0.0, (-self.lo).max(self.hi))
        }
    }
}

/// What is known of a state quantity at any time.
pub(crate) fn signal_range(s: Signal) -> Interval {
    match s {
        Signal::Time => Interval::non_negative(),
        // Elements of a rotation matrix.
        Signal::Link(_, LinkQuantity::R(_, _)) => Interval::new(-1.0, 1.0),
        Signal::Link(_, LinkQuantity::Pitch) => {
            Interval::new(-std::f64::consts::PI, std::f64::consts::PI)
        }
        _ => Interval::ALL,
    }
}

/// The range of `e` when parameter `i` lies in `params[i]` and the state is anything
/// the world allows.
pub fn range(e: &Expr, params: &[Interval]) -> Interval {
    range_with(e, params, &signal_range)
}

/// As [`range`], with the state ranges given by `state`.
pub(crate) fn range_with(
    e: &Expr,
    params: &[Interval],
    state: &dyn Fn(Signal) -> Interval,
) -> Interval {
    let r = |x: &Expr| range_with(x, params, state);
    match e {
        Expr::Const(c) => Interval::point(*c),
        Expr::Param(i) => params.get(*i).copied().unwrap_or(Interval::ALL),
        Expr::Signal(s) => state(*s),
        Expr::Contact(_) | Expr::Not(_) => Interval::BOOL,
        Expr::Neg(a) => r(a).negate(),
        Expr::Bin(op, a, b) => match op {
            BinOp::Add => r(a).plus(r(b)),
            BinOp::Sub => r(a).minus(r(b)),
            BinOp::Mul => r(a).times(r(b)),
            BinOp::Div => r(a).over(r(b)),
            BinOp::Pow => r(a).pow(r(b)),
            _ => Interval::BOOL,
        },
        Expr::Call(f, args) => {
            let a = |i: usize| args.get(i).map_or(Interval::ALL, r);
            match f {
                Func::Sqrt => {
                    let x = a(0);
                    Interval::new(x.lo.max(0.0).sqrt(), x.hi.max(0.0).sqrt())
                }
                Func::Abs => a(0).abs(),
                Func::Sin | Func::Cos => Interval::new(-1.0, 1.0),
                Func::Tan => Interval::ALL,
                Func::Exp => a(0).monotone(f64::exp),
                Func::Ln => {
                    let x = a(0);
                    if x.lo > 0.0 {
                        x.monotone(f64::ln)
                    } else {
                        Interval::new(f64::NEG_INFINITY, x.hi.ln())
                    }
                }
                // f64::min/max skip a NaN argument, so the result is the minimum of
                // the arguments that are numbers: an argument that may be NaN cannot
                // bound it from the "tight" side.
                Func::Min | Func::Max => {
                    let ivs: Vec<Interval> = args.iter().map(r).collect();
                    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                    for iv in &ivs {
                        lo = lo.min(iv.lo);
                        hi = hi.max(iv.hi);
                    }
                    let sure: Vec<Interval> = args
                        .iter()
                        .zip(&ivs)
                        .filter(|(x, _)| never_nan(x, params, state))
                        .map(|(_, iv)| *iv)
                        .collect();
                    if *f == Func::Min {
                        if let Some(h) = sure.iter().map(|iv| iv.hi).reduce(f64::min) {
                            hi = h;
                        }
                    } else if let Some(l) = sure.iter().map(|iv| iv.lo).reduce(f64::max) {
                        lo = l;
                    }
                    Interval::new(lo, hi)
                }
                Func::Clamp => {
                    let (x, l, h) = (a(0), a(1), a(2));
                    // f64::clamp: between the bounds where lo <= hi.
                    Interval::new(x.lo.max(l.lo).min(h.lo), x.hi.max(l.hi).min(h.hi))
                        .hull(l)
                        .hull(h)
                }
                Func::If => a(1).hull(a(2)),
                Func::Norm => {
                    let s = args
                        .iter()
                        .map(|x| r(x).square())
                        .fold(Interval::point(0.0), Interval::plus);
                    Interval::new(s.lo.sqrt(), s.hi.sqrt())
                }
            }
        }
        // The state ranges hold at every instant, so a value the argument had at some
        // instant lies in the argument's range.
        Expr::Aggregate { kind, arg, .. } => match kind {
            AggKind::Ever | AggKind::Always => Interval::BOOL,
            AggKind::MaxEver | AggKind::MinEver => r(arg),
            // Over a run of unknown length.
            AggKind::Integral => Interval::ALL,
        },
        // A value the signal had at some instant lies in its range.
        Expr::Sampled { signal, .. } => state(*signal),
        Expr::Count { .. } => Interval::non_negative(),
    }
}

/// True when `e` is surely a number (never NaN) for every state and parameter value:
/// built from finite-range parts with operations that cannot produce NaN there.
fn never_nan(e: &Expr, params: &[Interval], state: &dyn Fn(Signal) -> Interval) -> bool {
    let finite = |x: &Expr| {
        let iv = range_with(x, params, state);
        iv.lo.is_finite() && iv.hi.is_finite() && never_nan(x, params, state)
    };
    match e {
        Expr::Const(c) => !c.is_nan(),
        // Parameters, state values and conditions are numbers.
        Expr::Param(_)
        | Expr::Signal(_)
        | Expr::Contact(_)
        | Expr::Not(_)
        | Expr::Sampled { .. }
        | Expr::Count { .. } => true,
        Expr::Neg(a) => never_nan(a, params, state),
        Expr::Bin(op, a, b) => match op {
            BinOp::Add | BinOp::Sub | BinOp::Mul => finite(a) && finite(b),
            BinOp::Div | BinOp::Pow => false,
            // Comparisons and logic give 0 or 1.
            _ => true,
        },
        Expr::Call(f, args) => match f {
            Func::Abs => args.iter().all(|x| never_nan(x, params, state)),
            Func::Sin | Func::Cos | Func::Norm => args.iter().all(finite),
            Func::Min | Func::Max => args.iter().any(|x| never_nan(x, params, state)),
            _ => false,
        },
        // A condition's history is a condition; a number's is one of its values.
        Expr::Aggregate { kind, arg, .. } => match kind {
            AggKind::Ever | AggKind::Always => true,
            AggKind::MaxEver | AggKind::MinEver => never_nan(arg, params, state),
            AggKind::Integral => false,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egc_sim::JointQuantity;

    fn sig(s: Signal) -> Box<Expr> {
        Box::new(Expr::Signal(s))
    }

    #[test]
    fn known_signs() {
        let q = Signal::Joint(1, JointQuantity::Q);
        let sq = Expr::Bin(BinOp::Pow, sig(q), Box::new(Expr::Const(2.0)));
        assert_eq!(range(&sq, &[]).lo, 0.0);
        let abs = Expr::Call(Func::Abs, vec![Expr::Signal(q)]);
        assert_eq!(range(&abs, &[]).lo, 0.0);
        let cos = Expr::Call(Func::Cos, vec![Expr::Signal(q)]);
        assert_eq!(range(&cos, &[]), Interval::new(-1.0, 1.0));
        let t = Expr::Signal(Signal::Time);
        assert_eq!(range(&t, &[]).lo, 0.0);
        // 4 / (1 + norm(..)) lies in (0, 4].
        let n = Expr::Call(Func::Norm, vec![Expr::Signal(q), Expr::Signal(q)]);
        let d = Expr::Bin(
            BinOp::Div,
            Box::new(Expr::Const(4.0)),
            Box::new(Expr::Bin(
                BinOp::Add,
                Box::new(Expr::Const(1.0)),
                Box::new(n),
            )),
        );
        let r = range(&d, &[]);
        assert!(r.lo >= 0.0 && r.hi == 4.0, "{r:?}");
        // A parameter in [-0.4, -0.001] times 2 stays negative.
        let p = Expr::Bin(
            BinOp::Mul,
            Box::new(Expr::Const(2.0)),
            Box::new(Expr::Param(0)),
        );
        let r = range(&p, &[Interval::new(-0.4, -0.001)]);
        assert_eq!(r, Interval::new(-0.8, -0.002));
    }

    #[test]
    fn unknown_state_is_unbounded() {
        let h = Expr::Signal(Signal::Height);
        assert_eq!(range(&h, &[]), Interval::ALL);
        let diff = Expr::Bin(BinOp::Sub, sig(Signal::Time), sig(Signal::Time));
        // Interval arithmetic does not know both are the same value: sound, not exact.
        assert_eq!(range(&diff, &[]), Interval::ALL);
    }
}

#[cfg(test)]
mod soundness {
    //! Interval arithmetic is sound: any value the expression takes at a state and
    //! parameters inside their ranges lies inside the computed interval.

    use super::*;
    use egc_graph::State;
    use egc_sim::JointQuantity;
    use proptest::prelude::*;

    struct Sample {
        t: f64,
        r: f64,
        q: f64,
    }

    impl State for Sample {
        fn signal(&self, s: Signal) -> f64 {
            match s {
                Signal::Time => self.t,
                Signal::Link(_, LinkQuantity::R(_, _)) => self.r,
                _ => self.q,
            }
        }
        fn contact(&self, _: Option<egc_sim::PartIndex>) -> bool {
            false
        }
    }

    fn leaf() -> impl Strategy<Value = Expr> {
        prop_oneof![
            (-5.0..5.0f64).prop_map(Expr::Const),
            (0usize..2).prop_map(Expr::Param),
            Just(Expr::Signal(Signal::Time)),
            Just(Expr::Signal(Signal::Link(0, LinkQuantity::R(2, 2)))),
            Just(Expr::Signal(Signal::Joint(1, JointQuantity::Q))),
        ]
    }

    fn expr() -> impl Strategy<Value = Expr> {
        leaf().prop_recursive(4, 24, 3, |inner| {
            let b = |op| {
                (inner.clone(), inner.clone())
                    .prop_map(move |(a, c)| Expr::Bin(op, Box::new(a), Box::new(c)))
            };
            let f1 = |f| inner.clone().prop_map(move |a| Expr::Call(f, vec![a]));
            prop_oneof![
                b(BinOp::Add),
                b(BinOp::Sub),
                b(BinOp::Mul),
                b(BinOp::Div),
                (inner.clone(), 0i32..4).prop_map(|(a, n)| Expr::Bin(
                    BinOp::Pow,
                    Box::new(a),
                    Box::new(Expr::Const(f64::from(n)))
                )),
                inner.clone().prop_map(|a| Expr::Neg(Box::new(a))),
                f1(Func::Abs),
                f1(Func::Sqrt),
                f1(Func::Cos),
                f1(Func::Exp),
                f1(Func::Ln),
                (inner.clone(), inner.clone()).prop_map(|(a, c)| Expr::Call(Func::Min, vec![a, c])),
                // Without a history an aggregate is its argument at the state, and its
                // range is the argument's.
                inner.clone().prop_map(|a| Expr::Aggregate {
                    kind: AggKind::MaxEver,
                    slot: 0,
                    arg: Box::new(a),
                }),
                (inner.clone(), inner.clone())
                    .prop_map(|(a, c)| Expr::Call(Func::Norm, vec![a, c])),
                // `Func::Clamp` itself panics when lo > hi; the checker lowers `clamp` to
                // this form.
                (inner.clone(), inner.clone(), inner.clone()).prop_map(|(a, l, h)| Expr::Call(
                    Func::Min,
                    vec![Expr::Call(Func::Max, vec![a, l]), h]
                )),
            ]
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn values_lie_inside_the_interval(
            e in expr(),
            p in prop::array::uniform2(0.0..1.0f64),
            t in 0.0..10.0f64,
            r in -1.0..1.0f64,
            q in -10.0..10.0f64,
        ) {
            let bounds = [Interval::new(-0.5, 0.2), Interval::new(0.01, 0.4)];
            let params = [-0.5 + 0.7 * p[0], 0.01 + 0.39 * p[1]];
            let v = e.eval(&params, &Sample { t, r, q });
            let iv = range(&e, &bounds);
            if v.is_finite() {
                let tol = 1e-9 * (1.0 + v.abs());
                prop_assert!(iv.lo - tol <= v && v <= iv.hi + tol, "{v} outside {iv:?} for {e:?}");
            }
        }
    }
}
