//! `egc evolve --run-index` and `egc merge` on an evolution: its runs grown as shards,
//! in any order, merge to what one `egc evolve` of all runs writes, byte for byte; a
//! missing run is named with the job array that grows it; shards of other settings, of
//! another input or of a learning experiment are refused; hand-edited and stale run
//! files are errors, never panics; an interrupted shard goes on where it stopped, and
//! `--resume` finishes an evolution begun as shards.

mod cli_common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use cli_common::{egc, heavier, interrupted, monopod, read, resume, short_hop, stderr, succeeded};

/// Three runs of one mutated structure each, at a budget a test can afford.
const BUDGET: [&str; 8] = [
    "--runs",
    "3",
    "--evaluations",
    "40",
    "--structures",
    "1",
    "--jobs",
    "1",
];

/// `egc evolve` at [`BUDGET`], but for the flags `extra` gives again.
fn evolve(file: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = egc();
    c.arg("evolve")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet");
    for pair in BUDGET.chunks(2) {
        if !extra.contains(&pair[0]) {
            c.args(pair);
        }
    }
    c.args(extra);
    c
}

fn shard(file: &Path, out: &Path, run: usize, extra: &[&str]) -> Output {
    evolve(
        file,
        out,
        &[&["--run-index", &run.to_string()][..], extra].concat(),
    )
    .output()
    .unwrap()
}

fn merge(dir: &Path) -> Output {
    egc().arg("merge").arg(dir).output().unwrap()
}

/// Every file under `dir` (hidden ones too) by its path inside, with its text;
/// `summary.json` without its two lines that describe the machines, not the search.
fn files(dir: &Path) -> BTreeMap<PathBuf, String> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                out.insert(path.strip_prefix(root).unwrap().to_path_buf(), read(&path));
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    let summary = out.get_mut(Path::new("summary.json")).expect("a summary");
    *summary = summary
        .lines()
        .filter(|l| !l.starts_with("  \"wall_time_s\": ") && !l.starts_with("  \"jobs\": "))
        .collect::<Vec<_>>()
        .join("\n");
    out
}

fn assert_same(a: &Path, b: &Path) {
    let (a, b) = (files(a), files(b));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, text) in &a {
        assert!(text == &b[name], "{} differs", name.display());
    }
}

/// Refused with exit 2, saying `what`.
fn refused(o: &Output, what: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    assert!(stderr(o).contains(what), "{}", stderr(o));
    assert!(!stderr(o).contains("panicked"), "{}", stderr(o));
}

#[test]
fn shards_grown_in_any_order_merge_to_what_one_evolve_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let whole = tmp.path().join("whole");
    let shards = tmp.path().join("shards");
    succeeded(&evolve(&file, &whole, &[]).output().unwrap());

    for run in [2, 0] {
        let o = shard(&file, &shards, run, &[]);
        succeeded(&o);
        assert!(stderr(&o).contains("`egc merge"), "{}", stderr(&o));
    }
    let o = merge(&shards);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("1 of the 3 runs are not finished")
            && stderr(&o).contains("evolve just those (`--run-index` each)")
            && stderr(&o).contains("--array=1"),
        "{}",
        stderr(&o)
    );
    assert!(!shards.join("summary.json").exists());

    succeeded(&shard(&file, &shards, 1, &[]));
    let o = merge(&shards);
    succeeded(&o);
    assert!(stderr(&o).contains("merged 3 runs"), "{}", stderr(&o));
    assert_same(&whole, &shards);
    for name in ["summary.json", "lineage.csv", "best.egraph"] {
        assert!(shards.join(name).exists(), "{name}");
    }

    // A finished run's shard again does nothing; a second merge changes nothing.
    let o = shard(&file, &shards, 1, &[]);
    succeeded(&o);
    assert!(stderr(&o).contains("nothing to do"), "{}", stderr(&o));
    let before = read(&shards.join("summary.json"));
    succeeded(&merge(&shards));
    assert_eq!(before, read(&shards.join("summary.json")));
}

#[test]
fn shards_of_other_settings_input_or_kind_do_not_mix() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let shards = tmp.path().join("shards");
    succeeded(&shard(&file, &shards, 0, &[]));
    let settings = read(&shards.join("settings.json"));

    refused(
        &shard(&file, &shards, 1, &["--seed", "2"]),
        "its settings differ: `learn.settings.seed` is 1 there, 2 here",
    );
    refused(
        &shard(&file, &shards, 1, &["--structures", "2"]),
        "`structures` is 1 there, 2 here",
    );
    let other = tmp.path().join("other.egraph");
    std::fs::write(
        &other,
        read(&file).replace("duration = 0.9;", "duration = 0.8;"),
    )
    .unwrap();
    refused(&shard(&other, &shards, 1, &[]), "its `input.egraph` is not");
    refused(
        &shard(&file, &shards, 3, &[]),
        "`--run-index 3` is not a run of this experiment",
    );
    let learn = egc()
        .arg("learn")
        .arg(&file)
        .arg("--out")
        .arg(&shards)
        .args(["--quiet", "--runs", "3", "--evaluations", "40"])
        .args(["--run-index", "1"])
        .output()
        .unwrap();
    refused(&learn, "holds an evolution (`egc evolve`)");
    // Nothing of the refused shards is left behind.
    assert_eq!(settings, read(&shards.join("settings.json")));
    assert!(!shards.join("runs/run-01.json").exists());

    let learned = tmp.path().join("learned");
    let o = egc()
        .arg("learn")
        .arg(&file)
        .arg("--out")
        .arg(&learned)
        .args([
            "--quiet",
            "--runs",
            "3",
            "--generations",
            "1",
            "--run-index",
            "0",
        ])
        .output()
        .unwrap();
    succeeded(&o);
    refused(
        &shard(&file, &learned, 1, &[]),
        "holds a learning experiment (`egc learn`)",
    );
}

/// `path`'s JSON, edited by `edit`.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut value: serde_json::Value = serde_json::from_str(&read(path)).unwrap();
    edit(&mut value);
    std::fs::write(path, serde_json::to_string(&value).unwrap()).unwrap();
}

#[test]
fn hand_edited_and_stale_shard_files_are_errors_not_panics() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let shards = tmp.path().join("shards");
    for run in 0..3 {
        succeeded(&shard(&file, &shards, run, &[]));
    }
    let runs = shards.join("runs");
    let checkpoint = |run: usize| runs.join(format!("run-{run:02}.json"));
    let keep = |run: usize| read(&checkpoint(run));
    let (zero, one) = (keep(0), keep(1));

    // A run's stamp of other settings, as if `settings.json` had been edited since.
    edit_json(&checkpoint(1), |v| {
        v["stamp"]["plan"]["structures"] = 2.into();
    });
    refused(
        &merge(&shards),
        "`settings.json` is not what run 2/3 was grown with: `structures` is 1 in `settings.json`, 2 in the run",
    );
    refused(
        &shard(&file, &shards, 1, &[]),
        "`settings.json` is not what run 2/3 was grown with",
    );
    let o = resume("evolve", &shards);
    refused(&o, "`settings.json` is not what run 2/3 was grown with");

    // Run 1's file holding run 0, its stamp only saying another index, garbage.
    std::fs::write(checkpoint(1), &zero).unwrap();
    refused(&merge(&shards), "it holds run 0, not run 1");
    std::fs::write(checkpoint(1), &one).unwrap();
    edit_json(&checkpoint(1), |v| v["stamp"]["run"] = 2.into());
    refused(&merge(&shards), "is stamped as run 3/3");
    std::fs::write(checkpoint(1), "{\"run\": 1, \"seed\": -1").unwrap();
    refused(&merge(&shards), "runs/run-01.json` is damaged");
    std::fs::write(checkpoint(1), &one).unwrap();

    // A log cut short of what its checkpoint vouches for.
    let log = runs.join("run-02.evals.csv");
    let text = read(&log);
    std::fs::write(&log, &text[..text.len() / 2]).unwrap();
    refused(&merge(&shards), "its run's checkpoint vouches for");
    std::fs::write(&log, &text).unwrap();

    // A shard's time record that is no time.
    let record = runs.join("run-00.shard.json");
    let time = read(&record);
    std::fs::write(&record, r#"{"wall_time_s": -1.0, "jobs": 1}"#).unwrap();
    refused(&merge(&shards), "`wall_time_s` is -1, not a time");
    std::fs::write(&record, &time).unwrap();

    // Settings edited after the runs: every run's stamp disagrees.
    let settings = shards.join("settings.json");
    let kept = read(&settings);
    edit_json(&settings, |v| v["child_sigma0"] = 0.2.into());
    refused(
        &merge(&shards),
        "`child_sigma0` is 0.2 in `settings.json`, 0.1 in the run",
    );
    std::fs::write(&settings, &kept).unwrap();
    succeeded(&merge(&shards));
}

#[test]
fn shards_grown_with_another_robot_do_not_merge() {
    let tmp = tempfile::tempdir().unwrap();
    let (file, urdf) = monopod(tmp.path());
    let shards = tmp.path().join("shards");
    let budget = ["--runs", "2", "--evaluations", "30"];
    succeeded(&shard(&file, &shards, 0, &budget));
    heavier(&urdf);
    succeeded(&shard(&file, &shards, 1, &budget));
    refused(
        &merge(&shards),
        "monopod.urdf` is not the one run 1/2 was learned with",
    );
}

#[test]
fn an_interrupted_shard_goes_on_and_resume_finishes_an_evolution_begun_as_shards() {
    let tmp = tempfile::tempdir().unwrap();
    let file = short_hop(tmp.path());
    let whole = tmp.path().join("whole");
    let shards = tmp.path().join("shards");
    // Long enough a run for Ctrl-C to come before its end.
    let budget = ["--runs", "2", "--evaluations", "300"];
    succeeded(&evolve(&file, &whole, &budget).output().unwrap());

    let run_0 = evolve(
        &file,
        &shards,
        &[&budget[..], &["--run-index", "0"]].concat(),
    );
    assert_eq!(interrupted(run_0, &shards).code(), Some(130));
    let o = merge(&shards);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("--array=0-1"), "{}", stderr(&o));

    // The same command goes on from the checkpoint; `--resume` grows the rest.
    succeeded(&shard(&file, &shards, 0, &budget));
    let o = resume("evolve", &shards);
    succeeded(&o);
    std::fs::remove_file(shards.join("runs/run-00.shard.json")).unwrap();
    assert_same(&whole, &shards);
}
