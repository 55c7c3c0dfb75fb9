//! Seeded fuzzing of the URDF loader: mutated versions of the shipped files
//! and of real-world URDF features never panic or hang; each ends in a typed
//! error or a valid model whose FK at q = 0 is finite.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use zd_kinematics::{samples, ChainSpec, SerialChain};

const MIXED: &str = include_str!("fixtures/mixed.urdf");

/// One edit of the text: delete, duplicate or replace a span, or splice in a
/// fragment that URDF parsers meet in practice.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, &'static str),
    Replace(usize, usize, &'static str),
}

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

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        let len = s.len().max(1);
        match *e {
            Edit::Delete(a, n) => {
                let a = a % len;
                let b = (a + n % 64).min(s.len());
                s.drain(a.min(s.len())..b);
            }
            Edit::Duplicate(a, n) => {
                let a = a % len;
                let b = (a + n % 64).min(s.len());
                let piece: Vec<char> = s[a.min(s.len())..b].to_vec();
                let at = b.min(s.len());
                s.splice(at..at, piece);
            }
            Edit::Insert(a, f) => {
                let at = (a % len).min(s.len());
                s.splice(at..at, f.chars());
            }
            Edit::Replace(a, n, f) => {
                let a = (a % len).min(s.len());
                let b = (a + n % 16).min(s.len());
                s.splice(a..b, f.chars());
            }
        }
    }
    s.into_iter().collect()
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<usize>()).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, n)| Edit::Duplicate(a, n)),
        (any::<usize>(), prop::sample::select(FRAGMENTS)).prop_map(|(a, f)| Edit::Insert(a, f)),
        (
            any::<usize>(),
            any::<usize>(),
            prop::sample::select(FRAGMENTS)
        )
            .prop_map(|(a, n, f)| Edit::Replace(a, n, f)),
    ]
}

#[test]
fn mutated_urdfs_never_panic() {
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: 600,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]),
    );
    let sources = [samples::PANDA_URDF, samples::PLANAR5_URDF, MIXED];
    let outcomes = [std::cell::Cell::new(0usize), std::cell::Cell::new(0usize)];
    runner
        .run(
            &(0..sources.len(), prop::collection::vec(edit(), 1..4)),
            |(which, edits)| {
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
            },
        )
        .unwrap();
    // Both outcomes occur: the mutations are neither all harmless nor all fatal.
    let (ok, err) = (outcomes[0].get(), outcomes[1].get());
    assert!(ok > 20 && err > 20, "valid {ok}, errors {err}");
}
