//! Simulator speed: forward dynamics (ABA and the unit vector method, and the planar
//! fast path's kinematics, ABA and trampoline reaction), one RK4 step in flight and in
//! contact with the trampoline (planar and full 3-D paths), and a whole 20 s free-flight
//! run.
//!
//! Times are the benchmark thread's CPU time, not wall-clock time, so that other work on
//! a shared machine does not inflate them.

use std::hint::black_box;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use egc::sim::{Hopper, HopperWorld, Simulator, World};
use egc_sim::dynamics::{Kinematics, TreeState, articulated_body, unit_vector, workspace};
use egc_sim::model::Model;
use egc_sim::planar;
use egc_sim::spatial::SpatialVector;
use nalgebra::{UnitQuaternion, Vector3};

/// CPU time of the calling thread, in nanoseconds (formatted like wall-clock time).
struct ThreadCpuTime;

fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec for the duration of the call.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns() - start
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        // Nanoseconds, as wall-clock time uses.
        WallTime.formatter()
    }
}

type Bench = Criterion<ThreadCpuTime>;

const Q: [f64; 3] = [-0.4, 0.9, -0.7];
const DQ: [f64; 3] = [2.0, -3.0, 4.0];

fn sample() -> (Model, Kinematics, [f64; 3], [SpatialVector; 4]) {
    let model = Model::new(&Hopper::default().robot());
    let cs = TreeState {
        base_position: Vector3::new(0.1, -0.2, 1.5),
        base_rotation: UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.5, 0.2))
            .to_rotation_matrix()
            .into_inner(),
        q: &Q,
        base_velocity: Vector3::new(0.8, -0.3, 3.0),
        base_omega: Vector3::new(1.5, -2.0, 0.7),
        dq: &DQ,
    };
    let kin = Kinematics::of(&model, &cs);
    let f_ext = [SpatialVector::new(1.0, -2.0, 30.0, 0.5, 0.1, -0.3); 4];
    (model, kin, [1.0, -2.0, 0.5], f_ext)
}

fn dynamics(c: &mut Bench) {
    let (model, kin, tau, f_ext) = sample();
    let dq = DQ;
    let mut ws = workspace(&model);
    let mut qdd = [0.0; 3];
    c.bench_function("aba", |b| {
        b.iter(|| {
            articulated_body(
                black_box(&model),
                black_box(&kin),
                &mut ws,
                &dq,
                &tau,
                &f_ext,
                &mut qdd,
            )
        })
    });
    c.bench_function("unit_vector", |b| {
        b.iter(|| unit_vector(black_box(&model), black_box(&kin), &dq, &tau, &f_ext))
    });
    let cs = TreeState {
        base_position: Vector3::new(0.1, -0.2, 1.5),
        base_rotation: nalgebra::Matrix3::identity(),
        q: &Q,
        base_velocity: Vector3::new(0.8, -0.3, 3.0),
        base_omega: Vector3::new(1.5, -2.0, 0.7),
        dq: &dq,
    };
    let ps = planar::PlanarState {
        base_position: nalgebra::Vector2::new(0.1, 1.5),
        base_pitch: (0.3f64.cos(), 0.3f64.sin()),
        q: &Q,
        base_velocity: nalgebra::Vector2::new(0.8, 3.0),
        base_omega: -2.0,
        dq: &dq,
    };
    let mut pk = planar::PlanarKinematics::new(&model);
    pk.update(&model, &ps);
    let pf = [planar::PlanarVector::new(1.0, 30.0, 0.1); 4];
    let mut scratch = planar::PlanarKinematics::new(&model);
    c.bench_function("planar_kinematics", |b| {
        b.iter(|| scratch.update(black_box(&model), black_box(&ps)))
    });
    let mut pws = planar::workspace(&model);
    c.bench_function("planar_aba", |b| {
        b.iter(|| {
            planar::articulated_body(
                black_box(&model),
                black_box(&pk),
                &mut pws,
                &dq,
                &tau,
                &pf,
                &mut qdd,
            )
        })
    });
    let tramp = egc::sim::Trampoline::default();
    let (ea, eb) = (
        nalgebra::Vector2::new(0.1, -0.2),
        nalgebra::Vector2::new(0.5, 0.3),
    );
    let xi = planar::PlanarVector::new(0.3, -1.0, 0.7);
    c.bench_function("planar_reaction", |b| {
        b.iter(|| planar::reaction(&tramp, 0.1, black_box(&ea), black_box(&eb), &xi, 0.0, -0.1))
    });
    let mut k3 = Kinematics::new(&model);
    c.bench_function("kinematics", |b| {
        b.iter(|| k3.update(black_box(&model), black_box(&cs), true))
    });
}

fn steps(c: &mut Bench) {
    let flight_world = HopperWorld {
        trampoline: None,
        ..HopperWorld::default()
    };
    let flight = Simulator::new(&flight_world.world()).unwrap();
    c.bench_function("step_flight", |b| {
        b.iter_batched_ref(
            || flight.clone(),
            |s| s.step(black_box(&[1.0, -1.0, 0.5])),
            BatchSize::SmallInput,
        )
    });
    // 1 s after the drop every link is in the trampoline (the folded landing of docs/robot.md, "Known weak spots").
    let mut contact = Simulator::new(&World::default()).unwrap();
    while contact.time() < 1.0 {
        contact.step(&[0.0; 3]).unwrap();
    }
    assert!(contact.observation().contact.iter().all(|&c| c));
    c.bench_function("step_contact", |b| {
        b.iter_batched_ref(
            || contact.clone(),
            |s| s.step(black_box(&[1.0, -1.0, 0.5])),
            BatchSize::SmallInput,
        )
    });
    // The same step on the full 3-D path, for the planar fast path's ratio.
    let mut spatial = contact.clone();
    spatial.set_planar_path(false);
    c.bench_function("step_contact_spatial", |b| {
        b.iter_batched_ref(
            || spatial.clone(),
            |s| s.step(black_box(&[1.0, -1.0, 0.5])),
            BatchSize::SmallInput,
        )
    });
    let mut group = c.benchmark_group("run");
    group.sample_size(10);
    group.bench_function("free_flight_20s", |b| {
        b.iter(|| {
            let mut s = Simulator::new(&flight_world.world()).unwrap();
            for _ in 0..20_000 {
                s.step(&[0.0; 3]).unwrap();
            }
            s.observation().height
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = dynamics, steps
}
criterion_main!(benches);
