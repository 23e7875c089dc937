//! A robot block's links and joints joined into a tree by [`topology::join`], as a URDF
//! file's are: every joint's ends exist and differ, every link but one root hangs from
//! one joint, no cycle; then the tree order of [`Robot`] (the root first, then depth
//! first in the order the joints are written).

use egc_diag::Diagnostic;
use egc_diag::problems::robot::{
    JointToItself, LinkOnCycle, NoLinks, NoRootLink, RootLinks, TwoParents, UnknownLink,
};
use egc_sim::robot::topology::{self, End, JointProblem, NotATree};
use egc_sim::robot::{Base, Joint, Link, Robot};
use egc_syntax::ast::{self, JointEntry, LinkEntry};

use crate::expr::Lowerer;
use crate::suggest::{self, Otherwise};

/// Links and joints into the tree order of [`Robot`]: the root first, then depth first
/// in the order the joints are written.
pub(super) fn assemble(
    name: &ast::Ident,
    base: Base,
    links: Vec<(Link, &LinkEntry)>,
    joints: Vec<(Joint, &JointEntry)>,
    lw: &mut Lowerer,
) -> Option<Robot> {
    let joined = topology::join(
        links.iter().map(|(l, _)| l.name.as_str()),
        joints
            .iter()
            .map(|(_, j)| (j.parent.name.as_str(), j.child.name.as_str())),
    );
    if let Err(NotATree::Joints(problems)) = &joined {
        for &problem in problems {
            let diagnostic = joint_problem(name, &links, &joints, problem);
            lw.diagnostics.push(diagnostic);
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
    let robot = name.name.clone();
    let problem: Diagnostic = match joined {
        Ok(tree) => {
            let order = tree.depth_first(tree.root);
            let mut new_index = vec![0; links.len()];
            for (i, step) in order.iter().enumerate() {
                new_index[step.link] = i;
            }
            let mut links: Vec<Option<Link>> = links.into_iter().map(|(l, _)| Some(l)).collect();
            let mut joints: Vec<Option<Joint>> = joints.into_iter().map(|(j, _)| Some(j)).collect();
            let joints = order
                .iter()
                .filter_map(|step| step.joint)
                .filter_map(|k| {
                    let mut j = joints[k].take()?;
                    j.parent = new_index[tree.parent[k]];
                    Some(j)
                })
                .collect();
            let links = order.iter().filter_map(|s| links[s.link].take()).collect();
            return Some(Robot {
                name: robot,
                base,
                links,
                joints,
            });
        }
        Err(NotATree::Joints(_)) => return None,
        // Every link has a parent: the joints go round in a cycle.
        Err(NotATree::NoRoot { .. }) => NoRootLink {
            robot,
            span: name.span,
        }
        .into(),
        Err(NotATree::SeveralRoots { roots }) => {
            let others = std::iter::once(roots[0]).chain(roots[2..].iter().copied());
            RootLinks {
                robot,
                count: roots.len(),
                span: links[roots[1]].1.name.span,
                others: others.map(|r| links[r].1.name.span).collect(),
            }
            .into()
        }
        Err(NotATree::Unreached { link, .. }) => LinkOnCycle {
            link: links[link].0.name.clone(),
            span: links[link].1.name.span,
        }
        .into(),
    };
    lw.diagnostics.push(problem);
    None
}

/// A joint whose ends do not join, said on the block's text.
fn joint_problem(
    robot: &ast::Ident,
    links: &[(Link, &LinkEntry)],
    joints: &[(Joint, &JointEntry)],
    problem: JointProblem,
) -> Diagnostic {
    match problem {
        JointProblem::UnknownLink { joint, end } => {
            let j = joints[joint].1;
            let end = match end {
                End::Parent => &j.parent,
                End::Child => &j.child,
            };
            let suggestion = suggest::help(
                &end.name,
                links.iter().map(|(l, _)| l.name.as_str()),
                Otherwise::List("its links are"),
            );
            UnknownLink {
                robot: robot.name.clone(),
                link: end.name.clone(),
                span: end.span,
                suggestion,
            }
            .into()
        }
        JointProblem::ToItself { joint } => {
            let j = joints[joint].1;
            JointToItself {
                joint: j.name.name.clone(),
                link: j.child.name.clone(),
                span: j.child.span,
            }
            .into()
        }
        JointProblem::TwoParents { joint, first } => {
            let j = joints[joint].1;
            TwoParents {
                link: j.child.name.clone(),
                span: j.child.span,
                first: joints[first].1.child.span,
            }
            .into()
        }
    }
}

#[cfg(test)]
mod tests {
    use egc_sim::names::Names;

    use super::super::lower_block;
    use crate::expr::Lowerer;
    use egc_syntax::ast;

    /// A branching block is numbered depth first, as a URDF file is: `j2`'s branch is
    /// finished before `j3` (breadth first would number `z` before `y`).
    #[test]
    fn a_branching_block_is_numbered_depth_first() {
        let text = "robot b {
            link a (mass: 1, shape: sphere(0.1));
            link x (mass: 1, shape: sphere(0.1));
            link y (mass: 1, shape: sphere(0.1));
            link z (mass: 1, shape: sphere(0.1));
            joint j1: a -> x ();
            joint j3: a -> z ();
            joint j2: x -> y ();
        }";
        let file = egc_syntax::parse(text);
        let Some(ast::Item::Robot(ast::RobotDecl {
            name,
            body: ast::RobotBody::Block(entries),
            ..
        })) = file.items.first()
        else {
            panic!("a robot block: {:?}", file.items);
        };
        let (mut diagnostics, mut params) = (Vec::new(), Vec::new());
        let mut lw = Lowerer::new(&mut diagnostics, &mut params, 9.8, Names::hopper());
        let robot = lower_block(name, entries, &mut lw).expect("a tree");
        let links: Vec<_> = robot.links.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(links, ["a", "x", "y", "z"]);
        let joints: Vec<_> = robot
            .joints
            .iter()
            .map(|j| (j.name.as_str(), j.parent))
            .collect();
        assert_eq!(joints, [("j1", 0), ("j2", 1), ("j3", 0)]);
    }
}
