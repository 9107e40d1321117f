//! The measures of `talus::analysis` on synthetic particle sets whose
//! answers are known by construction: a triangular deposit (runout, height,
//! h(x)), the same deposit with three flung particles, a linear shear
//! profile v_x(z), an exponentially decaying speed history, and the
//! spacing of a lattice.

use nalgebra::Vector3;
use talus::analysis::{
    deposit, median_nn_distance, rms_speed, stop_time, velocity_profile, DepositParams, Stop,
};

const DX: f64 = 0.01;

/// A right-triangle heap against the back wall x = 0: column i = 0..n at
/// x = (i + 1/2) dx holds n - i particles at z = (k + 1/2) dx, so its top
/// particle is at (n - i - 1/2) dx, the front particle at (n - 1/2) dx and
/// the highest at (n - 1/2) dx. Two rows across y, as in a 3-D dump.
fn triangle(n: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut x, mut z) = (Vec::new(), Vec::new());
    for i in 0..n {
        for k in 0..n - i {
            for _row in 0..2 {
                x.push((i as f64 + 0.5) * DX);
                z.push((k as f64 + 0.5) * DX);
            }
        }
    }
    (x, z)
}

#[test]
fn triangle_deposit_has_the_runout_height_and_profile_of_its_construction() {
    let n = 20;
    let (x, z) = triangle(n);
    let d = deposit(&x, &z, &DepositParams::from_dx(DX, 0.0, 0.0)).expect("deposit");
    // (n - 1/2) dx = 0.195 m for both; the measure returns a particle
    // coordinate, so only the product (i + 0.5) * DX rounds: compare exactly
    // with the same product.
    assert_eq!(d.runout, (n as f64 - 0.5) * DX);
    assert_eq!(d.height, (n as f64 - 0.5) * DX);
    assert!((d.runout - 0.195).abs() < 1e-15);
    assert_eq!(d.profile.len(), n);
    for (i, col) in d.profile.iter().enumerate() {
        assert!((col.x - (i as f64 + 0.5) * DX).abs() < 1e-15, "column {i}");
        // h(x_i) = (n - i - 1/2) dx: the line h = 0.2 - x sampled at the
        // column centres, a 45-degree deposit.
        assert_eq!(
            col.height,
            Some(((n - i - 1) as f64 + 0.5) * DX),
            "column {i}"
        );
        assert!((col.height.unwrap() - (0.2 - col.x)).abs() < 1e-15);
        assert_eq!(col.count, 2 * (n - i));
    }
    assert_eq!((d.n_body, d.n_ignored), (n * (n + 1), 0));
}

#[test]
fn three_flung_particles_are_ignored() {
    let n = 20;
    let (mut x, mut z) = triangle(n);
    let clean = deposit(&x, &z, &DepositParams::from_dx(DX, 0.0, 0.0)).expect("clean");
    // Outliers: one resting on the floor 10 spacings beyond the front, one
    // thrown 0.5 m above the heap, one in the air just past the front.
    for (xi, zi) in [(0.30, 0.005), (0.05, 0.70), (0.205, 0.08)] {
        x.push(xi);
        z.push(zi);
    }
    let d = deposit(&x, &z, &DepositParams::from_dx(DX, 0.0, 0.0)).expect("with outliers");
    assert_eq!(d.runout, clean.runout);
    assert_eq!(d.height, clean.height);
    assert_eq!(d.profile, clean.profile);
    assert_eq!(d.n_ignored, 3);
    // Without the rule the front and top would be the outliers'.
    let naive_front = x.iter().cloned().fold(f64::MIN, f64::max);
    let naive_top = z.iter().cloned().fold(f64::MIN, f64::max);
    assert_eq!((naive_front, naive_top), (0.30, 0.70));
}

#[test]
fn linear_shear_profile_is_binned_back_to_the_line() {
    // v_x = s (z - z0) with four particles per bin, symmetric about the bin
    // centre: each bin mean is s (centre - z0) up to the rounding of a
    // four-term sum (1e-15 relative).
    let (s, z0, dz) = (2.5, -0.03, 0.005);
    let (mut z, mut vx) = (Vec::new(), Vec::new());
    for k in 0..30 {
        let c = z0 + (k as f64 + 0.5) * dz;
        for off in [-0.375, -0.125, 0.125, 0.375] {
            let zi = c + off * dz;
            z.push(zi);
            vx.push(s * (zi - z0));
        }
    }
    let p = velocity_profile(&z, &vx, z0, dz).expect("profile");
    assert_eq!(p.len(), 30);
    for (k, b) in p.iter().enumerate() {
        let c = z0 + (k as f64 + 0.5) * dz;
        assert!((b.center - c).abs() < 1e-15, "bin {k}");
        assert_eq!(b.count, 4);
        let line = s * (c - z0);
        assert!(
            (b.mean - line).abs() <= 1e-14 * line,
            "bin {k}: {} vs {line}",
            b.mean
        );
    }
}

#[test]
fn decaying_flow_stops_at_the_first_frame_below_the_threshold() {
    // v(t) = v0 exp(-t / tau) at frames every 0.05 s: below v_stop for
    // t > tau ln(v0 / v_stop) = 0.1 ln 100 = 0.4605 s, first at t = 0.5 s
    // (frame 10).
    let (v0, tau, v_stop) = (1.0f64, 0.1f64, 0.01);
    let times: Vec<f64> = (0..30).map(|k| 0.05 * k as f64).collect();
    let speeds: Vec<f64> = times.iter().map(|t| v0 * (-t / tau).exp()).collect();
    let t_star = tau * (v0 / v_stop).ln();
    assert!((t_star - 0.460_517).abs() < 1e-6);
    let stop = stop_time(&times, &speeds, v_stop)
        .expect("valid")
        .expect("stops");
    assert_eq!(stop.frame, 10);
    assert_eq!(stop.time, times[10]);
    assert!(times[9] < t_star && t_star < times[10]);
    // A particle flung at frame 20 (one fast particle among 100 at rest
    // moves the rms speed by 1/sqrt(100) of its speed): the rms is then
    // 0.05 > v_stop, so the flow stops again only from frame 21.
    let mut v: Vec<Vector3<f64>> = vec![Vector3::zeros(); 100];
    v[7] = Vector3::new(0.3, 0.0, 0.4);
    assert!((rms_speed(&v) - 0.05).abs() < 1e-16);
    let mut late = speeds.clone();
    late[20] = rms_speed(&v);
    assert_eq!(
        stop_time(&times, &late, v_stop).expect("valid"),
        Some(Stop {
            frame: 21,
            time: times[21]
        })
    );
}

#[test]
fn spacing_of_the_triangle_is_dx() {
    let (x, z) = triangle(12);
    // Rows across y 0.01 apart as well.
    let points: Vec<Vector3<f64>> = x
        .iter()
        .zip(&z)
        .enumerate()
        .map(|(k, (&xi, &zi))| Vector3::new(xi, (k % 2) as f64 * DX, zi))
        .collect();
    let s = median_nn_distance(&points).expect("spacing");
    assert!((s - DX).abs() < 1e-15, "{s}");
}
