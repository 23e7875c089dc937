//! C-Node.Update (thesis Algorithm 13, eq. C.4): the times of a node's points that have
//! no incoming edge, from the node's anchors.
//!
//! An anchor is a point with an incoming edge and a known time, or a point that has
//! occurred (at its actual time). Before the first anchor the points step back from it
//! by the widths; after the last they step forward; between two anchors the interval is
//! split in proportion to the widths. Without any anchor the free points cannot be
//! placed (yet).

/// One point of a node as C-Node.Update sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Slot {
    /// Its time is known and the others are placed from it.
    Anchor(f64),
    /// No incoming edge and not occurred: placed from the anchors.
    Free,
    /// An incoming edge but no time yet: neither placed nor placed from.
    Waiting,
}

/// Push `(index, time)` for every free point of a node of `n` points, in the order the
/// times are computed; `widths[i]` is the time from point i to point i + 1 (0 where it is
/// missing).
pub(super) fn place(
    n: usize,
    slot: impl Fn(usize) -> Slot,
    widths: &[f64],
    out: &mut Vec<(usize, Option<f64>)>,
) {
    let anchor = |i: usize| match slot(i) {
        Slot::Anchor(t) => Some(t),
        Slot::Free | Slot::Waiting => None,
    };
    let is_free = |i: usize| slot(i) == Slot::Free;
    let width = |i: usize| widths.get(i).copied().unwrap_or(0.0);

    let Some(first) = (0..n).find(|&i| anchor(i).is_some()) else {
        out.extend((0..n).filter(|&i| is_free(i)).map(|i| (i, None)));
        return;
    };
    // Before the first anchor.
    let mut t = anchor(first).unwrap_or(0.0);
    for i in (0..first).rev() {
        t -= width(i);
        if is_free(i) {
            out.push((i, Some(t)));
        }
    }
    // Between consecutive anchors.
    let mut a = first;
    while let Some(b) = (a + 1..n).find(|&i| anchor(i).is_some()) {
        if b > a + 1 {
            let ta = anchor(a).unwrap_or(0.0);
            let tb = anchor(b).unwrap_or(0.0);
            let sum: f64 = (a..b).map(width).sum();
            let span = tb - ta;
            let mut t = ta;
            for i in a + 1..b {
                let share = if sum > 0.0 {
                    width(i - 1) / sum
                } else {
                    // Degenerate widths: split evenly.
                    1.0 / (b - a) as f64
                };
                t += span * share;
                if is_free(i) {
                    out.push((i, Some(t)));
                }
            }
        }
        a = b;
    }
    // After the last anchor.
    let mut t = anchor(a).unwrap_or(0.0);
    for i in a + 1..n {
        t += width(i - 1);
        if is_free(i) {
            out.push((i, Some(t)));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placed(slots: &[Slot], widths: &[f64]) -> Vec<(usize, Option<f64>)> {
        let mut out = Vec::new();
        place(slots.len(), |i| slots[i], widths, &mut out);
        out
    }

    fn close(got: Option<f64>, want: f64) -> bool {
        got.is_some_and(|t| (t - want).abs() < 1e-12)
    }

    #[test]
    fn steps_back_from_the_first_anchor_and_forward_from_the_last() {
        use Slot::*;
        // A bell anchored at its peak (fig. C.2(a)): start one width before, end after.
        let got = placed(&[Free, Anchor(1.0), Free], &[0.2, 0.3]);
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].0, 0);
        assert!(close(got[0].1, 0.8), "{got:?}");
        assert_eq!(got[1].0, 2);
        assert!(close(got[1].1, 1.3), "{got:?}");
    }

    #[test]
    fn splits_between_anchors_in_proportion_to_the_widths() {
        use Slot::*;
        // Eq. C.4: 0.3 s between the anchors, widths 0.1 and 0.2: one third, then two.
        let got = placed(&[Anchor(1.0), Free, Anchor(1.3)], &[0.1, 0.2]);
        assert_eq!(got.len(), 1);
        assert!(close(got[0].1, 1.1), "{got:?}");
        // Degenerate widths split evenly.
        let got = placed(&[Anchor(0.0), Free, Free, Anchor(0.9)], &[0.0, 0.0, 0.0]);
        assert!(close(got[0].1, 0.3) && close(got[1].1, 0.6), "{got:?}");
    }

    #[test]
    fn without_an_anchor_free_points_are_unplaced_and_waiting_ones_untouched() {
        use Slot::*;
        assert_eq!(
            placed(&[Free, Waiting, Free], &[0.1, 0.1]),
            [(0, None), (2, None)]
        );
        // A waiting point is no anchor, and is not placed either.
        let got = placed(&[Anchor(0.0), Waiting, Free], &[0.1, 0.1]);
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].0, 2);
        assert!(close(got[0].1, 0.2), "{got:?}");
    }
}
