//! Axis ranges and "nice" tick marks: steps of 1, 2 or 5 times a power of
//! ten, the range widened to whole steps, labels with as many decimals as
//! the step needs; or, on a logarithmic axis, whole decades labelled 10ᵏ
//! (with ticks at 2 and 5 times each power of ten when the axis spans at
//! most two decades, and grid lines at 2 to 9 times each power of ten).

/// One axis: the shown range and its ticks.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Value at the start of the axis (left or bottom).
    pub lo: f64,
    /// Value at the end of the axis.
    pub hi: f64,
    /// Distance between ticks.
    pub step: f64,
    /// Tick values, from `lo` to `hi`.
    pub ticks: Vec<f64>,
    /// Logarithmic: positions follow log10 of the value, ticks are powers
    /// of ten and `step` is the number of decades between them.
    pub log: bool,
    /// Values of the light grid lines between the ticks (on a logarithmic
    /// axis with a tick every decade: 2 to 9 times each power of ten).
    pub minor: Vec<f64>,
}

/// `10` with the exponent `e` in superscript digits: `10⁻²`.
pub fn power_of_ten(e: i32) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut out = String::from("10");
    if e < 0 {
        out.push('⁻');
    }
    for d in e.unsigned_abs().to_string().bytes() {
        out.push(DIGITS[usize::from(d - b'0')]);
    }
    out
}

/// `m×10ᵉ`, or `10ᵉ` alone for `m = 1`.
fn scientific(mantissa: &str, e: i32) -> String {
    match mantissa {
        "1" => power_of_ten(e),
        "-1" => format!("-{}", power_of_ten(e)),
        m => format!("{m}×{}", power_of_ten(e)),
    }
}

/// The smallest of 1, 2, 5 times a power of ten that is at least `raw`.
pub fn nice_step(raw: f64) -> f64 {
    let raw = if raw.is_finite() && raw > 0.0 {
        raw
    } else {
        1.0
    };
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|s| *s >= raw * (1.0 - 1e-12))
        .unwrap_or(10.0 * p)
}

impl Axis {
    /// An axis covering `[min, max]` with about `target` intervals; an
    /// empty or degenerate range is widened around its value.
    pub fn fit(min: f64, max: f64, target: usize) -> Axis {
        let (mut min, mut max) = if min.is_finite() && max.is_finite() && min <= max {
            (min, max)
        } else {
            (0.0, 1.0)
        };
        if max - min <= 1e-12 * max.abs().max(min.abs()) {
            let pad = if min == 0.0 { 1.0 } else { 0.1 * min.abs() };
            min -= pad;
            max += pad;
        }
        let step = nice_step((max - min) / target.max(1) as f64);
        let first = whole_steps(min / step, f64::floor);
        let last = whole_steps(max / step, f64::ceil);
        let ticks = (first..=last).map(|k| k as f64 * step).collect();
        Axis {
            lo: first as f64 * step,
            hi: last as f64 * step,
            step,
            ticks,
            log: false,
            minor: Vec::new(),
        }
    }

    /// A logarithmic axis covering `[min, max]` (both > 0) in whole
    /// decades, with a tick every `ceil(decades / target)` decades.
    pub fn fit_log(min: f64, max: f64, target: usize) -> Axis {
        let ok = min.is_finite() && max.is_finite() && min > 0.0 && min <= max;
        let (min, max) = if ok { (min, max) } else { (1.0, 10.0) };
        let first = whole_steps(min.log10(), f64::floor);
        let mut last = whole_steps(max.log10(), f64::ceil);
        if last == first {
            last += 1;
        }
        let step = (((last - first) as f64) / target.max(1) as f64)
            .ceil()
            .max(1.0) as i64;
        // Within two decades the powers of ten alone are too few ticks.
        let mantissas: &[f64] = if last - first <= 2 {
            &[1.0, 2.0, 5.0]
        } else {
            &[1.0]
        };
        let minor = if step == 1 {
            (first..last)
                .flat_map(|e| (2..10).map(move |m| f64::from(m) * 10f64.powi(e as i32)))
                .collect()
        } else {
            Vec::new()
        };
        let ticks = (first..=last)
            .filter(|e| (e - first) % step == 0)
            .flat_map(|e| {
                let p = 10f64.powi(e as i32);
                let n = if e == last { 1 } else { mantissas.len() };
                mantissas[..n].iter().map(move |m| m * p)
            })
            .collect();
        Axis {
            lo: 10f64.powi(first as i32),
            hi: 10f64.powi(last as i32),
            step: step as f64,
            ticks,
            log: true,
            minor,
        }
    }

    /// Position of `v` along the axis: 0 at `lo`, 1 at `hi` (NaN for
    /// `v <= 0` on a logarithmic axis).
    pub fn fraction(&self, v: f64) -> f64 {
        if self.log {
            let v = if v > 0.0 { v.log10() } else { f64::NAN };
            (v - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }

    /// The label of tick value `v`.
    pub fn label(&self, v: f64) -> String {
        if self.log {
            let e = v.log10().floor() as i32;
            let e = if (v / 10f64.powi(e + 1) - 1.0).abs() < 1e-9 {
                e + 1
            } else {
                e
            };
            let m = (v / 10f64.powi(e)).round() as i64;
            scientific(&m.to_string(), e)
        } else {
            format_tick(v, self.step, self.lo.abs().max(self.hi.abs()))
        }
    }
}

/// `ratio` rounded by `round` (floor or ceil), except that a ratio within
/// 1e-9 of a whole number is that number (0.3 / 0.1 is 3, not 3.0000000004).
fn whole_steps(ratio: f64, round: fn(f64) -> f64) -> i64 {
    let nearest = ratio.round();
    if (ratio - nearest).abs() < 1e-9 {
        nearest as i64
    } else {
        round(ratio) as i64
    }
}

/// `v` printed to the precision of `step`; scientific notation (`m×10ᵉ`)
/// when the axis reaches `magnitude >= 1e5` or steps below 1e-3.
pub fn format_tick(v: f64, step: f64, magnitude: f64) -> String {
    let v = if v.abs() < 1e-9 * step { 0.0 } else { v };
    let step_exp = step.log10().floor() as i32;
    if magnitude >= 1e5 || step_exp < -3 {
        if v == 0.0 {
            return "0".to_string();
        }
        let exp = v.abs().log10().floor() as i32;
        let decimals = (exp - step_exp).max(0) as usize;
        let m = v / 10f64.powi(exp);
        scientific(&format!("{m:.decimals$}"), exp)
    } else {
        let decimals = (-step_exp).max(0) as usize;
        format!("{v:.decimals$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_and_ranges() {
        assert_eq!(nice_step(0.13), 0.2);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
        assert_eq!(nice_step(0.01), 0.01);
        let a = Axis::fit(0.013, 0.187, 5);
        // Range 0.174 / 5 = 0.0348 -> step 0.05; 0.013 -> 0, 0.187 -> 0.2.
        assert_eq!(a.step, 0.05);
        assert_eq!((a.lo, a.hi), (0.0, 0.2));
        assert_eq!(a.ticks.len(), 5);
        assert_eq!(a.label(a.ticks[3]), "0.15");
        assert_eq!(a.fraction(0.1), 0.5);
        let flat = Axis::fit(2.0, 2.0, 4);
        assert!(flat.lo < 2.0 && flat.hi > 2.0);
        let zero = Axis::fit(0.0, 0.0, 4);
        assert_eq!((zero.lo, zero.hi), (-1.0, 1.0));
    }

    #[test]
    fn logarithmic_axis() {
        let a = Axis::fit_log(0.003, 0.9, 5);
        assert_eq!((a.lo, a.hi), (1e-3, 1.0));
        assert_eq!(a.ticks, [1e-3, 1e-2, 1e-1, 1.0]);
        assert_eq!(a.label(1e-2), "10⁻²");
        assert_eq!(a.label(1.0), "10⁰");
        // Grid lines at 2..9 times each decade below the top.
        assert_eq!(a.minor.len(), 3 * 8);
        assert!((a.minor[0] - 2e-3).abs() < 1e-18 && (a.minor[23] - 0.9).abs() < 1e-15);
        assert!((a.fraction(0.1) - 2.0 / 3.0).abs() < 1e-15);
        assert!(a.fraction(0.0).is_nan());
        // 12 decades, 5 intervals wanted: a tick every 3 decades.
        let b = Axis::fit_log(1e-9, 500.0, 5);
        assert_eq!(b.ticks, [1e-9, 1e-6, 1e-3, 1.0, 1e3]);
        assert_eq!(b.hi, 1e3);
        assert_eq!(b.label(1e-9), "10⁻⁹");
        assert_eq!(b.label(1e3), "10³");
        assert!(b.minor.is_empty());
        // Two decades: ticks at 1, 2 and 5 times each power of ten.
        let c = Axis::fit_log(0.5, 9.0, 5);
        assert_eq!((c.lo, c.hi), (0.1, 10.0));
        assert_eq!(c.ticks.len(), 7);
        let labels: Vec<String> = c.ticks.iter().map(|&t| c.label(t)).collect();
        assert_eq!(
            labels,
            ["10⁻¹", "2×10⁻¹", "5×10⁻¹", "10⁰", "2×10⁰", "5×10⁰", "10¹"]
        );
        assert!((c.fraction(2.0) - (0.5 + 2f64.log10() / 2.0)).abs() < 1e-15);
    }

    #[test]
    fn labels() {
        assert_eq!(format_tick(-0.0, 0.1, 1.0), "0.0");
        assert_eq!(format_tick(3.0, 1.0, 10.0), "3");
        assert_eq!(format_tick(2e-5, 1e-5, 1e-4), "2×10⁻⁵");
        assert_eq!(format_tick(1.5e-4, 5e-5, 1e-4), "1.5×10⁻⁴");
        assert_eq!(format_tick(2e5, 1e5, 1e6), "2×10⁵");
        assert_eq!(format_tick(1e5, 1e5, 1e6), "10⁵");
        assert_eq!(format_tick(-3e-6, 1e-6, 1e-5), "-3×10⁻⁶");
        assert_eq!(power_of_ten(-12), "10⁻¹²");
    }
}
