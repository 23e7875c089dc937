//! The language server on robots of the file's own (docs/robots.md): completion, hover
//! and go to definition name the file's robot, its links, joints and ground, never the
//! hopper's; a URDF's own problems (EG203) are published on the URDF file.

#[path = "lsp/client.rs"]
mod client;

use egc::lsp::{Document, complete, hover};
use serde_json::json;

/// A box-torso hopper on the floor.
const LEGBOT: &str = "robot legbot {
    link torso (mass: 3, shape: box(0.3, 0.2, 0.1));
    joint hip: torso -> leg (origin: [0, 0, -0.05], range: [-1, 1]);
    link leg (mass: 0.5, shape: capsule(0.03, 0.4) at [0, 0, -0.25]);
}
world legbot {
    ground = floor;
    torso.z0 = 1.0;
    hip.q0 = 0.2;
}
port u -> hip;
start Es;
event E1 when contact(leg);
event E2 when com.vz > 0;
end Ee when com.vz <= 0;
Es -> E1;
E1 -> E2;
control C1 on u = bell(width_b: 0.05, width_f: 0.05, peak: 1);
E1 -> C1.start by 0.1;
maximize at Ee: torso.z;
";

fn labels(doc: &Document, offset: usize) -> Vec<String> {
    complete(doc, offset).into_iter().map(|c| c.label).collect()
}

/// The text with `insert` put at the first `at`, and the offset just after it.
fn typed(at: &str, insert: &str) -> (Document, usize) {
    let i = LEGBOT.find(at).expect("the anchor") + at.len();
    let text = format!("{}{insert}{}", &LEGBOT[..i], &LEGBOT[i..]);
    (Document::new(text, 1), i + insert.len())
}

fn hover_text(doc: &Document, offset: usize) -> String {
    match hover(doc, offset).expect("a hover").contents {
        lsp_types::HoverContents::Markup(m) => m.value,
        other => panic!("{other:?}"),
    }
}

#[test]
fn world_block_completion_offers_the_robots_keys() {
    let (doc, at) = typed("ground = floor;\n", "    ");
    let keys = labels(&doc, at);
    for k in ["ground", "base", "duration", "hip", "torso", "floor"] {
        assert!(keys.contains(&k.to_string()), "{k} in {keys:?}");
    }
    for k in ["drop_height", "J1", "L0", "trampoline"] {
        assert!(!keys.contains(&k.to_string()), "{k} in {keys:?}");
    }
    let (doc, at) = typed("ground = floor;\n", "    hip.");
    let keys = labels(&doc, at);
    assert!(
        keys.contains(&"q0".to_string()) && keys.contains(&"friction".to_string()),
        "{keys:?}"
    );
    let (doc, at) = typed("ground = floor;\n", "    torso.");
    assert_eq!(labels(&doc, at), ["x0", "y0", "z0"]);
    let (doc, at) = typed("ground = floor;\n", "    base = ");
    assert_eq!(labels(&doc, at), ["floating", "fixed"]);
}

#[test]
fn general_completion_knows_the_ground_and_the_robot_keywords() {
    let (doc, at) = typed("maximize at Ee: ", "");
    let all = labels(&doc, at);
    assert!(all.contains(&"torso.vz".to_string()), "{all:?}");
    assert!(!all.iter().any(|l| l.starts_with("tramp.")), "{all:?}");
    for k in ["robot", "link", "joint"] {
        assert!(all.contains(&k.to_string()), "{k}");
    }
}

#[test]
fn edge_completion_leaves_out_the_source_and_what_is_placed() {
    let (doc, at) = typed("E1 -> E2;\n", "E2 -> ");
    let targets = labels(&doc, at);
    assert!(targets.contains(&"Ee".to_string()), "{targets:?}");
    // E2 itself; E1 and E2, which have an edge into them; C1, placed from E1.
    for t in ["E2", "E1", "C1", "C1.start", "Es"] {
        assert!(!targets.contains(&t.to_string()), "{t} in {targets:?}");
    }
}

#[test]
fn hover_names_the_robots_ground_joints_and_settings() {
    let doc = Document::new(LEGBOT.to_string(), 1);
    let at = |s: &str| LEGBOT.find(s).expect("in the text") + 1;
    assert!(hover_text(&doc, at("contact(")).contains("touches the floor"));
    let joint = hover_text(&doc, LEGBOT.find("-> hip;").unwrap() + 4);
    assert!(
        joint.contains("joint `hip`") && joint.contains("robot `legbot`"),
        "{joint}"
    );
    assert!(hover_text(&doc, at("ground =")).contains("`none`, `floor`, `trampoline`"));
    assert!(hover_text(&doc, at("hip.q0")).contains("joint `hip`'s initial angle"));
    assert!(hover_text(&doc, at("torso.z0")).contains("root link `torso`"));
    assert!(
        hover_text(&doc, LEGBOT.find("legbot {").unwrap() + 1).contains("robot `legbot`: 2 links")
    );
    let learn = format!("{LEGBOT}learn {{ runs = 2; }}\n");
    let doc = Document::new(learn.clone(), 1);
    assert!(
        hover_text(&doc, learn.rfind("learn {").unwrap() + 1).contains("how `egc learn` tunes")
    );
}

#[test]
fn definition_of_a_link_or_joint_is_its_declaration() {
    let doc = Document::new(LEGBOT.to_string(), 1);
    let declared = |s: &str| LEGBOT.find(s).expect("declared");
    for (used, name, decl) in [
        ("-> hip;", "hip", "joint hip:"),
        ("contact(leg)", "leg", "link leg "),
        ("torso.z;", "torso", "link torso "),
        ("hip.q0", "hip", "joint hip:"),
    ] {
        let offset = LEGBOT.find(used).unwrap() + used.find(name).unwrap() + 1;
        let (_, target) = doc.target_at(offset).expect("a target");
        let span = doc.definition(&target).expect(name);
        let want = declared(decl) + decl.find(name).unwrap();
        assert_eq!(span.start, want, "{used}");
    }
}

/// A URDF's warnings are published on the URDF file, as `egc check` prints them.
#[test]
fn urdf_problems_are_published_on_the_urdf_file() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ui/EG203");
    let file = dir.join("unsupported_parts.egraph");
    let text = std::fs::read_to_string(&file).unwrap();
    let mut c = client::Client::start();
    c.notify(
        "textDocument/didOpen",
        json!({"textDocument": {"uri": format!("file://{}", file.display()),
                                "languageId": "egraph", "version": 1, "text": text}}),
    );
    let first = c.diagnostics();
    assert!(
        first["uri"]
            .as_str()
            .unwrap()
            .ends_with("unsupported_parts.egraph")
    );
    let urdf = c.diagnostics();
    assert!(
        urdf["uri"].as_str().unwrap().ends_with("EG203/mesh.urdf"),
        "{urdf}"
    );
    let codes: Vec<&str> = urdf["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["code"].as_str().unwrap())
        .collect();
    assert!(
        !codes.is_empty() && codes.iter().all(|c| *c == "EG203"),
        "{urdf}"
    );
}

/// Where any name may stand, the editor's list puts the file's own names first: its
/// nodes, then its ports, the robot's state names, functions, constants, keywords.
#[test]
fn general_completion_ranks_the_files_names_before_the_languages() {
    let (doc, at) = typed("maximize at Ee: ", "");
    let mut items = complete(&doc, at);
    assert!(items.iter().all(|i| i.sort_text.is_some()));
    items.sort_by(|a, b| a.sort_text.cmp(&b.sort_text));
    let position = |label: &str| {
        items
            .iter()
            .position(|i| i.label == label)
            .unwrap_or_else(|| panic!("`{label}` is offered"))
    };
    let order = ["E1", "u", "torso.z", "sqrt", "pi", "maximize"];
    for w in order.windows(2) {
        assert!(position(w[0]) < position(w[1]), "{} before {}", w[0], w[1]);
    }
    // Nothing of a trampoline on a floor robot.
    assert!(!items.iter().any(|i| i.label.starts_with("tramp.")));
}
