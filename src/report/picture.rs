//! The picture of a run (`egc simulate --svg`, `best-motion.svg`): the film strip, the
//! C-nodes' active intervals, and the port torques.

use crate::exec::episode::Episode;
use crate::graph::{OutputPort, PointOwner, Program};
use crate::plot::{
    self, Chart, FilmLayout, Frame, Lane, Lanes, Level, Marker, PALETTE, Pick, Series, Span,
};
use crate::sim::Observation;
use crate::sim::names::Names;
use crate::sim::robot::{Geometry, Link, Robot};
use nalgebra::{Matrix3, Vector3};

/// Each link as a segment in the x-z plane, (one end, other end), base first [m]: the
/// axis of its first cylinder or capsule, or the longest side of its first box, through
/// that shape's centre; a link with none of these (a sphere, or no shape) is a point at
/// its centre of mass. A link below the root is drawn from the point of its parent's
/// segment nearest its joint to its own end farther from the joint, so that the links
/// of a frame are joined whatever their shapes (a box torso, a sphere foot).
pub fn link_segments(robot: &Robot, obs: &Observation) -> Vec<((f64, f64), (f64, f64))> {
    link_segments_in(robot, obs, View::X)
}

/// The direction pictures draw across, in the world's horizontal plane: the plane of
/// the drawing is this direction and z. A planar robot moving in x-z (the hopper) is
/// drawn in x-z; a 3-D robot in the vertical plane of its largest horizontal motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// A unit vector (x, y).
    pub across: [f64; 2],
}

impl View {
    /// The x-z plane.
    pub const X: View = View { across: [1.0, 0.0] };

    /// The vertical plane in which the links' centres spread the most over `frames`
    /// (the principal direction of their horizontal positions), signed so that it
    /// points along +x where it can; x-z for a motion without horizontal spread.
    pub fn of<'a>(frames: impl IntoIterator<Item = &'a Observation>) -> View {
        let (mut n, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for o in frames {
            for l in &o.links {
                let (x, y) = (l.pos[0], l.pos[1]);
                if !(x.is_finite() && y.is_finite()) {
                    continue;
                }
                n += 1.0;
                sx += x;
                sy += y;
                sxx += x * x;
                syy += y * y;
                sxy += x * y;
            }
        }
        if n < 2.0 {
            return View::X;
        }
        let (mx, my) = (sx / n, sy / n);
        let (cxx, cyy, cxy) = (sxx / n - mx * mx, syy / n - my * my, sxy / n - mx * my);
        // A spread in y of less than a millimetre beside x's: a planar x-z motion.
        if cyy <= 1e-6 * cxx.max(1e-12) && cxy.abs() <= 1e-6 * cxx.max(1e-12) {
            return View::X;
        }
        let angle = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
        let (mut ux, mut uy) = (angle.cos(), angle.sin());
        if ux < -1e-12 || (ux.abs() <= 1e-12 && uy < 0.0) {
            (ux, uy) = (-ux, -uy);
        }
        View { across: [ux, uy] }
    }

    /// A world point's coordinate across the picture.
    pub fn across(&self, x: f64, y: f64) -> f64 {
        self.across[0] * x + self.across[1] * y
    }
}

/// [`link_segments`] drawn in the plane of `view`.
pub fn link_segments_in(
    robot: &Robot,
    obs: &Observation,
    view: View,
) -> Vec<((f64, f64), (f64, f64))> {
    type P = (f64, f64);
    let mut out: Vec<(P, P)> = Vec::with_capacity(obs.links.len());
    for (k, (l, link)) in obs.links.iter().zip(&robot.links).enumerate() {
        let rot = Matrix3::from_fn(|i, j| l.rot[i][j]);
        let (centre, half) = drawn_axis(link).unwrap_or((link.com, Vector3::zeros()));
        // The observation places the centre of mass; the shape sits at `centre`.
        let mid = Vector3::from(l.pos) + rot * (centre - link.com);
        let h = rot * half;
        let (top, bottom) = (mid + h, mid - h);
        let (a, b) = (
            (view.across(top.x, top.y), top.z),
            (view.across(bottom.x, bottom.y), bottom.z),
        );
        let parent = k
            .checked_sub(1)
            .and_then(|j| robot.joints.get(j))
            .map(|j| j.parent)
            .filter(|&p| p < out.len());
        let Some(p) = parent else {
            out.push((a, b));
            continue;
        };
        // The joint: the link frame's origin, in the world.
        let origin = Vector3::from(l.pos) - rot * link.com;
        let joint = (view.across(origin.x, origin.y), origin.z);
        let d = |u: P, v: P| (u.0 - v.0).hypot(u.1 - v.1);
        let far = if d(a, joint) >= d(b, joint) { a } else { b };
        out.push((nearest_on(out[p], joint), far));
    }
    out
}

/// The point of the segment `s` nearest `q`.
fn nearest_on(s: ((f64, f64), (f64, f64)), q: (f64, f64)) -> (f64, f64) {
    let ((ax, az), (bx, bz)) = s;
    let (dx, dz) = (bx - ax, bz - az);
    let len2 = dx * dx + dz * dz;
    if len2 <= 0.0 || !len2.is_finite() {
        return (ax, az);
    }
    let t = (((q.0 - ax) * dx + (q.1 - az) * dz) / len2).clamp(0.0, 1.0);
    (ax + t * dx, az + t * dz)
}

/// The centre and half-axis (link frame) that stand for a link in the pictures.
fn drawn_axis(link: &Link) -> Option<(Vector3<f64>, Vector3<f64>)> {
    link.shapes.iter().find_map(|s| {
        let half = match s.geometry {
            Geometry::Cylinder { length, .. } | Geometry::Capsule { length, .. } => {
                Vector3::new(0.0, 0.0, length / 2.0)
            }
            Geometry::Box { size } => {
                let k = (0..3).max_by(|&a, &b| size[a].total_cmp(&size[b]))?;
                let mut v = Vector3::zeros();
                v[k] = size[k] / 2.0;
                v
            }
            Geometry::Sphere { .. } => return None,
        };
        Some((s.pose.translation, s.pose.rotation * half))
    })
}

/// A port as the pictures name it: `u1 -> J1 (hip)`.
pub(crate) fn port_label(port: &OutputPort, names: &Names) -> String {
    let joint = names
        .joints
        .get((port.joint as usize).wrapping_sub(1))
        .map_or_else(|| format!("J{}", port.joint), |j| j.name.clone());
    match names.role(&joint) {
        Some(role) => format!("{} -> {joint} ({role})", port.name),
        None => format!("{} -> {joint}", port.name),
    }
}

/// Every recorded step as a frame, each event attached to the first step at or after
/// its time.
pub fn every_frame(program: &Program, episode: &Episode) -> Vec<Frame> {
    let g = &program.graph;
    let robot = &program.world.robot;
    let diameters: Vec<f64> = robot
        .links
        .iter()
        .map(|l| l.cylinder().map_or(0.0, |c| c.1))
        .collect();
    let mut next_event = 0;
    let view = View::of(episode.trajectory.iter().map(|s| &s.obs));
    episode
        .trajectory
        .iter()
        .map(|s| {
            let o = &s.obs;
            let mut events = Vec::new();
            while next_event < episode.events.len() && episode.events[next_event].1 <= o.t + 1e-9 {
                events.push(g.events[episode.events[next_event].0].name.clone());
                next_event += 1;
            }
            Frame {
                t: o.t,
                links: link_segments_in(robot, o, view),
                diameters: diameters.clone(),
                surface: program.world.trampoline().map(|_| o.tramp_z),
                events,
            }
        })
        .collect()
}

/// Each C-node's row: active from its first point to its last (or to `t_end` if the
/// run stopped first), its inner points as ticks; rows grouped by port, in file order
/// within a port. A C-node that never started has an empty row.
pub(crate) fn control_lanes(program: &Program, episode: &Episode, t_end: f64) -> Vec<Lane> {
    let g = &program.graph;
    let mut times: Vec<Vec<Option<f64>>> = g
        .controls
        .iter()
        .map(|c| vec![None; c.points.len()])
        .collect();
    for &(p, t) in &episode.points {
        if let PointOwner::Control { node, index } = g.points[p].owner {
            times[node][index].get_or_insert(t);
        }
    }
    let mut order: Vec<usize> = (0..g.controls.len()).collect();
    order.sort_by_key(|&c| g.controls[c].port);
    order
        .into_iter()
        .map(|c| {
            let node = &g.controls[c];
            let t = &times[c];
            let spans = match t.first().copied().flatten() {
                None => Vec::new(),
                Some(start) => {
                    let n = t.len();
                    vec![Span {
                        x0: start,
                        x1: t.last().copied().flatten().unwrap_or(t_end),
                        ticks: t
                            .iter()
                            .skip(1)
                            .take(n.saturating_sub(2))
                            .flatten()
                            .copied()
                            .collect(),
                    }]
                }
            };
            Lane {
                label: node.name.clone(),
                note: node.label.clone().unwrap_or_default(),
                spans,
                color: PALETTE[node.port % PALETTE.len()].to_string(),
            }
        })
        .collect()
}

/// The film strip (frames where the motion is, event frames in red) over the C-nodes'
/// active intervals and the port torques.
pub fn motion_svg(program: &Program, episode: &Episode) -> svg::Document {
    let g = &program.graph;
    let dt = program.world.dt;
    let all = every_frame(program, episode);
    let picked = plot::pick_frames(&all, Pick::default());
    let frames: Vec<Frame> = picked.frames.iter().map(|&i| all[i].clone()).collect();
    let caption = format!(
        "motion: a frame whenever the pose has moved {:.2} m since the last, and at each event (red)",
        picked.min_change
    );
    let level = match program.world.ground {
        crate::sim::Ground::Trampoline(_) => Level::Trampoline,
        crate::sim::Ground::Floor(_) => Level::Floor,
        crate::sim::Ground::None => Level::Reference,
    };
    let (film, fw, fh) = plot::film_strip(&frames, FilmLayout::default(), &caption, level);
    let t_end = episode.trajectory.last().map(|s| s.obs.t).unwrap_or(0.0);
    let x_range = (0.0, t_end.max(dt));
    let series = g
        .ports
        .iter()
        .enumerate()
        .map(|(i, p)| Series {
            name: port_label(p, &Names::of(&program.world.robot)),
            points: episode
                .trajectory
                .iter()
                .map(|s| (s.obs.t, s.ports[i]))
                .collect(),
            color: PALETTE[i % PALETTE.len()].to_string(),
            ..Series::default()
        })
        .collect();
    let markers: Vec<Marker> = episode
        .events
        .iter()
        .map(|&(e, t)| Marker {
            x: t,
            label: g.events[e].name.clone(),
        })
        .collect();
    let lanes = Lanes {
        title: "active C-nodes".into(),
        lanes: control_lanes(program, episode, t_end),
        markers: markers.clone(),
        x_range,
    };
    let chart = Chart {
        title: "port torques".into(),
        x_label: "time [s]".into(),
        y_label: "torque [Nm]".into(),
        series,
        markers,
        x_range: Some(x_range),
        ..Chart::default()
    };
    let cw = fw.max(700.0);
    let (lh, ch) = (lanes.height(), 360.0);
    plot::stack(vec![
        (film, fw, fh),
        (lanes.render(cw), cw, lh),
        (chart.render(0.0, 0.0, cw, ch), cw, ch),
    ])
}
