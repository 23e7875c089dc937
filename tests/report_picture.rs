//! The film strip of the shipped learned hop: frames where the motion is, every event
//! among them, and a layout in which no frame overlaps its neighbour or leaves the
//! picture.

use egc::exec::episode::{EpisodeOptions, run_episode};
use egc::report::picture::{View, every_frame, link_segments_in};
use egc_plot::film::{FilmLayout, Pick, pick_frames, place};

#[test]
fn the_learned_hop_film_shows_the_motion_and_fits() {
    let src = std::fs::read_to_string("examples/hop.learned.egraph").unwrap();
    let checked = egc::check::check_source(&src);
    let program = checked.program.expect("the shipped example checks");
    let options = EpisodeOptions {
        record: true,
        stop_at_objective: false,
    };
    let episode = run_episode(&program, &program.graph.initial_params(), options).unwrap();
    let all = every_frame(&program, &episode);
    assert_eq!(all.len(), episode.trajectory.len());
    let pick = Pick::default();
    let picked = pick_frames(&all, pick);
    let frames = &picked.frames;
    assert!(
        frames.len() <= pick.max_frames && frames.len() >= 10,
        "{frames:?}"
    );
    assert!(picked.min_change >= pick.min_change);

    // Every event's frame is drawn: the first step at or after the event.
    for &(_, t) in &episode.events {
        let k = all.iter().position(|f| f.t >= t - 1e-9).unwrap();
        assert!(frames.contains(&k), "the frame of the event at {t} s");
    }
    // Between two frames drawn the pose moved by the threshold, unless the later one
    // is an event's or the last.
    for w in frames.windows(2) {
        let (a, b) = (&all[w[0]], &all[w[1]]);
        if b.events.is_empty() && w[1] + 1 != all.len() {
            assert!(
                b.change_from(a) > picked.min_change,
                "{} s -> {} s",
                a.t,
                b.t
            );
        }
    }
    // And no step between two frames drawn had moved past the threshold: a frame is
    // drawn at the first step that does.
    for w in frames.windows(2) {
        let a = &all[w[0]];
        for f in &all[w[0] + 1..w[1]] {
            assert!(f.change_from(a) <= picked.min_change + 1e-12, "{} s", f.t);
        }
    }

    let chosen: Vec<_> = frames.iter().map(|&i| all[i].clone()).collect();
    let layout = FilmLayout::default();
    let p = place(&chosen, layout);
    for w in p.cells.windows(2) {
        if w[0].row == w[1].row {
            assert!(w[0].x1 < w[1].x0, "{w:?}");
        }
    }
    for (f, c) in chosen.iter().zip(&p.cells) {
        assert!(0.0 <= c.x0 && c.x1 <= p.width, "{c:?}");
        for &((xa, za), (xb, zb)) in &f.links {
            for (x, z) in [(xa, za), (xb, zb)] {
                let px = c.origin + x * layout.scale;
                assert!(c.x0 < px && px < c.x1, "{} s: {px} outside {c:?}", f.t);
                let y = p.y(c.row, z, layout.scale);
                assert!(p.rows[c.row].top < y && y < p.bottom(c.row, layout.scale));
            }
        }
    }
    // Rows follow each other without overlapping, and the last ends inside the picture.
    for w in p.rows.windows(2) {
        assert!(w[0].top < w[1].top);
    }
    for (i, r) in p.rows.iter().enumerate() {
        let next = p.rows.get(i + 1).map_or(p.height, |n| n.top);
        assert!(p.bottom(i, layout.scale) < next, "{r:?}");
    }
}

/// The distance from `q` to the segment `s`.
fn off_segment(s: ((f64, f64), (f64, f64)), q: (f64, f64)) -> f64 {
    let ((ax, az), (bx, bz)) = s;
    let (dx, dz) = (bx - ax, bz - az);
    let len2 = dx * dx + dz * dz;
    let t = if len2 > 0.0 {
        (((q.0 - ax) * dx + (q.1 - az) * dz) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q.0 - ax - t * dx).hypot(q.1 - az - t * dz)
}

/// For the hopper, a floor robot with a box torso and a sphere foot, the monopod, a
/// fixed arm and a 3-D tree: in every frame drawn, each link's segment starts on its
/// parent's, so that the links are joined whatever their shapes; each is drawn in the
/// plane of its largest motion (x-z for the planar ones).
#[test]
fn the_links_of_every_frame_are_joined() {
    let files = [
        ("examples/thesis/hop.egraph", None),
        ("examples/robots/monopod.egraph", None),
        ("tests/robots/arm.egraph", None),
        ("tests/robots/tree.egraph", None),
        ("tests/robots/legbot.egraph", None),
    ];
    for (name, text) in files {
        let src = text.map_or_else(|| std::fs::read_to_string(name).unwrap(), str::to_string);
        let checked = egc::check::check_source_at(&src, Some(std::path::Path::new(name)));
        let program = checked.program.unwrap_or_else(|| panic!("{name} checks"));
        let options = EpisodeOptions {
            record: true,
            stop_at_objective: false,
        };
        let episode = run_episode(&program, &program.graph.initial_params(), options).unwrap();
        let robot = &program.world.robot;
        // The plane drawn: x-z for a planar robot, a unit direction for any.
        let view = View::of(episode.trajectory.iter().map(|s| &s.obs));
        let [ux, uy] = view.across;
        assert!((ux.hypot(uy) - 1.0).abs() < 1e-12, "{name}: {view:?}");
        if name.contains("hop.egraph") || name.contains("monopod") {
            assert_eq!(view, View::X, "{name}");
        }
        for step in episode.trajectory.iter().step_by(50) {
            let segments = link_segments_in(robot, &step.obs, view);
            for (k, s) in segments.iter().enumerate().skip(1) {
                let parent = robot.joints[k - 1].parent;
                let gap = off_segment(segments[parent], s.0);
                assert!(
                    gap < 1e-9,
                    "{name}: link {k} starts {gap} m off its parent at {} s",
                    step.obs.t
                );
            }
        }
    }
}
