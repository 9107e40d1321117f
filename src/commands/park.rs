//! The Park–Miller "minimal standard" random number generator that LAMMPS
//! uses for `velocity create`, `create_atoms random` and `displace_atoms
//! random` (LAMMPS `RanPark`), reproduced bit for bit so that the same seed
//! gives the same numbers as in LAMMPS.

const IA: i64 = 16807;
const IM: i64 = 2_147_483_647;
const AM: f64 = 1.0 / IM as f64;
const IQ: i64 = 127_773;
const IR: i64 = 2836;

/// Park–Miller generator with the Marsaglia polar method for Gaussians.
#[derive(Debug, Clone)]
pub struct RanPark {
    seed: i64,
    second: Option<f64>,
}

impl RanPark {
    /// A generator started from `seed`, which must be a positive 31-bit
    /// integer (as in LAMMPS).
    pub fn new(seed: i64) -> Result<Self, String> {
        if seed <= 0 || seed > i64::from(i32::MAX) {
            return Err(format!(
                "random seed must be a positive integer below 2^31, got {seed}"
            ));
        }
        Ok(RanPark { seed, second: None })
    }

    /// A uniform number in (0, 1).
    pub fn uniform(&mut self) -> f64 {
        let k = self.seed / IQ;
        self.seed = IA * (self.seed - k * IQ) - IR * k;
        if self.seed < 0 {
            self.seed += IM;
        }
        AM * self.seed as f64
    }

    /// A standard normal number (mean 0, variance 1).
    pub fn gaussian(&mut self) -> f64 {
        if let Some(v) = self.second.take() {
            return v;
        }
        loop {
            let v1 = 2.0 * self.uniform() - 1.0;
            let v2 = 2.0 * self.uniform() - 1.0;
            let rsq = v1 * v1 + v2 * v2;
            if rsq < 1.0 && rsq != 0.0 {
                let fac = (-2.0 * rsq.ln() / rsq).sqrt();
                self.second = Some(v1 * fac);
                return v2 * fac;
            }
        }
    }

    /// Re-seeds from `base` and a position (LAMMPS `RanPark::reset(int,
    /// double*)`: Jenkins one-at-a-time hash of the bytes of both, then five
    /// warm-up draws), so that the numbers depend only on where an atom is.
    pub fn reset_at(&mut self, base: i32, coord: &[f64; 3]) {
        let mut hash: u32 = 0;
        let mut mix = |byte: u8| {
            // C's `char` is signed on the platforms LAMMPS runs on.
            hash = hash.wrapping_add(byte as i8 as i32 as u32);
            hash = hash.wrapping_add(hash << 10);
            hash ^= hash >> 6;
        };
        for b in base.to_ne_bytes() {
            mix(b);
        }
        for c in coord {
            for b in c.to_ne_bytes() {
                mix(b);
            }
        }
        hash = hash.wrapping_add(hash << 3);
        hash ^= hash >> 11;
        hash = hash.wrapping_add(hash << 15);
        self.seed = i64::from(hash & 0x7ff_ffff);
        if self.seed == 0 {
            self.seed = 1;
        }
        for _ in 0..5 {
            self.uniform();
        }
        self.second = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimal_standard_sequence() {
        // Park & Miller (1988): from seed 1, the 10000th value is 1043618065.
        let mut r = RanPark::new(1).unwrap();
        for _ in 0..9999 {
            r.uniform();
        }
        let x = r.uniform();
        assert_eq!(r.seed, 1_043_618_065);
        assert_eq!(x, 1_043_618_065.0 * AM);
        // The first draw from seed 1 is 16807 / (2^31 - 1).
        let mut r = RanPark::new(1).unwrap();
        assert_eq!(r.uniform(), 16807.0 * AM);
    }

    #[test]
    fn seeds_are_checked() {
        assert!(RanPark::new(0).is_err());
        assert!(RanPark::new(-5).is_err());
        assert!(RanPark::new(1 << 31).is_err());
    }

    #[test]
    fn gaussian_moments() {
        let mut r = RanPark::new(4928459).unwrap();
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let g = r.gaussian();
            s += g;
            s2 += g * g;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        // Standard errors: 1/sqrt(n) = 0.0022 for the mean, sqrt(2/n) = 0.0032
        // for the variance; 5 sigma bounds.
        assert!(mean.abs() < 0.012, "{mean}");
        assert!((var - 1.0).abs() < 0.016, "{var}");
    }

    #[test]
    fn reset_depends_on_position_only() {
        let mut a = RanPark::new(7).unwrap();
        let mut b = RanPark::new(99).unwrap();
        b.uniform();
        a.reset_at(12345, &[0.5, 1.5, 2.0]);
        b.reset_at(12345, &[0.5, 1.5, 2.0]);
        assert_eq!(a.uniform(), b.uniform());
        b.reset_at(12345, &[0.5, 1.5, 2.0000001]);
        a.reset_at(12345, &[0.5, 1.5, 2.0]);
        assert_ne!(a.uniform(), b.uniform());
    }
}
