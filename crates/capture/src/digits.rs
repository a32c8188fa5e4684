//! Plot data written with a fixed number of significant digits.
//!
//! A double printed in full (up to 17 digits) ends in digits that are noise to a compressor:
//! the plot topics of a run log shrink about 2.5× under zstd when their numbers keep 6
//! significant digits (relative precision 5·10⁻⁷, far below what a plot or a check reads).
//! [`SignificantDigits`] is a `serde_json` formatter that rounds every number it writes,
//! except the values of the keys named exact (the sim time `t`: 6 digits of it would stop
//! resolving milliseconds after 100 s).

use std::io;

use serde_json::ser::{CompactFormatter, Formatter};

/// Keys whose numbers are written in full.
const EXACT_KEYS: &[&[u8]] = &[b"t"];
/// Longest key remembered (longer keys are never exact).
const KEY_CAP: usize = 8;

/// `x` rounded to `digits` significant decimal digits (1–17; `x` itself when not finite or 0).
///
/// The scaling is by an exact power of ten, so the result is the double nearest to the rounded
/// decimal and prints back as at most `digits` digits.
pub fn round_significant(x: f64, digits: u8) -> f64 {
    if !x.is_finite() || x == 0.0 || digits >= 17 {
        return x;
    }
    let exponent = x.abs().log10().floor() as i32;
    let shift = digits as i32 - 1 - exponent;
    match shift {
        0..=22 => {
            let p = 10f64.powi(shift);
            (x * p).round() / p
        }
        -22..=-1 => {
            let p = 10f64.powi(-shift);
            (x / p).round() * p
        }
        // Beyond 1e±22 the power is not exact: leave the value as it is.
        _ => x,
    }
}

/// A compact JSON formatter writing numbers with `digits` significant digits.
pub(crate) struct SignificantDigits {
    digits: u8,
    in_key: bool,
    key: [u8; KEY_CAP],
    key_len: usize,
}

impl SignificantDigits {
    pub(crate) fn new(digits: u8) -> Self {
        SignificantDigits { digits, in_key: false, key: [0; KEY_CAP], key_len: 0 }
    }

    fn key_is_exact(&self) -> bool {
        self.key_len <= KEY_CAP && EXACT_KEYS.contains(&&self.key[..self.key_len])
    }
}

impl Formatter for SignificantDigits {
    fn begin_object_key<W: ?Sized + io::Write>(&mut self, writer: &mut W, first: bool) -> io::Result<()> {
        self.in_key = true;
        self.key_len = 0;
        CompactFormatter.begin_object_key(writer, first)
    }

    fn end_object_key<W: ?Sized + io::Write>(&mut self, writer: &mut W) -> io::Result<()> {
        self.in_key = false;
        CompactFormatter.end_object_key(writer)
    }

    fn write_string_fragment<W: ?Sized + io::Write>(&mut self, writer: &mut W, fragment: &str) -> io::Result<()> {
        if self.in_key {
            for &b in fragment.as_bytes() {
                if self.key_len < KEY_CAP {
                    self.key[self.key_len] = b;
                }
                self.key_len += 1;
            }
        }
        writer.write_all(fragment.as_bytes())
    }

    fn write_f64<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        let v = if self.key_is_exact() { value } else { round_significant(value, self.digits) };
        CompactFormatter.write_f64(writer, v)
    }

    fn write_f32<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f32) -> io::Result<()> {
        self.write_f64(writer, value as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_to_the_nearest_short_decimal() {
        assert_eq!(round_significant(0.5384692867370456, 6), 0.538469);
        assert_eq!(round_significant(283.6009469584468, 6), 283.601);
        assert_eq!(round_significant(-2.717271596658286e-8, 6), -2.71727e-8);
        assert_eq!(round_significant(1234567.0, 3), 1230000.0);
        assert_eq!(round_significant(98.1, 6), 98.1);
        assert_eq!(round_significant(0.0, 6), 0.0);
        assert!(round_significant(f64::NAN, 6).is_nan());
        assert_eq!(round_significant(1e300, 6), 1e300);
        // Relative error at most half a unit of the last digit.
        let mut x = 1.234567890123e-5;
        for _ in 0..40 {
            let r = round_significant(x, 6);
            assert!(((r - x) / x).abs() <= 5e-6, "{x} → {r}");
            let printed = format!("{r:e}");
            let mantissa = printed.split('e').next().unwrap().replace(['-', '.'], "");
            assert!(mantissa.len() <= 6, "{x} → {printed}");
            x *= -3.7;
        }
    }

    #[test]
    fn time_keys_stay_exact() {
        #[derive(serde::Serialize)]
        struct M {
            t: f64,
            tt: f64,
            q: [f64; 2],
            nested: N,
        }
        #[derive(serde::Serialize)]
        struct N {
            t: f64,
            value: f64,
        }
        let m = M { t: 3600.001234567, tt: 3600.001234567, q: [0.123456789, f64::NAN], nested: N { t: 1.0000001, value: 2.0000001 } };
        let mut out = Vec::new();
        let mut ser = serde_json::Serializer::with_formatter(&mut out, SignificantDigits::new(6));
        serde::Serialize::serialize(&m, &mut ser).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            r#"{"t":3600.001234567,"tt":3600.0,"q":[0.123457,null],"nested":{"t":1.0000001,"value":2.0}}"#
        );
    }
}
