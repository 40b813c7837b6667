//! Every float stsc writes as text goes through this module, so that one
//! input gives the same bytes on every run and machine; so does every
//! decimal read from an XML attribute ([`parse_decimal`]).
//!
//! Two styles exist in real Choregraphe files (`docs/formats.md` of the
//! project notes, §2.8):
//! * Choregraphe 2.x prints like C's `%g` with 6 significant digits;
//! * older Choregraphe (and the paper's Figures 11-12) print `%.5f`.
//!
//! Neither style ever prints a negative zero here.

use serde::Serialize;

/// How numbers are printed in generated Python (and other text formats).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NumberStyle {
    /// C's `%g` with 6 significant digits, as Choregraphe 2.x writes.
    G6,
    /// C's `%.5f`, as Choregraphe 1.x and the paper's figures write.
    Fixed5,
}

/// Magnitudes below this print as 0 in motion files: a nanoradian (or a
/// nanosecond) is far below anything NAO resolves, and such values are the
/// floating-point noise that differs between platforms' maths libraries.
pub const NOISE_FLOOR: f64 = 1e-9;

impl NumberStyle {
    /// Formats `x` in this style; `|x| <` [`NOISE_FLOOR`] prints as 0.
    pub fn format(self, x: f64) -> String {
        let x = if x.abs() < NOISE_FLOOR { 0.0 } else { x };
        match self {
            NumberStyle::G6 => format_g(x, 6),
            NumberStyle::Fixed5 => format_fixed(x, 5),
        }
    }
}

/// C's `%.{precision}g`: `precision` significant digits, trailing zeros and a
/// trailing point removed, exponent form when the decimal exponent is below
/// -4 or at least `precision`; the exponent has a sign and two or more digits.
/// Negative zero (and anything that rounds to zero) prints as `0`.
pub fn format_g(x: f64, precision: usize) -> String {
    let precision = precision.max(1);
    if !x.is_finite() {
        return non_finite(x);
    }
    if x == 0.0 {
        return "0".to_string();
    }
    // Rust's `{:e}` rounds the exact binary value correctly, as glibc's printf
    // does, so the exponent after rounding is the one `%g` uses.
    let sci = format!("{:.*e}", precision - 1, x);
    let (mantissa, exponent) = sci.split_once('e').expect("`{:e}` always writes an exponent");
    let exponent: i32 = exponent.parse().expect("`{:e}` writes an integer exponent");
    let text = if exponent < -4 || exponent >= precision as i32 {
        let mantissa = trim_fraction(mantissa);
        let sign = if exponent < 0 { '-' } else { '+' };
        format!("{mantissa}e{sign}{:02}", exponent.unsigned_abs())
    } else {
        let decimals = (precision as i32 - 1 - exponent).max(0) as usize;
        trim_fraction(&format!("{x:.decimals$}")).to_string()
    };
    drop_negative_zero(text)
}

/// C's `%.{decimals}f`, except that a result of negative zero prints
/// without its sign.
pub fn format_fixed(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return non_finite(x);
    }
    drop_negative_zero(format!("{x:.decimals$}"))
}

/// Metres as millimetres with one decimal, never `-0.0` (the unit of
/// distances in messages and reports).
pub fn format_mm(x_m: f64) -> String {
    format_fixed(x_m * 1000.0, 1)
}

/// C's `%.{decimals}f` with trailing zeros and a trailing point removed,
/// never a negative zero: `1.50` prints `1.5`, `-0.004` at 2 decimals `0`.
/// For coordinates and labels in pictures, where short text matters and
/// a fixed number of decimals keeps the bytes stable.
pub fn format_trimmed(x: f64, decimals: usize) -> String {
    if !x.is_finite() {
        return non_finite(x);
    }
    let text = format!("{x:.decimals$}");
    drop_negative_zero(trim_fraction(&text).to_string())
}

/// Rounds `x` to `digits` significant decimal digits, and magnitudes below
/// 1e-12 to 0 (for JSON reports, where the last bits of `sin` and friends
/// may differ between platforms' maths libraries; 10 digits keep 0.1 nm and
/// 1e-10 rad, far below what any NAO measures).
pub fn round_significant(x: f64, digits: u32) -> f64 {
    if !x.is_finite() {
        return x;
    }
    if x.abs() < 1e-12 {
        return 0.0;
    }
    // Through the decimal text: exact and free of pow() rounding.
    let text = format!("{:.*e}", digits.max(1) as usize - 1, x);
    let rounded: f64 = text.parse().expect("`{:e}` output parses");
    if rounded == 0.0 { 0.0 } else { rounded }
}

/// A number as Choregraphe writes it in `.xar` attributes (`frame`, `value`,
/// `abscissaParam`, `ordinateParam`): Qt's default `QString::number`, which
/// is `%g` with 6 significant digits (values like `-22.5`, `48.1235`,
/// `-8.33333` in real files). Negative zero prints as `0`.
pub fn format_xar(x: f64) -> String {
    format_g(x, 6)
}

/// Rounds to the nearest `f32`, the precision Choregraphe computes times and
/// values in (formats.md §2.5), and widens back.
pub fn f32_round(x: f64) -> f64 {
    f64::from(x as f32)
}

/// A finite decimal number as XML attributes hold it (`-22.5`, `1e-3`,
/// surrounding whitespace allowed), exactly as `str::parse::<f64>` rounds
/// it; `None` for anything else, `inf` and `NaN` included.
///
/// Plain decimals with at most 15 significant digits (every number
/// Choregraphe writes) take a fast path: the digits as an integer, which
/// `f64` holds exactly, divided by an exact power of ten: one correctly
/// rounded operation, the same result as the general algorithm.
pub fn parse_decimal(text: &str) -> Option<f64> {
    if let Some(x) = parse_short_decimal(text.as_bytes()) {
        return Some(x);
    }
    let t = text.trim();
    // Rust also parses "inf", "NaN" and "infinity"; none is a number here.
    if t.is_empty() || t.bytes().any(|b| b.is_ascii_alphabetic() && b != b'e' && b != b'E') {
        return None;
    }
    t.parse::<f64>().ok().filter(|x| x.is_finite())
}

/// `[+-]digits[.digits]` with at most 15 digits, or `None`.
fn parse_short_decimal(bytes: &[u8]) -> Option<f64> {
    const POWERS: [f64; 16] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];
    let (negative, digits) = match bytes.first()? {
        b'-' => (true, &bytes[1..]),
        b'+' => (false, &bytes[1..]),
        _ => (false, bytes),
    };
    let mut mantissa: u64 = 0;
    let mut count = 0usize;
    let mut fraction: Option<usize> = None;
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa * 10 + u64::from(b - b'0');
                count += 1;
                if count > 15 {
                    return None;
                }
            }
            b'.' if fraction.is_none() => fraction = Some(count),
            _ => return None,
        }
    }
    if count == 0 {
        return None;
    }
    // 15 decimal digits stay below 2^53, so `mantissa as f64` is exact.
    let magnitude = mantissa as f64 / POWERS[count - fraction.unwrap_or(count)];
    Some(if negative { -magnitude } else { magnitude })
}

fn trim_fraction(s: &str) -> &str {
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { s }
}

fn drop_negative_zero(text: String) -> String {
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| matches!(b, b'0' | b'.')) => rest.to_string(),
        _ => text,
    }
}

fn non_finite(x: f64) -> String {
    if x.is_nan() {
        "nan".to_string()
    } else if x > 0.0 {
        "inf".to_string()
    } else {
        "-inf".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn g6_matches_choregraphe_examples() {
        // Tokens seen in Choregraphe 2.x exports (formats.md §2.8).
        let cases = [
            (0.0, "0"),
            (1.0, "1"),
            (0.04, "0.04"),
            (-0.04 / 3.0, "-0.0133333"),
            (0.346_666_666, "0.346667"),
            (4.196_17e-5, "4.19617e-05"),
            (-0.171_85, "-0.17185"),
            (2.36, "2.36"),
            (123_456.4, "123456"),
            (1_234_567.0, "1.23457e+06"),
            (999_999.5, "1e+06"),
            (0.000_1, "0.0001"),
            (0.000_099_999_99, "0.0001"),
            (0.000_012_345_67, "1.23457e-05"),
            (-1.535_889_742, "-1.53589"),
        ];
        for (x, want) in cases {
            assert_eq!(format_g(x, 6), want, "formatting {x:e}");
        }
    }

    #[test]
    fn no_negative_zero_in_any_style() {
        for x in [-0.0, -1e-12, -4e-7] {
            assert_eq!(format_fixed(x, 5), "0.00000", "fixed5 of {x:e}");
        }
        assert_eq!(format_g(-0.0, 6), "0");
        assert_eq!(format_g(-1e-12, 6), "-1e-12", "format_g itself keeps tiny numbers");
        assert_eq!(NumberStyle::G6.format(-4.4e-18), "0", "the styles print noise as 0");
        assert_eq!(NumberStyle::G6.format(4.19617e-5), "4.19617e-05");
    }

    #[test]
    fn trimmed_drops_zeros_and_signs_of_zero() {
        assert_eq!(format_trimmed(1.5, 2), "1.5");
        assert_eq!(format_trimmed(2.0, 2), "2");
        assert_eq!(format_trimmed(-0.004, 2), "0");
        assert_eq!(format_trimmed(-0.006, 2), "-0.01");
        assert_eq!(format_trimmed(123.456, 2), "123.46");
        assert_eq!(format_trimmed(100.0, 0), "100", "no fraction: nothing to trim");
        assert_eq!(format_trimmed(f64::NAN, 2), "nan");
    }

    #[test]
    fn fixed5_matches_old_exports() {
        assert_eq!(format_fixed(2.0, 5), "2.00000");
        assert_eq!(format_fixed(-2.0 / 3.0, 5), "-0.66667");
        assert_eq!(NumberStyle::Fixed5.format(0.1), "0.10000");
    }

    #[test]
    fn g6_round_trips_through_parse_within_precision() {
        let mut x = 1.234_567_89e-7_f64;
        while x < 1e7 {
            for v in [x, -x] {
                let back: f64 = format_g(v, 6).parse().unwrap();
                assert!(((back - v) / v).abs() <= 5e-6, "{v:e} printed as {}", format_g(v, 6));
            }
            x *= 3.7;
        }
    }

    #[test]
    fn round_significant_keeps_the_leading_digits() {
        assert_eq!(round_significant(0.1 + 0.2, 10), 0.3);
        assert_eq!(round_significant(-1.535_889_742_3, 4), -1.536);
        assert_eq!(round_significant(123_456_789_012.0, 3), 123_000_000_000.0);
        assert_eq!(round_significant(-0.0, 10).to_bits(), 0.0f64.to_bits(), "no negative zero");
        assert_eq!(round_significant(2.5e-11, 2), 2.5e-11);
        assert_eq!(round_significant(1.7e-15, 10), 0.0, "noise below 1e-12 is zero");
    }

    #[test]
    fn xar_numbers_match_choregraphe_files() {
        // The shapes of real behavior.xar tokens (formats.md §4.5): short
        // decimals stay short, long ones keep 6 significant digits.
        for (x, want) in [
            (-22.5, "-22.5"),
            (48.123_456, "48.1235"),
            (-25.0 / 3.0, "-8.33333"),
            (0.123_456_7, "0.123457"),
            (-0.0, "0"),
        ] {
            assert_eq!(format_xar(x), want);
        }
    }

    #[test]
    fn f32_round_matches_single_precision() {
        assert_eq!(f32_round(0.1), f64::from(0.1_f32));
        assert_ne!(f32_round(0.1), 0.1);
    }
}
