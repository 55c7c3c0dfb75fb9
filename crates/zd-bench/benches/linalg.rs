//! The generic solver's dense solve `J⁺v` at n = 8 … 512 (square `J`):
//! zd-core's slice loops beside its faer kernels, in one run, to place
//! `DENSE_CROSSOVER` (docs/performance.md).
//!
//! `cargo bench -p zd-bench --features faer --bench linalg`
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use zd_core::{
    min_norm_scratch_len, min_norm_solve, min_norm_solve_dense, Damping, DenseWorkspace, SplitMix,
};

/// A well-conditioned `n × n` matrix (random entries, a dominant diagonal)
/// and a right-hand side, from a fixed seed.
fn system(n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut rng = SplitMix(n as u64);
    let mut jac: Vec<f64> = (0..n * n).map(|_| rng.next_f64() - 0.5).collect();
    for i in 0..n {
        jac[i * n + i] += n as f64 / 4.0 + 1.0;
    }
    let v = (0..n).map(|_| rng.next_f64()).collect();
    (jac, v)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("min-norm-solve");
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    g.sample_size(20);
    for n in [8, 16, 32, 48, 64, 128, 256, 512] {
        let (jac, v) = system(n);
        let mut out = vec![0.0; n];
        let mut scratch = vec![0.0; min_norm_scratch_len(n, n)];
        g.bench_with_input(BenchmarkId::new("slice", n), &n, |b, &n| {
            b.iter(|| {
                min_norm_solve(
                    black_box(&jac),
                    n,
                    n,
                    &v,
                    &mut out,
                    Damping::DEFAULT,
                    &mut scratch,
                )
                .unwrap()
            })
        });
        let mut ws = DenseWorkspace::new(n, n);
        g.bench_with_input(BenchmarkId::new("faer", n), &n, |b, _| {
            b.iter(|| {
                min_norm_solve_dense(black_box(&jac), &v, &mut out, Damping::DEFAULT, &mut ws)
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
