//! NEAT's bookkeeping (Stanley & Miikkulainen 2002), on graph structures: innovation
//! numbers for nodes and edges, a compatibility distance between two structures, the
//! niches it sorts them into, and the choice of the next parent.
//!
//! - A gene is a control node (by name) or an edge (by its two ends); each gene gets
//!   the number of its first appearance in the run. A node added by the same change
//!   (same port, reference and tie) is the same innovation, with the same name.
//! - The distance of two structures is the number of genes one has and the other lacks
//!   (NEAT's disjoint and excess genes; a structure has no weights to compare, its
//!   values are tuned anew).
//! - A structure belongs to the niche of the first niche founder within
//!   [`NICHE_RADIUS`] of it, else it founds a niche. One mutation (a node and its edge
//!   added or removed, an edge re-anchored) changes two genes: a niche is the structures
//!   one mutation away from its founder.
//! - A niche offers one parent, its best tuned structure, and the next parent is the
//!   better of two niches' offers drawn at random: a new niche competes through its own
//!   best, not against the crowd of the old one, and a structure is offered only once
//!   its values have been tuned (its niche protects it until then).

use rand::Rng;
use serde::{Deserialize, Serialize};

/// Genes one structure has and the other lacks, at most, within one niche.
pub(crate) const NICHE_RADIUS: usize = 2;

/// The innovation numbers of a run: `keys[n]` is the gene numbered `n`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Innovations {
    keys: Vec<String>,
}

impl Innovations {
    /// The number of gene `key`, given it on first sight.
    pub fn number(&mut self, key: &str) -> usize {
        match self.keys.iter().position(|k| k == key) {
            Some(n) => n,
            None => {
                self.keys.push(key.to_string());
                self.keys.len() - 1
            }
        }
    }

    /// The sorted numbers of `genes`.
    pub fn numbers(&mut self, genes: &[String]) -> Vec<usize> {
        let mut n: Vec<usize> = genes.iter().map(|g| self.number(g)).collect();
        n.sort_unstable();
        n.dedup();
        n
    }
}

/// Genes in one of two sorted sets and not in the other.
pub fn distance(a: &[usize], b: &[usize]) -> usize {
    let (mut i, mut j, mut d) = (0, 0, 0);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Equal => {
                i += 1;
                j += 1;
            }
            std::cmp::Ordering::Less => {
                d += 1;
                i += 1;
            }
            std::cmp::Ordering::Greater => {
                d += 1;
                j += 1;
            }
        }
    }
    d + (a.len() - i) + (b.len() - j)
}

/// What niche sorting and parent choice see of a structure.
pub(crate) struct Member<'a> {
    pub genes: &'a [usize],
    pub niche: Option<usize>,
    /// Its best value once tuned; `None` while untuned or when nothing scored.
    pub best: Option<f64>,
}

/// The niche of a structure with `genes` among `members` (whose niches are known): the
/// first founder's within the radius, else a new one.
pub(crate) fn niche_of(genes: &[usize], members: &[Member]) -> usize {
    let mut founders: Vec<(usize, &[usize])> = Vec::new();
    for m in members {
        if let Some(n) = m.niche
            && !founders.iter().any(|(f, _)| *f == n)
        {
            founders.push((n, m.genes));
        }
    }
    founders
        .iter()
        .find(|(_, g)| distance(genes, g) <= NICHE_RADIUS)
        .map_or(founders.len(), |(n, _)| *n)
}

/// The next parent among `members` (an index), or `None` when none is tuned with a
/// value: the better of two niche champions drawn at random (ties: the earlier one).
pub(crate) fn choose_parent(members: &[Member], rng: &mut impl Rng) -> Option<usize> {
    let mut champions: Vec<usize> = Vec::new();
    for (i, m) in members.iter().enumerate() {
        let (Some(niche), Some(best)) = (m.niche, m.best) else {
            continue;
        };
        match champions
            .iter_mut()
            .find(|c| members[**c].niche == Some(niche))
        {
            Some(c) => {
                if members[*c].best.is_some_and(|b| best > b) {
                    *c = i;
                }
            }
            None => champions.push(i),
        }
    }
    if champions.is_empty() {
        return None;
    }
    let a = champions[rng.random_range(0..champions.len())];
    let b = champions[rng.random_range(0..champions.len())];
    let better = |x: usize, y: usize| match members[y].best > members[x].best {
        true => y,
        false => x,
    };
    Some(better(a.min(b), a.max(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_counts_the_genes_of_one_only() {
        assert_eq!(distance(&[0, 1, 2], &[0, 1, 2]), 0);
        assert_eq!(distance(&[0, 1, 2], &[0, 2, 5, 6]), 3);
        assert_eq!(distance(&[], &[4]), 1);
    }

    #[test]
    fn the_same_change_is_the_same_innovation() {
        let mut inn = Innovations::default();
        let a = inn.numbers(&["node C1".into(), "edge E1->C1.start".into()]);
        assert_eq!(a, vec![0, 1]);
        assert_eq!(inn.number("edge E1->C1.start"), 1);
        assert_eq!(inn.number("node X2"), 2);
    }

    #[test]
    fn a_new_niche_offers_its_own_best() {
        let members = [
            Member {
                genes: &[0, 1],
                niche: Some(0),
                best: Some(5.0),
            },
            Member {
                genes: &[0, 1, 2, 3],
                niche: Some(0),
                best: Some(6.0),
            },
            Member {
                genes: &[0, 1, 2, 3, 4, 5],
                niche: Some(1),
                best: Some(1.0),
            },
            Member {
                genes: &[0, 1, 2, 3, 4, 5, 7],
                niche: Some(1),
                best: None,
            },
        ];
        assert_eq!(niche_of(&[0, 1, 9], &members), 0);
        assert_eq!(niche_of(&[0, 1, 2, 3, 4, 5, 8], &members), 1);
        assert_eq!(niche_of(&[0, 1, 2, 3, 4, 5, 6, 7, 8], &members), 2);
        // Over many draws, the parent is niche 0's best (member 1) or niche 1's best
        // (member 2), never member 0 nor the untuned member 3; niche 1 wins only when
        // drawn twice.
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
        let picks: Vec<usize> = (0..200)
            .map(|_| choose_parent(&members, &mut rng).expect("tuned members"))
            .collect();
        assert!(picks.iter().all(|&p| p == 1 || p == 2), "{picks:?}");
        let twos = picks.iter().filter(|&&p| p == 2).count();
        assert!((20..80).contains(&twos), "{twos} of 200");
    }
}
