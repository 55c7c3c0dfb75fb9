//! Seeded fuzzing of the URDF loader: mutated versions of the shipped files
//! and of real-world URDF features never panic or hang; each ends in a typed
//! error or a valid model whose FK at q = 0 is finite.

use proptest::prelude::*;
use zd_kinematics::{samples, ChainSpec, SerialChain};
use zd_testkit::mutate::{apply, edits};
use zd_testkit::seeded_runner as runner;

const MIXED: &str = include_str!("fixtures/mixed.urdf");

const FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "/>",
    "\"",
    "nan",
    "inf",
    "-1e308",
    "1e999",
    " ",
    "0 0 0",
    "<joint name=\"x\" type=\"floating\">",
    "<mimic joint=\"panda_joint1\"/>",
    "<limit/>",
    "<axis xyz=\"0 0 0\"/>",
    "type=\"planar\"",
    "&amp;",
    "<!--",
    "-->",
    "package://robot/meshes/link.dae",
    "\u{0}",
    "ü",
    "<link name=\"panda_link3\"/>",
];

#[test]
fn mutated_urdfs_never_panic() {
    let mut runner = runner(600, 11);
    let sources = [samples::PANDA_URDF, samples::PLANAR5_URDF, MIXED];
    let outcomes = [std::cell::Cell::new(0usize), std::cell::Cell::new(0usize)];
    runner
        .run(&(0..sources.len(), edits(FRAGMENTS)), |(which, edits)| {
            let text = apply(sources[which], &edits);
            let result = std::panic::catch_unwind(|| {
                SerialChain::from_urdf_str(&text, &ChainSpec::default())
            });
            prop_assert!(result.is_ok(), "the loader panicked on {:?}", edits);
            match result.unwrap() {
                Ok(chain) => {
                    let mut d = chain.data();
                    chain
                        .forward_kinematics(&mut d, &vec![0.0; chain.dof()])
                        .unwrap();
                    prop_assert!(d.tip_position().iter().all(|v| v.is_finite()));
                    outcomes[0].set(outcomes[0].get() + 1);
                }
                Err(e) => {
                    prop_assert!(!e.to_string().contains('\n'), "one-line message: {}", e);
                    outcomes[1].set(outcomes[1].get() + 1);
                }
            }
            Ok(())
        })
        .unwrap();
    // Both outcomes occur: the mutations are neither all harmless nor all fatal.
    let (ok, err) = (outcomes[0].get(), outcomes[1].get());
    assert!(ok > 20 && err > 20, "valid {ok}, errors {err}");
}
