//! The picture `egc simulate --svg` draws (the film strip, the C-nodes' lanes and the
//! port torques), for the thesis' hopper on the trampoline, a floor robot with a box
//! torso, a fixed arm and a 3-D URDF tree, and the learning charts (`curve.svg`,
//! `compare --svg`): every mark and every text stays on the canvas. Texts are measured at 0.55 of their font size a character, the width of
//! average sans-serif text.

use std::path::Path;
use std::process::Command;

use assert_cmd::cargo::CommandCargoExt;

/// A text's horizontal extent as drawn: its anchor point and its estimated width.
fn text_extent(x: f64, chars: usize, size: f64, anchor: &str) -> (f64, f64) {
    let w = chars as f64 * size * 0.55;
    match anchor {
        "middle" => (x - w / 2.0, x + w / 2.0),
        "end" => (x - w, x),
        _ => (x, x + w),
    }
}

/// The translation of a `transform` attribute (`translate(a,b)` or `translate(a b)`),
/// and whether it also rotates.
fn translation(transform: Option<&str>) -> ((f64, f64), bool) {
    let Some(t) = transform else {
        return ((0.0, 0.0), false);
    };
    let rotates = t.contains("rotate");
    let Some(start) = t.find("translate(") else {
        return ((0.0, 0.0), rotates);
    };
    let inner = &t[start + "translate(".len()..];
    let inner = &inner[..inner.find(')').unwrap()];
    let v: Vec<f64> = inner
        .split([',', ' '])
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    ((v[0], v.get(1).copied().unwrap_or(0.0)), rotates)
}

fn num(n: roxmltree::Node, name: &str) -> Option<f64> {
    n.attribute(name).map(|v| v.parse().unwrap())
}

/// Every point of a mark and every text's extent, in canvas pixels, with what it is.
fn marks(n: roxmltree::Node, offset: (f64, f64), out: &mut Vec<(String, f64, f64)>) {
    let ((dx, dy), rotates) = translation(n.attribute("transform"));
    let at = (offset.0 + dx, offset.1 + dy);
    let mut point = |what: &str, x: f64, y: f64| out.push((what.to_string(), at.0 + x, at.1 + y));
    match n.tag_name().name() {
        "line" => {
            for (x, y) in [("x1", "y1"), ("x2", "y2")] {
                point("line", num(n, x).unwrap(), num(n, y).unwrap());
            }
        }
        "circle" => {
            let (cx, cy, r) = (
                num(n, "cx").unwrap(),
                num(n, "cy").unwrap(),
                num(n, "r").unwrap(),
            );
            point("circle", cx - r, cy - r);
            point("circle", cx + r, cy + r);
        }
        "rect" => {
            let (x, y) = (num(n, "x").unwrap_or(0.0), num(n, "y").unwrap_or(0.0));
            point("rect", x, y);
            point(
                "rect",
                x + num(n, "width").unwrap(),
                y + num(n, "height").unwrap(),
            );
        }
        "polyline" => {
            for p in n.attribute("points").unwrap().split_whitespace() {
                let (x, y) = p.split_once(',').unwrap();
                point("polyline", x.parse().unwrap(), y.parse().unwrap());
            }
        }
        "path" => {
            let d = n.attribute("d").unwrap();
            let v: Vec<f64> = d
                .split(|c: char| c.is_ascii_alphabetic() || c == ',' || c.is_whitespace())
                .filter(|s| !s.is_empty())
                .map(|s| s.parse().unwrap())
                .collect();
            for p in v.chunks(2) {
                point("path", p[0], p[1]);
            }
        }
        "text" => {
            let content: String = n
                .children()
                .filter(|c| c.is_text())
                .filter_map(|c| c.text())
                .collect();
            let content = content.trim();
            let (x, y) = (num(n, "x").unwrap_or(0.0), num(n, "y").unwrap_or(0.0));
            let size = num(n, "font-size").unwrap_or(10.0);
            if rotates {
                // A rotated axis title: its anchor, and its height along y.
                point(&format!("text `{content}`"), x, y);
            } else {
                let anchor = n.attribute("text-anchor").unwrap_or("start");
                let (lo, hi) = text_extent(x, content.chars().count(), size, anchor);
                point(&format!("text `{content}`"), lo, y - size * 0.8);
                point(&format!("text `{content}`"), hi, y);
            }
        }
        _ => {}
    }
    for c in n.children().filter(|c| c.is_element()) {
        marks(c, at, out);
    }
}

#[test]
fn every_mark_and_text_of_the_motion_picture_is_on_the_canvas() {
    let tmp = tempfile::tempdir().unwrap();
    let files = [
        Path::new("examples/thesis/hop.egraph").to_path_buf(),
        Path::new("tests/robots/legbot.egraph").to_path_buf(),
        Path::new("tests/robots/arm.egraph").to_path_buf(),
        Path::new("tests/robots/tree.egraph").to_path_buf(),
    ];
    for file in &files {
        let svg = tmp.path().join("motion.svg");
        let o = Command::cargo_bin("egc")
            .unwrap()
            .arg("simulate")
            .arg(file)
            .arg("--svg")
            .arg(&svg)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{}: {}",
            file.display(),
            String::from_utf8_lossy(&o.stderr)
        );
        on_the_canvas(&svg, &file.display().to_string());
    }
}

/// Every mark and text of the SVG file `svg` is inside its view box.
fn on_the_canvas(svg: &Path, what: &str) {
    let text = std::fs::read_to_string(svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    let view: Vec<f64> = root
        .attribute("viewBox")
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    let (w, h) = (view[2], view[3]);
    let mut found = Vec::new();
    marks(root, (0.0, 0.0), &mut found);
    assert!(found.len() > 20, "{what}: {} marks", found.len());
    let outside: Vec<_> = found
        .iter()
        .filter(|(_, x, y)| !(-0.5..=w + 0.5).contains(x) || !(-0.5..=h + 0.5).contains(y))
        .collect();
    assert!(
        outside.is_empty(),
        "{what}: off the {w:.0} x {h:.0} canvas: {:?}",
        &outside[..outside.len().min(8)]
    );
}

/// The charts of learning: `curve.svg` of an experiment (both panels) and
/// `compare --svg` of two, on the floor robot and the thesis' hopper.
#[test]
fn the_learning_charts_are_on_the_canvas() {
    let tmp = tempfile::tempdir().unwrap();
    let legbot = tmp.path().join("legbot.egraph");
    // A learnable peak and something to maximise.
    std::fs::write(
        &legbot,
        std::fs::read_to_string("tests/robots/legbot.egraph")
            .unwrap()
            .replace("peak: 3)", "peak: learn 0 in [-5, 5])")
            + "maximize at Ee: torso.z;\n",
    )
    .unwrap();
    let mut dirs = Vec::new();
    for (k, file) in [legbot.as_path(), Path::new("examples/hop.egraph")]
        .iter()
        .enumerate()
    {
        let out = tmp.path().join(format!("exp-{k}"));
        let o = Command::cargo_bin("egc")
            .unwrap()
            .arg("learn")
            .arg(file)
            .args([
                "--runs",
                "2",
                "--evaluations",
                "40",
                "--missed-objective",
                "end",
                "-q",
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        on_the_canvas(
            &out.join("curve.svg"),
            &format!("{}: curve.svg", file.display()),
        );
        dirs.push(out);
    }
    let svg = tmp.path().join("compare.svg");
    let o = Command::cargo_bin("egc")
        .unwrap()
        .arg("compare")
        .args(&dirs)
        .arg("--svg")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    on_the_canvas(&svg, "compare --svg");
}
