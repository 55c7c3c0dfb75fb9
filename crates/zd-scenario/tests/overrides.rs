//! A scenario file run with overrides (docs/sweeps.md): the values reach
//! the runs; a key the scenario does not know, or one through a value that
//! is not a table, is refused by name.

use std::path::PathBuf;

use zd_scenario::report::track::track_with;

fn example1() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/example1.toml")
}

fn table(text: &str) -> toml::Table {
    toml::from_str(text).unwrap()
}

#[test]
fn overrides_reach_the_runs() {
    let o = table(
        "tau = 0.01\nduration = 1.0\nalgorithms = [\"NI\", \"ZD-III\"]\n\"path.radius\" = 0.3",
    );
    let (_, runs) = track_with(&example1(), &o, &mut || false).unwrap();
    assert_eq!(runs.len(), 2);
    assert!(runs.iter().all(|r| r.tau == 0.01));
    let (ni, zd3) = (
        runs[0].outcome.as_ref().unwrap(),
        runs[1].outcome.as_ref().unwrap(),
    );
    assert!(zd3.msste < 1e-3 * ni.msste, "{} {}", zd3.msste, ni.msste);
    // The clover's radius reached the run: NI lags the faster figure more.
    let wide = table("tau = 0.01\nduration = 1.0\nalgorithms = [\"NI\"]\n\"path.radius\" = 0.5");
    let (_, w) = track_with(&example1(), &wide, &mut || false).unwrap();
    let ni_wide = w[0].outcome.as_ref().unwrap();
    assert!(
        ni_wide.msste > 1.2 * ni.msste,
        "{} {}",
        ni_wide.msste,
        ni.msste
    );
    // Without the overrides: four algorithms at three gaps.
    let (_, all) = track_with(&example1(), &table("duration = 0.2"), &mut || false).unwrap();
    assert_eq!(all.len(), 12);
}

#[test]
fn bad_keys_are_refused_by_name() {
    for (text, word) in [
        ("\"path.radios\" = 0.3", "radios"),
        ("\"tau.x\" = 1.0", "tau.x"),
        ("\"path..radius\" = 1.0", "empty part"),
        ("tau = \"fast\"", "tau"),
    ] {
        let e = track_with(&example1(), &table(text), &mut || false)
            .err()
            .map(|e| format!("{e:#}"))
            .unwrap_or_default();
        assert!(e.contains(word), "{text}: {e}");
    }
}
