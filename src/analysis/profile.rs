//! Binned profiles: the mean of a per-particle value in bins of a
//! coordinate, e.g. the steady velocity profile v_x(z) of the inclined-plane
//! flow (Hurley & Andrade 2017, section 4.1, Fig. 2b). Definitions in
//! docs/analysis.md ("Profiles").

use std::collections::BTreeMap;

use super::binning::Bins;
use super::deposit::check_points;

/// The mean of the values in one bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinMean {
    /// Centre of the bin.
    pub center: f64,
    /// Mean of the values in the bin.
    pub mean: f64,
    /// Number of values in the bin.
    pub count: usize,
}

/// Mean of `value[i]` over the particles whose `coord[i]` falls in each
/// bin; only non-empty bins are returned, in increasing order.
pub fn binned_mean(coord: &[f64], value: &[f64], bins: &Bins) -> Result<Vec<BinMean>, String> {
    check_points(coord, value)?;
    let mut sums: BTreeMap<i64, (f64, usize)> = BTreeMap::new();
    for (&c, &v) in coord.iter().zip(value) {
        let entry = sums.entry(bins.index(c)).or_insert((0.0, 0));
        entry.0 += v;
        entry.1 += 1;
    }
    Ok(sums
        .into_iter()
        .map(|(k, (sum, count))| BinMean {
            center: bins.center(k),
            mean: sum / count as f64,
            count,
        })
        .collect())
}

/// Velocity profile v_x(z): the mean of `vx` in z bins of width `dz`
/// from `z_ref` (the floor); `dz` is normally the particle spacing dx.
pub fn velocity_profile(
    z: &[f64],
    vx: &[f64],
    z_ref: f64,
    dz: f64,
) -> Result<Vec<BinMean>, String> {
    binned_mean(z, vx, &Bins::new(z_ref, dz)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_shear_profile_is_recovered_bin_by_bin() {
        // v_x = s z with two particles per bin at centre +- dz/4: the bin
        // mean is s * centre up to the rounding of a two-term average.
        let (s, dz) = (3.0, 0.01);
        let (mut z, mut vx) = (Vec::new(), Vec::new());
        for k in 0..15 {
            let c = (k as f64 + 0.5) * dz;
            for zi in [c - 0.25 * dz, c + 0.25 * dz] {
                z.push(zi);
                vx.push(s * zi);
            }
        }
        let profile = velocity_profile(&z, &vx, 0.0, dz).expect("profile");
        assert_eq!(profile.len(), 15);
        for (k, bin) in profile.iter().enumerate() {
            let c = (k as f64 + 0.5) * dz;
            assert!((bin.center - c).abs() < 1e-16);
            assert_eq!(bin.count, 2);
            assert!(
                (bin.mean - s * c).abs() <= 1e-15 * s * c.max(dz),
                "bin {k}: {}",
                bin.mean
            );
        }
    }

    #[test]
    fn empty_bins_are_skipped_and_errors_reported() {
        let bins = Bins::new(0.0, 1.0).expect("bins");
        let p = binned_mean(&[0.5, 3.5, 3.7], &[1.0, 2.0, 4.0], &bins).expect("mean");
        assert_eq!(
            p,
            [
                BinMean {
                    center: 0.5,
                    mean: 1.0,
                    count: 1
                },
                BinMean {
                    center: 3.5,
                    mean: 3.0,
                    count: 2
                },
            ]
        );
        assert!(binned_mean(&[0.5], &[], &bins).is_err());
        assert!(velocity_profile(&[0.5], &[1.0], 0.0, -1.0).is_err());
    }
}
