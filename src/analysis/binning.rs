//! Uniform 1-D bins and the contiguity rule shared by the deposit and
//! profile measures (docs/analysis.md, "Bins" and "The contiguity rule").

use std::collections::BTreeMap;

/// Bins of width `width` from `origin`: bin `k` covers
/// `[origin + k width, origin + (k + 1) width)`, for any integer `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bins {
    /// Lower edge of bin 0.
    pub origin: f64,
    /// Bin width (> 0).
    pub width: f64,
}

impl Bins {
    /// Checks that `origin` is finite and `width` finite and positive.
    pub fn new(origin: f64, width: f64) -> Result<Self, String> {
        if !origin.is_finite() {
            return Err(format!("bin origin must be finite, got {origin}"));
        }
        if !(width.is_finite() && width > 0.0) {
            return Err(format!(
                "bin width must be positive and finite, got {width}"
            ));
        }
        Ok(Bins { origin, width })
    }

    /// Index of the bin holding `value` (saturates far outside the range
    /// of `i64`, which only merges absurdly distant values into one bin).
    pub fn index(&self, value: f64) -> i64 {
        ((value - self.origin) / self.width).floor() as i64
    }

    /// Centre of bin `k`.
    pub fn center(&self, k: i64) -> f64 {
        self.origin + (k as f64 + 0.5) * self.width
    }
}

/// Number of values in each non-empty bin.
pub fn histogram(bins: &Bins, values: impl IntoIterator<Item = f64>) -> BTreeMap<i64, usize> {
    let mut counts = BTreeMap::new();
    for v in values {
        *counts.entry(bins.index(v)).or_insert(0) += 1;
    }
    counts
}

/// The contiguity rule: among the bins holding at least `n_min` values
/// ("occupied"), start from `seed` and extend up and down while the next
/// occupied bin is at most `max_gap` empty (or under-occupied) bins away.
/// Returns the first and last bin of that run, or `None` if `seed` is not
/// occupied.
pub fn contiguous_run(
    counts: &BTreeMap<i64, usize>,
    seed: i64,
    n_min: usize,
    max_gap: usize,
) -> Option<(i64, i64)> {
    let occupied = |k: &i64| counts.get(k).is_some_and(|&c| c >= n_min.max(1));
    if !occupied(&seed) {
        return None;
    }
    let step = max_gap as i64 + 1;
    let mut hi = seed;
    for (&k, _) in counts.range(seed + 1..).filter(|(k, _)| occupied(k)) {
        if k - hi > step {
            break;
        }
        hi = k;
    }
    let mut lo = seed;
    for (&k, _) in counts.range(..seed).rev().filter(|(k, _)| occupied(k)) {
        if lo - k > step {
            break;
        }
        lo = k;
    }
    Some((lo, hi))
}

/// The occupied bin with the most values (the lowest such bin on a tie).
pub fn fullest(counts: &BTreeMap<i64, usize>) -> Option<i64> {
    let mut best: Option<(i64, usize)> = None;
    for (&k, &c) in counts {
        if best.is_none_or(|(_, bc)| c > bc) {
            best = Some((k, c));
        }
    }
    best.map(|(k, _)| k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_index_and_center() {
        let b = Bins::new(1.0, 0.5).expect("bins");
        assert_eq!(b.index(1.0), 0);
        assert_eq!(b.index(1.49), 0);
        assert_eq!(b.index(1.5), 1);
        assert_eq!(b.index(0.99), -1);
        assert_eq!(b.center(-1), 0.75);
        assert!(Bins::new(0.0, 0.0).is_err());
        assert!(Bins::new(f64::NAN, 1.0).is_err());
    }

    #[test]
    fn run_crosses_gaps_up_to_max_gap_only() {
        // Occupied: 0..=3, 5 (one empty bin), 8 (two empty bins), -2 (one empty).
        let counts: BTreeMap<i64, usize> =
            [(-2, 1), (0, 4), (1, 9), (2, 3), (3, 1), (5, 2), (8, 1)]
                .into_iter()
                .collect();
        assert_eq!(fullest(&counts), Some(1));
        assert_eq!(contiguous_run(&counts, 1, 1, 1), Some((-2, 5)));
        assert_eq!(contiguous_run(&counts, 1, 1, 0), Some((0, 3)));
        assert_eq!(contiguous_run(&counts, 1, 1, 2), Some((-2, 8)));
        // With n_min = 2, bins 3 and -2 (one value) do not count: 2 -> 5 is
        // a gap of two bins.
        assert_eq!(contiguous_run(&counts, 1, 2, 1), Some((0, 2)));
        assert_eq!(contiguous_run(&counts, 4, 1, 1), None);
    }
}
