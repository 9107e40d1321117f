//! The figures of `talus::output::plot` read back by crates that did not
//! draw them (tests/plot_support: `png`, `roxmltree`): the PNG decodes to
//! the figure's size with the series colours at the data points and the
//! black frame where the layout says; the SVG is XML whose polylines map
//! back to the data through the frame drawn in it, with the tick and axis
//! labels as text and decades labelled 10ᵏ.

mod plot_support;

use plot_support::{decode, elements, frame, hex, points, texts};
use talus::output::plot::{Figure, Mark, PALETTE};

/// A deposit-like profile h = 0.2 - x and a second series.
fn figure() -> Figure {
    let mut f = Figure::new("Deposit profile", "x (m)", "h (m)");
    let pts: Vec<(f64, f64)> = (0..20)
        .map(|i| {
            let x = (i as f64 + 0.5) * 0.01;
            (x, 0.2 - x)
        })
        .collect();
    f.push("frame 3, t = 0.5 s", pts, Mark::LineAndMarkers);
    f.push(
        "line",
        vec![(0.0, 0.05), (0.1, 0.15), (0.2, 0.05)],
        Mark::Line,
    );
    f
}

#[test]
fn png_decodes_with_the_data_where_the_layout_puts_it() {
    let f = figure();
    let png = decode(&f.png().expect("png")).expect("valid PNG");
    assert_eq!((png.width, png.height), (800, 500));
    // Lines and markers are drawn in the exact series colours.
    assert!(png.count(PALETTE[0]) > 200, "{}", png.count(PALETTE[0]));
    assert!(png.count(PALETTE[1]) > 200, "{}", png.count(PALETTE[1]));
    let l = f.layout().expect("layout");
    // A data point's pixel carries its series' colour (a marker of radius 3
    // covers it, whatever the rounding to whole pixels).
    let (px, py) = l.to_pixel((0.105, 0.095));
    let c = PALETTE[0];
    assert_eq!(
        png.at(px.round() as usize, py.round() as usize),
        [c.0, c.1, c.2]
    );
    // The frame: black at the middle of its bottom and left edges, white
    // just inside them (grid lines are light grey, not black).
    let mid_x = ((l.left + l.right) / 2.0).round() as usize + 3;
    let mid_y = ((l.top + l.bottom) / 2.0).round() as usize + 3;
    assert_eq!(png.at(mid_x, l.bottom as usize), [0, 0, 0]);
    assert_eq!(png.at(l.left as usize, mid_y), [0, 0, 0]);
    assert_ne!(png.at(mid_x, l.bottom as usize - 4), [0, 0, 0]);
    // Text is antialiased: grey levels between black and white occur.
    let greys = png
        .rgb
        .chunks_exact(3)
        .filter(|p| p[0] == p[1] && p[1] == p[2] && (40..200).contains(&p[0]))
        .count();
    assert!(greys > 100, "{greys}");
}

#[test]
fn svg_is_xml_and_its_polylines_map_to_the_data() {
    let f = figure();
    let doc = f.svg().expect("svg");
    let root = roxmltree::Document::parse(&doc).expect("well-formed XML");
    let svg = root.root_element();
    assert_eq!(svg.tag_name().name(), "svg");
    assert_eq!(
        svg.tag_name().namespace(),
        Some("http://www.w3.org/2000/svg")
    );
    assert_eq!(svg.attribute("width"), Some("800"));
    let (left, right, top, bottom) = frame(&root);
    // The axes show 0 to 0.2 (x) and 0 to 0.2 (y; 0.195 rounds up).
    let l = f.layout().expect("layout");
    assert_eq!((l.x.lo, l.x.hi, l.y.lo, l.y.hi), (0.0, 0.2, 0.0, 0.2));
    for (k, series) in f.series.iter().enumerate() {
        let stroke = hex(PALETTE[k]);
        let line = elements(&root, "polyline")
            .find(|e| e.attribute("stroke") == Some(stroke.as_str()))
            .unwrap_or_else(|| panic!("no polyline in {stroke}"));
        let pts = points(&line);
        assert_eq!(pts.len(), series.points.len());
        for (&(px, py), &(x, y)) in pts.iter().zip(&series.points) {
            // Invert the affine map of the drawn frame; pixels are whole
            // numbers, so a point is within a pixel of its place.
            let dx = (px - left) / (right - left) * 0.2;
            let dy = (bottom - py) / (bottom - top) * 0.2;
            assert!((dx - x).abs() <= 0.2 / (right - left), "x {dx} vs {x}");
            assert!((dy - y).abs() <= 0.2 / (bottom - top), "y {dy} vs {y}");
        }
    }
    let texts = texts(&root);
    for label in [
        "0.00",
        "0.10",
        "0.20",
        "x (m)",
        "h (m)",
        "Deposit profile",
        "frame 3, t = 0.5 s",
        "line",
    ] {
        assert!(texts.iter().any(|t| t == label), "{label} in {texts:?}");
    }
}

#[test]
fn log_ticks_read_powers_of_ten_at_their_decades() {
    let mut f = Figure::new("", "t (s)", "speed (m/s)");
    f.log_y = true;
    f.push("", vec![(0.0, 0.9), (1.0, 0.003), (2.0, 0.0)], Mark::Line);
    let doc = f.svg().expect("svg");
    let root = roxmltree::Document::parse(&doc).expect("XML");
    let (_, _, top, bottom) = frame(&root);
    // 1e-3 .. 1: the tick label 10^-k sits (3 - k) / 3 of the way up.
    for k in 0..=3 {
        let label = talus::output::plot::ticks::power_of_ten(-k);
        let text = elements(&root, "text")
            .find(|e| e.text().map(str::trim) == Some(label.as_str()))
            .unwrap_or_else(|| panic!("no label {label} in {:?}", texts(&root)));
        let y = plot_support::num(&text, "y");
        let want = bottom - f64::from(3 - k) / 3.0 * (bottom - top);
        assert!((y - want).abs() <= 1.0, "{label}: {y} vs {want}");
    }
    // The point at speed 0 is left out: the line has the two others.
    let line = elements(&root, "polyline")
        .find(|e| e.attribute("stroke") == Some(hex(PALETTE[0]).as_str()))
        .expect("series line");
    assert_eq!(points(&line).len(), 2);
    assert!(f.save(std::path::Path::new("figure.txt")).is_err());
}
