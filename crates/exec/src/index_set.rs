//! A set of indices below a fixed bound: the dispatcher's three sets (thesis 4.3).

/// Marks "not in this set" in the position tables.
const ABSENT: usize = usize::MAX;

/// A set of indices below a fixed bound with O(1) insert, remove and membership, and
/// iteration over its members only (thesis 4.3's three sets: the waiting points, split into
/// control points and monitored events, the active C-nodes and the active EE edges).
/// Members keep insertion order, except that a removal moves the last member into the gap.
#[derive(Clone, Debug)]
pub(super) struct IndexSet {
    items: Vec<usize>,
    /// `pos[i]`: where `i` stands in `items`, or `ABSENT`.
    pos: Vec<usize>,
}

impl IndexSet {
    pub(super) fn new(bound: usize) -> Self {
        IndexSet {
            items: Vec::with_capacity(bound.min(16)),
            pos: vec![ABSENT; bound],
        }
    }

    pub(super) fn items(&self) -> &[usize] {
        &self.items
    }

    pub(super) fn len(&self) -> usize {
        self.items.len()
    }

    pub(super) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    pub(super) fn contains(&self, i: usize) -> bool {
        self.pos[i] != ABSENT
    }

    pub(super) fn insert(&mut self, i: usize) {
        if self.pos[i] == ABSENT {
            self.pos[i] = self.items.len();
            self.items.push(i);
        }
    }

    pub(super) fn remove(&mut self, i: usize) {
        let at = self.pos[i];
        if at == ABSENT {
            return;
        }
        self.items.swap_remove(at);
        if let Some(&moved) = self.items.get(at) {
            self.pos[moved] = at;
        }
        self.pos[i] = ABSENT;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The members as a sorted list, to compare with a plain model.
    fn sorted(s: &IndexSet) -> Vec<usize> {
        let mut v = s.items().to_vec();
        v.sort_unstable();
        v
    }

    #[test]
    fn insert_is_idempotent_and_keeps_order() {
        let mut s = IndexSet::new(8);
        assert!(s.is_empty());
        for i in [5, 2, 5, 7] {
            s.insert(i);
        }
        assert_eq!(s.items(), &[5, 2, 7]);
        assert_eq!(s.len(), 3);
        assert!(s.contains(2) && !s.contains(3));
    }

    #[test]
    fn remove_moves_the_last_member_into_the_gap() {
        let mut s = IndexSet::new(8);
        for i in [1, 3, 4, 6] {
            s.insert(i);
        }
        s.remove(3);
        assert_eq!(s.items(), &[1, 6, 4]);
        // The moved member is still found, and can be removed in its turn.
        assert!(s.contains(6));
        s.remove(6);
        assert_eq!(s.items(), &[1, 4]);
        // Removing what is not there changes nothing.
        s.remove(6);
        s.remove(0);
        assert_eq!(s.items(), &[1, 4]);
    }

    #[test]
    fn agrees_with_a_plain_set_over_a_long_sequence() {
        // A fixed pseudo-random sequence of inserts and removes, checked against a
        // boolean table after every operation.
        let bound = 13;
        let mut s = IndexSet::new(bound);
        let mut model = vec![false; bound];
        let mut x: u64 = 0x2545_f491_4f6c_dd1d;
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let i = (x % bound as u64) as usize;
            if x & (1 << 40) == 0 {
                s.insert(i);
                model[i] = true;
            } else {
                s.remove(i);
                model[i] = false;
            }
            let want: Vec<usize> = (0..bound).filter(|&j| model[j]).collect();
            assert_eq!(sorted(&s), want);
            assert!((0..bound).all(|j| s.contains(j) == model[j]));
        }
    }
}
