//! A pixel canvas (RGB, 8 bits per channel) with lines, discs, rectangles
//! and bitmap text, saved as PNG. No anti-aliasing: a line is the
//! Bresenham line swept by a square pen.

use super::font::{for_each_pixel, text_width, CELL_H};
use super::{align_offset, png, Rgb, Surface, TextStyle};

/// An RGB image, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    /// A `width` x `height` canvas filled with `background`.
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        let rgb = [background.0, background.1, background.2].repeat(width * height);
        Canvas { width, height, rgb }
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The pixels, 3 bytes each, rows top to bottom.
    pub fn pixels(&self) -> &[u8] {
        &self.rgb
    }

    /// The colour at (`x`, `y`), `None` outside the canvas.
    pub fn get(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.width && y < self.height).then(|| {
            let k = 3 * (y * self.width + x);
            Rgb(self.rgb[k], self.rgb[k + 1], self.rgb[k + 2])
        })
    }

    /// Sets one pixel; pixels outside the canvas are ignored.
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let k = 3 * (y as usize * self.width + x as usize);
            self.rgb[k..k + 3].copy_from_slice(&[c.0, c.1, c.2]);
        }
    }

    fn pen(&mut self, x: i64, y: i64, size: i64, c: Rgb) {
        let lo = -(size - 1) / 2;
        for dy in lo..lo + size {
            for dx in lo..lo + size {
                self.set(x + dx, y + dy, c);
            }
        }
    }

    /// The canvas as a PNG file.
    pub fn png(&self) -> Result<Vec<u8>, String> {
        png::encode_rgb(self.width as u32, self.height as u32, &self.rgb)
    }
}

/// Nearest pixel, clamped far outside any canvas so that the line loop
/// stays bounded for absurd coordinates.
fn pixel(v: f64) -> i64 {
    v.round().clamp(-1e6, 1e6) as i64
}

impl Surface for Canvas {
    fn line(&mut self, from: (f64, f64), to: (f64, f64), color: Rgb, width: f64) {
        if !(from.0.is_finite() && from.1.is_finite() && to.0.is_finite() && to.1.is_finite()) {
            return;
        }
        let size = pixel(width).max(1);
        let (mut x, mut y) = (pixel(from.0), pixel(from.1));
        let (x1, y1) = (pixel(to.0), pixel(to.1));
        let (dx, dy) = ((x1 - x).abs(), -(y1 - y).abs());
        let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
        let mut err = dx + dy;
        loop {
            self.pen(x, y, size, color);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    fn marker(&mut self, at: (f64, f64), radius: f64, color: Rgb) {
        if !(at.0.is_finite() && at.1.is_finite()) {
            return;
        }
        let r = radius.clamp(0.0, 1e3);
        let (cx, cy) = (pixel(at.0), pixel(at.1));
        let ri = r.ceil() as i64;
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r {
                    self.set(cx + dx, cy + dy, color);
                }
            }
        }
    }

    fn fill_rect(&mut self, corner: (f64, f64), size: (f64, f64), color: Rgb) {
        let (x0, y0) = (pixel(corner.0), pixel(corner.1));
        let (x1, y1) = (pixel(corner.0 + size.0), pixel(corner.1 + size.1));
        for y in y0.max(0)..y1.min(self.height as i64) {
            for x in x0.max(0)..x1.min(self.width as i64) {
                self.set(x, y, color);
            }
        }
    }

    fn text(&mut self, at: (f64, f64), text: &str, style: &TextStyle) {
        let s = style.scale.max(1);
        let (w, h) = ((text_width(text) * s) as f64, (CELL_H * s) as f64);
        let (dx, dy) = align_offset(style, w, h);
        let (ax, ay) = (pixel(at.0), pixel(at.1));
        let (ox, oy) = (pixel(dx), pixel(dy));
        for_each_pixel(text, |c, r| {
            for j in 0..s {
                for i in 0..s {
                    // (u, v): the pixel in the unrotated text box, relative
                    // to the anchor; vertical text turns it by -90 degrees.
                    let u = ox + (c * s + i) as i64;
                    let v = oy + (r * s + j) as i64;
                    if style.vertical {
                        self.set(ax + v, ay - u, style.color);
                    } else {
                        self.set(ax + u, ay + v, style.color);
                    }
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::super::{HAlign, VAlign};
    use super::*;

    const RED: Rgb = Rgb(255, 0, 0);

    fn count(c: &Canvas, color: Rgb) -> usize {
        (0..c.height())
            .flat_map(|y| (0..c.width()).map(move |x| (x, y)))
            .filter(|&(x, y)| c.get(x, y) == Some(color))
            .count()
    }

    #[test]
    fn lines_rectangles_and_markers() {
        let mut c = Canvas::new(20, 10, Rgb::WHITE);
        c.line((2.0, 3.0), (12.0, 3.0), RED, 1.0);
        assert_eq!(count(&c, RED), 11);
        // A diagonal visits one pixel per step of the longer axis.
        let mut d = Canvas::new(20, 10, Rgb::WHITE);
        d.line((0.0, 0.0), (9.0, 9.0), RED, 1.0);
        assert_eq!(count(&d, RED), 10);
        assert_eq!(d.get(5, 5), Some(RED));
        // A 2-pixel pen: two rows (3, 4), one column longer (2..=13).
        let mut e = Canvas::new(20, 10, Rgb::WHITE);
        e.line((2.0, 3.0), (12.0, 3.0), RED, 2.0);
        assert_eq!(count(&e, RED), 24);
        assert_eq!((e.get(13, 4), e.get(1, 3)), (Some(RED), Some(Rgb::WHITE)));
        let mut f = Canvas::new(20, 10, Rgb::WHITE);
        f.fill_rect((-5.0, 8.0), (10.0, 10.0), RED);
        assert_eq!(count(&f, RED), 5 * 2);
        // Disc of radius 1: the centre and its 4 neighbours.
        let mut g = Canvas::new(20, 10, Rgb::WHITE);
        g.marker((5.0, 5.0), 1.0, RED);
        assert_eq!(count(&g, RED), 5);
        g.line((f64::NAN, 0.0), (1.0, 1.0), Rgb::BLACK, 1.0);
        assert_eq!(count(&g, Rgb::BLACK), 0);
    }

    #[test]
    fn text_is_placed_by_its_alignment_and_rotated() {
        let style = TextStyle {
            scale: 2,
            h: HAlign::Start,
            v: VAlign::Top,
            vertical: false,
            color: RED,
        };
        let mut c = Canvas::new(40, 40, Rgb::WHITE);
        c.text((10.0, 5.0), "1", &style);
        // '1' has 10 font pixels, 4 screen pixels each; its top pixel is
        // column 2 of row 0, i.e. x = 10 + 4, y = 5.
        assert_eq!(count(&c, RED), 40);
        assert_eq!(c.get(14, 5), Some(RED));
        assert_eq!(c.get(13, 5), Some(Rgb::WHITE));
        let mut v = Canvas::new(40, 40, Rgb::WHITE);
        v.text(
            (10.0, 30.0),
            "1",
            &TextStyle {
                vertical: true,
                ..style
            },
        );
        // Rotated: the top pixel goes to x = 10 + 0, y = 30 - 4.
        assert_eq!(count(&v, RED), 40);
        assert_eq!(v.get(10, 26), Some(RED));
    }
}
