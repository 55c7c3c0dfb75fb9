//! The peer in the benchmarks computes the same thing: zd and the k crate agree
//! on the Panda's tip pose and Jacobian.

use zd_bench::seeded_configurations;
use zd_kinematics::samples;

#[test]
fn zd_and_k_agree_on_the_panda() {
    let panda = samples::panda().unwrap();
    let mut data = panda.data();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../zd-kinematics/robots/panda.urdf"
    );
    let chain: k::Chain<f64> = k::Chain::from_urdf_file(path).unwrap();
    let serial = k::SerialChain::from_end(chain.find("panda_hand_tcp_joint").unwrap());
    assert_eq!(serial.dof(), 7);
    for q in seeded_configurations(7, 16, 3) {
        panda.compute_jacobian(&mut data, &q).unwrap();
        serial.set_joint_positions_unchecked(&q);
        serial.update_transforms();
        let t = serial.end_transform();
        let (kp, zp) = (t.translation.vector, data.tip_position());
        for r in 0..3 {
            assert!((kp[r] - zp[r]).abs() < 1e-12, "position {r}");
        }
        let j = k::jacobian(&serial);
        for r in 0..6 {
            for c in 0..7 {
                assert!(
                    (j[(r, c)] - data.jacobian()[r * 7 + c]).abs() < 1e-12,
                    "J[{r}][{c}]"
                );
            }
        }
    }
}
