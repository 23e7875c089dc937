//! Line charts in SVG: series, spread bands, shaded intervals and event markers.

use svg::node::element::{Group, Path, Rectangle, path::Data};

use super::text;

/// Colours that stay distinguishable side by side.
pub const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
];

/// `n` colours, each distinct from the others: the palette's while it lasts, else
/// hues spaced evenly around the colour wheel.
pub fn colors(n: usize) -> Vec<String> {
    if n <= PALETTE.len() {
        return PALETTE[..n].iter().map(|c| c.to_string()).collect();
    }
    (0..n)
        .map(|i| {
            format!(
                "hsl({:.1},70%,{}%)",
                360.0 * i as f64 / n as f64,
                35 + 15 * (i % 2)
            )
        })
        .collect()
}

/// How a line is drawn: two lines of one colour (one run's two curves) differ in it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stroke {
    #[default]
    Solid,
    /// Thinner, and dashed.
    Dashed,
}

/// One line.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Its legend entry; none when empty.
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub color: String,
    pub stroke: Stroke,
}

/// A filled area between two curves sampled at the same x (e.g. quartiles).
#[derive(Clone, Debug)]
pub struct Band {
    pub name: String,
    /// (x, lower, upper).
    pub points: Vec<(f64, f64, f64)>,
    pub color: String,
}

/// A shaded x interval on one row of the chart (e.g. a C-node's active interval).
#[derive(Clone, Debug)]
pub struct Shade {
    pub x0: f64,
    pub x1: f64,
    pub label: String,
    pub color: String,
}

/// A labelled vertical line (e.g. an event).
#[derive(Clone, Debug)]
pub struct Marker {
    pub x: f64,
    pub label: String,
}

/// A chart with axes, ticks and a legend.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub bands: Vec<Band>,
    pub shades: Vec<Shade>,
    pub markers: Vec<Marker>,
    /// Legend entries that say what each stroke means (e.g. solid: best so far), drawn
    /// after the series' and bands' in grey.
    pub strokes: Vec<(String, Stroke)>,
    /// Fixed x range; `None` = fit the data.
    pub x_range: Option<(f64, f64)>,
}

/// How opaque a band is drawn (and its legend swatch).
const BAND_OPACITY: f64 = 0.2;

/// The room left and right of a chart's plot area [px] (tick labels; the legend):
/// panels drawn under a chart use it to share the chart's x axis.
pub(crate) const PLOT_LEFT: f64 = 60.0;
pub(crate) const PLOT_RIGHT: f64 = 140.0;

/// Tick positions that a person would choose: steps of 1, 2 or 5 times a power of ten.
pub(crate) fn nice_ticks(lo: f64, hi: f64, max_ticks: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || max_ticks == 0 {
        return vec![lo];
    }
    let raw = (hi - lo) / max_ticks as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

fn format_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    }
}

impl Chart {
    fn data_range(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
        let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
        let mut add = |x: f64, y: f64| {
            if x.is_finite() && y.is_finite() {
                xs = (xs.0.min(x), xs.1.max(x));
                ys = (ys.0.min(y), ys.1.max(y));
            }
        };
        for s in &self.series {
            for &(x, y) in &s.points {
                add(x, y);
            }
        }
        for b in &self.bands {
            for &(x, lo, hi) in &b.points {
                add(x, lo);
                add(x, hi);
            }
        }
        if let Some(r) = self.x_range {
            xs = r;
        }
        if !xs.0.is_finite() {
            xs = (0.0, 1.0);
        }
        if !ys.0.is_finite() {
            ys = (0.0, 1.0);
        }
        if xs.1 <= xs.0 {
            xs.1 = xs.0 + 1.0;
        }
        if ys.1 <= ys.0 {
            ys = (ys.0 - 1.0, ys.1 + 1.0);
        }
        let pad = (ys.1 - ys.0) * 0.05;
        (xs, (ys.0 - pad, ys.1 + pad))
    }

    /// Draw the chart into the box (x, y, width, height), in SVG user units.
    pub fn render(&self, x: f64, y: f64, width: f64, height: f64) -> Group {
        let (left, right, top, bottom) = (PLOT_LEFT, PLOT_RIGHT, 28.0, 40.0);
        let (pw, ph) = (
            (width - left - right).max(10.0),
            (height - top - bottom).max(10.0),
        );
        let ((x0, x1), (y0, y1)) = self.data_range();
        let sx = move |v: f64| left + (v - x0) / (x1 - x0) * pw;
        let sy = move |v: f64| top + ph - (v - y0) / (y1 - y0) * ph;
        let mut g = Group::new().set("transform", format!("translate({x},{y})"));
        g = g.add(
            text(left + pw / 2.0, 18.0, &self.title, 14.0, "middle").set("font-weight", "bold"),
        );
        g = g.add(
            Rectangle::new()
                .set("x", left)
                .set("y", top)
                .set("width", pw)
                .set("height", ph)
                .set("fill", "white")
                .set("stroke", "#444"),
        );
        // Shaded intervals, one row each so overlapping intervals stay readable.
        let rows = self.shades.len().max(1) as f64;
        for (i, s) in self.shades.iter().enumerate() {
            let (a, b) = (sx(s.x0.max(x0)), sx(s.x1.min(x1)));
            if b <= a {
                continue;
            }
            let h = ph / rows;
            g = g.add(
                Rectangle::new()
                    .set("x", a)
                    .set("y", top + i as f64 * h)
                    .set("width", b - a)
                    .set("height", h)
                    .set("fill", s.color.as_str())
                    .set("fill-opacity", 0.18),
            );
            if !s.label.is_empty() {
                g = g.add(
                    text(
                        a + 2.0,
                        top + i as f64 * h + h.min(12.0) - 2.0,
                        &s.label,
                        h.clamp(6.0, 10.0),
                        "start",
                    )
                    .set("fill", "#333"),
                );
            }
        }
        for t in nice_ticks(x0, x1, 8) {
            let px = sx(t);
            g = g.add(super::vline(px, top + ph, top + ph + 4.0, "#444"));
            g = g.add(text(px, top + ph + 16.0, &format_tick(t), 10.0, "middle"));
        }
        for t in nice_ticks(y0, y1, 6) {
            let py = sy(t);
            g = g.add(super::hline(left, left + pw, py, "#ddd"));
            g = g.add(text(left - 6.0, py + 3.5, &format_tick(t), 10.0, "end"));
        }
        if y0 < 0.0 && y1 > 0.0 {
            g = g.add(super::hline(left, left + pw, sy(0.0), "#888"));
        }
        g = g.add(text(
            left + pw / 2.0,
            height - 6.0,
            &self.x_label,
            11.0,
            "middle",
        ));
        g = g.add(text(0.0, 0.0, &self.y_label, 11.0, "middle").set(
            "transform",
            format!("translate(14,{}) rotate(-90)", top + ph / 2.0),
        ));
        for b in &self.bands {
            let mut d = Data::new();
            for (i, &(xv, lo, _)) in b.points.iter().enumerate() {
                d = if i == 0 {
                    d.move_to((sx(xv), sy(lo)))
                } else {
                    d.line_to((sx(xv), sy(lo)))
                };
            }
            for &(xv, _, hi) in b.points.iter().rev() {
                d = d.line_to((sx(xv), sy(hi)));
            }
            if !b.points.is_empty() {
                g = g.add(
                    Path::new()
                        .set("d", d.close())
                        .set("fill", b.color.as_str())
                        .set("fill-opacity", BAND_OPACITY)
                        .set("stroke", "none"),
                );
            }
        }
        for s in &self.series {
            let mut d = Data::new();
            let mut pen_down = false;
            for &(xv, yv) in &s.points {
                if !(xv.is_finite() && yv.is_finite()) {
                    pen_down = false;
                    continue;
                }
                d = if pen_down {
                    d.line_to((sx(xv), sy(yv)))
                } else {
                    d.move_to((sx(xv), sy(yv)))
                };
                pen_down = true;
            }
            g = g.add(stroked(
                Path::new()
                    .set("d", d)
                    .set("fill", "none")
                    .set("stroke", s.color.as_str()),
                s.stroke,
            ));
        }
        // Labels of markers that stand close together go on separate lines.
        let mut last_label: Option<(f64, f64)> = None;
        for m in &self.markers {
            if m.x < x0 || m.x > x1 {
                continue;
            }
            let px = sx(m.x);
            let lift = match last_label {
                Some((lx, lift)) if px - lx < 24.0 => lift + 12.0,
                _ => 0.0,
            };
            last_label = Some((px, lift));
            g = g.add(super::vline(px, top, top + ph, "#000").set("stroke-dasharray", "4 3"));
            g = g.add(text(
                px + 3.0,
                top + ph - 4.0 - lift,
                &m.label,
                10.0,
                "start",
            ));
        }
        // Legend text wraps at spaces to fit the room right of the plot, so that no
        // entry runs off the canvas ("cmaes.learn (cma-es), mean of 15 runs").
        let room = ((right - 28.0) / (11.0 * CHAR_WIDTH)).floor().max(4.0) as usize;
        let legend_lines = |name: &str| wrap(name, room);
        let mut ly = top + 6.0;
        // A line's swatch is a stroke as the line is drawn, a band's a pale block as the
        // band is filled, so that the two are told apart; the strokes' keys come last,
        // in grey. Unnamed lines and bands have no entry.
        let entries: Vec<(&str, &str, Option<Stroke>)> = self
            .series
            .iter()
            .map(|s| (s.name.as_str(), s.color.as_str(), Some(s.stroke)))
            .chain(
                self.bands
                    .iter()
                    .map(|b| (b.name.as_str(), b.color.as_str(), None)),
            )
            .chain(
                self.strokes
                    .iter()
                    .map(|(n, s)| (n.as_str(), "#555", Some(*s))),
            )
            .filter(|(name, _, _)| !name.is_empty())
            .collect();
        // Many entries stand closer, so that all fit beside the plot.
        let step = (ph / entries.len().max(1) as f64).clamp(9.0, 16.0);
        for (name, color, stroke) in entries {
            g = match stroke {
                Some(stroke) => g.add(stroked(
                    super::hline(left + pw + 10.0, left + pw + 24.0, ly + 4.0, color),
                    stroke,
                )),
                None => g.add(
                    Rectangle::new()
                        .set("x", left + pw + 10.0)
                        .set("y", ly)
                        .set("width", 14.0)
                        .set("height", 8.0)
                        .set("fill", color)
                        .set("fill-opacity", BAND_OPACITY),
                ),
            };
            let lines = legend_lines(name);
            for (i, line) in lines.iter().enumerate() {
                g = g.add(text(
                    left + pw + 28.0,
                    ly + 8.0 + 11.0 * i as f64,
                    line,
                    11.0,
                    "start",
                ));
            }
            ly += step + 11.0 * (lines.len() - 1) as f64;
        }
        g
    }
}

/// The width of a character of sans-serif text, as a share of its font size, which
/// legends and labels are measured by: a little over the average of lower-case text in
/// Helvetica (0.5), since names carry `_`, `>` and digits and the sans-serif a
/// browser picks may be wider (DejaVu Sans).
pub(crate) const CHAR_WIDTH: f64 = 0.55;

/// `text` in lines of at most `width` characters, broken at spaces (a longer word
/// is broken where it must be).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(1);
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let mut word = word.to_string();
        while word.chars().count() > width {
            if !line.is_empty() {
                lines.push(std::mem::take(&mut line));
            }
            let cut: String = word.chars().take(width).collect();
            word = word.chars().skip(width).collect();
            lines.push(cut);
        }
        let needed = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if !line.is_empty() && needed > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&word);
    }
    if !line.is_empty() || lines.is_empty() {
        lines.push(line);
    }
    lines
}

/// `element` drawn with `stroke`.
fn stroked<T: svg::Node>(mut element: T, stroke: Stroke) -> T {
    match stroke {
        Stroke::Solid => element.assign("stroke-width", 1.5),
        Stroke::Dashed => {
            element.assign("stroke-width", 1.0);
            element.assign("stroke-dasharray", "5 3");
        }
    }
    element
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legend_entries_stay_on_the_canvas() {
        let series = |name: &str| Series {
            name: name.to_string(),
            points: vec![(0.0, 1.0), (100.0, 2.0)],
            color: "#000".to_string(),
            stroke: Stroke::Solid,
        };
        let chart = Chart {
            series: vec![
                series("cmaes.learn (cma-es), mean of 15 runs"),
                series("a_very_long_experiment_directory_name (mgg-spx), mean of 3 runs"),
            ],
            ..Chart::default()
        };
        let (w, h) = (900.0, 380.0);
        let svg = chart.render(0.0, 0.0, w, h).to_string();
        let mut texts = 0;
        for piece in svg.split("<text").skip(1) {
            let attr = |name: &str| -> f64 {
                let at = piece.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
                piece[at..].split('"').next().unwrap().parse().unwrap()
            };
            let content = piece
                .split('>')
                .nth(1)
                .unwrap()
                .split('<')
                .next()
                .unwrap()
                .trim();
            let (x, size) = (attr("x"), attr("font-size"));
            let width = content.chars().count() as f64 * size * CHAR_WIDTH;
            let left = if piece.contains("text-anchor=\"start\"") {
                x
            } else if piece.contains("text-anchor=\"end\"") {
                x - width
            } else {
                x - width / 2.0
            };
            assert!(
                left >= 0.0 && left + width <= w,
                "`{content}` at {x}: {left}..{}",
                left + width
            );
            texts += 1;
        }
        assert!(texts > 4);
        assert_eq!(
            wrap("cmaes.learn (cma-es), mean of 15 runs", 16),
            ["cmaes.learn", "(cma-es), mean", "of 15 runs"]
        );
    }

    #[test]
    fn ticks_are_round_and_inside() {
        let t = nice_ticks(0.0, 4.0, 8);
        assert_eq!(t, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]);
        let t = nice_ticks(-63.0, 41.0, 6);
        assert!(t.iter().all(|v| (-63.0..=41.0).contains(v)));
        assert!(t.contains(&0.0) && t.windows(2).all(|w| (w[1] - w[0] - 20.0).abs() < 1e-9));
    }
}
