//! docs/language.md's tables of settings are the checker's settings table
//! (`egc_check::settings`), rendered: a setting added, renamed or redocumented in one
//! place only fails here.

use egc::check::settings::{self, HOPPER, LEARN, MUJOCO, WORLD};

/// `key` is a setting the checker knows, and took its value without a word about it.
fn accepted(c: &egc::check::Checked, key: &str) {
    assert!(
        c.diagnostics
            .iter()
            .all(|d| d.code != "EG118" && !d.message.contains(&format!("`{key}`"))),
        "`{key}`: {:?}",
        c.diagnostics
    );
}

#[test]
fn the_language_reference_shows_the_settings_table() {
    let doc = std::fs::read_to_string("docs/language.md").unwrap();
    for (name, table) in [
        ("world", WORLD),
        ("hopper", HOPPER),
        ("mujoco", MUJOCO),
        ("learn", LEARN),
    ] {
        let want = settings::markdown(table);
        assert!(
            doc.contains(&want),
            "docs/language.md lacks the {name} settings table as the checker declares it; \
             it should read:\n{want}"
        );
    }
}

/// Every key of the tables is known to the checker and takes a value of its kind, and a
/// key not in them is refused (EG118, EG129): the checker's keys are the table's.
#[test]
fn the_checker_takes_the_tables_keys_and_no_others() {
    let value = |s: &settings::Setting| match s.field() {
        "ground" => "floor".to_string(),
        "base" => "floating".to_string(),
        "range" => "[-1, 1]".to_string(),
        "trampoline" => "off".to_string(),
        // The default where the table gives a number, else a plain positive one.
        _ => match s.default.parse::<f64>() {
            Ok(_) => s.default.to_string(),
            Err(_) => "0.5".to_string(),
        },
    };
    let file = |world: &str| {
        format!(
            "robot r {{\n    link body (mass: 1, shape: box(0.1, 0.1, 0.1));\n    \
             joint hip: body -> leg (origin: [0, 0, -0.05], range: [-1, 1]);\n    \
             link leg (mass: 0.5, shape: capsule(0.03, 0.3) at [0, 0, -0.2]);\n}}\n\
             world r {{\n{world}}}\nport u -> hip;\nstart Es;\nend Ee when t > 0.1;\nEs -> Ee;\n"
        )
    };
    for s in WORLD {
        let key = s.key.replace("JOINT.", "hip.").replace("ROOT.", "body.");
        let mut entry = if s.field() == "dt" {
            "    dt = 0.001;\n".to_string()
        } else if s.field() == "duration" {
            "    duration = 1;\n".to_string()
        } else {
            format!("    {key} = {};\n", value(s))
        };
        // The ground the key is a setting of, and the robot above it.
        if s.key != "ground" {
            let ground = if s.owner() == Some("trampoline") {
                "trampoline"
            } else {
                "floor"
            };
            entry += &format!("    ground = {ground};\n");
        }
        if s.key != "ROOT.z0" {
            entry += "    body.z0 = 1;\n";
        }
        let c = egc::check::check_source(&file(&entry));
        accepted(&c, &key);
    }
    for s in HOPPER {
        let key = s.key.replace("Lk.", "L1.");
        let c = egc::check::check_source(&format!(
            "world hopper {{ {key} = {}; }}\nstart Es;\nend Ee when t > 0.1;\nEs -> Ee;\n",
            value(s)
        ));
        accepted(&c, &key);
    }
    let c = egc::check::check_source(&file("    floor.bounce = 1;\n"));
    assert!(
        c.diagnostics.iter().any(|d| d.code == "EG118"),
        "an unknown key is refused"
    );
    for s in LEARN {
        let v = match s.field() {
            "optimizer" => "cmaes",
            "mutation_mode" => "gene",
            "missed_objective" => "fail",
            "score" => "worst",
            "mutation" | "init_spread" | "sigma0" => "0.5",
            "lambda" | "worlds" | "runs" | "parents" => "4",
            _ => "100",
        };
        let c = egc::check::check_source(&format!(
            "start Es;\nend Ee when t > 0.1;\nEs -> Ee;\nlearn {{ {} = {v}; }}\n",
            s.key
        ));
        assert!(
            c.diagnostics
                .iter()
                .all(|d| d.code != "EG129" && d.code != "EG130"),
            "`{}`: {:?}",
            s.key,
            c.diagnostics
        );
    }
}
