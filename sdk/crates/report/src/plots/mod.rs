//! Plots as PNG and SVG, drawn with plotters and an embedded font.
//!
//! Why an embedded font: plotters' default text support needs fontconfig, FreeType and a
//! system font; the report must render the same on a bare CI machine and a laptop. DejaVu
//! Sans (Bitstream Vera licence, which allows bundling it with software; see
//! `fonts/LICENSE-DejaVu.txt`) is compiled in and rasterised with ab_glyph.
//!
//! Every plot renders to memory ([`Figure`]) so the caller writes it atomically, and the
//! host can draw the same plots into a run directory at run time.

mod bars;
mod overlay;
mod pr;
mod render;
mod window;

pub use bars::{summary_figure, SummaryBar};
pub use overlay::{overlay_figure, overlay_raster, raster_png, OverlayRaster, MAX_OVERLAY_SIDE};
pub use pr::{pr_figure, PrCurve};
pub use render::Figure;
pub use window::{recall_vs_window_figure, WindowSeries};

use plotters::style::RGBColor;

/// Series colours (the common ten-colour qualitative palette).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of series `i`.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}
