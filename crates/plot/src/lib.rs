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
