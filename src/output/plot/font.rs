//! The typeface of the figures: DejaVu Sans, embedded in the program
//! (assets/fonts/DejaVuSans.ttf; its licence, the Bitstream Vera licence
//! with the DejaVu changes in the public domain, is
//! assets/fonts/LICENSE-DejaVu.txt). plotters draws the PNG text from it
//! through ab_glyph; an SVG names the family `sans-serif` and is set by
//! the viewer's fonts.

use std::sync::OnceLock;

use plotters::style::{register_font, FontStyle};

/// The family name figures ask plotters for.
pub const FAMILY: &str = "sans-serif";

/// The font file.
const DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font with plotters under [`FAMILY`] (once per
/// process); fails only if the embedded file is not a font.
pub fn register() -> Result<(), String> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        register_font(FAMILY, FontStyle::Normal, DEJAVU_SANS)
            .map_err(|_| "the embedded DejaVu Sans font cannot be read".to_string())
    })
    .clone()
}
