#![allow(missing_docs)] // criterion_group! generates undocumented items
//! The per-step QP of bounds as constraints (`zd_core::qp`, dense dual
//! active set) beside the clarabel crate's interior-point solver, on the
//! same seeded problems of a tracking step's shape (7 joints, 3 task rows,
//! a box the unconstrained minimum breaks): cold, and warm from the last
//! active set.

#[path = "../tests/peer_qp/mod.rs"]
mod peer_qp;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use zd_bench::QpCase;
use zd_core::qp::DenseQp;
use zd_core::SplitMix;

fn qp(c: &mut Criterion) {
    let mut rng = SplitMix(0x5eed_2026);
    let cases: Vec<QpCase> = (0..64).map(|_| QpCase::new(&mut rng, 7, 3)).collect();
    let mut grp = c.benchmark_group("qp-7x3");
    let mut solver = DenseQp::new(7, 3, 14);
    let mut v = [0.0; 7];
    let mut k = 0;
    grp.bench_function("active-set (cold)", |b| {
        b.iter(|| {
            solver.reset();
            solver.solve(&cases[k % 64].problem(), &mut v).unwrap();
            k += 1;
            black_box(v[0])
        })
    });
    grp.bench_function("active-set (warm, same problem)", |b| {
        b.iter(|| {
            solver.solve(&cases[0].problem(), &mut v).unwrap();
            black_box(v[0])
        })
    });
    grp.bench_function("clarabel", |b| {
        b.iter(|| {
            let (_, x) = peer_qp::solve(&cases[k % 64]);
            k += 1;
            black_box(x[0])
        })
    });
    grp.finish();
}

criterion_group!(benches, qp);
criterion_main!(benches);
