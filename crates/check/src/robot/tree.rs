//! A robot block's links and joints joined into a tree: every joint's ends exist and
//! differ, every link but one root hangs from one joint, no cycle; then the tree order
//! of [`Robot`] (the root first, then breadth first).

use std::collections::HashMap;

use egc_diag::problems::robot::{
    JointToItself, LinkOnCycle, NoLinks, NoRootLink, RootLinks, TwoParents, UnknownLink,
};
use egc_sim::robot::{Base, Joint, Link, Robot};
use egc_syntax::ast::{self, JointEntry, LinkEntry};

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
    let mut parent_of: Vec<Option<usize>> = vec![None; links.len()];
    let mut ok = true;
    for (k, (_, j)) in joints.iter().enumerate() {
        for end in [&j.parent, &j.child] {
            if !index.contains_key(end.name.as_str()) {
                let suggestion = suggest::help(
                    &end.name,
                    links.iter().map(|(l, _)| l.name.as_str()),
                    Otherwise::List("its links are"),
                );
                lw.diagnostics.push(
                    UnknownLink {
                        robot: name.name.clone(),
                        link: end.name.clone(),
                        span: end.span,
                        suggestion,
                    }
                    .into(),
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
            lw.diagnostics.push(
                JointToItself {
                    joint: j.name.name.clone(),
                    link: j.child.name.clone(),
                    span: j.child.span,
                }
                .into(),
            );
            ok = false;
        } else if let Some(first) = parent_of[c] {
            lw.diagnostics.push(
                TwoParents {
                    link: j.child.name.clone(),
                    span: j.child.span,
                    first: joints[first].1.child.span,
                }
                .into(),
            );
            ok = false;
        } else {
            parent_of[c] = Some(k);
        }
    }
    if links.is_empty() {
        lw.diagnostics.push(
            NoLinks {
                robot: name.name.clone(),
                span: name.span,
            }
            .into(),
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
                lw.diagnostics.push(
                    NoRootLink {
                        robot: name.name.clone(),
                        span: name.span,
                    }
                    .into(),
                );
                return None;
            }
        };
        let others = std::iter::once(first).chain(rest[1..].iter().copied());
        lw.diagnostics.push(
            RootLinks {
                robot: name.name.clone(),
                count: roots.len(),
                span: links[rest[0]].1.name.span,
                others: others.map(|r| links[r].1.name.span).collect(),
            }
            .into(),
        );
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
        lw.diagnostics.push(
            LinkOnCycle {
                link: links[lost].0.name.clone(),
                span: links[lost].1.name.span,
            }
            .into(),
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
