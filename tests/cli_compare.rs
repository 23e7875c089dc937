//! `egc compare` end to end: its table (each experiment's evaluations), its rank-sum
//! verdicts (nothing is "higher" among equals), its warnings (unequal budgets, an
//! unfinished experiment) and its picture (best so far beside the population's best,
//! no machine paths).

mod cli_common;

use std::path::Path;
use std::process::Command;

use cli_common::{egc, read, short_hop};

/// Learn `file` into `dir` (under `root`) with `args`.
fn learn(root: &Path, file: &Path, dir: &str, args: &[&str]) {
    let o = egc()
        .current_dir(root)
        .arg("learn")
        .arg(file)
        .args(["--out", dir, "--quiet", "--seed", "7"])
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A copy of experiment `from` as `to`, its summary changed by `edit`.
fn copy(root: &Path, from: &str, to: &str, edit: impl Fn(&mut serde_json::Value)) {
    std::fs::create_dir(root.join(to)).unwrap();
    for f in ["summary.json", "curve.csv"] {
        std::fs::copy(root.join(from).join(f), root.join(to).join(f)).unwrap();
    }
    let path = root.join(to).join("summary.json");
    let mut summary: serde_json::Value = serde_json::from_str(&read(&path)).unwrap();
    edit(&mut summary);
    std::fs::write(&path, summary.to_string()).unwrap();
}

/// What `egc compare` prints for `dirs` (run in `root`): stderr, then stdout.
fn compare(root: &Path, dirs: &[&str], svg: Option<&str>) -> String {
    let mut c: Command = egc();
    c.current_dir(root).arg("compare").args(dirs);
    if let Some(svg) = svg {
        c.args(["--svg", svg]);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    format!(
        "$ egc compare {}\n{}{}",
        dirs.join(" "),
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    )
}

#[test]
fn compare_reports_equal_results_unequal_budgets_and_unfinished_experiments() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    // An absolute path: no picture may show it.
    let file = short_hop(root);
    learn(root, &file, "mgg", &["--runs", "3", "--generations", "1"]);
    let random = ["--runs", "2", "--generations", "2", "--optimizer", "random"];
    learn(root, &file, "rnd", &random);
    copy(root, "mgg", "same", |_| {});
    copy(root, "mgg", "cut", |s| {
        s["interrupted"] = true.into();
        s["runs"][2]["finished"] = false.into();
    });

    let equal = compare(root, &["mgg", "same"], None);
    assert!(
        !equal.contains("higher") && !equal.contains("warning"),
        "{equal}"
    );
    insta::assert_snapshot!("equal_results", equal);

    // A run ends with the generation that reaches its budget: a few evaluations more or
    // less (here 3,996 against 4,000 per run) are the same budget.
    let per_run = |n: u64| {
        move |s: &mut serde_json::Value| {
            for run in s["runs"].as_array_mut().unwrap() {
                run["evaluations"] = n.into();
            }
        }
    };
    copy(root, "mgg", "big", per_run(4000));
    copy(root, "mgg", "near", per_run(3996));
    let near = compare(root, &["big", "near"], None);
    assert!(!near.contains("warning"), "{near}");

    let budgets = compare(root, &["mgg", "rnd"], Some("cmp.svg"));
    assert!(budgets.contains("warning: the budgets differ"), "{budgets}");
    insta::assert_snapshot!("unequal_budgets", budgets);

    let unfinished = compare(root, &["mgg", "cut"], None);
    assert!(
        unfinished.contains("warning: `cut` is unfinished"),
        "{unfinished}"
    );
    insta::assert_snapshot!("unfinished_experiment", unfinished);

    // The picture draws each one's mean best so far (solid) and mean best in
    // population (dashed), in its own colour.
    let svg = read(&root.join("cmp.svg"));
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("\nbest so far\n") && svg.contains("\nbest in population\n"));
    assert_eq!(
        svg.matches(r#"stroke-dasharray="5 3""#).count(),
        3,
        "two dashed curves and their legend key"
    );
    for dir in ["mgg", "rnd"] {
        let curve = read(&root.join(dir).join("curve.svg"));
        let shown = root.display().to_string();
        assert!(!curve.contains(&shown), "{dir}/curve.svg names `{shown}`");
        assert!(curve.contains("\nhop_short.egraph: each run ("), "{dir}");
    }

    let o = egc()
        .arg("compare")
        .arg(root.join("nothing"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Two experiments whose files maximise different objectives: compare says that their
/// values, and the test between them, are not comparable; the same objective is quiet.
#[test]
fn compare_warns_of_different_objectives() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let file = short_hop(root);
    let other = root.join("other.egraph");
    let source = read(&file);
    let at = source.find("maximize at Ee:").expect("the hop maximises");
    let end = at + source[at..].find(';').expect("the objective ends");
    let changed = format!("{}maximize at Ee: L0.z{}", &source[..at], &source[end..]);
    std::fs::write(&other, changed).unwrap();
    let budget = ["--runs", "2", "--generations", "1"];
    learn(root, &file, "a", &budget);
    learn(root, &file, "b", &budget);
    learn(root, &other, "c", &budget);
    let same = compare(root, &["a", "b"], None);
    assert!(!same.contains("not comparable"), "{same}");
    let differ = compare(root, &["a", "c"], None);
    assert!(
        differ.contains("warning: the experiments' files have different objectives"),
        "{differ}"
    );
    assert!(differ.contains("`maximize at Ee: L0.z;`"), "{differ}");
}

/// The mean best so far is over the same runs at every point: a run whose candidates
/// had all failed (no finite value) does not pull the mean down when it joins, and a
/// run that ended keeps its last value.
#[test]
fn the_mean_best_so_far_never_falls_when_a_run_joins() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let file = short_hop(root);
    learn(root, &file, "a", &["--runs", "2", "--generations", "2"]);
    let dir = root.join("a");
    // Run 0 climbs from 30; run 1 fails twice, then finds 10; run 2 ends after one.
    std::fs::write(
        dir.join("curve.csv"),
        "run,generation,evaluations,population_best,best\n\
         0,0,20,30,30\n0,1,28,31,31\n0,2,36,32,32\n\
         1,0,20,-inf,-inf\n1,1,28,-inf,-inf\n1,2,36,10,10\n\
         2,0,20,20,20\n",
    )
    .unwrap();
    let r = egc::experiment::Results::read(&dir).unwrap();
    assert_eq!(r.mean_runs, 3);
    let means: Vec<f64> = r.mean_best_so_far.iter().map(|p| p.1).collect();
    assert_eq!(
        means,
        [(32.0 + 10.0 + 20.0) / 3.0],
        "{:?}",
        r.mean_best_so_far
    );
    assert!(means.windows(2).all(|w| w[1] >= w[0]));
}
