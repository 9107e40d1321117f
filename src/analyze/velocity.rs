//! `talus analyze velocity` and `talus analyze stress`: a per-particle
//! quantity binned in z at one frame ([`crate::analysis::profile::binned_mean`]):
//! the velocity profile v_x(z) or the normal stress profile sigma_zz(z).

use super::dump::Dump;
use serde_json::{json, Value};

use super::format::{text_num, CsvTable};
use super::options::Options;
use super::Report;
use crate::analysis::profile::{velocity_profile, BinMean};
use crate::input::diagnostics::Diagnostic;
use crate::output::plot::{Figure, Mark};

/// The quantity a z profile bins.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// The flow velocity v_x (m/s): `analyze velocity`.
    Vx,
    /// The up-up component of the stress, sigma_zz (sigma_yy in 2-D), Pa
    /// (negative in compression): `analyze stress`.
    SigmaZz,
}

impl Quantity {
    /// Column name and JSON key of the bin means.
    pub fn key(self) -> &'static str {
        match self {
            Quantity::Vx => "vx_m_s",
            Quantity::SigmaZz => "sigma_zz_pa",
        }
    }

    /// Axis label of the figure.
    fn label(self) -> &'static str {
        match self {
            Quantity::Vx => "v_x (m/s)",
            Quantity::SigmaZz => "sigma_zz (Pa)",
        }
    }

    /// Title of the figure.
    fn title(self) -> &'static str {
        match self {
            Quantity::Vx => "Velocity profile",
            Quantity::SigmaZz => "Normal stress profile",
        }
    }
}

/// A z profile of one frame: v_x(z) (`velocity`) or sigma_zz(z) (`stress`).
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityReport {
    /// What the bins average.
    pub quantity: Quantity,
    /// Dump file.
    pub file: String,
    /// Particle group.
    pub group: String,
    /// Frame index.
    pub frame: usize,
    /// Step of the frame.
    pub step: i64,
    /// Simulated time of the frame.
    pub time_s: f64,
    /// Particles of the group.
    pub particles: usize,
    /// Height of the z bins.
    pub bin_m: f64,
    /// Floor: bins start there.
    pub z_ref_m: f64,
    /// Mean of the quantity in every non-empty z bin, bottom to top.
    pub bins: Vec<BinMean>,
}

/// `analyze velocity`: v_x(z) at the selected frame (default last), in z
/// bins of `--bin`, else `--dx`, else the spacing of frame 0, from `--z-ref`.
pub fn velocity_report(o: &Options) -> Result<VelocityReport, Diagnostic> {
    z_profile_report(o, Quantity::Vx)
}

/// `analyze stress`: sigma_zz(z) at the selected frame, binned as
/// [`velocity_report`] bins v_x; the dump must hold `stress`.
pub fn stress_report(o: &Options) -> Result<VelocityReport, Diagnostic> {
    z_profile_report(o, Quantity::SigmaZz)
}

fn z_profile_report(o: &Options, quantity: Quantity) -> Result<VelocityReport, Diagnostic> {
    let dump = Dump::open(o)?;
    let frame = dump.resolve(o.single_frame())?;
    let bin = match o.bin {
        Some(w) => w,
        None => dump.spacing(o)?,
    };
    let c = dump.coordinates(frame)?;
    let values: Vec<f64> = match quantity {
        Quantity::Vx => dump.velocities(frame)?.iter().map(|v| v.x).collect(),
        Quantity::SigmaZz => {
            let up = dump.dimension - 1;
            dump.tensors(frame)?.iter().map(|s| s[(up, up)]).collect()
        }
    };
    if values.len() != c.up.len() {
        return Err(o.error(format!(
            "frame {frame}: {} values of {} for {} positions",
            values.len(),
            quantity.key(),
            c.up.len()
        )));
    }
    let bins = velocity_profile(&c.up, &values, o.z_ref, bin)
        .map_err(|m| o.error(format!("frame {frame}: {m}")))?;
    Ok(VelocityReport {
        quantity,
        file: dump.path.clone(),
        group: dump.group.clone(),
        frame,
        step: dump.steps[frame],
        time_s: dump.times[frame],
        particles: c.up.len(),
        bin_m: bin,
        z_ref_m: o.z_ref,
        bins,
    })
}

impl Report for VelocityReport {
    fn text(&self) -> String {
        let mut out = format!(
            "{} (group {}), frame {}, step {}, t = {} s: {} particles, z bins of {} m from z_ref = {} m\n  z_m        {:<12} count\n",
            self.file,
            self.group,
            self.frame,
            self.step,
            text_num(self.time_s),
            self.particles,
            text_num(self.bin_m),
            text_num(self.z_ref_m),
            self.quantity.key()
        );
        for b in &self.bins {
            out.push_str(&format!(
                "  {:<10} {:<12} {}\n",
                text_num(b.center),
                text_num(b.mean),
                b.count
            ));
        }
        out
    }

    fn csv(&self) -> CsvTable {
        let key = self.quantity.key();
        let mut t = CsvTable::new(&["frame", "step", "time_s", "z_m", key, "count"]);
        for b in &self.bins {
            t.push_bin(
                self.frame,
                self.step,
                self.time_s,
                (b.center, b.mean),
                b.count,
            );
        }
        t
    }

    fn json(&self) -> Value {
        let key = self.quantity.key();
        let bins: Vec<Value> = self
            .bins
            .iter()
            .map(|b| json!({"z_m": b.center, key: b.mean, "count": b.count}))
            .collect();
        json!({
            "file": self.file,
            "group": self.group,
            "frame": self.frame,
            "step": self.step,
            "time_s": self.time_s,
            "particles": self.particles,
            "bin_m": self.bin_m,
            "z_ref_m": self.z_ref_m,
            "bins": bins,
        })
    }

    fn figure(&self) -> Figure {
        let title = format!(
            "{}, frame {}, t = {} s",
            self.quantity.title(),
            self.frame,
            text_num(self.time_s)
        );
        let mut f = Figure::new(&title, self.quantity.label(), "z - z_ref (m)");
        let pts = self
            .bins
            .iter()
            .map(|b| (b.mean, b.center - self.z_ref_m))
            .collect();
        f.push("", pts, Mark::LineAndMarkers);
        f
    }
}
