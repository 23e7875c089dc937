//! What `egc learn`, its shards and `egc merge` tell of an experiment, as text: what is
//! being learned (before the runs start), and the results (after). The commands print
//! these; `egc evolve`'s own are [`crate::evolve`]'s.

use std::fmt::Display;
use std::path::{Path, PathBuf};

use crate::diag::count;
use crate::learn::{Learner, Optimizer};

use super::{Error, Experiment, Kind, Outcome, RunNo, Shard};

/// `text` as lines of at most `width` columns, each indented by two spaces, broken after
/// commas (a longer piece stays whole): for the headers `learn` and `evolve` print.
pub fn indented(text: &str, width: usize) -> String {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::from(" ");
    for piece in text.split_inclusive(", ") {
        if line.len() > 1 && line.len() + piece.trim_end().len() + 1 > width {
            lines.push(line.trim_end().to_string());
            line = String::from(" ");
        }
        line.push(' ');
        line.push_str(piece.trim_end());
    }
    lines.push(line);
    lines.join("\n")
}

/// The widest line of a header: it fits an 80-column terminal.
const WIDTH: usize = 80;

impl Kind {
    /// Where an experiment of this kind on `file` goes without `--out`:
    /// `<file stem>.learn` or `<file stem>.evolve`, in the current directory.
    pub fn default_dir(self, file: &Path) -> PathBuf {
        let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned());
        let ending = match self {
            Kind::Learn => "learn",
            Kind::Evolve => "evolve",
        };
        PathBuf::from(format!("{}.{ending}", stem.unwrap_or_else(|| "egc".into())))
    }

    /// On `--resume DIR FILE`: refuse a FILE that is not the one the experiment in
    /// `dir` was started on (`stored`, its copy there), each read as its copy says it.
    pub fn same_input(self, file: &Path, dir: &Path, stored: &str) -> Result<(), String> {
        if crate::input::read_copy(file, dir)? == stored {
            return Ok(());
        }
        let (what, does) = match self {
            Kind::Learn => ("experiment", "learns"),
            Kind::Evolve => ("evolution", "grows from"),
        };
        Err(format!(
            "`{}` differs from the file the {what} in `{}` {does}; resume without FILE, or start a new {what}",
            file.display(),
            dir.display()
        ))
    }
}

/// Before the lock is taken, which would leave `.lock` in a directory that is not ours:
/// refuse a directory that may not hold a new experiment of `kind`. One that holds an
/// experiment of its own kind passes here, and is refused under the lock (a busy one is
/// then said to be busy).
pub fn check_out_fresh(dir: &Path, kind: Kind) -> Result<(), Error> {
    match super::check_out(dir, kind, false) {
        Ok(()) | Err(Error::Exists { .. }) => Ok(()),
        Err(e) => Err(e),
    }
}

impl Experiment {
    /// What is being learned, and how, as `egc learn` says it before its runs start
    /// (`threads`: the workers').
    pub fn header(&self, learners: &[Learner], threads: usize) -> String {
        let (plan, per_run) = (self.plan(), self.evaluations_per_run(learners));
        let head = format!(
            "learning `{}` -> {}\n  {} x {} ({per_run} evaluations per run), {}, {}",
            plan.file,
            self.dir().display(),
            count(plan.runs, "run"),
            plan.budget,
            count(self.bounds().dimension(), "parameter"),
            count(threads, "thread"),
        );
        self.with_settings(head, learners)
    }

    /// The same for one shard (`--run-index`).
    pub fn shard_header(&self, shard: &Shard, threads: usize) -> String {
        let plan = self.plan();
        let learners = std::slice::from_ref(&shard.run);
        let run = shard.run.run();
        let head = format!(
            "learning `{}` -> {}\n  {} (`--run-index {run}`, seed {})\n  {} ({} evaluations), {}, {}",
            plan.file,
            self.dir().display(),
            RunNo {
                index: run,
                runs: plan.runs
            },
            shard.run.seed(),
            plan.budget,
            self.evaluations_per_run(learners),
            count(self.bounds().dimension(), "parameter"),
            count(threads, "thread"),
        );
        self.with_settings(head, learners)
    }

    /// `head`, then the optimiser's settings and any note on rounding.
    fn with_settings(&self, head: String, learners: &[Learner]) -> String {
        let mut text = format!(
            "{head}\n{}",
            indented(&format!("with {}", self.plan().optimizer_text()), WIDTH)
        );
        if let Some(note) = self.rounding_note(learners) {
            text.push('\n');
            text.push_str(&indented(&format!("note: {note}"), WIDTH));
        }
        text
    }

    /// What a shard that has spent its budget says ([`shard_done`]).
    pub fn shard_done(&self, shard: &Shard, wall_time_s: f64) -> String {
        let no = RunNo {
            index: shard.run.run(),
            runs: self.plan().runs,
        };
        let best = shard.run.optimizer().best().map(|(_, f)| f);
        shard_done(no, best, wall_time_s, self.dir())
    }
}

/// What a shard of either kind that has ended its run `no` in `dir` says: its best
/// objective, and what comes next.
pub fn shard_done(no: RunNo, best: Option<f64>, wall_time_s: f64, dir: &Path) -> String {
    format!(
        "{no} done in {wall_time_s:.1} s: best objective {}\n  once all {} are there, `egc merge {}` writes the results",
        crate::sim::fixed(best.unwrap_or(f64::NAN), 4),
        count(no.runs, "run"),
        dir.display()
    )
}

impl Outcome {
    /// What the command says when no candidate of any run got a score (exit 1), and why.
    pub fn failed(&self) -> Option<String> {
        let why = self.failure.as_ref()?;
        Some(format!("every candidate failed: {why}"))
    }

    /// The results just written into `dir`: the best objective and, on the lines after,
    /// the clean hops and the best run's warnings.
    pub fn results(&self, dir: &impl Display) -> String {
        let s = &self.summary;
        // A robot whose motions are not judged hops (a fixed arm, a tree) has no motion
        // told per run, and no verdict to count.
        let judged = s.runs.iter().any(|r| r.motion.is_some());
        let hops = match s.runs.len() {
            _ if !judged => String::new(),
            1 if s.clean_hops() == 1 => "\nthe best motion is a clean hop".to_string(),
            1 => "\nthe best motion is not a clean hop (`egc simulate` says why)".to_string(),
            n => format!(
                "\nclean hops: {} of the {n} runs' best motions (`egc simulate` says why for each)",
                s.clean_hops()
            ),
        };
        let mut text = format!(
            "best objective {}; results in `{dir}`{hops}",
            crate::sim::fixed(s.best_fitness.unwrap_or(f64::NAN), 4),
        );
        for d in &self.best_warnings {
            text.push_str(&format!(
                "\nthe best candidate's run: warning[{}] at {:.3} s: `{}`: {}",
                d.code, d.time, d.subject, d.message
            ));
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indented_lines_fit_and_keep_every_word() {
        let text =
            "with mgg-spx (population 20, 8 children, 11 parents, mutation 0.01 per individual)";
        let out = indented(text, 60);
        assert!(
            out.lines().all(|l| l.len() <= 60 && l.starts_with("  ")),
            "{out}"
        );
        assert_eq!(
            out.split_whitespace().collect::<Vec<_>>(),
            text.split_whitespace().collect::<Vec<_>>()
        );
        assert_eq!(indented("with cma-es", 80), "  with cma-es");
    }

    #[test]
    fn default_directories_are_named_after_the_file() {
        let file = Path::new("robots/hop.egraph");
        assert_eq!(Kind::Learn.default_dir(file), PathBuf::from("hop.learn"));
        assert_eq!(Kind::Evolve.default_dir(file), PathBuf::from("hop.evolve"));
        assert_eq!(
            Kind::Learn.default_dir(Path::new("/")),
            PathBuf::from("egc.learn")
        );
    }
}
