//! The progress display of `egc learn` and `egc evolve`: what the runs have done so
//! far ([`Board`]), drawn as a few lines ([`Board::lines`]) on a terminal's stderr, or
//! as a line at every tenth of the work in a log.
//!
//! Drawing is a pure function of the board, so what a person sees (widths, run
//! numbers, counts) is tested without a terminal; the terminal side (redrawing in
//! place, lines printed above the display) is indicatif's.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::evolve::{self, Status, Structure};
use crate::experiment::{self, RunNo};
use crate::learn::{GenerationReport, Learner, Optimizer};

/// The widest line the display draws: it fits an 80-column terminal.
pub(crate) const WIDTH: usize = 80;

/// Runs drawn one line each; more active runs than this are summed up in one line.
const RUN_LINES: usize = 8;

/// A run under way, as last heard of.
#[derive(Clone, Debug, PartialEq)]
struct Active {
    /// Its latest generation, where the search counts them.
    generation: Option<usize>,
    evaluations: usize,
    best: Option<f64>,
}

/// What the runs have done so far: the display's whole state.
#[derive(Clone, Debug, PartialEq)]
pub struct Board {
    /// Runs of the search, for their numbers.
    runs: usize,
    /// Evaluations one run makes in all.
    per_run: usize,
    /// The runs this display watches (all, or a shard's one), by index: the
    /// evaluations each made before this session (`--resume`).
    earlier: BTreeMap<usize, usize>,
    /// Evaluations made by the watched runs, those of earlier sessions included.
    done: usize,
    /// Of those, made before this session: the rate (and so the ETA) is this session's.
    resumed: usize,
    finished: usize,
    best: Option<f64>,
    /// Runs that have made a generation in this session and not finished, by index.
    active: BTreeMap<usize, Active>,
    elapsed: Duration,
}

impl Board {
    /// A display of the runs `earlier` lists, by index with the evaluations each made
    /// before, of a search of `runs` runs of `per_run` evaluations each; `finished` of
    /// them ended before this session.
    pub fn new(
        runs: usize,
        per_run: usize,
        earlier: impl IntoIterator<Item = (usize, usize)>,
        finished: usize,
    ) -> Self {
        let earlier: BTreeMap<usize, usize> = earlier.into_iter().collect();
        let done = earlier.values().sum();
        Board {
            runs,
            per_run,
            earlier,
            done,
            resumed: done,
            finished,
            best: None,
            active: BTreeMap::new(),
            elapsed: Duration::ZERO,
        }
    }

    /// A display of an experiment's `learners` (all its runs, or a shard's one), as far
    /// as each has come.
    pub fn of_learners(exp: &experiment::Experiment, learners: &[Learner]) -> Self {
        let plan = exp.plan();
        let earlier = learners
            .iter()
            .map(|l| (l.run(), l.optimizer().evaluations()));
        let finished = learners
            .iter()
            .filter(|l| !l.has_budget(plan.budget))
            .count();
        Board::new(
            plan.runs,
            exp.evaluations_per_run(learners),
            earlier,
            finished,
        )
    }

    /// A display of an evolution's `runs`, as far as each has come.
    pub fn of_evolution(plan: &evolve::Plan, runs: &[evolve::Run]) -> Self {
        let earlier = runs.iter().map(|r| (r.state.run, r.evaluations()));
        let finished = runs.iter().filter(|r| r.state.finished).count();
        Board::new(plan.learn.runs, plan.total(), earlier, finished)
    }

    fn total(&self) -> usize {
        self.earlier.len() * self.per_run
    }

    /// How many runs this display watches.
    fn watched(&self) -> usize {
        self.earlier.len()
    }

    /// Run `run` has made `evaluations` more (in its generation `generation`, where
    /// its search counts them); `best` is its best so far.
    pub(crate) fn advance(
        &mut self,
        run: usize,
        generation: Option<usize>,
        evaluations: usize,
        best: Option<f64>,
    ) {
        self.done += evaluations;
        let best = best.filter(|b| b.is_finite());
        if let Some(b) = best {
            self.best = Some(self.best.map_or(b, |a| a.max(b)));
        }
        let earlier = self.earlier.get(&run).copied().unwrap_or(0);
        let a = self.active.entry(run).or_insert(Active {
            generation: None,
            evaluations: earlier,
            best: None,
        });
        a.generation = generation.or(a.generation);
        a.evaluations += evaluations;
        a.best = best.or(a.best);
    }

    /// Run `run` has ended: the `finished`-th of all runs.
    pub fn finish(&mut self, run: usize, finished: usize) {
        self.active.remove(&run);
        self.finished = finished;
    }

    pub fn set_elapsed(&mut self, elapsed: Duration) {
        self.elapsed = elapsed;
    }

    /// The display: the whole work's bar, runs and time, its evaluations and best, then
    /// the runs under way in run order (a run keeps its line until it ends, so nothing
    /// alternates between runs), each line at most `width` characters.
    pub fn lines(&self, width: usize) -> Vec<String> {
        const BAR: usize = 20;
        let total = self.total();
        let fraction = |done: usize, of: usize| match of {
            0 => 0.0,
            t => (done as f64 / t as f64).min(1.0),
        };
        let whole = fraction(self.done, total);
        let filled = (whole * BAR as f64).round() as usize;
        let mut lines = vec![
            format!(
                "[{}{}] {:>3}%  {}/{} runs done  {}  ETA {}",
                "=".repeat(filled),
                " ".repeat(BAR - filled),
                percent(whole),
                self.finished,
                self.watched(),
                clock(self.elapsed),
                self.eta().map_or("-".into(), clock),
            ),
            format!(
                "{}/{total} evaluations, best so far {}",
                self.done,
                score(self.best)
            ),
        ];
        for (&index, a) in self.active.iter().take(RUN_LINES) {
            let run = RunNo {
                index,
                runs: self.runs,
            };
            let generation = a
                .generation
                .map_or(String::new(), |g| format!("gen {g:<8}  "));
            lines.push(format!(
                "  {:<15}  {:>3}%  {generation}best {}",
                run.to_string(),
                percent(fraction(a.evaluations, self.per_run)),
                score(a.best)
            ));
        }
        if self.active.len() > RUN_LINES {
            lines.push(format!(
                "  and {} more runs under way",
                self.active.len() - RUN_LINES
            ));
        }
        lines.into_iter().map(|l| fit(l, width)).collect()
    }

    /// Time left at this session's rate, once it has one.
    fn eta(&self) -> Option<Duration> {
        let made = self.done.saturating_sub(self.resumed);
        let left = self.total().saturating_sub(self.done);
        (made > 0 && self.elapsed > Duration::ZERO)
            .then(|| self.elapsed.mul_f64(left as f64 / made as f64))
    }
}

/// A best value in at most 13 characters, whatever its size.
fn score(best: Option<f64>) -> String {
    match best {
        None => "-".into(),
        Some(b) if b.abs() < 1e7 => format!("{b:.4}"),
        Some(b) => format!("{b:.4e}"),
    }
}

/// Whole percent, never 100 before the end.
fn percent(fraction: f64) -> u32 {
    (fraction * 100.0).floor() as u32
}

/// `h:mm:ss`, or `m:ss` under an hour.
fn clock(d: Duration) -> String {
    let s = d.as_secs();
    match s / 3600 {
        0 => format!("{}:{:02}", s / 60, s % 60),
        h => format!("{h}:{:02}:{:02}", s / 60 % 60, s % 60),
    }
}

/// `line` cut to `width` characters, its end marked when cut.
fn fit(line: String, width: usize) -> String {
    if line.chars().count() <= width {
        return line;
    }
    let mut cut: String = line.chars().take(width.saturating_sub(1)).collect();
    cut.push('…');
    cut
}

/// Where the progress goes.
enum Shown {
    /// Redrawn in place on a terminal.
    Live(indicatif::ProgressBar),
    /// A line at every tenth of the work (stderr is a file or a pipe).
    Log {
        next_tenth: usize,
    },
    Quiet,
}

/// The display itself: the board, and where it is drawn. Runs go on in parallel, so
/// every method takes `&self`.
pub struct Progress {
    shown: Mutex<Shown>,
    board: Mutex<Board>,
    started: Instant,
}

impl Progress {
    /// Nothing is drawn until the first generation, so the lines printed before the
    /// runs start (what is being learned) stay above the display.
    pub fn new(quiet: bool, board: Board) -> Self {
        let shown = match (quiet, std::io::stderr().is_terminal()) {
            (true, _) => Shown::Quiet,
            (false, true) => {
                let style =
                    indicatif::ProgressStyle::with_template("{msg}").expect("a valid template");
                let bar = indicatif::ProgressBar::hidden().with_style(style);
                Shown::Live(bar)
            }
            (false, false) => Shown::Log {
                next_tenth: board.done * 10 / board.total().max(1) + 1,
            },
        };
        Progress {
            shown: Mutex::new(shown),
            board: Mutex::new(board),
            started: Instant::now(),
        }
    }

    /// A generation of run `run`, as [`Board::advance`].
    pub(crate) fn advance(
        &self,
        run: usize,
        generation: Option<usize>,
        evaluations: usize,
        best: Option<f64>,
    ) {
        let mut board = self.board.lock().expect("no panics while holding it");
        board.advance(run, generation, evaluations, best);
        board.set_elapsed(self.started.elapsed());
        let mut shown = self.shown.lock().expect("no panics while holding it");
        match &mut *shown {
            Shown::Live(bar) => {
                if bar.is_hidden() {
                    bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                }
                bar.set_message(board.lines(WIDTH).join("\n"));
            }
            Shown::Log { next_tenth } => {
                let total = board.total();
                let tenth = board.done * 10 / total.max(1);
                if tenth >= *next_tenth {
                    *next_tenth = tenth + 1;
                    eprintln!(
                        "{:>3}% ({}/{total} evaluations), best so far {}",
                        tenth * 10,
                        board.done,
                        score(board.best)
                    );
                }
            }
            Shown::Quiet => {}
        }
    }

    /// Runs of the search, for their numbers.
    pub fn runs(&self) -> usize {
        self.board.lock().expect("no panics while holding it").runs
    }

    /// A line above the display (or in the log).
    pub fn say(&self, line: &str) {
        match &*self.shown.lock().expect("no panics while holding it") {
            Shown::Live(bar) if !bar.is_hidden() => bar.println(line),
            Shown::Live(_) | Shown::Log { .. } => eprintln!("{line}"),
            Shown::Quiet => {}
        }
    }

    /// Run `run` has ended with `best`, the `finished`-th of all runs.
    pub fn finish(&self, run: usize, best: Option<f64>, finished: usize) {
        let (runs, watched) = {
            let mut board = self.board.lock().expect("no panics while holding it");
            board.finish(run, finished);
            (board.runs, board.watched())
        };
        self.say(&format!(
            "{} finished ({finished} of {watched} done): best {}",
            RunNo { index: run, runs },
            score(best.filter(|b| b.is_finite()))
        ));
    }

    /// The runs have stopped: the display leaves the screen.
    pub fn end(&self) {
        if let Shown::Live(bar) = &*self.shown.lock().expect("no panics while holding it") {
            bar.finish_and_clear();
        }
    }
}

/// The progress display watches the experiment's runs.
impl experiment::Observer for Progress {
    fn generation(&self, report: &GenerationReport) {
        let best = Some(report.best);
        self.advance(
            report.run,
            Some(report.generation),
            report.candidates.len(),
            best,
        );
    }

    fn run_finished(&self, learner: &Learner, finished: usize, _runs: usize) {
        let best = learner.optimizer().best().map(|(_, f)| f);
        self.finish(learner.run(), best, finished);
    }

    fn runs_ended(&self) {
        self.end();
    }
}

/// The progress display watches the evolution's runs.
impl evolve::Observer for Progress {
    fn generation(&self, run: usize, evaluations: usize, best: Option<f64>) {
        self.advance(run, None, evaluations, best);
    }

    fn structure_done(&self, run: usize, s: &Structure) {
        let what = s
            .mutation
            .as_ref()
            .map_or("the given graph".to_string(), |m| m.describe());
        let runs = self.runs();
        let no = RunNo { index: run, runs };
        let line = match s.status {
            Status::Rejected => format!(
                "{no} structure {}: {what}: rejected ({})",
                s.id,
                s.rejection.as_deref().unwrap_or("")
            ),
            _ => format!(
                "{no} structure {}: {what}: best {}",
                s.id,
                crate::sim::fixed(s.best_fitness.unwrap_or(f64::NAN), 4)
            ),
        };
        self.say(&line);
    }

    fn run_finished(&self, run: usize, best: Option<f64>, finished: usize, _runs: usize) {
        self.finish(run, best, finished);
    }

    fn runs_ended(&self) {
        self.end();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every line fits, and none had to be cut to fit.
    fn fits(lines: &[String]) {
        for l in lines {
            assert!(l.chars().count() <= WIDTH, "wider than {WIDTH}: {l}");
            assert!(!l.ends_with('…'), "cut: {l}");
        }
    }

    #[test]
    fn two_parallel_runs_keep_their_lines_in_run_order() {
        let mut b = Board::new(15, 3220, (0..15).map(|r| (r, 0)), 0);
        b.advance(1, Some(0), 20, Some(-0.5));
        b.advance(0, Some(0), 20, Some(0.25));
        let first = b.lines(WIDTH);
        b.advance(1, Some(1), 8, Some(0.75));
        b.set_elapsed(Duration::from_secs(75));
        let second = b.lines(WIDTH);
        fits(&first);
        fits(&second);
        assert_eq!(first.len(), 4, "{first:#?}");
        assert_eq!(first[2], second[2], "run 1 did not change: {second:#?}");
        assert_eq!(
            second,
            [
                "[                    ]   0%  0/15 runs done  1:15  ETA 20:56:33",
                "48/48300 evaluations, best so far 0.7500",
                "  run 1/15           0%  gen 0         best 0.2500",
                "  run 2/15           0%  gen 1         best 0.7500",
            ]
        );
    }

    #[test]
    fn a_finished_run_leaves_the_display() {
        let mut b = Board::new(2, 100, [(0, 0), (1, 0)], 0);
        b.advance(0, None, 100, Some(1.0));
        b.advance(1, None, 50, None);
        b.finish(0, 1);
        assert_eq!(
            b.lines(WIDTH),
            [
                "[===============     ]  75%  1/2 runs done  0:00  ETA -",
                "150/200 evaluations, best so far 1.0000",
                "  run 2/2           50%  best -",
            ]
        );
    }

    #[test]
    fn a_resumed_experiment_counts_what_was_done_before_once() {
        // Two runs: the first finished before, the second half done.
        let mut b = Board::new(2, 100, [(0, 100), (1, 50)], 1);
        let before = b.lines(WIDTH);
        assert_eq!(
            before,
            [
                "[===============     ]  75%  1/2 runs done  0:00  ETA -",
                "150/200 evaluations, best so far -",
            ]
        );
        b.advance(1, Some(3), 10, Some(2.0));
        b.set_elapsed(Duration::from_secs(10));
        // 10 evaluations in 10 s in this session, 40 left.
        assert_eq!(
            b.lines(WIDTH),
            [
                "[================    ]  80%  1/2 runs done  0:10  ETA 0:40",
                "160/200 evaluations, best so far 2.0000",
                "  run 2/2           60%  gen 3         best 2.0000",
            ]
        );
        b.advance(1, Some(4), 40, Some(2.0));
        b.finish(1, 2);
        assert!(b.lines(WIDTH)[0].contains(" 100%  2/2 runs done "));
    }

    #[test]
    fn every_line_fits_80_columns_at_the_largest_counts() {
        let most = |s| crate::learn::most(s).expect("a bounded setting");
        let (runs, per_run) = (most("runs"), most("evaluations"));
        let mut b = Board::new(runs, per_run, (0..runs).map(|r| (r, 0)), runs - 1);
        for r in 0..RUN_LINES + 3 {
            b.advance(r, Some(most("generations")), per_run, Some(-1.234_567e300));
        }
        b.advance(RUN_LINES, None, 0, Some(-9_999_999.999));
        b.set_elapsed(Duration::from_secs(999 * 3600));
        let lines = b.lines(WIDTH);
        fits(&lines);
        assert_eq!(lines.len(), 2 + RUN_LINES + 1, "{lines:#?}");
        assert_eq!(
            lines[2],
            "  run 1/10000      100%  gen 10000000  best -1.2346e300"
        );
        assert_eq!(lines.last().unwrap(), "  and 3 more runs under way");
        assert!(fit("x".repeat(81), WIDTH).chars().count() == WIDTH);
    }

    #[test]
    fn a_shard_counts_its_one_run_under_its_number() {
        let mut b = Board::new(15, 100, [(4, 30)], 0);
        b.advance(4, Some(2), 10, Some(1.5));
        assert_eq!(
            b.lines(WIDTH),
            [
                "[========            ]  40%  0/1 runs done  0:00  ETA -",
                "40/100 evaluations, best so far 1.5000",
                "  run 5/15          40%  gen 2         best 1.5000",
            ]
        );
    }
}
