//! Precision-recall curves of several methods on one dataset pair.

use plotters::coord::Shift;
use plotters::prelude::*;

use eventlab_results::PrPoint;

use super::render::{plot_err, render, text, Figure, Plot};

/// One curve: a legend label and its points (in threshold order).
#[derive(Debug, Clone)]
pub struct PrCurve {
    /// Legend text.
    pub label: String,
    /// The points; those with NaN recall or precision are left out.
    pub points: Vec<PrPoint>,
}

struct PrPlot<'a> {
    title: &'a str,
    curves: &'a [PrCurve],
}

impl Plot for PrPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, text(22))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..1.0f64, 0f64..1.05f64)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("recall")
            .y_desc("precision")
            .label_style(text(15))
            .axis_desc_style(text(17))
            .draw()
            .map_err(plot_err)?;
        for (i, curve) in self.curves.iter().enumerate() {
            let c = super::color(i);
            let pts: Vec<(f64, f64)> = curve
                .points
                .iter()
                .filter(|p| p.recall.is_finite() && p.precision.is_finite())
                .map(|p| (p.recall, p.precision))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(plot_err)?
                .label(curve.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        if !self.curves.is_empty() {
            chart
                .configure_series_labels()
                .label_font(text(14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerLeft)
                .draw()
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

/// PR curves of `curves` under `title`.
pub fn pr_figure(title: &str, curves: &[PrCurve]) -> Result<Figure, String> {
    render(&PrPlot { title, curves })
}
