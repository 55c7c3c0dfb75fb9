#![allow(missing_docs)] // criterion_group! generates undocumented items
//! How the ZD-III update grows with the number of joints (planar chains of
//! 2…128 links; spatial chains of 6…64 joints, position and pose tasks), and
//! batch throughput of many independent trackers on one core and on all.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use zd_control::path::{Circle, DesiredPath, FixedOrientation};
use zd_control::{example1, Algorithm, Derivative, SerialTracker, TrackerConfig};
use zd_kinematics::{samples, SerialChain, Task};

fn closed_loop_bench(
    c: &mut Criterion,
    group: &str,
    id: String,
    chain: SerialChain,
    task: Task,
    q0: Vec<f64>,
) {
    let mut d = chain.data();
    chain.forward_kinematics(&mut d, &q0).unwrap();
    let path = FixedOrientation {
        path: Circle::through(d.tip_position(), 0.01, 2.0).unwrap(),
        rotation: *d.tip_rotation(),
    };
    let n = chain.dof();
    let cfg = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), task, 1e-3);
    let mut t = SerialTracker::new(chain, cfg).unwrap();
    let (mut q, mut next) = (q0, vec![0.0; n]);
    let mut k = 0u64;
    let mut g = c.benchmark_group(group);
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g.bench_function(BenchmarkId::new(id, n), |b| {
        b.iter(|| {
            t.step(&path.sample(k as f64 * 1e-3), &q, &mut next)
                .unwrap();
            std::mem::swap(&mut q, &mut next);
            k += 1;
        })
    });
    g.finish();
}

fn scaling(c: &mut Criterion) {
    for n in [2, 4, 8, 16, 32, 64, 128] {
        // A gently curled planar arm of total length 5 m.
        let chain = SerialChain::planar(&vec![5.0 / n as f64; n]).unwrap();
        let q0 = vec![std::f64::consts::PI / n as f64; n];
        closed_loop_bench(
            c,
            "scaling-planar",
            "planar".into(),
            chain,
            Task::Planar,
            q0,
        );
    }
    for n in [6, 12, 24, 48, 64] {
        for task in [Task::Position, Task::Pose] {
            let chain = samples::spatial_arm(n).unwrap();
            closed_loop_bench(
                c,
                "scaling-spatial",
                task.name().into(),
                chain,
                task,
                vec![0.2; n],
            );
        }
    }
}

fn batch(c: &mut Criterion) {
    // A parameter sweep: 512 independent Example 1 trackers with gains 0.01…0.27.
    let make = || -> Vec<(SerialTracker, [f64; 5])> {
        (0..512)
            .map(|i| {
                let mut cfg = example1::config(
                    "ZD-III".parse::<Algorithm>().unwrap(),
                    Derivative::Known,
                    1e-3,
                );
                cfg.law.h = 0.01 + 0.0005 * i as f64;
                (
                    SerialTracker::new(example1::chain(), cfg).unwrap(),
                    example1::theta0(),
                )
            })
            .collect()
    };
    let path = example1::path();
    let mut g = c.benchmark_group("batch-512-trackers");
    g.throughput(Throughput::Elements(512));
    g.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    let step_all = |set: &mut (SerialTracker, [f64; 5]), k: u64| {
        let mut next = [0.0; 5];
        set.0
            .step(&path.sample(k as f64 * 1e-3), &set.1, &mut next)
            .unwrap();
        set.1 = next;
    };
    let mut one = make();
    let mut k = 0u64;
    g.bench_function("one-core", |b| {
        b.iter(|| {
            one.iter_mut().for_each(|s| step_all(s, k));
            k += 1;
            black_box(&one);
        })
    });
    let mut all = make();
    let mut k2 = 0u64;
    g.bench_function(
        format!("rayon-{}-threads", rayon::current_num_threads()),
        |b| {
            b.iter(|| {
                // One chunk per thread: the per-task work (~0.35 µs) is too small
                // to schedule trackers one by one.
                let chunk = all.len().div_ceil(rayon::current_num_threads());
                all.par_chunks_mut(chunk)
                    .for_each(|c| c.iter_mut().for_each(|s| step_all(s, k2)));
                k2 += 1;
                black_box(&all);
            })
        },
    );
    g.finish();
}

criterion_group!(benches, scaling, batch);
criterion_main!(benches);
