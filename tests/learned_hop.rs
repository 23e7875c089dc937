//! The shipped learned hop (`examples/hop.learned.egraph`) is a clean hop, judged from
//! `egc simulate --out` alone, with the centre of mass computed here from the base pose
//! and the joint angles (the links' lengths and Table E.1's masses, the chain hanging
//! along -z at q = 0), independently of the simulator's kinematics and of
//! `egc simulate`'s own motion summary.

mod cli_common;

use std::collections::HashMap;
use std::f64::consts::PI;

/// Table E.1: mass [kg] and length [m] of L0..L3.
const MASS: [f64; 4] = [2.75, 2.10, 2.10, 1.20];
const LENGTH: [f64; 4] = [0.25, 0.70, 0.70, 0.40];
/// Table E.2: joint ranges [rad].
const RANGE: [(f64, f64); 3] = [
    (-PI / 2.0, 0.0),
    (PI / 15.0, 11.5 * PI / 15.0),
    (-5.0 * PI / 6.0, 0.0),
];

struct Row(HashMap<String, f64>);

impl Row {
    fn get(&self, k: &str) -> f64 {
        *self.0.get(k).unwrap_or_else(|| panic!("no column `{k}`"))
    }
    fn touching(&self) -> bool {
        (0..4).any(|k| self.get(&format!("contact(L{k})")) > 0.0)
    }
}

/// Planar forward kinematics in the x-z plane: L0's pitch φ from R13 = sin φ and
/// R33 = cos φ, each link's axis along (-sin φ_k, -cos φ_k) below its top end, φ_k the
/// sum of the joint angles above it. Returns (com.x, com.z, z of L0's top minus z of
/// L3's tip).
fn forward(r: &Row) -> (f64, f64, f64) {
    let mut phi = r.get("L0.R13").atan2(r.get("L0.R33"));
    let mut top = (
        r.get("L0.x") + phi.sin() * LENGTH[0] / 2.0,
        r.get("L0.z") + phi.cos() * LENGTH[0] / 2.0,
    );
    let head = top.1;
    let (mut cx, mut cz) = (0.0, 0.0);
    for k in 0..4 {
        if k > 0 {
            phi += r.get(&format!("J{k}.q"));
        }
        let bottom = (top.0 - LENGTH[k] * phi.sin(), top.1 - LENGTH[k] * phi.cos());
        cx += MASS[k] * (top.0 + bottom.0) / 2.0;
        cz += MASS[k] * (top.1 + bottom.1) / 2.0;
        top = bottom;
    }
    let m: f64 = MASS.iter().sum();
    (cx / m, cz / m, head - top.1)
}

fn trajectory(file: &str) -> Vec<Row> {
    cli_common::trajectory(file).into_iter().map(Row).collect()
}

#[test]
fn the_learned_hop_is_a_clean_hop() {
    let rows = trajectory("examples/hop.learned.egraph");
    // The simulator's com.z agrees with the independent one.
    for r in &rows {
        let (cx, cz, _) = forward(r);
        assert!((cx - r.get("com.x")).abs() < 1e-9 && (cz - r.get("com.z")).abs() < 1e-9);
    }
    // No joint more than 0.3 rad past its range at any time.
    for r in &rows {
        for (j, (lo, hi)) in RANGE.iter().enumerate() {
            let q = r.get(&format!("J{}.q", j + 1));
            assert!(
                q >= lo - 0.3 && q <= hi + 0.3,
                "J{} = {q} at {}",
                j + 1,
                r.get("t")
            );
        }
    }
    // After the first landing: a flight of >= 0.3 s with no link touching.
    let first = rows.iter().position(Row::touching).expect("it lands");
    let mut clean = false;
    let mut k = first;
    while k < rows.len() {
        if rows[k].touching() {
            k += 1;
            continue;
        }
        let start = k;
        while k < rows.len() && !rows[k].touching() {
            k += 1;
        }
        let end = k.min(rows.len() - 1);
        let duration = rows[end].get("t") - rows[start - 1].get("t");
        let flight = &rows[start - 1..end];
        let apex = flight
            .iter()
            .max_by(|a, b| forward(a).1.total_cmp(&forward(b).1))
            .unwrap();
        let rise = forward(apex).1 - forward(&flight[0]).1;
        let (upright, extent) = (apex.get("L0.R33"), forward(apex).2);
        eprintln!(
            "flight {:.3}-{:.3} s: {duration:.3} s, rise {rise:.3} m, R33 {upright:.3}, extent {extent:.3} m",
            rows[start - 1].get("t"),
            rows[end].get("t")
        );
        clean |= duration >= 0.3 && rise >= 0.1 && upright >= 0.9 && extent >= 1.5;
    }
    assert!(clean, "no flight is a clean hop");
}
