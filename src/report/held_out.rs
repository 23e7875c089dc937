//! What `egc simulate --worlds M` says of a file's held-out worlds
//! ([`crate::experiment::worlds::held_out`]): the share that gave the clean hops asked
//! for, or, in a MuJoCo world, whose measure is its return, the objective over them.

use std::path::Path;

use crate::experiment::worlds::WorldOutcome;

/// What was asked of the held-out worlds.
pub struct Asked<'a> {
    /// The file, as the summary names it.
    pub shown: &'a Path,
    pub seed: u64,
    /// Clean hops in a row a world needs to succeed.
    pub hops: usize,
}

fn succeeded(outcomes: &[WorldOutcome]) -> usize {
    outcomes.iter().filter(|o| o.succeeded).count()
}

/// The outcomes as JSON (`--format json`).
pub fn json(asked: &Asked, outcomes: &[WorldOutcome]) -> serde_json::Value {
    let succeeded = succeeded(outcomes);
    serde_json::json!({
        "worlds": outcomes.len(),
        "seed": asked.seed,
        "hops": asked.hops,
        "succeeded": succeeded,
        "share": succeeded as f64 / outcomes.len() as f64,
        "outcomes": outcomes,
    })
}

/// The share of worlds that succeeded, the spread of their clean hops in a row and the
/// worlds that did not, for people; `outcomes` is not empty.
pub fn hops(asked: &Asked, outcomes: &[WorldOutcome]) -> String {
    let (succeeded, count) = (succeeded(outcomes), outcomes.len());
    let hop_word = if asked.hops == 1 { "hop" } else { "hops" };
    let mut text = format!(
        "{}: {succeeded} of {count} held-out worlds (seed {}) gave at least {} clean {hop_word} in a row ({:.0}%)\n",
        asked.shown.display(),
        asked.seed,
        asked.hops,
        100.0 * succeeded as f64 / count as f64
    );
    let mut hops: Vec<usize> = outcomes.iter().map(|o| o.hops_in_a_row).collect();
    hops.sort_unstable();
    text.push_str(&format!(
        "  clean hops in a row: least {}, median {}, most {}\n",
        hops[0],
        hops[hops.len() / 2],
        hops[hops.len() - 1]
    ));
    let failed: Vec<String> = outcomes
        .iter()
        .filter(|o| !o.succeeded)
        .map(|o| format!("{} ({})", o.world, o.hops_in_a_row))
        .collect();
    if !failed.is_empty() {
        text.push_str(&format!(
            "  worlds that did not (hops in a row): {}\n",
            failed.join(", ")
        ));
    }
    text
}

/// The objective over held-out worlds: every world's, their mean and spread.
pub fn objectives(asked: &Asked, outcomes: &[WorldOutcome]) -> String {
    let values: Vec<f64> = outcomes.iter().filter_map(|o| o.objective).collect();
    let each: Vec<String> = outcomes
        .iter()
        .map(|o| match o.objective {
            Some(v) => format!("{v:.1}"),
            None => "diverged".to_string(),
        })
        .collect();
    let head = format!(
        "{}: the objective over {} held-out worlds (seed {})",
        asked.shown.display(),
        outcomes.len(),
        asked.seed
    );
    if values.is_empty() {
        return format!("{head}: none gave one\n  each: {}\n", each.join(", "));
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let least = values.iter().copied().fold(f64::INFINITY, f64::min);
    let most = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!(
        "{head}: mean {mean:.1}, standard deviation {sd:.1}, least {least:.1}, most {most:.1}\n  each: {}\n",
        each.join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn world(world: usize, objective: Option<f64>, hops_in_a_row: usize) -> WorldOutcome {
        WorldOutcome {
            world,
            objective,
            hops_in_a_row,
            succeeded: hops_in_a_row >= 2,
        }
    }

    #[test]
    fn hops_name_the_worlds_that_did_not_succeed() {
        let asked = Asked {
            shown: Path::new("f.egraph"),
            seed: 3,
            hops: 2,
        };
        let outcomes = [world(0, None, 3), world(1, None, 0), world(2, None, 1)];
        assert_eq!(
            hops(&asked, &outcomes),
            "f.egraph: 1 of 3 held-out worlds (seed 3) gave at least 2 clean hops in a row (33%)\n  \
             clean hops in a row: least 0, median 1, most 3\n  \
             worlds that did not (hops in a row): 1 (0), 2 (1)\n"
        );
    }

    #[test]
    fn objectives_leave_diverged_worlds_out_of_the_mean() {
        let asked = Asked {
            shown: Path::new("f.egraph"),
            seed: 1,
            hops: 1,
        };
        let outcomes = [
            world(0, Some(1.0), 0),
            world(1, None, 0),
            world(2, Some(3.0), 0),
        ];
        assert_eq!(
            objectives(&asked, &outcomes),
            "f.egraph: the objective over 3 held-out worlds (seed 1): mean 2.0, standard deviation 1.0, least 1.0, most 3.0\n  \
             each: 1.0, diverged, 3.0\n"
        );
        assert_eq!(
            objectives(&asked, &[world(0, None, 0)]),
            "f.egraph: the objective over 1 held-out worlds (seed 1): none gave one\n  each: diverged\n"
        );
    }
}
