//! `talus analyze deposit` and `talus analyze profile`: the deposit rule of
//! [`crate::analysis::deposit`] applied to frames of a dump.

use super::dump::Dump;
use serde_json::{json, Value};

use super::format::{csv_num, text_num, CsvTable};
use super::options::Options;
use super::Report;
use crate::analysis::deposit::{deposit, Column, DepositParams};
use crate::input::diagnostics::Diagnostic;
use crate::output::plot::{Figure, Mark};

/// The deposit of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct DepositReport {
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
    /// Particles of the group in the frame.
    pub particles: usize,
    /// Particles left out of the deposit (flung, airborne, detached).
    pub ignored: usize,
    /// Runout `front - x_ref`.
    pub runout_m: f64,
    /// Final height: the largest free-surface height, `top - z_ref`.
    pub height_m: f64,
    /// Front position (largest x of the main body).
    pub front_m: f64,
    /// Width of the columns of the rule.
    pub bin_m: f64,
    /// Fewest particles of a column of the deposit.
    pub n_min: usize,
    /// Back wall.
    pub x_ref_m: f64,
    /// Floor.
    pub z_ref_m: f64,
    /// Added to the top and front particle coordinates: 0 (to the centres)
    /// or, with `--surface`, half the particle spacing.
    pub surface_m: f64,
    /// The profile h(x) over the main body.
    pub profile: Vec<Column>,
    /// Runout without the rule: the largest x of all particles of the
    /// frame, minus `x_ref` (plus `surface`).
    pub extent_runout_m: f64,
    /// Height without the rule: the largest height of all particles above
    /// `z_ref` (plus `surface`).
    pub extent_height_m: f64,
}

/// Deposits of several frames (`analyze profile`).
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileReport {
    /// One report per requested frame, in the order asked.
    pub frames: Vec<DepositReport>,
}

/// The deposit rule of `o` for `dump`: [`DepositParams::for_dump`] with
/// columns of `--bin` (else the spacing), `--n-min` if given, and with
/// `--surface` half the spacing (`--dx`, else that of frame 0) added to
/// the heights and runouts.
pub fn params(dump: &Dump, o: &Options) -> Result<DepositParams, Diagnostic> {
    let spacing = || dump.spacing(o);
    let bin = match o.bin {
        Some(w) => w,
        None => spacing()?,
    };
    let rows = dump.rows_across(bin)?;
    let p = DepositParams::for_dump(bin, o.x_ref, o.z_ref, rows);
    Ok(DepositParams {
        n_min: o.n_min.unwrap_or(p.n_min),
        surface: if o.surface { 0.5 * spacing()? } else { 0.0 },
        ..p
    })
}

/// Applies the deposit rule `params` to `frame` of `dump`.
pub fn measure(
    dump: &Dump,
    o: &Options,
    frame: usize,
    params: &DepositParams,
) -> Result<DepositReport, Diagnostic> {
    let c = dump.coordinates(frame)?;
    let d = deposit(&c.x, &c.up, params).map_err(|m| o.error(format!("frame {frame}: {m}")))?;
    let largest = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(DepositReport {
        file: dump.path.clone(),
        group: dump.group.clone(),
        frame,
        step: dump.steps[frame],
        time_s: dump.times[frame],
        particles: c.x.len(),
        ignored: d.n_ignored,
        runout_m: d.runout,
        height_m: d.height,
        front_m: d.front,
        bin_m: params.bin_width,
        n_min: params.n_min,
        x_ref_m: o.x_ref,
        z_ref_m: o.z_ref,
        surface_m: params.surface,
        profile: d.profile,
        extent_runout_m: largest(&c.x) + params.surface - o.x_ref,
        extent_height_m: largest(&c.up) + params.surface - o.z_ref,
    })
}

/// `analyze deposit`: the deposit at the selected frame (default last);
/// the column width is `--bin`, else `--dx`, else the spacing of frame 0.
pub fn deposit_report(o: &Options) -> Result<DepositReport, Diagnostic> {
    let dump = Dump::open(o)?;
    let frame = dump.resolve(o.single_frame())?;
    measure(&dump, o, frame, &params(&dump, o)?)
}

/// `analyze profile`: the deposit at every selected frame (default last).
pub fn profile_report(o: &Options) -> Result<ProfileReport, Diagnostic> {
    let dump = Dump::open(o)?;
    let rule = params(&dump, o)?;
    let sels = if o.frames.is_empty() {
        vec![o.single_frame()]
    } else {
        o.frames.clone()
    };
    let frames = sels
        .iter()
        .map(|&s| measure(&dump, o, dump.resolve(s)?, &rule))
        .collect::<Result<_, _>>()?;
    Ok(ProfileReport { frames })
}

impl DepositReport {
    fn header(&self) -> String {
        format!(
            "{} (group {}), frame {}, step {}, t = {} s: {} particles, {} left out as flung or detached",
            self.file,
            self.group,
            self.frame,
            self.step,
            text_num(self.time_s),
            self.particles,
            self.ignored
        )
    }

    /// With `--surface`, the line saying what was added to the particles'
    /// coordinates; empty for the centre rule.
    fn surface_note(&self) -> String {
        if self.surface_m == 0.0 {
            return String::new();
        }
        format!(
            "measured to the particles' surface: {} m (half the spacing) added to the top and front particles\n",
            text_num(self.surface_m)
        )
    }

    /// The JSON object of the measures, to which `json()` adds keys.
    fn json_object(&self) -> Value {
        json!({
            "runout_m": self.runout_m,
            "height_m": self.height_m,
            "time_s": self.time_s,
            "frame": self.frame,
            "step": self.step,
            "particles": self.particles,
            "ignored": self.ignored,
            "front_m": self.front_m,
            "bin_m": self.bin_m,
            "n_min": self.n_min,
            "x_ref_m": self.x_ref_m,
            "z_ref_m": self.z_ref_m,
            "surface_m": self.surface_m,
            "extent_runout_m": self.extent_runout_m,
            "extent_height_m": self.extent_height_m,
        })
    }

    /// [`Self::json_object`] with the `extra` keys added at its end.
    fn json_with<const N: usize>(&self, extra: [(&str, Value); N]) -> Value {
        let mut v = self.json_object();
        if let Some(m) = v.as_object_mut() {
            m.extend(extra.map(|(k, x)| (k.to_string(), x)));
        }
        v
    }

    fn profile_json(&self) -> Value {
        self.profile
            .iter()
            .map(|c| json!({"x_m": c.x, "h_m": c.height, "count": c.count}))
            .collect()
    }

    fn profile_points(&self) -> Vec<(f64, f64)> {
        self.profile
            .iter()
            .map(|c| (c.x, c.height.unwrap_or(f64::NAN)))
            .collect()
    }

    fn label(&self) -> String {
        format!("frame {}, t = {} s", self.frame, text_num(self.time_s))
    }
}

fn profile_figure(frames: &[DepositReport]) -> Figure {
    let title = match frames {
        [one] => format!(
            "Deposit profile: runout {} m, height {} m",
            text_num(one.runout_m),
            text_num(one.height_m)
        ),
        _ => "Deposit profiles".to_string(),
    };
    let mut f = Figure::new(&title, "x - x_ref (m)", "h (m)");
    for r in frames {
        let pts = r
            .profile_points()
            .into_iter()
            .map(|(x, h)| (x - r.x_ref_m, h))
            .collect();
        f.push(&r.label(), pts, Mark::LineAndMarkers);
    }
    f
}

impl Report for DepositReport {
    fn text(&self) -> String {
        format!(
            "{}\nrunout {} m (front at x = {} m, back wall x_ref = {} m)\nheight {} m (floor z_ref = {} m)\n{}\
             without the rule (every particle): runout {} m, height {} m\n",
            self.header(),
            text_num(self.runout_m),
            text_num(self.front_m),
            text_num(self.x_ref_m),
            text_num(self.height_m),
            text_num(self.z_ref_m),
            self.surface_note(),
            text_num(self.extent_runout_m),
            text_num(self.extent_height_m)
        )
    }

    fn csv(&self) -> CsvTable {
        let mut t = CsvTable::new(&[
            "frame",
            "step",
            "time_s",
            "particles",
            "ignored",
            "runout_m",
            "height_m",
            "front_m",
            "extent_runout_m",
            "extent_height_m",
        ]);
        t.push(vec![
            self.frame.to_string(),
            self.step.to_string(),
            csv_num(self.time_s),
            self.particles.to_string(),
            self.ignored.to_string(),
            csv_num(self.runout_m),
            csv_num(self.height_m),
            csv_num(self.front_m),
            csv_num(self.extent_runout_m),
            csv_num(self.extent_height_m),
        ]);
        t
    }

    fn json(&self) -> Value {
        self.json_with([("file", json!(self.file)), ("group", json!(self.group))])
    }

    fn figure(&self) -> Figure {
        profile_figure(std::slice::from_ref(self))
    }
}

impl Report for ProfileReport {
    fn text(&self) -> String {
        let mut out = String::new();
        for r in &self.frames {
            out.push_str(&format!(
                "{}\nrunout {} m, height {} m, columns of {} m\n  x_m        h_m        count\n",
                r.header(),
                text_num(r.runout_m),
                text_num(r.height_m),
                text_num(r.bin_m)
            ));
            for c in &r.profile {
                let h = c.height.map_or("-".to_string(), text_num);
                out.push_str(&format!("  {:<10} {:<10} {}\n", text_num(c.x), h, c.count));
            }
        }
        out
    }

    fn csv(&self) -> CsvTable {
        let mut t = CsvTable::new(&["frame", "step", "time_s", "x_m", "h_m", "count"]);
        for r in &self.frames {
            for c in &r.profile {
                let h = c.height.unwrap_or(f64::NAN);
                t.push_bin(r.frame, r.step, r.time_s, (c.x, h), c.count);
            }
        }
        t
    }

    fn json(&self) -> Value {
        let first = self.frames.first();
        let frames: Vec<Value> = self
            .frames
            .iter()
            .map(|r| r.json_with([("profile", r.profile_json())]))
            .collect();
        json!({
            "file": first.map_or("", |r| &r.file),
            "group": first.map_or("", |r| &r.group),
            "bin_m": first.map_or(f64::NAN, |r| r.bin_m),
            "frames": frames,
        })
    }

    fn figure(&self) -> Figure {
        profile_figure(&self.frames)
    }
}
