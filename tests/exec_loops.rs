//! Loops (`repeat` edges) in the dispatcher: lap schedules driven by a scripted plant,
//! asserted against times worked out here from the script, lap by lap.

mod exec_common;

use egc::exec::Dispatcher;
use egc::graph::{EventGraph, Expr, PointId};
use egc::sim::Signal;
use egc_exec::testing::{GraphBuilder, ScriptedPlant, drive};

use exec_common::{bell, instant};

const TOL: f64 = 1e-9;

/// Every time point `p` occurred, in order.
fn times_of(d: &Dispatcher<'_>, p: PointId) -> Vec<f64> {
    let g = d.graph();
    let events = d
        .occurred_events()
        .iter()
        .map(|&(e, t)| (g.events[e].point, t));
    let points = d.occurred_points().iter().copied();
    events
        .chain(points)
        .filter(|&(q, _)| q == p)
        .map(|(_, t)| t)
        .collect()
}

fn assert_times(what: &str, got: &[f64], want: &[f64]) {
    assert_eq!(got.len(), want.len(), "{what}: got {got:?}, want {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < TOL, "{what}: got {got:?}, want {want:?}");
    }
}

fn contact3() -> Expr {
    Expr::Contact(Some(3))
}

fn no_contact3() -> Expr {
    Expr::Not(Box::new(Expr::Contact(Some(3))))
}

/// A foot that is on the ground for 0.2 s every 0.7 s, from 0.3 s on, for `laps` laps.
fn hopping(laps: usize) -> ScriptedPlant {
    (0..laps).fold(ScriptedPlant::new(), |p, k| {
        let at = 0.3 + 0.7 * k as f64;
        p.contact_between(3, at, at + 0.2)
    })
}

/// Touch-down `Td` and take-off `To` (watched for 0.05 s after `Td`), a `repeat` edge
/// back from `To` (hold-off 0.1 s), and a pulse `C` 0.02 s after each touch-down.
struct Hop {
    g: EventGraph,
    td: PointId,
    to: PointId,
    c: [PointId; 3],
}

fn hop_graph(max_laps: Option<u64>, exit_after: Option<f64>) -> Hop {
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let td = b.event("Td", contact3());
    let to = b.event("To", no_contact3());
    let exits = match exit_after {
        Some(t) => {
            let cond = Expr::Bin(
                egc::graph::BinOp::Gt,
                Box::new(Expr::Signal(Signal::Time)),
                Box::new(Expr::Const(t)),
            );
            let stop = b.end("Stop", cond);
            b.ee(b.start(), stop, None, None);
            vec![stop]
        }
        None => {
            let never = b.end("Never", Expr::Const(0.0));
            b.ee(b.start(), never, None, None);
            Vec::new()
        }
    };
    b.ee(b.start(), td, None, None);
    let e = b.ee(td, to, None, None);
    b.hold_off(e, 0.05);
    let back = b.repeat(to, td, None, None, max_laps, exits);
    b.hold_off(back, 0.1);
    let c = b.const_bell("C", u1, 0.03, 0.03, 5.0);
    b.edge(b.ev(td), b.cp(c, 0), 0.02);
    let (tdp, top) = (b.ev(td), b.ev(to));
    let cps = [b.cp(c, 0), b.cp(c, 1), b.cp(c, 2)];
    Hop {
        g: b.build(),
        td: tdp,
        to: top,
        c: cps,
    }
}

/// The lap every test below runs: touch-down `Td` (predicted `td_by` after the start),
/// take-off `To` watched for 0.05 s after it, and a `repeat` edge back from `To` (by
/// `back_by`, hold-off 0.1 s, at most `max_laps`), beside an end node that never occurs.
fn lap(
    b: &mut GraphBuilder,
    td_by: Option<f64>,
    back_by: Option<f64>,
    max_laps: Option<u64>,
) -> (usize, usize) {
    let td = b.event("Td", contact3());
    let to = b.event("To", no_contact3());
    let never = b.end("Never", Expr::Const(0.0));
    b.ee(b.start(), never, None, None);
    b.ee(b.start(), td, td_by.map(Expr::Const), None);
    let e = b.ee(td, to, None, None);
    b.hold_off(e, 0.05);
    let back = b.repeat(to, td, back_by.map(Expr::Const), None, max_laps, Vec::new());
    b.hold_off(back, 0.1);
    (td, to)
}

#[test]
fn a_lap_count_bounds_the_laps_and_every_lap_re_arms_its_nodes() {
    let dt = 0.001;
    let h = hop_graph(Some(3), None);
    let mut plant = hopping(6);
    let mut d = Dispatcher::new(&h.g, &[], &plant);
    let mut outputs = Vec::new();
    drive(&mut d, &mut plant, dt, 4.5, |d| {
        outputs.push((d.now(), d.port_outputs()[0]))
    });
    // Three laps: touch-downs at 0.3, 1.0, 1.7 and take-offs 0.2 s later; the
    // fourth touch-down (2.4) is not watched for.
    let td: Vec<f64> = (0..3).map(|k| instant(0.3 + 0.7 * k as f64, dt)).collect();
    let to: Vec<f64> = td.iter().map(|t| instant(t + 0.2, dt)).collect();
    assert_times("Td", &times_of(&d, h.td), &td);
    assert_times("To", &times_of(&d, h.to), &to);
    // The pulse, once per lap, from each lap's own touch-down.
    let starts: Vec<f64> = td.iter().map(|t| instant(t + 0.02, dt)).collect();
    let peaks: Vec<f64> = starts.iter().map(|t| instant(t + 0.03, dt)).collect();
    let ends: Vec<f64> = peaks.iter().map(|t| instant(t + 0.03, dt)).collect();
    assert_times("C.start", &times_of(&d, h.c[0]), &starts);
    assert_times("C.peak", &times_of(&d, h.c[1]), &peaks);
    assert_times("C.end", &times_of(&d, h.c[2]), &ends);
    // Each lap's pulse hangs from that lap's touch-down, whose previous event (the
    // take-off of the lap before) is re-armed by the touch-down itself: it has occurred
    // for this lap, so Constraint 7 has nothing to report.
    assert!(
        d.diagnostics().iter().all(|x| x.code != "EG007"),
        "{:?}",
        d.diagnostics()
    );
    // The torque is the bell of each lap while it is active, and 0 otherwise.
    for &(t, out) in &outputs {
        let lap = (0..3).find(|&k| t >= starts[k] - TOL && t < ends[k] - TOL);
        let want = match lap {
            Some(k) => bell(t, starts[k], peaks[k], ends[k], 5.0),
            None => 0.0,
        };
        assert!(
            (out - want).abs() < 1e-9,
            "torque at {t}: {out}, want {want}"
        );
    }
}

#[test]
fn an_exit_event_stops_the_next_lap_from_beginning() {
    let dt = 0.001;
    // The exit occurs at 1.101 s: lap 2 has begun (at 0.5) and runs to its end; lap 3
    // would begin at the take-off at 1.2 and does not.
    let h = hop_graph(None, Some(1.1));
    let mut plant = hopping(6);
    let mut d = Dispatcher::new(&h.g, &[], &plant);
    drive(&mut d, &mut plant, dt, 4.5, |_| {});
    let td = [instant(0.3, dt), instant(1.0, dt)];
    let to = [instant(0.5, dt), instant(1.2, dt)];
    assert_times("Td", &times_of(&d, h.td), &td);
    assert_times("To", &times_of(&d, h.to), &to);
    assert_eq!(times_of(&d, h.c[0]).len(), 2);
    // Nothing is left waiting: the run is over once the last lap's pulse is.
    assert!(d.is_over());
}

#[test]
fn without_an_exit_the_laps_go_on_to_the_end_of_the_run() {
    let dt = 0.001;
    let h = hop_graph(None, None);
    let mut plant = hopping(6);
    let mut d = Dispatcher::new(&h.g, &[], &plant);
    drive(&mut d, &mut plant, dt, 4.5, |_| {});
    let td: Vec<f64> = (0..6).map(|k| instant(0.3 + 0.7 * k as f64, dt)).collect();
    assert_times("Td", &times_of(&d, h.td), &td);
    assert_eq!(times_of(&d, h.c[2]).len(), 6);
    // The seventh touch-down is watched for, and never comes.
    assert!(!d.is_over());
}

#[test]
fn a_hold_off_keeps_a_chattering_contact_from_ending_the_lap() {
    let dt = 0.001;
    // The foot bounces: in contact 0.3-0.302, off for 1 ms, then on until 0.5.
    let script = || {
        ScriptedPlant::new()
            .contact_between(3, 0.3, 0.302)
            .contact_between(3, 0.303, 0.5)
    };
    let run = |hold: Option<f64>| {
        let mut b = GraphBuilder::new();
        b.port("u1", 1);
        let td = b.event("Td", contact3());
        let to = b.end("To", no_contact3());
        b.ee(b.start(), td, None, None);
        let e = b.ee(td, to, None, None);
        if let Some(h) = hold {
            b.hold_off(e, h);
        }
        let top = b.ev(to);
        let g = b.build();
        let mut plant = script();
        let mut d = Dispatcher::new(&g, &[], &plant);
        drive(&mut d, &mut plant, dt, 1.0, |_| {});
        times_of(&d, top)
    };
    // Without a hold-off the bounce is taken for the take-off; with 0.05 s it is not.
    assert_times("To, no hold-off", &run(None), &[instant(0.302, dt)]);
    assert_times("To, hold-off 0.05", &run(Some(0.05)), &[instant(0.5, dt)]);
}

#[test]
fn a_pulse_still_active_at_the_next_lap_finishes_first_and_then_runs_again() {
    let dt = 0.001;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (_, to) = lap(&mut b, None, None, None);
    // 0.8 s long, from each take-off: longer than a lap (0.7 s).
    let c = b.const_bell("C", u1, 0.4, 0.4, 1.0);
    b.edge(b.ev(to), b.cp(c, 0), 0.0);
    let (cs, ce) = (b.cp(c, 0), b.cp(c, 2));
    let g = b.build();
    let mut plant = hopping(4);
    let mut d = Dispatcher::new(&g, &[], &plant);
    let mut max_out: f64 = 0.0;
    drive(&mut d, &mut plant, dt, 3.5, |d| {
        max_out = max_out.max(d.port_outputs()[0]);
    });
    // Lap 1's pulse runs 0.5-1.3; lap 2's take-off (1.2) finds it active, so lap 2's
    // pulse starts when it ends, at 1.3 (its reference is past: at once), and so on.
    let starts = times_of(&d, cs);
    let ends = times_of(&d, ce);
    let s0 = instant(0.5, dt);
    let e0 = instant(instant(s0 + 0.4, dt) + 0.4, dt);
    assert!((starts[0] - s0).abs() < TOL && (ends[0] - e0).abs() < TOL);
    assert!((starts[1] - e0).abs() < TOL, "{starts:?} {ends:?}");
    // Never two instances at once: the torque never exceeds one pulse's peak, and
    // every start comes at or after the previous end.
    assert!(max_out <= 1.0 + 1e-12, "{max_out}");
    for k in 1..starts.len() {
        assert!(starts[k] >= ends[k - 1] - TOL, "{starts:?} {ends:?}");
    }
}

#[test]
fn a_lead_before_the_head_is_placed_from_the_repeat_edges_prediction() {
    let dt = 0.001;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    // Touch-down predicted 0.3 s after the start, and 0.5 s after each take-off: both
    // exact for the script.
    let (td, _) = lap(&mut b, Some(0.3), Some(0.5), Some(4));
    let c = b.const_bell("C", u1, 0.05, 0.05, 1.0);
    b.edge(b.ev(td), b.cp(c, 1), -0.1);
    let peak = b.cp(c, 1);
    let g = b.build();
    let mut plant = hopping(6);
    let mut d = Dispatcher::new(&g, &[], &plant);
    drive(&mut d, &mut plant, dt, 4.5, |_| {});
    // The peak 0.1 s before each predicted touch-down: 0.2, then 0.9, 1.6, 2.3.
    let want: Vec<f64> = (0..4)
        .map(|k| instant(0.3 + 0.7 * k as f64 - 0.1, dt))
        .collect();
    assert_times("C.peak", &times_of(&d, peak), &want);
    // No lap's lead comes before the take-off that began the lap (Constraint 7).
    assert!(
        d.diagnostics().iter().all(|x| x.code != "EG007"),
        "{:?}",
        d.diagnostics()
    );
}

#[test]
fn a_sampled_value_is_the_state_at_the_events_last_occurrence_lap_by_lap() {
    let dt = 0.001;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (td, _) = lap(&mut b, None, None, Some(3));
    // The peak is 10 * (the time of this lap's touch-down): `t@Td`, a sample at slot 0
    // after the graph's (no) parameters.
    let sample = Expr::Sampled {
        signal: Signal::Time,
        slot: 0,
        index: 0,
    };
    let peak = Expr::Bin(
        egc::graph::BinOp::Mul,
        Box::new(Expr::Const(10.0)),
        Box::new(sample),
    );
    let c = b.bell("C", u1, Expr::Const(0.02), Expr::Const(0.02), peak);
    b.edge(b.ev(td), b.cp(c, 0), 0.01);
    let cpeak = b.cp(c, 1);
    let mut g = b.build();
    g.samples.push(egc::graph::Sample {
        recorded: egc::graph::Recorded::Value(Signal::Time),
        event: td,
        index: 0,
    });
    g.number_samples();
    let mut plant = hopping(4);
    let mut d = Dispatcher::new(&g, &[], &plant);
    let mut at_peak = Vec::new();
    drive(&mut d, &mut plant, dt, 3.0, |d| {
        if d.has_occurred(cpeak) && d.point_time(cpeak) == Some(d.now()) {
            at_peak.push(d.port_outputs()[0]);
        }
    });
    // At each lap's peak the torque is the bell's peak: 10 * that lap's touch-down.
    let want: Vec<f64> = (0..3)
        .map(|k| 10.0 * instant(0.3 + 0.7 * k as f64, dt))
        .collect();
    assert_times("torque at the peaks", &at_peak, &want);
}

#[test]
fn a_servo_drives_its_port_toward_the_target_within_its_limit() {
    let dt = 0.001;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let td = b.event("Td", contact3());
    let ee = b.end("Ee", no_contact3());
    b.ee(b.start(), td, None, None);
    b.ee(td, ee, None, None);
    let pitch = Signal::Link(0, egc::sim::LinkQuantity::Pitch);
    let wy = Signal::Link(0, egc::sim::LinkQuantity::Wy);
    let c = b.servo(
        "S",
        u1,
        Expr::Const(0.3),
        [
            Expr::Const(0.1),
            Expr::Const(200.0),
            Expr::Const(10.0),
            Expr::Const(30.0),
        ],
        [Expr::Signal(pitch), Expr::Signal(wy)],
    );
    b.edge(b.ev(td), b.cp(c, 0), 0.05);
    let g = b.build();
    let mut plant = ScriptedPlant::new()
        .contact_between(3, 0.2, 1.0)
        .signal(pitch, |t| 0.5 * (3.0 * t).sin())
        .signal(wy, |t| 1.5 * (3.0 * t).cos());
    let mut d = Dispatcher::new(&g, &[], &plant);
    let mut seen = 0;
    drive(&mut d, &mut plant, dt, 1.0, |d| {
        let t = d.now();
        let (t1, t2) = (instant(0.25, dt), instant(0.25, dt) + 0.3);
        let want = if t >= t1 - TOL && t < t2 - TOL {
            seen += 1;
            let u = 200.0 * (0.1 - 0.5 * (3.0 * t).sin()) - 10.0 * 1.5 * (3.0 * t).cos();
            u.clamp(-30.0, 30.0)
        } else {
            0.0
        };
        let got = d.port_outputs()[0];
        assert!((got - want).abs() < 1e-9, "at {t}: {got}, want {want}");
    });
    assert!(seen > 250, "{seen}");
}

#[test]
fn a_pulse_that_ends_as_its_lap_ends_is_not_held_against_the_next_lap() {
    let dt = 0.001;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (td, _) = lap(&mut b, None, None, None);
    // From 0.02 s after each touch-down to 0.1995 s after it: its end is due within the
    // step in which the take-off (0.2 s after the touch-down) begins the next lap.
    let c = b.const_bell("C", u1, 0.03, 0.1495, 1.0);
    b.edge(b.ev(td), b.cp(c, 0), 0.02);
    let ce = b.cp(c, 2);
    let g = b.build();
    let mut plant = hopping(4);
    let mut d = Dispatcher::new(&g, &[], &plant);
    drive(&mut d, &mut plant, dt, 3.0, |_| {});
    assert_eq!(times_of(&d, ce).len(), 4);
    // The end belongs to the lap of its touch-down, whose previous event came before it.
    assert!(
        d.diagnostics().iter().all(|x| x.code != "EG007"),
        "{:?}",
        d.diagnostics()
    );
}
