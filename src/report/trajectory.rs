//! The trajectory table of `egc simulate --out`: one row a step, state names through the
//! one table of them, then contacts, then the ports.

use crate::exec::episode::Episode;
use crate::graph::Program;
use crate::sim::Signal;
use crate::sim::names::Names;

/// The state columns of `--out` (values through the state-name table), then the
/// contacts, then one column per port. New columns go after the first release's ones,
/// whose order outside tools rely on.
const STATE_COLUMNS: &[&str] = &[
    "t",
    "L0.x",
    "L0.y",
    "L0.z",
    "L0.vx",
    "L0.vy",
    "L0.vz",
    "L0.wx",
    "L0.wy",
    "L0.wz",
    "L0.R33",
    "J1.q",
    "J2.q",
    "J3.q",
    "J1.dq",
    "J2.dq",
    "J3.dq",
    "J1.u",
    "J2.u",
    "J3.u",
    "tramp.z",
    "tramp.vz",
    "height",
    "top",
    "clearance",
];
const LATER_COLUMNS: &[&str] = &[
    "L0.R13", "com.x", "com.y", "com.z", "com.vx", "com.vy", "com.vz", "mom.wx", "mom.wy", "mom.wz",
];

/// The state columns of a robot: the first release's table with its root link and
/// joints in the hopper's places (for the hopper, that table exactly), then, for any
/// other robot, every other link's centre of mass.
fn columns(names: &Names) -> (Vec<String>, Vec<String>) {
    let root = names.links.first().map_or("L0", |l| l.name.as_str());
    let rename = |c: &&str| -> Vec<String> {
        match c.split_once('.') {
            Some(("L0", q)) => vec![format!("{root}.{q}")],
            // `J1.q` stands for every joint's `q`, in order.
            Some(("J1", q)) => names
                .joints
                .iter()
                .map(|j| format!("{}.{q}", j.name))
                .collect(),
            Some(("J2" | "J3", _)) => Vec::new(),
            _ => vec![c.to_string()],
        }
    };
    let first = STATE_COLUMNS.iter().flat_map(rename).collect();
    let mut later: Vec<String> = LATER_COLUMNS.iter().flat_map(rename).collect();
    if names != Names::hopper() {
        for l in names.links.iter().skip(1) {
            later.extend(["x", "y", "z"].map(|q| format!("{}.{q}", l.name)));
        }
    }
    (first, later)
}

/// The CSV text of a run's trajectory.
pub fn csv(program: &Program, episode: &Episode) -> std::io::Result<Vec<u8>> {
    let names = Names::of(&program.world.robot);
    let (first_names, later_names) = columns(&names);
    let resolve = |n: &String| names.resolve(n).expect("the columns are state names");
    let first: Vec<Signal> = first_names.iter().map(resolve).collect();
    let later: Vec<Signal> = later_names.iter().map(resolve).collect();
    let mut buf = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut buf);
        let mut header = first_names.clone();
        header.extend(names.links.iter().map(|l| format!("contact({})", l.name)));
        header.extend(later_names.iter().cloned());
        header.extend(program.graph.ports.iter().map(|p| p.name.clone()));
        w.write_record(&header)?;
        for s in &episode.trajectory {
            let o = &s.obs;
            let mut row: Vec<f64> = first.iter().map(|&sig| o.get(sig)).collect();
            row.extend(o.contact.iter().map(|&c| if c { 1.0 } else { 0.0 }));
            row.extend(later.iter().map(|&sig| o.get(sig)));
            row.extend(&s.ports);
            w.write_record(row.iter().map(|v| format!("{v:?}")))?;
        }
        w.flush()?;
    }
    Ok(buf)
}
