//! Drives the hot paths for a profiler: `valgrind --tool=callgrind
//! target/release/examples/profile_update [fk|planar|position|pose|pose-posture|stewart]`.

use std::hint::black_box;

use zd_control::path::{Circle, DesiredPath, FixedOrientation};
use zd_control::{
    example1, example2, Algorithm, Derivative, Redundancy, SerialTracker, StewartTracker,
    TrackerConfig,
};
use zd_kinematics::{samples, Task};

fn main() {
    let what = std::env::args().nth(1).unwrap_or_else(|| "planar".into());
    let n = 20_000;
    match what.as_str() {
        "fk" => {
            let panda = samples::panda().unwrap();
            let mut d = panda.data();
            let qs = zd_bench::seeded_configurations(7, 64, 1);
            for k in 0..n {
                panda
                    .compute_jacobian(&mut d, black_box(&qs[k % 64]))
                    .unwrap();
            }
            black_box(d.jacobian()[0]);
        }
        "planar" => {
            let cfg = example1::config(
                "ZD-III".parse::<Algorithm>().unwrap(),
                Derivative::Known,
                0.001,
            );
            let mut t = SerialTracker::new(example1::chain(), cfg).unwrap();
            let (mut th, mut next, path) = (example1::theta0(), [0.0; 5], example1::path());
            for k in 0..n {
                t.step(&path.sample(k as f64 * 1e-3), &th, &mut next)
                    .unwrap();
                th = next;
            }
            black_box(th);
        }
        "position" | "pose" | "pose-posture" => {
            let task = if what == "position" {
                Task::Position
            } else {
                Task::Pose
            };
            let panda = samples::panda().unwrap();
            let mut d = panda.data();
            panda
                .forward_kinematics(&mut d, &samples::PANDA_READY)
                .unwrap();
            let path = FixedOrientation {
                path: Circle::through(d.tip_position(), 0.05, 4.0).unwrap(),
                rotation: *d.tip_rotation(),
            };
            let redundancy = match what.as_str() {
                "pose-posture" => Redundancy::default().with_posture(1.0),
                _ => Redundancy::NONE,
            };
            let cfg = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), task, 1e-3)
                .with_redundancy(redundancy);
            let mut t = SerialTracker::new(panda, cfg).unwrap();
            let (mut q, mut next) = (samples::PANDA_READY, [0.0; 7]);
            for k in 0..n {
                t.step(&path.sample(k as f64 * 1e-3), &q, &mut next)
                    .unwrap();
                q = next;
            }
            black_box(q);
        }
        _ => {
            let cfg = example2::config(
                "ZD-III".parse::<Algorithm>().unwrap(),
                Derivative::Known,
                1e-3,
            );
            let mut t = StewartTracker::new(example2::geometry(), cfg, example2::pose0()).unwrap();
            let mut l = t.legs_at(&example2::pose0()).unwrap();
            let (mut next, path) = ([0.0; 6], example2::path());
            for k in 0..n {
                t.step(&path.sample(k as f64 * 1e-3), &l, &mut next)
                    .unwrap();
                l = next;
            }
            black_box(l);
        }
    }
}
