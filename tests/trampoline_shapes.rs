//! The trampoline holds every kind of contact shape, not only the hopper's cylinders: a
//! one-link robot of each shape, dropped onto `ground = trampoline`, sinks into it, is
//! thrown back up, and at no time falls through it.

mod cli_common;

/// `egc simulate` on a one-link robot of `shape` dropped from 1 m for 2 s: its z and
/// `contact(LINK)` at every step.
fn drop(shape: &str) -> Vec<(f64, bool)> {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("drop.egraph");
    let text = format!(
        "robot lump {{\n    base = floating;\n    link lump (mass: 5, shape: {shape});\n}}\n\
         world lump {{\n    ground = trampoline;\n    lump.z0 = 1.0;\n    duration = 2.0;\n}}\n\
         start Es;\nend Ee when t > 5;\nEs -> Ee;\n"
    );
    std::fs::write(&file, text).unwrap();
    cli_common::trajectory(&file)
        .iter()
        .map(|row| (row["lump.z"], row["contact(lump)"] != 0.0))
        .collect()
}

#[test]
fn every_shape_is_held_and_thrown_back_by_the_trampoline() {
    for shape in [
        "cylinder(0.1, 0.4)",
        "capsule(0.1, 0.3)",
        "sphere(0.15)",
        "box(0.4, 0.2, 0.2)",
        "box(0.2, 0.2, 0.2)",
    ] {
        let run = drop(shape);
        let lowest = run.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
        // Free fall for 2 s would take it 19.6 m down.
        assert!(
            lowest > -1.0,
            "{shape}: falls through, down to z = {lowest}"
        );
        let first = run
            .iter()
            .position(|r| r.1)
            .expect("it touches the trampoline");
        let bottom = run[first..].iter().position(|r| r.0 == lowest).unwrap();
        let after = run[first + bottom..]
            .iter()
            .map(|r| r.0)
            .fold(f64::MIN, f64::max);
        assert!(
            after > lowest + 0.1,
            "{shape}: not thrown back up (lowest {lowest}, highest after it {after})"
        );
    }
}
