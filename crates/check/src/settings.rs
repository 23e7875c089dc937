//! Every setting a file can give, declared once: the world's keys (for any robot, the
//! hopper's own and a MuJoCo world's) are the simulator's ([`egc_sim::settings`], whose
//! needs its validation checks), the `learn` block's are here.
//!
//! The checker's key lists, its "did you mean" and the bounds of the world's numbers
//! read these tables; so do the language server's completion and hover; and the tables
//! of docs/language.md are these, rendered by [`markdown`] (a test holds them equal).

use egc_sim::settings::other;
pub use egc_sim::settings::{HOPPER, MUJOCO, Need, Setting, WORLD, find, need, of};

/// The `learn` block's keys; each meaning ends with its default in brackets where it
/// has one.
pub const LEARN: &[Setting] = &[
    other(
        "population",
        "integer <= 100,000",
        "",
        "population size N_group (thesis: 20)",
    ),
    other(
        "children",
        "integer <= 100,000",
        "",
        "children per generation N_child (8)",
    ),
    other(
        "parents",
        "integer",
        "",
        "parents per generation N_parent (11)",
    ),
    other(
        "mutation",
        "real in [0, 1]",
        "",
        "mutation probability (0.01)",
    ),
    other(
        "generations",
        "integer <= 10,000,000",
        "",
        "generations per run (400)",
    ),
    other(
        "evaluations",
        "integer <= 1,000,000,000",
        "",
        "evaluation budget per run (instead of generations; not below one `population` or \
         `lambda`)",
    ),
    other("runs", "integer <= 10,000", "", "independent runs (15)"),
    other(
        "seed",
        "integer",
        "",
        "master seed; per-run seeds derive from it",
    ),
    other(
        "optimizer",
        "`mgg-spx`, `cmaes`, `sep-cmaes`, `random`",
        "",
        "the optimiser",
    ),
    other(
        "init_spread",
        "real",
        "",
        "spread of the initial population around INIT, as a fraction of each range",
    ),
    other(
        "mutation_mode",
        "`individual`, `gene`",
        "",
        "redraw the whole child, or single genes",
    ),
    other(
        "missed_objective",
        "`end`, `fail`",
        "",
        "what a candidate whose objective event never occurs is worth: `end` reads the \
         objective at the time limit (as `simulate` does), `fail` ranks it below every \
         candidate whose event occurred. Part of the task: \"reach the apex\" is a \
         requirement, not a preference. `--missed-objective` overrides it",
    ),
    other(
        "lambda",
        "integer in [2, 100,000]",
        "",
        "CMA-ES samples per generation (4 + 3 ln n for n parameters)",
    ),
    other(
        "sigma0",
        "real in (0, 1]",
        "",
        "CMA-ES initial step size, as a fraction of each range (`init_spread`)",
    ),
    other(
        "restart_every",
        "integer <= 1,000,000,000",
        "",
        "CMA-ES restarts: after every this many evaluations the search starts again from \
         the initial distribution, keeping the best so far, so that a run is the best of \
         several independent searches (never)",
    ),
    other(
        "worlds",
        "integer in [1, 10,000]",
        "",
        "worlds each candidate is scored on, drawn from the world block's spreads ([Worlds \
         that vary](#worlds-that-vary-key--value---spread)), or for a MuJoCo world as many \
         reset-noise draws ([MuJoCo worlds](#world-name-from-modelxml--key--value---mujoco-worlds)); \
         1: the file's own world (1)",
    ),
    other(
        "score",
        "`mean`, `worst`",
        "",
        "how a candidate's scores on its worlds make its fitness (`mean`)",
    ),
];

/// `table` as docs/language.md shows it: a markdown table, with a default column
/// unless the table has no defaults.
pub fn markdown(table: &[Setting]) -> String {
    let defaults = table.iter().any(|s| !s.default.is_empty());
    let mut out = if defaults {
        "| key | value | default | meaning |\n|---|---|---|---|\n".to_string()
    } else {
        "| key | value | meaning |\n|---|---|---|\n".to_string()
    };
    for s in table {
        if defaults {
            out += &format!(
                "| `{}` | {} | {} | {} |\n",
                s.key, s.value, s.default, s.meaning
            );
        } else {
            out += &format!("| `{}` | {} | {} |\n", s.key, s.value, s.meaning);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_unique_in_each_table() {
        for table in [WORLD, HOPPER, MUJOCO, LEARN] {
            let mut keys: Vec<&str> = table.iter().map(|s| s.key).collect();
            keys.sort();
            let n = keys.len();
            keys.dedup();
            assert_eq!(keys.len(), n);
        }
    }
}
