//! `talus analyze velocity`: the binned velocity profile v_x(z) of one
//! frame ([`crate::analysis::profile::velocity_profile`]).

use super::dump::Dump;
use super::format::{csv_num, json_array, text_num, JsonObject};
use super::options::Options;
use super::Report;
use crate::analysis::profile::{velocity_profile, BinMean};
use crate::input::diagnostics::Diagnostic;
use crate::output::plot::{Figure, Mark};

/// The velocity profile of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityReport {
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
    /// Mean v_x of every non-empty z bin, bottom to top.
    pub bins: Vec<BinMean>,
}

/// `analyze velocity`: v_x(z) at the selected frame (default last), in z
/// bins of `--bin`, else `--dx`, else the spacing of frame 0, from `--z-ref`.
pub fn velocity_report(o: &Options) -> Result<VelocityReport, Diagnostic> {
    let dump = Dump::open(o)?;
    let frame = dump.resolve(o.single_frame())?;
    let bin = match o.bin {
        Some(w) => w,
        None => dump.spacing(o)?,
    };
    let c = dump.coordinates(frame)?;
    let v = dump.velocities(frame)?;
    if v.len() != c.up.len() {
        return Err(o.error(format!(
            "frame {frame}: {} velocities for {} positions",
            v.len(),
            c.up.len()
        )));
    }
    let vx: Vec<f64> = v.iter().map(|v| v.x).collect();
    let bins = velocity_profile(&c.up, &vx, o.z_ref, bin)
        .map_err(|m| o.error(format!("frame {frame}: {m}")))?;
    Ok(VelocityReport {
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
            "{} (group {}), frame {}, step {}, t = {} s: {} particles, z bins of {} m from z_ref = {} m\n  z_m        vx_m_s       count\n",
            self.file,
            self.group,
            self.frame,
            self.step,
            text_num(self.time_s),
            self.particles,
            text_num(self.bin_m),
            text_num(self.z_ref_m)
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

    fn csv(&self) -> String {
        let mut out = String::from("frame,step,time_s,z_m,vx_m_s,count\n");
        for b in &self.bins {
            out.push_str(&format!(
                "{},{},{},{},{},{}\n",
                self.frame,
                self.step,
                csv_num(self.time_s),
                csv_num(b.center),
                csv_num(b.mean),
                b.count
            ));
        }
        out
    }

    fn json(&self) -> String {
        let bins = json_array(self.bins.iter().map(|b| {
            JsonObject::new()
                .num("z_m", b.center)
                .num("vx_m_s", b.mean)
                .int("count", b.count)
                .finish()
        }));
        JsonObject::new()
            .str("file", &self.file)
            .str("group", &self.group)
            .int("frame", self.frame)
            .int("step", self.step)
            .num("time_s", self.time_s)
            .int("particles", self.particles)
            .num("bin_m", self.bin_m)
            .num("z_ref_m", self.z_ref_m)
            .raw("bins", bins)
            .finish()
    }

    fn figure(&self) -> Figure {
        let title = format!(
            "Velocity profile, frame {}, t = {} s",
            self.frame,
            text_num(self.time_s)
        );
        let mut f = Figure::new(&title, "v_x (m/s)", "z - z_ref (m)");
        let pts = self
            .bins
            .iter()
            .map(|b| (b.mean, b.center - self.z_ref_m))
            .collect();
        f.push("", pts, Mark::LineAndMarkers);
        f
    }
}
