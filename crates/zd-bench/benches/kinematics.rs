//! FK and FK + Jacobian of the shipped Panda, zd against the k crate on the same URDF.
#![allow(missing_docs)] // criterion_group! generates undocumented items

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use zd_bench::seeded_configurations;
use zd_kinematics::samples;

fn bench(c: &mut Criterion) {
    let configs = seeded_configurations(7, 64, 7);
    let panda = samples::panda().unwrap();
    let mut data = panda.data();

    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../zd-kinematics/robots/panda.urdf"
    );
    let chain: k::Chain<f64> = k::Chain::from_urdf_file(path).expect("k loads the Panda");
    let serial = k::SerialChain::from_end(chain.find("panda_hand_tcp_joint").expect("tcp joint"));

    let mut g = c.benchmark_group("panda-7dof");
    let mut i = 0;
    g.bench_function("zd/fk", |b| {
        b.iter(|| {
            i = (i + 1) % configs.len();
            panda
                .forward_kinematics(&mut data, black_box(&configs[i]))
                .unwrap();
            black_box(data.tip_position())
        })
    });
    g.bench_function("zd/fk+jacobian", |b| {
        b.iter(|| {
            i = (i + 1) % configs.len();
            panda
                .compute_jacobian(&mut data, black_box(&configs[i]))
                .unwrap();
            black_box(data.jacobian()[0])
        })
    });
    g.bench_function("k/fk", |b| {
        b.iter(|| {
            i = (i + 1) % configs.len();
            serial.set_joint_positions_unchecked(black_box(&configs[i]));
            black_box(serial.end_transform())
        })
    });
    g.bench_function("k/fk+jacobian", |b| {
        b.iter(|| {
            i = (i + 1) % configs.len();
            serial.set_joint_positions_unchecked(black_box(&configs[i]));
            serial.update_transforms();
            black_box(k::jacobian(&serial))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
