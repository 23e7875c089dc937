//! Typed expressions of a compiled graph, ready to evaluate against a state.
//!
//! The checker has already typed every expression, so one `f64` evaluator serves both
//! types: a bool is `1.0` (true) or `0.0` (false). No names are looked up here.

use crate::sim::{Observation, Signal};

/// What an expression can read: the observed state Q.
pub trait State {
    fn signal(&self, signal: Signal) -> f64;
    /// `contact(Lk)` for `Some(k)`, `contact()` for `None`.
    fn contact(&self, link: Option<u8>) -> bool;
}

impl State for Observation {
    fn signal(&self, signal: Signal) -> f64 {
        self.get(signal)
    }
    fn contact(&self, link: Option<u8>) -> bool {
        Observation::contact(self, link)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    Or,
    And,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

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
    Norm,
}

/// A typed expression tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Const(f64),
    /// A `learn` parameter: index into the parameter vector.
    Param(usize),
    Signal(Signal),
    Contact(Option<u8>),
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(BinOp, Box<Expr>, Box<Expr>),
    Call(Func, Vec<Expr>),
}

fn truth(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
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
        }
    }
}
