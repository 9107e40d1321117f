//! When a flow stops: the first frame after which a speed of the frame (the
//! largest or the rms particle speed) stays below a threshold
//! (docs/analysis.md, "Stop time").

use nalgebra::Vector3;

/// Fraction of sqrt(g dx) used as the default stop speed.
pub const STOP_FRACTION: f64 = 0.01;

/// Default stop speed `STOP_FRACTION * sqrt(g dx)`: a particle at that
/// speed needs `100 sqrt(dx / g)` to move one spacing dx (about 3 s for
/// dx = 1 cm).
pub fn default_stop_speed(dx: f64, g: f64) -> f64 {
    STOP_FRACTION * (g * dx).sqrt()
}

/// Fraction of sqrt(g dx) used as the default stop speed of the rms
/// speed: the rule of the paper inputs (inputs/paper/README.md), just
/// above the creep of a deposit at rest (about 0.025 m/s at dx = 1 cm).
pub const RMS_STOP_FRACTION: f64 = 0.08;

/// Default stop speed of the rms speed, `RMS_STOP_FRACTION * sqrt(g dx)`.
pub fn default_rms_stop_speed(dx: f64, g: f64) -> f64 {
    RMS_STOP_FRACTION * (g * dx).sqrt()
}

/// Root mean square of |v| over a set of velocities (0 for none); a few
/// flung particles move it far less than the largest speed.
pub fn rms_speed(v: &[Vector3<f64>]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    (v.iter().map(|vi| vi.norm_squared()).sum::<f64>() / v.len() as f64).sqrt()
}

/// The speeds |v|, in increasing order, without the fastest
/// `floor(trim n)` of the `n` particles (`trim` in [0, 1)): flung
/// particles, which the deposit rule also leaves out, then do not keep a
/// deposit "moving". NaN speeds sort last, so they are dropped first.
pub fn trimmed_speeds(v: &[Vector3<f64>], trim: f64) -> Vec<f64> {
    let mut s: Vec<f64> = v.iter().map(|vi| vi.norm()).collect();
    s.sort_by(f64::total_cmp);
    let drop = (trim.clamp(0.0, 1.0) * s.len() as f64).floor() as usize;
    s.truncate(s.len() - drop.min(s.len()));
    s
}

/// Root mean square of a list of speeds (0 for none).
pub fn rms(speeds: &[f64]) -> f64 {
    if speeds.is_empty() {
        return 0.0;
    }
    (speeds.iter().map(|s| s * s).sum::<f64>() / speeds.len() as f64).sqrt()
}

/// Largest |v| of a set of velocities (0 for none).
pub fn max_speed(v: &[Vector3<f64>]) -> f64 {
    v.iter().map(|vi| vi.norm()).fold(0.0, f64::max)
}

/// The frame at which the flow stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Index of the frame.
    pub frame: usize,
    /// Time of that frame.
    pub time: f64,
}

/// First frame `k` such that `speeds[j] < threshold` for every `j >= k`,
/// or `None` if the last frame is still at or above the threshold.
/// `speeds[k]` is a speed of frame `k` ([`max_speed`] or [`rms_speed`]).
pub fn stop_time(times: &[f64], speeds: &[f64], threshold: f64) -> Result<Option<Stop>, String> {
    if times.len() != speeds.len() {
        return Err(format!("{} times for {} speeds", times.len(), speeds.len()));
    }
    if !(threshold.is_finite() && threshold > 0.0) {
        return Err(format!(
            "stop speed must be positive and finite, got {threshold}"
        ));
    }
    if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) {
        return Err("frame times must be finite and non-decreasing".to_string());
    }
    // A NaN speed is not below the threshold, so it counts as moving.
    let quiet = |s: &f64| *s < threshold;
    let moving = speeds.iter().rposition(|s| !quiet(s));
    let frame = match moving {
        Some(k) if k + 1 == speeds.len() => return Ok(None),
        Some(k) => k + 1,
        None if speeds.is_empty() => return Ok(None),
        None => 0,
    };
    Ok(Some(Stop {
        frame,
        time: times[frame],
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stop_is_the_first_frame_of_the_final_quiet_run() {
        let times = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        // Quiet at frame 2, moving again at frame 3 (a late avalanche),
        // quiet from frame 4 on.
        let speeds = [1.0, 0.5, 0.001, 0.2, 0.004, 0.002, 0.0];
        let stop = stop_time(&times, &speeds, 0.005).expect("valid");
        assert_eq!(
            stop,
            Some(Stop {
                frame: 4,
                time: 0.4
            })
        );
        // A lower threshold: frame 4 (0.004) now counts as moving.
        assert_eq!(
            stop_time(&times, &speeds, 0.003).expect("valid"),
            Some(Stop {
                frame: 5,
                time: 0.5
            })
        );
        // Still moving at the end: no stop time.
        let late = [1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.1];
        assert_eq!(stop_time(&times, &late, 0.005).expect("valid"), None);
        // Never moved above the threshold: stopped from the first frame.
        assert_eq!(
            stop_time(&times, &speeds, 2.0).expect("valid"),
            Some(Stop {
                frame: 0,
                time: 0.0
            })
        );
        assert_eq!(stop_time(&[], &[], 1.0).expect("valid"), None);
    }

    #[test]
    fn speeds_defaults_and_errors() {
        let v = [Vector3::new(3.0, 4.0, 0.0), Vector3::new(0.0, 0.0, -6.0)];
        assert_eq!(max_speed(&v), 6.0);
        assert_eq!(max_speed(&[]), 0.0);
        // sqrt((25 + 36) / 2)
        assert_eq!(rms_speed(&v), 30.5f64.sqrt());
        assert_eq!(rms_speed(&[]), 0.0);
        // 20 particles at 0.01 and 1 flung at 5 m/s: trimming 5 % drops
        // floor(1.05) = 1 particle, the flung one.
        let mut w = vec![Vector3::new(0.0, 0.01, 0.0); 20];
        w.push(Vector3::new(3.0, 0.0, 4.0));
        let kept = trimmed_speeds(&w, 0.05);
        assert_eq!(kept.len(), 20);
        assert_eq!(rms(&kept), 0.01);
        assert_eq!(trimmed_speeds(&w, 0.0).len(), 21);
        assert!((rms(&trimmed_speeds(&w, 0.0)) - rms_speed(&w)).abs() < 1e-16);
        assert!(trimmed_speeds(&w, 1.0).is_empty());
        assert!((default_rms_stop_speed(0.01, 9.81) - 0.025_056_735_621_385_32).abs() < 1e-16);
        // 0.01 sqrt(9.81 * 0.01) = 0.01 * 0.31320919...
        assert!((default_stop_speed(0.01, 9.81) - 0.003_132_091_952_673_165).abs() < 1e-17);
        assert!(stop_time(&[0.0], &[], 1.0).is_err());
        assert!(stop_time(&[0.0], &[1.0], 0.0).is_err());
        assert!(stop_time(&[1.0, 0.0], &[1.0, 1.0], 1.0).is_err());
        // A NaN speed counts as moving.
        assert_eq!(
            stop_time(&[0.0, 1.0], &[0.0, f64::NAN], 1.0).expect("valid"),
            None
        );
    }
}
