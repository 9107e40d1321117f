//! Seeded random numbers for `random()` and `normal()`: Marsaglia and
//! Zaman's universal generator (RANMAR; G. Marsaglia, A. Zaman, W. W. Tsang,
//! Stat. Prob. Lett. 9 (1990) 35, as presented by F. James, Comput. Phys.
//! Commun. 60 (1990) 329) for uniform deviates, and Marsaglia's polar method
//! for Gaussian ones. The whole state is a list of plain numbers so that a
//! restart file can carry it.

use super::eval::Mode;

/// Number of lagged-Fibonacci registers.
const LAGS: usize = 97;
/// Initial value of the arithmetic sequence c (362436 / 2^24).
const C_INIT: f64 = 362436.0 / 16777216.0;
/// Its decrement (7654321 / 2^24).
const CD: f64 = 7654321.0 / 16777216.0;
/// Its modulus (16777213 / 2^24).
const CM: f64 = 16777213.0 / 16777216.0;
/// Largest seed accepted (as in LAMMPS `RanMars`).
pub const MAX_SEED: i64 = 900_000_000;
/// Length of [`Rng::state`].
pub const STATE_LEN: usize = LAGS + 5;

/// The generator.
#[derive(Clone, Debug, PartialEq)]
pub struct Rng {
    u: [f64; LAGS],
    c: f64,
    /// 1-based register indices, as in the published algorithm.
    i97: usize,
    j97: usize,
    /// Second Gaussian of the last polar-method pair, not yet returned.
    spare: Option<f64>,
}

impl Rng {
    /// A generator from a seed in 1..=900000000.
    pub fn new(seed: i64) -> Result<Self, String> {
        if !(1..=MAX_SEED).contains(&seed) {
            return Err(format!(
                "Invalid seed for Marsaglia random # generator: {seed} (must be 1 to {MAX_SEED})"
            ));
        }
        let s = seed - 1;
        // both parts are in range: s < 900000000 = 29918 * 30082 + ...
        Ok(Self::from_pair((s / 30082) as u32, (s % 30082) as u32))
    }

    /// The generator of the published algorithm from its two seeds
    /// `ij` in 0..=31328 and `kl` in 0..=30081 (taken modulo those ranges).
    pub fn from_pair(ij: u32, kl: u32) -> Self {
        let (ij, kl) = (ij % 31329, kl % 30082);
        let mut i = (ij / 177) % 177 + 2;
        let mut j = ij % 177 + 2;
        let mut k = (kl / 169) % 178 + 1;
        let mut l = kl % 169;
        let mut u = [0.0; LAGS];
        for slot in u.iter_mut() {
            let mut s = 0.0;
            let mut t = 0.5;
            for _ in 0..24 {
                let m = ((i * j) % 179) * k % 179;
                i = j;
                j = k;
                k = m;
                l = (53 * l + 1) % 169;
                if (l * m) % 64 >= 32 {
                    s += t;
                }
                t *= 0.5;
            }
            *slot = s;
        }
        Self {
            u,
            c: C_INIT,
            i97: LAGS,
            j97: 33,
            spare: None,
        }
    }

    /// A uniform deviate in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        let mut uni = self.u[self.i97 - 1] - self.u[self.j97 - 1];
        if uni < 0.0 {
            uni += 1.0;
        }
        self.u[self.i97 - 1] = uni;
        self.i97 = if self.i97 == 1 { LAGS } else { self.i97 - 1 };
        self.j97 = if self.j97 == 1 { LAGS } else { self.j97 - 1 };
        self.c -= CD;
        if self.c < 0.0 {
            self.c += CM;
        }
        uni -= self.c;
        if uni < 0.0 {
            uni += 1.0;
        }
        uni
    }

    /// A standard normal deviate (mean 0, variance 1), polar method.
    pub fn gaussian(&mut self) -> f64 {
        if let Some(g) = self.spare.take() {
            return g;
        }
        loop {
            let v1 = 2.0 * self.uniform() - 1.0;
            let v2 = 2.0 * self.uniform() - 1.0;
            let rsq = v1 * v1 + v2 * v2;
            if rsq < 1.0 && rsq != 0.0 {
                let fac = (-2.0 * rsq.ln() / rsq).sqrt();
                self.spare = Some(v1 * fac);
                return v2 * fac;
            }
        }
    }

    /// The state as [`STATE_LEN`] numbers: 97 registers, c, i97, j97,
    /// whether a spare Gaussian is held (0/1), the spare.
    pub fn state(&self) -> Vec<f64> {
        let mut v = self.u.to_vec();
        v.extend([
            self.c,
            self.i97 as f64,
            self.j97 as f64,
            f64::from(u8::from(self.spare.is_some())),
            self.spare.unwrap_or(0.0),
        ]);
        v
    }

    /// The generator whose [`Rng::state`] is `v`.
    pub fn from_state(v: &[f64]) -> Result<Self, String> {
        if v.len() != STATE_LEN {
            return Err(format!(
                "random state has {} numbers, expected {STATE_LEN}",
                v.len()
            ));
        }
        let index = |x: f64| -> Result<usize, String> {
            if x.fract() == 0.0 && (1.0..=LAGS as f64).contains(&x) {
                Ok(x as usize)
            } else {
                Err(format!("invalid register index {x} in random state"))
            }
        };
        let mut u = [0.0; LAGS];
        u.copy_from_slice(&v[..LAGS]);
        if u.iter().chain([&v[LAGS]]).any(|x| !(0.0..1.0).contains(x)) {
            return Err("random state values must lie in [0, 1)".to_string());
        }
        Ok(Self {
            u,
            c: v[LAGS],
            i97: index(v[LAGS + 1])?,
            j97: index(v[LAGS + 2])?,
            spare: (v[LAGS + 3] != 0.0).then_some(v[LAGS + 4]),
        })
    }
}

/// The two generators of formulas, as in LAMMPS: one shared by equal-style
/// evaluations and one for atom-style ones. Each is seeded by the first
/// `random()`/`normal()` call that needs it; later seeds are ignored. The
/// atom-style one adds the MPI rank to the seed so that ranks differ.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FormulaRngs {
    /// This process's rank.
    pub rank: u32,
    equal: Option<Rng>,
    atom: Option<Rng>,
}

impl FormulaRngs {
    /// No generator seeded yet.
    pub fn new(rank: u32) -> Self {
        Self {
            rank,
            equal: None,
            atom: None,
        }
    }

    /// The generator for `mode`, seeding it with `seed` on first use.
    pub fn get(&mut self, mode: Mode, seed: i64) -> Result<&mut Rng, String> {
        let (slot, seed) = match mode {
            Mode::Equal => (&mut self.equal, seed),
            Mode::Atom => (&mut self.atom, seed.saturating_add(i64::from(self.rank))),
        };
        if slot.is_none() {
            *slot = Some(Rng::new(seed)?);
        }
        slot.as_mut()
            .ok_or_else(|| "random generator unavailable".to_string())
    }

    /// Both states: for each generator a flag (0/1) then, if 1, its
    /// [`STATE_LEN`] numbers.
    pub fn state(&self) -> Vec<f64> {
        let mut v = Vec::new();
        for slot in [&self.equal, &self.atom] {
            v.push(f64::from(u8::from(slot.is_some())));
            if let Some(r) = slot {
                v.extend(r.state());
            }
        }
        v
    }

    /// Restores what [`FormulaRngs::state`] wrote.
    pub fn from_state(rank: u32, v: &[f64]) -> Result<Self, String> {
        let mut rest = v;
        let mut take = || -> Result<Option<Rng>, String> {
            let (&flag, tail) = rest.split_first().ok_or("random state is truncated")?;
            rest = tail;
            if flag == 0.0 {
                return Ok(None);
            }
            if rest.len() < STATE_LEN {
                return Err("random state is truncated".to_string());
            }
            let (head, tail) = rest.split_at(STATE_LEN);
            rest = tail;
            Rng::from_state(head).map(Some)
        };
        let equal = take()?;
        let atom = take()?;
        if !rest.is_empty() {
            return Err("random state has extra numbers".to_string());
        }
        Ok(Self { rank, equal, atom })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_test_sequence() {
        // James (1990): with seeds ij = 1802, kl = 9373, after 20000 numbers
        // the next six times 2^24 are these integers (exact: the generator
        // works on multiples of 2^-24).
        let mut r = Rng::from_pair(1802, 9373);
        for _ in 0..20000 {
            r.uniform();
        }
        let got: Vec<f64> = (0..6).map(|_| r.uniform() * 16777216.0).collect();
        assert_eq!(
            got,
            [6533892.0, 14220222.0, 7275067.0, 6172232.0, 8354498.0, 10633180.0]
        );
        // the same generator through the single-seed form
        let seed = 1802 * 30082 + 9373 + 1;
        assert_eq!(Rng::new(seed).unwrap(), Rng::from_pair(1802, 9373));
    }

    #[test]
    fn moments() {
        // 200000 draws: the mean of U(0,1) is 1/2 with standard error
        // 0.29/sqrt(n) = 6.5e-4; of N(0,1) 0 and variance 1 with errors
        // 2.2e-3 and 3.2e-3. Tolerances are about 5 standard errors.
        let n = 200_000;
        let mut r = Rng::new(12345).unwrap();
        let mean_u = (0..n).map(|_| r.uniform()).sum::<f64>() / n as f64;
        assert!((mean_u - 0.5).abs() < 3.5e-3, "{mean_u}");
        let g: Vec<f64> = (0..n).map(|_| r.gaussian()).collect();
        let mean = g.iter().sum::<f64>() / n as f64;
        let var = g.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 1.1e-2 && (var - 1.0).abs() < 1.6e-2,
            "{mean} {var}"
        );
        let mut r = Rng::new(1).unwrap();
        assert!((0..10_000)
            .map(|_| r.uniform())
            .all(|u| (0.0..1.0).contains(&u)));
    }

    #[test]
    fn state_round_trip() {
        let mut r = Rng::new(777).unwrap();
        for _ in 0..123 {
            r.uniform();
        }
        r.gaussian(); // leaves a spare
        let mut copy = Rng::from_state(&r.state()).unwrap();
        let a: Vec<f64> = (0..50).map(|_| r.gaussian() + r.uniform()).collect();
        let b: Vec<f64> = (0..50).map(|_| copy.gaussian() + copy.uniform()).collect();
        assert_eq!(a, b);
        assert!(Rng::from_state(&[0.0; 3]).is_err());
        let mut bad = r.state();
        bad[LAGS + 1] = 0.0;
        assert!(Rng::from_state(&bad).is_err());
    }

    #[test]
    fn seeds_and_pairs() {
        assert!(Rng::new(0).is_err());
        assert!(Rng::new(MAX_SEED + 1).is_err());
        assert!(Rng::new(MAX_SEED).is_ok());
        let mut f = FormulaRngs::new(3);
        let a = f.get(Mode::Equal, 10).unwrap().uniform();
        // the second seed is ignored: the stream continues
        let b = f.get(Mode::Equal, 99).unwrap().uniform();
        let mut fresh = Rng::new(10).unwrap();
        assert_eq!((a, b), (fresh.uniform(), fresh.uniform()));
        // the atom generator is seeded with seed + rank
        let c = f.get(Mode::Atom, 10).unwrap().uniform();
        assert_eq!(c, Rng::new(13).unwrap().uniform());
        let restored = FormulaRngs::from_state(3, &f.state()).unwrap();
        assert_eq!(restored, f);
        assert_eq!(
            FormulaRngs::from_state(0, &FormulaRngs::new(0).state()).unwrap(),
            FormulaRngs::new(0)
        );
        assert!(FormulaRngs::from_state(0, &[1.0, 0.5]).is_err());
    }
}
