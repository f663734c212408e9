//! SeqSLAM (Milford & Wyeth, ICRA 2012): local contrast enhancement and the trajectory
//! (velocity) search, following OpenSeqSLAM's `doContrastEnhancement` and `doFindMatches`
//! (UPSTREAM.md M3 B).
//!
//! Why it exists beside the diagonal filter: the diagonal filter assumes the query moves at
//! exactly the reference's speed. SeqSLAM searches straight trajectories over a range of
//! relative velocities, and first normalises each reference place's distances against its
//! neighbours so that places that are "close to everything" stop winning every match.
//!
//! Conventions (0-based; OpenSeqSLAM is 1-based):
//! - **Contrast enhancement**, window `R`: for row `i`, rows `a = max(0, i - R/2)` to
//!   `b = min(n_ref - 1, i + R/2)` (inclusive, integer `R/2`) give a column-wise mean `μ` and
//!   sample standard deviation `σ` (n-1, MATLAB's `std`); `D̂[i, j] = (D[i, j] - μ_j) / σ_j`.
//!   Where `σ_j = 0` (all values in the window equal) the enhanced value is 0, where MATLAB
//!   would produce NaN or Inf. Finally the global minimum is subtracted, so `min D̂ = 0`.
//! - **Trajectory search**, sequence length `ds` (even): velocities
//!   `v = v_min, v_min + v_step, …, ≤ v_max`. For the query `N` (centre of the query run
//!   `N - ds/2 ..= N + ds/2`) and every start row `s`,
//!   `score(s) = min_v Σ_{t=0}^{ds} D̂[s + ⌊t·v⌋, N - ds/2 + t]`, with rows past the end
//!   counting as +∞ (OpenSeqSLAM's extra row of inf). `⌊t·v⌋` is computed with a 1e-9 guard
//!   so that `v = 1.1` stored as 1.0999… still gives `⌊10·1.1⌋ = 11`. OpenSeqSLAM's velocity
//!   step is `1/ds` (integer moves `v_min·ds : v_max·ds`); with the defaults (ds = 10,
//!   v_step = 0.1) the two coincide.
//! - **Match** of query `N`: `s* = argmin score` (first on ties) and the matched reference
//!   row `s* + ds/2`. **Confidence** = `score(s*) / min score outside rows
//!   s* - Rwindow/2 ..= s* + Rwindow/2`; lower is more confident. It is 1.0 (least confident)
//!   when no row lies outside the window or the denominator is 0.
//! - Queries closer than `ds/2` to either end get no match, as in OpenSeqSLAM.
//!
//! Besides the per-query matches, the search returns its scores as a distance matrix: row
//! `s` (labelled with the reference place of row `s + ds/2`) and column `N`, for the start
//! rows whose slowest trajectory stays inside the matrix, so every entry is finite and the
//! standard metrics apply to it.

use eventlab_core::{MatrixKind, ScoreMatrix};
use rayon::prelude::*;

use crate::error::{check_matrix, MatchingError};

/// Parameters of the SeqSLAM trajectory search (OpenSeqSLAM defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeqSlamParams {
    /// `ds`: the number of query steps a trajectory spans (even, ≥ 2; it covers `ds + 1`
    /// query places).
    pub sequence_length: usize,
    /// Slowest relative velocity (reference places per query place), > 0.
    pub v_min: f64,
    /// Fastest relative velocity, ≥ `v_min`.
    pub v_max: f64,
    /// Step between tried velocities, > 0.
    pub v_step: f64,
    /// `Rwindow`: rows within `±Rwindow/2` of the best start are ignored when looking for
    /// the second best (confidence).
    pub exclusion_window: usize,
}

impl Default for SeqSlamParams {
    fn default() -> Self {
        Self {
            sequence_length: 10,
            v_min: 0.8,
            v_max: 1.2,
            v_step: 0.1,
            exclusion_window: 10,
        }
    }
}

/// One query's SeqSLAM match.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeqSlamMatch {
    /// The query place (the centre of its run).
    pub query_place_id: u32,
    /// The matched reference place (start row + ds/2).
    pub ref_place_id: u32,
    /// The best trajectory's summed enhanced distance.
    pub score: f32,
    /// best / second best outside the exclusion window; lower is more confident.
    pub confidence: f32,
}

/// Output of [`seqslam_search`].
#[derive(Debug, Clone, PartialEq)]
pub struct SeqSlamResult {
    /// Trajectory scores as a distance matrix (see the module docs for its rows and columns).
    pub scores: ScoreMatrix,
    /// One match per query that has a full run.
    pub matches: Vec<SeqSlamMatch>,
}

/// Local contrast enhancement of a distance matrix along the reference axis (window `window`
/// rows, ≥ 2). The output is named `<name>_enhanced` and keeps the place ids.
pub fn contrast_enhance(m: &ScoreMatrix, window: usize) -> Result<ScoreMatrix, MatchingError> {
    check_matrix(m)?;
    require_distance(m, "contrast enhancement")?;
    if window < 2 {
        return Err(MatchingError::InvalidParameter {
            name: "contrast_window",
            value: window.to_string(),
            reason: "the window needs at least 2 rows to have a standard deviation".into(),
        });
    }
    if m.n_ref < 2 {
        return Err(MatchingError::TooSmall {
            name: m.name.clone(),
            n_ref: m.n_ref,
            n_query: m.n_query,
            reason: "contrast enhancement needs at least 2 reference places".into(),
        });
    }
    let (rows, cols) = (m.n_ref, m.n_query);
    let half = window / 2;
    let mut enhanced = vec![0.0f64; rows * cols];
    for i in 0..rows {
        let a = i.saturating_sub(half);
        let b = (i + half).min(rows - 1);
        let n = (b - a + 1) as f64;
        for j in 0..cols {
            let mean = (a..=b)
                .map(|r| f64::from(m.data[r * cols + j]))
                .sum::<f64>()
                / n;
            let var = (a..=b)
                .map(|r| (f64::from(m.data[r * cols + j]) - mean).powi(2))
                .sum::<f64>()
                / (n - 1.0);
            let std = var.sqrt();
            enhanced[i * cols + j] = if std > 0.0 {
                (f64::from(m.data[i * cols + j]) - mean) / std
            } else {
                0.0
            };
        }
    }
    let min = enhanced.iter().copied().fold(f64::INFINITY, f64::min);
    let data = enhanced.iter().map(|v| (v - min) as f32).collect();
    Ok(ScoreMatrix {
        data,
        name: format!("{}_enhanced", m.name),
        ..m.clone()
    })
}

/// SeqSLAM's trajectory search over a (usually contrast-enhanced) distance matrix.
pub fn seqslam_search(
    m: &ScoreMatrix,
    params: &SeqSlamParams,
) -> Result<SeqSlamResult, MatchingError> {
    check_matrix(m)?;
    require_distance(m, "the SeqSLAM trajectory search")?;
    let offsets = trajectory_offsets(params)?;
    let ds = params.sequence_length;
    let half = ds / 2;
    let slowest_end = offsets[0][ds];
    let too_small = |reason: String| MatchingError::TooSmall {
        name: m.name.clone(),
        n_ref: m.n_ref,
        n_query: m.n_query,
        reason,
    };
    if m.n_query < ds + 1 {
        return Err(too_small(format!(
            "a trajectory of sequence_length {ds} spans {} query places",
            ds + 1
        )));
    }
    let first_invalid_start = m.n_ref.saturating_sub(half.max(slowest_end));
    if first_invalid_start == 0 {
        return Err(too_small(format!(
            "a trajectory of sequence_length {ds} at v_min {} spans {} reference places",
            params.v_min,
            slowest_end.max(half) + 1
        )));
    }
    let queries: Vec<usize> = (half..m.n_query - half).collect();
    let per_query: Vec<(Vec<f64>, SeqSlamMatch)> = queries
        .par_iter()
        .map(|&n| {
            let scores = trajectory_scores(m, &offsets, n - half);
            // n_ref >= 1 (checked above), so a best start always exists.
            let best = argmin_first(&scores, |_| true).unwrap_or(0);
            let lo = best.saturating_sub(params.exclusion_window / 2);
            let hi = best + params.exclusion_window / 2;
            let second = argmin_first(&scores, |s| s < lo || s > hi);
            let best_score = scores[best];
            let confidence = match second {
                Some(s2) if scores[s2] != 0.0 => (best_score / scores[s2]) as f32,
                _ => 1.0,
            };
            let matched = SeqSlamMatch {
                query_place_id: m.query_place_ids[n],
                ref_place_id: m.ref_place_ids[(best + half).min(m.n_ref - 1)],
                score: best_score as f32,
                confidence,
            };
            (scores, matched)
        })
        .collect();
    let n_rows = first_invalid_start;
    let n_cols = queries.len();
    let mut data = vec![0.0f32; n_rows * n_cols];
    for (c, (scores, _)) in per_query.iter().enumerate() {
        for r in 0..n_rows {
            data[r * n_cols + c] = scores[r] as f32;
        }
    }
    let scores = ScoreMatrix {
        n_ref: n_rows,
        n_query: n_cols,
        data,
        kind: MatrixKind::Distance,
        ref_place_ids: m.ref_place_ids[half..half + n_rows].to_vec(),
        query_place_ids: queries.iter().map(|&n| m.query_place_ids[n]).collect(),
        name: format!("{}_seqslam", m.name),
    };
    let matches = per_query.into_iter().map(|(_, mt)| mt).collect();
    Ok(SeqSlamResult { scores, matches })
}

/// `⌊t·v⌋` for every tried velocity `v` (slowest first) and `t = 0..=ds`.
fn trajectory_offsets(p: &SeqSlamParams) -> Result<Vec<Vec<usize>>, MatchingError> {
    let invalid =
        |name: &'static str, value: String, reason: &str| MatchingError::InvalidParameter {
            name,
            value,
            reason: reason.into(),
        };
    if p.sequence_length < 2 || !p.sequence_length.is_multiple_of(2) {
        return Err(invalid(
            "sequence_length",
            p.sequence_length.to_string(),
            "SeqSLAM's ds must be even and at least 2 (the query run is centred on its place)",
        ));
    }
    if !(p.v_min.is_finite() && p.v_min > 0.0) {
        return Err(invalid(
            "v_min",
            p.v_min.to_string(),
            "must be a positive velocity",
        ));
    }
    if !(p.v_max.is_finite() && p.v_max >= p.v_min) {
        return Err(invalid(
            "v_max",
            p.v_max.to_string(),
            "must be at least v_min",
        ));
    }
    if !(p.v_step.is_finite() && p.v_step > 0.0) {
        return Err(invalid("v_step", p.v_step.to_string(), "must be positive"));
    }
    let mut out = Vec::new();
    let mut k = 0u32;
    loop {
        let v = p.v_min + f64::from(k) * p.v_step;
        if v > p.v_max + 1e-9 {
            break;
        }
        out.push(
            (0..=p.sequence_length)
                .map(|t| (t as f64 * v + 1e-9).floor() as usize)
                .collect(),
        );
        k += 1;
    }
    Ok(out)
}

/// Scores of every start row for the query run starting at column `col0`.
fn trajectory_scores(m: &ScoreMatrix, offsets: &[Vec<usize>], col0: usize) -> Vec<f64> {
    (0..m.n_ref)
        .map(|s| {
            offsets
                .iter()
                .map(|off| {
                    let mut sum = 0.0f64;
                    for (t, &o) in off.iter().enumerate() {
                        let row = s + o;
                        if row >= m.n_ref {
                            return f64::INFINITY;
                        }
                        sum += f64::from(m.data[row * m.n_query + col0 + t]);
                    }
                    sum
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Index of the smallest value among indices that pass `keep` (first on ties).
fn argmin_first(values: &[f64], keep: impl Fn(usize) -> bool) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &v) in values.iter().enumerate() {
        if keep(i) && best.is_none_or(|b| v < values[b]) {
            best = Some(i);
        }
    }
    best
}

fn require_distance(m: &ScoreMatrix, what: &str) -> Result<(), MatchingError> {
    if m.kind != MatrixKind::Distance {
        return Err(MatchingError::WrongKind {
            name: m.name.clone(),
            found: m.kind,
            reason: format!("{what} is defined on distance matrices (lower = better)"),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contrast_enhancement_by_hand() {
        // One column [1, 2, 4], window 2 (±1 row):
        // row 0: rows 0..=1 → mean 1.5, sample std √0.5 → -√0.5;
        // row 1: rows 0..=2 → mean 7/3, sample std √(7/3) → (2 - 7/3)/√(7/3);
        // row 2: rows 1..=2 → mean 3, sample std √2 → 1/√2; then the minimum is subtracted.
        let m = ScoreMatrix::new(3, 1, vec![1.0, 2.0, 4.0], MatrixKind::Distance);
        let e = contrast_enhance(&m, 2).unwrap();
        let raw = [
            -(0.5f64.sqrt()),
            (2.0 - 7.0 / 3.0) / (7.0f64 / 3.0).sqrt(),
            1.0 / 2f64.sqrt(),
        ];
        for (got, want) in e.data.iter().zip(raw.iter().map(|v| v - raw[0])) {
            assert!((f64::from(*got) - want).abs() < 1e-6, "{got} vs {want}");
        }
    }

    #[test]
    fn trajectory_search_by_hand() {
        // 5 refs x 3 queries, ds = 2, only v = 1: score(s) = D[s,0] + D[s+1,1] + D[s+2,2].
        #[rustfmt::skip]
        let d = vec![
            5.0, 5.0, 5.0,
            1.0, 5.0, 5.0,
            5.0, 1.0, 5.0,
            5.0, 5.0, 1.0,
            5.0, 5.0, 5.0,
        ];
        let m = ScoreMatrix::new(5, 3, d, MatrixKind::Distance);
        let p = SeqSlamParams {
            sequence_length: 2,
            v_min: 1.0,
            v_max: 1.0,
            v_step: 0.1,
            exclusion_window: 2,
        };
        let r = seqslam_search(&m, &p).unwrap();
        // Starts 0..=2 fit: scores 5+5+5 = 15, 1+1+1 = 3, 5+5+5 = 15; starts 3, 4 run off (∞).
        assert_eq!(r.scores.n_ref, 3);
        assert_eq!(r.scores.data, vec![15.0, 3.0, 15.0]);
        assert_eq!(r.scores.ref_place_ids, vec![1, 2, 3]);
        assert_eq!(r.scores.query_place_ids, vec![1]);
        assert_eq!(r.matches.len(), 1);
        let mt = r.matches[0];
        // Best start 1 → matched row 1 + ds/2 = 2 (the query's centre, place 1, sees ref 2).
        assert_eq!((mt.query_place_id, mt.ref_place_id, mt.score), (1, 2, 3.0));
        // Window ±1 around start 1 excludes starts 0..=2; the rest are ∞ → confidence 0.
        assert_eq!(mt.confidence, 0.0);
    }
}
