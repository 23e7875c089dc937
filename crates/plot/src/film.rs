//! A film strip of the motion (thesis Fig. 5.4): stick figures side by side, the
//! trampoline surface under each, event frames highlighted, a height scale in metres.
//!
//! [`pick_frames`] chooses the frames where the motion is, [`place`] lays them out so
//! that none overlaps its neighbour and all fit in the picture, [`film_strip`] draws
//! them.

use svg::node::element::{Circle, Group, Line, Polyline, Text};

use super::chart::nice_ticks;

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

impl Frame {
    /// How far the pose has moved from `other`'s: the largest displacement of any
    /// link end [m]. Translation counts, so a flight shows as motion.
    pub fn change_from(&self, other: &Frame) -> f64 {
        let d = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).hypot(a.1 - b.1);
        self.links
            .iter()
            .zip(&other.links)
            .map(|(&(a, b), &(c, e))| d(a, c).max(d(b, e)))
            .fold(0.0, f64::max)
    }

    /// The horizontal extent of the figure [m], without stroke widths.
    fn x_extent(&self) -> (f64, f64) {
        self.links
            .iter()
            .flat_map(|&((xa, _), (xb, _))| [xa, xb])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    }
}

/// What the strip's level z = 0 is, for its legend.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Level {
    /// The trampoline's surface at rest; the frames' surfaces are drawn where it is.
    Trampoline,
    /// A rigid floor.
    Floor,
    /// No ground: only a height of reference.
    #[default]
    Reference,
}

impl Level {
    /// The legend's entries: (what the line is, dashed?).
    fn legend(self) -> &'static [(&'static str, bool)] {
        match self {
            Level::Trampoline => &[
                (
                    "trampoline surface, pressed under the links it holds",
                    false,
                ),
                ("its rest level, z = 0", true),
            ],
            Level::Floor => &[("the floor, z = 0", true)],
            Level::Reference => &[("z = 0", true)],
        }
    }
}

/// Which frames a film strip shows.
#[derive(Clone, Copy, Debug)]
pub struct Pick {
    /// A frame is drawn once the pose has moved this much since the last frame drawn
    /// [m] ([`Frame::change_from`]).
    pub min_change: f64,
    /// At most this many frames; the change threshold rises until they fit. Event
    /// frames and the first frame are always drawn, even past the cap.
    pub max_frames: usize,
}

impl Default for Pick {
    fn default() -> Self {
        Pick {
            min_change: 0.15,
            max_frames: 36,
        }
    }
}

/// The frames [`pick_frames`] chose.
#[derive(Clone, Debug, PartialEq)]
pub struct Picked {
    /// Indices into the candidate frames, in order.
    pub frames: Vec<usize>,
    /// The change threshold that was used [m]: [`Pick::min_change`], or more if the cap
    /// forced it up.
    pub min_change: f64,
}

/// The frames to draw: the first, every event frame, each frame whose pose moved more
/// than the threshold since the last one drawn, and the last if it moved half the
/// threshold. A robot lying still gives no frames; a fast motion gives many, up to the
/// cap.
pub fn pick_frames(frames: &[Frame], pick: Pick) -> Picked {
    let greedy = |threshold: f64| {
        let mut kept: Vec<usize> = Vec::new();
        for (i, f) in frames.iter().enumerate() {
            let keep = match kept.last() {
                None => true,
                Some(&j) => {
                    let change = f.change_from(&frames[j]);
                    !f.events.is_empty()
                        || change > threshold
                        || (i + 1 == frames.len() && change > threshold / 2.0)
                }
            };
            if keep {
                kept.push(i);
            }
        }
        kept
    };
    let picked = |frames, min_change| Picked { frames, min_change };
    let mut lo = pick.min_change.max(1e-6);
    let kept = greedy(lo);
    if kept.len() <= pick.max_frames {
        return picked(kept, lo);
    }
    // Double the threshold until the frames fit (or only the forced ones are left),
    // then bisect for the smallest threshold that fits, so the cap is used well.
    let cap = pick.max_frames.max(
        1 + frames
            .iter()
            .skip(1)
            .filter(|f| !f.events.is_empty())
            .count(),
    );
    let mut hi = lo;
    let mut best = None;
    for _ in 0..40 {
        hi *= 2.0;
        let k = greedy(hi);
        if k.len() <= cap {
            best = Some(k);
            break;
        }
        lo = hi;
    }
    let Some(mut best) = best else {
        return picked(kept, lo);
    };
    for _ in 0..20 {
        let mid = (lo + hi) / 2.0;
        let k = greedy(mid);
        if k.len() <= cap {
            hi = mid;
            best = k;
        } else {
            lo = mid;
        }
    }
    picked(best, hi)
}

/// Sizes of the strip.
#[derive(Clone, Copy, Debug)]
pub struct FilmLayout {
    /// Pixels per metre, the same across and up.
    pub scale: f64,
    /// The widest a row may be [px]; frames wrap onto the next row past it.
    pub max_width: f64,
    /// Free space between neighbouring frames [px].
    pub gap: f64,
}

impl Default for FilmLayout {
    fn default() -> Self {
        FilmLayout {
            scale: 70.0,
            max_width: 1000.0,
            gap: 6.0,
        }
    }
}

/// Room left of the frames for the height scale [px].
const AXIS_WIDTH: f64 = 48.0;
/// Room above the rows for the caption and the legend under it [px].
const CAPTION_HEIGHT: f64 = 38.0;
/// Room under each row's figures for the time and event labels [px].
const LABEL_HEIGHT: f64 = 34.0;
const MARGIN: f64 = 10.0;
const FONT: f64 = 10.0;

/// Where one frame goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    pub row: usize,
    /// The cell's horizontal extent [px]: the figure, its strokes and its labels.
    pub x0: f64,
    pub x1: f64,
    /// The pixel x of world x = 0 in this cell (each frame is centred in its cell, so
    /// a robot that drifts sideways does not walk into its neighbour).
    pub origin: f64,
}

/// One row of the strip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// The pixel y of the row's top.
    pub top: f64,
    /// The heights the row shows [m]: its frames' links and surfaces and the surface's
    /// rest level, with a margin. Every row has the same scale, so a row of a robot
    /// lying down is low rather than mostly empty.
    pub z_range: (f64, f64),
}

/// The strip's geometry: one cell per frame, in rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    pub cells: Vec<Cell>,
    pub rows: Vec<Row>,
    pub width: f64,
    pub height: f64,
}

impl Placement {
    /// The pixel y of height `z` in row `row`.
    pub fn y(&self, row: usize, z: f64, scale: f64) -> f64 {
        let r = &self.rows[row];
        r.top + (r.z_range.1 - z) * scale
    }

    /// The pixel y of the bottom of row `row`'s figures (its labels go below).
    pub fn bottom(&self, row: usize, scale: f64) -> f64 {
        self.y(row, self.rows[row].z_range.0, scale)
    }
}

/// Widths of text in the strip's font, a little generous so labels never touch.
fn text_width(s: &str) -> f64 {
    s.chars().count() as f64 * FONT * 0.62
}

fn time_label(f: &Frame) -> String {
    format!("{:.2} s", f.t)
}

/// The stroke width of a link of diameter `d` [m].
fn stroke(d: f64, scale: f64) -> f64 {
    (d * scale * 0.5).clamp(1.5, 8.0)
}

/// Each cell's row when cells of `widths` are laid left to right, `gap` apart, and a
/// row is wrapped before a cell that would end past `room` (a cell wider than `room`
/// gets a row of its own).
fn wrap(widths: &[f64], room: f64, gap: f64) -> Vec<usize> {
    let (mut row, mut x) = (0, 0.0);
    widths
        .iter()
        .map(|&w| {
            if x > 0.0 && x + w > room {
                row += 1;
                x = 0.0;
            }
            x += w + gap;
            row
        })
        .collect()
}

/// Each cell's row in as few rows as [`wrap`] needs in `room`, the rows as even as
/// that number of rows allows: the split, in order, with the least sum of squared row
/// widths and no row past `room` (a dynamic programme over the break points). So the
/// last row is not left mostly empty.
fn balanced_rows(widths: &[f64], room: f64, gap: f64) -> Vec<usize> {
    let greedy = wrap(widths, room, gap);
    let n = greedy.last().map_or(0, |&k| k + 1);
    let m = widths.len();
    if n <= 1 {
        return greedy;
    }
    let mut prefix = vec![0.0; m + 1];
    for (i, &w) in widths.iter().enumerate() {
        prefix[i + 1] = prefix[i] + w;
    }
    // Cells i..j as one row: its width, or none when it does not fit (a lone cell always
    // does, as in `wrap`).
    let row = |i: usize, j: usize| {
        let w = prefix[j] - prefix[i] + gap * (j - i - 1) as f64;
        (j == i + 1 || w <= room).then_some(w)
    };
    // cost[r][j]: the best split of the first j cells into r rows; from[r][j]: where
    // its last row starts.
    let mut cost = vec![vec![f64::INFINITY; m + 1]; n + 1];
    let mut from = vec![vec![0; m + 1]; n + 1];
    cost[0][0] = 0.0;
    for r in 1..=n {
        for j in r..=m {
            for i in (r - 1..j).rev() {
                let Some(w) = row(i, j) else { break };
                let c = cost[r - 1][i] + w * w;
                if c < cost[r][j] {
                    cost[r][j] = c;
                    from[r][j] = i;
                }
            }
        }
    }
    if !cost[n][m].is_finite() {
        return greedy;
    }
    let mut rows = vec![0; m];
    let (mut r, mut j) = (n, m);
    while r > 0 {
        let i = from[r][j];
        rows[i..j].fill(r - 1);
        (r, j) = (r - 1, i);
    }
    rows
}

/// Lay the frames out left to right in as few rows as `layout.max_width` allows, the
/// rows as even as that allows; each cell is as wide as its figure (with strokes) or
/// its labels, whichever is wider.
pub fn place(frames: &[Frame], layout: FilmLayout) -> Placement {
    let s = layout.scale;
    // Room for the thickest stroke's round caps above and below.
    let pad = 0.1
        + frames
            .iter()
            .flat_map(|f| f.diameters.iter())
            .map(|&d| stroke(d, s) / s)
            .fold(0.0, f64::max);
    let left = MARGIN + AXIS_WIDTH;
    let right_limit = layout.max_width.max(left + 1.0) - MARGIN;
    // Each cell is as wide as its figure (with strokes) or its labels.
    let extents: Vec<(f64, f64)> = frames
        .iter()
        .map(|f| {
            let (lo, hi) = f.x_extent();
            if lo <= hi { (lo, hi) } else { (0.0, 0.0) }
        })
        .collect();
    let widths: Vec<f64> = frames
        .iter()
        .zip(&extents)
        .map(|(f, &(lo, hi))| {
            let half_stroke = f
                .diameters
                .iter()
                .map(|&d| stroke(d, s) / 2.0)
                .fold(0.0, f64::max);
            let figure = (hi - lo) * s + 2.0 * half_stroke + 8.0;
            let labels = text_width(&time_label(f)).max(text_width(&f.events.join(" ")));
            figure.max(labels)
        })
        .collect();
    let rows_of = balanced_rows(&widths, right_limit - left, layout.gap);
    let mut cells = Vec::with_capacity(frames.len());
    // Each row's (lowest, highest) z; the rest level is always in view.
    let mut z: Vec<(f64, f64)> = Vec::new();
    let mut widest: f64 = 0.0;
    let (mut row, mut x) = (usize::MAX, left);
    for ((f, &(lo, hi)), (&w, &r)) in frames.iter().zip(&extents).zip(widths.iter().zip(&rows_of)) {
        if r != row {
            row = r;
            x = left;
            z.push((0.0, 0.0));
        }
        let zs = &mut z[row];
        for &((_, za), (_, zb)) in &f.links {
            *zs = (zs.0.min(za).min(zb), zs.1.max(za).max(zb));
        }
        if let Some(surface) = f.surface {
            zs.0 = zs.0.min(surface);
        }
        let centre = x + w / 2.0;
        cells.push(Cell {
            row,
            x0: x,
            x1: x + w,
            origin: centre - (lo + hi) / 2.0 * s,
        });
        x += w + layout.gap;
        widest = widest.max(x - layout.gap);
    }
    if z.is_empty() {
        z.push((0.0, 0.0));
    }
    let mut top = CAPTION_HEIGHT;
    let rows = z
        .into_iter()
        .map(|(lo, hi)| {
            let r = Row {
                top,
                z_range: (lo - pad, hi + pad),
            };
            top += (r.z_range.1 - r.z_range.0) * s + LABEL_HEIGHT;
            r
        })
        .collect();
    Placement {
        cells,
        rows,
        width: widest.max(left) + MARGIN,
        height: top + MARGIN,
    }
}

/// The trampoline's surface under frame `f` as a line in pixels across `(x0, x1)`: at
/// the surface's height `zs`, and, where links are below it (immersed, in the model
/// of thesis E.3), pressed down under their lowest point and strokes, with slopes of
/// 45 degrees, so that no link is drawn through the surface.
fn surface_line(
    f: &Frame,
    zs: f64,
    (x0, x1): (f64, f64),
    px: impl Fn(f64) -> f64,
    pz: impl Fn(f64) -> f64,
    scale: f64,
) -> Vec<(f64, f64)> {
    // The parts of the links below the surface: their ends and crossings.
    let mut below: Vec<(f64, f64, f64)> = Vec::new();
    for (k, &((xa, za), (xb, zb))) in f.links.iter().enumerate() {
        let half = stroke(f.diameters.get(k).copied().unwrap_or(0.1), scale) / 2.0;
        for (x, z) in [(xa, za), (xb, zb)] {
            if z < zs {
                below.push((x, z, half));
            }
        }
        if (za < zs) != (zb < zs) && za != zb {
            let t = (zs - za) / (zb - za);
            below.push((xa + t * (xb - xa), zs, half));
        }
    }
    let flat = pz(zs);
    if below.is_empty() {
        return vec![(x0, flat), (x1, flat)];
    }
    let lo = below
        .iter()
        .map(|b| px(b.0) - b.2)
        .fold(f64::INFINITY, f64::min);
    let hi = below
        .iter()
        .map(|b| px(b.0) + b.2)
        .fold(f64::NEG_INFINITY, f64::max);
    let deepest = below
        .iter()
        .map(|b| pz(b.1) + b.2 + 1.0)
        .fold(flat, f64::max);
    let dip = deepest - flat;
    let clamp = |x: f64| x.clamp(x0, x1);
    vec![
        (x0, flat),
        (clamp(lo - dip), flat),
        (clamp(lo), deepest),
        (clamp(hi), deepest),
        (clamp(hi + dip), flat),
        (x1, flat),
    ]
}

fn label(x: f64, y: f64, s: &str, anchor: &str) -> Text {
    super::text(x, y, s, FONT, anchor)
}

/// Draw the frames under `caption`, with a legend for the lines of the ground at
/// `level`; returns the group and its (width, height) in pixels.
pub fn film_strip(
    frames: &[Frame],
    layout: FilmLayout,
    caption: &str,
    level: Level,
) -> (Group, f64, f64) {
    let s = layout.scale;
    let p = place(frames, layout);
    let left = MARGIN + AXIS_WIDTH;
    let right = p.width - MARGIN;
    let mut g = Group::new().add(label(left, 15.0, caption, "start").set("font-size", 12.0));
    // The legend, under the caption: the surface in blue, the level z = 0 dashed.
    let mut lx = left;
    for &(what, dashed) in level.legend() {
        let line = if dashed {
            super::hline(lx, lx + 18.0, 27.0, "#999").set("stroke-dasharray", "3 3")
        } else {
            super::hline(lx, lx + 18.0, 27.0, "#1f77b4").set("stroke-width", 2)
        };
        g = g
            .add(line)
            .add(label(lx + 22.0, 30.5, what, "start").set("fill", "#444"));
        lx += 22.0 + text_width(what) + 14.0;
    }
    for (row, r) in p.rows.iter().enumerate() {
        // The height scale: gridlines across the row, labels on the left, the rest
        // level of the surface dashed.
        // About one label per 30 px, so a low row is not crowded.
        let most = ((r.z_range.1 - r.z_range.0) * s / 30.0).clamp(2.0, 6.0) as usize;
        for z in nice_ticks(r.z_range.0, r.z_range.1, most) {
            let y = p.y(row, z, s);
            g = g
                .add(super::hline(left, right, y, "#eee"))
                .add(super::hline(left - 4.0, left, y, "#444"))
                .add(label(left - 6.0, y + 3.5, &format!("{z:.1}"), "end"));
        }
        let (top, bottom) = (r.top, p.bottom(row, s));
        g = g
            .add(super::vline(left, top, bottom, "#444"))
            .add(super::hline(left, right, p.y(row, 0.0, s), "#999").set("stroke-dasharray", "3 3"))
            .add(label(0.0, 0.0, "z [m]", "middle").set(
                "transform",
                format!(
                    "translate({},{}) rotate(-90)",
                    MARGIN + 6.0,
                    (top + bottom) / 2.0
                ),
            ));
    }
    for (f, c) in frames.iter().zip(&p.cells) {
        let px = |x: f64| c.origin + x * s;
        let pz = |z: f64| p.y(c.row, z, s);
        let highlighted = !f.events.is_empty();
        let ink = if highlighted { "#d62728" } else { "#222" };
        if let Some(zs) = f.surface {
            let points = surface_line(f, zs, (c.x0 + 1.0, c.x1 - 1.0), px, pz, s);
            let d = points
                .iter()
                .map(|(x, y)| format!("{x:.2},{y:.2}"))
                .collect::<Vec<_>>()
                .join(" ");
            g = g.add(
                Polyline::new()
                    .set("points", d)
                    .set("fill", "none")
                    .set("stroke", "#1f77b4")
                    .set("stroke-width", 2),
            );
        }
        for (k, &((xa, za), (xb, zb))) in f.links.iter().enumerate() {
            let d = f.diameters.get(k).copied().unwrap_or(0.1);
            g = g.add(
                Line::new()
                    .set("x1", px(xa))
                    .set("y1", pz(za))
                    .set("x2", px(xb))
                    .set("y2", pz(zb))
                    .set("stroke", ink)
                    .set("stroke-width", stroke(d, s))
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
        let centre = (c.x0 + c.x1) / 2.0;
        let base_y = p.bottom(c.row, s) + 13.0;
        g = g.add(label(centre, base_y, &time_label(f), "middle").set("fill", "#444"));
        if highlighted {
            g = g.add(label(centre, base_y + 12.0, &f.events.join(" "), "middle").set("fill", ink));
        }
    }
    (g, p.width, p.height)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight chain of `n` links of length 0.5 from (x, z) at angle `a` from the
    /// vertical (0 = standing, π/2 = lying).
    fn pose(t: f64, x: f64, z: f64, a: f64) -> Frame {
        let (dx, dz) = (0.5 * a.sin(), -0.5 * a.cos());
        let links = (0..4)
            .map(|k| {
                let k = k as f64;
                (
                    (x + k * dx, z + k * dz + 2.0),
                    (x + (k + 1.0) * dx, z + (k + 1.0) * dz + 2.0),
                )
            })
            .collect();
        Frame {
            t,
            links,
            diameters: vec![0.2, 0.1, 0.1, 0.1],
            surface: Some(-0.1),
            events: Vec::new(),
        }
    }

    #[test]
    fn still_frames_are_not_repeated_and_events_always_show() {
        let mut frames: Vec<Frame> = (0..100)
            .map(|i| pose(i as f64 * 0.01, 0.0, 0.0, 1.5))
            .collect();
        frames[40].events.push("E1".into());
        assert_eq!(pick_frames(&frames, Pick::default()).frames, vec![0, 40]);
        // A fall from standing to lying: frames while it moves, none once it lies.
        let frames: Vec<Frame> = (0..200)
            .map(|i| pose(i as f64 * 0.01, 0.0, 0.0, (i as f64 / 100.0).min(1.0) * 1.5))
            .collect();
        let kept = pick_frames(&frames, Pick::default()).frames;
        assert!(kept.len() > 5, "{kept:?}");
        // Once it lies, only the last frame, which shows where it came to rest.
        assert!(kept.iter().all(|&i| i <= 100 || i == 199), "{kept:?}");
        assert_eq!(kept.last(), Some(&199));
        for w in kept[..kept.len() - 1].windows(2) {
            assert!(frames[w[1]].change_from(&frames[w[0]]) > Pick::default().min_change);
        }
    }

    #[test]
    fn the_cap_holds_and_is_used() {
        let frames: Vec<Frame> = (0..1000)
            .map(|i| {
                pose(
                    i as f64 * 0.01,
                    i as f64 * 0.01,
                    0.0,
                    (i as f64 * 0.05).sin(),
                )
            })
            .collect();
        let pick = Pick {
            min_change: 0.01,
            max_frames: 20,
        };
        let picked = pick_frames(&frames, pick);
        let kept = picked.frames;
        assert!(picked.min_change > pick.min_change);
        assert!(kept.len() <= 20 && kept.len() >= 15, "{}", kept.len());
    }

    #[test]
    fn frames_neither_overlap_nor_leave_the_picture() {
        // Lying and drifting figures: wide, and far from x = 0.
        let frames: Vec<Frame> = (0..30)
            .map(|i| {
                pose(
                    i as f64 * 0.1,
                    i as f64 * 0.3,
                    0.0,
                    if i % 2 == 0 { 1.5 } else { 0.2 },
                )
            })
            .collect();
        let layout = FilmLayout::default();
        let p = place(&frames, layout);
        assert!(p.cells.last().unwrap().row > 0, "wide frames wrap");
        for w in p.cells.windows(2) {
            if w[0].row == w[1].row {
                assert!(w[0].x1 + layout.gap <= w[1].x0 + 1e-9, "{w:?}");
            } else {
                assert_eq!(w[1].row, w[0].row + 1);
            }
        }
        for (f, c) in frames.iter().zip(&p.cells) {
            assert!(c.x0 >= 0.0 && c.x1 <= p.width, "{c:?}");
            for &((xa, za), (xb, zb)) in &f.links {
                for (x, z) in [(xa, za), (xb, zb)] {
                    let px = c.origin + x * layout.scale;
                    assert!(c.x0 < px && px < c.x1, "{c:?} {px}");
                    let y = p.y(c.row, z, layout.scale);
                    let row_top = p.rows[c.row].top;
                    let row_bottom = p.bottom(c.row, layout.scale);
                    assert!(row_top < y && y < row_bottom && row_bottom <= p.height);
                }
            }
        }
    }

    #[test]
    fn rows_are_as_few_as_fit_and_as_even_as_their_number_allows() {
        let gap = 6.0;
        for (n, room) in [(30, 932.0), (7, 932.0), (41, 500.0), (3, 932.0)] {
            let widths = vec![100.0; n];
            let greedy = wrap(&widths, room, gap);
            let even = balanced_rows(&widths, room, gap);
            let rows = |r: &[usize]| r.last().map_or(0, |&k| k + 1);
            assert_eq!(rows(&even), rows(&greedy), "{n} in {room}");
            let mut count = vec![0; rows(&even)];
            for &r in &even {
                count[r] += 1;
            }
            let (lo, hi) = (count.iter().min().unwrap(), count.iter().max().unwrap());
            assert!(hi - lo <= 1, "{n} in {room}: {count:?}");
            // Rows follow in order and no row is wider than the room.
            assert!(even.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1));
        }
        // Uneven widths: no more rows than the greedy wrap, none past the room.
        let widths: Vec<f64> = (0..40).map(|i| 40.0 + (i * 37 % 90) as f64).collect();
        let even = balanced_rows(&widths, 600.0, gap);
        assert_eq!(even.last(), wrap(&widths, 600.0, gap).last());
        let mut x = vec![0.0; even.last().unwrap() + 1];
        for (&w, &r) in widths.iter().zip(&even) {
            x[r] += w + gap;
        }
        assert!(x.iter().all(|&w| w - gap <= 600.0), "{x:?}");
    }

    #[test]
    fn the_surface_passes_under_links_below_it() {
        // A leg whose foot is 0.2 m below the surface, and a foot lying on it.
        let mut f = pose(0.0, 0.0, -2.4, 0.3);
        f.surface = Some(-0.1);
        let s = 70.0;
        let (px, pz) = (|x: f64| 200.0 + x * s, |z: f64| 300.0 - z * s);
        let line = surface_line(&f, -0.1, (0.0, 400.0), px, pz, s);
        // The line's pixel y at pixel x (it is a polyline in x).
        let y_at = |x: f64| {
            line.windows(2)
                .find(|w| w[0].0 <= x && x <= w[1].0 && w[1].0 > w[0].0)
                .map(|w| w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0))
                .unwrap()
        };
        let mut under = 0;
        for (k, &((xa, za), (xb, zb))) in f.links.iter().enumerate() {
            let half = stroke(f.diameters[k], s) / 2.0;
            for (x, z) in [(xa, za), (xb, zb)] {
                if z < -0.1 {
                    under += 1;
                    assert!(y_at(px(x)) >= pz(z) + half, "{x} {z}: {line:?}");
                }
            }
        }
        assert!(under > 0);
        // Ends at the surface's height at the cell's edges.
        assert_eq!(line.first().unwrap().1, pz(-0.1));
        assert_eq!(line.last().unwrap().1, pz(-0.1));
        // Nothing below: a straight line.
        let high = pose(0.0, 0.0, 0.0, 0.3);
        assert_eq!(surface_line(&high, -0.1, (0.0, 400.0), px, pz, s).len(), 2);
    }

    #[test]
    fn the_legend_says_what_the_ground_lines_are() {
        let frames = vec![pose(0.0, 0.0, 0.0, 0.2)];
        let svg = |level| {
            let (g, _, _) = film_strip(&frames, FilmLayout::default(), "c", level);
            g.to_string()
        };
        assert!(svg(Level::Trampoline).contains("trampoline surface"));
        assert!(svg(Level::Floor).contains("the floor, z = 0"));
        assert!(!svg(Level::Floor).contains("trampoline"));
        assert!(!svg(Level::Reference).contains("floor"));
    }
}
