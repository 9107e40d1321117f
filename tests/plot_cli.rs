//! `talus plot` run as a program on CSV files with known series, its
//! figures read back by the decoders of tests/plot_support (`png`,
//! `roxmltree`): on log-log axes the markers of y = x^2 land at the pixels
//! the decades put them (taken from the plot frame in the SVG itself) and
//! the ticks read 10ᵏ, a missing value breaks the line, `--where` picks
//! rows, the PNG has the requested size and the series colour; every
//! mistake is an `ERROR: plot:` with a hint and exit status 1.

mod plot_support;

use plot_support::{decode, elements, frame, hex, num, points, texts};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use talus::output::plot::PALETTE;

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("plot_cli");
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn file(name: &str, text: &str) -> String {
    let p = dir().join(name);
    std::fs::write(&p, text).expect("write csv");
    p.to_str().expect("utf-8 path").to_string()
}

fn talus(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_talus"))
        .arg("plot")
        .args(args)
        .output()
        .expect("run talus")
}

fn ok(args: &[&str]) {
    let out = talus(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn fails(args: &[&str], says: &str) {
    let out = talus(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(err.starts_with("ERROR: plot: "), "{args:?}: {err}");
    assert!(err.contains(says), "{args:?}: '{says}' not in {err}");
    assert!(
        err.contains("hint: ") && err.contains("talus plot -h"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

fn svg(path: &str) -> String {
    std::fs::read_to_string(path).expect("svg")
}

#[test]
fn log_log_markers_land_on_their_decades() {
    let csv = file(
        "square.csv",
        "set,x,y\nsq,1,1\nsq,2,4\nother,3,1000\nsq,5,25\nsq,10,100\n",
    );
    let out = dir().join("square.svg");
    let out = out.to_str().unwrap();
    ok(&[
        out, "--log-x", "--log-y", "--title", "y = x^2", "--csv", &csv, "--x", "x", "--y", "y",
        "--where", "set=sq", "--mark", "markers", "--label", "x^2",
    ]);
    let doc = svg(out);
    let root = roxmltree::Document::parse(&doc).expect("well-formed XML");
    let (left, right, top, bottom) = frame(&root);
    // x spans the decade 1..10, y the two decades 1..100.
    let colour = hex(PALETTE[0]);
    let discs: Vec<(f64, f64)> = elements(&root, "circle")
        .filter(|e| e.attribute("fill") == Some(colour.as_str()))
        .map(|e| (num(&e, "cx"), num(&e, "cy")))
        .collect();
    // Four data points (the row of set 'other' is filtered out) and the
    // legend's marker.
    assert_eq!(discs.len(), 5, "{discs:?}");
    for (k, x) in [1.0f64, 2.0, 5.0, 10.0].into_iter().enumerate() {
        let px = left + x.log10() * (right - left);
        let py = bottom - (x * x).log10() / 2.0 * (bottom - top);
        let (cx, cy) = discs[k];
        // Pixels are whole numbers.
        assert!((cx - px).abs() <= 1.0, "x = {x}: {cx} vs {px}");
        assert!((cy - py).abs() <= 1.0, "x = {x}: {cy} vs {py}");
    }
    let texts = texts(&root);
    for label in [
        "10⁰", "2×10⁰", "5×10⁰", "10¹", "2×10¹", "5×10¹", "10²", "y = x^2", "x^2",
    ] {
        assert!(texts.iter().any(|t| t == label), "{label} in {texts:?}");
    }
}

#[test]
fn a_missing_value_breaks_the_line_and_columns_carry_over() {
    let a = file("gap.csv", "t,v\n0,1\n1,2\n2,\n3,4\n4,5\n");
    let b = file("flat.csv", "t,v\n0,3\n4,3\n");
    let out = dir().join("gap.svg");
    let out = out.to_str().unwrap();
    // The second series inherits --x t --y v.
    ok(&[out, "--csv", &a, "--x", "t", "--y", "v", "--csv", &b]);
    let doc = svg(out);
    let root = roxmltree::Document::parse(&doc).expect("well-formed XML");
    let lines = |k: usize| -> Vec<Vec<(f64, f64)>> {
        let colour = hex(PALETTE[k]);
        elements(&root, "polyline")
            .filter(|e| e.attribute("stroke") == Some(colour.as_str()))
            .map(|e| points(&e))
            .collect()
    };
    let first = lines(0);
    assert_eq!(first.len(), 2, "{first:?}");
    assert_eq!((first[0].len(), first[1].len()), (2, 2));
    let second = lines(1);
    assert_eq!(second.len(), 1);
    // y = 3 is a horizontal line: both ends on one pixel row.
    assert_eq!(second[0][0].1, second[0][1].1);
}

#[test]
fn png_has_the_requested_size_and_the_series_colour() {
    let csv = file("line.csv", "x,y\n0,0\n1,1\n2,2\n");
    let out = dir().join("line.png");
    let out = out.to_str().unwrap();
    ok(&[
        out, "--size", "640x400", "--csv", &csv, "--x", "x", "--y", "y", "--mark", "both",
    ]);
    let png = decode(&std::fs::read(out).expect("png")).expect("valid PNG");
    assert_eq!((png.width, png.height), (640, 400));
    let inked = png.count(PALETTE[0]);
    assert!(inked > 300, "{inked}");
}

#[test]
fn mistakes_are_clear_errors() {
    let csv = file("bad.csv", "a,b\n1,2\nx,3\n");
    let out = dir().join("bad.svg");
    let out = out.to_str().unwrap();
    fails(
        &[out, "--csv", &csv, "--x", "a", "--y", "c"],
        "its columns are: a, b",
    );
    fails(
        &[out, "--csv", &csv, "--x", "a", "--y", "b"],
        "bad.csv:3: column 'a' holds 'x'",
    );
    let ragged = file("ragged.csv", "a,b\n1,2,3\n");
    fails(
        &[out, "--csv", &ragged, "--x", "a", "--y", "b"],
        "ragged.csv:2: 3 fields",
    );
    fails(
        &[out, "--csv", "/nonexistent/t.csv", "--x", "a", "--y", "b"],
        "cannot read",
    );
    fails(&[out, "--x", "a"], "applies to a series");
    fails(
        &[out, "--titel", "T", "--csv", &csv, "--x", "a", "--y", "b"],
        "hint: did you mean '--title'?",
    );
    fails(&[out, "--log-y=1"], "option '--log-y' takes no value");
    // Quoted fields with commas are read as one field.
    let quoted = file("quoted.csv", "name,x,y\n\"a, b\",1,2\n\"c\",2,3\n");
    ok(&[
        out,
        "--csv",
        &quoted,
        "--x",
        "x",
        "--y",
        "y",
        "--where",
        "name=a, b",
    ]);
    fails(&[out], "no series given");
    let neg = file("neg.csv", "a,b\n-1,2\n0,3\n");
    fails(
        &[out, "--log-x", "--csv", &neg, "--x", "a", "--y", "b"],
        "nothing to plot",
    );
    let txt = dir().join("f.txt");
    fails(
        &[txt.to_str().unwrap(), "--csv", &neg, "--x", "a", "--y", "b"],
        "name it .png or .svg",
    );
    let help = talus(&["-h"]);
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).starts_with("talus plot:"));
}
