//! Recall@1 against the time window (the paper's Table II as a figure).

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::render::{plot_err, render, text, Figure, Plot};

/// One method's Recall@1 per window: (window ms, mean, sample std or NaN).
#[derive(Debug, Clone)]
pub struct WindowSeries {
    /// Legend text.
    pub label: String,
    /// Points in increasing window.
    pub points: Vec<(f64, f64, f64)>,
}

struct WindowPlot<'a> {
    title: &'a str,
    series: &'a [WindowSeries],
}

impl Plot for WindowPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 640)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let windows = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .filter(|w| *w > 0.0);
        let (lo, hi) = windows.fold((f64::INFINITY, 0f64), |(lo, hi), w| (lo.min(w), hi.max(w)));
        let (lo, hi) = if lo.is_finite() {
            (lo / 1.5, hi * 1.5)
        } else {
            (1.0, 1000.0)
        };
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, text(22))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(60)
            .build_cartesian_2d((lo..hi).log_scale(), 0f64..1.05f64)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_labels(0)
            .x_desc("time window (ms, log scale)")
            .y_desc("Recall@1 (mean ± std over repeats)")
            .label_style(text(15))
            .axis_desc_style(text(17))
            .draw()
            .map_err(plot_err)?;
        // Tick labels at the windows themselves (a log axis over one decade has no round
        // numbers to label).
        let mut ticks: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.0))
            .filter(|w| *w > 0.0)
            .collect();
        ticks.sort_by(f64::total_cmp);
        ticks.dedup();
        let (ox, oy) = root.get_base_pixel();
        for w in &ticks {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(*w, 0.0), (*w, 1.05)],
                    BLACK.mix(0.15),
                )))
                .map_err(plot_err)?;
            let (px, py) = chart.backend_coord(&(*w, 0.0));
            let style = text(14).pos(Pos::new(HPos::Center, VPos::Top));
            root.draw(&Text::new(format!("{w}"), (px - ox, py - oy + 6), style))
                .map_err(plot_err)?;
        }
        for (i, s) in self.series.iter().enumerate() {
            let c = super::color(i);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(|p| p.0 > 0.0 && p.1.is_finite())
                .map(|p| (p.0, p.1))
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(plot_err)?
                .label(s.label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 4, c.filled())))
                .map_err(plot_err)?;
            let bars = s
                .points
                .iter()
                .filter(|p| p.0 > 0.0 && p.1.is_finite() && p.2.is_finite());
            chart
                .draw_series(bars.map(|p| {
                    PathElement::new(vec![(p.0, p.1 - p.2), (p.0, p.1 + p.2)], c.stroke_width(1))
                }))
                .map_err(plot_err)?;
        }
        if !self.series.is_empty() {
            chart
                .configure_series_labels()
                .label_font(text(14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

/// Recall@1 against window for each series.
pub fn recall_vs_window_figure(title: &str, series: &[WindowSeries]) -> Result<Figure, String> {
    render(&WindowPlot { title, series })
}
