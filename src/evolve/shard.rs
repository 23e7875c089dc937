//! One run of an evolution grown on its own (`egc evolve --run-index`), and the merge of
//! the runs grown so: the directory is laid out, shared, locked and merged by the code
//! that does it for `egc learn`'s shards ([`experiment::join_shard`],
//! [`experiment::merge_runs`]); what is the evolution's own is its runs.
//!
//! A run depends only on the plan and its index (its seed is the one it has among all
//! runs) and writes only its own files, so the runs of one evolution grown as shards
//! are those of a single `egc evolve`, and so are the results merged from them.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use crate::experiment::{self, Error, Merged, RunNo};

use super::{Evolution, EvolveOutcome, Halt, Observer, Run};

/// A shard that has joined its evolution's directory, holding its locks.
pub type EvolveShard = experiment::Shard<Run>;

impl EvolveShard {
    /// The run as people count them.
    pub fn no(&self, evolution: &Evolution) -> RunNo {
        RunNo {
            index: self.run.state.run,
            runs: evolution.plan.learn.runs,
        }
    }
}

impl Evolution {
    /// Join the directory as the shard of run `run`: lay out the shared files or check
    /// them, and take the run, as a shard of `egc learn` does.
    pub fn join(&mut self, run: usize) -> Result<EvolveShard, Error> {
        let joined = experiment::join_shard(&self.dir, &self.source, &mut self.plan, run)?;
        let run = self.run_of(run)?;
        Ok(EvolveShard {
            already_there: run.state.finished,
            run,
            joined,
        })
    }

    /// Grow the shard's run until it ends or `stop` is set, on `pool`, and record the
    /// time it took; returns the time all shards of the run have spent.
    pub fn run_shard(
        &self,
        shard: &mut EvolveShard,
        pool: &rayon::ThreadPool,
        stop: &AtomicBool,
        observer: &dyn Observer,
    ) -> Result<f64, Error> {
        let started = Instant::now();
        // No other run to fail and stop this one.
        let others = AtomicBool::new(false);
        let run = &mut shard.run;
        pool.install(|| run.advance(&self.plan, &self.source, &Halt(stop, &others), observer))?;
        if run.state.finished {
            // The observer hears of this run alone: the first of one.
            let best = run.best().and_then(|s| s.best_fitness);
            observer.run_finished(run.state.run, best, 1, 1);
        }
        observer.runs_ended();
        shard
            .joined
            .record_time(&self.dir, started, pool.current_num_threads())
    }

    /// Write the results of every run, if all have ended ([`experiment::merge_runs`]).
    pub fn merge(&self) -> Result<Merged<EvolveOutcome>, Error> {
        experiment::merge_runs(
            &self.dir,
            self.plan.learn.runs,
            |run| Run::finished(self, run),
            |runs, wall_time_s, jobs| self.write_results(runs, wall_time_s, jobs),
        )
    }

    /// What a shard says before its run starts (`threads`: the workers').
    pub fn shard_header(&self, shard: &EvolveShard, threads: usize) -> String {
        let run = shard.run.state.run;
        let what = format!(
            "{} (`--run-index {run}`, seed {})\n  {} evaluations",
            shard.no(self),
            shard.run.state.seed,
            self.plan.total(),
        );
        self.header_of(&what, threads)
    }

    /// What a shard whose run has ended says: its best objective, and what comes next.
    pub fn shard_done(&self, shard: &EvolveShard, wall_time_s: f64) -> String {
        let best = shard.run.best().and_then(|s| s.best_fitness);
        experiment::shard_done(shard.no(self), best, wall_time_s, &self.dir)
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Asked, Plan};
    use crate::experiment::plan_differences;

    fn plan(asked: &Asked, file: &str) -> Plan {
        let source = std::fs::read_to_string("examples/thesis/hop.egraph").expect("the example");
        let program = crate::check::check_source(&source)
            .program
            .expect("the example checks");
        Plan::new(asked, &program, file, &mut Vec::new()).expect("a plan")
    }

    #[test]
    fn shards_compare_an_evolutions_settings_but_not_its_files_name() {
        let names = ["there", "here"];
        let a = plan(&Asked::default(), "hop.egraph");
        // The file's name is the inner plan's: shards on other machines spell it so.
        let moved = plan(&Asked::default(), "/elsewhere/hop.egraph");
        assert!(plan_differences(&a, &moved, names).is_empty());
        let other = Asked {
            structures: Some(4),
            seed: Some(2),
            ..Asked::default()
        };
        assert_eq!(
            plan_differences(&a, &plan(&other, "hop.egraph"), names),
            [
                "`learn.settings.seed` is 1 there, 2 here",
                "`structures` is 3 there, 4 here",
            ]
        );
    }
}
