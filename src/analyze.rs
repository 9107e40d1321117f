//! `talus analyze VERB ...`: post-processing of H5MD dumps with the
//! functions of [`crate::analysis`].
//!
//! ```text
//! talus analyze deposit DUMP.h5 [--group G] [--frame N|last] [--dx D]
//!                       [--x-ref X] [--z-ref Z] [--json]
//! ```

/// Options of `talus analyze deposit`.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositArgs {
    /// The dump file.
    pub file: String,
    /// Particle group inside the file.
    pub group: String,
    /// Frame index; `None` is the last frame.
    pub frame: Option<usize>,
    /// Bin width (the particle spacing of the run).
    pub dx: f64,
    /// Back wall position (runout is measured from it).
    pub x_ref: f64,
    /// Floor height.
    pub z_ref: f64,
    /// Print one JSON object instead of text.
    pub json: bool,
}

const USAGE: &str = "usage: talus analyze deposit DUMP.h5 [--group G] [--frame N|last] [--dx D] [--x-ref X] [--z-ref Z] [--json]";

fn number(args: &[String], i: usize, flag: &str) -> Result<f64, String> {
    let v = args
        .get(i)
        .ok_or_else(|| format!("{flag} needs a number"))?;
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("{flag} takes a number, not '{v}'"))
}

impl DepositArgs {
    /// Parses the words after `talus analyze deposit`.
    pub fn parse(args: &[String]) -> Result<Self, String> {
        let mut out = DepositArgs {
            file: String::new(),
            group: "all".into(),
            frame: None,
            dx: 0.01,
            x_ref: 0.0,
            z_ref: 0.0,
            json: false,
        };
        let mut i = 0;
        while i < args.len() {
            match args[i].as_str() {
                "--group" => {
                    out.group = args.get(i + 1).ok_or("--group needs a group name")?.clone();
                    i += 1;
                }
                "--frame" => {
                    let v = args.get(i + 1).ok_or("--frame needs a number or last")?;
                    out.frame =
                        match v.as_str() {
                            "last" => None,
                            n => Some(n.parse().map_err(|_| {
                                format!("--frame takes a number or last, not '{n}'")
                            })?),
                        };
                    i += 1;
                }
                "--dx" => {
                    out.dx = number(args, i + 1, "--dx")?;
                    i += 1;
                }
                "--x-ref" => {
                    out.x_ref = number(args, i + 1, "--x-ref")?;
                    i += 1;
                }
                "--z-ref" => {
                    out.z_ref = number(args, i + 1, "--z-ref")?;
                    i += 1;
                }
                "--json" => out.json = true,
                flag if flag.starts_with("--") => {
                    return Err(format!("unknown option '{flag}'; {USAGE}"))
                }
                file if out.file.is_empty() => out.file = file.to_string(),
                extra => return Err(format!("unexpected argument '{extra}'; {USAGE}")),
            }
            i += 1;
        }
        if out.file.is_empty() {
            return Err(format!("no dump file given; {USAGE}"));
        }
        Ok(out)
    }
}

/// The numbers `analyze deposit` reports.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositReport {
    /// Front position minus the back wall.
    pub runout_m: f64,
    /// Largest free-surface height above the floor.
    pub height_m: f64,
    /// Simulated time of the frame.
    pub time_s: f64,
    /// Frame index.
    pub frame: usize,
    /// Particles in the group.
    pub particles: usize,
    /// Particles left out as flung (not part of the deposit body).
    pub ignored: usize,
}

impl DepositReport {
    /// One JSON object.
    pub fn json(&self) -> String {
        format!(
            "{{\"runout_m\": {:e}, \"height_m\": {:e}, \"time_s\": {:e}, \"frame\": {}, \"particles\": {}, \"ignored\": {}}}",
            self.runout_m, self.height_m, self.time_s, self.frame, self.particles, self.ignored
        )
    }
}

/// Reads the dump and measures the deposit.
#[cfg(feature = "hdf5")]
pub fn deposit_report(a: &DepositArgs) -> Result<DepositReport, String> {
    use crate::analysis::deposit::{deposit, DepositParams};
    let reader = crate::output::h5md::H5mdReader::open(&a.file, &a.group)?;
    let frames = reader.frame_count();
    if frames == 0 {
        return Err(format!("{}: the dump has no complete frame", a.file));
    }
    let frame = a.frame.unwrap_or(frames - 1);
    if frame >= frames {
        return Err(format!(
            "{}: frame {frame} does not exist (the dump has {frames})",
            a.file
        ));
    }
    // Rows with a negative id pad a frame after atoms were deleted.
    let (_, ids) = reader.read_i64("id", frame)?;
    let x: Vec<_> = reader
        .positions(frame)?
        .into_iter()
        .zip(&ids)
        .filter(|(_, &id)| id >= 0)
        .map(|(p, _)| p)
        .collect();
    let time_s = reader.times()?.get(frame).copied().unwrap_or(f64::NAN);
    let xs: Vec<f64> = x.iter().map(|p| p.x).collect();
    let zs: Vec<f64> = x.iter().map(|p| p.z).collect();
    let d = deposit(&xs, &zs, &DepositParams::from_dx(a.dx, a.x_ref, a.z_ref))?;
    Ok(DepositReport {
        runout_m: d.runout,
        height_m: d.height,
        time_s,
        frame,
        particles: x.len(),
        ignored: d.n_ignored,
    })
}

/// Without HDF5 support there is nothing to read.
#[cfg(not(feature = "hdf5"))]
pub fn deposit_report(_: &DepositArgs) -> Result<DepositReport, String> {
    Err("this talus was built without HDF5 support (feature hdf5)".into())
}

/// Runs `talus analyze ARGS...`; returns the exit status.
pub fn main(args: &[String]) -> i32 {
    let result = match args.first().map(String::as_str) {
        Some("deposit") => DepositArgs::parse(&args[1..]).and_then(|a| {
            let r = deposit_report(&a)?;
            if a.json {
                println!("{}", r.json());
            } else {
                println!(
                    "frame {} (t = {} s), {} particles ({} ignored as flung)\nrunout {} m\nheight {} m",
                    r.frame, r.time_s, r.particles, r.ignored, r.runout_m, r.height_m
                );
            }
            Ok(())
        }),
        Some(other) => Err(format!("unknown analyze verb '{other}' (known: deposit)")),
        None => Err(USAGE.to_string()),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("ERROR: analyze: {e}");
            1
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(s: &str) -> Vec<String> {
        s.split_whitespace().map(String::from).collect()
    }

    #[test]
    fn parses_options() {
        let a =
            DepositArgs::parse(&words("d.h5 --frame 3 --dx 0.005 --json --x-ref -0.01")).unwrap();
        assert_eq!(
            (a.frame, a.dx, a.json, a.x_ref),
            (Some(3), 0.005, true, -0.01)
        );
        assert!(DepositArgs::parse(&words("--frame x d.h5")).is_err());
        assert!(DepositArgs::parse(&words("")).is_err());
        assert!(DepositArgs::parse(&words("a.h5 b.h5")).is_err());
    }
}
