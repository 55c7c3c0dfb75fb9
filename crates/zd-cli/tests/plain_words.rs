//! What `zd track` says of a setting: one that does nothing is refused or
//! said to have no effect, and a bad value is named in the user's words
//! with its value shown short (docs/reliability.md, "Verdicts and refusals").

mod common;
use common::{repo, robot, zd};

/// A scenario of `body` on the Panda's position task (0.2 s at 1 kHz)
/// unless `body` names its own robot or URDF, written to a file of its own.
fn scenario(name: &str, body: &str) -> std::path::PathBuf {
    let head = if body.contains("urdf =") || body.contains("robot =") {
        String::new()
    } else {
        format!(
            "urdf = {:?}\ntask = \"position\"\ntheta0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\n",
            robot("panda.urdf")
        )
    };
    let text = format!("{head}tau = 0.001\nduration = 0.2\nalgorithms = [\"ZD-III\"]\n{body}\n");
    let path = std::env::temp_dir().join(format!("zd-plain-{}-{name}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

const CIRCLE: &str = "[path]\nkind = \"circle\"\nradius = 0.01\nperiod = 4.0\n";

/// `(exit status, stdout, stderr)` of `zd track` on the scenario.
fn track(name: &str, body: &str) -> (i32, String, String) {
    let path = scenario(name, body);
    let out = zd(&["track", path.to_str().unwrap()]);
    std::fs::remove_file(&path).unwrap();
    (
        out.status.code().unwrap(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// The one-line refusal of a scenario (exit 2, nothing run).
fn refusal(name: &str, body: &str) -> String {
    let (code, out, err) = track(name, body);
    assert_eq!(code, 2, "{name}: {out}{err}");
    assert!(out.is_empty(), "{name}: {out}");
    assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
    err.trim_end().to_string()
}

#[test]
fn a_key_of_another_path_kind_is_refused() {
    let e = refusal("amplitude", &format!("{CIRCLE}amplitude = [0.1, 0.1]"));
    assert!(
        e.ends_with(
            "path.amplitude: not a key of kind = \"circle\" (its keys: radius, period, center, and rpy for a pose task)"
        ),
        "{e}"
    );
    let e = refusal(
        "inline",
        "[path]\nkind = \"waypoints\"\npoints = [[0, 0, 0], [1, 1, 1]]",
    );
    assert!(
        e.ends_with("path.times: required with points: one time (s) per point"),
        "{e}"
    );
}

#[test]
fn settings_without_effect_on_this_arm_are_noted() {
    let urdf = repo().join("tests/robots/arm3-mimic.urdf");
    let body = format!(
        "urdf = {:?}\ntip = \"l3\"\ntask = \"position\"\ntheta0 = [0.0, 0.5, 0.5]\n\
         [redundancy]\nmanipulability = true\n[damping]\nexact_within_limits = true\n{CIRCLE}",
        urdf.display().to_string()
    );
    let (_, out, _) = track("no-effect", &body);
    assert!(
        out.contains("note: [redundancy] has no effect here: the position task has 3 rows and the chain 3 joints"),
        "{out}"
    );
    assert!(
        out.contains("note: [damping] exact_within_limits = true has no effect here: no joint of the chain has a velocity limit"),
        "{out}"
    );
    // On the 7-joint Panda with its URDF velocity limits, neither is said.
    let (_, out, _) = track(
        "effect",
        &format!(
            "[redundancy]\nmanipulability = true\n[damping]\nexact_within_limits = true\n{CIRCLE}"
        ),
    );
    assert!(!out.contains("note:"), "{out}");
}

/// Under `qp`: the limits line names what is bounded (leg lengths for a
/// platform), the per-run line counts the steps a bound held (not "0
/// limit events"), and a limit broken anyway gives its ratio with the
/// peak and the limit, without advising the policy in use.
/// The number written right after `marker` in `text`.
fn number_after(text: &str, marker: &str) -> f64 {
    text.split(marker)
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|r| r.parse().ok())
        .unwrap_or_else(|| panic!("no number after {marker:?} in {text}"))
}

#[test]
fn qp_runs_are_described_as_they_ran() {
    let acc = "[limits]\npolicy = \"qp\"\nacceleration = [1e-12, 1e-12, 1e-12, 1e-12, 1e-12, 1e-12, 1e-12]\n";
    let (_, out, _) = track("qp-tiny", &format!("{acc}{CIRCLE}"));
    assert!(
        out.contains("limits: joint positions, acceleration (qp)"),
        "{out}"
    );
    assert!(
        out.contains("ZD-III at tau = 0.001 s: a bound active on 200 of 200 steps, 200 of them short of the task;"),
        "{out}"
    );
    assert!(!out.contains("limit events"), "{out}");
    let warning = out
        .lines()
        .find(|l| l.contains("the commands' acceleration reached"))
        .unwrap_or_else(|| panic!("{out}"));
    // A ratio of a hundred or more (the QP's solution is snapped onto its
    // boxes; what remains is the acceleration's rounding, a peak far under
    // a nanoradian per second squared).
    let ratio = number_after(warning, "reached ");
    assert!(ratio > 100.0, "{warning}");
    assert!(
        warning.contains(" times its limit on panda_joint"),
        "{warning}"
    );
    let peak = number_after(warning, "(peak ");
    assert!(peak < 1e-6, "{warning}");
    assert!(warning.contains("limit 1.0000e-12 rad/s^2"), "{warning}");
    assert!(warning.contains("(peak "), "{warning}");
    assert!(!warning.contains("try \"qp\""), "{warning}");
    let stewart =
        "robot = \"stewart\"\n[limits]\npolicy = \"qp\"\n[path]\nkind = \"cylinder-rose\"\n";
    let (_, out, _) = track("qp-stewart", stewart);
    assert!(out.contains("limits: leg lengths (qp)"), "{out}");
}

/// A joint locked by its limits (lower = upper) under `qp` is refused
/// naming it, not blamed on `limits.position_margin`, a key not written.
#[test]
fn a_locked_joint_under_qp_is_named() {
    let text = std::fs::read_to_string(repo().join("tests/robots/arm3-mimic.urdf"))
        .unwrap()
        .replace(
            "<axis xyz=\"0 1 0\"/><limit lower=\"-2.9\" upper=\"2.9\"",
            "<axis xyz=\"0 1 0\"/><limit lower=\"0.5\" upper=\"0.5\"",
        );
    let urdf = std::env::temp_dir().join(format!("zd-plain-{}-locked.urdf", std::process::id()));
    std::fs::write(&urdf, text).unwrap();
    let body = format!(
        "urdf = {:?}\ntip = \"l3\"\ntask = \"planar\"\ntheta0 = [0.0, 0.5, 0.5]\n[limits]\npolicy = \"qp\"\n{CIRCLE}",
        urdf.display().to_string()
    );
    let e = refusal("locked", &body);
    std::fs::remove_file(&urdf).unwrap();
    assert!(
        e.ends_with("limits.policy = \"qp\": joint \"j2\" is locked (lower = upper = 0.5): the QP has no range to move it in; widen its limits in the URDF or make it a fixed joint"),
        "{e}"
    );
    assert!(!e.contains("position_margin"), "{e}");
}

/// Values echoed short (12 significant digits at most, e-notation at the
/// extremes), and messages that name the key the user wrote and the
/// real cause.
#[test]
fn values_are_shown_short_and_causes_named() {
    let plant = |extra: &str| format!("[plant]\n{extra}\n{CIRCLE}");
    let e = refusal("kp300", &plant("servo_kp = 1e300\nservo_inertia = 1"));
    assert!(
        e.ends_with("plant.servo_kp = 1e300, servo_kv = 0, servo_inertia = 1: at tau = 0.001 s the servo cannot be sampled to finite numbers closing at least 1e-9 of the gap per step (kp/inertia or kv/inertia too large or too small)"),
        "{e}"
    );
    let (_, out, _) = track("tc", &plant("servo_time_constant = 1e-300"));
    assert!(
        out.contains("plant: servo time constant 1e-300 s;"),
        "{out}"
    );
    let (_, out, _) = track(
        "kp-big",
        &plant("servo_kp = 1e30\nservo_kv = 1e20\nservo_inertia = 1e25"),
    );
    assert!(
        out.contains("second-order servo kp 1e30 kv 1e20 inertia 1e25"),
        "{out}"
    );
    // The tau column at tau = 1e-7 s: 1e-4 ms, not 0.00009999999999999999.
    let line = "[path]\nkind = \"line\"\nend = [0.3, 0.0, 0.5]\ntime = 1.0\n";
    let path = scenario("tau7", line);
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("tau = 0.001", "tau = 1e-7")
        .replace("duration = 0.2", "duration = 0.0001");
    std::fs::write(&path, text).unwrap();
    let out = String::from_utf8(zd(&["track", path.to_str().unwrap()]).stdout).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert!(out.contains("ZD-III          1e-4 "), "{out}");
    let e = refusal("kplist", &plant("servo_kp = [1.0, 2.0]\nservo_inertia = 1"));
    assert!(e.contains("expected one number, got a list"), "{e}");
    assert!(!e.contains("f64"), "{e}");
    let e = refusal(
        "ident",
        &format!("[model]\nsecond_order = \"identify\"\nservo_kp = 5\n{CIRCLE}"),
    );
    assert!(
        e.ends_with(
            "model.second_order and servo_kp: identify the servo or give its parameters, not both"
        ),
        "{e}"
    );
    let e = refusal("load", &format!("[model]\nservo_load = 5\n{CIRCLE}"));
    assert!(e.ends_with("model.servo_load = 5 without servo_kp and servo_inertia: a second-order servo needs servo_kp and servo_inertia (servo_kv and servo_load default to 0)"), "{e}");
    let e = refusal("lat", &plant("latency = -1"));
    assert!(
        e.ends_with("latency: expected a whole number of steps >= 0, got -1"),
        "{e}"
    );
    let e = refusal("seed", &plant("seed = -1\nnoise_sigma = 0.001"));
    assert!(
        e.ends_with("seed: expected a whole number >= 0, got -1"),
        "{e}"
    );
    let e = refusal("mlat", &format!("[model]\nlatency = 100000\n{CIRCLE}"));
    assert!(
        e.ends_with(
            "model.latency = 100000 is invalid: more than 10000 steps, the most a latency may be"
        ),
        "{e}"
    );
}
