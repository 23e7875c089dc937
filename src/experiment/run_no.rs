//! How people count runs: from 1, out of all (`run 3/15`); indexes (file names,
//! `--run-index`, `summary.json`) count from 0.

/// A run as people count them: `run 3/15` is the third of fifteen, index 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunNo {
    pub index: usize,
    pub runs: usize,
}

impl std::fmt::Display for RunNo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Widened: an index read from a damaged file may be usize::MAX.
        write!(f, "run {}/{}", self.index as u128 + 1, self.runs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_counted_from_one() {
        assert_eq!(RunNo { index: 2, runs: 15 }.to_string(), "run 3/15");
    }
}
