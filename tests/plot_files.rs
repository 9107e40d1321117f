//! The figures of `talus::output::plot` read back by independent decoders
//! (tests/plot_support): the PNG has a valid signature and chunk CRCs and
//! its zlib stream (fixed-Huffman or stored blocks) inflates to exactly the
//! canvas rows; the SVG is
//! well-formed XML whose polyline points map back to the data values.

mod plot_support;

use plot_support::{decode, inflate, parse_xml};
use talus::output::plot::figure::PALETTE;
use talus::output::plot::png;
use talus::output::plot::raster::Canvas;
use talus::output::plot::{Figure, Mark, Rgb};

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
fn png_inflates_to_the_canvas_rows() {
    let f = figure();
    let mut canvas = Canvas::new(f.width, f.height, Rgb::WHITE);
    f.draw(&mut canvas).expect("draw");
    let bytes = canvas.png().expect("png");
    assert_eq!(bytes, f.png().expect("figure png"));
    let png = decode(&bytes).expect("valid PNG");
    assert_eq!((png.width, png.height), (800, 500));
    assert_eq!(png.rgb, canvas.pixels());
    // The figure has ink: black axes and text, the series colours.
    let count = |c: Rgb| {
        png.rgb
            .chunks_exact(3)
            .filter(|p| *p == [c.0, c.1, c.2])
            .count()
    };
    assert!(count(Rgb::BLACK) > 1000, "{}", count(Rgb::BLACK));
    assert!(count(PALETTE[0]) > 200);
    assert!(count(PALETTE[1]) > 200);
    // A data point's pixel carries its series' colour (a marker of radius 3
    // covers it).
    let l = f.layout().expect("layout");
    let (px, py) = l.to_pixel((0.105, 0.095));
    let k = 3 * (py.round() as usize * png.width + px.round() as usize);
    assert_eq!(
        &png.rgb[k..k + 3],
        &[PALETTE[0].0, PALETTE[0].1, PALETTE[0].2]
    );
}

#[test]
fn both_block_kinds_inflate_to_the_data() {
    // 300 x 300 RGB rows are 270,300 bytes: five stored blocks, or one
    // fixed-code block of long matches.
    let mut c = Canvas::new(300, 300, Rgb(10, 20, 30));
    c.set(299, 299, Rgb(1, 2, 3));
    let bytes = c.png().expect("png");
    let png = decode(&bytes).expect("valid PNG");
    assert_eq!(png.rgb, c.pixels());
    assert_eq!(&png.rgb[png.rgb.len() - 3..], &[1, 2, 3]);
    // A uniform image compresses ~ 258 / 2 bytes per 16-bit copy: the
    // whole file is under 3 kB.
    assert!(bytes.len() < 3000, "{}", bytes.len());
    let data: Vec<u8> = (0..200_000u32)
        .map(|k| (k % 251) as u8 ^ (k / 7000) as u8)
        .collect();
    assert_eq!(inflate(&png::zlib_stored(&data)).expect("stored"), data);
    assert_eq!(inflate(&png::zlib(&data)).expect("fixed"), data);
    // Every match length 3..=258 and distances up to the 32 kB window.
    let mut varied = Vec::new();
    for len in 3..=258usize {
        varied.extend((0..len).map(|k| (k * 31 % 256) as u8));
        varied.extend(std::iter::repeat_n((len % 256) as u8, len));
    }
    assert_eq!(inflate(&png::zlib(&varied)).expect("varied"), varied);
}

#[test]
fn svg_is_xml_and_its_polylines_map_to_the_data() {
    let f = figure();
    let doc = f.svg().expect("svg");
    let root = parse_xml(&doc).expect("well-formed XML");
    assert_eq!(root.name, "svg");
    assert_eq!(root.attr("xmlns"), Some("http://www.w3.org/2000/svg"));
    assert_eq!(root.attr("width"), Some("800.000"));
    let l = f.layout().expect("layout");
    let lines: Vec<_> = root
        .walk()
        .into_iter()
        .filter(|e| e.name == "polyline")
        .collect();
    for (k, series) in f.series.iter().enumerate() {
        let stroke = PALETTE[k].hex();
        let line = lines
            .iter()
            .find(|e| e.attr("stroke") == Some(stroke.as_str()))
            .unwrap_or_else(|| panic!("no polyline in {stroke}"));
        let pts: Vec<(f64, f64)> = line
            .attr("points")
            .expect("points")
            .split_whitespace()
            .map(|p| {
                let (a, b) = p.split_once(',').expect("x,y");
                (a.parse().expect("x"), b.parse().expect("y"))
            })
            .collect();
        assert_eq!(pts.len(), series.points.len());
        for (&(px, py), &(x, y)) in pts.iter().zip(&series.points) {
            // Invert the affine map of the plot area; the SVG prints pixels
            // to 1e-3, i.e. data to 5e-4 px times the value per pixel.
            let dx = l.x.lo + (px - l.left) / (l.right - l.left) * (l.x.hi - l.x.lo);
            let dy = l.y.lo + (l.bottom - py) / (l.bottom - l.top) * (l.y.hi - l.y.lo);
            let tol_x = 5.1e-4 * (l.x.hi - l.x.lo) / (l.right - l.left);
            let tol_y = 5.1e-4 * (l.y.hi - l.y.lo) / (l.bottom - l.top);
            assert!((dx - x).abs() <= tol_x, "x {dx} vs {x}");
            assert!((dy - y).abs() <= tol_y, "y {dy} vs {y}");
        }
    }
    // Axis ends: the x axis shows 0 to 0.2, its tick labels are text.
    assert_eq!((l.x.lo, l.x.hi), (0.0, 0.2));
    let texts: Vec<&str> = root
        .walk()
        .into_iter()
        .filter(|e| e.name == "text")
        .map(|e| e.text.as_str())
        .collect();
    for label in [
        "0.00",
        "0.10",
        "0.20",
        "x (m)",
        "h (m)",
        "Deposit profile",
        "frame 3, t = 0.5 s",
    ] {
        assert!(texts.contains(&label), "{label} in {texts:?}");
    }
    assert!(parse_xml("<svg><a></b></svg>").is_err());
    assert!(parse_xml("<svg x=1/>").is_err());
}
