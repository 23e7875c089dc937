//! A robot property's value, read as a constant: a number (finite, or > 0 or >= 0), a
//! vector of given lengths, a bare word; and each block's properties named once and
//! known. Every problem is one `EG` error on the value or the name it is about.

use std::collections::HashMap;

use nalgebra::Vector3;

use egc_diag::{Diagnostic, codes};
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

pub(super) fn bad(lw: &mut Lowerer, span: Span, message: String, help: &str) {
    lw.diagnostics.push(
        Diagnostic::error(codes::BAD_ROBOT_VALUE, message, span, "bad value")
            .with_help(help.to_string()),
    );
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
                    e.span,
                    format!(
                        "`{}` must be finite, not {}",
                        p.name.name,
                        egc_sim::compact(x)
                    ),
                    "write a finite number",
                );
                None
            }
        }
        PropertyValue::Vector(v) => {
            bad(
                lw,
                v.span,
                format!("`{}` takes a number, not a vector", p.name.name),
                "write one number",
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
        p.value.span(),
        format!(
            "`{}` must be {need}, not {}",
            p.name.name,
            egc_sim::compact(x)
        ),
        "see the robot properties in docs/robots.md",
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
        let want = lens
            .iter()
            .map(|n| n.to_string())
            .collect::<Vec<_>>()
            .join(" or ");
        bad(
            lw,
            v.span,
            format!("`{what}` takes {want} numbers, not {}", v.items.len()),
            "write `[x, y, z]`",
        );
        return None;
    }
    let mut out = Vec::with_capacity(v.items.len());
    for e in &v.items {
        let x = lw.constant(e, "a robot property")?;
        if !x.is_finite() {
            bad(
                lw,
                e.span,
                format!("`{what}` must be finite, not {}", egc_sim::compact(x)),
                "write finite numbers",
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
                e.span,
                format!("`{}` takes a vector `[x, y, z]`", p.name.name),
                "write `[x, y, z]`",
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
            at.span,
            format!("`{}` takes no `at`", p.name.name),
            "only a `shape` is placed with `at [x, y, z]`",
        );
    }
}

/// Every property once (except `shape`), and only known ones.
pub(super) fn check_names(
    properties: &[Property],
    known: &[&str],
    what: &str,
    lw: &mut Lowerer,
) -> Vec<bool> {
    let mut seen: HashMap<&str, Span> = HashMap::new();
    properties
        .iter()
        .map(|p| {
            let n = p.name.name.as_str();
            if !known.contains(&n) {
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::UNKNOWN_ROBOT_PROPERTY,
                        format!("a {what} has no property `{n}`"),
                        p.name.span,
                        "unknown property",
                    )
                    .with_help(suggest::help(
                        n,
                        known.iter().copied(),
                        Otherwise::List(&format!("a {what} has")),
                    )),
                );
                return false;
            }
            if n != "shape"
                && let Some(first) = seen.insert(n, p.name.span)
            {
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::DUPLICATE_KEY,
                        format!("`{n}` is given twice"),
                        p.name.span,
                        "given again here",
                    )
                    .with_secondary(first, "first given here")
                    .with_help("remove one of them"),
                );
                return false;
            }
            true
        })
        .collect()
}
