//! The trajectory table of `egc simulate --out`: one row a step, state names through the
//! one table of them, then contacts, then the ports.

use crate::exec::episode::Episode;
use crate::graph::Program;
use crate::sim::names::Names;
use crate::sim::{Observation, Signal};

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

const VELOCITIES: &[&str] = &["vx", "vy", "vz", "wx", "wy", "wz"];
const ROTATION: &[&str] = &[
    "R11", "R12", "R13", "R21", "R22", "R23", "R31", "R32", "R33",
];

/// The state columns of a robot: the first release's table with its root link and
/// joints in the hopper's places (for the hopper, that table exactly), then, for any
/// other robot, every other link's centre of mass, then the other links' velocities
/// and angular velocities, then every link's orientation (`R11`..`R33`, the root's
/// `R13` and `R33` being in the table already).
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
        // Then what the language reads of every link besides (`arm.vz`, `arm.R33`):
        // the other links' velocities, and every link's orientation.
        for l in names.links.iter().skip(1) {
            later.extend(VELOCITIES.iter().map(|q| format!("{}.{q}", l.name)));
        }
        for (k, l) in names.links.iter().enumerate() {
            let had = |q: &&str| k == 0 && (*q == "R13" || *q == "R33");
            later.extend(
                ROTATION
                    .iter()
                    .filter(|q| !had(q))
                    .map(|q| format!("{}.{q}", l.name)),
            );
        }
    }
    (first, later)
}

/// The trajectory table written row by row as a run goes (`egc simulate --out` streams
/// it, so a long run is never held whole): the header, then one row a step.
pub struct Rows<W: std::io::Write> {
    out: csv::Writer<W>,
    first: Vec<Signal>,
    later: Vec<Signal>,
    row: Vec<f64>,
}

impl<W: std::io::Write> Rows<W> {
    /// Start the table of a run of `program` on `out`, with its header.
    pub fn new(program: &Program, out: W) -> std::io::Result<Self> {
        let names = Names::of(&program.world.robot);
        let (first_names, later_names) = columns(&names);
        let resolve = |n: &String| names.resolve(n).expect("the columns are state names");
        let mut w = csv::Writer::from_writer(out);
        let mut header = first_names.clone();
        header.extend(names.links.iter().map(|l| format!("contact({})", l.name)));
        header.extend(later_names.iter().cloned());
        header.extend(program.graph.ports.iter().map(|p| p.name.clone()));
        w.write_record(&header)?;
        Ok(Rows {
            out: w,
            first: first_names.iter().map(resolve).collect(),
            later: later_names.iter().map(resolve).collect(),
            row: Vec::new(),
        })
    }

    /// The row of one step: the state at `o.t`, and the port outputs held from then.
    pub fn step(&mut self, o: &Observation, ports: &[f64]) -> std::io::Result<()> {
        self.row.clear();
        self.row.extend(self.first.iter().map(|&sig| o.get(sig)));
        self.row
            .extend(o.contact.iter().map(|&c| if c { 1.0 } else { 0.0 }));
        self.row.extend(self.later.iter().map(|&sig| o.get(sig)));
        self.row.extend(ports);
        self.out
            .write_record(self.row.iter().map(|v| format!("{v:?}")))?;
        Ok(())
    }

    /// The table is complete: flush it, and give back what it was written on.
    pub fn finish(self) -> std::io::Result<W> {
        self.out
            .into_inner()
            .map_err(|e| std::io::Error::other(e.to_string()))
    }
}

/// The CSV text of a recorded run's trajectory.
pub fn csv(program: &Program, episode: &Episode) -> std::io::Result<Vec<u8>> {
    let mut rows = Rows::new(program, Vec::new())?;
    for s in &episode.trajectory {
        rows.step(&s.obs, &s.ports)?;
    }
    rows.finish()
}
