//! What identifies a run's result: the egc that learned it, the input and the plan it
//! was learned from, and its index. Every checkpoint carries one, so that a result found
//! in a directory can be told from one of another experiment (by shards, `merge` and
//! `--resume`).

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::learn::Optimizer;

use super::run_files::Checkpoint;
use super::{Error, Experiment, Kind, Plan, RunFiles};

/// egc's version, as its stamps record it.
pub const EGC_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The plan of an experiment of either kind (`learn`'s [`Plan`], `evolve`'s), as its
/// shards, stamps and merge see it: so that one body of code lays out, checks and merges
/// the directories of both.
pub trait KindPlan: Clone + Serialize + DeserializeOwned {
    /// The kind of experiment this is the plan of.
    const KIND: Kind;
    /// The experiment's independent runs.
    fn runs(&self) -> usize;
    /// The file as it was given.
    fn file(&self) -> &str;
    fn file_mut(&mut self) -> &mut String;
}

impl KindPlan for Plan {
    const KIND: Kind = Kind::Learn;
    fn runs(&self) -> usize {
        self.runs
    }
    fn file(&self) -> &str {
        &self.file
    }
    fn file_mut(&mut self) -> &mut String {
        &mut self.file
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stamp<P = Plan> {
    /// The version of egc that learned the run.
    pub egc: String,
    /// SHA-256 of `input.egraph`, in hex.
    pub input_sha256: String,
    /// SHA-256 of each robot file `input.egraph` imports, in the order it imports
    /// them: the result depends on them as much as on the input. Absent for a file
    /// that imports none (so its stamps are what they were before robots counted).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robots_sha256: Vec<String>,
    /// The experiment's plan (`settings.json`).
    pub plan: P,
    pub run: usize,
}

/// A robot file an experiment's input imports: its name (as messages show it) and
/// the SHA-256 of its text.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotFile {
    pub name: String,
    pub sha256: String,
}

/// The robot files a checked file imports, for its experiment's stamps.
pub fn robot_files(checked: &crate::check::Checked) -> Vec<RobotFile> {
    checked
        .imports
        .iter()
        .map(|i| RobotFile {
            name: i.name.clone(),
            sha256: sha256_hex(i.text.as_bytes()),
        })
        .collect()
}

/// What differs between the robot files `now` and those a run's stamp holds (`then`),
/// the run called `no`.
pub fn robot_differences(now: &[RobotFile], then: &[String], no: &str) -> Option<String> {
    let hashes: Vec<&str> = now.iter().map(|r| r.sha256.as_str()).collect();
    if hashes == then.iter().map(String::as_str).collect::<Vec<_>>() {
        return None;
    }
    if now.len() != then.len() {
        return Some(format!(
            "`input.egraph` imports {} robot file(s), {no} was learned with {}",
            now.len(),
            then.len()
        ));
    }
    let differ: Vec<String> = now
        .iter()
        .zip(then)
        .filter(|(r, t)| r.sha256 != **t)
        .map(|(r, t)| {
            format!(
                "robot file `{}` is not the one {no} was learned with (SHA-256 {:.12}..., the run's {:.12}...)",
                r.name, r.sha256, t
            )
        })
        .collect();
    Some(differ.join("; "))
}

/// SHA-256 of `bytes`, in lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The settings in which plans `a` and `b` differ, each named with both values, the
/// plans called by `names`: ``"`budget.evaluations` is 60 there, 40 here"``. The file's
/// name as given is no setting: shards on different machines may spell its path
/// differently, and the input itself is compared by content.
pub(crate) fn plan_differences<P: KindPlan>(a: &P, b: &P, names: [&str; 2]) -> Vec<String> {
    let value = |p: &P| {
        let mut p = p.clone();
        p.file_mut().clear();
        serde_json::to_value(p).expect("plain data")
    };
    let mut out = Vec::new();
    differences("", &value(a), &value(b), &mut out);
    out.into_iter()
        .map(|(path, a, b)| format!("`{path}` is {a} {}, {b} {}", names[0], names[1]))
        .collect()
}

/// A differing value: its path, and the value in each plan.
type Difference = (String, serde_json::Value, serde_json::Value);

/// Walk two JSON values: objects with the same keys field by field, anything else whole.
fn differences(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
    out: &mut Vec<Difference>,
) {
    use serde_json::Value::Object;
    match (a, b) {
        (Object(x), Object(y)) if x.keys().eq(y.keys()) => {
            for (key, va) in x {
                let name = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                differences(&name, va, &y[key], out);
            }
        }
        _ if a != b => out.push((path.to_string(), a.clone(), b.clone())),
        _ => {}
    }
}

impl Experiment {
    /// Check that every run checkpointed so far was learned from this directory's input
    /// and settings (an experiment to resume or merge), naming what differs.
    pub fn verify_runs(&self) -> Result<(), Error> {
        for run in 0..self.plan.runs {
            if let Some(cp) = RunFiles::new(&self.runs_dir(), run).read()? {
                self.verify(run, &cp)?;
            }
        }
        Ok(())
    }

    /// Check run `run`'s checkpoint against this experiment. A checkpoint written before
    /// runs were stamped can show only its number of parameters.
    pub(super) fn verify(&self, run: usize, cp: &Checkpoint) -> Result<(), Error> {
        let mut what = Vec::new();
        let no = super::RunNo {
            index: run,
            runs: self.plan.runs,
        };
        if let Some(stamp) = &cp.stamp {
            if stamp.input_sha256 != self.input_sha256 {
                what.push(format!(
                    "`input.egraph` is not the file {no} was learned from (SHA-256 {:.12}..., the run's {:.12}...)",
                    self.input_sha256, stamp.input_sha256
                ));
            }
            if let Some(d) = robot_differences(&self.robots, &stamp.robots_sha256, &no.to_string())
            {
                what.push(d);
            }
            let names = ["in `settings.json`", "in the run"];
            let differ = plan_differences(&self.plan, &stamp.plan, names);
            if !differ.is_empty() {
                what.push(format!(
                    "`settings.json` is not what {no} was learned with: {}",
                    differ.join(", ")
                ));
            }
        }
        let dimension = cp.learner.optimizer().best().map(|(x, _)| x.len());
        if let Some(n) = dimension.filter(|&n| n != self.bounds.dimension()) {
            what.push(format!(
                "`input.egraph` has {} parameters, {no}'s state {n}",
                self.bounds.dimension()
            ));
        }
        // The stamp and the learner's state each say which run the file holds: either
        // may be what disagrees, and the message names the one that does.
        let stamped = cp.stamp.as_ref().map_or(cp.learner.run(), |s| s.run);
        let learner = cp.learner.run();
        let file = format!("`runs/run-{run:02}.json`, {no}'s file,");
        let other = |index| super::RunNo {
            index,
            runs: self.plan.runs,
        };
        if stamped != run {
            what.push(format!("{file} holds {}", other(stamped)));
        } else if learner != run {
            what.push(format!(
                "{file} is stamped as {no} but its learner's state (`learner.run`) is {}'s",
                other(learner)
            ));
        }
        match what.is_empty() {
            true => Ok(()),
            false => Err(Error::Disagrees {
                dir: self.dir.clone(),
                what: what.join("; "),
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Request;

    fn plan(request: &Request, file: &str) -> Plan {
        Plan::new(request, &crate::graph::LearnSettings::default(), file).expect("a plan")
    }

    #[test]
    fn the_hash_is_sha256() {
        // FIPS 180-2's example.
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[test]
    fn differences_name_each_setting_with_both_values_and_ignore_the_file_name() {
        let a = plan(&Request::default(), "hop.egraph");
        let b = plan(
            &Request {
                seed: Some(2),
                evaluations: Some(60),
                ..Request::default()
            },
            "/elsewhere/hop.egraph",
        );
        let names = ["there", "here"];
        assert!(plan_differences(&a, &a, names).is_empty());
        let mut renamed = a.clone();
        renamed.file = "other.egraph".into();
        assert!(plan_differences(&a, &renamed, names).is_empty());
        assert_eq!(
            plan_differences(&a, &b, names),
            [
                r#"`budget` is {"generations":400} there, {"evaluations":60} here"#,
                "`settings.seed` is 1 there, 2 here",
            ]
        );
    }
}
