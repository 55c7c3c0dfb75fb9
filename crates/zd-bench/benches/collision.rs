#![allow(missing_docs)] // criterion_group! generates undocumented items
//! The Panda's ZD-III step with collision constraints (docs/collision.md):
//! without a collision model; with self-collision and a box no pair comes
//! near (the broad phase alone); with the box beside link 3, which the
//! arm moves around on part of the lap. One lap of a 5 cm circle through
//! the ready pose, presampled and replayed.
//!
//! The Panda's own collision meshes and SRDF are example-robot-data's: with
//! `ZD_PACKAGE_PATH` naming the folder that holds `example-robot-data/`
//! (pip's `example-robot-data` puts it under `site-packages/cmeel.prefix/share`)
//! the bench uses them; without, the shipped Panda with a capsule per link
//! (an approximation of its own, cheaper to measure than hulls), and says so.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, Criterion};
use zd_collision::{CollisionConfig, CollisionModel, Geometry, MeshFiles, Obstacle};
use zd_control::path::{Circle, DesiredPath, PathSample};
use zd_control::{Algorithm, Redundancy, SerialTracker, TrackerConfig};
use zd_kinematics::{samples, ChainSpec, SerialChain, Task};

const TAU: f64 = 1e-3;
const PERIOD: f64 = 4.0;

/// A box of 10 cm beside link 3 where the unconstrained lap passes 1 cm into
/// it with example-robot-data's meshes (crates/zd-control/examples/panda_obstacle.rs).
const NEAR_BOX: [f64; 3] = [-0.3378, -0.00525, 0.5517];

/// Capsules per link (`xyz`, `rpy`, radius, length), in each link's frame:
/// a rough body of the Panda of its own, for a machine without the meshes.
const CAPSULES: [(&str, &str, &str, f64, f64); 9] = [
    ("panda_link0", "0 0 0.07", "0 0 0", 0.08, 0.08),
    ("panda_link1", "0 0 -0.13", "0 0 0", 0.06, 0.18),
    ("panda_link2", "0 -0.07 0", "1.5708 0 0", 0.06, 0.12),
    ("panda_link3", "0 0 -0.1", "0 0 0", 0.06, 0.14),
    ("panda_link4", "-0.08 0.05 0", "1.5708 0 0", 0.06, 0.08),
    ("panda_link5", "0 0.05 -0.15", "0 0 0", 0.05, 0.18),
    ("panda_link6", "0.05 0 0", "0 0 0", 0.05, 0.06),
    ("panda_link7", "0 0 0.05", "0 0 0", 0.04, 0.08),
    ("panda_hand", "0 0 0.05", "1.5708 0 0", 0.03, 0.14),
];

/// The shipped Panda's URDF with [`CAPSULES`] as its collision geometry.
fn capsule_panda() -> String {
    let mut text = samples::PANDA_URDF.to_string();
    for (link, xyz, rpy, r, l) in CAPSULES {
        let empty = format!(r#"<link name="{link}"/>"#);
        let body = format!(
            r#"<link name="{link}"><collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry><capsule radius="{r}" length="{l}"/></geometry></collision></link>"#
        );
        text = text.replace(&empty, &body);
    }
    text
}

/// The Panda's chain, URDF text, mesh files, SRDF and a name for the scene.
struct Scene {
    chain: SerialChain,
    text: String,
    files: MeshFiles,
    srdf: Option<PathBuf>,
    name: &'static str,
}

fn scene() -> Scene {
    let share = std::env::var_os(MeshFiles::ENV)
        .into_iter()
        .flat_map(|v| std::env::split_paths(&v).collect::<Vec<_>>())
        .map(|p| p.join("example-robot-data/robots/panda_description"))
        .find(|p| p.join("urdf/panda.urdf").is_file());
    if let Some(root) = share {
        let urdf = root.join("urdf/panda.urdf");
        let text = std::fs::read_to_string(&urdf).expect("the Panda's URDF");
        let spec = ChainSpec::new(Some("panda_link0"), Some("panda_hand"));
        return Scene {
            chain: SerialChain::from_urdf_str(&text, &spec).expect("the Panda"),
            text,
            files: MeshFiles::new(Some(&urdf), &[]),
            srdf: Some(root.join("srdf/panda.srdf")),
            name: "meshes",
        };
    }
    eprintln!(
        "  (no example-robot-data under {}: the shipped Panda with a capsule per link)",
        MeshFiles::ENV
    );
    let text = capsule_panda();
    let spec = ChainSpec::new(Some("panda_link0"), Some("panda_hand"));
    Scene {
        chain: SerialChain::from_urdf_str(&text, &spec).expect("the capsule Panda"),
        text,
        files: MeshFiles::default(),
        srdf: None,
        name: "capsules",
    }
}

fn tracker(scene: &Scene, box_at: Option<[f64; 3]>) -> SerialTracker {
    let config = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Position, TAU)
        .with_redundancy(Redundancy::default().with_posture(1.0));
    let t = SerialTracker::new(scene.chain.clone(), config).unwrap();
    let Some(xyz) = box_at else { return t };
    let config = CollisionConfig {
        srdf: scene.srdf.clone(),
        ..CollisionConfig::default()
    };
    let obstacle = Obstacle::new("box", Geometry::Box { size: [0.1; 3] }, xyz, [0.0; 3]);
    let model = CollisionModel::from_urdf_str(
        &scene.chain,
        &scene.text,
        &scene.files,
        &config,
        &[obstacle],
    )
    .unwrap();
    eprintln!(
        "  ({}: {} pairs with the box)",
        scene.name,
        model.pair_count()
    );
    t.with_collision(model).unwrap()
}

fn bench(c: &mut Criterion) {
    let scene = scene();
    let mut grp = c.benchmark_group(format!("panda-collision-{}", scene.name));
    let cases = [
        ("ZD-III+posture (no collision model)", None),
        (
            "ZD-III+posture+self+box (no pair near)",
            Some([3.0, 3.0, 3.0]),
        ),
        (
            "ZD-III+posture+self+box (box beside link 3)",
            Some(NEAR_BOX),
        ),
    ];
    for (label, box_at) in cases {
        let mut t = tracker(&scene, box_at);
        let start = t.tip_pose(&samples::PANDA_READY).unwrap().position;
        let circle = Circle::through(start, 0.05, PERIOD).unwrap();
        let lap: Vec<PathSample> = (0..(PERIOD / TAU) as usize)
            .map(|k| circle.sample(k as f64 * TAU))
            .collect();
        let (mut q, mut next, mut k) = (samples::PANDA_READY, [0.0; 7], 0usize);
        grp.bench_function(label, |b| {
            b.iter(|| {
                t.step(black_box(&lap[k]), &q, &mut next).unwrap();
                q = next;
                k = (k + 1) % lap.len();
            })
        });
        let s = t.stats();
        eprintln!(
            "  ({label}: a pair near on {:.1} % of the steps, {} avoiding, {} held; smallest distance {:.4} m)",
            100.0 * s.near_steps as f64 / s.steps.max(1) as f64,
            s.avoiding_steps,
            s.collision_steps,
            s.min_distance
        );
    }
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
