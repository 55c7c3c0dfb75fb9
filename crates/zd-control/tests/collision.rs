//! Collision pairs as constraints of the step (docs/collision.md): an
//! obstacle on the path holds the arm at the safety distance, a far one
//! leaves the step as it was to the bit, a bad model is refused.

use nalgebra::Vector3;
use zd_collision::{CollisionConfig, CollisionModel, Geometry, MeshFiles, Obstacle};
use zd_control::path::{Circle, DesiredPath};
use zd_control::{Algorithm, SerialTracker, StepStatus, TrackerConfig};
use zd_kinematics::{ChainSpec, SerialChain, Task};

/// A three-joint arm (yaw, pitch, pitch) of two 0.4 m capsule links.
const ARM: &str = include_str!("fixtures/capsule_arm.urdf");

const TAU: f64 = 1e-3;
const PERIOD: f64 = 2.0;
const START: [f64; 3] = [0.0, -0.4, 1.2];

fn chain() -> SerialChain {
    SerialChain::from_urdf_str(ARM, &ChainSpec::default()).unwrap()
}

fn model(chain: &SerialChain, config: &CollisionConfig, obstacles: &[Obstacle]) -> CollisionModel {
    CollisionModel::from_urdf_str(chain, ARM, &MeshFiles::default(), config, obstacles).unwrap()
}

fn tracker(obstacles: Option<&[Obstacle]>) -> SerialTracker {
    let config = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Position, TAU);
    let t = SerialTracker::new(chain(), config).unwrap();
    match obstacles {
        Some(o) => t
            .with_collision(model(&chain(), &CollisionConfig::default(), o))
            .unwrap(),
        None => t,
    }
}

fn circle(t: &mut SerialTracker) -> Circle {
    let start = t.tip_pose(&START).unwrap().position;
    Circle::through(start, 0.2, PERIOD).unwrap()
}

/// Every joint vector of a run of `steps`, and every step's status.
fn run(t: &mut SerialTracker, steps: usize) -> (Vec<[f64; 3]>, Vec<StepStatus>, Vec<f64>) {
    let path = circle(t);
    let (mut q, mut next) = (START, [0.0; 3]);
    let (mut qs, mut statuses, mut errors) = (vec![q], Vec::new(), Vec::new());
    for k in 0..steps {
        let info = t.step(&path.sample(k as f64 * TAU), &q, &mut next).unwrap();
        assert!(info.health.healthy(), "step {k}: {:?}", info.health);
        statuses.push(info.status());
        errors.push(info.position_error);
        q = next;
        qs.push(q);
    }
    (qs, statuses, errors)
}

/// A point 0.35 m along the forearm at `q`, and the unit vector along it.
fn forearm(q: &[f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
    let chain = chain();
    let mut data = chain.data();
    chain.forward_kinematics(&mut data, q).unwrap();
    let elbow = data.joint_isometry(2).unwrap();
    let along = elbow.rotation * Vector3::x();
    (elbow.translation.vector + 0.35 * along, along)
}

/// A 3 cm sphere 1 cm into the forearm where the free run has it at half
/// the lap.
fn sphere_in_the_way() -> Obstacle {
    let (qs, _, _) = run(&mut tracker(None), (PERIOD / 2.0 / TAU) as usize);
    let (middle, along) = forearm(qs.last().unwrap());
    let up = (Vector3::z() - along * along.z).normalize();
    let c = middle + up * (0.04 + 0.03 - 0.01);
    Obstacle::new(
        "ball",
        Geometry::Sphere { radius: 0.03 },
        c.into(),
        [0.0; 3],
    )
}

/// The true smallest distance of the run's configurations to `obstacles`.
fn smallest_distance(qs: &[[f64; 3]], obstacles: &[Obstacle]) -> f64 {
    let chain = chain();
    let wide = CollisionConfig {
        d_influence: 10.0,
        self_collision: false,
        ..CollisionConfig::default()
    };
    let m = model(&chain, &wide, obstacles);
    let mut data = m.data(&chain);
    qs.iter()
        .map(|q| {
            m.update(&chain, q, &mut data).unwrap();
            data.nearest().map_or(f64::INFINITY, |n| n.distance)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn an_obstacle_in_the_way_holds_the_arm_at_the_safety_distance() {
    let ball = [sphere_in_the_way()];
    let steps = (PERIOD / TAU) as usize;
    let (free, _, _) = run(&mut tracker(None), steps);
    let free_distance = smallest_distance(&free, &ball);
    assert!(
        free_distance < -0.009,
        "the free run passes 1 cm into the ball: {free_distance}"
    );
    let mut t = tracker(Some(&ball));
    let (held, statuses, errors) = run(&mut t, steps);
    let d = smallest_distance(&held, &ball);
    let d_safe = CollisionConfig::default().d_safe;
    assert!(
        d >= d_safe - 1e-6,
        "smallest distance {d} below d_safe {d_safe}"
    );
    let collision = statuses
        .iter()
        .filter(|s| matches!(s, StepStatus::Collision(_)))
        .count();
    let stats = t.stats();
    assert!(collision > 10, "{collision} steps held by the ball");
    assert_eq!(stats.collision_steps, collision as u64);
    assert!(
        stats.min_distance >= d_safe - 1e-6 && stats.min_distance < 0.01,
        "{stats:?}"
    );
    let pair = stats.min_distance_pair.unwrap();
    assert_eq!(
        t.plant().collision_model().unwrap().pair_names(pair),
        Some(("fore", "ball"))
    );
    // Away from the ball the task is met as without it: the last tenth of
    // the lap tracks to ZD-III's error.
    let tail = errors[steps * 9 / 10..]
        .iter()
        .fold(0.0f64, |a, e| a.max(*e));
    assert!(tail < 1e-9, "tip error after the ball {tail}");
}

#[test]
fn a_far_obstacle_leaves_every_step_as_it_was_to_the_bit() {
    let far = [Obstacle::new(
        "far",
        Geometry::Box { size: [0.1; 3] },
        [3.0, 3.0, 3.0],
        [0.0; 3],
    )];
    let steps = (PERIOD / TAU) as usize;
    let (free, free_status, _) = run(&mut tracker(None), steps);
    let (held, held_status, _) = run(&mut tracker(Some(&far)), steps);
    assert_eq!(free, held);
    assert_eq!(free_status, held_status);
    // A circle fast enough to pass the joints' URDF velocity limits (3 rad/s):
    // the limits bound only steps with a pair near, so these are equal too.
    let fast = |t: &mut SerialTracker| {
        let start = t.tip_pose(&START).unwrap().position;
        let path = Circle::through(start, 0.2, 0.3).unwrap();
        let (mut q, mut next, mut qs) = (START, [0.0; 3], Vec::new());
        for k in 0..600 {
            t.step(&path.sample(k as f64 * TAU), &q, &mut next).unwrap();
            q = next;
            qs.push(q);
        }
        qs
    };
    let free = fast(&mut tracker(None));
    let fastest = free
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).abs().max((w[1][1] - w[0][1]).abs()) / TAU)
        .fold(0.0f64, f64::max);
    assert!(fastest > 3.0, "the circle asks {fastest} rad/s");
    assert_eq!(free, fast(&mut tracker(Some(&far))));
}

#[test]
fn a_bad_collision_setting_or_obstacle_is_refused_by_name() {
    let chain = chain();
    let files = MeshFiles::default();
    let nan = Obstacle::new(
        "nan",
        Geometry::Box {
            size: [f64::NAN, 1.0, 1.0],
        },
        [0.0; 3],
        [0.0; 3],
    );
    let e = CollisionModel::from_urdf_str(&chain, ARM, &files, &CollisionConfig::default(), &[nan])
        .unwrap_err()
        .to_string();
    assert!(e.contains("obstacles[0]") && e.contains("size"), "{e}");
    let close = CollisionConfig {
        d_influence: 0.001,
        ..CollisionConfig::default()
    };
    let e = CollisionModel::from_urdf_str(&chain, ARM, &files, &close, &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("d_influence"), "{e}");
    let mesh = ARM.replace(
        r#"<cylinder radius="0.06" length="0.2"/>"#,
        r#"<mesh filename="package://nowhere/base.stl"/>"#,
    );
    let e = CollisionModel::from_urdf_str(&chain, &mesh, &files, &CollisionConfig::default(), &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("link \"base\"") && e.contains("nowhere/base.stl"),
        "{e}"
    );
}

/// A 4 cm ball moving at 0.1 m/s along a line that crosses the forearm,
/// while the arm holds its tip still: the arm yields (the ball's own motion
/// is in the step's rows) and comes back once the ball has passed, and no
/// distance falls below the safety distance.
#[test]
fn a_moving_obstacle_pushes_the_arm_aside_and_lets_it_come_back() {
    let (middle, along) = forearm(&START);
    let side = Vector3::z().cross(&along).normalize();
    let up = along.cross(&side);
    let speed = 0.1;
    let start = middle - side * 0.3 + up * 0.06;
    let ball = Obstacle::new(
        "ball",
        Geometry::Sphere { radius: 0.04 },
        start.into(),
        [0.0; 3],
    );
    let mut t = tracker(Some(std::slice::from_ref(&ball)));
    let hold = t.tip_pose(&START).unwrap().position;
    let goal = zd_control::path::PathSample::translational(hold, Vector3::zeros());
    let steps = (0.6 / speed / TAU) as usize;
    let (mut q, mut next) = (START, [0.0; 3]);
    let (mut qs, mut statuses, mut errors) = (vec![q], Vec::new(), Vec::new());
    for k in 0..steps {
        let c = start + side * (speed * k as f64 * TAU);
        let pose = nalgebra::Isometry3::translation(c.x, c.y, c.z);
        let v = side * speed;
        t.set_obstacle_motion(0, &pose, [v.x, v.y, v.z], [0.0; 3])
            .unwrap();
        let info = t.step(&goal, &q, &mut next).unwrap();
        statuses.push(info.status());
        errors.push(info.position_error);
        q = next;
        qs.push(q);
        // Against the ball where it is when the arm reaches `q`.
        let mut at = ball.clone();
        at.pose = nalgebra::Isometry3::translation(v.x * TAU, v.y * TAU, v.z * TAU) * pose;
        let d = smallest_distance(&[q], &[at]);
        assert!(
            d >= CollisionConfig::default().d_safe - 1e-6,
            "step {k}: distance {d}"
        );
    }
    let held = statuses
        .iter()
        .filter(|s| matches!(s, StepStatus::Collision(_)))
        .count();
    assert!(held > 100, "the ball held the arm {held} steps");
    let worst = errors.iter().fold(0.0f64, |a, e| a.max(*e));
    assert!(worst > 0.01, "the arm yielded {worst} m");
    let tail = errors[steps * 9 / 10..]
        .iter()
        .fold(0.0f64, |a, e| a.max(*e));
    assert!(tail < 1e-9, "back at the tip's target: {tail}");
}

/// Example 1's planar arm (five 1 m links about z) as URDF, with no
/// collision geometry.
fn planar_urdf() -> String {
    let mut text = String::from(r#"<robot name="planar5"><link name="l0"/>"#);
    for i in 0..5 {
        let x = if i == 0 { 0.0 } else { 1.0 };
        text += &format!(
            r#"<link name="l{}"/><joint name="j{i}" type="continuous"><parent link="l{i}"/><child link="l{}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/></joint>"#,
            i + 1,
            i + 1
        );
    }
    text + r#"<link name="tip"/><joint name="t" type="fixed"><parent link="l5"/><child link="tip"/><origin xyz="1 0 0"/></joint></robot>"#
}

/// With collision constraints on (and a box far away), Example 1's runs are
/// the runs without them to the bit, so its orders are ZD's: 1, 2, 3, 4.
#[test]
fn example_1_keeps_its_orders_with_collision_constraints_on() {
    use zd_control::example1;
    use zd_control::{run_closed_loop, Derivative, RunOptions};
    let text = planar_urdf();
    let chain = SerialChain::from_urdf_str(&text, &ChainSpec::default()).unwrap();
    let far = [Obstacle::new(
        "far",
        Geometry::Box { size: [0.1; 3] },
        [30.0, 30.0, 0.0],
        [0.0; 3],
    )];
    let model = CollisionModel::from_urdf_str(
        &chain,
        &text,
        &MeshFiles::default(),
        &CollisionConfig::default(),
        &far,
    )
    .unwrap();
    assert_eq!(model.pair_count(), 0, "no geometry, no pair");
    let taus = [0.01, 0.005, 0.0025];
    // The paper's orders with the derivative known (measured: 1.0003,
    // 1.990, 2.983, 3.980).
    for (name, order) in [("NI", 1.0), ("ZD-I", 2.0), ("ZD-II", 3.0), ("ZD-III", 4.0)] {
        let mut errors = Vec::new();
        for tau in taus {
            let algorithm: Algorithm = name.parse().unwrap();
            let config = example1::config(algorithm, Derivative::Known, tau);
            let run = |collision: bool| {
                let mut t = SerialTracker::new(chain.clone(), config.clone()).unwrap();
                if collision {
                    t = t.with_collision(model.clone()).unwrap();
                }
                let mut options = RunOptions::new(example1::DURATION);
                options.record_trace = true;
                run_closed_loop(&mut t, &example1::path(), &example1::theta0(), options).unwrap()
            };
            let (with, without) = (run(true), run(false));
            assert_eq!(with.trace, without.trace, "{name} at {tau}");
            errors.push(with.msste);
        }
        let slope = (errors[0] / errors[2]).log2() / (taus[0] / taus[2]).log2();
        assert!(
            (slope - order).abs() < 0.05,
            "{name}: {errors:?} slope {slope}"
        );
    }
}

/// The pairs' distance bounds kept between updates skip no pair that comes
/// near: along a seeded walk with jumps, and an obstacle moved about, every
/// update finds the same near pairs and distances as a workspace made
/// afresh for it.
#[test]
fn the_kept_distance_bounds_miss_no_near_pair() {
    let chain = chain();
    let ball = Obstacle::new(
        "ball",
        Geometry::Sphere { radius: 0.05 },
        [0.5, 0.0, 0.4],
        [0.0; 3],
    );
    let mut m = model(&chain, &CollisionConfig::default(), &[ball]);
    let mut kept = m.data(&chain);
    let mut rng = zd_core::SplitMix(34);
    let mut q = START;
    let mut seen = 0;
    for k in 0..3000 {
        let step = if k % 97 == 0 { 1.0 } else { 0.01 };
        for v in &mut q {
            *v += step * rng.next_signed();
        }
        if k % 13 == 0 {
            let at = Vector3::new(0.5, 0.0, 0.4)
                + 0.2 * Vector3::new(rng.next_signed(), rng.next_signed(), rng.next_signed());
            m.set_obstacle_pose(0, &nalgebra::Isometry3::translation(at.x, at.y, at.z))
                .unwrap();
        }
        let mut fresh = m.data(&chain);
        m.update(&chain, &q, &mut kept).unwrap();
        m.update(&chain, &q, &mut fresh).unwrap();
        assert_eq!(kept.near(), fresh.near(), "update {k}");
        seen += kept.near().len();
    }
    assert!(
        seen > 500,
        "{seen} near pairs seen: the walk must come near"
    );
}

/// A pair the joints cannot move apart (a ball around the shoulder's
/// axes: no joint changes its distance) stays overlapping; the run says so
/// and is not reported as tracking.
#[test]
fn a_pair_no_joint_can_move_apart_is_said_and_not_tracked() {
    let ball = [Obstacle::new(
        "ball",
        Geometry::Sphere { radius: 0.01 },
        [0.0, 0.0, 0.3],
        [0.0; 3],
    )];
    let mut t = tracker(Some(&ball));
    let path = circle(&mut t);
    let summary =
        zd_control::run_closed_loop(&mut t, &path, &START, zd_control::RunOptions::new(PERIOD))
            .unwrap();
    let d = summary.min_distance.unwrap();
    assert!(d < -0.04, "{d}");
    assert_ne!(summary.verdict, zd_control::Verdict::Tracked);
    let said = summary
        .warnings
        .iter()
        .any(|w| w.contains("under d_safe = 0.005 m"));
    assert!(said, "{:?}", summary.warnings);
}

/// The tip driven along a line into the arm's own base and held there:
/// the forearm is held at the safety distance from the base and never
/// closer, and the held joints do not chatter (the step's QP answers near
/// a dependent active set instead of halting every other step:
/// docs/collision.md, "An active set near dependence").
#[test]
fn a_tip_driven_into_the_base_stops_at_the_safety_distance() {
    let mut t = tracker(Some(&[]));
    let start = t.tip_pose(&START).unwrap().position;
    let path = zd_control::path::Line::new(start, Vector3::new(0.0, 0.0, 0.1), 1.0).unwrap();
    let (mut q, mut next) = (START, [0.0; 3]);
    let (mut qs, mut held) = (vec![q], 0);
    for k in 0..2000 {
        let info = t.step(&path.sample(k as f64 * TAU), &q, &mut next).unwrap();
        held += usize::from(matches!(info.status(), StepStatus::Collision(_)));
        q = next;
        qs.push(q);
    }
    let chain = chain();
    let wide = CollisionConfig {
        d_influence: 10.0,
        ..CollisionConfig::default()
    };
    let m = model(&chain, &wide, &[]);
    let mut data = m.data(&chain);
    let smallest = qs
        .iter()
        .map(|q| {
            m.update(&chain, q, &mut data).unwrap();
            data.nearest().map_or(f64::INFINITY, |n| n.distance)
        })
        .fold(f64::INFINITY, f64::min);
    // Held, the joints do not turn back and forth (744 steps reversed
    // faster than 0.5 rad/s while the QP halted every other step).
    let reversals = qs
        .windows(3)
        .filter(|w| {
            (0..3).any(|i| (w[2][i] - w[1][i]) * (w[1][i] - w[0][i]) < -(0.5 * TAU).powi(2))
        })
        .count();
    eprintln!("smallest {smallest:.9} m, {held} held, {reversals} reversals faster than 0.5 rad/s");
    assert_eq!(reversals, 0);
    assert!(smallest >= 0.005 - 1e-6, "{smallest}");
    assert!(smallest < 0.0051, "{smallest}: it stops at d_safe");
    assert!(held > 500, "{held} steps held");
}

/// An influence band narrower than one step's travel (0.1 mm against the
/// forearm's 0.6 mm a step): a step that could cross it looks as far as it
/// goes, so the ball is still held at the safety distance. A band narrower
/// than one step's approach is refused by name.
#[test]
fn a_band_narrower_than_a_step_is_not_crossed_unseen() {
    let ball = [sphere_in_the_way()];
    let config = CollisionConfig {
        d_influence: CollisionConfig::default().d_safe + 1e-4,
        approach_speed: 0.05,
        ..CollisionConfig::default()
    };
    // At the default approach speed the band is refused: narrower than one
    // step's approach (0.5 mm).
    let refused = tracker(None).with_collision(model(
        &chain(),
        &CollisionConfig {
            approach_speed: 0.5,
            ..config.clone()
        },
        &ball,
    ));
    let Err(e) = refused else {
        panic!("a band under one step's approach was taken");
    };
    let message = e.to_string();
    assert!(message.contains("collision.d_influence"), "{message}");
    let mut t = tracker(None)
        .with_collision(model(&chain(), &config, &ball))
        .unwrap();
    let (held, statuses, _) = run(&mut t, (PERIOD / TAU) as usize);
    let d = smallest_distance(&held, &ball);
    assert!(d >= config.d_safe - 1e-6, "smallest distance {d}");
    let collision = statuses
        .iter()
        .filter(|s| matches!(s, StepStatus::Collision(_)))
        .count();
    assert!(collision > 10, "{collision} steps held by the ball");
}

/// A pair is measured at the command as far as asked: a ball 0.3 m from
/// the arm reads 0.3 m with room to 1 m, not the influence distance's
/// probe (a long step's rows reach that far: the check at the command
/// must not read such a pair as nearer than it is).
#[test]
fn a_pair_is_measured_as_far_as_asked() {
    let (middle, along) = forearm(&START);
    let up = (Vector3::z() - along * along.z).normalize();
    let c = middle + up * (0.04 + 0.03 + 0.3);
    let ball = [Obstacle::new(
        "ball",
        Geometry::Sphere { radius: 0.03 },
        c.into(),
        [0.0; 3],
    )];
    let chain = chain();
    let m = model(&chain, &CollisionConfig::default(), &ball);
    let mut data = m.data(&chain);
    m.place(&chain, &START, &mut data).unwrap();
    let pair = (0..m.pair_count())
        .find(|&p| m.pair_names(p) == Some(("fore", "ball")))
        .unwrap();
    let far = m.distance_of(pair, &data, 1.0).unwrap();
    assert!((far - 0.3).abs() < 1e-6, "{far}");
    assert_eq!(m.distance_of(pair, &data, 0.1).unwrap(), 0.1);
}
