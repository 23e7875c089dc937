//! `egc simulate`: one execution of a checked file in the built-in world.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use serde::Serialize;

use crate::exec::episode::{Episode, EpisodeOptions, StopReason, run_episode};
use crate::graph::{PointOwner, Program};
use crate::plot::{self, Chart, FilmLayout, Frame, Marker, PALETTE, Series, Shade};
use crate::sim::motion::{Motion, clean};
use crate::sim::{Signal, names};

use super::params::ParamsFile;

#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// The `.egraph` file to run.
    pub file: PathBuf,
    /// Values for the `learn` parameters, as `egc learn` writes them
    /// (`best.params.json`); without it every parameter takes its initial value.
    #[arg(long, value_name = "P")]
    pub params: Option<PathBuf>,
    /// Write the trajectory as CSV: one row per step (state at `t`, port outputs).
    #[arg(long, value_name = "CSV")]
    pub out: Option<PathBuf>,
    /// Write a film strip of the motion and a plot of the port torques as SVG.
    #[arg(long, value_name = "SVG")]
    pub svg: Option<PathBuf>,
    /// Output format of the summary on stdout.
    #[arg(long, value_enum, default_value_t = SimFormat::Human)]
    pub format: SimFormat,
    /// Override the world's time limit [s].
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f64>,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum SimFormat {
    Human,
    Json,
}

#[derive(Serialize)]
struct NamedTime {
    name: String,
    time: f64,
}

#[derive(Serialize)]
struct SimJson {
    events: Vec<NamedTime>,
    points: Vec<NamedTime>,
    end_reached: bool,
    objective: Option<f64>,
    objective_time: f64,
    objective_event_occurred: bool,
    stop: String,
    final_time: f64,
    warnings: Vec<RuntimeJson>,
    /// Flights, apexes, contacts, joint excursions.
    motion: Motion,
    /// Every state name's value at the end of the run.
    final_state: std::collections::BTreeMap<String, f64>,
}

#[derive(Serialize)]
struct RuntimeJson {
    code: String,
    time: f64,
    message: String,
}

fn stop_text(stop: &StopReason) -> String {
    match stop {
        StopReason::TimeLimit => "time limit".into(),
        StopReason::GraphOver => "graph over".into(),
        StopReason::Objective => "objective event".into(),
        StopReason::Diverged(e) => format!("diverged: {e}"),
    }
}

/// Run the command: exit 0 on a completed run, 1 if the file has errors or the
/// simulation diverged, 2 on usage or I/O errors.
pub fn run(args: &SimulateArgs) -> ExitCode {
    let mut program = match super::load_program(&args.file) {
        Ok((program, _, _)) => program,
        Err(code) => return ExitCode::from(code),
    };
    if let Some(d) = args.duration {
        if !(d.is_finite() && d > 0.0) {
            eprintln!("error: `--duration` must be a positive number of seconds");
            return ExitCode::from(2);
        }
        program.world.duration = d;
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
    let options = EpisodeOptions {
        // The motion summary reads every step.
        record: true,
        stop_at_objective: false,
    };
    let episode = match run_episode(&program, &params, options) {
        Ok(e) => e,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Some(path) = &args.out
        && let Err(e) = write_csv(path, &program, &episode)
    {
        eprintln!("error: cannot write `{}`: {e}", path.display());
        return ExitCode::from(2);
    }
    if let Some(path) = &args.svg {
        let doc = motion_svg(&program, &episode);
        if let Err(e) = super::write_atomic(path, doc.to_string().as_bytes()) {
            eprintln!("error: cannot write `{}`: {e}", path.display());
            return ExitCode::from(2);
        }
    }
    let motion = Motion::of(&program.world, episode.trajectory.iter().map(|s| &s.obs));
    match args.format {
        SimFormat::Human => print_human(&args.file, &program, &episode, &motion),
        SimFormat::Json => {
            let json = to_json(&program, &episode, motion);
            println!(
                "{}",
                serde_json::to_string_pretty(&json).expect("plain data serialises")
            );
        }
    }
    if matches!(episode.stop, StopReason::Diverged(_)) {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

fn read_params(path: &Path, program: &Program) -> Result<Vec<f64>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let file: ParamsFile = serde_json::from_str(&text)
        .map_err(|e| format!("`{}` is not a parameters file: {e}", path.display()))?;
    file.to_vector(&program.graph)
}

fn to_json(program: &Program, episode: &Episode, motion: Motion) -> SimJson {
    let last = episode.trajectory.last().map(|s| s.obs).unwrap_or_default();
    let final_state = names::all_names()
        .into_iter()
        .filter_map(|n| Some((n.clone(), last.get(names::resolve(&n)?))))
        .collect();
    let g = &program.graph;
    SimJson {
        events: episode
            .events
            .iter()
            .map(|&(e, t)| NamedTime {
                name: g.events[e].name.clone(),
                time: t,
            })
            .collect(),
        points: episode
            .points
            .iter()
            .map(|&(p, t)| NamedTime {
                name: g.points[p].name.clone(),
                time: t,
            })
            .collect(),
        end_reached: episode.end_reached,
        objective: episode.objective.filter(|v| v.is_finite()),
        objective_time: episode.objective_time,
        objective_event_occurred: episode.objective_event_occurred,
        stop: stop_text(&episode.stop),
        final_time: episode.final_time,
        warnings: episode
            .diagnostics
            .iter()
            .map(|d| RuntimeJson {
                code: d.code.to_string(),
                time: d.time,
                message: d.message.clone(),
            })
            .collect(),
        motion,
        final_state,
    }
}

fn print_human(file: &Path, program: &Program, episode: &Episode, motion: &Motion) {
    let g = &program.graph;
    println!(
        "{}: simulated {:.3} s ({})",
        file.display(),
        episode.final_time,
        stop_text(&episode.stop)
    );
    println!("events:");
    for &(e, t) in &episode.events {
        let ev = &g.events[e];
        let label = ev
            .label
            .as_deref()
            .map(|l| format!(" \"{l}\""))
            .unwrap_or_default();
        println!("  {:>8.3} s  {}{}", t, ev.name, label);
    }
    let occurred: Vec<usize> = episode.events.iter().map(|&(e, _)| e).collect();
    for (i, ev) in g.events.iter().enumerate() {
        if !occurred.contains(&i) {
            println!("         -    {} never occurred", ev.name);
        }
    }
    match episode.objective {
        Some(v) if episode.objective_event_occurred => {
            println!("objective: {v:.4} (at {:.3} s)", episode.objective_time)
        }
        Some(v) => println!(
            "objective: {v:.4} (read at the end of the run, {:.3} s: its event did not occur)",
            episode.objective_time
        ),
        None => println!("objective: none (the file has no `maximize`)"),
    }
    for d in &episode.diagnostics {
        println!("warning[{}] at {:.3} s: {}", d.code, d.time, d.message);
    }
    print_motion(motion);
}

/// The motion's phases, for people: flights with their apex, contacts, joints.
fn print_motion(m: &Motion) {
    println!("motion:");
    if m.flights.is_empty() {
        println!("  no flight after the first landing");
    }
    for (i, f) in m.flights.iter().enumerate() {
        let down = match f.touch_down {
            Some(t) => format!("touch-down {t:.3} s"),
            None => "still in the air at the end".to_string(),
        };
        println!(
            "  flight {}: take-off {:.3} s, {down}: {:.3} s in the air",
            i + 1,
            f.take_off,
            f.duration
        );
        let a = &f.apex;
        println!(
            "    apex at {:.3} s: com.z {:.3} m, {:.3} m above take-off; trunk tilt {:.1}° (L0.R33 {:.3}); body spans {:.2} m",
            a.time, a.height, a.rise, a.tilt_deg, a.r33, a.extent
        );
    }
    for c in &m.contacts {
        let role = names::role(&c.link).unwrap_or("");
        let when = if c.intervals.is_empty() {
            "never".to_string()
        } else {
            c.intervals
                .iter()
                .map(|(a, b)| match b {
                    Some(b) => format!("{a:.3}-{b:.3} s"),
                    None => format!("from {a:.3} s"),
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!("  {} ({role}) on the trampoline: {when}", c.link);
    }
    for e in &m.excursions {
        let role = names::role(&e.joint).unwrap_or("");
        if e.past > 0.0 {
            println!(
                "  {} ({role}) past its range by up to {:.3} rad (at {:.3} s)",
                e.joint, e.past, e.time
            );
        } else {
            println!("  {} ({role}) stayed within its range", e.joint);
        }
    }
    match (m.clean_hop, m.shortfall()) {
        (Some(i), _) => println!(
            "a clean hop (flight {}): at least {} s in the air, the centre of mass {} m higher, \
             upright (L0.R33 >= {}) and extended (>= {} m) at the apex, joints within {} rad of their ranges",
            i + 1,
            clean::FLIGHT,
            clean::RISE,
            clean::UPRIGHT,
            clean::EXTENT,
            clean::PAST_RANGE
        ),
        (None, Some(why)) => println!("not a clean hop: {why}"),
        (None, None) => {}
    }
}

/// The state columns of `--out` (values through the state-name table), then the
/// contacts, then one column per port. New columns go after the first release's ones,
/// whose order outside tools rely on.
const STATE_COLUMNS: &[&str] = &[
    "t",
    "L0.x",
    "L0.y",
    "L0.z",
    "L0.vx",
    "L0.vy",
    "L0.vz",
    "L0.wx",
    "L0.wy",
    "L0.wz",
    "L0.R33",
    "J1.q",
    "J2.q",
    "J3.q",
    "J1.dq",
    "J2.dq",
    "J3.dq",
    "J1.u",
    "J2.u",
    "J3.u",
    "tramp.z",
    "tramp.vz",
    "height",
    "top",
    "clearance",
];
const LATER_COLUMNS: &[&str] = &[
    "L0.R13", "com.x", "com.y", "com.z", "com.vx", "com.vy", "com.vz", "mom.wx", "mom.wy", "mom.wz",
];

fn write_csv(path: &Path, program: &Program, episode: &Episode) -> std::io::Result<()> {
    let signals: Vec<Signal> = STATE_COLUMNS
        .iter()
        .chain(LATER_COLUMNS)
        .map(|n| names::resolve(n).expect("the columns are state names"))
        .collect();
    let (first, later) = signals.split_at(STATE_COLUMNS.len());
    let mut buf = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut buf);
        let mut header: Vec<String> = STATE_COLUMNS.iter().map(|s| s.to_string()).collect();
        header.extend(names::LINKS.iter().map(|(l, _)| format!("contact({l})")));
        header.extend(LATER_COLUMNS.iter().map(|s| s.to_string()));
        header.extend(program.graph.ports.iter().map(|p| p.name.clone()));
        w.write_record(&header)?;
        for s in &episode.trajectory {
            let o = &s.obs;
            let mut row: Vec<f64> = first.iter().map(|&sig| o.get(sig)).collect();
            row.extend(o.contact.iter().map(|&c| if c { 1.0 } else { 0.0 }));
            row.extend(later.iter().map(|&sig| o.get(sig)));
            row.extend(&s.ports);
            w.write_record(row.iter().map(|v| format!("{v:?}")))?;
        }
        w.flush()?;
    }
    super::write_atomic(path, &buf)
}

/// The film strip (one frame every 0.1 s, event frames in red) over the port torques
/// with the C-nodes' active intervals shaded.
pub fn motion_svg(program: &Program, episode: &Episode) -> svg::Document {
    let g = &program.graph;
    let robot = &program.world.robot;
    let dt = program.world.dt;
    let every = ((0.1 / dt).round() as usize).max(1);
    let mut frames = Vec::new();
    let mut next_event = 0;
    for (k, s) in episode.trajectory.iter().enumerate() {
        if k % every != 0 {
            continue;
        }
        let o = &s.obs;
        let links = o
            .links
            .iter()
            .zip(&robot.links)
            .map(|(l, p)| {
                let half = p.length / 2.0;
                let (ax, az) = (l.rot[0][2] * half, l.rot[2][2] * half);
                (
                    (l.pos[0] + ax, l.pos[2] + az),
                    (l.pos[0] - ax, l.pos[2] - az),
                )
            })
            .collect();
        let mut events = Vec::new();
        while next_event < episode.events.len() && episode.events[next_event].1 <= o.t + 1e-9 {
            events.push(g.events[episode.events[next_event].0].name.clone());
            next_event += 1;
        }
        frames.push(Frame {
            t: o.t,
            links,
            diameters: robot.links.iter().map(|l| l.diameter).collect(),
            surface: program.world.trampoline.map(|_| o.tramp_z),
            events,
        });
    }
    let (film, fw, fh) = plot::film_strip(&frames, FilmLayout::default());
    let t_end = episode.trajectory.last().map(|s| s.obs.t).unwrap_or(0.0);
    let series = g
        .ports
        .iter()
        .enumerate()
        .map(|(i, p)| Series {
            name: format!("{} -> J{}", p.name, p.joint),
            points: episode
                .trajectory
                .iter()
                .map(|s| (s.obs.t, s.ports[i]))
                .collect(),
            color: PALETTE[i % PALETTE.len()].to_string(),
        })
        .collect();
    let mut first_last: Vec<(Option<f64>, Option<f64>)> = vec![(None, None); g.controls.len()];
    for &(p, t) in &episode.points {
        if let PointOwner::Control { node, index } = g.points[p].owner {
            if index == 0 {
                first_last[node].0 = Some(t);
            }
            if index + 1 == g.controls[node].points.len() {
                first_last[node].1 = Some(t);
            }
        }
    }
    let shades = g
        .controls
        .iter()
        .zip(&first_last)
        .filter_map(|(c, &(a, b))| {
            Some(Shade {
                x0: a?,
                x1: b.unwrap_or(t_end),
                label: c.name.clone(),
                color: PALETTE[c.port % PALETTE.len()].to_string(),
            })
        })
        .collect();
    let markers = episode
        .events
        .iter()
        .map(|&(e, t)| Marker {
            x: t,
            label: g.events[e].name.clone(),
        })
        .collect();
    let chart = Chart {
        title: "port torques and active C-nodes".into(),
        x_label: "time [s]".into(),
        y_label: "torque [Nm]".into(),
        series,
        shades,
        markers,
        x_range: Some((0.0, t_end.max(dt))),
        ..Chart::default()
    };
    let cw = fw.max(700.0);
    let ch = 360.0;
    plot::stack(vec![
        (film, fw, fh),
        (chart.render(0.0, 0.0, cw, ch), cw, ch),
    ])
}
