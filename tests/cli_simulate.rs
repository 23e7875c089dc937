//! `egc simulate` as users see it: the JSON shape, the trajectory columns, the picture,
//! and clear errors for bad parameters files and bad input.

mod cli_common;

use cli_common::{egc, egc_output, simulate_into};

#[test]
fn json_summary_has_the_fixed_shape() {
    let o = egc_output(["simulate", "examples/thesis/hop.egraph", "--format", "json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let events: Vec<&str> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert_eq!(events.first(), Some(&"Es"));
    assert!(events.contains(&"E1"));
    // The first landing of the rigid posture: free fall from the foot's height (0.371 s).
    let e1 = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "E1")
        .unwrap();
    assert!((e1["time"].as_f64().unwrap() - 0.371).abs() < 2e-3);
    let points = v["points"].as_array().unwrap();
    assert!(
        points
            .iter()
            .all(|p| p["name"].as_str().unwrap().contains('.') && p["time"].is_f64())
    );
    assert!(v["end_reached"].is_boolean());
    assert!(v["objective"].is_f64());
}

#[test]
fn trajectory_csv_has_a_row_per_step_and_the_fixed_columns() {
    let tmp = tempfile::tempdir().unwrap();
    let csv = tmp.path().join("traj.csv");
    let svg = tmp.path().join("motion.svg");
    let o = egc()
        .args(["simulate", "examples/thesis/hop.egraph", "--out"])
        .arg(&csv)
        .arg("--svg")
        .arg(&svg)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "t", "L0.x", "L0.z", "L0.vz", "J1.q", "J2.q", "J3.q", "J1.dq", "J2.dq", "J3.dq", "tramp.z",
        "u1", "u2", "u3",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let final_time = v["final_time"].as_f64().unwrap();
    assert_eq!(
        rows.len(),
        (final_time / 0.001).round() as usize + 1,
        "one row per instant"
    );
    assert!(
        rows.windows(2)
            .all(|w| (w[1][0] - w[0][0] - 0.001).abs() < 1e-9)
    );
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.starts_with("<svg") && svg_text.contains("E1"));
}

/// `egc simulate` of the thesis' hop with the parameters file `p`.
fn hop_with_params(p: &std::path::Path) -> std::process::Output {
    let hop = "examples/thesis/hop.egraph";
    egc()
        .args(["simulate", hop, "--params"])
        .arg(p)
        .output()
        .unwrap()
}

#[test]
fn a_parameters_file_that_does_not_fit_is_named_precisely() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("p.json");
    std::fs::write(&p, r#"{"version": 1, "params": {"C11.width_bb": 0.1}}"#).unwrap();
    let o = hop_with_params(&p);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown parameter `C11.width_bb`"), "{err}");
    assert!(err.contains("did you mean `C11.width_b`"), "{err}");
    assert!(err.contains("missing parameter `C11.width_f`"), "{err}");
    std::fs::write(&p, "not json").unwrap();
    let o = hop_with_params(&p);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bad_input_exit_codes() {
    let o = egc_output(["simulate", "no/such/file.egraph"]);
    assert_eq!(o.status.code(), Some(2));
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("bad.egraph");
    std::fs::write(&bad, "start Es;\nport u1 -> J7;\n").unwrap();
    let o = egc().arg("simulate").arg(&bad).output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let o = egc_output(["simulate", "examples/thesis/hop.egraph", "--duration", "-1"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn json_says_what_the_motion_is() {
    let o = egc_output([
        "simulate",
        "examples/hop.learned.egraph",
        "--format",
        "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let m = &v["motion"];
    let clean = m["clean_hop"].as_u64().expect("the learned hop is clean") as usize;
    let flight = &m["flights"][clean];
    // The flight spans the take-off and touch-down events the graph saw.
    let event = |name: &str| {
        v["events"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["name"] == name)
            .and_then(|e| e["time"].as_f64())
            .unwrap()
    };
    let take_off = flight["take_off"].as_f64().unwrap();
    assert!(take_off <= event("E2") && event("E2") - take_off < 0.05);
    assert_eq!(flight["touch_down"].as_f64(), Some(event("Ee")));
    // The centre of mass' apex is the graph's apex event, to a step.
    assert!((flight["apex"]["time"].as_f64().unwrap() - event("Ea")).abs() <= 1.5e-3);
    assert!(flight["duration"].as_f64().unwrap() >= 0.3);
    assert_eq!(m["contacts"].as_array().unwrap().len(), 4);
    assert_eq!(m["excursions"].as_array().unwrap().len(), 3);
    // Every state name's final value, by name.
    let last = &v["final_state"];
    assert!(last["com.z"].is_f64() && last["mom.wy"].is_f64() && last["J3.q"].is_f64());
}

#[test]
fn the_human_summary_gives_the_verdict() {
    let o = egc_output(["simulate", "examples/thesis/hop.egraph"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("motion:"), "{text}");
    // The thesis' task at its initial values collapses: the verdict says why.
    assert!(text.contains("not a clean hop: "), "{text}");
}

#[test]
fn a_diverged_run_says_where_and_why_and_that_the_objective_was_not_read() {
    // A hip pulse of 1e300 Nm: the state leaves the numbers.
    let broken = "world hopper { duration = 1.0; }
port u1 -> J1;
start Es;
end Ee when t > 0.9;
Es -> Ee;
control C on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 1e300);
Es -> C.start by 0.1;
maximize at Ee: L0.z;
";
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("diverges.egraph");
    std::fs::write(&path, broken).unwrap();
    let o = egc().arg("simulate").arg(&path).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{text}");
    let first = text.lines().next().unwrap();
    // The instants agree: the last one simulated, and the step that failed after it.
    let simulated: f64 = first
        .split("simulated ")
        .nth(1)
        .and_then(|r| r.split(" s").next())
        .and_then(|v| v.parse().ok())
        .expect("the simulated time");
    let failed: f64 = first
        .split("in the step to ")
        .nth(1)
        .and_then(|r| r.split(" s").next())
        .and_then(|v| v.parse().ok())
        .expect("the failed step's time");
    assert!((failed - simulated - 0.001).abs() < 1e-9, "{first}");
    assert!(
        first.contains("became NaN") || first.contains("became inf"),
        "{first}"
    );
    assert!(
        text.contains("torques over that step: u1 -> J1 (hip) "),
        "{text}"
    );
    assert!(
        text.contains("e299 Nm") || text.contains("e300 Nm"),
        "{text}"
    );
    assert!(
        text.contains("objective: not read: the run diverged first"),
        "{text}"
    );
    assert!(!text.contains("has no `maximize`"), "{text}");
}

/// The JSON the page embeds for its player.
fn page_data(page: &str) -> serde_json::Value {
    let open = r#"<script id="motion-data" type="application/json">"#;
    let start = page.find(open).expect("the page embeds its data") + open.len();
    let len = page[start..].find("</script>").unwrap();
    serde_json::from_str(&page[start..start + len]).expect("the embedded data is JSON")
}

#[test]
fn the_motion_page_is_self_contained_and_carries_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let html = tmp.path().join("motion.html");
    let o = egc()
        .args(["simulate", "examples/hop.learned.egraph", "--html"])
        .arg(&html)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(page.starts_with("<!doctype html>"));
    // Nothing is fetched: no address, no external script, style sheet or image.
    for needle in ["http://", "https://", "src=", "<link", "@import", "url("] {
        assert!(
            !page.contains(needle),
            "the page refers outside itself: `{needle}`"
        );
    }
    assert!(page.contains("<title>examples/hop.learned.egraph: motion</title>"));
    assert!(page.len() < 150_000, "{} bytes", page.len());

    let d = page_data(&page);
    // Every 10th step of 1 ms, and the last instant.
    let t: Vec<f64> = d["t"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let final_time = summary["final_time"].as_f64().unwrap();
    assert_eq!(t.len(), (final_time / 0.01).floor() as usize + 2);
    assert!(
        t.windows(2)
            .rev()
            .skip(1)
            .all(|w| (w[1] - w[0] - 0.01).abs() < 1e-9)
    );
    assert!((t.last().unwrap() - final_time).abs() < 1e-4);
    for key in ["links", "com", "contact"] {
        assert_eq!(d[key].as_array().unwrap().len(), t.len(), "{key}");
    }
    assert!(
        d["links"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| f.as_array().unwrap().len() == 16)
    );
    // The events are the run's own, to the page's four decimals.
    let events = |v: &serde_json::Value, time: &str| -> Vec<(String, f64)> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|e| {
                (
                    e["name"].as_str().unwrap().to_owned(),
                    e[time].as_f64().unwrap(),
                )
            })
            .collect()
    };
    let run = events(&summary["events"], "time");
    let shown = events(&d["events"], "t");
    assert_eq!(run.len(), shown.len());
    for ((a, ta), (b, tb)) in run.iter().zip(&shown) {
        assert_eq!(a, b);
        assert!((ta - tb).abs() <= 0.5e-4, "{a}: {ta} vs {tb}");
    }
    let ports: Vec<&str> = d["ports"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        ports,
        ["u1 -> J1 (hip)", "u2 -> J2 (knee)", "u3 -> J3 (ankle)"]
    );
    // Numbers are rounded to four decimals: no digit string after a point is longer.
    let data_text = serde_json::to_string(&d).unwrap();
    let longest_fraction = data_text
        .split('.')
        .skip(1)
        .map(|s| s.chars().take_while(char::is_ascii_digit).count())
        .max()
        .unwrap();
    assert!(longest_fraction <= 4, "{longest_fraction} decimals");
}

#[test]
fn the_picture_names_joints_by_role_and_gives_c_nodes_their_own_lanes() {
    let text = simulate_into("examples/hop.learned.egraph", "--svg", "motion.svg");
    let texts = svg_texts(&text);
    let count = |s: &str| texts.iter().filter(|t| **t == s).count();
    for name in [
        "u1 -&gt; J1 (hip)",
        "u2 -&gt; J2 (knee)",
        "u3 -&gt; J3 (ankle)",
    ] {
        assert_eq!(count(name), 1, "no series `{name}`");
    }
    assert_eq!(count("active C-nodes"), 1);
    assert!(count("z [m]") >= 1);
    // One lane label per C-node, each exactly once.
    for c in ["C11", "C12", "C13", "C14", "C21", "C24", "C31", "C34"] {
        assert_eq!(count(c), 1, "{c}");
    }
    // Frames where the motion is: fewer than one per 0.1 s, every event among them.
    let frames = texts
        .iter()
        .filter(|t| {
            t.strip_suffix(" s")
                .is_some_and(|n| n.parse::<f64>().is_ok())
        })
        .count();
    assert!((10..=36).contains(&frames), "{frames} frames");
    for e in ["Es", "E1", "E2", "Ea", "Ee"] {
        // Under its frame in the film, and at its marker in the torque chart.
        assert_eq!(count(e), 2, "{e}");
    }
}

/// The contents of an SVG's `<text>` elements, trimmed.
fn svg_texts(svg: &str) -> Vec<&str> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim())
        })
        .collect()
}

fn simulate_text(file: &std::path::Path) -> String {
    let o = egc().arg("simulate").arg(file).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A tree with branches and a prismatic joint, dropped on the floor: the prismatic
/// joint's excursion is in metres, and no span or verdict is told of a robot whose
/// links are not a chain to a foot.
#[test]
fn a_tree_is_told_in_its_own_units_without_a_verdict() {
    let tmp = tempfile::tempdir().unwrap();
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/robots/tree.urdf");
    let source = std::fs::read_to_string("tests/robots/tree.egraph")
        .unwrap()
        .replace(
            "\"tree.urdf\"",
            &format!("{:?}", urdf.display().to_string()),
        )
        .replace("ground = none;", "ground = floor; torso.z0 = 1.2;")
        .replace("duration = 1.0;", "duration = 2;");
    let file = tmp.path().join("tree.egraph");
    std::fs::write(&file, source).unwrap();
    let text = simulate_text(&file);
    let line = text
        .lines()
        .find(|l| l.contains("head_lift past"))
        .expect(&text);
    assert!(line.contains(" m (at "), "{line}");
    assert!(text.contains("on the floor"), "{text}");
    assert!(!text.contains("body spans"), "{text}");
    assert!(!text.contains("clean hop"), "{text}");
}

/// The monopod dropped with its pulses at zero skips on its foot: the skips are
/// bounces, listed apart, not flights with an apex "0.000 m above take-off".
#[test]
fn bounces_are_not_listed_as_flights() {
    let text = simulate_text(std::path::Path::new("examples/robots/monopod.egraph"));
    assert!(
        text.contains("2 bounces, the centre of mass rising under 5 mm"),
        "{text}"
    );
    assert!(!text.contains(" 0.000 m above take-off"), "{text}");
    assert!(!text.contains(" 0.001 m above take-off"), "{text}");
    assert!(
        text.contains("not a clean hop: the longest flight lasts 0.056 s"),
        "{text}"
    );
}

/// The trajectory of a robot other than the hopper has a column for every state name
/// the language reads of its links: centre, velocity, angular velocity, orientation.
#[test]
fn a_robot_trajectory_has_every_link_quantity() {
    let text = simulate_into("examples/robots/monopod.egraph", "-o", "t.csv");
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for link in ["body", "thigh", "shank", "foot"] {
        for q in [
            "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "R11", "R12", "R13", "R21", "R22",
            "R23", "R31", "R32", "R33",
        ] {
            let name = format!("{link}.{q}");
            assert_eq!(
                header.iter().filter(|h| **h == name).count(),
                1,
                "{name} in {header:?}"
            );
        }
    }
    // The first release's columns keep their places.
    assert_eq!(&header[..4], ["t", "body.x", "body.y", "body.z"]);
}

/// The motion player's legend names the ground the robot meets (none for a fixed arm),
/// and its centre-of-mass path.
#[test]
fn the_player_legend_names_the_robots_ground() {
    let tmp = tempfile::tempdir().unwrap();
    for (file, ground) in [
        ("examples/robots/monopod.egraph", "floor"),
        ("tests/robots/arm.egraph", "none"),
        ("examples/thesis/hop.egraph", "trampoline"),
    ] {
        let page = tmp.path().join(format!("{ground}.html"));
        let o = egc()
            .args(["simulate", file, "--html"])
            .arg(&page)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let html = std::fs::read_to_string(&page).unwrap();
        assert!(html.contains(&format!("\"ground\":\"{ground}\"")), "{file}");
        assert!(html.contains("link on the \" + D.ground"), "{file}");
        assert!(!html.contains("link on the trampoline\""), "{file}");
        assert!(html.contains("its path"), "{file}");
    }
}

/// A robot block's `range` is a stop: a leg swung into it by a 20 Nm pulse goes a few
/// hundredths of a radian past, where the old default spring (100 Nm/rad, 1 Nms/rad),
/// given explicitly, lets it go almost half a radian past. Read from the trajectory.
#[test]
fn a_robot_blocks_range_is_a_stop_unless_it_says_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let past = |joint_extra: &str| {
        let file = dir.path().join("swing.egraph");
        std::fs::write(
            &file,
            format!(
                "robot swing {{\n    link base (mass: 1, shape: box(0.1, 0.1, 0.1));\n    \
                 joint hip: base -> leg (range: [-0.5, 0.5]{joint_extra});\n    \
                 link leg (mass: 2, shape: capsule(0.04, 0.6) at [0, 0, -0.3]);\n}}\n\
                 world swing {{ base = fixed; ground = none; duration = 1.0; }}\n\
                 port u -> hip;\nstart Es;\nend Ee when t > 0.9;\nEs -> Ee;\n\
                 control C on u = bell(width_b: 0.1, width_f: 0.1, peak: 20);\n\
                 Es -> C.start by 0.0;\n"
            ),
        )
        .unwrap();
        let csv = dir.path().join("t.csv");
        let o = egc()
            .args(["simulate"])
            .arg(&file)
            .arg("--out")
            .arg(&csv)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        let column = lines
            .next()
            .unwrap()
            .split(',')
            .position(|c| c == "hip.q")
            .unwrap();
        lines
            .map(|l| l.split(',').nth(column).unwrap().parse::<f64>().unwrap())
            .fold(0.0_f64, |m, q| m.max(q.abs() - 0.5))
    };
    let stop = past("");
    let spring = past(", stiffness: 100, damping: 1");
    assert!(stop < 0.1, "past the stop by {stop} rad");
    assert!(spring > 0.3, "past the soft spring by {spring} rad");
}

/// The shipped pictures of the learned forward hop are what `egc simulate` writes of it,
/// not copies kept apart from the page template and the charts: when either changes,
/// they are written again with the command in the message.
#[test]
fn the_shipped_motion_page_and_picture_are_the_ones_egc_writes() {
    let file = "examples/robots/monopod_forward.learned.egraph";
    for (flag, shipped) in [
        ("--html", "docs/monopod_forward.learned.html"),
        ("--svg", "docs/monopod_forward.learned.svg"),
    ] {
        let written = simulate_into(file, flag, "shipped");
        assert!(
            written == std::fs::read_to_string(shipped).unwrap(),
            "{shipped} is not what egc writes: `egc simulate {file} {flag} {shipped}`"
        );
    }
}
