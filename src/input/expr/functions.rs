//! The table of formula functions and constants, and the scalar math behind
//! them (LAMMPS `variable` doc, "Math Functions", "Group and Region
//! Functions", "Special Functions").
//!
//! Math functions take formulas as arguments and are evaluated element by
//! element; group, reduction, mask and other special functions take raw words
//! (IDs, dimensions) that the parser checks and the context answers.

use super::eval::TimeInfo;

/// A math function: arguments are formulas, evaluated element-wise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MathFn {
    /// `sqrt(x)`
    Sqrt,
    /// `exp(x)`
    Exp,
    /// `ln(x)`, natural log
    Ln,
    /// `log(x)`, base-10 log
    Log,
    /// `abs(x)`
    Abs,
    /// `sign(x)`: -1, 0 or 1 (a talus extension)
    Sign,
    /// `sin(x)`
    Sin,
    /// `cos(x)`
    Cos,
    /// `tan(x)`
    Tan,
    /// `asin(x)`
    Asin,
    /// `acos(x)`
    Acos,
    /// `atan(x)`
    Atan,
    /// `atan2(y,x)`
    Atan2,
    /// `random(lo,hi,seed)`: uniform deviate
    Random,
    /// `normal(mu,sigma,seed)`: Gaussian deviate
    Normal,
    /// `ceil(x)`
    Ceil,
    /// `floor(x)`
    Floor,
    /// `round(x)`: halves round up (LAMMPS `MYROUND`)
    Round,
    /// `ternary(c,a,b)`: `a` if `c` is non-zero, else `b`
    Ternary,
    /// `ramp(x,y)`: linear in the step over the run
    Ramp,
    /// `stagger(x,y)`: next step of x, x+y, 2x, 2x+y, ...
    Stagger,
    /// `logfreq(x,y,z)`
    Logfreq,
    /// `logfreq2(x,y,z)`
    Logfreq2,
    /// `logfreq3(x,y,z)`
    Logfreq3,
    /// `stride(x,y,z)`
    Stride,
    /// `stride2(x,y,z,a,b,c)`
    Stride2,
    /// `vdisplace(x0,v)`: x0 + v * (time since the run start)
    Vdisplace,
    /// `swiggle(x0,A,T)`: x0 + A sin(2 pi t / T)
    Swiggle,
    /// `cwiggle(x0,A,T)`: x0 + A (1 - cos(2 pi t / T))
    Cwiggle,
}

/// A group (or group-and-region) function: `count(g)`, `xcm(g,x,region)` ...
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GroupFn {
    /// number of atoms
    Count,
    /// total mass
    Mass,
    /// total charge
    Charge,
    /// centre of mass, one component
    Xcm,
    /// centre-of-mass velocity, one component
    Vcm,
    /// total force, one component
    Fcm,
    /// min or max of one coordinate
    Bound,
    /// radius of gyration
    Gyration,
    /// kinetic energy
    Ke,
    /// angular momentum about the centre of mass, one component
    Angmom,
    /// torque about the centre of mass, one component
    Torque,
    /// inertia tensor about the centre of mass, one component
    Inertia,
    /// angular velocity, one component
    Omega,
}

/// Which component a group function returns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// `x`, `y`, `z` as 0, 1, 2
    Axis(usize),
    /// `xmin` ... `zmax`: axis 0..3 and whether it is the max
    Bound {
        /// 0, 1, 2 for x, y, z
        axis: usize,
        /// true for `?max`
        max: bool,
    },
    /// `xx yy zz xy yz xz` as index pairs
    Tensor(usize, usize),
}

/// A reduction of a global vector to one number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReduceFn {
    /// sum of the elements
    Sum,
    /// smallest element
    Min,
    /// largest element
    Max,
    /// mean
    Ave,
    /// trapezoidal sum: first and last element weighted 1/2
    Trap,
    /// least-squares slope of (i, v_i), i = 1..N
    Slope,
}

/// A per-atom 0/1 mask function (atom-style formulas only).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaskFn {
    /// `gmask(group)`
    Group,
    /// `rmask(region)`
    Region,
    /// `grmask(group,region)`
    GroupRegion,
}

/// What a function name means.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FunctionKind {
    /// arguments are formulas
    Math(MathFn),
    /// arguments are a group ID, maybe a component, maybe a region ID
    Group(GroupFn),
    /// one argument `c_ID`, `c_ID[N]`, `f_ID`, `f_ID[N]` or `v_name`
    Reduce(ReduceFn),
    /// group and/or region IDs
    Mask(MaskFn),
    /// any other special function; its raw words go to the context
    Special {
        /// its name
        name: &'static str,
        /// how many arguments it takes
        arity: usize,
    },
}

use FunctionKind as K;

/// Every function name a formula may call.
const FUNCTIONS: &[(&str, FunctionKind)] = &[
    ("sqrt", K::Math(MathFn::Sqrt)),
    ("exp", K::Math(MathFn::Exp)),
    ("ln", K::Math(MathFn::Ln)),
    ("log", K::Math(MathFn::Log)),
    ("abs", K::Math(MathFn::Abs)),
    ("sign", K::Math(MathFn::Sign)),
    ("sin", K::Math(MathFn::Sin)),
    ("cos", K::Math(MathFn::Cos)),
    ("tan", K::Math(MathFn::Tan)),
    ("asin", K::Math(MathFn::Asin)),
    ("acos", K::Math(MathFn::Acos)),
    ("atan", K::Math(MathFn::Atan)),
    ("atan2", K::Math(MathFn::Atan2)),
    ("random", K::Math(MathFn::Random)),
    ("normal", K::Math(MathFn::Normal)),
    ("ceil", K::Math(MathFn::Ceil)),
    ("floor", K::Math(MathFn::Floor)),
    ("round", K::Math(MathFn::Round)),
    ("ternary", K::Math(MathFn::Ternary)),
    ("ramp", K::Math(MathFn::Ramp)),
    ("stagger", K::Math(MathFn::Stagger)),
    ("logfreq", K::Math(MathFn::Logfreq)),
    ("logfreq2", K::Math(MathFn::Logfreq2)),
    ("logfreq3", K::Math(MathFn::Logfreq3)),
    ("stride", K::Math(MathFn::Stride)),
    ("stride2", K::Math(MathFn::Stride2)),
    ("vdisplace", K::Math(MathFn::Vdisplace)),
    ("swiggle", K::Math(MathFn::Swiggle)),
    ("cwiggle", K::Math(MathFn::Cwiggle)),
    ("count", K::Group(GroupFn::Count)),
    ("mass", K::Group(GroupFn::Mass)),
    ("charge", K::Group(GroupFn::Charge)),
    ("xcm", K::Group(GroupFn::Xcm)),
    ("vcm", K::Group(GroupFn::Vcm)),
    ("fcm", K::Group(GroupFn::Fcm)),
    ("bound", K::Group(GroupFn::Bound)),
    ("gyration", K::Group(GroupFn::Gyration)),
    ("ke", K::Group(GroupFn::Ke)),
    ("angmom", K::Group(GroupFn::Angmom)),
    ("torque", K::Group(GroupFn::Torque)),
    ("inertia", K::Group(GroupFn::Inertia)),
    ("omega", K::Group(GroupFn::Omega)),
    ("sum", K::Reduce(ReduceFn::Sum)),
    ("min", K::Reduce(ReduceFn::Min)),
    ("max", K::Reduce(ReduceFn::Max)),
    ("ave", K::Reduce(ReduceFn::Ave)),
    ("trap", K::Reduce(ReduceFn::Trap)),
    ("slope", K::Reduce(ReduceFn::Slope)),
    ("gmask", K::Mask(MaskFn::Group)),
    ("rmask", K::Mask(MaskFn::Region)),
    ("grmask", K::Mask(MaskFn::GroupRegion)),
    (
        "next",
        K::Special {
            name: "next",
            arity: 1,
        },
    ),
    (
        "is_file",
        K::Special {
            name: "is_file",
            arity: 1,
        },
    ),
    (
        "is_os",
        K::Special {
            name: "is_os",
            arity: 1,
        },
    ),
    (
        "extract_setting",
        K::Special {
            name: "extract_setting",
            arity: 1,
        },
    ),
    (
        "is_defined",
        K::Special {
            name: "is_defined",
            arity: 2,
        },
    ),
    (
        "is_available",
        K::Special {
            name: "is_available",
            arity: 2,
        },
    ),
    (
        "is_active",
        K::Special {
            name: "is_active",
            arity: 2,
        },
    ),
    (
        "is_timeout",
        K::Special {
            name: "is_timeout",
            arity: 0,
        },
    ),
];

/// LAMMPS version code that `version` returns: talus follows the formula
/// syntax of LAMMPS 29 Aug 2024, so scripts that test `version` take the
/// modern branch.
pub const VERSION_CODE: f64 = 20240829.0;

/// Named constants (case-sensitive, as in LAMMPS).
pub const CONSTANTS: &[(&str, f64)] = &[
    ("PI", std::f64::consts::PI),
    ("version", VERSION_CODE),
    ("on", 1.0),
    ("off", 0.0),
    ("true", 1.0),
    ("false", 0.0),
    ("yes", 1.0),
    ("no", 0.0),
];

/// Returned by `stride`/`stride2` once the sequence is exhausted
/// (LAMMPS `MAXBIGINT_DOUBLE`).
pub const NEVER_STEP: f64 = i64::MAX as f64;

/// Value of `slope()` for a single point (LAMMPS `BIG`).
pub const SLOPE_UNDEFINED: f64 = 1.0e20;

/// Most loop iterations `logfreq2`/`logfreq3` may take to find the next step.
const MAX_SEQUENCE_ITERATIONS: u32 = 1_000_000;

/// The meaning of a function name, if it is one.
pub fn lookup(name: &str) -> Option<FunctionKind> {
    FUNCTIONS.iter().find(|(n, _)| *n == name).map(|&(_, k)| k)
}

/// All function names (for "did you mean").
pub fn function_names() -> impl Iterator<Item = &'static str> {
    FUNCTIONS.iter().map(|&(n, _)| n)
}

/// The value of a named constant.
pub fn constant(name: &str) -> Option<f64> {
    CONSTANTS.iter().find(|(n, _)| *n == name).map(|&(_, v)| v)
}

/// The script name of a function.
pub fn name_of(kind: FunctionKind) -> &'static str {
    FUNCTIONS
        .iter()
        .find(|(_, k)| *k == kind)
        .map_or("?", |&(n, _)| n)
}

impl MathFn {
    /// How many arguments it takes.
    pub fn arity(self) -> usize {
        use MathFn::*;
        match self {
            Atan2 | Ramp | Stagger | Vdisplace => 2,
            Random | Normal | Ternary | Logfreq | Logfreq2 | Logfreq3 | Stride | Swiggle
            | Cwiggle => 3,
            Stride2 => 6,
            _ => 1,
        }
    }

    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(K::Math(self))
    }
}

impl GroupFn {
    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(K::Group(self))
    }

    /// Whether a component (dim, dir or dimdim) follows the group ID.
    pub fn takes_component(self) -> bool {
        use GroupFn::*;
        matches!(
            self,
            Xcm | Vcm | Fcm | Bound | Angmom | Torque | Inertia | Omega
        )
    }

    /// The words allowed as its component.
    pub fn component_words(self) -> &'static [&'static str] {
        match self {
            GroupFn::Bound => &["xmin", "xmax", "ymin", "ymax", "zmin", "zmax"],
            GroupFn::Inertia => &["xx", "yy", "zz", "xy", "yz", "xz"],
            _ if self.takes_component() => &["x", "y", "z"],
            _ => &[],
        }
    }

    /// Parses its component word.
    pub fn parse_component(self, word: &str) -> Option<Component> {
        let i = self.component_words().iter().position(|w| *w == word)?;
        Some(match self {
            GroupFn::Bound => Component::Bound {
                axis: i / 2,
                max: i % 2 == 1,
            },
            GroupFn::Inertia => {
                const PAIRS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (0, 2)];
                let (a, b) = PAIRS[i];
                Component::Tensor(a, b)
            }
            _ => Component::Axis(i),
        })
    }
}

impl ReduceFn {
    /// The script name.
    pub fn name(self) -> &'static str {
        name_of(K::Reduce(self))
    }

    /// Reduces `v` to one number (LAMMPS `variable` doc, "Special Functions").
    pub fn apply(self, v: &[f64]) -> Result<f64, String> {
        let n = v.len();
        if n == 0 && self != ReduceFn::Sum {
            return Err(format!("{}() of an empty vector", self.name()));
        }
        Ok(match self {
            ReduceFn::Sum => v.iter().sum(),
            ReduceFn::Min => v.iter().copied().fold(f64::INFINITY, f64::min),
            ReduceFn::Max => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ReduceFn::Ave => v.iter().sum::<f64>() / n as f64,
            ReduceFn::Trap => v
                .iter()
                .enumerate()
                .map(|(i, &x)| if i == 0 || i == n - 1 { 0.5 * x } else { x })
                .sum(),
            ReduceFn::Slope => slope(v),
        })
    }
}

/// Least-squares slope of the points (i, v[i-1]), i = 1..N.
fn slope(v: &[f64]) -> f64 {
    let n = v.len() as f64;
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for (i, &y) in v.iter().enumerate() {
        let x = (i + 1) as f64;
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let denominator = sxx / n - (sx / n) * (sx / n);
    if denominator == 0.0 {
        SLOPE_UNDEFINED
    } else {
        (sxy / n - (sx / n) * (sy / n)) / denominator
    }
}

/// LAMMPS `MYROUND`: `floor` unless the fraction is at least 1/2.
pub fn round_half_up(a: f64) -> f64 {
    if a - a.floor() >= 0.5 {
        a.ceil()
    } else {
        a.floor()
    }
}

/// C `static_cast<bigint>`, made total: truncates, saturates, NaN gives 0.
fn int(x: f64) -> i128 {
    x as i64 as i128
}

fn invalid(f: MathFn, why: &str) -> String {
    format!(
        "Invalid math function in variable formula: {}() {why}",
        f.name()
    )
}

/// 1.0 for true, 0.0 for false (results of comparisons and logic).
pub fn truth(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// One binary operation on scalars, with LAMMPS's checks (variable.cpp:
/// divide and modulo by 0 are errors, `x^0` is 1, `0^-y` is an error).
pub fn binary(op: super::ast::BinOp, x: f64, y: f64) -> Result<f64, String> {
    use super::ast::BinOp::*;
    Ok(match op {
        Add => x + y,
        Sub => x - y,
        Mul => x * y,
        Div if y == 0.0 => return Err(format!("Divide by 0 in variable formula: {x}/{y}")),
        Div => x / y,
        Mod if y == 0.0 => return Err(format!("Modulo 0 in variable formula: {x}%{y}")),
        Mod => x % y,
        Pow if y == 0.0 => 1.0,
        Pow if x == 0.0 && y < 0.0 => {
            return Err(format!(
                "Invalid power expression in variable formula: {x}^{y}"
            ))
        }
        Pow => {
            let p = x.powf(y);
            if p.is_nan() && !x.is_nan() && !y.is_nan() {
                return Err(format!(
                    "Invalid power expression in variable formula: {x}^{y} is not a real number"
                ));
            }
            p
        }
        Lt => truth(x < y),
        Le => truth(x <= y),
        Gt => truth(x > y),
        Ge => truth(x >= y),
        Eq => truth(x == y),
        Ne => truth(x != y),
        And => truth(x != 0.0 && y != 0.0),
        Or => truth(x != 0.0 || y != 0.0),
        Xor => truth((x == 0.0) != (y == 0.0)),
    })
}

/// Evaluates `f` on scalar arguments. `random` and `normal` need the
/// generator and are evaluated by the caller; here they are an error.
pub fn apply_math(f: MathFn, a: &[f64], t: &TimeInfo) -> Result<f64, String> {
    use MathFn::*;
    let x = a.first().copied().unwrap_or(0.0);
    let arg = |i: usize| a.get(i).copied().unwrap_or(0.0);
    Ok(match f {
        Sqrt if x < 0.0 => {
            return Err(format!(
                "Sqrt of negative value in variable formula: sqrt({x})"
            ))
        }
        Sqrt => x.sqrt(),
        Exp => x.exp(),
        Ln | Log if x <= 0.0 => {
            return Err(format!(
                "Log of zero/negative value in variable formula: {}({x})",
                f.name()
            ))
        }
        Ln => x.ln(),
        Log => x.log10(),
        Abs => x.abs(),
        Sign if x > 0.0 => 1.0,
        Sign if x < 0.0 => -1.0,
        Sign => x * 0.0,
        Sin => x.sin(),
        Cos => x.cos(),
        Tan => x.tan(),
        Asin | Acos if !(-1.0..=1.0).contains(&x) => {
            let which = if f == Asin { "Arcsin" } else { "Arccos" };
            return Err(format!(
                "{which} of invalid value in variable formula: {}({x}) needs -1 <= x <= 1",
                f.name()
            ));
        }
        Asin => x.asin(),
        Acos => x.acos(),
        Atan => x.atan(),
        Atan2 => x.atan2(arg(1)),
        Ceil => x.ceil(),
        Floor => x.floor(),
        Round => round_half_up(x),
        Ternary => {
            if x != 0.0 {
                arg(1)
            } else {
                arg(2)
            }
        }
        Random | Normal => return Err(format!("{}() needs the random generator", f.name())),
        Ramp => ramp(x, arg(1), t),
        Stagger => stagger(int(x), int(arg(1)), i128::from(t.step))?,
        Logfreq => logfreq(int(x), int(arg(1)), int(arg(2)), i128::from(t.step))?,
        Logfreq2 => logfreq2(int(x), int(arg(1)), int(arg(2)), t.step as f64)?,
        Logfreq3 => logfreq3(int(x), int(arg(1)), int(arg(2)), i128::from(t.step))?,
        Stride => stride(int(x), int(arg(1)), int(arg(2)), i128::from(t.step))?,
        Stride2 => {
            let v: Vec<i128> = (0..6).map(|i| int(arg(i))).collect();
            stride2(&v, i128::from(t.step))?
        }
        Vdisplace => x + arg(1) * t.run_time,
        Swiggle | Cwiggle => {
            let period = arg(2);
            if period == 0.0 {
                return Err(invalid(f, "needs a non-zero period z"));
            }
            let phase = 2.0 * std::f64::consts::PI / period * t.run_time;
            let shape = if f == Swiggle {
                phase.sin()
            } else {
                1.0 - phase.cos()
            };
            x + arg(1) * shape
        }
    })
}

/// `ramp(x,y)`: x + (y-x) (step - start)/(stop - start); x between runs.
fn ramp(x: f64, y: f64, t: &TimeInfo) -> f64 {
    if !t.in_run {
        return x;
    }
    let mut delta = (t.step as f64) - (t.run_start as f64);
    if delta != 0.0 && t.run_start != t.run_stop {
        delta /= (t.run_stop as f64) - (t.run_start as f64);
    }
    x + delta * (y - x)
}

fn stagger(x: i128, y: i128, step: i128) -> Result<f64, String> {
    if x <= 0 || y <= 0 || x <= y {
        return Err(invalid(MathFn::Stagger, "needs x > y > 0"));
    }
    let lower = step / x * x;
    let value = if step - lower < y {
        lower + y
    } else {
        lower + x
    };
    Ok(value as f64)
}

fn logfreq(x: i128, y: i128, z: i128, step: i128) -> Result<f64, String> {
    if x <= 0 || y <= 0 || z <= 0 || y >= z {
        return Err(invalid(MathFn::Logfreq, "needs x, y, z > 0 and y < z"));
    }
    if step < x {
        return Ok(x as f64);
    }
    let mut lower = x;
    while step >= z * lower {
        lower *= z;
    }
    let multiple = step / lower;
    let value = if multiple < y {
        (multiple + 1) * lower
    } else {
        lower * z
    };
    Ok(value as f64)
}

fn logfreq2(x: i128, y: i128, z: i128, step: f64) -> Result<f64, String> {
    if x <= 0 || y <= 0 || z <= 1 {
        return Err(invalid(MathFn::Logfreq2, "needs x, y > 0 and z > 1"));
    }
    let mut value = x as f64;
    if step >= value {
        let mut delta = (x as f64) * ((z as f64) - 1.0) / (y as f64);
        let mut count: i128 = 0;
        while step >= value {
            value += delta;
            count += 1;
            if count % y == 0 {
                delta *= z as f64;
            }
            if count > i128::from(MAX_SEQUENCE_ITERATIONS) {
                return Err(invalid(
                    MathFn::Logfreq2,
                    "produces too many steps before the current one",
                ));
            }
        }
    }
    Ok(value.ceil())
}

fn logfreq3(x: i128, y: i128, z: i128, step: i128) -> Result<f64, String> {
    if x <= 0 || y <= 1 || z <= 0 || z - x + 1 < y {
        return Err(invalid(
            MathFn::Logfreq3,
            "needs x, z > 0, y > 1 and z-x >= y-1",
        ));
    }
    if step > z {
        return Err(format!(
            "Calls to variable exceeded limit: logfreq3() is past its last step {z}"
        ));
    }
    if step < x {
        return Ok(x as f64);
    }
    let mut value = x as f64;
    let mut logsp = x as f64;
    let factor = ((z as f64) / (x as f64)).powf(1.0 / ((y - 1) as f64));
    let mut linsp = x;
    let mut count = 0;
    while (step as f64) >= value {
        logsp *= factor;
        linsp += 1;
        value = if (linsp as f64) > logsp {
            linsp as f64
        } else {
            let c = int(logsp.ceil());
            (c - (c - 1) / z) as f64
        };
        count += 1;
        if count > MAX_SEQUENCE_ITERATIONS {
            return Err(invalid(
                MathFn::Logfreq3,
                "produces too many steps before the current one",
            ));
        }
    }
    Ok(value)
}

fn stride(x: i128, y: i128, z: i128, step: i128) -> Result<f64, String> {
    if x < 0 || y < 0 || z <= 0 || x > y {
        return Err(invalid(MathFn::Stride, "needs 0 <= x <= y and z > 0"));
    }
    if step < x {
        return Ok(x as f64);
    }
    if step >= y {
        return Ok(NEVER_STEP);
    }
    let value = x + (step - x) / z * z + z;
    Ok(if value > y { NEVER_STEP } else { value as f64 })
}

fn stride2(v: &[i128], step: i128) -> Result<f64, String> {
    let (x, y, z, a, b, c) = (v[0], v[1], v[2], v[3], v[4], v[5]);
    if x < 0 || y < 0 || z <= 0 || x > y || a < 0 || b < 0 || c <= 0 || a > b || a < x || b > y {
        return Err(invalid(
            MathFn::Stride2,
            "needs 0 <= x <= a <= b <= y and z, c > 0",
        ));
    }
    if step < x {
        return Ok(x as f64);
    }
    if step >= y {
        return Ok(NEVER_STEP);
    }
    let coarse = |from: i128| x + (from - x) / z * z + z;
    let next = if step < a || step > b {
        let s = coarse(step);
        if step < a && s > a {
            a
        } else {
            s
        }
    } else {
        let s = a + (step - a) / c * c + c;
        if s > b {
            let s = coarse(b);
            if s > y {
                return Ok(NEVER_STEP);
            }
            s
        } else {
            s
        }
    };
    Ok(next as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(step: i64) -> TimeInfo {
        TimeInfo {
            step,
            ..TimeInfo::default()
        }
    }

    /// The next output step after each of `steps`, as a list.
    fn sequence(f: MathFn, args: &[f64], first: i64, count: usize) -> Vec<f64> {
        let mut out = Vec::new();
        let mut step = first;
        for _ in 0..count {
            let next = apply_math(f, args, &at(step)).unwrap();
            out.push(next);
            step = next as i64;
        }
        out
    }

    #[test]
    fn sequences_match_the_manual() {
        // The example sequences printed in the LAMMPS variable doc; integers,
        // so exact.
        assert_eq!(
            sequence(MathFn::Stagger, &[1000.0, 100.0], 0, 6),
            [100.0, 1000.0, 1100.0, 2000.0, 2100.0, 3000.0]
        );
        assert_eq!(
            sequence(MathFn::Logfreq, &[100.0, 4.0, 10.0], 0, 10),
            [100.0, 200.0, 300.0, 400.0, 1000.0, 2000.0, 3000.0, 4000.0, 10000.0, 20000.0]
        );
        let lf2 = sequence(MathFn::Logfreq2, &[100.0, 18.0, 10.0], 0, 21);
        assert_eq!(&lf2[..3], [100.0, 150.0, 200.0]);
        assert_eq!(&lf2[17..21], [950.0, 1000.0, 1500.0, 2000.0]);
        let lf3 = sequence(MathFn::Logfreq3, &[10.0, 25.0, 1000.0], 0, 25);
        assert_eq!(&lf3[..7], [10.0, 13.0, 15.0, 18.0, 22.0, 27.0, 32.0]);
        assert_eq!(&lf3[19..], [384.0, 465.0, 563.0, 682.0, 826.0, 1000.0]);
        let st = sequence(MathFn::Stride, &[1000.0, 2000.0, 100.0], 0, 12);
        assert_eq!(st[0], 1000.0);
        assert_eq!(st[1], 1100.0);
        assert_eq!(st[10], 2000.0);
        assert_eq!(st[11], NEVER_STEP);
        let s2 = sequence(
            MathFn::Stride2,
            &[1000.0, 2000.0, 100.0, 1350.0, 1360.0, 1.0],
            0,
            19,
        );
        assert_eq!(&s2[..6], [1000.0, 1100.0, 1200.0, 1300.0, 1350.0, 1351.0]);
        assert_eq!(&s2[13..18], [1359.0, 1360.0, 1400.0, 1500.0, 1600.0]);
    }

    #[test]
    fn time_functions() {
        // ramp over steps 100..200 at step 150 is half-way; exact in binary.
        let t = TimeInfo {
            step: 150,
            run_start: 100,
            run_stop: 200,
            dt: 0.5,
            run_time: 25.0,
            in_run: true,
        };
        assert_eq!(apply_math(MathFn::Ramp, &[1.0, 3.0], &t).unwrap(), 2.0);
        assert_eq!(
            apply_math(MathFn::Ramp, &[1.0, 3.0], &TimeInfo::default()).unwrap(),
            1.0
        );
        assert_eq!(
            apply_math(MathFn::Vdisplace, &[1.0, 2.0], &t).unwrap(),
            51.0
        );
        // period 100 at t = 25 is a quarter period: sin = 1, 1 - cos = 1 up to
        // the rounding of pi/2 (1e-15).
        let s = apply_math(MathFn::Swiggle, &[1.0, 2.0, 100.0], &t).unwrap();
        let c = apply_math(MathFn::Cwiggle, &[1.0, 2.0, 100.0], &t).unwrap();
        assert!(
            (s - 3.0).abs() < 1e-14 && (c - 3.0).abs() < 1e-14,
            "{s} {c}"
        );
        assert!(apply_math(MathFn::Swiggle, &[1.0, 2.0, 0.0], &t).is_err());
    }

    #[test]
    fn bad_sequence_arguments() {
        let t = at(5);
        assert!(apply_math(MathFn::Stagger, &[100.0, 100.0], &t).is_err());
        assert!(apply_math(MathFn::Logfreq, &[100.0, 10.0, 10.0], &t).is_err());
        assert!(apply_math(MathFn::Logfreq2, &[100.0, 10.0, 1.0], &at(500)).is_err());
        // a tiny increment would need ~1e12 loop iterations: refused.
        assert!(apply_math(MathFn::Logfreq2, &[1.0, 1e12, 10.0], &at(1_000_000)).is_err());
        assert!(apply_math(MathFn::Logfreq3, &[10.0, 25.0, 1000.0], &at(1001)).is_err());
        assert!(apply_math(MathFn::Stride, &[10.0, 5.0, 1.0], &t).is_err());
        assert!(apply_math(MathFn::Stride2, &[0.0, 10.0, 1.0, 5.0, 11.0, 1.0], &t).is_err());
        // huge arguments saturate instead of overflowing
        assert!(apply_math(MathFn::Logfreq, &[1e30, 1.0, 1e30], &at(i64::MAX)).is_ok());
    }

    #[test]
    fn reductions() {
        let v = [1.0, 2.0, 4.0, 8.0];
        assert_eq!(ReduceFn::Sum.apply(&v).unwrap(), 15.0);
        assert_eq!(ReduceFn::Min.apply(&v).unwrap(), 1.0);
        assert_eq!(ReduceFn::Max.apply(&v).unwrap(), 8.0);
        assert_eq!(ReduceFn::Ave.apply(&v).unwrap(), 3.75);
        // 0.5 + 2 + 4 + 4
        assert_eq!(ReduceFn::Trap.apply(&v).unwrap(), 10.5);
        // exact line y = 3x - 1: slope 3 up to rounding of the sums.
        let line: Vec<f64> = (1..=10).map(|i| 3.0 * i as f64 - 1.0).collect();
        assert!((ReduceFn::Slope.apply(&line).unwrap() - 3.0).abs() < 1e-12);
        assert_eq!(ReduceFn::Slope.apply(&[5.0]).unwrap(), SLOPE_UNDEFINED);
        assert_eq!(ReduceFn::Sum.apply(&[]).unwrap(), 0.0);
        assert!(ReduceFn::Max.apply(&[]).is_err());
    }

    #[test]
    fn group_components() {
        assert_eq!(GroupFn::Xcm.parse_component("y"), Some(Component::Axis(1)));
        assert_eq!(
            GroupFn::Bound.parse_component("zmax"),
            Some(Component::Bound { axis: 2, max: true })
        );
        assert_eq!(
            GroupFn::Inertia.parse_component("yz"),
            Some(Component::Tensor(1, 2))
        );
        assert_eq!(GroupFn::Xcm.parse_component("xx"), None);
        assert!(!GroupFn::Count.takes_component());
    }

    #[test]
    fn lookups() {
        assert_eq!(lookup("atan2"), Some(FunctionKind::Math(MathFn::Atan2)));
        assert_eq!(MathFn::Stride2.arity(), 6);
        assert_eq!(constant("PI"), Some(std::f64::consts::PI));
        assert_eq!(constant("pi"), None);
        assert_eq!(lookup("nope"), None);
        for name in function_names() {
            assert_eq!(name_of(lookup(name).unwrap()), name);
        }
    }
}
