//! Running aggregates (`ever`, `always`, `max_ever`, `min_ever`) as the executor keeps
//! them: what the objective and the event conditions read is compared with the same
//! quantity computed here from the recorded trajectory, or from a scripted plant.

use egc::check::check_source;
use egc::exec::Dispatcher;
use egc::exec::episode::{Episode, EpisodeOptions, run_episode};
use egc::graph::{AggKind, Program};
use egc::sim::{Observation, Signal, names};
use egc_exec::testing::ScriptedPlant;

fn program(source: &str) -> Program {
    let checked = check_source(source);
    assert!(!checked.has_errors(), "{:?}", checked.diagnostics);
    checked.program.expect("a program")
}

fn recorded(p: &Program) -> Episode {
    let options = EpisodeOptions {
        record: true,
        stop_at_objective: false,
    };
    run_episode(p, &p.graph.initial_params(), options).expect("the world is valid")
}

fn sig(name: &str) -> Signal {
    names::Names::hopper().resolve(name).expect("a state name")
}

/// The observations from t = 0 up to and including `t`.
fn up_to(ep: &Episode, t: f64) -> Vec<&Observation> {
    ep.trajectory
        .iter()
        .map(|s| &s.obs)
        .take_while(|o| o.t <= t + 1e-12)
        .collect()
}

fn event_time(p: &Program, ep: &Episode, name: &str) -> Option<f64> {
    ep.events
        .iter()
        .find(|&&(e, _)| p.graph.events[e].name == name)
        .map(|&(_, t)| t)
}

/// A hopper dropped on the trampoline with one hip pulse after landing; `{OBJECTIVE}`
/// is replaced by each test's objective.
const HOP: &str = r#"
world hopper {
    dt = 0.001;
    duration = 1.5;
}
port u1 -> J1;
start Es;
event E1 "landing" when contact(L3);
event E2 "take-off" when ever(contact(L3)) && !contact();
end Ee "apex" when L0.vz <= 0;
Es -> E1;
E1 -> E2;
E2 -> Ee;
control C1 on u1 = bell(width_b: 0.05, width_f: 0.05, peak: 20);
E1 -> C1.start by 0.01;
maximize {OBJECTIVE};
"#;

fn hop(objective: &str) -> Program {
    program(&HOP.replace("{OBJECTIVE}", objective))
}

#[test]
fn the_objective_reads_maxima_and_minima_of_the_whole_run_so_far() {
    let vz = sig("L0.vz");
    let q1 = sig("J1.q");
    let z = sig("com.z");
    let max = |obs: &[&Observation], s: Signal| {
        obs.iter()
            .map(|o| o.get(s))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let min = |obs: &[&Observation], s: Signal| {
        obs.iter().map(|o| o.get(s)).fold(f64::INFINITY, f64::min)
    };
    type Expected = Box<dyn Fn(&[&Observation]) -> f64>;
    let cases: Vec<(&str, Expected)> = vec![
        // Read at the end node.
        (": max_ever(L0.vz)", Box::new(move |o| max(o, vz))),
        (": min_ever(L0.vz)", Box::new(move |o| min(o, vz))),
        // Read at an event in the middle of the run.
        ("at E1: min_ever(L0.vz)", Box::new(move |o| min(o, vz))),
        (
            "at E2: max_ever(J1.q) - min_ever(J1.q)",
            Box::new(move |o| max(o, q1) - min(o, q1)),
        ),
        ("at E2: min_ever(com.z)", Box::new(move |o| min(o, z))),
    ];
    for (objective, expected) in cases {
        let p = hop(objective);
        let ep = recorded(&p);
        assert!(ep.objective_event_occurred, "{objective}: {:?}", ep.events);
        let seen = up_to(&ep, ep.objective_time);
        // The run goes on past the objective's instant, so "so far" is a real limit.
        assert!(seen.len() < ep.trajectory.len() || objective.starts_with(':'));
        assert!(seen.len() > 100, "{objective}: {} steps", seen.len());
        let want = expected(&seen);
        assert_eq!(ep.objective, Some(want), "{objective}");
    }
}

#[test]
fn the_objective_sees_the_instant_it_is_read_at() {
    // `L0.vz - min_ever(L0.vz)` is never negative when the minimum includes the very
    // instant the objective is read at; a stale minimum would cost a penalty.
    let p = hop("at E1: min_ever(L0.vz) - 1000 * min(L0.vz - min_ever(L0.vz), 0)");
    let ep = recorded(&p);
    let t1 = event_time(&p, &ep, "E1").expect("the robot lands");
    let seen = up_to(&ep, t1);
    let vz = sig("L0.vz");
    let lowest = seen.iter().map(|o| o.get(vz)).fold(f64::INFINITY, f64::min);
    assert_eq!(ep.objective, Some(lowest));
    assert_eq!(seen.last().map(|o| o.t), Some(t1));
}

#[test]
fn nested_aggregates_update_inner_first() {
    // The largest rise of the trunk above its lowest point so far, over the whole run
    // (the end node waits past the time limit): the trampoline throws the robot up.
    let p = program(
        &HOP.replace("when L0.vz <= 0;", "when L0.vz <= 0 && t > 10;")
            .replace("{OBJECTIVE}", ": max_ever(L0.z - min_ever(L0.z))"),
    );
    // Slot 0 is E2's `ever(contact(L3))`; then the objective's, inner first.
    let kinds: Vec<AggKind> = p.graph.aggregates.iter().map(|a| a.kind).collect();
    assert_eq!(kinds, [AggKind::Ever, AggKind::MinEver, AggKind::MaxEver]);
    let ep = recorded(&p);
    let z = sig("L0.z");
    let (mut lowest, mut rise) = (f64::INFINITY, f64::NEG_INFINITY);
    for o in up_to(&ep, ep.objective_time) {
        lowest = lowest.min(o.get(z));
        rise = rise.max(o.get(z) - lowest);
    }
    assert!(rise > 0.0, "the robot bounces up: {rise}");
    assert_eq!(ep.objective, Some(rise));
}

#[test]
fn the_objective_read_at_the_time_limit_sees_the_whole_run() {
    let source = HOP
        .replace("duration = 1.5;", "duration = 0.5;")
        .replace("{OBJECTIVE}", ": max_ever(L0.vz) - min_ever(L0.vz)");
    let p = program(&source);
    let ep = recorded(&p);
    assert!(!ep.objective_event_occurred);
    let vz = sig("L0.vz");
    let all: Vec<f64> = ep.trajectory.iter().map(|s| s.obs.get(vz)).collect();
    let want = all.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - all.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(ep.objective, Some(want));
}

#[test]
fn an_event_on_ever_fires_at_the_first_instant_its_history_allows() {
    let p = hop(": L0.z");
    let ep = recorded(&p);
    let t1 = event_time(&p, &ep, "E1").expect("the robot lands");
    let t2 = event_time(&p, &ep, "E2").expect("the robot takes off");
    // E2 is watched from the instant after E1; it fires at the first instant where
    // the foot has touched at some instant so far and no link touches now.
    let mut landed = false;
    let mut want = None;
    for s in &ep.trajectory {
        landed |= s.obs.contact(Some(3));
        if s.obs.t > t1 + 1e-12 && landed && !s.obs.contact(None) {
            want = Some(s.obs.t);
            break;
        }
    }
    assert_eq!(Some(t2), want);
    assert!(t2 - t1 > 0.05, "the robot stays on the trampoline a while");
}

#[test]
fn aggregates_keep_their_history_while_their_event_is_not_watched() {
    // The trunk is above 2.5 m only at the start of the fall, long before E2 is
    // watched (from the landing on): only that history lets E2 fire.
    let source = r#"
world hopper { dt = 0.001; duration = 1.0; }
start Es;
event E1 "landing" when contact(L3);
end E2 when ever(L0.z > 2.5) && L0.z < 2.2;
Es -> E1;
E1 -> E2;
"#;
    let p = program(source);
    let ep = recorded(&p);
    let t1 = event_time(&p, &ep, "E1").expect("the robot lands");
    let t2 = event_time(&p, &ep, "E2").expect("E2 fires");
    let z = sig("L0.z");
    assert!(
        ep.trajectory[0].obs.get(z) > 2.5,
        "the drop starts above 2.5 m"
    );
    let after: Vec<&Observation> = ep
        .trajectory
        .iter()
        .map(|s| &s.obs)
        .filter(|o| o.t > t1 + 1e-12)
        .collect();
    assert!(after.iter().all(|o| o.get(z) <= 2.5));
    // The first watched instant with the trunk below 2.2 m.
    let want = after.iter().find(|o| o.get(z) < 2.2).map(|o| o.t);
    assert_eq!(Some(t2), want);
}

/// A plant whose trunk height dips below 1 m over [0.3, 0.5) and whose foot touches
/// over [0.2, 0.25); the trunk's vertical speed is sin(2 pi t).
fn scripted() -> ScriptedPlant {
    ScriptedPlant::new()
        .contact_between(3, 0.2, 0.25)
        .signal(sig("L0.z"), |t| {
            // With the instants' tolerance, as the plant's contacts.
            if (0.3 - 1e-9..0.5 - 1e-9).contains(&t) {
                0.5
            } else {
                2.0
            }
        })
        .signal(sig("L0.vz"), |t| (2.0 * std::f64::consts::PI * t).sin())
}

const SCRIPTED: &str = r#"
world hopper { dt = 0.01; duration = 1.0; }
start Es;
event E1 when ever(contact(L3)) && always(L0.z > 1);
end Ee when !always(L0.z > 1) && t > 10;
Es -> E1;
E1 -> Ee;
maximize: max_ever(L0.vz - min_ever(L0.vz)) + 0 * max_ever(L0.vz);
"#;

#[test]
fn running_values_step_by_step() {
    let p = program(SCRIPTED);
    let g = &p.graph;
    // The two `always(L0.z > 1)` share one slot; inner before outer.
    let kinds: Vec<AggKind> = g.aggregates.iter().map(|a| a.kind).collect();
    assert_eq!(
        kinds,
        [
            AggKind::Ever,
            AggKind::Always,
            AggKind::MinEver,
            AggKind::MaxEver,
            AggKind::MaxEver
        ]
    );
    let mut plant = scripted();
    let mut d = Dispatcher::new(g, &[], &plant);
    // t = 0: every aggregate is its argument at the initial state.
    assert_eq!(d.aggregate_values(), [0.0, 1.0, 0.0, 0.0, 0.0]);
    let (mut lo, mut hi, mut rise) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for k in 0..=100 {
        plant.t = k as f64 * 0.01;
        d.step(plant.t, &plant);
        let t = plant.t;
        let vz = (2.0 * std::f64::consts::PI * t).sin();
        lo = lo.min(vz);
        hi = hi.max(vz);
        rise = rise.max(vz - lo);
        let v = d.aggregate_values();
        let touched = t >= 0.2 - 1e-9;
        let dipped = t >= 0.3 - 1e-9;
        assert_eq!(v[0] == 1.0, touched, "ever at {t}");
        // False from the first violation on, also once the trunk is back above 1 m.
        assert_eq!(v[1] == 1.0, !dipped, "always at {t}");
        assert_eq!(v[2], lo, "min_ever at {t}");
        assert_eq!(v[3], rise, "max_ever of the rise at {t}");
        assert_eq!(v[4], hi, "max_ever at {t}");
        let objective = &g.objective.as_ref().expect("an objective").expr;
        assert_eq!(d.evaluate(objective, &plant), rise, "the objective at {t}");
    }
    // E1 held exactly over [0.2, 0.3): it fired at 0.2 (watched from t = 0).
    let fired: Vec<(String, f64)> = d
        .occurred_events()
        .iter()
        .map(|&(e, t)| (g.events[e].name.clone(), t))
        .collect();
    assert_eq!(fired.len(), 2, "{fired:?}");
    assert_eq!(fired[1].0, "E1");
    assert!((fired[1].1 - 0.2).abs() < 1e-9, "{fired:?}");
}

#[test]
fn a_run_starts_afresh() {
    let p = program(SCRIPTED);
    let mut plant = scripted();
    let mut d = Dispatcher::new(&p.graph, &[], &plant);
    for k in 0..=60 {
        plant.t = k as f64 * 0.01;
        d.step(plant.t, &plant);
    }
    assert_eq!(d.aggregate_values()[1], 0.0, "always broke at 0.3");
    // A new execution of the same graph knows nothing of the last one.
    plant.t = 0.0;
    let d = Dispatcher::with_estimates(&p.graph, &[], &plant, d.into_estimates());
    assert_eq!(d.aggregate_values(), [0.0, 1.0, 0.0, 0.0, 0.0]);
}

#[test]
fn without_aggregates_nothing_is_kept() {
    let p = program(
        &HOP.replace("{OBJECTIVE}", ": L0.z")
            .replace("ever(contact(L3)) && !contact()", "!contact() && L0.vz > 0"),
    );
    assert!(p.graph.aggregates.is_empty());
    let plant = ScriptedPlant::new();
    let d = Dispatcher::new(&p.graph, &[], &plant);
    assert!(d.aggregate_values().is_empty());
}
