//! Independent reference implementations, written from the literal definitions with no
//! code shared with the crate: sort every column for Recall@K, and transcribe createPR /
//! np.linspace / np.trapz for the PR curve.

use std::cmp::Ordering;

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_metrics::GtMatrix;

/// Orders two scores best first; NaN after every number, NaNs equal.
fn best_first(kind: MatrixKind, a: f32, b: f32) -> Ordering {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => Ordering::Equal,
        (true, false) => Ordering::Greater,
        (false, true) => Ordering::Less,
        (false, false) => match kind {
            MatrixKind::Similarity => b.partial_cmp(&a).unwrap(),
            MatrixKind::Distance => a.partial_cmp(&b).unwrap(),
        },
    }
}

/// Recall@K hits by sorting each column: ties put positives first (optimistic) or last
/// (pessimistic); a hit is a positive among the first K. Returns (hits, queries counted).
pub fn recall_hits(m: &ScoreMatrix, gt: &GtMatrix, k: usize, pessimistic: bool) -> (usize, usize) {
    let (mut hits, mut counted) = (0, 0);
    for q in 0..m.n_query {
        let mut rows: Vec<(f32, bool)> =
            (0..m.n_ref).map(|r| (m.get(r, q), gt.get(r, q))).collect();
        if !rows.iter().any(|&(_, g)| g) {
            continue;
        }
        counted += 1;
        rows.sort_by(|a, b| {
            best_first(m.kind, a.0, b.0).then_with(|| {
                if pessimistic {
                    a.1.cmp(&b.1)
                } else {
                    b.1.cmp(&a.1)
                }
            })
        });
        if rows.iter().take(k).any(|&(_, g)| g) {
            hits += 1;
        }
    }
    (hits, counted)
}

/// np.linspace(start, stop, num), transcribed (`i * step + start`, last = stop).
fn np_linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    let step = (stop - start) / (num - 1) as f64;
    let mut v: Vec<f64> = (0..num)
        .map(|i| {
            if step == 0.0 {
                (i as f64 / (num - 1) as f64) * (stop - start) + start
            } else {
                i as f64 * step + start
            }
        })
        .collect();
    v[num - 1] = stop;
    v
}

/// createPR(matching='single', n_thresh) with P = 1 when nothing is selected; the best
/// match of a column is its first best row (NaN worst); the PR over `s >= t` (similarity)
/// or `s <= t` (distance). `None` when no column has a positive or every best is NaN.
pub fn create_pr(m: &ScoreMatrix, gt: &GtMatrix, n_thresh: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    let gtp = (0..m.n_query)
        .filter(|&q| (0..m.n_ref).any(|r| gt.get(r, q)))
        .count();
    if gtp == 0 {
        return None;
    }
    let mut s = Vec::new();
    let mut correct = Vec::new();
    for q in 0..m.n_query {
        let mut best = 0;
        for r in 1..m.n_ref {
            if best_first(m.kind, m.get(r, q), m.get(best, q)) == Ordering::Less {
                best = r;
            }
        }
        s.push(m.get(best, q));
        correct.push(gt.get(best, q));
    }
    let finite: Vec<f32> = s.iter().copied().filter(|v| !v.is_nan()).collect();
    if finite.is_empty() {
        return None;
    }
    let max = finite.iter().copied().fold(f32::NEG_INFINITY, f32::max) as f64;
    let min = finite.iter().copied().fold(f32::INFINITY, f32::min) as f64;
    let (start, stop) = if m.kind == MatrixKind::Similarity {
        (max, min)
    } else {
        (min, max)
    };
    let mut p = vec![1.0];
    let mut rec = vec![0.0];
    for t in np_linspace(start, stop, n_thresh) {
        let sel = |v: f32| {
            if m.kind == MatrixKind::Similarity {
                v as f64 >= t
            } else {
                v as f64 <= t
            }
        };
        let tp = s
            .iter()
            .zip(&correct)
            .filter(|(&v, &c)| c && sel(v))
            .count();
        let fp = s
            .iter()
            .zip(&correct)
            .filter(|(&v, &c)| !c && sel(v))
            .count();
        p.push(if tp + fp == 0 {
            1.0
        } else {
            tp as f64 / (tp + fp) as f64
        });
        rec.push(tp as f64 / gtp as f64);
    }
    Some((p, rec))
}

/// np.trapz(P[argsort(R, stable)], R[argsort(R, stable)]) summed left to right (so it can
/// differ from NumPy's pairwise sum in the last bits; compare with a tolerance).
pub fn auc_sequential(p: &[f64], r: &[f64]) -> f64 {
    let mut idx: Vec<usize> = (0..r.len()).collect();
    idx.sort_by(|&a, &b| r[a].partial_cmp(&r[b]).unwrap());
    idx.windows(2)
        .map(|w| (r[w[1]] - r[w[0]]) * (p[w[1]] + p[w[0]]) / 2.0)
        .sum()
}
