//! `egc simulate`: one execution of a checked file in its world (the built-in one, or
//! MuJoCo's).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::exec::episode::{EpisodeOptions, Sample, StopReason, run_episode_with};
use crate::graph::Program;
use crate::report::kept::Kept;
use crate::report::{self, summary};
use crate::sim::motion::MotionReader;

use crate::experiment::{ParamsFile, worlds};

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The `.egraph` file to run (`-`: standard input).
    pub file: PathBuf,
    /// Values for the `learn` parameters, as `egc learn` writes them
    /// (`best.params.json`); without it every parameter takes its initial value.
    #[arg(long, value_name = "P")]
    pub params: Option<PathBuf>,
    /// Write the trajectory as CSV: one row per step (state at `t`, port outputs).
    #[arg(short = 'o', long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// Write a film strip of the motion and a plot of the port torques as SVG.
    #[arg(long, value_name = "SVG")]
    pub svg: Option<PathBuf>,
    /// Write a page that plays the motion: one self-contained HTML file, with a time
    /// slider, the events and the port torques; `FILE.html#t=1.25` opens it at 1.25 s.
    #[arg(long, value_name = "HTML")]
    pub html: Option<PathBuf>,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = SimFormat::Human)]
    pub format: SimFormat,
    /// Override the world's time limit [s].
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
    /// Instead of the file's own world, run M held-out worlds drawn from its spreads
    /// (`drop_height = 2.4 +/- 0.3;`) and report the share that succeed (`--hops`).
    /// Learning never sees these worlds, whatever its seed.
    #[arg(long, value_name = "M", conflicts_with_all = ["out", "svg", "html"])]
    pub worlds: Option<usize>,
    /// The seed of the held-out worlds (with `--worlds`, default 1), or of a MuJoCo
    /// world's reset noise (overriding its `seed` setting).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// A held-out world succeeds with at least N clean hops in a row, each landed on
    /// the foot alone (as the motion report counts them).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "worlds")]
    pub hops: usize,
    /// Worker threads for `--worlds` [default: all cores]. Results do not depend on it.
    #[arg(long, short = 'j', value_name = "N", requires = "worlds")]
    pub jobs: Option<usize>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimFormat {
    Human,
    Json,
}

/// Run the command: exit 0 on a completed run, 1 if the file has errors or the
/// simulation diverged, 2 on usage or I/O errors.
pub fn run(args: &SimulateArgs) -> ExitCode {
    let (mut program, checked) = match super::load_program(&args.file) {
        Ok((program, checked, _)) => (program, checked),
        Err(code) => return ExitCode::from(code),
    };
    let outputs: Vec<(&str, &Path)> = [("--out", &args.out), ("--svg", &args.svg)]
        .into_iter()
        .chain([("--html", &args.html)])
        .filter_map(|(flag, p)| p.as_deref().map(|p| (flag, p)))
        .collect();
    let robots: Vec<PathBuf> = checked
        .imports
        .iter()
        .map(|i| PathBuf::from(&i.name))
        .collect();
    let stdin = args.file.as_os_str() == "-";
    let inputs: Vec<&Path> = (!stdin)
        .then_some(args.file.as_path())
        .into_iter()
        .chain(args.params.as_deref())
        .chain(robots.iter().map(PathBuf::as_path))
        .collect();
    let shown = match stdin {
        true => Path::new("<stdin>"),
        false => args.file.as_path(),
    };
    if let Err(msg) = super::common::check_outputs(&outputs, &inputs) {
        eprintln!("error: {msg}");
        return ExitCode::from(2);
    }
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            eprintln!("error: `--duration` must be a positive number of seconds");
            return ExitCode::from(2);
        }
        program.world.duration = d;
    }
    if let (Some(seed), None) = (args.seed, args.worlds) {
        let Some(mj) = &mut program.world.mujoco else {
            eprintln!(
                "error: `--seed` draws a MuJoCo world's reset noise, or with `--worlds` the held-out worlds, and this is neither"
            );
            return ExitCode::from(2);
        };
        std::sync::Arc::make_mut(mj).seed = seed;
    }
    let params = match &args.params {
        None => program.graph.initial_params(),
        Some(p) => match read_params(p, &program) {
            Ok(v) => v,
            Err(msg) => {
                eprintln!("error: {msg}");
                return ExitCode::from(2);
            }
        },
    };
    if let Some(count) = args.worlds {
        return held_out(args, shown, &program, &params, count);
    }
    // Nothing holds the run whole: the table is streamed to its file, the motion read
    // step by step, and the pictures get the steps `Kept` keeps (all of a run that
    // fits, so its pictures are those of every step).
    let options = EpisodeOptions {
        record: false,
        stop_at_objective: false,
    };
    let cannot_write = |path: &Path, e: std::io::Error| {
        eprintln!("error: cannot write `{}`: {e}", path.display());
        ExitCode::from(2)
    };
    let mut rows = match &args.out {
        Some(path) => match crate::files::stream(path)
            .and_then(|out| report::trajectory::Rows::new(&program, out))
        {
            Ok(rows) => Some(rows),
            Err(e) => return cannot_write(path, e),
        },
        None => None,
    };
    let mut written: std::io::Result<()> = Ok(());
    let mut motion = MotionReader::new(&program.world);
    let pictures = args.svg.is_some() || args.html.is_some();
    let mut kept = Kept::new();
    let mut last: Option<Sample> = None;
    let ran = run_episode_with(&program, &params, options, &mut |obs, ports| {
        if let Some(rows) = &mut rows
            && written.is_ok()
        {
            written = rows.step(obs, ports);
        }
        motion.step(obs);
        if pictures {
            kept.step(obs, ports);
        } else {
            // The summaries read the last step.
            last = Some(Sample {
                obs: obs.clone(),
                ports: ports.to_vec(),
            });
        }
    });
    let mut episode = match ran {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    episode.trajectory = match pictures {
        true => kept.finish(),
        false => last.into_iter().collect(),
    };
    let motion = motion.finish();
    if let (Some(path), Some(rows)) = (&args.out, rows)
        && let Err(e) = written.and_then(|()| rows.finish()?.finish())
    {
        return cannot_write(path, e);
    }
    if let Some(path) = &args.svg {
        let doc = report::motion_svg(&program, &episode);
        if let Err(e) = crate::files::write(path, doc.to_string().as_bytes()) {
            return cannot_write(path, e);
        }
    }
    if let Some(path) = &args.html {
        let page = report::motion_html(&shown.display().to_string(), &program, &episode);
        if let Err(e) = crate::files::write(path, page.as_bytes()) {
            return cannot_write(path, e);
        }
    }
    match args.format {
        SimFormat::Human => print!("{}", summary::human(shown, &program, &episode, &motion)),
        SimFormat::Json => {
            let json = summary::to_json(&program, &episode, motion);
            println!(
                "{}",
                serde_json::to_string_pretty(&json).expect("plain data serialises")
            );
        }
    }
    let run_errors = episode.diagnostics.iter().any(|d| d.is_error());
    if matches!(episode.stop, StopReason::Diverged(_)) || run_errors {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// `--worlds M`: the file on M held-out worlds, and the share that succeed.
fn held_out(
    args: &SimulateArgs,
    shown: &Path,
    program: &Program,
    params: &[f64],
    count: usize,
) -> ExitCode {
    if count == 0 {
        eprintln!("error: `--worlds` must be at least 1");
        return ExitCode::from(2);
    }
    if !worlds::vary(program) {
        eprintln!(
            "error: `{}` declares no spreads: held-out worlds are drawn from them (write `drop_height = 2.4 +/- 0.3;` and the like in its world block, or `reset_noise` in a MuJoCo world's)",
            shown.display()
        );
        return ExitCode::from(2);
    }
    let pool = match crate::experiment::workers(args.jobs) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let seed = args.seed.unwrap_or(1);
    let outcomes = worlds::held_out(program, params, seed, count, args.hops, &pool);
    let succeeded = outcomes.iter().filter(|o| o.succeeded).count();
    let share = succeeded as f64 / count as f64;
    match args.format {
        SimFormat::Json => {
            let json = serde_json::json!({
                "worlds": count,
                "seed": seed,
                "hops": args.hops,
                "succeeded": succeeded,
                "share": share,
                "outcomes": outcomes,
            });
            println!(
                "{}",
                serde_json::to_string_pretty(&json).expect("plain data serialises")
            );
        }
        SimFormat::Human if program.world.mujoco.is_some() => {
            // A MuJoCo world's measure is its return: no hops are counted there.
            println!("{}", objectives(shown, seed, &outcomes));
        }
        SimFormat::Human => {
            let hop_word = if args.hops == 1 { "hop" } else { "hops" };
            println!(
                "{}: {succeeded} of {count} held-out worlds (seed {}) gave at least {} clean {hop_word} in a row ({:.0}%)",
                shown.display(),
                seed,
                args.hops,
                100.0 * share
            );
            let mut hops: Vec<usize> = outcomes.iter().map(|o| o.hops_in_a_row).collect();
            hops.sort_unstable();
            println!(
                "  clean hops in a row: least {}, median {}, most {}",
                hops[0],
                hops[hops.len() / 2],
                hops[hops.len() - 1]
            );
            let failed: Vec<String> = outcomes
                .iter()
                .filter(|o| !o.succeeded)
                .map(|o| format!("{} ({})", o.world, o.hops_in_a_row))
                .collect();
            if !failed.is_empty() {
                println!(
                    "  worlds that did not (hops in a row): {}",
                    failed.join(", ")
                );
            }
        }
    }
    ExitCode::SUCCESS
}

/// The objective over held-out worlds: every world's, their mean and spread.
fn objectives(shown: &Path, seed: u64, outcomes: &[worlds::WorldOutcome]) -> String {
    let values: Vec<f64> = outcomes.iter().filter_map(|o| o.objective).collect();
    let each: Vec<String> = outcomes
        .iter()
        .map(|o| match o.objective {
            Some(v) => format!("{v:.1}"),
            None => "diverged".to_string(),
        })
        .collect();
    let head = format!(
        "{}: the objective over {} held-out worlds (seed {seed})",
        shown.display(),
        outcomes.len()
    );
    if values.is_empty() {
        return format!("{head}: none gave one\n  each: {}", each.join(", "));
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let least = values.iter().copied().fold(f64::INFINITY, f64::min);
    let most = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!(
        "{head}: mean {mean:.1}, standard deviation {sd:.1}, least {least:.1}, most {most:.1}\n  each: {}",
        each.join(", ")
    )
}

fn read_params(path: &Path, program: &Program) -> Result<Vec<f64>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let file: ParamsFile = serde_json::from_str(&text)
        .map_err(|e| format!("`{}` is not a parameters file: {e}", path.display()))?;
    file.to_vector(&program.graph)
}
