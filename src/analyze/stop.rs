//! `talus analyze stop`: the speed history of a dump and the time at which
//! the flow stops ([`crate::analysis::stop::stop_time`]).

use super::dump::Dump;
use serde_json::{json, Value};

use super::format::{csv_num, text_num, CsvTable};
use super::options::{Options, SpeedMeasure};
use super::Report;
use crate::analysis::stop::{
    default_rms_stop_speed, default_stop_speed, rms, stop_time, trimmed_speeds, Stop,
};
use crate::input::diagnostics::Diagnostic;
use crate::output::plot::{Figure, Mark};

/// Gravity of the default stop speeds, m/s^2.
const G: f64 = 9.81;

/// The speed history and the stop.
#[derive(Debug, Clone, PartialEq)]
pub struct StopReport {
    /// Dump file.
    pub file: String,
    /// Particle group.
    pub group: String,
    /// The speed followed.
    pub speed: SpeedMeasure,
    /// Fraction of the fastest particles left out of each frame.
    pub trim: f64,
    /// Stop speed.
    pub threshold_m_s: f64,
    /// Time of every frame.
    pub times_s: Vec<f64>,
    /// Step of every frame.
    pub steps: Vec<i64>,
    /// The speed of every frame.
    pub speeds_m_s: Vec<f64>,
    /// The first frame from which every speed is below the threshold;
    /// `None` while the last frame is still moving.
    pub stop: Option<Stop>,
}

/// The default stop speed of `speed` for spacing `dx`.
pub fn default_threshold(speed: SpeedMeasure, dx: f64) -> f64 {
    match speed {
        SpeedMeasure::Rms => default_rms_stop_speed(dx, G),
        SpeedMeasure::Max => default_stop_speed(dx, G),
    }
}

/// `analyze stop`: the speed of every frame and the stop frame.
pub fn stop_report(o: &Options) -> Result<StopReport, Diagnostic> {
    let dump = Dump::open(o)?;
    let threshold = match o.threshold {
        Some(v) => v,
        None => default_threshold(o.speed, dump.spacing(o)?),
    };
    let measure = |v: &[_]| {
        let kept = trimmed_speeds(v, o.trim);
        match o.speed {
            SpeedMeasure::Rms => rms(&kept),
            SpeedMeasure::Max => kept.last().copied().unwrap_or(0.0),
        }
    };
    let speeds = (0..dump.frames())
        .map(|k| dump.velocities(k).map(|v| measure(&v)))
        .collect::<Result<Vec<f64>, _>>()?;
    let stop = stop_time(&dump.times, &speeds, threshold).map_err(|m| o.error(m))?;
    Ok(StopReport {
        file: dump.path.clone(),
        group: dump.group.clone(),
        speed: o.speed,
        trim: o.trim,
        threshold_m_s: threshold,
        times_s: dump.times.clone(),
        steps: dump.steps.clone(),
        speeds_m_s: speeds,
        stop,
    })
}

impl Report for StopReport {
    fn text(&self) -> String {
        let name = self.speed.name();
        let head = format!(
            "{} (group {}): {} frames, t = {} to {} s\n",
            self.file,
            self.group,
            self.times_s.len(),
            text_num(self.times_s.first().copied().unwrap_or(f64::NAN)),
            text_num(self.times_s.last().copied().unwrap_or(f64::NAN))
        );
        let verdict = match self.stop {
            Some(s) => format!(
                "the flow stops at frame {}, t = {} s: the {name} speed stays below {} m/s from then on\n",
                s.frame,
                text_num(s.time),
                text_num(self.threshold_m_s)
            ),
            None => format!(
                "the flow has not stopped: the {name} speed of the last frame is {} m/s, not below {} m/s\n",
                text_num(self.speeds_m_s.last().copied().unwrap_or(f64::NAN)),
                text_num(self.threshold_m_s)
            ),
        };
        head + &verdict
    }

    fn csv(&self) -> CsvTable {
        let speed = format!("{}_speed_m_s", self.speed.name());
        let mut t = CsvTable::new(&["frame", "step", "time_s", &speed, "stopped"]);
        for (k, (&time, &v)) in self.times_s.iter().zip(&self.speeds_m_s).enumerate() {
            let stopped = self.stop.is_some_and(|s| k >= s.frame);
            t.push(vec![
                k.to_string(),
                self.steps[k].to_string(),
                csv_num(time),
                csv_num(v),
                u8::from(stopped).to_string(),
            ]);
        }
        t
    }

    fn json(&self) -> Value {
        json!({
            "file": self.file,
            "group": self.group,
            "stopped": self.stop.is_some(),
            "frame": self.stop.map(|s| s.frame),
            "time_s": self.stop.map(|s| s.time),
            "speed": self.speed.name(),
            "trim": self.trim,
            "threshold_m_s": self.threshold_m_s,
            "frames": self.times_s.len(),
            "times_s": self.times_s,
            "speeds_m_s": self.speeds_m_s,
        })
    }

    fn figure(&self) -> Figure {
        let title = match self.stop {
            Some(s) => format!("Stopped at t = {} s", text_num(s.time)),
            None => "Not stopped by the last frame".to_string(),
        };
        let y = format!("{} speed (m/s)", self.speed.name());
        let mut f = Figure::new(&title, "t (s)", &y);
        // Speeds decay over decades; frames at rest (speed 0) are not drawn.
        f.log_y = true;
        let pts = self
            .times_s
            .iter()
            .copied()
            .zip(self.speeds_m_s.iter().copied())
            .collect();
        f.push(
            &format!("{} speed", self.speed.name()),
            pts,
            Mark::LineAndMarkers,
        );
        let (t0, t1) = (
            self.times_s.first().copied().unwrap_or(0.0),
            self.times_s.last().copied().unwrap_or(0.0),
        );
        let v = self.threshold_m_s;
        f.push("threshold", vec![(t0, v), (t1, v)], Mark::Line);
        if let Some(s) = self.stop {
            f.push(
                "stop",
                vec![(s.time, self.speeds_m_s[s.frame])],
                Mark::Markers,
            );
        }
        f
    }
}
