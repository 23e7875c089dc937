//! A Gantt-like strip: one labelled row per item, a bar over each interval it is active,
//! drawn to share the x axis of a [`Chart`](super::Chart) of the same width placed
//! under it.

use svg::node::element::{Group, Rectangle, Text};

use super::chart::{Marker, PLOT_LEFT, PLOT_RIGHT, nice_ticks};

/// One interval of a row, with marks inside it (e.g. a primitive's peak).
#[derive(Clone, Debug, PartialEq)]
pub struct Span {
    pub x0: f64,
    pub x1: f64,
    pub ticks: Vec<f64>,
}

/// One row.
#[derive(Clone, Debug, PartialEq)]
pub struct Lane {
    pub label: String,
    /// Written on the bar (e.g. the item's own label); may be empty.
    pub note: String,
    pub spans: Vec<Span>,
    pub color: String,
}

/// The strip: rows, the events as dashed lines through them, a fixed x range.
#[derive(Clone, Debug, Default)]
pub struct Lanes {
    pub title: String,
    pub lanes: Vec<Lane>,
    pub markers: Vec<Marker>,
    pub x_range: (f64, f64),
}

const TITLE_HEIGHT: f64 = 22.0;
const ROW_HEIGHT: f64 = 16.0;
const BOTTOM: f64 = 6.0;

fn text(x: f64, y: f64, s: &str, anchor: &str) -> Text {
    super::text(x, y, s, 10.0, anchor)
}

impl Lanes {
    /// The strip's height [px]: a title line and one row per lane.
    pub fn height(&self) -> f64 {
        TITLE_HEIGHT + self.lanes.len().max(1) as f64 * ROW_HEIGHT + BOTTOM
    }

    /// Draw the strip `width` pixels wide; its plot area lines up with a chart's.
    pub fn render(&self, width: f64) -> Group {
        let pw = (width - PLOT_LEFT - PLOT_RIGHT).max(10.0);
        let (x0, x1) = self.x_range;
        let span = if x1 > x0 { x1 - x0 } else { 1.0 };
        let sx = |v: f64| PLOT_LEFT + (v.clamp(x0, x0 + span) - x0) / span * pw;
        let top = TITLE_HEIGHT;
        let bottom = self.height() - BOTTOM;
        let mut g = Group::new().add(
            text(PLOT_LEFT + pw / 2.0, 16.0, &self.title, "middle")
                .set("font-size", 14.0)
                .set("font-weight", "bold"),
        );
        g = g.add(
            Rectangle::new()
                .set("x", PLOT_LEFT)
                .set("y", top)
                .set("width", pw)
                .set("height", bottom - top)
                .set("fill", "white")
                .set("stroke", "#444"),
        );
        // The chart's own x ticks, as gridlines, so times read across.
        for t in nice_ticks(x0, x0 + span, 8) {
            g = g.add(super::vline(sx(t), top, bottom, "#eee"));
        }
        // The events' lines first, so that the labels written over them stay legible.
        for m in &self.markers {
            if m.x < x0 || m.x > x0 + span {
                continue;
            }
            g = g.add(super::vline(sx(m.x), top, bottom, "#000").set("stroke-dasharray", "4 3"));
        }
        for (i, lane) in self.lanes.iter().enumerate() {
            let y = top + i as f64 * ROW_HEIGHT;
            if i > 0 {
                g = g.add(super::hline(PLOT_LEFT, PLOT_LEFT + pw, y, "#f4f4f4"));
            }
            g = g.add(text(
                PLOT_LEFT - 6.0,
                y + ROW_HEIGHT - 4.0,
                &lane.label,
                "end",
            ));
            if let (Some(first), Some(last)) = (lane.spans.first(), lane.spans.last())
                && !lane.note.is_empty()
            {
                // After the bars, or before them where they end too near the frame's
                // right edge; inside the frame's right end where neither fits. A white
                // halo keeps it readable over the event lines.
                let (a, b) = (sx(first.x0), sx(last.x1));
                let w = lane.note.chars().count() as f64 * 6.0;
                let right = PLOT_LEFT + pw;
                let (x, anchor) = if b + 4.0 + w <= right {
                    (b + 4.0, "start")
                } else if a - 4.0 - w >= PLOT_LEFT {
                    (a - 4.0, "end")
                } else {
                    (right - 2.0, "end")
                };
                g = g.add(
                    text(x, y + ROW_HEIGHT - 4.0, &lane.note, anchor)
                        .set("fill", "#444")
                        .set("stroke", "white")
                        .set("stroke-width", 3)
                        .set("paint-order", "stroke"),
                );
            }
            for s in &lane.spans {
                let (a, b) = (sx(s.x0), sx(s.x1));
                g = g.add(
                    Rectangle::new()
                        .set("x", a)
                        .set("y", y + 3.0)
                        .set("width", (b - a).max(1.0))
                        .set("height", ROW_HEIGHT - 6.0)
                        .set("fill", lane.color.as_str())
                        .set("fill-opacity", 0.75),
                );
                for &t in &s.ticks {
                    g = g.add(
                        super::vline(sx(t), y + 2.0, y + ROW_HEIGHT - 2.0, "#000")
                            .set("stroke-width", 1.5),
                    );
                }
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A note of a bar that ends near the right edge is drawn inside the frame, before
    /// the bar, and over the event lines (which come first).
    #[test]
    fn notes_stay_inside_the_frame() {
        let lanes = Lanes {
            title: String::new(),
            lanes: vec![Lane {
                label: "u1".into(),
                note: "ankle balance".into(),
                spans: vec![Span {
                    x0: 0.9,
                    x1: 1.0,
                    ticks: Vec::new(),
                }],
                color: "#000".into(),
            }],
            markers: vec![Marker {
                x: 0.5,
                label: String::new(),
            }],
            x_range: (0.0, 1.0),
        };
        let width = 700.0;
        let svg = lanes.render(width).to_string();
        let note = svg.find("ankle balance").expect("the note");
        let line = svg.find("stroke-dasharray").expect("the event line");
        assert!(line < note, "the event line is drawn after the note");
        let tag = &svg[svg[..note].rfind("<text").unwrap()..note];
        assert!(tag.contains("text-anchor=\"end\""), "{tag}");
        let x: f64 = tag
            .split("x=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!(x <= width - PLOT_RIGHT, "{x}");
    }
}
