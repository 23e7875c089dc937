//! `egc simulate`: one execution of a checked file in its world (the built-in one, or
//! MuJoCo's).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use egc::exec::episode::StopReason;
use egc::experiment::{ParamsFile, worlds};
use egc::graph::Program;
use egc::report::held_out::{self, Asked};
use egc::report::record::{Recorded, record};
use egc::report::summary;

use super::common::fail;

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
    let (mut program, checked) = match super::common::load_program(&args.file) {
        Ok((program, checked, _)) => (program, checked),
        Err(code) => return ExitCode::from(code),
    };
    let outputs = [
        ("--out", args.out.as_deref()),
        ("--svg", args.svg.as_deref()),
        ("--html", args.html.as_deref()),
    ];
    let mut inputs = egc::input::files_read(&args.file, &checked);
    inputs.extend(args.params.clone());
    let shown = PathBuf::from(egc::input::name(&args.file));
    if let Err(msg) = egc::files::check_outputs(&outputs, &inputs) {
        return fail(msg);
    }
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            return fail("`--duration` must be a positive number of seconds");
        }
        program.world.duration = d;
    }
    if let (Some(seed), None) = (args.seed, args.worlds) {
        let Some(mj) = &mut program.world.mujoco else {
            return fail(
                "`--seed` draws a MuJoCo world's reset noise, or with `--worlds` the held-out worlds, and this is neither",
            );
        };
        std::sync::Arc::make_mut(mj).seed = seed;
    }
    let params = match &args.params {
        None => program.graph.initial_params(),
        Some(p) => match ParamsFile::read_vector(p, &program.graph) {
            Ok(v) => v,
            Err(msg) => return fail(msg),
        },
    };
    if let Some(count) = args.worlds {
        return held_out(args, &shown, &program, &params, count);
    }
    let pictures = args.svg.is_some() || args.html.is_some();
    let recorded = match record(&program, &params, args.out.as_deref(), pictures) {
        Ok(recorded) => recorded,
        Err(e) => return fail(e),
    };
    let (svg, html) = (args.svg.as_deref(), args.html.as_deref());
    if let Err(e) = recorded.write_pictures(&program, &shown.display().to_string(), svg, html) {
        return fail(e);
    }
    let Recorded { episode, motion } = recorded;
    match args.format {
        SimFormat::Human => print!("{}", summary::human(&shown, &program, &episode, &motion)),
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
        return fail("`--worlds` must be at least 1");
    }
    if !worlds::vary(program) {
        return fail(format!(
            "`{}` declares no spreads: held-out worlds are drawn from them (write `drop_height = 2.4 +/- 0.3;` and the like in its world block, or `reset_noise` in a MuJoCo world's)",
            shown.display()
        ));
    }
    let pool = match egc::experiment::workers(args.jobs) {
        Ok(p) => p,
        Err(e) => return fail(e),
    };
    let asked = Asked {
        shown,
        seed: args.seed.unwrap_or(1),
        hops: args.hops,
    };
    let outcomes = worlds::held_out(program, params, asked.seed, count, args.hops, &pool);
    match args.format {
        SimFormat::Json => println!(
            "{}",
            serde_json::to_string_pretty(&held_out::json(&asked, &outcomes))
                .expect("plain data serialises")
        ),
        // A MuJoCo world's measure is its return: no hops are counted there.
        SimFormat::Human if program.world.mujoco.is_some() => {
            print!("{}", held_out::objectives(&asked, &outcomes))
        }
        SimFormat::Human => print!("{}", held_out::hops(&asked, &outcomes)),
    }
    ExitCode::SUCCESS
}
