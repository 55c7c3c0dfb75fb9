#![allow(missing_docs)] // criterion_group! generates undocumented items
//! Full real-time updates (the paper's ACTPU) and the Stewart kinematics.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use zd_control::path::{Circle, DesiredPath, FixedOrientation};
use zd_control::{
    example1, example2, Algorithm, Derivative, MotionLimits, MotionPolicy, Redundancy,
    SerialTracker, StewartTracker, TrackerConfig,
};
use zd_kinematics::stewart::{PlatformPose, StewartData, StewartGeometry};
use zd_kinematics::{samples, Task};

fn stewart(c: &mut Criterion) {
    let g = StewartGeometry::default();
    let mut d = StewartData::default();
    let target = PlatformPose::from_xyz_rpy([0.05, -0.03, 1.02], [0.02, -0.01, 0.03]).unwrap();
    g.ik_jacobian(&target, &mut d).unwrap();
    let legs = *d.legs();
    // A warm start as in a 1 kHz loop: the pose one millisecond earlier on Example 2's path.
    let path = example2::path();
    let near = PlatformPose {
        position: target.position - 1e-3 * path.sample(1.0).velocity,
        rotation: target.rotation,
    };
    let mut grp = c.benchmark_group("stewart");
    grp.bench_function("ik", |b| {
        b.iter(|| g.inverse_kinematics(black_box(&target), &mut d).unwrap())
    });
    grp.bench_function("ik+jacobian", |b| {
        b.iter(|| g.ik_jacobian(black_box(&target), &mut d).unwrap())
    });
    grp.bench_function("fk-warm", |b| {
        b.iter(|| {
            g.forward_kinematics(black_box(&legs), black_box(&near), &mut d)
                .unwrap()
        })
    });
    for name in ["NI", "ZD-III"] {
        let cfg = example2::config(name.parse::<Algorithm>().unwrap(), Derivative::Known, 0.001);
        let mut t = StewartTracker::new(g, cfg, example2::pose0()).unwrap();
        let mut l = t.legs_at(&example2::pose0()).unwrap();
        let mut next = [0.0; 6];
        let mut k = 0u64;
        grp.bench_function(format!("{name}-update (fk included)"), |b| {
            b.iter(|| {
                let s = path.sample(k as f64 * 1e-3);
                t.step(&s, &l, &mut next).unwrap();
                l = next;
                k += 1;
            })
        });
    }
    grp.finish();
}

/// The Panda and a 5 cm circle through its ready pose's tip, the tip's
/// orientation held.
fn panda_circle() -> (zd_kinematics::SerialChain, FixedOrientation<Circle>) {
    let panda = samples::panda().unwrap();
    let mut d = panda.data();
    panda
        .forward_kinematics(&mut d, &samples::PANDA_READY)
        .unwrap();
    let circle = FixedOrientation {
        path: Circle::through(d.tip_position(), 0.05, 4.0).unwrap(),
        rotation: *d.tip_rotation(),
    };
    (panda, circle)
}

fn serial(c: &mut Criterion) {
    let mut grp = c.benchmark_group("serial-update");
    let clover = example1::path();
    for name in ["NI", "ZD-I", "ZD-II", "ZD-III"] {
        let cfg = example1::config(name.parse::<Algorithm>().unwrap(), Derivative::Known, 0.001);
        let mut t = SerialTracker::new(example1::chain(), cfg).unwrap();
        let mut theta = example1::theta0();
        let mut next = [0.0; 5];
        let mut k = 0u64;
        grp.bench_function(format!("example1-planar5/{name}"), |b| {
            b.iter(|| {
                let s = clover.sample(k as f64 * 1e-3);
                t.step(&s, &theta, &mut next).unwrap();
                theta = next;
                k += 1;
            })
        });
    }
    let (panda, circle) = panda_circle();
    // The minimum-norm law, DIK, and ZD-III with the posture objective in
    // the null space (docs/redundancy.md).
    let posture = Redundancy::default().with_posture(1.0);
    for (task, name, redundancy) in [
        (Task::Position, "ZD-III", Redundancy::NONE),
        (Task::Pose, "ZD-III", Redundancy::NONE),
        (Task::Pose, "DIK", Redundancy::NONE),
        (Task::Pose, "ZD-III+posture", posture),
    ] {
        let algorithm = name
            .trim_end_matches("+posture")
            .parse::<Algorithm>()
            .unwrap();
        let cfg = TrackerConfig::new(algorithm, task, 0.001).with_redundancy(redundancy);
        let mut t = SerialTracker::new(panda.clone(), cfg).unwrap();
        let mut q = samples::PANDA_READY;
        let mut next = [0.0; 7];
        let mut k = 0u64;
        grp.bench_function(format!("panda-7dof-{}/{name}", task.name()), |b| {
            b.iter(|| {
                let s = circle.sample(k as f64 * 1e-3);
                t.step(&s, &q, &mut next).unwrap();
                q = next;
                k += 1;
            })
        });
    }
    bounded(&mut grp, &panda, &circle);
    grp.finish();
}

/// The Panda's ZD-III pose step with bounds as constraints
/// (docs/redundancy.md), with the posture objective: no bound active (the
/// QP skipped), and panda_joint7 held to 0.02 rad/s, below what the circle
/// asks of it, so that one bound is active on nearly every step and the QP
/// runs (the share is said on stderr).
fn bounded(
    grp: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    panda: &zd_kinematics::SerialChain,
    circle: &FixedOrientation<Circle>,
) {
    let free = MotionLimits::none(7, MotionPolicy::Qp);
    let mut slow = free.clone();
    slow.velocity[6] = 0.02;
    let posture = Redundancy::default().with_posture(1.0);
    for (limits, label) in [(free, "no bound active"), (slow, "one bound active")] {
        let cfg = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Pose, 0.001)
            .with_redundancy(posture);
        let mut t = SerialTracker::new(panda.clone(), cfg)
            .unwrap()
            .with_motion_limits(&limits)
            .unwrap();
        let mut q = samples::PANDA_READY;
        let mut next = [0.0; 7];
        let mut k = 0u64;
        for _ in 0..1000 {
            t.step(&circle.sample(k as f64 * 1e-3), &q, &mut next)
                .unwrap();
            q = next;
            k += 1;
        }
        let before = t.stats();
        grp.bench_function(
            format!("panda-7dof-pose/ZD-III+posture+qp ({label})"),
            |b| {
                b.iter(|| {
                    let s = circle.sample(k as f64 * 1e-3);
                    t.step(&s, &q, &mut next).unwrap();
                    q = next;
                    k += 1;
                })
            },
        );
        let after = t.stats();
        let share = (after.bound_steps - before.bound_steps) as f64
            / (after.steps - before.steps).max(1) as f64;
        eprintln!(
            "  ({label}: a bound active on {:.1} % of the measured steps)",
            100.0 * share
        );
    }
}

/// The tracker's step alone, the desired samples computed beforehand (one
/// period of the path, replayed in order): what the step-cost targets of docs/performance.md
/// measure, the desired path being the caller's.
fn presampled(c: &mut Criterion) {
    fn replay<const N: usize>(
        grp: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
        id: &str,
        mut t: SerialTracker,
        samples: &[zd_control::path::PathSample],
        start: [f64; N],
    ) {
        let (mut x, mut next, mut k) = (start, [0.0; N], 0usize);
        grp.bench_function(id, |b| {
            b.iter(|| {
                t.step(&samples[k], &x, &mut next).unwrap();
                x = next;
                k += 1;
                if k == samples.len() {
                    k = 0;
                }
            })
        });
    }
    let mut grp = c.benchmark_group("serial-step");
    let clover = example1::path();
    let period = (example1::PERIOD / 1e-3).round() as usize;
    let samples: Vec<_> = (0..period)
        .map(|k| clover.sample(k as f64 * 1e-3))
        .collect();
    for name in ["NI", "ZD-III"] {
        let cfg = example1::config(name.parse::<Algorithm>().unwrap(), Derivative::Known, 0.001);
        let t = SerialTracker::new(example1::chain(), cfg).unwrap();
        let id = format!("example1-planar5/{name}");
        replay(&mut grp, &id, t, &samples, example1::theta0());
    }
    let (panda, circle) = panda_circle();
    let samples: Vec<_> = (0..4000).map(|k| circle.sample(k as f64 * 1e-3)).collect();
    for task in [Task::Position, Task::Pose] {
        let cfg = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), task, 0.001);
        let t = SerialTracker::new(panda.clone(), cfg).unwrap();
        let id = format!("panda-7dof-{}/ZD-III", task.name());
        replay(&mut grp, &id, t, &samples, samples::PANDA_READY);
    }
    grp.finish();
}

/// The parts of an update separately: the minimum-norm solve and the formula step.
fn parts(c: &mut Criterion) {
    use zd_core::{catalogue, min_norm_scratch_len, min_norm_solve, Damping, Stepper};
    let mut grp = c.benchmark_group("parts");
    let panda = samples::panda().unwrap();
    let mut d = panda.data();
    panda
        .compute_jacobian(&mut d, &samples::PANDA_READY)
        .unwrap();
    let planar = example1::chain();
    let mut dp = planar.data();
    planar
        .compute_jacobian(&mut dp, &example1::theta0())
        .unwrap();
    for (name, jac, m, n) in [
        ("min-norm-solve/6x7", d.jacobian().to_vec(), 6, 7),
        (
            "min-norm-solve/3x7",
            d.task_jacobian(Task::Position).to_vec(),
            3,
            7,
        ),
        (
            "min-norm-solve/2x5",
            dp.task_jacobian(Task::Planar).to_vec(),
            2,
            5,
        ),
    ] {
        let mut scratch = vec![0.0; min_norm_scratch_len(m, n)];
        let mut out = vec![0.0; n];
        let u = vec![1e-3; m];
        grp.bench_function(name, |b| {
            b.iter(|| {
                min_norm_solve(
                    black_box(&jac),
                    m,
                    n,
                    black_box(&u),
                    &mut out,
                    Damping::DEFAULT,
                    &mut scratch,
                )
                .unwrap()
            })
        });
    }
    for n in [5, 7] {
        let mut st = Stepper::new(catalogue("ZD-III").unwrap(), n).unwrap();
        let (mut x, mut next, rate) = (vec![0.1; n], vec![0.0; n], vec![1e-4; n]);
        grp.bench_function(format!("zd-iii-formula-step/{n}"), |b| {
            b.iter(|| {
                st.step(black_box(&x), black_box(&rate), &mut next).unwrap();
                std::mem::swap(&mut x, &mut next);
            })
        });
    }
    grp.finish();
}

criterion_group!(benches, stewart, serial, presampled, parts);
criterion_main!(benches);
