//! C `printf`-style formatting of one number, byte for byte as C's
//! `snprintf` (LAMMPS prints `${v}` of equal-style variables with "%.15g",
//! `$(...)` with "%.20g", and `$(...:fmt)` / `variable format` with a user
//! format).
//!
//! A format is literal text with `%%` escapes and exactly one conversion
//! `%[flags][width][.precision][l|ll](f|F|e|E|g|G|d|i)`, flags from `-+ #0`.
//! `%d`/`%i` print the value truncated toward zero.

/// Largest width or precision accepted.
pub const MAX_FIELD: usize = 4096;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Conv {
    Fixed,
    Exp,
    General,
    Int,
}

/// A parsed format string, reusable for many values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NumberFormat {
    prefix: String,
    suffix: String,
    left: bool,
    plus: bool,
    space: bool,
    alt: bool,
    zero: bool,
    width: usize,
    precision: Option<usize>,
    conv: Conv,
    upper: bool,
}

impl NumberFormat {
    /// Parses `fmt`; the error says what is wrong with it.
    pub fn parse(fmt: &str) -> Result<Self, String> {
        let mut prefix = String::new();
        let mut suffix = String::new();
        let mut spec: Option<NumberFormat> = None;
        let mut rest = fmt;
        while let Some(i) = rest.find('%') {
            let out = if spec.is_some() {
                &mut suffix
            } else {
                &mut prefix
            };
            out.push_str(&rest[..i]);
            rest = &rest[i + 1..];
            if let Some(r) = rest.strip_prefix('%') {
                out.push('%');
                rest = r;
                continue;
            }
            if spec.is_some() {
                return Err(format!("format \"{fmt}\" has more than one % conversion"));
            }
            let (s, r) =
                Self::conversion(rest).map_err(|e| format!("bad format \"{fmt}\": {e}"))?;
            spec = Some(s);
            rest = r;
        }
        let out = if spec.is_some() {
            &mut suffix
        } else {
            &mut prefix
        };
        out.push_str(rest);
        let mut spec = spec.ok_or_else(|| {
            format!("format \"{fmt}\" has no numeric conversion (such as %f, %e, %g or %d)")
        })?;
        spec.prefix = prefix;
        spec.suffix = suffix;
        Ok(spec)
    }

    /// Parses one conversion after its '%'; returns it and the text after.
    fn conversion(s: &str) -> Result<(Self, &str), String> {
        let b = s.as_bytes();
        let mut i = 0;
        let mut f = NumberFormat {
            prefix: String::new(),
            suffix: String::new(),
            left: false,
            plus: false,
            space: false,
            alt: false,
            zero: false,
            width: 0,
            precision: None,
            conv: Conv::General,
            upper: false,
        };
        while let Some(&c) = b.get(i) {
            match c {
                b'-' => f.left = true,
                b'+' => f.plus = true,
                b' ' => f.space = true,
                b'#' => f.alt = true,
                b'0' => f.zero = true,
                _ => break,
            }
            i += 1;
        }
        let number = |i: &mut usize| -> Result<usize, String> {
            let mut n: usize = 0;
            while let Some(&c) = b.get(*i).filter(|c| c.is_ascii_digit()) {
                n = n * 10 + usize::from(c - b'0');
                if n > MAX_FIELD {
                    return Err(format!("width or precision larger than {MAX_FIELD}"));
                }
                *i += 1;
            }
            Ok(n)
        };
        if b.get(i) == Some(&b'*') {
            return Err("'*' width or precision is not supported".to_string());
        }
        f.width = number(&mut i)?;
        if b.get(i) == Some(&b'.') {
            i += 1;
            if b.get(i) == Some(&b'*') {
                return Err("'*' width or precision is not supported".to_string());
            }
            f.precision = Some(number(&mut i)?);
        }
        let mut long = 0;
        while b.get(i) == Some(&b'l') {
            long += 1;
            i += 1;
        }
        let c = *b.get(i).ok_or("the conversion letter is missing")?;
        (f.conv, f.upper) = match c {
            b'f' => (Conv::Fixed, false),
            b'F' => (Conv::Fixed, true),
            b'e' => (Conv::Exp, false),
            b'E' => (Conv::Exp, true),
            b'g' => (Conv::General, false),
            b'G' => (Conv::General, true),
            b'd' | b'i' => (Conv::Int, false),
            _ => {
                let shown = s[i..].chars().next().unwrap_or('?');
                return Err(format!(
                    "'%{shown}' is not a numeric conversion; use one of f F e E g G d i"
                ));
            }
        };
        if long > 2 || (long == 2 && f.conv != Conv::Int) {
            return Err("unsupported length modifier".to_string());
        }
        Ok((f, &s[i + 1..]))
    }

    /// Whether the conversion is `%d`/`%i`.
    pub fn is_integer(&self) -> bool {
        self.conv == Conv::Int
    }

    /// Formats `value`. Fails only for `%d`/`%i` of an infinity or NaN.
    pub fn format(&self, value: f64) -> Result<String, String> {
        let (negative, body, numeric) = if self.conv == Conv::Int {
            if !value.is_finite() {
                return Err(format!("cannot print {value} with integer format %d"));
            }
            let t = value.trunc();
            let mut digits = format!("{:.0}", t.abs());
            match self.precision {
                Some(0) if t == 0.0 => digits.clear(),
                Some(p) if digits.len() < p => digits.insert_str(0, &"0".repeat(p - digits.len())),
                _ => {}
            }
            (t < 0.0, digits, self.precision.is_none())
        } else if !value.is_finite() {
            let word = match (value.is_nan(), self.upper) {
                (true, false) => "nan",
                (true, true) => "NAN",
                (false, false) => "inf",
                (false, true) => "INF",
            };
            (value.is_sign_negative(), word.to_string(), false)
        } else {
            (value.is_sign_negative(), self.float_body(value.abs()), true)
        };
        let sign = match (negative, self.plus, self.space) {
            (true, _, _) => "-",
            (false, true, _) => "+",
            (false, false, true) => " ",
            _ => "",
        };
        let len = sign.len() + body.len();
        let pad = self.width.saturating_sub(len);
        let mut out = String::with_capacity(self.prefix.len() + len + pad + self.suffix.len());
        out.push_str(&self.prefix);
        if self.left {
            out.push_str(sign);
            out.push_str(&body);
            out.extend(std::iter::repeat_n(' ', pad));
        } else if self.zero && numeric {
            out.push_str(sign);
            out.extend(std::iter::repeat_n('0', pad));
            out.push_str(&body);
        } else {
            out.extend(std::iter::repeat_n(' ', pad));
            out.push_str(sign);
            out.push_str(&body);
        }
        out.push_str(&self.suffix);
        Ok(out)
    }

    /// The digits of finite `a >= 0` without sign or padding.
    fn float_body(&self, a: f64) -> String {
        match self.conv {
            Conv::Fixed => fixed(a, self.precision.unwrap_or(6), self.alt),
            Conv::Exp => exponential(a, self.precision.unwrap_or(6), self.alt, self.upper),
            _ => self.general(a),
        }
    }

    /// `%g`: C11 7.21.6.1: with P the precision (6 if absent, 1 if 0) and X
    /// the exponent of the `%e` form, use `%f` with precision P-1-X if
    /// P > X >= -4, else `%e` with precision P-1; then, without '#', drop
    /// trailing zeros and a trailing decimal point.
    fn general(&self, a: f64) -> String {
        let p = match self.precision {
            None => 6,
            Some(0) => 1,
            Some(p) => p,
        };
        let x = if a == 0.0 {
            0
        } else {
            decimal_exponent(a, Some(p - 1))
        };
        if self.alt && a != 0.0 && x == p as i64 && decimal_exponent(a, None) == x - 1 {
            // glibc (2.36) prints e.g. "%#g" of 999999.5 as "1.e+06", not
            // the standard's "1.00000e+06", when rounding carries the value
            // from P to P+1 integer digits; we print what glibc prints.
            return exponential(a, 0, true, self.upper);
        }
        let (mut s, exp_at) = if x < p as i64 && x >= -4 {
            (fixed(a, (p as i64 - 1 - x) as usize, self.alt), None)
        } else {
            let s = exponential(a, p - 1, self.alt, self.upper);
            let at = s.rfind(['e', 'E']);
            (s, at)
        };
        if !self.alt {
            let (mantissa, tail) = s.split_at(exp_at.unwrap_or(s.len()));
            if mantissa.contains('.') {
                let trimmed = mantissa.trim_end_matches('0').trim_end_matches('.');
                s = format!("{trimmed}{tail}");
            }
        }
        s
    }
}

/// `%.{prec}f` of `a >= 0` (Rust's formatting is exact and rounds ties to
/// even, as glibc does in the default rounding mode).
fn fixed(a: f64, prec: usize, alt: bool) -> String {
    let mut s = format!("{a:.prec$}");
    if alt && prec == 0 {
        s.push('.');
    }
    s
}

/// `%.{prec}e` of `a >= 0`: mantissa, 'e', sign, at least two digits.
fn exponential(a: f64, prec: usize, alt: bool, upper: bool) -> String {
    let s = format!("{a:.prec$e}");
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let exp: i64 = exp.parse().unwrap_or(0);
    let mut out = String::with_capacity(mantissa.len() + 6);
    out.push_str(mantissa);
    if alt && prec == 0 {
        out.push('.');
    }
    out.push(if upper { 'E' } else { 'e' });
    out.push(if exp < 0 { '-' } else { '+' });
    out.push_str(&format!("{:02}", exp.abs()));
    out
}

/// The decimal exponent of `a > 0` once rounded to `prec + 1` digits, or,
/// with `None`, of `a` itself (its shortest representation never rounds
/// across a power of ten).
fn decimal_exponent(a: f64, prec: Option<usize>) -> i64 {
    let s = match prec {
        Some(p) => format!("{a:.p$e}"),
        None => format!("{a:e}"),
    };
    s.split_once('e')
        .and_then(|(_, e)| e.parse().ok())
        .unwrap_or(0)
}

/// Formats `value` with C format `fmt`.
pub fn format_number(fmt: &str, value: f64) -> Result<String, String> {
    NumberFormat::parse(fmt)?.format(value)
}

/// `"%.15g"`: how LAMMPS prints an equal-style variable substituted as `${v}`.
pub fn format_g15(value: f64) -> String {
    NumberFormat::parse("%.15g")
        .and_then(|f| f.format(value))
        .unwrap_or_default()
}

/// `"%.20g"`: how LAMMPS prints an immediate `$(...)` without a format.
pub fn format_g20(value: f64) -> String {
    NumberFormat::parse("%.20g")
        .and_then(|f| f.format(value))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::{c_char, c_int, c_longlong, CString};

    extern "C" {
        fn snprintf(buf: *mut c_char, n: usize, fmt: *const c_char, ...) -> c_int;
    }

    /// Buffer big enough for any format of MAX_FIELD width/precision.
    const BUF: usize = 2 * MAX_FIELD + 1024;

    fn c_double(fmt: &str, v: f64) -> String {
        let f = CString::new(fmt).unwrap();
        let mut buf = vec![0u8; BUF];
        // SAFETY: buf has BUF bytes and snprintf writes at most that many;
        // the format has exactly one double conversion.
        let n = unsafe { snprintf(buf.as_mut_ptr().cast(), BUF, f.as_ptr(), v) };
        buf.truncate(usize::try_from(n).unwrap());
        String::from_utf8(buf).unwrap()
    }

    fn c_int_fmt(fmt: &str, v: c_longlong) -> String {
        let f = CString::new(fmt).unwrap();
        let mut buf = vec![0u8; BUF];
        // SAFETY: as above, with one long long conversion.
        let n = unsafe { snprintf(buf.as_mut_ptr().cast(), BUF, f.as_ptr(), v) };
        buf.truncate(usize::try_from(n).unwrap());
        String::from_utf8(buf).unwrap()
    }

    /// Deterministic bit patterns (xorshift64*).
    fn bit_patterns(n: usize) -> impl Iterator<Item = f64> {
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        (0..n).map(move |_| {
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            f64::from_bits(s.wrapping_mul(0x2545_F491_4F6C_DD1D))
        })
    }

    fn special_values() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::EPSILON,
            0.1,
            1.0 / 3.0,
            2.0 / 3.0,
            std::f64::consts::PI,
            123456789.0,
            9.5,
            0.5,
            1.5,
            2.5,
            0.125,
            0.375,
            1e15 + 0.5,
            999999.5,
            9999995.0,
            0.00001,
            0.0001,
            0.000099999,
            99999.95,
            1e21,
            1e22,
            1e23,
            4503599627370496.5,
            9007199254740993.0,
        ];
        for k in -30..=30 {
            let p = 10f64.powi(k);
            v.extend([p, p * 0.999_999_9, p * 1.000_000_1, -p, p * 9.5, p * 5.0]);
        }
        for n in [-1000i64, -1, 1, 7, 10, 42, 100, 65536, 1 << 53] {
            v.push(n as f64);
        }
        v
    }

    fn float_formats() -> Vec<String> {
        let mut out = Vec::new();
        for flags in [
            "", "-", "+", " ", "#", "0", "-+", "+0", " 0", "#0", "-#", "+ ", "-0",
        ] {
            for width in ["", "1", "8", "25"] {
                for prec in [
                    "", ".0", ".1", ".3", ".6", ".10", ".15", ".17", ".20", ".30",
                ] {
                    for conv in ["f", "F", "e", "E", "g", "G"] {
                        out.push(format!("%{flags}{width}{prec}{conv}"));
                    }
                }
            }
        }
        out
    }

    #[test]
    fn matches_c_snprintf_for_doubles() {
        let mut values = special_values();
        values.extend(bit_patterns(400));
        let formats = float_formats();
        let mut compared = 0;
        for fmt in &formats {
            let ours = NumberFormat::parse(fmt).unwrap();
            for &v in &values {
                // %f of huge values is long but still exact: cap the work.
                if fmt.ends_with(['f', 'F']) && v.abs() > 1e40 && fmt.len() > 4 {
                    continue;
                }
                assert_eq!(
                    ours.format(v).unwrap(),
                    c_double(fmt, v),
                    "{fmt} {v:e} ({:#x})",
                    v.to_bits()
                );
                compared += 1;
            }
        }
        assert!(compared > 100_000, "{compared}");
    }

    #[test]
    fn matches_c_for_long_outputs_and_text() {
        // Full exact expansions: the smallest subnormal has 1074 decimals.
        for (fmt, v) in [
            ("%.1100f", 5e-324),
            ("%.800e", 5e-324),
            ("%.760g", f64::MAX),
            ("%f", f64::MAX),
            ("%.40g", 0.1),
            ("%4000.3f", -2.5),
            ("T = %10.3f K%%", 273.15),
            ("%% %g %%", 1e-5),
            ("%lf", 0.1),
            ("[%-12.4e]", -0.0),
        ] {
            assert_eq!(format_number(fmt, v).unwrap(), c_double(fmt, v), "{fmt}");
        }
    }

    #[test]
    fn matches_c_for_integers() {
        let mut values: Vec<f64> = special_values()
            .into_iter()
            .filter(|v| v.abs() < 9.2e18)
            .collect();
        values.extend(
            bit_patterns(400)
                .map(|v| (v % 1e12).trunc())
                .filter(|v| v.is_finite()),
        );
        values.extend([0.9, -0.9, -0.5, 2.9999, -7.5, 9.2e18, -9.2e18]);
        for flags in ["", "-", "+", " ", "0", "+0", "-0", " 0", "#"] {
            for width in ["", "1", "6", "22"] {
                for prec in ["", ".0", ".1", ".5", ".25"] {
                    for conv in ["d", "i"] {
                        let fmt = format!("%{flags}{width}{prec}{conv}");
                        let c_fmt = format!("%{flags}{width}{prec}ll{conv}");
                        let ours = NumberFormat::parse(&fmt).unwrap();
                        assert!(ours.is_integer());
                        for &v in &values {
                            let want = c_int_fmt(&c_fmt, v.trunc() as c_longlong);
                            assert_eq!(ours.format(v).unwrap(), want, "{fmt} {v}");
                        }
                    }
                }
            }
        }
        assert!(format_number("%d", f64::NAN).is_err());
        assert!(format_number("%5i", f64::INFINITY).is_err());
    }

    #[test]
    fn lammps_defaults() {
        // Values known from LAMMPS output conventions; %.20g shows the exact
        // binary value of 0.1 to 20 digits.
        assert_eq!(format_g15(0.1), "0.1");
        assert_eq!(format_g15(1.0 / 3.0), "0.333333333333333");
        assert_eq!(format_g15(1e20), "1e+20");
        assert_eq!(format_g15(100.0), "100");
        assert_eq!(format_g20(0.1), "0.10000000000000000555");
        assert_eq!(format_g20(2.0), "2");
        assert_eq!(format_g20(-0.0), "-0");
        assert_eq!(format_g15(f64::NAN), c_double("%.15g", f64::NAN));
    }

    #[test]
    fn bad_formats() {
        for fmt in [
            "", "abc", "%", "%%", "%s", "%x", "%5", "%f %f", "%*d", "%.*f", "%Lf", "%llf",
            "%lllld", "%99999f", "%.5000f", "%hd",
        ] {
            assert!(NumberFormat::parse(fmt).is_err(), "{fmt:?}");
        }
        assert!(format_number("%q", 1.0)
            .unwrap_err()
            .contains("not a numeric conversion"));
        assert!(format_number("%f%g", 1.0)
            .unwrap_err()
            .contains("more than one"));
        assert!(format_number("x%é", 1.0).is_err());
    }
}
