//! Dispatcher schedules against hand-computed times: a scripted plant drives hand-built
//! graphs; each run is asserted against times worked out here and snapshot-tested.

mod exec_common;

use egc::exec::{Dispatcher, Estimates};
use egc::graph::{EventId, Expr, PointId, PrimitiveKind};
use egc::sim::Signal;
use egc_exec::testing::{GraphBuilder, ScriptedPlant, drive, trace};

use exec_common::{bell, instant};

const TOL: f64 = 1e-9;

fn occurred_at(d: &Dispatcher<'_>, p: PointId) -> Option<f64> {
    d.occurred_points()
        .iter()
        .chain(
            d.occurred_events()
                .iter()
                .map(|&(e, t)| (d.graph().events[e].point, t))
                .collect::<Vec<_>>()
                .iter(),
        )
        .find(|&&(q, _)| q == p)
        .map(|&(_, t)| t)
}

fn assert_close(what: &str, got: Option<f64>, want: f64) {
    let got = got.unwrap_or_else(|| panic!("{what}: no time"));
    assert!((got - want).abs() < TOL, "{what}: got {got}, want {want}");
}

fn contact3() -> Expr {
    Expr::Contact(Some(3))
}

fn no_contact3() -> Expr {
    Expr::Not(Box::new(Expr::Contact(Some(3))))
}

/// Es -> E1 (link 3 touches down; `m0` and `m` predict it) -> Ee (it leaves again):
/// the frame most of these graphs hang their nodes on.
fn landing_then_take_off(
    b: &mut GraphBuilder,
    m0: Option<Expr>,
    m: Option<Expr>,
) -> (EventId, EventId) {
    let e1 = b.event("E1", contact3());
    let ee = b.end("Ee", no_contact3());
    b.ee(b.start(), e1, m0, m);
    b.ee(e1, ee, None, None);
    (e1, ee)
}

#[test]
fn lead_edge_with_constant_prediction() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, ee) = landing_then_take_off(&mut b, Some(Expr::Const(0.5)), None);
    let c = b.const_bell("C11", u1, 0.1, 0.1, 10.0);
    b.edge(b.ev(e1), b.cp(c, 1), -0.1);
    let (start, peak, end) = b.bell_points(c);
    let g = b.build();

    // The landing comes late (0.53) but the lead points hang on its prediction 0.5.
    let mut plant = ScriptedPlant::new().contact_between(3, 0.53, 0.8);
    let mut d = Dispatcher::new(&g, &[], &plant);
    let t_e1 = 0.5;
    let t_peak = t_e1 - 0.1;
    let t_start = t_peak - 0.1;
    let t_end = t_peak + 0.1;
    assert_close("estimated E1", d.point_time(g.events[e1].point), t_e1);
    assert_close("estimated start", d.point_time(start), t_start);

    let mut outputs = Vec::new();
    drive(&mut d, &mut plant, dt, 1.0, |d| {
        outputs.push((d.now(), d.port_outputs()[0]));
    });
    let a_start = instant(t_start, dt);
    let a_peak = instant(t_peak, dt);
    // The end is re-timed from the peak's actual time.
    let a_end = instant(a_peak + 0.1, dt);
    assert_close("start", occurred_at(&d, start), a_start);
    assert_close("peak", occurred_at(&d, peak), a_peak);
    assert_close("end", occurred_at(&d, end), a_end);
    assert_close("E1", occurred_at(&d, g.events[e1].point), instant(0.53, dt));
    assert_close("Ee", occurred_at(&d, g.events[ee].point), instant(0.8, dt));
    assert!((t_end - a_end).abs() < TOL);
    assert!(d.end_reached() && d.is_over());
    assert!(d.diagnostics().is_empty(), "{:?}", d.diagnostics());

    // The bell between start and end, zero outside (active from the first point's
    // occurrence up to the last point's).
    for &(t, out) in &outputs {
        let want = if t >= a_start - TOL && t < a_end - TOL {
            bell(t, a_start, a_peak.max(t_peak), a_end, 10.0)
        } else {
            0.0
        };
        assert!((out - want).abs() < 1e-9, "output at {t}: {out} vs {want}");
    }
    let at_start = outputs
        .iter()
        .find(|(t, _)| (t - a_start).abs() < TOL)
        .map(|x| x.1);
    assert_close("f(t1) = peak e^-1/2", at_start, 10.0 * (-0.5f64).exp());
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn prediction_changes_below_and_above_epsilon() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    // m only: t2 = t + r (rule 3).
    let (e1, _) = landing_then_take_off(&mut b, None, Some(Expr::Signal(Signal::Clearance)));
    let c = b.const_bell("C12", u1, 0.1, 0.1, 5.0);
    b.edge(b.ev(e1), b.cp(c, 0), 0.1);
    let start = b.cp(c, 0);
    let g = b.build();
    let p1 = g.events[e1].point;

    // Remaining time: the event at 1.0, then 1.02 (a 2% change), then 1.2 (20%).
    let rest = |t: f64| {
        if t < 0.2 - 1e-9 {
            1.0 - t
        } else if t < 0.4 - 1e-9 {
            1.02 - t
        } else {
            1.2 - t
        }
    };
    let mut plant = ScriptedPlant::new()
        .contact_between(3, 1.2, 1.5)
        .signal(Signal::Clearance, rest);
    let mut d = Dispatcher::new(&g, &[], &plant);
    assert_close("E1 at start", d.point_time(p1), 1.0);
    assert_close("start at start", d.point_time(start), 1.1);

    // |1.0 - 1.02| < 0.025 * 2.02: not propagated.
    assert!((1.0f64 - 1.02).abs() < 0.025 * (1.0f64 + 1.02).abs());
    // |1.0 - 1.2| >= 0.025 * 2.2: propagated.
    assert!((1.0f64 - 1.2).abs() >= 0.025 * (1.0f64 + 1.2).abs());

    let mut seen = Vec::new();
    drive(&mut d, &mut plant, dt, 1.6, |d| {
        seen.push((d.now(), d.point_time(p1), d.point_time(start)));
    });
    for &(t, te, ts) in &seen {
        if t < 0.4 - 1e-9 {
            assert_close(&format!("E1 at {t}"), te, 1.0);
            assert_close(&format!("start at {t}"), ts, 1.1);
        } else if t < 1.2 - 1e-9 {
            assert_close(&format!("E1 at {t}"), te, 1.2);
            assert_close(&format!("start at {t}"), ts, 1.3);
        }
    }
    assert_close("E1", occurred_at(&d, p1), instant(1.2, dt));
    assert_close(
        "start",
        occurred_at(&d, start),
        instant(instant(1.2, dt) + 0.1, dt),
    );
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn prediction_with_both_metric_parts_follows_eq_a9() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let (e1, _) = landing_then_take_off(
        &mut b,
        Some(Expr::Const(0.3)),
        Some(Expr::Signal(Signal::Clearance)),
    );
    let g = b.build();
    let p1 = g.events[e1].point;
    let mut plant = ScriptedPlant::new()
        .contact_between(3, 2.0, 2.5)
        .signal(Signal::Clearance, |_| 0.2);
    let mut d = Dispatcher::new(&g, &[], &plant);
    // At t = t1 = 0: t2 = t1 + r0 + r.
    assert_close("E1 at 0", d.point_time(p1), 0.5);
    let mut accepted = 0.5f64;
    drive(&mut d, &mut plant, dt, 0.3, |d| {
        let t = d.now();
        let (t1, r0, r) = (0.0, 0.3, 0.2);
        let disc: f64 = (t - t1 - r0 + r).powi(2) + 4.0 * r0 * r;
        let t2 = 0.5 * (t + t1 + r0 + r + disc.sqrt());
        if (accepted - t2).abs() >= 0.025 * (accepted + t2).abs() {
            accepted = t2;
        }
        assert_close(&format!("E1 at {t}"), d.point_time(p1), accepted);
    });
    assert!(accepted > 0.5, "the prediction moved at least once");
}

#[test]
fn node_anchored_at_both_ends() {
    // Fig. C.2(d): start and end have incoming edges, the peak is split in proportion
    // to the widths (eq. C.4).
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, Some(Expr::Const(0.5)), None);
    let (wb, wf) = (0.1, 0.3);
    let c = b.const_bell("C1", u1, wb, wf, 1.0);
    b.edge(b.ev(e1), b.cp(c, 0), 0.1);
    b.edge(b.ev(e1), b.cp(c, 2), 0.4);
    let (start, peak, end) = b.bell_points(c);
    let g = b.build();

    let mut plant = ScriptedPlant::new().contact_between(3, 0.52, 1.2);
    let mut d = Dispatcher::new(&g, &[], &plant);
    // eq. C.4 on the estimates: p2 = (Δt1 p3 + Δt2 p1) / (Δt1 + Δt2).
    let (p1, p3) = (0.5 + 0.1, 0.5 + 0.4);
    assert_close(
        "estimated peak",
        d.point_time(peak),
        (wb * p3 + wf * p1) / (wb + wf),
    );
    drive(&mut d, &mut plant, dt, 1.5, |_| {});
    let t1 = instant(0.52, dt);
    let (p1, p3) = (t1 + 0.1, t1 + 0.4);
    let p2 = (wb * p3 + wf * p1) / (wb + wf);
    assert_close("start", occurred_at(&d, start), instant(p1, dt));
    assert_close("peak", occurred_at(&d, peak), instant(p2, dt));
    assert_close("end", occurred_at(&d, end), instant(p3, dt));
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn chained_nodes_end_to_start() {
    let dt = 0.004;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, Some(Expr::Const(0.5)), None);
    let c1 = b.const_bell("C12", u1, 0.1, 0.1, 2.0);
    let c2 = b.const_bell("C13", u1, 0.2, 0.1, 3.0);
    b.edge(b.ev(e1), b.cp(c1, 0), 0.1);
    b.edge(b.cp(c1, 2), b.cp(c2, 0), 0.05);
    let g = b.build();

    let mut plant = ScriptedPlant::new().contact_between(3, 0.5, 2.0);
    let mut d = Dispatcher::new(&g, &[], &plant);
    assert_close(
        "estimated C13.end",
        d.point_time(b_cp(&g, c2, 2)),
        0.5 + 0.1 + 0.1 + 0.1 + 0.05 + 0.2 + 0.1,
    );
    drive(&mut d, &mut plant, dt, 1.5, |_| {});
    // Every point is re-timed from the actual time of the one it is computed from.
    let e1_at = instant(0.5, dt);
    let s1 = instant(e1_at + 0.1, dt);
    let k1 = instant(s1 + 0.1, dt);
    let n1 = instant(k1 + 0.1, dt);
    let s2 = instant(n1 + 0.05, dt);
    let k2 = instant(s2 + 0.2, dt);
    let n2 = instant(k2 + 0.1, dt);
    for (p, want) in [
        (b_cp(&g, c1, 0), s1),
        (b_cp(&g, c1, 1), k1),
        (b_cp(&g, c1, 2), n1),
        (b_cp(&g, c2, 0), s2),
        (b_cp(&g, c2, 1), k2),
        (b_cp(&g, c2, 2), n2),
    ] {
        assert_close(&g.points[p].name, occurred_at(&d, p), want);
    }
    insta::assert_snapshot!(trace(&d));
}

fn b_cp(g: &egc::graph::EventGraph, c: usize, i: usize) -> PointId {
    g.controls[c].points[i]
}

#[test]
fn point_already_past_occurs_at_once() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, None, Some(Expr::Signal(Signal::Clearance)));
    let c = b.const_bell("C11", u1, 0.1, 0.1, 1.0);
    b.edge(b.ev(e1), b.cp(c, 1), -0.2);
    let (start, peak, end) = b.bell_points(c);
    let g = b.build();
    // The landing was expected at 1.0; at 0.5 the prediction jumps to 0.55.
    let rest = |t: f64| if t < 0.5 - 1e-9 { 1.0 - t } else { 0.55 - t };
    let mut plant = ScriptedPlant::new()
        .contact_between(3, 0.55, 1.0)
        .signal(Signal::Clearance, rest);
    let mut d = Dispatcher::new(&g, &[], &plant);
    assert_close("estimated start", d.point_time(start), 1.0 - 0.2 - 0.1);
    drive(&mut d, &mut plant, dt, 1.2, |_| {});
    // Start (0.25) and peak (0.35) are past when computed at 0.5: both occur at 0.5;
    // the end follows the peak's actual time.
    let now = instant(0.5, dt);
    assert_close("start", occurred_at(&d, start), now);
    assert_close("peak", occurred_at(&d, peak), now);
    assert_close("end", occurred_at(&d, end), instant(now + 0.1, dt));
    assert!(d.diagnostics().is_empty(), "{:?}", d.diagnostics());
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn constraint7_violation_at_run_time() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, Some(Expr::Const(0.3)), None);
    let c = b.const_bell("C11", u1, 0.1, 0.1, 1.0);
    // The peak 0.35 s before a landing predicted at 0.3: before Es.
    b.edge(b.ev(e1), b.cp(c, 1), -0.35);
    let (start, peak, end) = b.bell_points(c);
    let g = b.build();
    let mut plant = ScriptedPlant::new().contact_between(3, 0.3, 0.6);
    let mut d = Dispatcher::new(&g, &[], &plant);
    drive(&mut d, &mut plant, dt, 1.0, |_| {});
    let diags = d.diagnostics();
    let eg007: Vec<_> = diags.iter().filter(|x| x.code == "EG007").collect();
    assert_eq!(eg007.len(), 2, "{diags:?}");
    assert_eq!(eg007[0].subject, "C11.start");
    assert_eq!(eg007[1].subject, "C11.peak");
    assert!(eg007.iter().all(|x| x.time == 0.0));
    // The run goes on: both occur at once, the end one width after the peak.
    assert_close("start", occurred_at(&d, start), 0.0);
    assert_close("peak", occurred_at(&d, peak), 0.0);
    assert_close("end", occurred_at(&d, end), instant(0.1, dt));
    assert!(d.end_reached());
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn non_positive_prediction_is_reported_and_ignored() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let e1 = b.event("E1", contact3());
    let ee = b.end("Ee", no_contact3());
    b.ee(b.start(), e1, Some(Expr::Const(0.2)), None);
    // m0 reads the state: 0.2 at the start, -0.05 at the landing.
    b.ee(e1, ee, Some(Expr::Signal(Signal::TrampZ)), None);
    let g = b.build();
    let mut plant = ScriptedPlant::new()
        .contact_between(3, 0.2, 0.5)
        .signal(Signal::TrampZ, |t| if t < 0.1 { 0.2 } else { -0.05 });
    let mut d = Dispatcher::new(&g, &[], &plant);
    let pe = g.events[ee].point;
    assert_close("estimated Ee", d.point_time(pe), 0.2 + 0.2);
    let mut at_landing = None;
    drive(&mut d, &mut plant, dt, 0.6, |d| {
        if (d.now() - 0.2).abs() < 1e-9 {
            at_landing = d.point_time(pe);
        }
    });
    let eg003: Vec<_> = d
        .diagnostics()
        .iter()
        .filter(|x| x.code == "EG003")
        .collect();
    assert_eq!(eg003.len(), 1, "{:?}", d.diagnostics());
    assert_eq!(eg003[0].subject, "E1 -> Ee");
    // Ignored: the est-metric (0.2, from the state at start) places Ee from the landing.
    assert_close("Ee after the landing", at_landing, instant(0.2, dt) + 0.2);
    assert_close("Ee", occurred_at(&d, pe), instant(0.5, dt));
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn est_metric_averages_over_three_executions() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, Some(Expr::Const(0.5)), None);
    // A state-dependent delay and width: read at the landing and at the node's start.
    let c = b.bell(
        "C12",
        u1,
        Expr::Signal(Signal::TrampVz),
        Expr::Const(0.1),
        Expr::Const(1.0),
    );
    let edge = b.edge_full(
        b.ev(e1),
        b.cp(c, 0),
        Some(Expr::Signal(Signal::TrampZ)),
        None,
        false,
    );
    let (start, peak) = (b.cp(c, 0), b.cp(c, 1));
    let g = b.build();

    // At t = 0 both signals read 0.2 and 0.1; later each execution has its own value.
    let delays = [0.1, 0.3, 0.5];
    let widths = [0.05, 0.15, 0.25];
    let init = (0.2, 0.1);
    // Expected estimates: the initial values, then the mean of the earlier executions.
    let expected = [
        init,
        (delays[0], widths[0]),
        ((delays[0] + delays[1]) / 2.0, (widths[0] + widths[1]) / 2.0),
    ];
    let mut estimates = Estimates::new(&g);
    for run in 0..3 {
        let (x, w) = (delays[run], widths[run]);
        let mut plant = ScriptedPlant::new()
            .contact_between(3, 0.5, 1.5)
            .signal(Signal::TrampZ, move |t| if t < 0.25 { 0.2 } else { x })
            .signal(Signal::TrampVz, move |t| if t < 0.25 { 0.1 } else { w });
        let mut d = Dispatcher::with_estimates(&g, &[], &plant, estimates);
        let (em, ew) = expected[run];
        assert_close(&format!("run {run} est-metric"), d.est_metric(edge), em);
        assert_close(
            &format!("run {run} est start"),
            d.point_time(start),
            0.5 + em,
        );
        assert_close(
            &format!("run {run} est peak"),
            d.point_time(peak),
            0.5 + em + ew,
        );
        drive(&mut d, &mut plant, dt, 1.5, |_| {});
        let s = instant(0.5 + x, dt);
        assert_close(&format!("run {run} start"), occurred_at(&d, start), s);
        assert_close(
            &format!("run {run} peak"),
            occurred_at(&d, peak),
            instant(s + w, dt),
        );
        estimates = d.into_estimates();
    }
    assert_eq!(estimates.executions(), 3);
    assert_close("mean delay", estimates.edge_metric(edge), 0.3);
    assert_close("mean width", estimates.width(c, 0), 0.15);
    // A plain `new` starts fresh.
    let plant = ScriptedPlant::new()
        .signal(Signal::TrampZ, |_| 0.2)
        .signal(Signal::TrampVz, |_| 0.1);
    let d = Dispatcher::new(&g, &[], &plant);
    assert_close("fresh est-metric", d.est_metric(edge), init.0);
}

#[test]
fn outputs_of_overlapping_nodes_sum_on_their_port() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let u2 = b.port("u2", 2);
    let (e1, _) = landing_then_take_off(&mut b, Some(Expr::Const(0.5)), None);
    let c1 = b.const_bell("C1", u1, 0.1, 0.2, 10.0);
    let c2 = b.const_bell("C2", u1, 0.05, 0.05, -4.0);
    let c3 = b.const_bell("C3", u2, 0.1, 0.1, 7.0);
    b.edge(b.ev(e1), b.cp(c1, 0), 0.0);
    b.edge(b.ev(e1), b.cp(c2, 1), 0.15);
    b.edge(b.ev(e1), b.cp(c3, 0), 0.3);
    let g = b.build();
    let mut plant = ScriptedPlant::new().contact_between(3, 0.5, 2.0);
    let mut d = Dispatcher::new(&g, &[], &plant);
    // All times are multiples of dt here, so actual = scheduled.
    let nodes = [
        (0usize, 0.5, 0.6, 0.8, 10.0),
        (0usize, 0.6, 0.65, 0.7, -4.0),
        (1usize, 0.8, 0.9, 1.0, 7.0),
    ];
    let mut checked = 0;
    drive(&mut d, &mut plant, dt, 1.2, |d| {
        let t = d.now();
        let mut want = [0.0f64; 2];
        for &(port, t1, t2, t3, peak) in &nodes {
            if t >= t1 - TOL && t < t3 - TOL {
                want[port] += bell(t, t1, t2, t3, peak);
            }
        }
        for (port, (&got, &w)) in d.port_outputs().iter().zip(&want).enumerate() {
            assert!((got - w).abs() < 1e-9, "u{} at {t}: {got} vs {w}", port + 1);
        }
        checked += 1;
    });
    assert_eq!(checked, 121);
    // The library's bell agrees with eq. 5.5 as written here.
    let f = PrimitiveKind::Bell.output(0.55, &[0.5, 0.6, 0.8], &[10.0], &[]);
    assert!((f - bell(0.55, 0.5, 0.6, 0.8, 10.0)).abs() < 1e-12);
}

#[test]
fn delay_edges_wait_for_their_reference() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let e1 = b.event("E1", contact3());
    let e2 = b.event("E2", no_contact3());
    let ee = b.end("Ee", Expr::Contact(Some(2)));
    b.ee(b.start(), e1, Some(Expr::Const(0.5)), None);
    // Unpredicted: E2 has no estimate until it occurs.
    b.ee(e1, e2, None, None);
    b.ee(e2, ee, None, None);
    let c = b.const_bell("C12", u1, 0.1, 0.1, 1.0);
    b.edge(b.ev(e1), b.cp(c, 0), 0.1);
    // The end hangs on the take-off.
    b.edge(b.ev(e2), b.cp(c, 2), 0.0);
    let lonely = b.const_bell("C9", u1, 0.1, 0.1, 1.0);
    let (start, peak, end) = b.bell_points(c);
    let g = b.build();
    // The landing is expected at 0.5 but comes at 0.7; the take-off at 0.95.
    let mut plant = ScriptedPlant::new().contact_between(3, 0.7, 0.95);
    let mut d = Dispatcher::new(&g, &[], &plant);
    assert_close("estimated start", d.point_time(start), 0.6);
    assert_eq!(
        d.point_time(end),
        None,
        "no estimate behind an unpredicted event"
    );
    let mut active_at_090 = None;
    drive(&mut d, &mut plant, dt, 1.2, |d| {
        if (d.now() - 0.9).abs() < 1e-9 {
            active_at_090 = Some(d.set_sizes().1);
        }
    });
    // The start does not fire at its estimate 0.6 but 0.1 after the actual landing.
    let s = instant(instant(0.7, dt) + 0.1, dt);
    assert_close("start", occurred_at(&d, start), s);
    assert_close("peak", occurred_at(&d, peak), instant(s + 0.1, dt));
    // The node stays active until the take-off places its end.
    assert_eq!(active_at_090, Some(1));
    assert_close("end", occurred_at(&d, end), instant(0.95, dt));
    // The node without any anchor is reported once, at the start.
    let unanchored: Vec<_> = d
        .diagnostics()
        .iter()
        .filter(|x| x.code == "EX005")
        .collect();
    assert_eq!(unanchored.len(), 1);
    assert_eq!(unanchored[0].subject, g.controls[lonely].name);
    assert!(occurred_at(&d, b_cp(&g, lonely, 0)).is_none());
    insta::assert_snapshot!(trace(&d));
}

#[test]
fn nan_prediction_is_reported_and_the_run_goes_on() {
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, None, Some(Expr::Signal(Signal::Clearance)));
    let c = b.bell(
        "C12",
        u1,
        Expr::Signal(Signal::TrampZ),
        Expr::Const(0.1),
        Expr::Const(1.0),
    );
    b.edge(b.ev(e1), b.cp(c, 0), 0.1);
    let (start, peak) = (b.cp(c, 0), b.cp(c, 1));
    let g = b.build();
    // The remaining time is 0.5 - t until 0.2, then NaN; the width is NaN at the
    // node's start (0.1 at t = 0, its estimate).
    let mut plant = ScriptedPlant::new()
        .contact_between(3, 0.4, 0.9)
        .signal(Signal::Clearance, |t| {
            if t < 0.2 - 1e-9 { 0.5 - t } else { f64::NAN }
        })
        .signal(Signal::TrampZ, |t| if t < 0.1 { 0.1 } else { f64::NAN });
    let mut d = Dispatcher::new(&g, &[], &plant);
    drive(&mut d, &mut plant, dt, 1.0, |_| {});
    let codes: Vec<_> = d
        .diagnostics()
        .iter()
        .map(|x| (x.code, x.subject.as_str()))
        .collect();
    assert_eq!(codes, [("EX001", "Es -> E1"), ("EX002", "C12.width_b")]);
    // The prediction 0.5 is kept; the width falls back to its estimate 0.1.
    let s = instant(instant(0.4, dt) + 0.1, dt);
    assert_close("start", occurred_at(&d, start), s);
    assert_close("peak", occurred_at(&d, peak), instant(s + 0.1, dt));
    assert!(d.end_reached());
}

#[test]
fn node_anchored_at_its_end_steps_back_by_the_widths() {
    // Fig. C.2(b): only the last point has an incoming edge.
    let dt = 0.01;
    let mut b = GraphBuilder::new();
    let u1 = b.port("u1", 1);
    let (e1, _) = landing_then_take_off(&mut b, Some(Expr::Const(0.6)), None);
    let c = b.const_bell("C21", u1, 0.15, 0.05, 1.0);
    b.edge(b.ev(e1), b.cp(c, 2), -0.02);
    let (start, peak, end) = b.bell_points(c);
    let g = b.build();
    let mut plant = ScriptedPlant::new().contact_between(3, 0.6, 1.0);
    let mut d = Dispatcher::new(&g, &[], &plant);
    let t_end = 0.6 - 0.02;
    let t_peak = t_end - 0.05;
    let t_start = t_peak - 0.15;
    assert_close("estimated start", d.point_time(start), t_start);
    drive(&mut d, &mut plant, dt, 1.2, |_| {});
    assert_close("start", occurred_at(&d, start), instant(t_start, dt));
    // After the start occurs the peak lies between two anchors: split in proportion.
    let a = instant(t_start, dt);
    let p = a + (t_end - a) * 0.15 / (0.15 + 0.05);
    assert_close("peak", occurred_at(&d, peak), instant(p, dt));
    assert_close("end", occurred_at(&d, end), instant(t_end, dt));
}
