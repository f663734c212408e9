//! The score matrix with its matches: true positives green, false positives red, missed
//! ground-truth cells blue, over the matrix itself in grey.
//!
//! Definitions (as in the original's latest overlay): the prediction of a query column is
//! its best-scoring reference row (lowest distance or highest similarity; NaN ignored; the
//! first row wins ties). TP: the predicted cell is a ground-truth match; FP: it is not;
//! FN: every ground-truth cell that is not a predicted cell. The grey background is the
//! matrix stretched between its 1st and 99th percentiles, drawn so that better scores are
//! brighter whatever the matrix kind.
//!
//! Large matrices are decimated to at most [`MAX_OVERLAY_SIDE`] pixels per side: a pixel
//! shows the mean score of its block, and the strongest mark in the block (TP over FP over
//! FN), so no match disappears. Predictions are always taken at full resolution. Rows are
//! drawn bottom-up (reference 0 at the bottom) to match the y axis.

use plotters::coord::Shift;
use plotters::prelude::*;

use eventlab_core::{MatrixKind, ScoreMatrix};

use super::render::{base64, encode_png, plot_err, render_png, render_svg, text, Figure, Plot};

/// The largest overlay side in pixels.
pub const MAX_OVERLAY_SIDE: usize = 2000;

const TP: [u8; 3] = [0, 190, 0];
const FP: [u8; 3] = [230, 0, 0];
const FN: [u8; 3] = [0, 90, 255];

/// The decimated overlay image and its match counts.
#[derive(Debug, Clone, PartialEq)]
pub struct OverlayRaster {
    /// Image width (query axis), pixels.
    pub width: usize,
    /// Image height (reference axis), pixels.
    pub height: usize,
    /// RGB pixels, row-major, top row = highest reference block.
    pub rgb: Vec<u8>,
    /// Queries whose best row is a match.
    pub true_positives: usize,
    /// Queries whose best row is not a match.
    pub false_positives: usize,
    /// Ground-truth cells that are not predictions.
    pub false_negatives: usize,
}

/// Computes the overlay of `matrix` and its ground truth `truth` (row-major, same shape).
///
/// # Errors
/// When `truth` or the matrix's data do not have the matrix's shape, or it is empty.
pub fn overlay_raster(matrix: &ScoreMatrix, truth: &[bool]) -> Result<OverlayRaster, String> {
    let (nr, nq) = (matrix.n_ref, matrix.n_query);
    if nr == 0 || nq == 0 {
        return Err("the matrix is empty".into());
    }
    if matrix.data.len() != nr * nq {
        return Err(format!(
            "the matrix holds {} scores but claims to be {nr}x{nq}",
            matrix.data.len()
        ));
    }
    if truth.len() != nr * nq {
        return Err(format!(
            "the ground truth has {} cells but the matrix is {nr}x{nq}",
            truth.len()
        ));
    }
    let fr = nr.div_ceil(MAX_OVERLAY_SIDE);
    let fq = nq.div_ceil(MAX_OVERLAY_SIDE);
    let (h, w) = (nr.div_ceil(fr), nq.div_ceil(fq));
    let block_of_col: Vec<usize> = (0..nq).map(|q| q / fq).collect();
    let mut sum = vec![0f64; h * w];
    let mut count = vec![0u32; h * w];
    let mut mark = vec![0u8; h * w]; // 0 none, 1 FN, 2 FP, 3 TP
                                     // One pass: block means, ground-truth marks, and the full-resolution best row of each
                                     // query column (first row wins ties; NaN never wins).
    let mut best: Vec<Option<usize>> = vec![None; nq];
    let mut best_v = vec![f32::NAN; nq];
    let mut n_true = 0usize;
    for r in 0..nr {
        let base = (r / fr) * w;
        let row = &matrix.data[r * nq..(r + 1) * nq];
        let truth_row = &truth[r * nq..(r + 1) * nq];
        for q in 0..nq {
            let v = row[q];
            let cell = base + block_of_col[q];
            if v.is_finite() {
                sum[cell] += f64::from(v);
                count[cell] += 1;
            }
            if !v.is_nan() && (best[q].is_none() || matrix.kind.better(v, best_v[q])) {
                best[q] = Some(r);
                best_v[q] = v;
            }
            if truth_row[q] {
                n_true += 1;
                mark[cell] = mark[cell].max(1);
            }
        }
    }
    let (mut tp, mut fp) = (0, 0);
    for (q, b) in best.iter().enumerate() {
        let Some(r) = *b else { continue };
        let cell = (r / fr) * w + block_of_col[q];
        if truth[r * nq + q] {
            tp += 1;
            mark[cell] = 3;
        } else {
            fp += 1;
            mark[cell] = mark[cell].max(2);
        }
    }
    let fneg = n_true - tp;
    let means: Vec<f64> = sum
        .iter()
        .zip(&count)
        .map(|(s, &c)| if c > 0 { s / f64::from(c) } else { f64::NAN })
        .collect();
    let (lo, hi) = percentiles(&means);
    let mut rgb = vec![0u8; h * w * 3];
    for br in 0..h {
        // Flip vertically: reference block 0 is the bottom image row.
        let out_row = h - 1 - br;
        for bq in 0..w {
            let i = br * w + bq;
            let px = match mark[i] {
                3 => TP,
                2 => FP,
                1 => FN,
                _ => {
                    let g = grey(means[i], lo, hi, matrix.kind);
                    [g, g, g]
                }
            };
            let o = (out_row * w + bq) * 3;
            rgb[o..o + 3].copy_from_slice(&px);
        }
    }
    Ok(OverlayRaster {
        width: w,
        height: h,
        rgb,
        true_positives: tp,
        false_positives: fp,
        false_negatives: fneg,
    })
}

/// The 1st and 99th percentiles (nearest rank) of the finite values.
fn percentiles(values: &[f64]) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (0.0, 1.0);
    }
    v.sort_by(f64::total_cmp);
    let at = |p: f64| v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
    (at(0.01), at(0.99))
}

fn grey(v: f64, lo: f64, hi: f64, kind: MatrixKind) -> u8 {
    if !v.is_finite() {
        return 0;
    }
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let t = if kind == MatrixKind::Distance {
        1.0 - t
    } else {
        t
    };
    // Keep the background between dark and light grey so the marks stay visible.
    (40.0 + t * 175.0).round() as u8
}

struct OverlayPlot<'a> {
    title: &'a str,
    raster: &'a OverlayRaster,
    n_ref: usize,
    n_query: usize,
    /// Blit the raster (bitmap output). The SVG output leaves it out and embeds the raster
    /// as one compressed PNG instead: plotters' SVG blit writes an uncompressed PNG of the
    /// scaled image, megabytes for a large matrix.
    draw_raster: bool,
    /// Where the plotting area ended up: x, y, width, height in pixels.
    area: std::cell::Cell<(i32, i32, u32, u32)>,
}

const LEFT: u32 = 70;
const BOTTOM: u32 = 50;
const TOP: u32 = 40;
const MARGIN: u32 = 10;

impl Plot for OverlayPlot<'_> {
    fn size(&self) -> (u32, u32) {
        let w = (self.raster.width as u32).max(560);
        let h = (self.raster.height as u32).max(400);
        (w + LEFT + 2 * MARGIN, h + BOTTOM + TOP + MARGIN)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, text(15))
            .margin(MARGIN)
            .x_label_area_size(BOTTOM - MARGIN)
            .y_label_area_size(LEFT)
            .build_cartesian_2d(0f64..self.n_query as f64, 0f64..self.n_ref as f64)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("query place")
            .y_desc("reference place")
            .label_style(text(13))
            .axis_desc_style(text(15))
            .draw()
            .map_err(plot_err)?;
        let (pw, ph) = chart.plotting_area().dim_in_pixel();
        let (px, py) = chart.plotting_area().get_base_pixel();
        self.area.set((px, py, pw, ph));
        if !self.draw_raster {
            return Ok(());
        }
        let scaled = resize_nearest(self.raster, pw as usize, ph as usize);
        let element = BitMapElement::with_owned_buffer((0.0, self.n_ref as f64), (pw, ph), scaled)
            .ok_or("the overlay buffer does not match its size")?;
        chart
            .draw_series(std::iter::once(element))
            .map_err(plot_err)?;
        Ok(())
    }
}

fn resize_nearest(r: &OverlayRaster, w: usize, h: usize) -> Vec<u8> {
    let mut out = vec![255u8; w * h * 3];
    if r.width == 0 || r.height == 0 {
        return out;
    }
    for y in 0..h {
        let sy = (y * r.height / h.max(1)).min(r.height - 1);
        for x in 0..w {
            let sx = (x * r.width / w.max(1)).min(r.width - 1);
            let s = (sy * r.width + sx) * 3;
            let o = (y * w + x) * 3;
            out[o..o + 3].copy_from_slice(&r.rgb[s..s + 3]);
        }
    }
    out
}

/// The overlay figure (axes, title and the decimated image) as PNG and SVG.
pub fn overlay_figure(
    title: &str,
    matrix: &ScoreMatrix,
    truth: &[bool],
) -> Result<(Figure, OverlayRaster), String> {
    let raster = overlay_raster(matrix, truth)?;
    let mut plot = OverlayPlot {
        title,
        raster: &raster,
        n_ref: matrix.n_ref,
        n_query: matrix.n_query,
        draw_raster: true,
        area: std::cell::Cell::new((0, 0, 0, 0)),
    };
    let (width, height) = plot.size();
    let png = render_png(&plot)?;
    plot.draw_raster = false;
    let svg = render_svg(&plot)?;
    let (x, y, w, h) = plot.area.get();
    let image = format!(
        "<image x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" preserveAspectRatio=\"none\" \
         style=\"image-rendering:pixelated\" href=\"data:image/png;base64,{}\"/>\n",
        base64(&raster_png(&raster)?)
    );
    let svg = match svg.rfind("</svg>") {
        Some(end) => format!("{}{image}{}", &svg[..end], &svg[end..]),
        None => return Err("the SVG backend wrote no closing tag".into()),
    };
    Ok((
        Figure {
            width,
            height,
            png,
            svg,
        },
        raster,
    ))
}

/// The bare decimated image as PNG bytes (no axes), for quick looks and tests.
pub fn raster_png(raster: &OverlayRaster) -> Result<Vec<u8>, String> {
    encode_png(raster.width as u32, raster.height as u32, &raster.rgb)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_follow_the_definitions() {
        // 3 refs x 2 queries, distance. Column 0 best = row 0 (0.1), GT at rows 0 and 1 ->
        // TP at (0,0), FN at (1,0). Column 1 best = row 2 (0.05), GT at row 0 -> FP (2,1),
        // FN (0,1).
        let m = ScoreMatrix::new(
            3,
            2,
            vec![0.1, 0.9, 0.2, 0.5, 0.7, 0.05],
            MatrixKind::Distance,
        );
        let gt = [true, true, true, false, false, false];
        let r = overlay_raster(&m, &gt).unwrap();
        assert_eq!((r.width, r.height), (2, 3));
        assert_eq!(
            (r.true_positives, r.false_positives, r.false_negatives),
            (1, 1, 2)
        );
        let px = |row_from_bottom: usize, q: usize| {
            let o = ((r.height - 1 - row_from_bottom) * r.width + q) * 3;
            [r.rgb[o], r.rgb[o + 1], r.rgb[o + 2]]
        };
        assert_eq!(px(0, 0), TP);
        assert_eq!(px(1, 0), FN);
        assert_eq!(px(2, 1), FP);
        assert_eq!(px(0, 1), FN);
        // (2,0) and (1,1) are background grey.
        let g = px(2, 0);
        assert!(g[0] == g[1] && g[1] == g[2]);
        assert!(overlay_raster(&m, &gt[..5]).is_err());
        let png = raster_png(&r).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }

    #[test]
    fn decimation_keeps_every_match_visible() {
        // 4100 x 3 similarity matrix: the best row of each column is a single cell; after
        // decimation (factor 3 on the reference axis) each TP must still show.
        let nr = 4100;
        let mut data = vec![0f32; nr * 3];
        let mut gt = vec![false; nr * 3];
        for (q, r) in [(0usize, 7usize), (1, 2050), (2, 4099)] {
            data[r * 3 + q] = 1.0;
            gt[r * 3 + q] = true;
        }
        let m = ScoreMatrix::new(nr, 3, data, MatrixKind::Similarity);
        let r = overlay_raster(&m, &gt).unwrap();
        assert_eq!((r.width, r.height), (3, nr.div_ceil(3)));
        assert!(r.height <= MAX_OVERLAY_SIDE);
        assert_eq!(r.true_positives, 3);
        let greens = r.rgb.chunks(3).filter(|p| *p == TP).count();
        assert_eq!(greens, 3);
    }
}
