//! Readers for the figures talus writes, built on crates that do not draw
//! them: the `png` decoder and the `roxmltree` XML parser. The plot frame
//! is taken from the SVG itself, so that the data-to-pixel map under test
//! comes from the drawn figure, not from the code that drew it.

#![allow(dead_code)]

use plotters::style::RGBColor;

/// A decoded 8-bit RGB PNG.
pub struct Png {
    pub width: usize,
    pub height: usize,
    /// 3 bytes per pixel, rows top to bottom.
    pub rgb: Vec<u8>,
}

impl Png {
    /// The colour at pixel column `x`, row `y`.
    pub fn at(&self, x: usize, y: usize) -> [u8; 3] {
        let k = 3 * (y * self.width + x);
        [self.rgb[k], self.rgb[k + 1], self.rgb[k + 2]]
    }

    /// How many pixels have exactly colour `c`.
    pub fn count(&self, c: RGBColor) -> usize {
        self.rgb
            .chunks_exact(3)
            .filter(|p| *p == [c.0, c.1, c.2])
            .count()
    }
}

/// Decodes `bytes` as an 8-bit RGB PNG.
pub fn decode(bytes: &[u8]) -> Result<Png, String> {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; reader.output_buffer_size().ok_or("no image size")?];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    if info.color_type != png::ColorType::Rgb || info.bit_depth != png::BitDepth::Eight {
        return Err(format!("{:?} {:?}", info.color_type, info.bit_depth));
    }
    buf.truncate(info.buffer_size());
    Ok(Png {
        width: info.width as usize,
        height: info.height as usize,
        rgb: buf,
    })
}

/// `#RRGGBB`, as plotters writes SVG colours.
pub fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// A number attribute of `e`.
pub fn num(e: &roxmltree::Node, name: &str) -> f64 {
    e.attribute(name)
        .unwrap_or_else(|| panic!("no {name}"))
        .parse()
        .expect("number")
}

/// The points of a `polyline`.
pub fn points(e: &roxmltree::Node) -> Vec<(f64, f64)> {
    e.attribute("points")
        .expect("points")
        .split_whitespace()
        .map(|p| {
            let (a, b) = p.split_once(',').expect("x,y");
            (a.parse().expect("x"), b.parse().expect("y"))
        })
        .collect()
}

/// The elements named `name`.
pub fn elements<'a>(
    doc: &'a roxmltree::Document,
    name: &'a str,
) -> impl Iterator<Item = roxmltree::Node<'a, 'a>> {
    doc.descendants().filter(move |e| e.has_tag_name(name))
}

/// The texts of the figure, trimmed.
pub fn texts(doc: &roxmltree::Document) -> Vec<String> {
    elements(doc, "text")
        .map(|e| e.text().unwrap_or("").trim().to_string())
        .collect()
}

/// The plot area (left, right, top, bottom): the largest unfilled black
/// rectangle.
pub fn frame(doc: &roxmltree::Document) -> (f64, f64, f64, f64) {
    let r = elements(doc, "rect")
        .filter(|e| e.attribute("stroke") == Some("#000000") && e.attribute("fill") == Some("none"))
        .max_by(|a, b| {
            let area = |e: &roxmltree::Node| num(e, "width") * num(e, "height");
            area(a).total_cmp(&area(b))
        })
        .expect("frame rectangle");
    let (x, y) = (num(&r, "x"), num(&r, "y"));
    (x, x + num(&r, "width"), y, y + num(&r, "height"))
}
