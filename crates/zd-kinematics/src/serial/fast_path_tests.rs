//! The fast paths (planar chains, aligned joints) against the general loop.

use super::{ChainSpec, SerialChain};
use crate::samples;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// The workspace's seeded generator, in `[-1, 1)`.
struct Rng(zd_core::SplitMix);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0.next_signed()
    }
}

/// A random planar URDF: yaw-only origins with z offsets, ±z axes,
/// fixed joints between, a mimic joint.
fn random_planar_urdf(rng: &mut Rng, n: usize) -> String {
    let mut s = String::from("<robot name=\"r\"><link name=\"l0\"/>");
    let mut link = 0;
    for i in 0..n {
        if rng.next() > 0.3 {
            s += &format!(
                "<joint name=\"f{i}\" type=\"fixed\"><parent link=\"l{link}\"/><child link=\"l{}\"/>\
                 <origin xyz=\"{} {} {}\" rpy=\"0 0 {}\"/></joint><link name=\"l{}\"/>",
                link + 1, rng.next(), rng.next(), rng.next(), 3.0 * rng.next(), link + 1
            );
            link += 1;
        }
        let axis = if rng.next() > 0.0 { "0 0 1" } else { "0 0 -1" };
        let mimic = if i == n - 1 && n > 1 {
            "<mimic joint=\"j0\" multiplier=\"-0.7\" offset=\"0.2\"/>".to_string()
        } else {
            String::new()
        };
        s += &format!(
            "<joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{link}\"/><child link=\"l{}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"0 0 {}\"/><axis xyz=\"{axis}\"/>{mimic}</joint><link name=\"l{}\"/>",
            link + 1, rng.next(), rng.next(), 0.1 * rng.next(), 3.0 * rng.next(), link + 1
        );
        link += 1;
    }
    s + "</robot>"
}

/// Fast paths and the general loop agree on frames, axes, tip and Jacobian.
fn assert_same_as_general(chain: &SerialChain, q: &[f64]) {
    let mut general = chain.clone();
    general.planar = None;
    general.joints.iter_mut().for_each(|j| j.aligned = None);
    let (mut fast_d, mut gen_d) = (chain.data(), general.data());
    chain.compute_jacobian(&mut fast_d, q).unwrap();
    general.compute_jacobian(&mut gen_d, q).unwrap();
    let close = |a: &[f64], b: &[f64], what: &str| {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                "{what}[{i}]: {x} vs {y}"
            );
        }
    };
    close(fast_d.jacobian(), gen_d.jacobian(), "jacobian");
    close(
        fast_d.tip.p.as_slice(),
        gen_d.tip.p.as_slice(),
        "tip position",
    );
    close(
        fast_d.tip.r.as_slice(),
        gen_d.tip.r.as_slice(),
        "tip rotation",
    );
    for j in 0..fast_d.frames.len() {
        close(
            fast_d.frames[j].r.as_slice(),
            gen_d.frames[j].r.as_slice(),
            "frame r",
        );
        close(
            fast_d.frames[j].p.as_slice(),
            gen_d.frames[j].p.as_slice(),
            "frame p",
        );
        close(fast_d.axes[j].as_slice(), gen_d.axes[j].as_slice(), "axis");
    }
    // Forward kinematics alone gives the same tip.
    let mut fk = chain.data();
    chain.forward_kinematics(&mut fk, q).unwrap();
    assert_eq!(fk.tip, fast_d.tip);
}

#[test]
fn fast_path_matches_the_general_loop() {
    let mut rng = Rng(zd_core::SplitMix(0x5eed_0006));
    let tool = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 0.3),
        UnitQuaternion::from_euler_angles(0.3, -0.4, 0.5),
    );
    let chains = [
        SerialChain::planar(&[1.0; 5]).unwrap(),
        SerialChain::planar(&[0.3, 0.0, 1.7])
            .unwrap()
            .with_tool(tool)
            .unwrap(),
        SerialChain::from_urdf_str(samples::PLANAR5_URDF, &ChainSpec::default()).unwrap(),
    ];
    for chain in &chains {
        for _ in 0..20 {
            let q: Vec<f64> = (0..chain.dof()).map(|_| 4.0 * rng.next()).collect();
            assert!(chain.is_planar());
            assert_same_as_general(chain, &q);
        }
    }
    for case in 0..60 {
        let urdf = random_planar_urdf(&mut rng, 1 + case % 9);
        let chain = SerialChain::from_urdf_str(&urdf, &ChainSpec::default())
            .unwrap()
            .with_tool(tool)
            .unwrap();
        assert!(chain.is_planar());
        let q: Vec<f64> = (0..chain.dof()).map(|_| 4.0 * rng.next()).collect();
        assert_same_as_general(&chain, &q);
    }
}

#[test]
fn spatial_chains_take_the_general_loop() {
    assert!(!samples::panda().unwrap().is_planar());
    assert!(!samples::spatial_arm(6).unwrap().is_planar());
    // One joint axis tilted off z by 1e-9 rad is not planar.
    let urdf = samples::PLANAR5_URDF.replacen("0 0 1\"", "0 1e-9 1\"", 1);
    assert_ne!(urdf, samples::PLANAR5_URDF);
    let chain = SerialChain::from_urdf_str(&urdf, &ChainSpec::default()).unwrap();
    assert!(!chain.is_planar());
}

/// A random URDF whose origins turn by multiples of π/2 about random axes
/// and whose joint axes are ±x, ±y or ±z, every fourth joint a general one.
fn random_aligned_urdf(rng: &mut Rng, n: usize) -> String {
    let quarter = |v: f64| (2.0 * v).round() * std::f64::consts::FRAC_PI_2;
    let mut s = String::from("<robot name=\"a\"><link name=\"l0\"/>");
    for i in 0..n {
        let axis = ["1 0 0", "0 1 0", "0 0 1", "-1 0 0", "0 -1 0", "0 0 -1"]
            [((rng.next() + 1.0) * 3.0) as usize % 6];
        let rpy = if i % 4 == 3 {
            format!("{} {} {}", rng.next(), rng.next(), rng.next())
        } else {
            format!(
                "{} {} {}",
                quarter(rng.next()),
                quarter(rng.next()),
                quarter(rng.next())
            )
        };
        s += &format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{i}\"/><child link=\"l{}\"/>\
             <origin xyz=\"{} {} {}\" rpy=\"{rpy}\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint><link name=\"l{}\"/>",
            i + 1,
            rng.next(),
            rng.next(),
            rng.next(),
            i + 1
        );
    }
    s + "</robot>"
}

#[test]
fn aligned_joints_match_the_general_loop() {
    let mut rng = Rng(zd_core::SplitMix(0x5eed_a119));
    let mut chains = vec![samples::panda().unwrap(), samples::spatial_arm(7).unwrap()];
    for case in 0..40 {
        let urdf = random_aligned_urdf(&mut rng, 1 + case % 8);
        chains.push(SerialChain::from_urdf_str(&urdf, &ChainSpec::default()).unwrap());
    }
    let mut aligned = 0;
    let mut general = 0;
    for chain in &chains {
        for j in &chain.joints {
            if j.aligned.is_some() {
                aligned += 1;
            } else {
                general += 1;
            }
        }
        for _ in 0..5 {
            let q: Vec<f64> = (0..chain.dof()).map(|_| 3.0 * rng.next()).collect();
            assert_same_as_general(chain, &q);
        }
    }
    // Every Panda joint takes the aligned form; both forms are exercised.
    assert!(samples::panda()
        .unwrap()
        .joints
        .iter()
        .all(|j| j.aligned.is_some()));
    assert!(
        aligned > 100 && general > 20,
        "aligned {aligned}, general {general}"
    );
}

#[test]
fn a_chain_without_movable_joints_evaluates() {
    let urdf = "<robot name=\"f\"><link name=\"a\"/><link name=\"b\"/>\
                <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/>\
                <origin xyz=\"1 2 3\" rpy=\"0.1 0.2 0.3\"/></joint></robot>";
    let chain = SerialChain::from_urdf_str(urdf, &ChainSpec::default()).unwrap();
    assert_eq!(chain.dof(), 0);
    let mut general = chain.clone();
    general.planar = None;
    for c in [&chain, &general] {
        let mut d = c.data();
        c.compute_jacobian(&mut d, &[]).unwrap();
        assert!(d.jacobian().is_empty());
        assert_eq!(d.tip_position(), nalgebra::Vector3::new(1.0, 2.0, 3.0));
    }
}
