//! A film strip of the motion (thesis Fig. 5.4): stick figures over time, the
//! trampoline surface under each, event frames highlighted.

use svg::node::element::{Circle, Group, Line, Text};

/// One frame: the links' axis segments in the x-z plane and the surface height.
#[derive(Clone, Debug)]
pub struct Frame {
    pub t: f64,
    /// (top end, bottom end) of each link's axis, as (x, z) [m], base first.
    pub links: Vec<((f64, f64), (f64, f64))>,
    /// Link diameters [m], to draw the trunk thicker than the legs.
    pub diameters: Vec<f64>,
    /// Trampoline surface height [m]; `None` without a trampoline.
    pub surface: Option<f64>,
    /// Events that occurred at (or since the previous frame up to) this frame.
    pub events: Vec<String>,
}

/// Layout of the strip.
#[derive(Clone, Copy, Debug)]
pub struct FilmLayout {
    pub frames_per_row: usize,
    /// Width of one frame's cell [m].
    pub cell_width: f64,
    /// Pixels per metre.
    pub scale: f64,
}

impl Default for FilmLayout {
    fn default() -> Self {
        FilmLayout {
            frames_per_row: 10,
            cell_width: 0.8,
            scale: 60.0,
        }
    }
}

fn label(x: f64, y: f64, s: &str, size: f64) -> Text {
    Text::new(s)
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("font-family", "sans-serif")
        .set("text-anchor", "middle")
}

/// Draw the frames; returns the group and its (width, height) in pixels.
pub fn film_strip(frames: &[Frame], layout: FilmLayout) -> (Group, f64, f64) {
    let per_row = layout.frames_per_row.max(1);
    let s = layout.scale;
    // One vertical range for every frame, so heights compare across the strip.
    let (mut z_lo, mut z_hi) = (0.0_f64, 0.0_f64);
    let x_ref = frames
        .first()
        .and_then(|f| f.links.first())
        .map(|l| (l.0.0 + l.1.0) / 2.0)
        .unwrap_or(0.0);
    for f in frames {
        for &((_, za), (_, zb)) in &f.links {
            z_lo = z_lo.min(za).min(zb);
            z_hi = z_hi.max(za).max(zb);
        }
        if let Some(zs) = f.surface {
            z_lo = z_lo.min(zs);
        }
    }
    let (z_lo, z_hi) = (z_lo - 0.1, z_hi + 0.1);
    let row_h = (z_hi - z_lo) * s + 34.0;
    let cell_w = layout.cell_width * s;
    let rows = frames.len().div_ceil(per_row).max(1);
    let width = per_row as f64 * cell_w + 20.0;
    let height = rows as f64 * row_h + 10.0;
    let mut g = Group::new();
    for (i, f) in frames.iter().enumerate() {
        let (row, col) = (i / per_row, i % per_row);
        let ox = 10.0 + col as f64 * cell_w + cell_w / 2.0;
        let oy = 10.0 + row as f64 * row_h + (z_hi) * s;
        let px = |x: f64| ox + (x - x_ref) * s;
        let pz = |z: f64| oy - z * s;
        let highlighted = !f.events.is_empty();
        let ink = if highlighted { "#d62728" } else { "#222" };
        if let Some(zs) = f.surface {
            g = g.add(
                Line::new()
                    .set("x1", ox - cell_w / 2.0 + 2.0)
                    .set("x2", ox + cell_w / 2.0 - 2.0)
                    .set("y1", pz(zs))
                    .set("y2", pz(zs))
                    .set("stroke", "#1f77b4")
                    .set("stroke-width", 2),
            );
        }
        // The unloaded surface level, for reference.
        g = g.add(
            Line::new()
                .set("x1", ox - cell_w / 2.0 + 2.0)
                .set("x2", ox + cell_w / 2.0 - 2.0)
                .set("y1", pz(0.0))
                .set("y2", pz(0.0))
                .set("stroke", "#aaa")
                .set("stroke-dasharray", "2 2"),
        );
        for (k, &((xa, za), (xb, zb))) in f.links.iter().enumerate() {
            let d = f.diameters.get(k).copied().unwrap_or(0.1);
            g = g.add(
                Line::new()
                    .set("x1", px(xa))
                    .set("y1", pz(za))
                    .set("x2", px(xb))
                    .set("y2", pz(zb))
                    .set("stroke", ink)
                    .set("stroke-width", (d * s * 0.5).clamp(1.5, 8.0))
                    .set("stroke-linecap", "round"),
            );
            if k > 0 {
                g = g.add(
                    Circle::new()
                        .set("cx", px(xa))
                        .set("cy", pz(za))
                        .set("r", 2.0)
                        .set("fill", "white")
                        .set("stroke", ink),
                );
            }
        }
        let base_y = 10.0 + row as f64 * row_h + (z_hi - z_lo) * s + 14.0;
        g = g.add(label(ox, base_y, &format!("{:.1} s", f.t), 10.0).set("fill", "#444"));
        if highlighted {
            g = g.add(label(ox, base_y + 12.0, &f.events.join(" "), 10.0).set("fill", ink));
        }
    }
    (g, width, height)
}
