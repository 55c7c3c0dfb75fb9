//! Seeded property tests of the analysis on random consistent formulas.

use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use zd_core::{poly, Formula, Rational};

/// A random consistent formula: free a_2 … a_{N-1}, then a_0, a_1 from
/// M_0 = 0 and M_1 = 1.
fn consistent(free: &[i128], den: i128) -> Option<Formula> {
    let mut a = vec![Rational::from_integer(0); free.len() + 2];
    let mut sum = Rational::from_integer(0);
    let mut m1 = Rational::from_integer(0);
    for (i, &n) in free.iter().enumerate() {
        let c = Rational::new(n, den);
        a[i + 2] = c;
        sum += c;
        m1 += c * Rational::from_integer(1 - (i as i128 + 2));
    }
    a[0] = Rational::from_integer(1) - m1;
    a[1] = -a[0] - sum;
    Formula::new(&a).ok()
}

fn runner() -> TestRunner {
    zd_testkit::seeded_runner(256, 7)
}

#[test]
fn analysis_is_self_consistent_on_random_formulas() {
    let strategy = (prop::collection::vec(-12i128..=12, 1..=5), 1i128..=12);
    runner()
        .run(&strategy, |(free, den)| {
            let Some(f) = consistent(&free, den) else {
                return Ok(());
            };
            // Moments up to the order vanish (but M_1 = 1), M_{p+1} is the constant.
            prop_assert_eq!(f.moment(0).unwrap(), Rational::from_integer(0));
            prop_assert_eq!(f.moment(1).unwrap(), Rational::from_integer(1));
            for j in 2..=f.order() {
                prop_assert_eq!(f.moment(j).unwrap(), Rational::from_integer(0));
            }
            prop_assert_eq!(f.moment(f.order() + 1).unwrap(), f.error_constant());
            prop_assert!(f.order() < f.instants());

            let a = f.analyze().unwrap();
            let p = f.characteristic_polynomial();
            let p = &p[..f.instants()];
            prop_assert_eq!(a.roots().len(), f.instants() - 1);
            let scale: f64 = p.iter().map(|c| c.abs()).sum();
            for z in a.roots() {
                let r = poly::eval(p, *z).norm();
                prop_assert!(
                    r <= 1e-9 * scale * z.norm().max(1.0).powi(p.len() as i32),
                    "residual {} at {}",
                    r,
                    z
                );
            }
            // Vieta: sum of roots = −a_1/a_0.
            let sum: f64 = a.roots().iter().map(|z| z.re).sum();
            prop_assert!((sum + p[1] / p[0]).abs() <= 1e-6 * (1.0 + (p[1] / p[0]).abs()));
            // Verdict agrees with the moduli.
            prop_assert_eq!(
                a.zero_stable() && a.max_parasitic_modulus() > 1.0 + 1e-8,
                false
            );
            if a.max_parasitic_modulus() < 1.0 - 1e-6 {
                prop_assert!(a.zero_stable());
            }
            // Inside the range the recursion is stable, just past its end it is not.
            for i in a.stable_intervals() {
                let hi = if i.hi.is_finite() { i.hi } else { i.lo + 1.0 };
                let mid = 0.5 * (i.lo + hi);
                prop_assert!(f.spectral_radius(mid).unwrap() < 1.0);
                if i.hi.is_finite() {
                    let past = f.spectral_radius(i.hi * (1.0 + 1e-6) + 1e-9).unwrap();
                    prop_assert!(past >= 1.0 - 1e-6, "rho {} just past {}", past, i.hi);
                    prop_assert!(
                        a.check_gain(i.hi * (1.0 + 1e-6) + 1e-9).is_err()
                            || a.stable_intervals().len() > 1
                    );
                }
            }
            if let Some((h, rho)) = a.best_gain() {
                prop_assert!(rho < 1.0);
                prop_assert!((f.spectral_radius(h).unwrap() - rho).abs() < 1e-12);
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn parsing_never_panics_on_random_text() {
    let strategy = "[-0-9/.,e ]{0,40}";
    runner()
        .run(&strategy, |text| {
            let _ = Formula::parse(&text);
            Ok(())
        })
        .unwrap();
}

#[test]
fn non_finite_and_extreme_inputs_give_errors() {
    let f = zd_core::catalogue("ZD-II").unwrap();
    assert!(f.spectral_radius(f64::NAN).is_err());
    assert!(f.spectral_radius(f64::INFINITY).is_err());
    let a = f.analyze().unwrap();
    for h in [f64::NAN, f64::INFINITY, -1.0, 0.0, 1e300] {
        assert!(a.check_gain(h).is_err(), "{h}");
    }
}
