//! A robot block's links and joints joined into a tree: every joint's ends exist and
//! differ, every link but one root hangs from one joint, no cycle; then the tree order
//! of [`Robot`] (the root first, then breadth first).

use std::collections::HashMap;

use egc_diag::{Diagnostic, codes};
use egc_sim::robot::{Base, Joint, Link, Robot};
use egc_syntax::ast::{self, JointEntry, LinkEntry, Span};

use crate::expr::Lowerer;
use crate::suggest::{self, Otherwise};

/// Links and joints into the tree order of [`Robot`]: the root first, then breadth
/// first in the order the joints are written.
pub(super) fn assemble(
    name: &ast::Ident,
    base: Base,
    links: Vec<(Link, &LinkEntry)>,
    joints: Vec<(Joint, &JointEntry)>,
    lw: &mut Lowerer,
) -> Option<Robot> {
    let index: HashMap<String, usize> = links
        .iter()
        .enumerate()
        .map(|(i, (l, _))| (l.name.clone(), i))
        .collect();
    let not_tree = |lw: &mut Lowerer, span: Span, message: String, label: &str, help: &str| {
        lw.diagnostics.push(
            Diagnostic::error(codes::ROBOT_NOT_TREE, message, span, label.to_string())
                .with_help(help.to_string()),
        );
    };
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    let mut ok = true;
    for (k, (_, j)) in joints.iter().enumerate() {
        for end in [&j.parent, &j.child] {
            if !index.contains_key(end.name.as_str()) {
                lw.diagnostics.push(
                    Diagnostic::error(
                        codes::ROBOT_NOT_TREE,
                        format!("robot `{}` has no link `{}`", name.name, end.name),
                        end.span,
                        "unknown link",
                    )
                    .with_help(suggest::help(
                        &end.name,
                        links.iter().map(|(l, _)| l.name.as_str()),
                        Otherwise::List("its links are"),
                    )),
                );
                ok = false;
            }
        }
        let (Some(&p), Some(&c)) = (
            index.get(j.parent.name.as_str()),
            index.get(j.child.name.as_str()),
        ) else {
            continue;
        };
        if p == c {
            not_tree(
                lw,
                j.child.span,
                format!(
                    "joint `{}` joins link `{}` to itself",
                    j.name.name, j.child.name
                ),
                "the same link",
                "a joint joins a parent link to a child link",
            );
            ok = false;
        } else if let Some(first) = parent_of[c] {
            lw.diagnostics.push(
                Diagnostic::error(
                    codes::ROBOT_NOT_TREE,
                    format!("link `{}` is the child of two joints", j.child.name),
                    j.child.span,
                    "second parent joint",
                )
                .with_secondary(joints[first].1.child.span, "first parent joint")
                .with_help("in a tree every link but the root hangs from one joint"),
            );
            ok = false;
        } else {
            parent_of[c] = Some(k);
        }
    }
    if links.is_empty() {
        not_tree(
            lw,
            name.span,
            format!("robot `{}` has no link", name.name),
            "no `link` in it",
            "declare its links: `link body (mass: 1, shape: box(0.2, 0.2, 0.1));`",
        );
        return None;
    }
    if !ok {
        return None;
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|&i| parent_of[i].is_none())
        .collect();
    if roots.len() != 1 {
        let (first, rest) = match roots.split_first() {
            Some((f, r)) => (*f, r.to_vec()),
            // Every link has a parent: the joints go round in a cycle.
            None => {
                not_tree(
                    lw,
                    name.span,
                    format!("the joints of robot `{}` form a cycle", name.name),
                    "no root link",
                    "a tree has one link that hangs from no joint",
                );
                return None;
            }
        };
        let mut d = Diagnostic::error(
            codes::ROBOT_NOT_TREE,
            format!("robot `{}` has {} root links", name.name, roots.len()),
            links[rest[0]].1.name.span,
            "hangs from no joint",
        )
        .with_secondary(links[first].1.name.span, "also a root");
        for &r in &rest[1..] {
            d = d.with_secondary(links[r].1.name.span, "also a root");
        }
        lw.diagnostics
            .push(d.with_help("join every link but one to a parent with a `joint`"));
        return None;
    }
    // Breadth first from the root; a link never reached sits on a cycle.
    let mut order = vec![roots[0]];
    let mut new_index = vec![usize::MAX; links.len()];
    new_index[roots[0]] = 0;
    let mut joint_order = Vec::new();
    // Each link's joints in the order written: the walk is linear in the robot's size.
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (k, (_, j)) in joints.iter().enumerate() {
        children[index[j.parent.name.as_str()]].push(k);
    }
    let mut at = 0;
    while at < order.len() {
        let p = order[at];
        for &k in &children[p] {
            let c = index[joints[k].1.child.name.as_str()];
            new_index[c] = order.len();
            order.push(c);
            joint_order.push(k);
        }
        at += 1;
    }
    if order.len() != links.len() {
        let lost = (0..links.len())
            .find(|&i| new_index[i] == usize::MAX)
            .unwrap_or(0);
        not_tree(
            lw,
            links[lost].1.name.span,
            format!("link `{}` is on a cycle of joints", links[lost].0.name),
            "not reachable from the root",
            "a tree has no loops: remove one joint of the cycle",
        );
        return None;
    }
    let mut link_slots: Vec<Option<Link>> = links.into_iter().map(|(l, _)| Some(l)).collect();
    let mut joint_slots: Vec<Option<Joint>> = joints.iter().map(|(j, _)| Some(j.clone())).collect();
    let links = order.iter().filter_map(|&i| link_slots[i].take()).collect();
    let joints = joint_order
        .iter()
        .filter_map(|&k| {
            let mut j = joint_slots[k].take()?;
            j.parent = new_index[index[joints[k].1.parent.name.as_str()]];
            Some(j)
        })
        .collect();
    Some(Robot {
        name: name.name.clone(),
        base,
        links,
        joints,
    })
}
