//! The motion patterns of `fix move` (LAMMPS's styles `linear`, `wiggle`,
//! `rotate` and `variable`): what each prescribes for an atom with a given
//! origin at a given time.

use nalgebra::{Rotation3, Unit, Vector3};

/// A variable of `fix move variable`: its name and whether it is
/// atom-style (one value per atom) rather than equal-style.
#[derive(Clone, Debug, PartialEq)]
pub struct VarRef {
    /// The variable's name (without `v_`).
    pub name: String,
    /// Atom-style.
    pub atom: bool,
}

/// The value of a [`VarRef`] for the step being taken.
#[derive(Clone, Debug, PartialEq)]
pub enum VarValue {
    /// An equal-style value, the same for every atom.
    Equal(f64),
    /// An atom-style value per local atom (in the local order).
    Atom(Vec<f64>),
}

impl VarValue {
    /// The value for local atom `i`.
    pub fn at(&self, i: usize) -> f64 {
        match self {
            VarValue::Equal(v) => *v,
            VarValue::Atom(v) => v.get(i).copied().unwrap_or(f64::NAN),
        }
    }
}

/// The motion pattern.
#[derive(Clone, Debug, PartialEq)]
pub enum Pattern {
    /// Constant velocity (`None`: not prescribed).
    Linear([Option<f64>; 3]),
    /// Sinusoidal displacement of amplitude `amplitude` and period `period`.
    Wiggle {
        /// Amplitudes (`None`: not prescribed).
        amplitude: [Option<f64>; 3],
        /// Period.
        period: f64,
    },
    /// Rotation about the axis through `point` (right-hand rule), one turn
    /// per `period`.
    Rotate {
        /// A point of the axis.
        point: Vector3<f64>,
        /// The axis direction.
        axis: Unit<Vector3<f64>>,
        /// Time of one turn.
        period: f64,
    },
    /// Displacements and velocities from variables (`None`: `NULL`).
    Variable {
        /// `v_dx v_dy v_dz`.
        displacement: [Option<VarRef>; 3],
        /// `v_vx v_vy v_vz`.
        velocity: [Option<VarRef>; 3],
    },
}

/// What the pattern sets for one atom: per component a position (before
/// the periodic wrap) and a velocity; `None` leaves it to the rules of
/// [`Pattern::integrated`] and `fix move variable`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Target {
    /// Unwrapped position per component.
    pub x: [Option<f64>; 3],
    /// Velocity per component.
    pub v: [Option<f64>; 3],
}

/// The values of the variables of a `variable` pattern for one step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepValues {
    /// Per displacement component.
    pub displacement: [Option<VarValue>; 3],
    /// Per velocity component.
    pub velocity: [Option<VarValue>; 3],
}

impl Pattern {
    /// Components integrated with the force by velocity Verlet (as LAMMPS's
    /// fix nve would): the `NULL` ones of `linear` and `wiggle`, those of
    /// `variable` with both variables `NULL`.
    pub fn integrated(&self) -> [bool; 3] {
        match self {
            Pattern::Linear(c) | Pattern::Wiggle { amplitude: c, .. } => c.map(|c| c.is_none()),
            Pattern::Rotate { .. } => [false; 3],
            Pattern::Variable {
                displacement,
                velocity,
            } => std::array::from_fn(|d| displacement[d].is_none() && velocity[d].is_none()),
        }
    }

    /// The angular velocity of `rotate` (rad per time unit).
    fn omega(period: f64) -> f64 {
        2.0 * std::f64::consts::PI / period
    }

    /// Uniform displacement and velocity of `linear` and `wiggle` at time
    /// `s` after the start (zero before); components not prescribed are
    /// zero. `None` for the other patterns.
    pub fn uniform(&self, s: f64) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let s = s.max(0.0);
        match self {
            Pattern::Linear(v) => {
                let v = Vector3::from_fn(|d, _| v[d].unwrap_or(0.0));
                Some((v * s, if s > 0.0 { v } else { Vector3::zeros() }))
            }
            Pattern::Wiggle { amplitude, period } => {
                let w = Self::omega(*period);
                let a = Vector3::from_fn(|d, _| amplitude[d].unwrap_or(0.0));
                if s == 0.0 {
                    return Some((Vector3::zeros(), Vector3::zeros()));
                }
                Some((a * (w * s).sin(), a * (w * (w * s).cos())))
            }
            _ => None,
        }
    }

    /// The rotation of `rotate` at time `s` after the start (none before).
    pub fn rotation(&self, s: f64) -> Option<(Vector3<f64>, Unit<Vector3<f64>>, f64)> {
        match self {
            Pattern::Rotate {
                point,
                axis,
                period,
            } => Some((*point, *axis, Self::omega(*period) * s.max(0.0))),
            _ => None,
        }
    }

    /// The motion at time `s` after the start, with what does not depend
    /// on the atom (displacement, rotation matrix, variables) evaluated
    /// once for the step.
    pub fn at<'a>(&self, s: f64, values: &'a StepValues) -> StepMotion<'a> {
        match self {
            Pattern::Linear(c) | Pattern::Wiggle { amplitude: c, .. } => {
                let (disp, vel) = self.uniform(s).unwrap_or_default();
                StepMotion::Uniform {
                    prescribed: c.map(|c| c.is_some()),
                    disp,
                    vel,
                }
            }
            Pattern::Rotate {
                point,
                axis,
                period,
            } => {
                let s = s.max(0.0);
                StepMotion::Rotate {
                    point: *point,
                    axis: axis.into_inner(),
                    rotation: Rotation3::from_axis_angle(axis, Self::omega(*period) * s),
                    spin: if s > 0.0 { Self::omega(*period) } else { 0.0 },
                }
            }
            Pattern::Variable { .. } => StepMotion::Variable(values),
        }
    }

    /// What the pattern prescribes at time `s` after the start for local
    /// atom `i` with unwrapped origin `x0`; `values` are the variables'
    /// values for this step (`variable` only).
    pub fn target(&self, s: f64, x0: &Vector3<f64>, i: usize, values: &StepValues) -> Target {
        self.at(s, values).target(x0, i)
    }

    /// The displacement the pattern gives a region at time `s` after the
    /// start, per component (`None`: the region does not follow that
    /// component): `linear`/`wiggle` their prescribed components,
    /// `variable` its displacement variables. `rotate` moves regions by
    /// [`Pattern::rotation`] instead.
    pub fn region_displacement(&self, s: f64, values: &StepValues) -> [Option<f64>; 3] {
        match self {
            Pattern::Linear(c) | Pattern::Wiggle { amplitude: c, .. } => {
                let (disp, _) = self.uniform(s).unwrap_or_default();
                std::array::from_fn(|d| c[d].map(|_| disp[d]))
            }
            Pattern::Rotate { .. } => [None; 3],
            Pattern::Variable { .. } => std::array::from_fn(|d| match &values.displacement[d] {
                Some(VarValue::Equal(v)) => Some(*v),
                _ => None,
            }),
        }
    }
}

/// A pattern at one time, ready to place atoms ([`Pattern::at`]).
#[derive(Clone, Debug)]
pub enum StepMotion<'a> {
    /// `linear`, `wiggle`: the same displacement and velocity for every
    /// atom, on the prescribed components.
    Uniform {
        /// Components prescribed.
        prescribed: [bool; 3],
        /// Displacement from the origin.
        disp: Vector3<f64>,
        /// Velocity.
        vel: Vector3<f64>,
    },
    /// `rotate`: the rotation about the axis through `point`.
    Rotate {
        /// A point of the axis.
        point: Vector3<f64>,
        /// The unit axis.
        axis: Vector3<f64>,
        /// The rotation from the origin's place.
        rotation: Rotation3<f64>,
        /// Angular speed (0 before the start).
        spin: f64,
    },
    /// `variable`: this step's values.
    Variable(&'a StepValues),
}

impl StepMotion<'_> {
    /// What is prescribed for local atom `i` with unwrapped origin `x0`.
    pub fn target(&self, x0: &Vector3<f64>, i: usize) -> Target {
        let mut t = Target::default();
        match self {
            StepMotion::Uniform {
                prescribed,
                disp,
                vel,
            } => {
                for d in 0..3 {
                    if prescribed[d] {
                        t.x[d] = Some(x0[d] + disp[d]);
                        t.v[d] = Some(vel[d]);
                    }
                }
            }
            StepMotion::Rotate {
                point: p,
                axis,
                rotation,
                spin,
            } => {
                let x = rotation * (x0 - p) + p;
                // Rigid rotation: v = omega x (x - P), the axial part drops out.
                let v = axis.cross(&(x - p)) * *spin;
                t.x = [Some(x.x), Some(x.y), Some(x.z)];
                t.v = [Some(v.x), Some(v.y), Some(v.z)];
            }
            StepMotion::Variable(values) => {
                for d in 0..3 {
                    t.x[d] = values.displacement[d].as_ref().map(|v| x0[d] + v.at(i));
                    t.v[d] = values.velocity[d].as_ref().map(|v| v.at(i));
                }
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_and_wiggle_values() {
        let p = Pattern::Linear([None, None, Some(2.0)]);
        assert_eq!(p.uniform(-1.0), Some((Vector3::zeros(), Vector3::zeros())));
        assert_eq!(
            p.uniform(0.5),
            Some((Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 2.0)))
        );
        let w = Pattern::Wiggle {
            amplitude: [Some(1.0), None, None],
            period: 4.0,
        };
        let (d, v) = w.uniform(1.0).unwrap();
        // Quarter period: sin = 1, cos ~ 6e-17.
        assert!((d.x - 1.0).abs() < 1e-15 && v.x.abs() < 1e-15);
        assert_eq!(p.integrated(), [true, true, false]);
    }

    #[test]
    fn rotation_quarter_turn_and_tangential_velocity() {
        // About z through (1, 0, 0), period 4: a quarter turn at s = 1.
        let p = Pattern::Rotate {
            point: Vector3::new(1.0, 0.0, 0.0),
            axis: Unit::new_normalize(Vector3::z()),
            period: 4.0,
        };
        let t = p.target(1.0, &Vector3::new(2.0, 0.0, 0.5), 0, &StepValues::default());
        let x = Vector3::new(t.x[0].unwrap(), t.x[1].unwrap(), t.x[2].unwrap());
        let v = Vector3::new(t.v[0].unwrap(), t.v[1].unwrap(), t.v[2].unwrap());
        assert!((x - Vector3::new(1.0, 1.0, 0.5)).norm() < 1e-15);
        // |v| = omega r = (2 pi / 4) * 1, pointing in -x at (1, 1).
        let w = std::f64::consts::FRAC_PI_2;
        assert!((v - Vector3::new(-w, 0.0, 0.0)).norm() < 1e-15);
        assert_eq!(p.integrated(), [false; 3]);
    }

    #[test]
    fn variable_rules_per_component() {
        let var = |n: &str| {
            Some(VarRef {
                name: n.into(),
                atom: false,
            })
        };
        let p = Pattern::Variable {
            displacement: [var("dx"), None, None],
            velocity: [None, var("vy"), None],
        };
        let values = StepValues {
            displacement: [Some(VarValue::Equal(0.25)), None, None],
            velocity: [None, Some(VarValue::Atom(vec![3.0, 4.0])), None],
        };
        let t = p.target(0.0, &Vector3::new(1.0, 2.0, 3.0), 1, &values);
        // x: displacement only (velocity left alone); y: velocity only
        // (position integrated with it); z: both NULL, integrated.
        assert_eq!(t.x, [Some(1.25), None, None]);
        assert_eq!(t.v, [None, Some(4.0), None]);
        assert_eq!(p.integrated(), [false, false, true]);
    }
}
