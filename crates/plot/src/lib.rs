//! Pictures for people: SVG charts, activity lanes and the motion's film strip.
//!
//! Plain data in, SVG out; nothing here knows of EventGraphs or the simulator.

pub mod chart;
pub mod film;
pub mod lanes;

pub use chart::{Band, Chart, Marker, PALETTE, Series, Stroke, colors};
pub use film::{FilmLayout, Frame, Level, Pick, film_strip, pick_frames};
pub use lanes::{Lane, Lanes, Span};

use svg::Document;

/// Text at (x, y) in the pictures' one typeface.
fn text(x: f64, y: f64, s: &str, size: f64, anchor: &str) -> svg::node::element::Text {
    svg::node::element::Text::new(s)
        .set("x", x)
        .set("y", y)
        .set("font-size", size)
        .set("font-family", "sans-serif")
        .set("text-anchor", anchor)
}

/// A horizontal line at `y` from `x1` to `x2`.
fn hline(x1: f64, x2: f64, y: f64, color: &str) -> svg::node::element::Line {
    line(x1, x2, y, y, color)
}

/// A vertical line at `x` from `y1` to `y2`.
fn vline(x: f64, y1: f64, y2: f64, color: &str) -> svg::node::element::Line {
    line(x, x, y1, y2, color)
}

fn line(x1: f64, x2: f64, y1: f64, y2: f64, color: &str) -> svg::node::element::Line {
    svg::node::element::Line::new()
        .set("x1", x1)
        .set("x2", x2)
        .set("y1", y1)
        .set("y2", y2)
        .set("stroke", color)
}

/// Stack groups vertically into one document: each item is (group, width, height).
pub fn stack(items: Vec<(svg::node::element::Group, f64, f64)>) -> Document {
    let width = items.iter().map(|i| i.1).fold(0.0, f64::max);
    let mut y = 0.0;
    let mut doc = Document::new();
    for (g, _, h) in items {
        doc = doc.add(
            svg::node::element::Group::new()
                .set("transform", format!("translate(0,{y})"))
                .add(g),
        );
        y += h;
    }
    doc.set("viewBox", (0.0, 0.0, width, y))
        .set("width", width)
        .set("height", y)
        .set("style", "background: white")
}
