//! Polynomials with real coefficients: evaluation and all complex roots.
//!
//! Coefficients are given highest degree first: `c[0] η^d + c[1] η^{d-1} + … + c[d]`.

use num_complex::Complex64;

use crate::{CoreError, Result};

/// Evaluates the polynomial and its derivative at `z` (Horner).
pub fn eval_with_derivative(coeffs: &[f64], z: Complex64) -> (Complex64, Complex64) {
    let mut p = Complex64::new(0.0, 0.0);
    let mut dp = Complex64::new(0.0, 0.0);
    for &c in coeffs {
        dp = dp * z + p;
        p = p * z + c;
    }
    (p, dp)
}

/// Evaluates the polynomial at `z` (Horner).
pub fn eval(coeffs: &[f64], z: Complex64) -> Complex64 {
    coeffs
        .iter()
        .fold(Complex64::new(0.0, 0.0), |acc, &c| acc * z + c)
}

/// Largest number of roots [`roots`] returns (degree limit).
pub const MAX_DEGREE: usize = 16;

/// All complex roots of a real polynomial, by the Aberth–Ehrlich simultaneous
/// iteration followed by Newton polishing, written into `out[..degree]`.
///
/// Leading zero coefficients are skipped. Simple roots come out accurate to a
/// few ulps of their modulus; a root of multiplicity `m` to about `ε^(1/m)`.
/// Returns the degree (number of roots written).
///
/// # Errors
/// [`crate::InputError::DimensionMismatch`] when the degree exceeds [`MAX_DEGREE`] or
/// `out` is too short, [`crate::InputError::NotFinite`] for a non-finite coefficient,
/// [`CoreError::RootsNotConverged`] if the iteration fails (not seen in practice).
pub fn roots(coeffs: &[f64], out: &mut [Complex64]) -> Result<usize> {
    crate::error::check_finite("polynomial coefficient", coeffs)?;
    let start = coeffs
        .iter()
        .position(|&c| c != 0.0)
        .unwrap_or(coeffs.len());
    let coeffs = &coeffs[start..];
    if coeffs.len() <= 1 {
        return Ok(0);
    }
    let degree = coeffs.len() - 1;
    if degree > MAX_DEGREE || out.len() < degree {
        return Err(CoreError::Input(crate::InputError::DimensionMismatch {
            what: "polynomial roots",
            expected: degree.min(MAX_DEGREE),
            found: out.len().min(degree),
        }));
    }
    // Normalise to a monic polynomial.
    let mut monic = [0.0f64; MAX_DEGREE + 1];
    for (m, &c) in monic.iter_mut().zip(coeffs) {
        *m = c / coeffs[0];
    }
    let monic = &monic[..=degree];
    // Cauchy's bound for the starting circle.
    let bound = 1.0 + monic[1..].iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let radius = bound.clamp(0.5, 2.0);
    let z = &mut out[..degree];
    for (j, zj) in z.iter_mut().enumerate() {
        let angle = core::f64::consts::TAU * (j as f64 + 0.25) / degree as f64 + 0.4;
        *zj = Complex64::from_polar(radius, angle);
    }
    let converged = aberth(monic, z);
    polish(monic, z);
    if !converged {
        // Multiple roots converge linearly; accept when residuals are small.
        let scale: f64 = monic.iter().map(|c| c.abs()).sum();
        let ok = z.iter().all(|zi| {
            let r = eval(monic, *zi).norm();
            r.is_finite() && r <= 1e-10 * scale * libm::pow(zi.norm().max(1.0), degree as f64)
        });
        if !ok {
            return Err(CoreError::RootsNotConverged { degree });
        }
    }
    sort_roots(z);
    Ok(degree)
}

/// Aberth–Ehrlich iterations on the monic polynomial from the starting
/// points in `z` (at most 500 sweeps); whether the steps fell below 1e-15.
fn aberth(monic: &[f64], z: &mut [Complex64]) -> bool {
    let degree = z.len();
    for _ in 0..500 {
        let mut max_step: f64 = 0.0;
        for i in 0..degree {
            let (p, dp) = eval_with_derivative(monic, z[i]);
            if p.norm() == 0.0 {
                continue;
            }
            let ratio = p / dp;
            let mut sum = Complex64::new(0.0, 0.0);
            for (j, zj) in z.iter().enumerate() {
                if j != i {
                    let d = z[i] - zj;
                    if d.norm() > 0.0 {
                        sum += d.inv();
                    }
                }
            }
            let step = ratio / (Complex64::new(1.0, 0.0) - ratio * sum);
            if !step.re.is_finite() || !step.im.is_finite() {
                continue;
            }
            z[i] -= step;
            max_step = max_step.max(step.norm() / z[i].norm().max(1e-300));
        }
        if max_step < 1e-15 {
            return true;
        }
    }
    false
}

/// Newton polishing of each root on the monic polynomial, and negligible
/// imaginary parts snapped to 0 (the polynomial is real).
fn polish(monic: &[f64], z: &mut [Complex64]) {
    for zi in z.iter_mut() {
        for _ in 0..3 {
            let (p, dp) = eval_with_derivative(monic, *zi);
            if dp.norm() == 0.0 {
                break;
            }
            let step = p / dp;
            if !step.re.is_finite() || step.norm() > 1e-6 * zi.norm().max(1.0) {
                break;
            }
            *zi -= step;
        }
        // Real polynomials: snap negligible imaginary parts.
        if zi.im.abs() <= 1e-14 * zi.norm().max(1e-300) {
            zi.im = 0.0;
        }
    }
}

/// Sorts roots by decreasing modulus, then by increasing argument.
fn sort_roots(z: &mut [Complex64]) {
    z.sort_unstable_by(|a, b| {
        b.norm()
            .partial_cmp(&a.norm())
            .unwrap_or(core::cmp::Ordering::Equal)
            .then(
                a.im.partial_cmp(&b.im)
                    .unwrap_or(core::cmp::Ordering::Equal),
            )
    });
}

/// Largest root modulus (spectral radius) of a real polynomial.
///
/// # Errors
/// As [`roots`].
pub fn spectral_radius(coeffs: &[f64]) -> Result<f64> {
    let mut buf = [Complex64::new(0.0, 0.0); MAX_DEGREE];
    let n = roots(coeffs, &mut buf)?;
    Ok(buf[..n].iter().fold(0.0f64, |m, z| m.max(z.norm())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn roots_of_known_polynomials() {
        let mut out = [Complex64::new(0.0, 0.0); MAX_DEGREE];
        // (η − 1)(η − 2)(η + 3) = η³ − 7η + 6
        let n = roots(&[1.0, 0.0, -7.0, 6.0], &mut out).unwrap();
        assert_eq!(n, 3);
        let mut re: [f64; 3] = [out[0].re, out[1].re, out[2].re];
        re.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_relative_eq!(re[0], -3.0, epsilon = 1e-13);
        assert_relative_eq!(re[1], 1.0, epsilon = 1e-13);
        assert_relative_eq!(re[2], 2.0, epsilon = 1e-13);
        // η² + 1
        let n = roots(&[1.0, 0.0, 1.0], &mut out).unwrap();
        assert_eq!(n, 2);
        assert_relative_eq!(out[0].norm(), 1.0, epsilon = 1e-14);
        assert_relative_eq!(out[0].re, 0.0, epsilon = 1e-14);
        // Leading zeros are skipped; a constant has no roots.
        assert_eq!(roots(&[0.0, 2.0, -4.0], &mut out).unwrap(), 1);
        assert_relative_eq!(out[0].re, 2.0, epsilon = 1e-14);
        assert_eq!(roots(&[3.0], &mut out).unwrap(), 0);
    }

    #[test]
    fn double_root_is_found_to_sqrt_eps() {
        let mut out = [Complex64::new(0.0, 0.0); MAX_DEGREE];
        // (η − 0.5)² (η + 1)
        let n = roots(&[1.0, 0.0, -0.75, 0.25], &mut out).unwrap();
        assert_eq!(n, 3);
        let near_half = out[..n].iter().filter(|z| (*z - 0.5).norm() < 1e-7).count();
        assert_eq!(near_half, 2);
    }

    #[test]
    fn non_finite_coefficients_are_rejected() {
        let mut out = [Complex64::new(0.0, 0.0); MAX_DEGREE];
        assert!(matches!(
            roots(&[1.0, f64::NAN], &mut out),
            Err(CoreError::Input(crate::InputError::NotFinite { .. }))
        ));
    }
}
