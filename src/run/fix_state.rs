//! The state a fix keeps in a restart file (LAMMPS `Fix::write_restart` and
//! `Fix::restart`): a list of numbers and a list of integers that the fix
//! writes and reads back in the same order.

/// What a fix stores in a restart file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FixState {
    /// Real numbers, in the order the fix pushed them.
    pub reals: Vec<f64>,
    /// Integers (counts, steps, tags), in the order the fix pushed them.
    pub ints: Vec<i64>,
}

impl FixState {
    /// Appends a number.
    pub fn push_f64(&mut self, v: f64) {
        self.reals.push(v);
    }

    /// Appends a list of numbers (its length goes to the integers).
    pub fn push_f64s(&mut self, v: &[f64]) {
        self.push_usize(v.len());
        self.reals.extend_from_slice(v);
    }

    /// Appends an integer.
    pub fn push_i64(&mut self, v: i64) {
        self.ints.push(v);
    }

    /// Appends a count or step (stored as a 64-bit integer with the same bits).
    pub fn push_u64(&mut self, v: u64) {
        self.ints.push(v as i64);
    }

    /// Appends a count.
    pub fn push_usize(&mut self, v: usize) {
        self.push_u64(v as u64);
    }

    /// A reader that takes the values back in the order they were pushed.
    pub fn reader(&self) -> StateReader<'_> {
        StateReader {
            state: self,
            real: 0,
            int: 0,
        }
    }
}

/// Reads a [`FixState`] back; every read fails with a message when the
/// state is shorter than the fix expects (a file written by another fix
/// version).
pub struct StateReader<'a> {
    state: &'a FixState,
    real: usize,
    int: usize,
}

impl StateReader<'_> {
    /// The next number.
    pub fn f64(&mut self) -> Result<f64, String> {
        let v = *self
            .state
            .reals
            .get(self.real)
            .ok_or("the stored state has too few numbers")?;
        self.real += 1;
        Ok(v)
    }

    /// The next list of numbers.
    pub fn f64s(&mut self) -> Result<Vec<f64>, String> {
        let n = self.usize()?;
        let end = self
            .real
            .checked_add(n)
            .filter(|&e| e <= self.state.reals.len())
            .ok_or("the stored state has too few numbers")?;
        let v = self.state.reals[self.real..end].to_vec();
        self.real = end;
        Ok(v)
    }

    /// The next integer.
    pub fn i64(&mut self) -> Result<i64, String> {
        let v = *self
            .state
            .ints
            .get(self.int)
            .ok_or("the stored state has too few integers")?;
        self.int += 1;
        Ok(v)
    }

    /// The next count or step.
    pub fn u64(&mut self) -> Result<u64, String> {
        self.i64().map(|v| v as u64)
    }

    /// The next count (at most the number of stored values, as a guard
    /// against corrupt files).
    pub fn usize(&mut self) -> Result<usize, String> {
        let v = self.u64()?;
        let limit = (self.state.reals.len() + self.state.ints.len()) as u64;
        if v > limit.max(1 << 20) {
            return Err(format!("the stored state has an implausible count {v}"));
        }
        Ok(v as usize)
    }

    /// Checks that every stored value was read.
    pub fn finish(self) -> Result<(), String> {
        if self.real != self.state.reals.len() || self.int != self.state.ints.len() {
            return Err(format!(
                "the stored state has {} numbers and {} integers, {} and {} were expected",
                self.state.reals.len(),
                self.state.ints.len(),
                self.real,
                self.int
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_come_back_in_order_and_short_states_are_refused() {
        let mut s = FixState::default();
        s.push_f64(0.1);
        s.push_u64(u64::MAX);
        s.push_f64s(&[1.0, -2.5]);
        s.push_i64(-7);
        let mut r = s.reader();
        assert_eq!(r.f64(), Ok(0.1));
        assert_eq!(r.u64(), Ok(u64::MAX));
        assert_eq!(r.f64s(), Ok(vec![1.0, -2.5]));
        assert_eq!(r.i64(), Ok(-7));
        assert!(r.f64().is_err());
        let mut r = s.reader();
        r.f64().unwrap();
        let e = r.finish().unwrap_err();
        assert!(
            e.contains("3 numbers and 3 integers, 1 and 0 were expected"),
            "{e}"
        );
    }
}
