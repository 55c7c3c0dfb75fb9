//! The noise gain (docs/formulas.md) against a seeded Monte-Carlo run of
//! the law itself on the scalar test problem `n = 1, J = 1, r = 0`, an
//! ideal plant and white measurement noise.

use zd_core::{
    catalogue, ActuatorModel, HistorySource, Law, LimitPolicy, SplitMix, StabilityPolicy,
};

/// RMS of the true state over RMS of the noise, from `steps` steps of the
/// law after a warm-up.
fn monte_carlo(name: &str, h: f64, history: HistorySource, steps: usize) -> f64 {
    let model = ActuatorModel::default().with_history(history);
    let law = if name == "NI" {
        Law::newton(1).unwrap()
    } else {
        let f = catalogue(name).unwrap();
        Law::zd(f, 1, h, StabilityPolicy::default()).unwrap()
    };
    let mut law = law.with_actuator_model(model).unwrap();
    let mut rng = SplitMix(2026);
    let sigma = 1e-3;
    let (mut theta, mut sum, warm_up) = (0.0f64, 0.0, 5_000);
    let inf = [(f64::NEG_INFINITY, f64::INFINITY)];
    for k in 0..steps + warm_up {
        let y = theta + sigma * rng.next_gaussian();
        let mut u = [0.0];
        law.rate(&[y], &[0.0], &mut u); // e = y − r = y, feed-forward 0
        let mut next = [0.0];
        law.advance(&[y], &u, &inf, LimitPolicy::Ignore, &mut next)
            .unwrap();
        law.commit(&[y]).unwrap();
        theta = next[0]; // the ideal plant reaches the target
        if k >= warm_up {
            sum += theta * theta;
        }
    }
    (sum / steps as f64).sqrt() / sigma
}

#[test]
fn the_noise_gain_is_the_rms_error_per_rms_noise() {
    for (name, h) in [
        ("ZD-I", 0.1),
        ("ZD-II", 0.1),
        ("ZD-III", 0.1),
        ("ZD-III", 0.2),
    ] {
        let f = catalogue(name).unwrap();
        for history in [HistorySource::Measured, HistorySource::Commanded] {
            let exact = f.analyze().unwrap().noise_gain(h, history).unwrap();
            let mc = monte_carlo(name, h, history, 400_000);
            eprintln!("{name} h = {h} {history}: exact {exact:.4}, Monte Carlo {mc:.4}");
            assert!(
                (mc / exact - 1.0).abs() < 0.03,
                "{name} {h} {history}: {mc} vs {exact}"
            );
        }
    }
    // NI (Euler at h = 1) measures and cancels: the noise does not reach
    // the state.
    assert_eq!(monte_carlo("NI", 1.0, HistorySource::Measured, 1000), 0.0);
}

#[test]
fn an_unstable_gain_has_no_noise_gain() {
    let zd3 = catalogue("ZD-III").unwrap();
    let e = zd3.noise_gain(0.3, HistorySource::Measured).unwrap_err();
    assert!(e.to_string().contains("outside the stable range"), "{e}");
}
