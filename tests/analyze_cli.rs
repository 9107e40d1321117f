//! `talus analyze` run as a program on H5MD dumps of synthetic particle
//! sets with known answers: a triangular deposit with three flung
//! particles (runout, height, h(x)), a linear shear flow (v_x(z)), an
//! exponentially decaying flow (stop time), figures, and every kind of
//! user mistake (ERROR:, a hint, exit 1, no panic).
#![cfg(feature = "hdf5")]

mod plot_support;

use nalgebra::Matrix3;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Mutex;
use talus::output::h5md::{
    Boundary, ExtraData, ExtraField, Frame, FrameBox, H5mdOptions, H5mdWriter,
};

const DX: f64 = 0.01;
/// Columns of the triangle: the front and the top particle are at 19.5 dx.
const N: usize = 20;

/// Held while a dump is open for writing and while talus runs: a child
/// process spawned while another test thread has an HDF5 file open
/// inherits its descriptor and with it the file's lock, so that the
/// writing thread's own child could not open the file.
static HDF5_FILES: Mutex<()> = Mutex::new(());

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("analyze_cli");
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// One frame to write: time, positions, velocities.
type DumpFrame = (f64, Vec<Vector3<f64>>, Vec<Vector3<f64>>);

/// Writes frames `(time, positions, velocities)` of group `group` as the
/// H5MD file `name` in the test's directory.
fn write_dump(name: &str, group: &str, frames: &[DumpFrame]) -> PathBuf {
    write_dump_dim(name, group, frames, 3)
}

/// As [`write_dump`], with vectors of `dimension` components (2: x, y).
fn write_dump_dim(name: &str, group: &str, frames: &[DumpFrame], dimension: usize) -> PathBuf {
    write_dump_extras(name, group, frames, dimension, &[])
}

/// As [`write_dump_dim`], with the same extra fields in every frame.
fn write_dump_extras(
    name: &str,
    group: &str,
    frames: &[DumpFrame],
    dimension: usize,
    extras: &[ExtraField],
) -> PathBuf {
    let path = dir().join(name);
    let _files = HDF5_FILES.lock().unwrap_or_else(|e| e.into_inner());
    let mut w = H5mdWriter::create(&path, group, H5mdOptions::default()).expect("writer");
    for (k, (time, x, v)) in frames.iter().enumerate() {
        let n = x.len();
        let id: Vec<i64> = (1..=n as i64).collect();
        let species = vec![1u32; n];
        let frame = Frame {
            step: 100 * k as i64,
            time: *time,
            dimension,
            sim_box: FrameBox {
                lo: [-0.05, 0.0, -0.05],
                edges: [1.0, 0.02, 1.0],
                boundary: [
                    Boundary::NonPeriodic,
                    Boundary::Periodic,
                    Boundary::NonPeriodic,
                ],
            },
            id: &id,
            species: &species,
            position: x,
            velocity: Some(v),
            force: None,
            image: None,
            extras,
        };
        w.append_frame(&frame).expect("frame");
    }
    w.close().expect("close");
    path
}

/// The triangle of tests/analysis_rules.rs (two rows across y) and three
/// flung particles: far out on the floor, high above, airborne past the
/// front.
fn triangle() -> Vec<Vector3<f64>> {
    let mut x = Vec::new();
    for i in 0..N {
        for k in 0..N - i {
            for j in 0..2 {
                x.push(Vector3::new(
                    (i as f64 + 0.5) * DX,
                    (j as f64 + 0.5) * DX,
                    (k as f64 + 0.5) * DX,
                ));
            }
        }
    }
    x.push(Vector3::new(0.30, 0.005, 0.005));
    x.push(Vector3::new(0.05, 0.005, 0.70));
    x.push(Vector3::new(0.205, 0.005, 0.08));
    x
}

/// Frame 0: a column (x < 0.1, the triangle's particles moved back);
/// frame 1: the triangle at rest.
/// A 10 x 2 x `layers` lattice of spacing DX, layer by layer from the floor.
fn column(layers: usize) -> Vec<Vector3<f64>> {
    let mut x = Vec::new();
    for k in 0..layers {
        for j in 0..2 {
            for i in 0..10 {
                x.push(Vector3::new(
                    (i as f64 + 0.5) * DX,
                    (j as f64 + 0.5) * DX,
                    (k as f64 + 0.5) * DX,
                ));
            }
        }
    }
    x
}

fn collapse_dump(name: &str) -> PathBuf {
    let end = triangle();
    let start: Vec<Vector3<f64>> = end
        .iter()
        .enumerate()
        .map(|(k, p)| {
            Vector3::new(
                ((k / 2) % 10) as f64 * DX + 0.005,
                p.y,
                ((k / 20) as f64 + 0.5) * DX,
            )
        })
        .collect();
    let still = vec![Vector3::zeros(); end.len()];
    write_dump(
        name,
        "grain",
        &[(0.0, start, still.clone()), (0.75, end, still)],
    )
}

fn talus(args: &[&str]) -> Output {
    let _files = HDF5_FILES.lock().unwrap_or_else(|e| e.into_inner());
    Command::new(env!("CARGO_BIN_EXE_talus"))
        .arg("analyze")
        .args(args)
        .output()
        .expect("run talus")
}

fn ok(args: &[&str]) -> String {
    let out = talus(args);
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{args:?}: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Field `key` of a flat JSON object, as a number.
fn field(json: &str, key: &str) -> f64 {
    let at = json
        .find(&format!("\"{key}\": "))
        .unwrap_or_else(|| panic!("{key} in {json}"))
        + key.len()
        + 4;
    json[at..]
        .split([',', '}'])
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap_or_else(|_| panic!("{key} in {json}"))
}

#[test]
fn deposit_json_text_and_csv() {
    let path = collapse_dump("deposit.h5");
    let p = path.to_str().unwrap();
    // --dx auto: the median nearest-neighbour distance of frame 0 is dx.
    let json = ok(&["deposit", p, "--json"]);
    assert_eq!(json.lines().count(), 1);
    // Valid JSON with the keys users read, in this order.
    let v: serde_json::Value = serde_json::from_str(&json).expect("valid JSON");
    let keys: Vec<&str> = v
        .as_object()
        .expect("object")
        .keys()
        .map(String::as_str)
        .collect();
    assert_eq!(
        keys,
        [
            "runout_m",
            "height_m",
            "time_s",
            "frame",
            "step",
            "particles",
            "ignored",
            "front_m",
            "bin_m",
            "n_min",
            "x_ref_m",
            "z_ref_m",
            "surface_m",
            "extent_runout_m",
            "extent_height_m",
            "file",
            "group"
        ]
    );
    assert_eq!(v["runout_m"], field(&json, "runout_m"));
    // Front and top particles of the triangle: 19.5 dx = 0.195 m; the JSON
    // prints shortest round-trip decimals, so compare to 1e-15.
    assert!((field(&json, "runout_m") - 0.195).abs() < 1e-15, "{json}");
    assert!((field(&json, "height_m") - 0.195).abs() < 1e-15, "{json}");
    assert_eq!(field(&json, "time_s"), 0.75);
    // Without the rule every particle counts: the flung ones at x = 0.30
    // and z = 0.70 set the extent.
    assert_eq!(field(&json, "extent_runout_m"), 0.30);
    assert_eq!(field(&json, "extent_height_m"), 0.70);
    assert_eq!(field(&json, "frame"), 1.0);
    assert_eq!(field(&json, "particles"), (N * (N + 1) + 3) as f64);
    assert_eq!(field(&json, "ignored"), 3.0);
    assert!((field(&json, "bin_m") - DX).abs() < 1e-15);
    // Two rows across y: n_min = max(1, 2 / 2) = 1 (DepositParams::for_dump).
    assert_eq!(field(&json, "n_min"), 1.0);
    // Frame 0, measured from a back wall at x = -0.005: the column's front
    // particle is at 9.5 dx, so the runout is 0.1; its top at 20.5 dx
    // (420 + 3 particles in 10 x 2 columns: 21 full layers, 3 more).
    let j0 = ok(&[
        "deposit", p, "--frame", "0", "--x-ref", "-0.005", "--json", "--dx", "0.01",
    ]);
    assert!((field(&j0, "runout_m") - 0.1).abs() < 1e-15, "{j0}");
    assert!((field(&j0, "height_m") - 0.215).abs() < 1e-15, "{j0}");
    let text = ok(&["deposit", p, "--group", "grain"]);
    assert!(
        text.contains("runout 0.195 m") && text.contains("height 0.195 m"),
        "{text}"
    );
    assert!(text.contains("3 left out"), "{text}");
    let csv = ok(&["deposit", p, "--csv"]);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(
        rows[0],
        "frame,step,time_s,particles,ignored,runout_m,height_m,front_m,extent_runout_m,extent_height_m"
    );
    assert_eq!(
        rows[1].split(',').nth(5).map(|v| v.parse::<f64>().unwrap()),
        Some(0.195)
    );
}

#[test]
fn a_2d_dump_measures_up_along_y() {
    // The triangle in the x-y plane (one row, y up): the same runout and
    // height, 0.195 m; n_min = 1 in 2-D.
    let x: Vec<Vector3<f64>> = triangle()
        .into_iter()
        .filter(|p| p.y < DX)
        .map(|p| Vector3::new(p.x, p.z, 0.0))
        .collect();
    let n = x.len();
    let v = vec![Vector3::zeros(); n];
    let path = write_dump_dim("flat.h5", "all", &[(0.1, x, v)], 2);
    let json = ok(&["deposit", path.to_str().unwrap(), "--json"]);
    assert!((field(&json, "runout_m") - 0.195).abs() < 1e-15, "{json}");
    assert!((field(&json, "height_m") - 0.195).abs() < 1e-15, "{json}");
    assert_eq!(field(&json, "n_min"), 1.0);
    // One row of the triangle (210) and the three flung particles.
    assert_eq!(
        (field(&json, "particles"), field(&json, "ignored")),
        (213.0, 3.0)
    );
}

#[test]
fn profile_csv_and_json_give_the_triangle() {
    let path = collapse_dump("profile.h5");
    let p = path.to_str().unwrap();
    let csv = ok(&["profile", p, "--frame", "0,last", "--csv", "--dx", "0.01"]);
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let last: Vec<&Vec<&str>> = rows.iter().filter(|r| r[0] == "1").collect();
    assert_eq!(last.len(), N);
    for (i, r) in last.iter().enumerate() {
        let (x, h): (f64, f64) = (r[3].parse().unwrap(), r[4].parse().unwrap());
        // h(x_i) = (N - i - 1/2) dx = 0.2 - x_i.
        assert!((x - (i as f64 + 0.5) * DX).abs() < 1e-15);
        assert!((h - (0.2 - x)).abs() < 1e-15, "column {i}: {h}");
        assert_eq!(r[5], (2 * (N - i)).to_string());
    }
    assert_eq!(rows.iter().filter(|r| r[0] == "0").count(), 10);
    let json = ok(&["profile", p, "--json"]);
    assert!(
        json.contains("\"frames\": [{\"runout_m\": 1.95e-1"),
        "{json}"
    );
    assert_eq!(json.matches("\"x_m\"").count(), N);
}

#[test]
fn velocity_profile_of_a_linear_shear() {
    // v_x = 4 z on a 10 x 2 x 25 lattice: each z bin holds one layer, so
    // each mean is 4 z_k exactly.
    let x = column(25);
    let v: Vec<Vector3<f64>> = x
        .iter()
        .map(|p| Vector3::new(4.0 * p.z, 0.0, 0.1))
        .collect();
    let path = write_dump("shear.h5", "all", &[(0.5, x, v)]);
    let p = path.to_str().unwrap();
    let csv = ok(&["velocity", p, "--csv"]);
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 25);
    for (k, r) in rows.iter().enumerate() {
        let z = (k as f64 + 0.5) * DX;
        assert!((r[3] - z).abs() < 1e-15);
        assert!(
            (r[4] - 4.0 * z).abs() <= 1e-15 * 4.0 * z.max(1.0),
            "bin {k}: {}",
            r[4]
        );
        assert_eq!(r[5], 20.0);
    }
    // Bins of 2 dx pair the layers: means 4 (z_2m + z_2m+1) / 2 = 4 (2m + 1) dx.
    let json = ok(&["velocity", p, "--bin", "0.02", "--json"]);
    assert_eq!(json.matches("\"count\": 40").count(), 12);
    assert_eq!(json.matches("\"count\": 20").count(), 1);
    // First bin: 4 (0.005 + 0.015) / 2 = 0.04, to the rounding of a mean.
    assert!((field(&json, "vx_m_s") - 0.04).abs() < 1e-16, "{json}");
    let svg = dir().join("velocity.svg");
    ok(&["velocity", p, "--plot", svg.to_str().unwrap()]);
    let doc = std::fs::read_to_string(&svg).expect("svg");
    let root = roxmltree::Document::parse(&doc).expect("SVG is XML");
    // The axis labels, with their units.
    let texts = plot_support::texts(&root);
    for label in ["v_x (m/s)", "z - z_ref (m)"] {
        assert!(texts.iter().any(|t| t == label), "{label} in {texts:?}");
    }
}

#[test]
fn stress_profile_of_a_hydrostatic_layer() {
    // sigma_zz = -rho g (h - z) with rho g = 15000 Pa/m, h = 0.15 m, on a
    // 10 x 2 x 15 lattice: each z bin holds one layer of 20 particles with
    // the same sigma_zz, so each mean is that value to the rounding of a
    // mean of 20 equal numbers; the other components do not enter.
    let (rho_g, h) = (15000.0, 0.15);
    let x = column(15);
    let stress: Vec<Matrix3<f64>> = x
        .iter()
        .map(|p| {
            let szz = -rho_g * (h - p.z);
            Matrix3::new(0.5 * szz, 0.0, 7.0, 0.0, 0.5 * szz, 0.0, 7.0, 0.0, szz)
        })
        .collect();
    let v = vec![Vector3::zeros(); x.len()];
    let extras = [ExtraField {
        name: "stress",
        unit: "Pa",
        data: ExtraData::Tensor(&stress),
    }];
    let path = write_dump_extras(
        "hydro.h5",
        "grain",
        &[(1.0, x.clone(), v.clone())],
        3,
        &extras,
    );
    let p = path.to_str().unwrap();
    let csv = ok(&["stress", p, "--csv"]);
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("frame,step,time_s,z_m,sigma_zz_pa,count")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 15);
    for (k, r) in rows.iter().enumerate() {
        let z = (k as f64 + 0.5) * DX;
        let want = -rho_g * (h - z);
        assert!((r[3] - z).abs() < 1e-15);
        assert!(
            (r[4] - want).abs() <= 1e-12 * want.abs(),
            "bin {k}: {} vs {want}",
            r[4]
        );
        assert_eq!(r[5], 20.0);
    }
    let json = ok(&["stress", p, "--json"]);
    assert!(json.contains("\"sigma_zz_pa\": "), "{json}");
    // A dump without stresses: the message names the element.
    let bare = write_dump("nostress.h5", "grain", &[(1.0, x, v)]);
    fails(&["stress", bare.to_str().unwrap()], "stress");
}

#[test]
fn stop_time_of_a_decaying_flow() {
    // Every particle moves at v(t) = exp(-t / 0.1) along x (rms = max =
    // v(t)), frames every 0.05 s: v < 0.01 from t > 0.1 ln 100 = 0.4605 s,
    // i.e. frame 10, t = 0.5 s.
    let x: Vec<Vector3<f64>> = (0..50)
        .map(|k| Vector3::new((k % 10) as f64 * DX, 0.005, (k / 10) as f64 * DX))
        .collect();
    let frames: Vec<_> = (0..16)
        .map(|k| {
            let t = 0.05 * k as f64;
            let v = vec![Vector3::new((-t / 0.1).exp(), 0.0, 0.0); x.len()];
            (t, x.clone(), v)
        })
        .collect();
    let path = write_dump("decay.h5", "all", &frames);
    let p = path.to_str().unwrap();
    let json = ok(&["stop", p, "--threshold", "0.01", "--json"]);
    assert!(json.contains("\"stopped\": true"), "{json}");
    assert_eq!(field(&json, "frame"), 10.0);
    assert_eq!(field(&json, "time_s"), 0.5);
    assert_eq!(field(&json, "frames"), 16.0);
    let max = ok(&["stop", p, "--threshold", "0.01", "--speed", "max"]);
    assert!(max.contains("stops at frame 10, t = 0.5 s"), "{max}");
    // Default threshold for rms at dx = 0.01: 0.08 sqrt(9.81 dx) = 0.02506,
    // reached for t > 0.1 ln(1 / 0.02506) = 0.3686 s: frame 8 (t = 0.4).
    let auto = ok(&["stop", p, "--json"]);
    assert_eq!(field(&auto, "frame"), 8.0, "{auto}");
    assert!((field(&auto, "threshold_m_s") - 0.025_056_735_621_385_32).abs() < 1e-15);
    // Never below 1e-6 in 0.75 s: not stopped, exit status still 0.
    let never = ok(&["stop", p, "--threshold", "1e-6", "--json"]);
    assert!(
        never.contains("\"stopped\": false") && never.contains("\"frame\": null"),
        "{never}"
    );
    let csv = ok(&["stop", p, "--threshold", "0.01", "--csv"]);
    assert_eq!(
        csv.lines().nth(11),
        Some("10,1000,5e-1,6.737946999085467e-3,1")
    );
    let png = dir().join("stop.png");
    ok(&[
        "stop",
        p,
        "--threshold",
        "0.01",
        "--plot",
        png.to_str().unwrap(),
    ]);
    let img = plot_support::decode(&std::fs::read(&png).unwrap()).expect("PNG");
    assert_eq!((img.width, img.height), (800, 500));
}

#[test]
fn figures_of_profiles() {
    let path = collapse_dump("figures.h5");
    let p = path.to_str().unwrap();
    let png = dir().join("profile.png");
    let out = ok(&[
        "profile",
        p,
        "--frame",
        "0,1",
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(out.contains("figure written to"), "{out}");
    let img = plot_support::decode(&std::fs::read(&png).unwrap()).expect("PNG");
    assert_eq!((img.width, img.height), (800, 500));
    let svg = dir().join("deposit.svg");
    ok(&["deposit", p, "--json", "--plot", svg.to_str().unwrap()]);
    let doc = std::fs::read_to_string(&svg).unwrap();
    let root = roxmltree::Document::parse(&doc).expect("XML");
    let colour = plot_support::hex(talus::output::plot::PALETTE[0]);
    let lines: Vec<usize> = plot_support::elements(&root, "polyline")
        .filter(|e| e.attribute("stroke") == Some(colour.as_str()))
        .map(|e| plot_support::points(&e).len())
        .collect();
    // The profile, unbroken, and the two-point line of its legend entry.
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0] > 2 && lines[1] == 2, "{lines:?}");
}

/// Runs a failing command: exit 1, a diagnostic on stderr with a hint,
/// nothing on stdout, no panic.
fn fails(args: &[&str], says: &str) {
    let out = talus(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(err.starts_with("ERROR: analyze"), "{args:?}: {err}");
    assert!(err.contains(says), "{args:?}: '{says}' not in {err}");
    assert!(err.contains("hint:"), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn mistakes_are_clear_errors() {
    let path = collapse_dump("mistakes.h5");
    let p = path.to_str().unwrap();
    fails(&["deposit", "no/such/dump.h5"], "no such file");
    fails(
        &["deposit", p, "--group", "grains"],
        "no particle group 'grains'",
    );
    fails(&["deposit", p, "--frame", "2"], "frame 2 is out of range");
    fails(
        &["profile", p, "--frame", "0,7"],
        "expected: a frame from 0 to 1, or last",
    );
    fails(
        &["deposit", p, "--frame", "-1"],
        "bad value '-1' for --frame",
    );
    fails(&["deposit", p, "--bogus"], "unknown option '--bogus'");
    fails(
        &["deposit", p, "--surfce"],
        "hint: did you mean '--surface'? (talus analyze deposit -h",
    );
    fails(
        &["profile", p, "--json", "--csv"],
        "options '--json' and '--csv' cannot be used together",
    );
    fails(&["stop", p, "--csv=yes"], "option '--csv' takes no value");
    fails(
        &["deposit", p, "--threshold", "1"],
        "does not apply to analyze deposit",
    );
    fails(&["deposit", p, "--dx", "0"], "a positive particle spacing");
    fails(
        &["deposit", p, "--plot", "figure.gif"],
        "name it .png or .svg",
    );
    fails(&["deposit", p, "--z-ref", "-0.5"], "reaches the floor");
    fails(&["heights", p], "unknown verb 'heights'");
    fails(&[], "no verb given");
    let text = dir().join("not-hdf5.h5");
    std::fs::write(&text, "not a dump").unwrap();
    fails(&["deposit", text.to_str().unwrap()], "not an HDF5 file");
    fails(&["deposit", dir().to_str().unwrap()], "is a directory");
    // Velocities are needed for v_x(z) and stop: a dump without them.
    let path2 = dir().join("novel.h5");
    let files = HDF5_FILES.lock().unwrap_or_else(|e| e.into_inner());
    let mut w = H5mdWriter::create(&path2, "all", H5mdOptions::default()).unwrap();
    let x = triangle();
    let id: Vec<i64> = (1..=x.len() as i64).collect();
    let species = vec![1u32; x.len()];
    w.append_frame(&Frame {
        step: 0,
        time: 0.0,
        dimension: 3,
        sim_box: FrameBox {
            lo: [0.0; 3],
            edges: [1.0; 3],
            boundary: [Boundary::NonPeriodic; 3],
        },
        id: &id,
        species: &species,
        position: &x,
        velocity: None,
        force: None,
        image: None,
        extras: &[],
    })
    .unwrap();
    w.close().unwrap();
    drop(files);
    fails(&["stop", path2.to_str().unwrap()], "velocity");
}

#[test]
fn help_lists_every_verb() {
    let h = ok(&["-h"]);
    for verb in [
        "deposit", "profile", "velocity", "stress", "stop", "--plot", "--frame",
    ] {
        assert!(h.contains(verb), "{verb}");
    }
    assert!(ok(&["stop", "-h"]).starts_with("talus analyze stop:"));
}
