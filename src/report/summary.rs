//! What `egc simulate` reports of one run: the JSON summary (`--format json`) and the
//! text people read, both from the [`Episode`] and its [`Motion`].

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::exec::episode::{Episode, StopReason};
use crate::graph::Program;
use crate::sim::Ground;
use crate::sim::motion::{Motion, clean};
use crate::sim::names::Names;
use crate::sim::robot::Base;

#[derive(Serialize)]
struct NamedTime {
    name: String,
    time: f64,
}

#[derive(Serialize)]
pub struct SimJson {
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
    /// For a graph with loops: every flight judged as a hop, and the longest run of
    /// clean hops landed on the foot alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    hops: Option<crate::sim::motion::Hops>,
    /// Every state name's value at the end of the run.
    final_state: std::collections::BTreeMap<String, f64>,
}

#[derive(Serialize)]
struct RuntimeJson {
    code: String,
    time: f64,
    message: String,
    /// The point, edge or argument concerned (`Es -> C1.start`).
    subject: String,
}

pub fn stop_text(stop: &StopReason) -> String {
    match stop {
        StopReason::TimeLimit => "time limit".into(),
        StopReason::GraphOver => "graph over".into(),
        StopReason::Objective => "objective event".into(),
        StopReason::StopRule => "stop rule".into(),
        StopReason::Diverged(e) => format!("diverged: {e}"),
    }
}

/// The JSON summary of a run.
pub fn to_json(program: &Program, episode: &Episode, motion: Motion) -> SimJson {
    let last = episode
        .trajectory
        .last()
        .map(|s| s.obs.clone())
        .unwrap_or_default();
    let names = Names::of(&program.world.robot);
    let final_state = names
        .all_names()
        .into_iter()
        .filter_map(|n| Some((n.clone(), last.get(names.resolve(&n)?))))
        .collect();
    let g = &program.graph;
    let hops = (!g.loops.is_empty()).then(|| motion.hops());
    SimJson {
        hops,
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
                subject: d.subject.clone(),
                time: d.time,
                message: d.message.clone(),
            })
            .collect(),
        motion,
        final_state,
    }
}

/// The run for people: events, objective, warnings, motion.
pub fn human(file: &Path, program: &Program, episode: &Episode, motion: &Motion) -> String {
    let mut out = String::new();
    let g = &program.graph;
    writeln!(
        out,
        "{}: simulated {:.3} s ({})",
        file.display(),
        episode.final_time,
        stop_text(&episode.stop)
    )
    .unwrap();
    if let (StopReason::Diverged(_), Some(last)) = (&episode.stop, episode.trajectory.last()) {
        // What drove the state away: the torques held over the step that failed.
        let names = Names::of(&program.world.robot);
        let torques = g
            .ports
            .iter()
            .zip(&last.ports)
            .map(|(p, &u)| {
                let value = if u.abs() < 1e6 {
                    format!("{u:.2}")
                } else {
                    format!("{u:.3e}")
                };
                format!("{} {value} Nm", super::picture::port_label(p, &names))
            })
            .collect::<Vec<_>>()
            .join(", ");
        if !torques.is_empty() {
            writeln!(out, "  torques over that step: {torques}").unwrap();
        }
    }
    writeln!(out, "events:").unwrap();
    for &(e, t) in &episode.events {
        let ev = &g.events[e];
        let label = ev
            .label
            .as_deref()
            .map(|l| format!(" \"{l}\""))
            .unwrap_or_default();
        writeln!(out, "  {:>8.3} s  {}{}", t, ev.name, label).unwrap();
    }
    let occurred: Vec<usize> = episode.events.iter().map(|&(e, _)| e).collect();
    for (i, ev) in g.events.iter().enumerate() {
        if !occurred.contains(&i) {
            writeln!(out, "         -    {} never occurred", ev.name).unwrap();
        }
    }
    let _ = match episode.objective {
        Some(v) if episode.objective_event_occurred => {
            writeln!(
                out,
                "objective: {} (at {:.3} s)",
                crate::sim::fixed(v, 4),
                episode.objective_time
            )
        }
        Some(v) => writeln!(
            out,
            "objective: {} (read at the end of the run, {:.3} s: its event did not occur)",
            crate::sim::fixed(v, 4),
            episode.objective_time
        ),
        None if program.graph.objective.is_some() => {
            writeln!(out, "objective: not read: the run diverged first")
        }
        None => writeln!(out, "objective: none (the file has no `maximize`)"),
    };
    for d in &episode.diagnostics {
        let severity = if d.is_error() { "error" } else { "warning" };
        writeln!(
            out,
            "{severity}[{}] at {:.3} s: `{}`: {}",
            d.code, d.time, d.subject, d.message
        )
        .unwrap();
    }
    motion_text(&mut out, motion, program);
    out
}

/// A link or joint as the summary names it: `L3 (foot)`, or `upper` without a role.
fn named(names: &Names, who: &str) -> String {
    match names.role(who) {
        Some(role) => format!("{who} ({role})"),
        None => who.to_string(),
    }
}

/// The motion's phases, for people: flights with their apex, contacts, joints.
fn motion_text(out: &mut String, m: &Motion, program: &Program) {
    let names = Names::of(&program.world.robot);
    let root = names.links.first().map_or("L0", |l| l.name.as_str());
    let ground = match program.world.ground {
        Ground::Trampoline(_) => "on the trampoline",
        Ground::Floor(_) => "on the floor",
        Ground::None => "in contact",
    };
    writeln!(out, "motion:").unwrap();
    // Flights are a floating robot's on a ground; contacts need a ground. A verdict
    // (clean hop or not) needs a chain to the foot as well (`motion::judged`).
    let flies = program.world.robot.base == Base::Floating && program.world.ground != Ground::None;
    let judged = crate::sim::motion::judged(&program.world);
    let chain = crate::sim::motion::is_chain(&program.world);
    if flies && m.flights.is_empty() {
        writeln!(out, "  no flight after the first landing").unwrap();
    }
    // Flights numbered as people read them: bounces (a foot skipping, the centre of
    // mass rising less than 5 mm) are listed apart, not as flights.
    let mut number = vec![None; m.flights.len()];
    let mut bounces = Vec::new();
    for (i, f) in m.flights.iter().enumerate().filter(|_| flies) {
        if f.is_bounce() {
            bounces.push(f);
            continue;
        }
        let n = number.iter().flatten().count() + 1;
        number[i] = Some(n);
        let down = match f.touch_down {
            Some(t) => format!("touch-down {t:.3} s"),
            None => "still in the air at the end".to_string(),
        };
        writeln!(
            out,
            "  flight {n}: take-off {:.3} s, {down}: {:.3} s in the air",
            f.take_off, f.duration
        )
        .unwrap();
        let a = &f.apex;
        let span = if chain {
            format!("; body spans {:.2} m", a.extent)
        } else {
            String::new()
        };
        writeln!(
            out,
            "    apex at {:.3} s: com.z {:.3} m, {:.3} m above take-off; trunk tilt {:.1}° ({root}.R33 {:.3}){span}",
            a.time, a.height, a.rise, a.tilt_deg, a.r33
        )
        .unwrap();
    }
    if !bounces.is_empty() {
        let list = bounces
            .iter()
            .map(|f| format!("{:.3} s ({:.0} ms)", f.take_off, f.duration * 1e3))
            .collect::<Vec<_>>()
            .join(", ");
        let what = if bounces.len() == 1 {
            "bounce"
        } else {
            "bounces"
        };
        writeln!(
            out,
            "  {} {what}, the centre of mass rising under {} mm: {list}",
            bounces.len(),
            crate::sim::motion::clean::BOUNCE_RISE * 1e3
        )
        .unwrap();
    }
    for c in m
        .contacts
        .iter()
        .filter(|_| program.world.ground != Ground::None)
    {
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
        writeln!(out, "  {} {ground}: {when}", named(&names, &c.link)).unwrap();
    }
    for e in &m.excursions {
        let joint = named(&names, &e.joint);
        if e.past > 0.0 {
            writeln!(
                out,
                "  {joint} past its range by up to {:.3} {} (at {:.3} s)",
                e.past, e.unit, e.time
            )
            .unwrap();
        } else {
            writeln!(out, "  {joint} stayed within its range").unwrap();
        }
    }
    if !judged {
        return;
    }
    if !program.graph.loops.is_empty() {
        // A motion that lasts: every flight as a hop, and the longest clean run.
        let h = m.hops();
        let marks: Vec<String> = h
            .verdicts
            .iter()
            .map(|v| match (v.clean, v.foot_alone) {
                (true, true) => "clean".to_string(),
                (true, false) => "clean, not on the foot alone".to_string(),
                (false, true) => "not clean".to_string(),
                (false, false) => "not clean, not on the foot alone".to_string(),
            })
            .collect();
        for (i, mark) in marks.iter().enumerate() {
            writeln!(out, "  hop {}: {mark}", i + 1).unwrap();
        }
        let _ = writeln!(
            out,
            "clean hops in a row, each landed on the foot alone: {} (of {})",
            h.in_a_row,
            crate::diag::count(h.verdicts.len(), "flight")
        );
    }
    let _ = match (m.clean_hop, m.shortfall()) {
        (Some(i), _) => writeln!(
            out,
            "a clean hop (flight {}): at least {} s in the air, the centre of mass {} m higher, \
             upright ({root}.R33 >= {}) and extended (>= {} m) at the apex, joints within {} rad of their ranges",
            number.get(i).copied().flatten().unwrap_or(i + 1),
            clean::FLIGHT,
            clean::RISE,
            clean::UPRIGHT,
            m.extent_needed_cm(),
            clean::PAST_RANGE
        ),
        (None, Some(why)) => writeln!(out, "not a clean hop: {why}"),
        (None, None) => Ok(()),
    };
}
