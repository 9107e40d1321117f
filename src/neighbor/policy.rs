//! When to rebuild neighbour lists: the LAMMPS `neigh_modify` keywords
//! `every`, `delay`, `check` and `once` (LAMMPS manual, neigh_modify).

use super::NeighborError;

/// Rebuild policy of `neigh_modify every M delay N check yes|no once yes|no`.
///
/// A step is a *candidate* when at least `delay` steps have passed since the
/// last build and that count is a multiple of `every`. On a candidate step
/// the lists are rebuilt unless `check` is on and no atom moved more than
/// half the skin. With `once` the lists are only built at the start of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RebuildPolicy {
    /// Consider a rebuild every this many steps (>= 1).
    pub every: u32,
    /// Never rebuild before this many steps since the last build.
    pub delay: u32,
    /// Rebuild only if some atom moved more than skin/2.
    pub check: bool,
    /// Build once at the start of a run and never again.
    pub once: bool,
}

impl Default for RebuildPolicy {
    /// LAMMPS defaults: `every 1 delay 0 check yes once no`.
    fn default() -> Self {
        Self {
            every: 1,
            delay: 0,
            check: true,
            once: false,
        }
    }
}

impl RebuildPolicy {
    /// A validated policy: `every >= 1`, and a non-zero `delay` must be a
    /// multiple of `every` (the LAMMPS restriction).
    pub fn new(every: u32, delay: u32, check: bool, once: bool) -> Result<Self, NeighborError> {
        if every == 0 {
            return Err(NeighborError::InvalidPolicy(
                "every must be at least 1".to_string(),
            ));
        }
        if delay != 0 && !delay.is_multiple_of(every) {
            return Err(NeighborError::InvalidPolicy(format!(
                "delay ({delay}) must be 0 or a multiple of every ({every})"
            )));
        }
        Ok(Self {
            every,
            delay,
            check,
            once,
        })
    }

    /// Whether `steps_since_build` (steps since the last build, the current
    /// step included, so 1 on the step after a build) may rebuild. A policy
    /// with `every == 0` (only constructible by setting the field) never does.
    pub fn is_candidate(&self, steps_since_build: u64) -> bool {
        !self.once
            && steps_since_build >= u64::from(self.delay)
            && steps_since_build.is_multiple_of(u64::from(self.every))
    }

    /// Whether to rebuild now. `moved_too_far` is called only on candidate
    /// steps with `check` on (it may hold a collective reduction: every rank
    /// sees the same step count, so all ranks call it or none does).
    pub fn should_rebuild(
        &self,
        steps_since_build: u64,
        moved_too_far: impl FnOnce() -> bool,
    ) -> bool {
        self.is_candidate(steps_since_build) && (!self.check || moved_too_far())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_lammps_defaults() {
        assert_eq!(
            RebuildPolicy::default(),
            RebuildPolicy::new(1, 0, true, false).expect("valid")
        );
    }

    #[test]
    fn candidates_follow_every_and_delay() {
        // every 2 delay 4: steps 4, 6, 8, 10 of 0..=11.
        let p = RebuildPolicy::new(2, 4, false, false).expect("valid");
        let steps: Vec<u64> = (0..12).filter(|&s| p.is_candidate(s)).collect();
        assert_eq!(steps, vec![4, 6, 8, 10]);
        // check no: every candidate rebuilds, the displacement test is not asked.
        assert!(p.should_rebuild(6, || panic!("check is off")));
    }

    #[test]
    fn check_is_asked_only_on_candidate_steps() {
        let p = RebuildPolicy::new(3, 0, true, false).expect("valid");
        let mut asked = Vec::new();
        let rebuilt: Vec<u64> = (1..10)
            .filter(|&s| {
                p.should_rebuild(s, || {
                    asked.push(s);
                    s >= 6
                })
            })
            .collect();
        assert_eq!(asked, vec![3, 6, 9]);
        assert_eq!(rebuilt, vec![6, 9]);
    }

    #[test]
    fn once_never_rebuilds_and_bad_values_are_errors() {
        let p = RebuildPolicy::new(1, 0, false, true).expect("valid");
        assert!((0..100).all(|s| !p.should_rebuild(s, || true)));
        assert!(RebuildPolicy::new(0, 0, true, false).is_err());
        assert!(RebuildPolicy::new(2, 5, true, false).is_err());
        assert!(RebuildPolicy::new(2, 6, true, false).is_ok());
    }
}
