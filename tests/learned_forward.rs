//! The shipped forward-hopping monopod (`examples/robots/monopod_forward.learned.egraph`)
//! goes at least 3 m forward in its 8 s on the foot alone, judged from `egc simulate
//! --out` alone: the centre of mass is computed here from each link's centre and the
//! masses read from `monopod.urdf`'s text (not through egc's URDF reader or the
//! simulator's `com.*`), and every row's contacts are read from the table, not from
//! `egc simulate`'s motion summary.

mod cli_common;

use std::collections::HashMap;

use cli_common::trajectory;

const LINKS: [&str; 4] = ["body", "thigh", "shank", "foot"];

/// Each link's `<mass value=...>`, from the URDF's text.
fn masses() -> HashMap<String, f64> {
    let urdf = std::fs::read_to_string("examples/robots/monopod.urdf").unwrap();
    let mut masses = HashMap::new();
    let mut link = None;
    for line in urdf.lines() {
        let line = line.trim();
        if let Some(rest) = line.strip_prefix("<link name=\"") {
            link = rest.split('"').next().map(String::from);
        }
        if let (Some(rest), Some(name)) = (line.strip_prefix("<mass value=\""), &link) {
            let value: f64 = rest.split('"').next().unwrap().parse().unwrap();
            masses.insert(name.clone(), value);
        }
    }
    assert_eq!(masses.len(), LINKS.len(), "{masses:?}");
    masses
}

#[test]
fn the_learned_monopod_hops_three_metres_forward_on_its_foot_alone() {
    let m = masses();
    let total: f64 = m.values().sum();
    let rows = trajectory("examples/robots/monopod_forward.learned.egraph");
    let com_x = |r: &HashMap<String, f64>| {
        LINKS
            .iter()
            .map(|l| m[*l] * r[&format!("{l}.x")])
            .sum::<f64>()
            / total
    };
    // The simulator's com.x agrees with the one computed here.
    for r in &rows {
        assert!((com_x(r) - r["com.x"]).abs() < 1e-9, "at {}", r["t"]);
    }
    // Nothing but the foot touches the floor, at any step.
    for r in &rows {
        for l in &LINKS[..3] {
            assert_eq!(r[&format!("contact({l})")], 0.0, "{l} at {}", r["t"]);
        }
    }
    // It lands, and it keeps landing: the foot touches down again and again, with
    // flights between.
    let landings = rows
        .windows(2)
        .filter(|w| w[0]["contact(foot)"] == 0.0 && w[1]["contact(foot)"] > 0.0)
        .count();
    assert!(landings >= 10, "{landings} landings");
    // At least 3 m forward, within the 8 s of the run.
    let (first, last) = (&rows[0], &rows[rows.len() - 1]);
    let forward = com_x(last) - com_x(first);
    eprintln!(
        "{forward:.3} m forward in {:.3} s, {landings} landings",
        last["t"]
    );
    assert!(last["t"] <= 8.0 + 1e-9);
    assert!(forward >= 3.0, "{forward} m forward");
}
