//! A robot property's value, read as a constant: a number (finite, or > 0 or >= 0), a
//! vector of given lengths, a bare word; and each block's properties named once and
//! known. Every problem is one `EG` error on the value or the name it is about.

use std::collections::HashMap;

use nalgebra::Vector3;

use egc_diag::Diagnostic;
use egc_diag::problems::robot::{
    AtNotShape, NotFinite, NumberNotVector, UnknownPartProperty, VectorLength, VectorNotNumber,
    WrongSign,
};
use egc_diag::problems::settings::GivenTwice;
use egc_syntax::ast::{self, ExprKind, Property, PropertyValue, Span};

use crate::expr::Lowerer;
use crate::suggest::{self, Otherwise};

/// A bare word (`fixed`, `revolute`): a one-part name.
pub(super) fn word(e: &ast::Expr) -> Option<&str> {
    match &e.kind {
        ExprKind::Name(parts) if parts.len() == 1 => Some(parts[0].name.as_str()),
        _ => None,
    }
}

/// Reports a problem of a robot block.
pub(super) fn bad(lw: &mut Lowerer, problem: impl Into<Diagnostic>) {
    lw.diagnostics.push(problem.into());
}

/// A constant number, `None` after reporting.
pub(super) fn number(p: &Property, lw: &mut Lowerer) -> Option<f64> {
    match &p.value {
        PropertyValue::Expr(e) => {
            let x = lw.constant(e, "a robot property")?;
            if x.is_finite() {
                Some(x)
            } else {
                bad(
                    lw,
                    NotFinite {
                        name: p.name.name.clone(),
                        span: e.span,
                        value: egc_sim::compact(x),
                        in_vector: false,
                    },
                );
                None
            }
        }
        PropertyValue::Vector(v) => {
            bad(
                lw,
                NumberNotVector {
                    name: p.name.name.clone(),
                    span: v.span,
                },
            );
            None
        }
    }
}

/// A number that must be > 0 (`positive`) or >= 0.
pub(super) fn sized(p: &Property, lw: &mut Lowerer, positive: bool) -> Option<f64> {
    let x = number(p, lw)?;
    if (positive && x > 0.0) || (!positive && x >= 0.0) {
        return Some(x);
    }
    let need = if positive { "> 0" } else { ">= 0" };
    bad(
        lw,
        WrongSign {
            name: p.name.name.clone(),
            span: p.value.span(),
            need,
            value: egc_sim::compact(x),
        },
    );
    None
}

/// The numbers of a vector of one of the lengths `lens` (constant, finite).
pub(super) fn vector(
    v: &ast::Vector,
    what: &str,
    lens: &[usize],
    lw: &mut Lowerer,
) -> Option<Vec<f64>> {
    if !lens.contains(&v.items.len()) {
        bad(
            lw,
            VectorLength {
                name: what.to_string(),
                span: v.span,
                lens: lens.to_vec(),
                len: v.items.len(),
            },
        );
        return None;
    }
    let mut out = Vec::with_capacity(v.items.len());
    for e in &v.items {
        let x = lw.constant(e, "a robot property")?;
        if !x.is_finite() {
            bad(
                lw,
                NotFinite {
                    name: what.to_string(),
                    span: e.span,
                    value: egc_sim::compact(x),
                    in_vector: true,
                },
            );
            return None;
        }
        out.push(x);
    }
    Some(out)
}

pub(super) fn vec_property(p: &Property, lens: &[usize], lw: &mut Lowerer) -> Option<Vec<f64>> {
    match &p.value {
        PropertyValue::Vector(v) => vector(v, &p.name.name, lens, lw),
        PropertyValue::Expr(e) => {
            bad(
                lw,
                VectorNotNumber {
                    name: p.name.name.clone(),
                    span: e.span,
                },
            );
            None
        }
    }
}

pub(super) fn vec3(xs: &[f64]) -> Vector3<f64> {
    Vector3::new(xs[0], xs[1], xs[2])
}

/// `at [x, y, z]` belongs to shapes only.
pub(super) fn no_at(p: &Property, lw: &mut Lowerer) {
    if let Some(at) = &p.at {
        bad(
            lw,
            AtNotShape {
                name: p.name.name.clone(),
                span: at.span,
            },
        );
    }
}

/// Every property once (except `shape`), and only known ones.
pub(super) fn check_names(
    properties: &[Property],
    known: &[&str],
    what: &'static str,
    lw: &mut Lowerer,
) -> Vec<bool> {
    let mut seen: HashMap<&str, Span> = HashMap::new();
    properties
        .iter()
        .map(|p| {
            let n = p.name.name.as_str();
            if !known.contains(&n) {
                bad(
                    lw,
                    UnknownPartProperty {
                        what,
                        name: n.to_string(),
                        span: p.name.span,
                        suggestion: suggest::help(
                            n,
                            known.iter().copied(),
                            Otherwise::List(&format!("a {what} has")),
                        ),
                    },
                );
                return false;
            }
            if n != "shape"
                && let Some(first) = seen.insert(n, p.name.span)
            {
                bad(
                    lw,
                    GivenTwice {
                        key: n.to_string(),
                        span: p.name.span,
                        first,
                    },
                );
                return false;
            }
            true
        })
        .collect()
}
