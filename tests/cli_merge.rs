//! `egc learn --run-index` and `egc merge`: an experiment learned as shards, several at
//! once into one directory, merges to what one `egc learn` of all runs writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use assert_cmd::cargo::CommandCargoExt;

const FLAGSHIP: &str = "examples/hop.egraph";
/// The flagship at a budget a test can afford (its own is 6000 evaluations a run).
const BUDGET: [&str; 4] = ["--runs", "5", "--evaluations", "60"];

fn egc() -> Command {
    Command::cargo_bin("egc").expect("the binary is built")
}

fn learn(out: &Path, extra: &[&str]) -> Command {
    let mut c = egc();
    c.arg("learn")
        .arg(FLAGSHIP)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--jobs", "1"])
        .args(extra);
    c
}

fn shard(out: &Path, run: usize) -> Command {
    learn(
        out,
        &[&BUDGET[..], &["--run-index", &run.to_string()]].concat(),
    )
}

fn merge(dir: &Path) -> Output {
    egc().arg("merge").arg(dir).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `dir` (hidden ones too) by its path inside, with its bytes.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.insert(path.strip_prefix(root).unwrap().to_path_buf(), bytes);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// `summary.json` without its two lines that describe the machines, not the learning.
fn without_machine_lines(summary: &[u8]) -> String {
    String::from_utf8_lossy(summary)
        .lines()
        .filter(|l| !l.starts_with("  \"wall_time_s\": ") && !l.starts_with("  \"jobs\": "))
        .collect::<Vec<_>>()
        .join("\n")
}

fn summary_field(dir: &Path, name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()[name].clone()
}

#[test]
fn shards_learned_in_any_order_two_at_a_time_merge_to_the_single_process_result() {
    let tmp = tempfile::tempdir().unwrap();
    let single = tmp.path().join("single");
    let o = learn(&single, &BUDGET).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));

    let sharded = tmp.path().join("sharded");
    let pair = |a: usize, b: usize| {
        let mut children = [a, b].map(|r| shard(&sharded, r).spawn().unwrap());
        for (run, child) in [a, b].iter().zip(&mut children) {
            let status = child.wait().unwrap();
            assert!(status.success(), "shard {run}: {status}");
        }
    };
    pair(3, 0);

    // Three runs missing: merge lists them and the array that learns just those, and
    // writes nothing.
    let before = files(&sharded);
    let o = merge(&sharded);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("3 of the 5 runs are not finished"), "{err}");
    assert!(err.contains(": 1, 2, 4\n"), "{err}");
    assert!(err.contains("--array=1-2,4"), "{err}");
    assert_eq!(
        files(&sharded),
        before,
        "a merge with runs missing changed files"
    );

    pair(4, 2);
    let o = shard(&sharded, 1).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));

    // Each shard recorded its time; the merge sums the times and takes the most threads.
    let recorded: Vec<serde_json::Value> = (0..5)
        .map(|r| {
            let p = sharded.join(format!("runs/run-{r:02}.shard.json"));
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
        })
        .collect();
    let wall: f64 = recorded
        .iter()
        .map(|t| t["wall_time_s"].as_f64().unwrap())
        .sum();
    let o = merge(&sharded);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(summary_field(&sharded, "wall_time_s").as_f64(), Some(wall));
    assert_eq!(summary_field(&sharded, "jobs").as_u64(), Some(1));

    // Every file of the single-process experiment, byte for byte, and nothing else.
    let (want, got) = (files(&single), files(&sharded));
    assert_eq!(
        want.keys().collect::<Vec<_>>(),
        got.keys().collect::<Vec<_>>(),
        "the two directories hold different files"
    );
    for (name, bytes) in &want {
        if name == Path::new("summary.json") {
            assert_eq!(
                without_machine_lines(bytes),
                without_machine_lines(&got[name])
            );
        } else {
            assert!(bytes == &got[name], "{} differs", name.display());
        }
    }

    // A shard whose run is there does nothing; merging again changes nothing.
    let merged = files(&sharded);
    let o = shard(&sharded, 2).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("nothing to do"), "{}", stderr(&o));
    let o = merge(&sharded);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files(&sharded), merged, "a second merge changed files");

    // A shard of another experiment is refused and leaves the directory as it was.
    let other = learn(
        &sharded,
        &["--runs", "5", "--evaluations", "40", "--run-index", "2"],
    )
    .output()
    .unwrap();
    assert_eq!(other.status.code(), Some(2));
    assert!(
        stderr(&other).contains("its settings differ: `budget.evaluations` is 60 there, 40 here")
    );
    let changed = tmp.path().join("changed.egraph");
    let src = std::fs::read_to_string(FLAGSHIP).unwrap();
    std::fs::write(&changed, src.replace("seed = 1;", "seed = 1; ")).unwrap();
    let o = egc()
        .arg("learn")
        .arg(&changed)
        .arg("--out")
        .arg(&sharded)
        .args(BUDGET)
        .args(["--run-index", "0", "--quiet"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("its `input.egraph` is not"),
        "{}",
        stderr(&o)
    );
    let o = shard(&sharded, 5).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("its 5 runs are 0 to 4"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files(&sharded), merged, "a refused shard changed files");
}
