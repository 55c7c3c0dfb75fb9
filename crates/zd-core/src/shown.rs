//! Numbers as messages echo them: short, never hundreds of digits.

use core::fmt;

/// A number as a message or a table shows it: rounded to 12 significant
/// digits and then written in its shortest form, plain in `[1e-3, 1e6)`
/// and in exponent notation outside. `1e300` stays `1e300`, `1e-7 * 1e3`
/// is `1e-4` (not `0.00009999999999999999`), `0.1 + 0.2` is `0.3`.
///
/// ```
/// use zd_core::ShortNumber;
/// assert_eq!(ShortNumber(1e300).to_string(), "1e300");
/// assert_eq!(ShortNumber(1e-7 * 1e3).to_string(), "1e-4");
/// assert_eq!(ShortNumber(0.1 + 0.2).to_string(), "0.3");
/// assert_eq!(ShortNumber(2.5).to_string(), "2.5");
/// assert_eq!(ShortNumber(-1e-300).to_string(), "-1e-300");
/// assert_eq!(ShortNumber(f64::NAN).to_string(), "NaN");
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShortNumber(pub f64);

/// A fixed buffer that `{:.11e}` fits in (at most 1 + 1 + 1 + 11 + 5
/// characters).
struct Buffer {
    bytes: [u8; 32],
    len: usize,
}

impl fmt::Write for Buffer {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// `x` rounded to 12 significant digits.
fn rounded(x: f64) -> f64 {
    let mut b = Buffer {
        bytes: [0; 32],
        len: 0,
    };
    if fmt::write(&mut b, format_args!("{x:.11e}")).is_err() {
        return x;
    }
    core::str::from_utf8(&b.bytes[..b.len])
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(x)
}

impl fmt::Display for ShortNumber {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() {
            return write!(f, "{x}");
        }
        let r = rounded(x);
        if (1e-3..1e6).contains(&r.abs()) {
            write!(f, "{r}")
        } else {
            write!(f, "{r:e}")
        }
    }
}
