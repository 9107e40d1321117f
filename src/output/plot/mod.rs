//! Figures of `talus analyze --plot` and `talus plot`: line and marker
//! charts ([`figure`]) with axes of nice ticks or whole decades
//! ([`ticks`]), drawn by the `plotters` crate ([`render`]) as SVG or as a
//! PNG (plotters' RGB bitmap, encoded by the `png` crate), the text set in
//! the embedded DejaVu Sans ([`font`]). docs/analysis.md ("Figures") and
//! docs/plot.md describe them.

pub mod figure;
pub mod font;
pub mod render;
pub mod ticks;

pub use figure::{Figure, Layout, Mark, Series, PALETTE};
