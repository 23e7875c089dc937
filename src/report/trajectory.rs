//! The trajectory table of `egc simulate --out`: one row a step, state names through the
//! one table of them, then contacts, then the ports.

use crate::exec::episode::Episode;
use crate::graph::Program;
use crate::sim::{Signal, names};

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

/// The CSV text of a run's trajectory.
pub fn csv(program: &Program, episode: &Episode) -> std::io::Result<Vec<u8>> {
    let signals: Vec<Signal> = STATE_COLUMNS
        .iter()
        .chain(LATER_COLUMNS)
        .map(|n| {
            names::Names::hopper()
                .resolve(n)
                .expect("the columns are state names")
        })
        .collect();
    let (first, later) = signals.split_at(STATE_COLUMNS.len());
    let mut buf = Vec::new();
    {
        let mut w = csv::Writer::from_writer(&mut buf);
        let mut header: Vec<String> = STATE_COLUMNS.iter().map(|s| s.to_string()).collect();
        header.extend(names::LINKS.iter().map(|(l, _)| format!("contact({l})")));
        header.extend(LATER_COLUMNS.iter().map(|s| s.to_string()));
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
