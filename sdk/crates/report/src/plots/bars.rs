//! The summary figure: Recall@1 and PR-AUC of every method on every dataset pair, as
//! grouped bars with ± one sample standard deviation over repeats.

use plotters::coord::Shift;
use plotters::prelude::*;

use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::render::{plot_err, render, text, Figure, Plot};

/// One bar pair (Recall@1 and PR-AUC) of one method on one dataset pair.
#[derive(Debug, Clone)]
pub struct SummaryBar {
    /// The x-axis category (dataset and traverse pair).
    pub category: String,
    /// The method (legend entry).
    pub series: String,
    /// Recall@1: mean and sample std (NaN when undefined).
    pub recall_at_1: (f64, f64),
    /// PR-AUC: mean and sample std.
    pub pr_auc: (f64, f64),
}

struct BarsPlot<'a> {
    bars: &'a [SummaryBar],
    categories: Vec<&'a str>,
    series: Vec<&'a str>,
}

impl BarsPlot<'_> {
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        title: &str,
        value: impl Fn(&SummaryBar) -> (f64, f64),
    ) -> Result<(), String> {
        let n_cat = self.categories.len().max(1);
        let mut chart = ChartBuilder::on(area)
            .caption(title, text(20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0f64..n_cat as f64, 0f64..1.05f64)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .label_style(text(14))
            .draw()
            .map_err(plot_err)?;
        // Category names centred under their bar groups (plotters places axis labels at
        // round numbers, not at category centres).
        for (i, name) in self.categories.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
            let (ox, oy) = area.get_base_pixel();
            let style = text(14).pos(Pos::new(HPos::Center, VPos::Top));
            area.draw(&Text::new(name.to_string(), (px - ox, py - oy + 8), style))
                .map_err(plot_err)?;
        }
        let n_series = self.series.len().max(1);
        let width = 0.8 / n_series as f64;
        for (j, name) in self.series.iter().enumerate() {
            let c = super::color(j);
            let mine: Vec<(f64, f64, f64)> = self
                .bars
                .iter()
                .filter(|b| b.series == *name)
                .filter_map(|b| {
                    let i = self.categories.iter().position(|c| *c == b.category)?;
                    let (m, s) = value(b);
                    m.is_finite()
                        .then_some((i as f64 + 0.1 + j as f64 * width, m, s))
                })
                .collect();
            chart
                .draw_series(mine.iter().map(|&(x, m, _)| {
                    Rectangle::new([(x, 0.0), (x + width * 0.92, m)], c.filled())
                }))
                .map_err(plot_err)?;
            let errs = mine.iter().filter(|p| p.2.is_finite());
            chart
                .draw_series(errs.map(|&(x, m, s)| {
                    let cx = x + width * 0.46;
                    PathElement::new(
                        vec![(cx, (m - s).max(0.0)), (cx, m + s)],
                        BLACK.stroke_width(1),
                    )
                }))
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

impl BarsPlot<'_> {
    fn legend_width(&self) -> u32 {
        let longest = self
            .series
            .iter()
            .map(|s| s.chars().count())
            .max()
            .unwrap_or(0);
        (longest as u32 * 8 + 50).clamp(120, 600)
    }

    /// The legend, in its own strip so it never hides a bar.
    fn legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        for (j, name) in self.series.iter().enumerate() {
            let y = 60 + j as i32 * 22;
            let c = super::color(j);
            area.draw(&Rectangle::new([(10, y - 6), (24, y + 6)], c.filled()))
                .map_err(plot_err)?;
            let style = text(13).pos(Pos::new(HPos::Left, VPos::Center));
            area.draw(&Text::new(name.to_string(), (32, y), style))
                .map_err(plot_err)?;
        }
        Ok(())
    }
}

impl Plot for BarsPlot<'_> {
    fn size(&self) -> (u32, u32) {
        let chart_w =
            (200 + self.categories.len() * (40 + 24 * self.series.len())).clamp(700, 3000) as u32;
        let legend_h = 80 + 22 * self.series.len() as u32;
        (chart_w + self.legend_width(), legend_h.max(900))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (w, _) = root.dim_in_pixel();
        let (charts, legend) = root.split_horizontally(w - self.legend_width());
        let panels = charts.split_evenly((2, 1));
        self.panel(&panels[0], "Recall@1 (mean ± std over repeats)", |b| {
            b.recall_at_1
        })?;
        self.panel(&panels[1], "PR-AUC (mean ± std over repeats)", |b| {
            b.pr_auc
        })?;
        self.legend(&legend)
    }
}

/// The summary figure; categories and series appear in the order of `bars`.
pub fn summary_figure(bars: &[SummaryBar]) -> Result<Figure, String> {
    let mut categories: Vec<&str> = Vec::new();
    let mut series: Vec<&str> = Vec::new();
    for b in bars {
        if !categories.contains(&b.category.as_str()) {
            categories.push(&b.category);
        }
        if !series.contains(&b.series.as_str()) {
            series.push(&b.series);
        }
    }
    render(&BarsPlot {
        bars,
        categories,
        series,
    })
}
