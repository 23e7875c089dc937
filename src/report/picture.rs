//! The picture of a run (`egc simulate --svg`, `best-motion.svg`): the film strip over
//! the port torques.

use crate::exec::episode::Episode;
use crate::graph::{PointOwner, Program};
use crate::plot::{self, Chart, FilmLayout, Frame, Marker, PALETTE, Series, Shade};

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
