//! A robot block's links and joints, property by property.
//!
//! A link is its mass and its shapes: the centre of mass defaults to the first shape's
//! centre and the inertia to that shape's as a solid of the link's mass, so the thesis'
//! cylinders need no more than `mass` and `shape`. A joint defaults to a revolute joint
//! about y at the parent's origin, without limits.

use nalgebra::{Matrix3, Vector3};

use egc_diag::problems::robot::{
    BadShape, ContinuousWithRange, EmptyRange, ImpossibleInertia, ImpossibleShapeInertia,
    LinkWithoutInertia, LinkWithoutMass, MassTooLarge, ShapeSizeNotPositive, UnknownJointType,
    UnknownShape, ZeroAxis,
};
use egc_sim::robot::{
    Geometry, INERTIA_HELP, Joint, JointKind, Link, MAX_MASS_OR_INERTIA, Pose, Shape,
    inertia_problem, unit_axis,
};
use egc_syntax::ast::{ExprKind, JointEntry, LinkEntry, Property, PropertyValue, Span};

use crate::expr::Lowerer;
use crate::suggest::{self, Otherwise};

use super::values::{bad, check_names, no_at, number, sized, vec_property, vec3, vector, word};
use super::{LIMIT_DAMPING, LIMIT_STIFFNESS};

const LINK_PROPERTIES: &[&str] = &["mass", "shape", "com", "inertia"];
const JOINT_PROPERTIES: &[&str] = &[
    "type",
    "axis",
    "origin",
    "rpy",
    "range",
    "stiffness",
    "damping",
    "armature",
    "friction",
    "q0",
];
const SHAPES: &[&str] = &["sphere", "cylinder", "capsule", "box"];
const KINDS: &[&str] = &["revolute", "continuous", "prismatic", "fixed"];

fn lower_shape(p: &Property, lw: &mut Lowerer) -> Option<Shape> {
    let bad_shape = |lw: &mut Lowerer, span: Span| bad(lw, BadShape { span });
    let PropertyValue::Expr(e) = &p.value else {
        bad_shape(lw, p.value.span());
        return None;
    };
    let ExprKind::Call(name, args) = &e.kind else {
        bad_shape(lw, e.span);
        return None;
    };
    if !SHAPES.contains(&name.name.as_str()) {
        bad(
            lw,
            UnknownShape {
                name: name.name.clone(),
                span: name.span,
                suggestion: suggest::help(
                    &name.name,
                    SHAPES.iter().copied(),
                    Otherwise::List("the shapes are"),
                ),
            },
        );
        return None;
    }
    let arity = if name.name == "box" {
        3
    } else if name.name == "sphere" {
        1
    } else {
        2
    };
    if args.len() != arity {
        bad_shape(lw, e.span);
        return None;
    }
    let mut sizes = Vec::with_capacity(arity);
    for a in args {
        let x = lw.constant(a, "a shape's size")?;
        if !(x.is_finite() && x > 0.0) {
            bad(
                lw,
                ShapeSizeNotPositive {
                    span: a.span,
                    value: egc_sim::compact(x),
                },
            );
            return None;
        }
        sizes.push(x);
    }
    let geometry = match name.name.as_str() {
        "sphere" => Geometry::Sphere { radius: sizes[0] },
        "cylinder" => Geometry::Cylinder {
            radius: sizes[0],
            length: sizes[1],
        },
        "capsule" => Geometry::Capsule {
            radius: sizes[0],
            length: sizes[1],
        },
        _ => Geometry::Box { size: vec3(&sizes) },
    };
    let at = match &p.at {
        Some(v) => vec3(&vector(v, "at", &[3], lw)?),
        None => Vector3::zeros(),
    };
    Some(Shape {
        pose: Pose {
            translation: at,
            ..Pose::IDENTITY
        },
        geometry,
    })
}

pub(super) fn lower_link(l: &LinkEntry, lw: &mut Lowerer) -> Link {
    let known = check_names(&l.properties, LINK_PROPERTIES, "link", lw);
    let mut link = Link {
        name: l.name.name.clone(),
        role: l.label.as_ref().map(|s| s.value.clone()),
        mass: 1.0,
        com: Vector3::zeros(),
        inertia: Matrix3::identity(),
        shapes: Vec::new(),
    };
    let (mut mass, mut com, mut inertia) = (None, None, None);
    for (p, _) in l.properties.iter().zip(known).filter(|(_, k)| *k) {
        if p.name.name != "shape" {
            no_at(p, lw);
        }
        match p.name.name.as_str() {
            "mass" => {
                mass = sized(p, lw, true).filter(|&m| {
                    let ok = m <= MAX_MASS_OR_INERTIA;
                    if !ok {
                        bad(
                            lw,
                            MassTooLarge {
                                span: p.value.span(),
                                max: MAX_MASS_OR_INERTIA,
                            },
                        );
                    }
                    ok
                })
            }
            "shape" => link.shapes.extend(lower_shape(p, lw)),
            "com" => com = vec_property(p, &[3], lw).map(|v| vec3(&v)),
            _ => {
                inertia = vec_property(p, &[3, 6], lw).and_then(|v| {
                    let m = if v.len() == 3 {
                        Matrix3::from_diagonal(&vec3(&v))
                    } else {
                        // URDF's order: ixx, iyy, izz, ixy, ixz, iyz.
                        Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
                    };
                    if let Some(why) = inertia_problem(&m) {
                        bad(
                            lw,
                            ImpossibleInertia {
                                span: p.value.span(),
                                why,
                                hint: INERTIA_HELP,
                            },
                        );
                        None
                    } else {
                        Some(m)
                    }
                });
            }
        }
    }
    match mass {
        Some(m) => link.mass = m,
        None if !l.properties.iter().any(|p| p.name.name == "mass") => bad(
            lw,
            LinkWithoutMass {
                link: l.name.name.clone(),
                span: l.name.span,
            },
        ),
        None => {}
    }
    let first = link.shapes.first().copied();
    link.com = com
        .or(first.map(|s| s.pose.translation))
        .unwrap_or_else(Vector3::zeros);
    match (inertia, first) {
        (Some(i), _) => link.inertia = i,
        (None, Some(s)) => {
            link.inertia = s.geometry.solid_inertia(link.mass);
            // A huge shape's inertia overflows, though its sizes are finite.
            if let Some(why) = inertia_problem(&link.inertia)
                && let Some(shape) = l.properties.iter().find(|p| p.name.name == "shape")
            {
                bad(
                    lw,
                    ImpossibleShapeInertia {
                        span: shape.value.span(),
                        mass: egc_sim::compact(link.mass),
                        why,
                    },
                );
            }
        }
        // A shape or an inertia that did not lower has been reported already.
        (None, None)
            if l.properties
                .iter()
                .any(|p| p.name.name == "shape" || p.name.name == "inertia") => {}
        (None, None) => bad(
            lw,
            LinkWithoutInertia {
                link: l.name.name.clone(),
                span: l.name.span,
            },
        ),
    }
    link
}

pub(super) fn lower_joint(j: &JointEntry, lw: &mut Lowerer) -> Joint {
    let known = check_names(&j.properties, JOINT_PROPERTIES, "joint", lw);
    let mut joint = Joint {
        name: j.name.name.clone(),
        role: j.label.as_ref().map(|s| s.value.clone()),
        kind: JointKind::Revolute,
        parent: 0,
        origin: Pose::IDENTITY,
        axis: Vector3::y(),
        range: (f64::NEG_INFINITY, f64::INFINITY),
        stiffness: LIMIT_STIFFNESS,
        damping: LIMIT_DAMPING,
        armature: 0.0,
        friction: 0.0,
        q0: None,
    };
    let mut rpy = [0.0; 3];
    let mut range_span = None;
    for (p, _) in j.properties.iter().zip(known).filter(|(_, k)| *k) {
        no_at(p, lw);
        match p.name.name.as_str() {
            "type" => {
                let w = match &p.value {
                    PropertyValue::Expr(e) => word(e),
                    PropertyValue::Vector(_) => None,
                };
                match w {
                    Some("revolute") => joint.kind = JointKind::Revolute,
                    Some("continuous") => joint.kind = JointKind::Continuous,
                    Some("prismatic") => joint.kind = JointKind::Prismatic,
                    Some("fixed") => joint.kind = JointKind::Fixed,
                    _ => bad(
                        lw,
                        UnknownJointType {
                            span: p.value.span(),
                            kinds: KINDS,
                        },
                    ),
                }
            }
            "axis" => {
                if let Some(v) = vec_property(p, &[3], lw) {
                    let a = vec3(&v);
                    if let Some(unit) = unit_axis(&a) {
                        // A unit axis as written stays bit for bit.
                        joint.axis = if (a.norm() - 1.0).abs() < 1e-12 {
                            a
                        } else {
                            unit
                        };
                    } else {
                        bad(
                            lw,
                            ZeroAxis {
                                span: p.value.span(),
                            },
                        );
                    }
                }
            }
            "origin" => {
                if let Some(v) = vec_property(p, &[3], lw) {
                    joint.origin.translation = vec3(&v);
                }
            }
            "rpy" => {
                if let Some(v) = vec_property(p, &[3], lw) {
                    rpy = [v[0], v[1], v[2]];
                }
            }
            "range" => {
                if let Some(v) = vec_property(p, &[2], lw) {
                    if v[0] <= v[1] {
                        joint.range = (v[0], v[1]);
                        range_span = Some(p.value.span());
                    } else {
                        bad(
                            lw,
                            EmptyRange {
                                span: p.value.span(),
                                lo: egc_sim::compact(v[0]),
                                hi: egc_sim::compact(v[1]),
                            },
                        );
                    }
                }
            }
            "stiffness" => joint.stiffness = sized(p, lw, false).unwrap_or(joint.stiffness),
            "damping" => joint.damping = sized(p, lw, false).unwrap_or(joint.damping),
            "armature" => joint.armature = sized(p, lw, false).unwrap_or(joint.armature),
            "friction" => joint.friction = sized(p, lw, false).unwrap_or(joint.friction),
            _ => joint.q0 = number(p, lw),
        }
    }
    if rpy != [0.0; 3] {
        joint.origin.rotation = Pose::from_xyz_rpy([0.0; 3], rpy).rotation;
    }
    if joint.kind == JointKind::Continuous
        && let Some(span) = range_span
    {
        bad(lw, ContinuousWithRange { span });
    }
    joint
}
