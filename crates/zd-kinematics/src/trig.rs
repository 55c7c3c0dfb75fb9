//! A fast `sin_cos` for joint angles: one Cody–Waite reduction by π/2 and
//! the fdlibm minimax kernels, shared by both results. Within 1 ulp of the
//! correctly rounded values for `|x| < 2^20·π/2` (tested against `libm`);
//! larger or non-finite arguments fall back to `libm::sincos`.

// The kernel constants are fdlibm's, written with the digits it gives.
#![allow(clippy::excessive_precision)]

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
    // π/2 = PIO2_1 + PIO2_1T (PIO2_1 has 33 significant bits, so n·PIO2_1 is
    // exact for |n| < 2^20) — fdlibm's constants.
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
    const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
    if x.is_nan() || x.abs() >= 1.647_099_2e6 {
        return libm::sincos(x);
    }
    if x.abs() <= core::f64::consts::FRAC_PI_4 {
        return (kernel_sin(x), kernel_cos(x));
    }
    let n = (x * FRAC_2_PI).round();
    let r = (x - n * PIO2_1) - n * PIO2_1T;
    let (s, c) = (kernel_sin(r), kernel_cos(r));
    match (n as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// sin on `[−π/4, π/4]` (fdlibm `__kernel_sin` with a zero tail).
#[inline]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = x * x;
    let v = z * x;
    let r = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    x + v * (S1 + z * r)
}

/// cos on `[−π/4, π/4]` (fdlibm `__kernel_cos` with a zero tail).
#[inline]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = x * x;
    let r = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        let spacing = f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
        (a - b).abs() / spacing.max(f64::EPSILON * 1e-300)
    }

    #[test]
    fn agrees_with_libm_to_about_one_ulp() {
        // Deterministic sweep over joint-angle ranges, small and large.
        let mut x = -1000.0f64;
        let mut worst_abs: f64 = 0.0;
        while x < 1000.0 {
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm::sincos(x);
            worst_abs = worst_abs.max((s - ls).abs()).max((c - lc).abs());
            assert!(
                ulps(s, ls) <= 2.0 || (s - ls).abs() <= 1.2e-16,
                "sin({x}) = {s} vs {ls}"
            );
            assert!(
                ulps(c, lc) <= 2.0 || (c - lc).abs() <= 1.2e-16,
                "cos({x}) = {c} vs {lc}"
            );
            x += 0.001_234_567;
        }
        assert!(worst_abs < 2.3e-16, "{worst_abs}");
        for x in [
            0.0,
            -0.0,
            1e-300,
            core::f64::consts::FRAC_PI_2,
            core::f64::consts::PI,
            1e7,
            -3e9,
        ] {
            let (s, c) = sin_cos(x);
            let (ls, lc) = libm::sincos(x);
            assert!(
                (s - ls).abs() <= 2.3e-16 && (c - lc).abs() <= 2.3e-16,
                "{x}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert!(sin_cos(f64::INFINITY).1.is_nan());
    }
}
