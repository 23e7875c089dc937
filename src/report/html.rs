//! The motion as a page to watch (`egc simulate --html`): one self-contained HTML file
//! (inline script and style, nothing fetched) that plays the robot frame by frame, with
//! a time slider, play/pause, the events on the timeline and the port torques under a
//! cursor at the current time. `page.html#t=1.25` opens paused at 1.25 s.
//!
//! The page's script and layout are in `motion.html`; this module fills in the run's
//! data as JSON.

use serde::Serialize;

use crate::exec::episode::Episode;
use crate::graph::Program;
use crate::plot::PALETTE;
use crate::sim::names::Names;

use super::picture::{View, control_lanes, link_segments_in, port_label};
use super::summary::stop_text;

/// The page around the data: markup, style and the player's script.
const TEMPLATE: &str = include_str!("motion.html");

/// The page shows the motion every this many seconds (a whole number of steps).
const FRAME_INTERVAL: f64 = 0.01;

#[derive(Serialize)]
struct PageData {
    /// Time of each frame [s].
    t: Vec<f64>,
    /// Per frame, each link's axis ends as x, z of the top then x, z of the bottom [m],
    /// base first.
    links: Vec<Vec<f64>>,
    /// Per frame, the trampoline surface's height [m]; absent without a trampoline.
    surface: Option<Vec<f64>>,
    /// Per frame, the centre of mass as (x, z) [m].
    com: Vec<[f64; 2]>,
    /// Per frame, which links touch the ground: bit k for link k (the first 31 links: the
    /// page reads the bits as a 32-bit integer).
    contact: Vec<u32>,
    /// Per link: its name with its role (`L0 (trunk)`) and diameter [m].
    link_names: Vec<String>,
    diameters: Vec<f64>,
    events: Vec<PageEvent>,
    ports: Vec<PagePort>,
    lanes: Vec<PageLane>,
    /// The last recorded instant [s].
    end: f64,
    /// What the robot meets: `none`, `floor` or `trampoline` (the legend names it).
    ground: &'static str,
}

#[derive(Serialize)]
struct PageEvent {
    name: String,
    label: Option<String>,
    t: f64,
}

#[derive(Serialize)]
struct PagePort {
    name: String,
    color: &'static str,
    /// Per frame, the port's output [Nm]; `null` where it was not finite.
    u: Vec<f64>,
}

#[derive(Serialize)]
struct PageLane {
    name: String,
    note: String,
    color: String,
    /// Active intervals as [start, end] [s], and the inner points' times.
    spans: Vec<[f64; 2]>,
    ticks: Vec<f64>,
}

/// Four decimals: a tenth of a millimetre, a ten-thousandth of a newton-metre. Keeps the
/// page small; serde_json writes the shortest form that reads back the same. Adding
/// zero turns -0 into 0.
fn r4(x: f64) -> f64 {
    (x * 1e4).round() / 1e4 + 0.0
}

fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

fn page_data(program: &Program, episode: &Episode) -> PageData {
    let g = &program.graph;
    let world = &program.world;
    // The steps kept of a long run are further apart than `dt` ([`super::kept`]).
    let spacing = match episode.trajectory.as_slice() {
        [a, b, ..] => b.obs.t - a.obs.t,
        _ => world.dt,
    };
    let every = ((FRAME_INTERVAL / spacing).round() as usize).max(1);
    let last = episode.trajectory.len().saturating_sub(1);
    let samples: Vec<_> = episode
        .trajectory
        .iter()
        .enumerate()
        .filter(|&(k, _)| k % every == 0 || k == last)
        .map(|(_, s)| s)
        .collect();
    let end = episode.trajectory.last().map_or(0.0, |s| s.obs.t);
    let lanes = control_lanes(program, episode, end)
        .into_iter()
        .map(|l| PageLane {
            name: l.label,
            note: l.note,
            color: l.color,
            spans: l.spans.iter().map(|s| [r4(s.x0), r4(s.x1)]).collect(),
            ticks: l
                .spans
                .iter()
                .flat_map(|s| s.ticks.iter().map(|&t| r4(t)))
                .collect(),
        })
        .collect();
    // The plane of the robot's largest motion (x-z for a planar one).
    let view = View::of(samples.iter().map(|s| &s.obs));
    PageData {
        t: samples.iter().map(|s| r4(s.obs.t)).collect(),
        links: samples
            .iter()
            .map(|s| {
                link_segments_in(&world.robot, &s.obs, view)
                    .into_iter()
                    .flat_map(|((xa, za), (xb, zb))| [xa, za, xb, zb].map(r4))
                    .collect()
            })
            .collect(),
        ground: match world.ground {
            crate::sim::Ground::None => "none",
            crate::sim::Ground::Floor(_) => "floor",
            crate::sim::Ground::Trampoline(_) => "trampoline",
        },
        surface: world
            .trampoline()
            .map(|_| samples.iter().map(|s| r4(s.obs.tramp_z)).collect()),
        com: samples
            .iter()
            .map(|s| {
                [
                    r4(view.across(s.obs.com[0], s.obs.com[1])),
                    r4(s.obs.com[2]),
                ]
            })
            .collect(),
        contact: samples
            .iter()
            .map(|s| {
                s.obs
                    .contact
                    .iter()
                    .enumerate()
                    .take(31)
                    .fold(0u32, |bits, (k, &c)| bits | (u32::from(c) << k))
            })
            .collect(),
        link_names: {
            let names = Names::of(&world.robot);
            names
                .links
                .iter()
                .map(|l| match &l.role {
                    Some(role) => format!("{} ({role})", l.name),
                    None => l.name.clone(),
                })
                .collect()
        },
        diameters: world
            .robot
            .links
            .iter()
            .map(|l| l.cylinder().map_or(0.0, |c| c.1))
            .collect(),
        events: episode
            .events
            .iter()
            .map(|&(e, t)| PageEvent {
                name: g.events[e].name.clone(),
                label: g.events[e].label.clone(),
                t: r4(t),
            })
            .collect(),
        ports: g
            .ports
            .iter()
            .enumerate()
            .map(|(i, p)| PagePort {
                name: port_label(p, &Names::of(&program.world.robot)),
                color: PALETTE[i % PALETTE.len()],
                u: samples.iter().map(|s| r4(s.ports[i])).collect(),
            })
            .collect(),
        lanes,
        end: r4(end),
    }
}

/// The page for the run of `file`.
pub fn motion_html(file: &str, program: &Program, episode: &Episode) -> String {
    let data = serde_json::to_string(&page_data(program, episode)).expect("plain data serialises");
    // Inside <script>, `</script>` would end the element early; `<` only occurs in
    // strings, where the JSON escape reads back the same.
    let data = data.replace('<', "\\u003c");
    let mut summary = format!(
        "simulated {:.3} s ({})",
        episode.final_time,
        stop_text(&episode.stop)
    );
    if let Some(v) = episode.objective.filter(|v| v.is_finite()) {
        summary.push_str(&format!(
            "; objective {v:.4} at {:.3} s",
            episode.objective_time
        ));
    }
    fill(
        TEMPLATE,
        &[
            ("__TITLE__", &escape_html(file)),
            ("__SUMMARY__", &escape_html(&summary)),
            ("__DATA__", &data),
        ],
    )
}

/// The template with each `__KEY__` replaced by its value. One pass over the template,
/// so a value that happens to contain a key (a file named `__DATA__`) stays as it is.
fn fill(template: &str, values: &[(&str, &str)]) -> String {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(i) = rest.find("__") {
        out.push_str(&rest[..i]);
        let tail = &rest[i..];
        match values.iter().find(|(key, _)| tail.starts_with(key)) {
            Some((key, value)) => {
                out.push_str(value);
                rest = &tail[key.len()..];
            }
            None => {
                out.push_str("__");
                rest = &tail[2..];
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_not_searched_for_keys() {
        let page = fill(
            "<h1>__TITLE__</h1><p>__SUMMARY__</p>a__b",
            &[("__TITLE__", "__SUMMARY__"), ("__SUMMARY__", "ok")],
        );
        assert_eq!(page, "<h1>__SUMMARY__</h1><p>ok</p>a__b");
    }

    #[test]
    fn rounding_keeps_four_decimals() {
        assert_eq!(serde_json::to_string(&r4(1.234_567_8)).unwrap(), "1.2346");
        assert_eq!(serde_json::to_string(&r4(-0.000_04)).unwrap(), "0.0");
        assert_eq!(escape_html("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
