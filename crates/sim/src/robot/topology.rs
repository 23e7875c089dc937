//! A tree of named parts: links, and joints that each hang a child link from a parent
//! link. Both builders of a [`Robot`](super::Robot), the robot block and the URDF
//! reader, join their parts here, so that a tree is checked and ordered one way; each
//! turns a [`NotATree`] into its own diagnostics.
//!
//! The order is depth first from the root, each link's joints in the order given: the
//! order URDF tools (KDL, Pinocchio) number a tree's joints in, so that an imported
//! robot's joints are numbered as theirs are.

use std::collections::HashMap;

/// Which end of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum End {
    Parent,
    Child,
}

/// A problem of one joint. Links and joints are indices into the lists given to
/// [`join`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointProblem {
    /// The joint's `end` names no link.
    UnknownLink { joint: usize, end: End },
    /// The joint's parent and child are one link.
    ToItself { joint: usize },
    /// The joint's child already hangs from joint `first`.
    TwoParents { joint: usize, first: usize },
}

/// Why the parts are not one tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum NotATree {
    /// Joints whose ends do not join, in the order of the joints (an unknown parent
    /// before an unknown child). The whole is not looked at then.
    Joints(Vec<JointProblem>),
    /// Every link hangs from a joint: following the parents up from the first link runs
    /// into the cycle of `cycle`'s links (empty if there are no links).
    NoRoot { cycle: Vec<usize> },
    /// More than one link hangs from no joint: all of them, in the order given.
    SeveralRoots { roots: Vec<usize> },
    /// `link`, the first that the one `root` does not reach, hangs below the cycle of
    /// `cycle`'s links (or on it).
    Unreached {
        link: usize,
        root: usize,
        cycle: Vec<usize>,
    },
}

/// Parts joined into one tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Tree {
    /// The link that hangs from no joint.
    pub root: usize,
    /// Each joint's parent link.
    pub parent: Vec<usize>,
    /// Each joint's child link.
    pub child: Vec<usize>,
    /// The joints whose parent is each link, in the order given.
    pub children: Vec<Vec<usize>>,
}

/// One link of a walk, and the joint it was reached through (`None` for the first).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Step {
    pub link: usize,
    pub joint: Option<usize>,
}

/// Joins `links` (their names, in order) by `joints` (each one's parent and child link,
/// by name): a tree, or why not. A name given to two links means the first.
pub fn join<'n>(
    links: impl IntoIterator<Item = &'n str>,
    joints: impl IntoIterator<Item = (&'n str, &'n str)>,
) -> Result<Tree, NotATree> {
    let mut index: HashMap<&str, usize> = HashMap::new();
    let mut n = 0;
    for name in links {
        index.entry(name).or_insert(n);
        n += 1;
    }
    let mut problems = Vec::new();
    let (mut parent, mut child) = (Vec::new(), Vec::new());
    // The joint each link hangs from.
    let mut joint_to: Vec<Option<usize>> = vec![None; n];
    for (j, (p, c)) in joints.into_iter().enumerate() {
        let (p, c) = (index.get(p).copied(), index.get(c).copied());
        if p.is_none() {
            problems.push(JointProblem::UnknownLink {
                joint: j,
                end: End::Parent,
            });
        }
        if c.is_none() {
            problems.push(JointProblem::UnknownLink {
                joint: j,
                end: End::Child,
            });
        }
        parent.push(p.unwrap_or(0));
        child.push(c.unwrap_or(0));
        let (Some(p), Some(c)) = (p, c) else {
            continue;
        };
        if p == c {
            problems.push(JointProblem::ToItself { joint: j });
        } else if let Some(first) = joint_to[c] {
            problems.push(JointProblem::TwoParents { joint: j, first });
        } else {
            joint_to[c] = Some(j);
        }
    }
    if !problems.is_empty() {
        return Err(NotATree::Joints(problems));
    }
    let mut children = vec![Vec::new(); n];
    for (j, &p) in parent.iter().enumerate() {
        children[p].push(j);
    }
    let roots: Vec<usize> = (0..n).filter(|&k| joint_to[k].is_none()).collect();
    let up = |k: usize| joint_to[k].map(|j| parent[j]);
    let root = match roots[..] {
        [root] => root,
        [] => {
            let cycle = if n == 0 { Vec::new() } else { cycle(up, n, 0) };
            return Err(NotATree::NoRoot { cycle });
        }
        _ => return Err(NotATree::SeveralRoots { roots }),
    };
    let tree = Tree {
        root,
        parent,
        child,
        children,
    };
    // With one root, a link it does not reach lies on a cycle (or below one).
    let mut reached = vec![false; n];
    for step in tree.depth_first(root) {
        reached[step.link] = true;
    }
    if let Some(link) = reached.iter().position(|r| !r) {
        let up = |k: usize| joint_to[k].map(|j| tree.parent[j]);
        return Err(NotATree::Unreached {
            link,
            root,
            cycle: cycle(up, n, link),
        });
    }
    Ok(tree)
}

impl Tree {
    /// The links below `from` (and `from` first), depth first, each link's joints in the
    /// order given: every link comes after its parent.
    pub fn depth_first(&self, from: usize) -> Vec<Step> {
        let mut order = Vec::new();
        let mut stack = vec![Step {
            link: from,
            joint: None,
        }];
        while let Some(step) = stack.pop() {
            order.push(step);
            // Reversed onto the stack, so that the first joint's child is taken first.
            stack.extend(self.children[step.link].iter().rev().map(|&j| Step {
                link: self.child[j],
                joint: Some(j),
            }));
        }
        order
    }
}

/// The links of the cycle that following `up` (a link's parent) from link `from` runs
/// into, in the order `up` goes round it, reversed: each link is the parent of the
/// next. (`from` alone if the parents end at a root.)
fn cycle(up: impl Fn(usize) -> Option<usize>, n: usize, from: usize) -> Vec<usize> {
    let mut seen = vec![false; n];
    let mut k = from;
    while !seen[k] {
        seen[k] = true;
        match up(k) {
            Some(p) => k = p,
            None => return vec![from],
        }
    }
    let start = k;
    let mut on_cycle = vec![start];
    while let Some(p) = up(*on_cycle.last().unwrap_or(&start)) {
        if p == start {
            break;
        }
        on_cycle.push(p);
    }
    on_cycle.reverse();
    on_cycle
}

#[cfg(test)]
mod tests {
    use super::*;

    fn links(order: &[Step]) -> Vec<usize> {
        order.iter().map(|s| s.link).collect()
    }

    /// Depth first, each link's joints in the order given: a branch is finished before
    /// the next begins (breadth first would give 0, 1, 3, 2).
    #[test]
    fn the_order_is_depth_first_in_the_order_given() {
        let tree = join(["a", "b", "c", "d"], [("a", "b"), ("b", "c"), ("a", "d")]);
        let tree = tree.expect("a tree");
        assert_eq!(tree.root, 0);
        let order = tree.depth_first(tree.root);
        assert_eq!(links(&order), [0, 1, 2, 3]);
        let joints: Vec<_> = order.iter().map(|s| s.joint).collect();
        assert_eq!(joints, [None, Some(0), Some(1), Some(2)]);
        // Written leaf first, the root still comes first.
        let tree = join(["c", "b", "a"], [("b", "c"), ("a", "b")]).expect("a tree");
        assert_eq!(links(&tree.depth_first(tree.root)), [2, 1, 0]);
    }

    #[test]
    fn each_joint_s_problems_in_the_order_of_the_joints() {
        let joined = join(["a", "b"], [("x", "y"), ("a", "a"), ("a", "b"), ("a", "b")]);
        assert_eq!(
            joined,
            Err(NotATree::Joints(vec![
                JointProblem::UnknownLink {
                    joint: 0,
                    end: End::Parent
                },
                JointProblem::UnknownLink {
                    joint: 0,
                    end: End::Child
                },
                JointProblem::ToItself { joint: 1 },
                JointProblem::TwoParents { joint: 3, first: 2 },
            ]))
        );
    }

    #[test]
    fn roots_and_cycles() {
        let names = ["a", "b", "c"];
        let cycle = join(names, [("a", "b"), ("b", "c"), ("c", "a")]);
        assert_eq!(
            cycle,
            Err(NotATree::NoRoot {
                cycle: vec![1, 2, 0]
            })
        );
        let roots = join(names, [("a", "b")]);
        assert_eq!(roots, Err(NotATree::SeveralRoots { roots: vec![0, 2] }));
        let apart = join(["r", "a", "b"], [("a", "b"), ("b", "a")]);
        assert_eq!(
            apart,
            Err(NotATree::Unreached {
                link: 1,
                root: 0,
                cycle: vec![2, 1]
            })
        );
        let none = join([""; 0], [("", ""); 0]);
        assert_eq!(none, Err(NotATree::NoRoot { cycle: vec![] }));
    }
}
