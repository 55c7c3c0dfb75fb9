//! zd-collision's distances (parry3d) against coal's and MuJoCo's
//! (references/pairs.json, written by references/make_references.py), and
//! the distance's gradient in the joints against finite differences.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde_json::Value;
use zd_collision::{pair_distance, CollisionConfig, CollisionModel, Geometry, MeshFiles, Obstacle};
use zd_kinematics::{ChainSpec, SerialChain};

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn geometry(v: &Value) -> Geometry {
    match v["shape"].as_str().unwrap() {
        "box" => {
            let s = numbers(&v["size"]);
            Geometry::Box {
                size: [s[0], s[1], s[2]],
            }
        }
        "sphere" => Geometry::Sphere {
            radius: v["radius"].as_f64().unwrap(),
        },
        "capsule" => Geometry::Capsule {
            radius: v["radius"].as_f64().unwrap(),
            length: v["length"].as_f64().unwrap(),
        },
        "cylinder" => Geometry::Cylinder {
            radius: v["radius"].as_f64().unwrap(),
            length: v["length"].as_f64().unwrap(),
        },
        other => panic!("{other}"),
    }
}

fn pose(v: &Value) -> Isometry3<f64> {
    let (t, r) = (numbers(&v["xyz"]), numbers(&v["rpy"]));
    Isometry3::from_parts(
        Translation3::new(t[0], t[1], t[2]),
        UnitQuaternion::from_euler_angles(r[0], r[1], r[2]),
    )
}

fn point_gap(a: &[f64; 3], b: &[f64]) -> f64 {
    (Vector3::from(*a) - Vector3::new(b[0], b[1], b[2])).norm()
}

#[test]
fn primitive_distances_and_witness_points_equal_coal_and_mujoco() {
    let text = include_str!("references/pairs.json");
    let cases: Value = serde_json::from_str(text).unwrap();
    let cases = cases["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 40);
    // Largest gaps: separated pairs, then overlapping ones (EPA's depth),
    // against coal and against MuJoCo.
    let mut worst: [[f64; 2]; 2] = [[0.0; 2]; 2];
    for case in cases {
        let (ga, gb) = (geometry(&case["a"]), geometry(&case["b"]));
        let (pa, pb) = (pose(&case["pose_a"]), pose(&case["pose_b"]));
        let ours = pair_distance((&ga, &pa), (&gb, &pb), &MeshFiles::default()).unwrap();
        for (k, library) in ["coal", "mujoco"].iter().enumerate() {
            let r = &case[*library];
            let d = r["distance"].as_f64().unwrap();
            let gap = (ours.distance - d).abs();
            let overlap = usize::from(d < 0.0);
            worst[overlap][k] = worst[overlap][k].max(gap);
            // Two libraries' penetration depths differ by up to 4e-7 (EPA's
            // tolerance: coal and MuJoCo do between themselves).
            let tolerance = if d < 0.0 { 1e-6 } else { 1e-9 };
            assert!(
                gap <= tolerance,
                "{} – {}: ours {} {library} {d}",
                ga.kind(),
                gb.kind(),
                ours.distance
            );
            if d < 0.0 {
                continue;
            }
            // Witness points: the same, or (two parallel features, where
            // the closest points form a segment) both slid by one shift
            // across the normal.
            let (ra, rb) = (numbers(&r["point_a"]), numbers(&r["point_b"]));
            let shift_a = Vector3::from(ours.point_a) - Vector3::new(ra[0], ra[1], ra[2]);
            let shift_b = Vector3::from(ours.point_b) - Vector3::new(rb[0], rb[1], rb[2]);
            let normal = Vector3::from(ours.normal);
            let slid = (shift_a - shift_b).norm() <= 1e-6 && shift_a.dot(&normal).abs() <= 1e-6;
            let same =
                point_gap(&ours.point_a, &ra) <= 1e-6 && point_gap(&ours.point_b, &rb) <= 1e-6;
            assert!(
                same || slid,
                "{} – {} witness points off {library}'s by {shift_a:?}, {shift_b:?}",
                ga.kind(),
                gb.kind()
            );
            let between = (Vector3::from(ours.point_b) - Vector3::from(ours.point_a)).norm();
            assert!((between - ours.distance).abs() <= 1e-9);
        }
    }
    eprintln!("largest distance gaps (separated, overlapping) [coal, MuJoCo]: {worst:?}");
}

/// Two capsule links on a yaw-pitch-pitch arm.
const ARM: &str = r#"<robot name="arm">
  <link name="base"/>
  <link name="turret"/>
  <link name="upper"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><capsule radius="0.04" length="0.4"/></geometry></collision></link>
  <link name="fore"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><cylinder radius="0.04" length="0.4"/></geometry></collision></link>
  <joint name="yaw" type="continuous"><parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/></joint>
  <joint name="shoulder" type="continuous"><parent link="turret"/><child link="upper"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/></joint>
</robot>"#;

#[test]
fn the_distance_gradient_equals_finite_differences() {
    let chain = SerialChain::from_urdf_str(ARM, &ChainSpec::default()).unwrap();
    let obstacles = [
        Obstacle::new(
            "ball",
            Geometry::Sphere { radius: 0.05 },
            [0.5, 0.2, 0.5],
            [0.0; 3],
        ),
        Obstacle::new(
            "slab",
            Geometry::Box {
                size: [0.3, 0.3, 0.05],
            },
            [0.6, -0.2, 0.2],
            [0.2, 0.1, 0.3],
        ),
    ];
    let config = CollisionConfig {
        d_influence: 10.0,
        ..CollisionConfig::default()
    };
    let model =
        CollisionModel::from_urdf_str(&chain, ARM, &MeshFiles::default(), &config, &obstacles)
            .unwrap();
    let mut data = model.data(&chain);
    let q = [0.3, -0.4, 0.9];
    model.update(&chain, &q, &mut data).unwrap();
    let near = data.near().to_vec();
    assert_eq!(near.len(), model.pair_count());
    let h = 1e-5;
    let mut worst = 0.0f64;
    for (k, pair) in near.iter().enumerate() {
        let gradient = data.gradient(k).to_vec();
        for j in 0..3 {
            let mut probe = model.data(&chain);
            let mut at = |dq: f64| {
                let mut qq = q;
                qq[j] += dq;
                model.update(&chain, &qq, &mut probe).unwrap();
                probe
                    .near()
                    .iter()
                    .find(|n| n.pair == pair.pair)
                    .unwrap()
                    .distance
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            let rel = (gradient[j] - fd).abs() / fd.abs().max(1e-3);
            worst = worst.max(rel);
            assert!(
                rel <= 1e-6,
                "pair {:?} joint {j}: {} vs {fd}",
                model.pair_names(pair.pair),
                gradient[j]
            );
        }
    }
    eprintln!("largest relative gradient gap {worst:e}");
}
