//! The rotation-vector logarithm used for orientation errors, accurate for
//! small angles (where `acos` of the trace loses half the digits) and near π.

use nalgebra::{Matrix3, Vector3};

/// Below this `sin θ` (with `cos θ > 0.99`) the logarithm is `v` itself.
const TINY_SINE: f64 = 2e-8;

/// `log(R)` as a rotation vector (axis · angle, angle in `[0, π]`).
///
/// Uses `θ = atan2(‖v‖, (tr R − 1)/2)` with `v = vee(R − Rᵀ)/2 = sin θ·axis`,
/// so it keeps full relative precision for tiny rotations.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = v.norm();
    let c = 0.5 * (r.trace() - 1.0);
    if s < 1e-300 && c > 0.0 {
        return Vector3::zeros();
    }
    if s < TINY_SINE && c > 0.99 {
        // θ = atan2(s, c) < 2.03e-8, so θ/sin θ = 1 + θ²/6 rounds to 1
        // exactly (θ²/6 < 7e-17, under half an ulp of 1): v itself, the
        // same to the bit as the general branch, without the atan2 a
        // tracking error at rest would pay every step.
        return v;
    }
    let angle = s.atan2(c);
    if c > -0.99 {
        // θ / sin θ, with its series near 0.
        let k = if angle < 1e-4 {
            1.0 + angle * angle / 6.0
        } else {
            angle / s
        };
        return v * k;
    }
    // Near π: the axis from the symmetric part, (R + Rᵀ)/2 = cos θ I + (1 − cos θ) a aᵀ.
    let b = (r + r.transpose()) * 0.5 - Matrix3::identity() * c;
    let diag = [b[(0, 0)], b[(1, 1)], b[(2, 2)]];
    let i = (0..3).fold(0, |best, j| if diag[j] > diag[best] { j } else { best });
    let mut axis = Vector3::new(b[(0, i)], b[(1, i)], b[(2, i)]);
    let norm = axis.norm();
    if norm == 0.0 {
        return Vector3::zeros();
    }
    axis /= norm;
    // Choose the sign that agrees with the antisymmetric part.
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Rotation3;

    #[test]
    fn inverts_exp_over_all_angles() {
        let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
        for angle in [
            0.0,
            1e-12,
            1e-8,
            1e-3,
            0.5,
            2.0,
            3.0,
            3.1,
            std::f64::consts::PI - 1e-9,
        ] {
            let r = Rotation3::from_scaled_axis(axis * angle);
            let w = rotation_log(r.matrix());
            assert_relative_eq!(
                w,
                axis * angle,
                epsilon = 1e-9 * angle.max(1e-300),
                max_relative = 1e-9
            );
        }
        // Below TINY_SINE the shortcut returns what the series branch gives.
        for angle in [1e-15, 3e-10, 1.9e-8, 2.05e-8, 5e-8] {
            let r = Rotation3::from_scaled_axis(axis * angle);
            let m = r.matrix();
            let v = Vector3::new(
                m[(2, 1)] - m[(1, 2)],
                m[(0, 2)] - m[(2, 0)],
                m[(1, 0)] - m[(0, 1)],
            ) * 0.5;
            let theta = v.norm().atan2(0.5 * (m.trace() - 1.0));
            assert_eq!(rotation_log(m), v * (1.0 + theta * theta / 6.0), "{angle}");
        }
        // Relative precision for tiny angles.
        let tiny = Rotation3::from_scaled_axis(axis * 1e-12);
        let w = rotation_log(tiny.matrix());
        assert!((w.norm() - 1e-12).abs() < 1e-20);
    }
}
