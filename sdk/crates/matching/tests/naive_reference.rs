//! The sequence filters, SeqSLAM and the ratio test against independent naive
//! re-implementations written from the papers' formulas, on seeded random matrices.

// The references are transcribed with explicit (MATLAB-style) index loops on purpose.
#![allow(clippy::needless_range_loop)]

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_matching::{
    contrast_enhance, ratio_test, seqslam_search, sequence_filter, SeqSlamParams, SequenceVariant,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_matrix(
    rng: &mut ChaCha8Rng,
    n_ref: usize,
    n_query: usize,
    kind: MatrixKind,
) -> ScoreMatrix {
    let data = (0..n_ref * n_query)
        .map(|_| rng.gen_range(0.0f32..10.0))
        .collect();
    let mut m = ScoreMatrix::new(n_ref, n_query, data, kind);
    m.ref_place_ids = (0..n_ref as u32).map(|i| 100 + 3 * i).collect();
    m.query_place_ids = (0..n_query as u32).map(|i| 7 + 2 * i).collect();
    m.name = "rand".into();
    m
}

/// A 2-D "convolution" with eye(L) written as scipy's 'full' output followed by cropping,
/// the way the upstream tools define their variants (not the crate's formulation).
fn full_conv_eye(d: &ScoreMatrix, l: usize) -> Vec<Vec<f64>> {
    let (r, q) = (d.n_ref, d.n_query);
    let mut full = vec![vec![0.0f64; q + l - 1]; r + l - 1];
    for (a, row) in full.iter_mut().enumerate() {
        for (b, cell) in row.iter_mut().enumerate() {
            for m in 0..l {
                // full[a][b] = Σ_m D[a-m][b-m] · eye[m][m]
                if a >= m && b >= m && a - m < r && b - m < q {
                    *cell += f64::from(d.get(a - m, b - m));
                }
            }
        }
    }
    full
}

fn close(a: f32, b: f64) -> bool {
    (f64::from(a) - b).abs() <= 1e-5 * (1.0 + b.abs())
}

#[test]
fn sequence_filters_match_full_convolution_crops() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for &(r, q, l) in &[
        (17, 13, 1),
        (17, 13, 2),
        (20, 9, 5),
        (12, 30, 10),
        (10, 10, 10),
        (8, 11, 3),
    ] {
        for kind in [MatrixKind::Distance, MatrixKind::Similarity] {
            let d = random_matrix(&mut rng, r, q, kind);
            let full = full_conv_eye(&d, l);
            // valid: the fully overlapping part of 'full', i.e. full[l-1 .. r].
            let v = sequence_filter(&d, l, SequenceVariant::Valid).unwrap();
            assert_eq!((v.n_ref, v.n_query), (r - l + 1, q - l + 1));
            for i in 0..v.n_ref {
                for j in 0..v.n_query {
                    assert!(
                        close(v.get(i, j), full[i + l - 1][j + l - 1] / l as f64),
                        "valid {r}x{q} L{l} ({i},{j})"
                    );
                }
            }
            // upstream shifts times by L//2 for the valid output.
            assert_eq!(v.ref_place_ids[0], d.ref_place_ids[l / 2]);
            assert_eq!(
                *v.query_place_ids.last().unwrap(),
                d.query_place_ids[l / 2 + q - l]
            );
            // centred zero padding = scipy convolve2d(..., 'same'): crop starting at (L-1)//2.
            let z = sequence_filter(&d, l, SequenceVariant::CentredZero).unwrap();
            let off = (l - 1) / 2;
            for i in 0..r {
                for j in 0..q {
                    assert!(
                        close(z.get(i, j), full[i + off][j + off] / l as f64),
                        "same {r}x{q} L{l} ({i},{j})"
                    );
                }
            }
            assert_eq!(z.ref_place_ids, d.ref_place_ids);
            // Valid and centred agree where the run is complete.
            for i in 0..v.n_ref {
                for j in 0..v.n_query {
                    assert_eq!(v.get(i, j), z.get(i + l / 2, j + l / 2));
                }
            }
            // replicate: SeqMatchNet places valid at [L//2 : -(L - L//2) + 1] and copies the
            // nearest valid row/column outward.
            let p = sequence_filter(&d, l, SequenceVariant::Replicate).unwrap();
            let li = l / 2;
            for i in 0..r {
                for j in 0..q {
                    let vi = if i < li { 0 } else { (i - li).min(v.n_ref - 1) };
                    let vj = if j < li {
                        0
                    } else {
                        (j - li).min(v.n_query - 1)
                    };
                    assert_eq!(p.get(i, j), v.get(vi, vj));
                }
            }
        }
    }
}

/// Per-query score vectors, and per query (1-based query, 1-based matched row, confidence).
type NaiveSeqSlam = (Vec<Vec<f64>>, Vec<(usize, usize, f64)>);

/// OpenSeqSLAM's doContrastEnhancement + doFindMatches, transcribed in 1-based index
/// arithmetic (MATLAB style) to be independent of the crate's formulation.
fn naive_seqslam(d: &ScoreMatrix, ds: usize, r_window: usize) -> NaiveSeqSlam {
    let (n, m) = (d.n_ref, d.n_query);
    let at = |i1: usize, j1: usize| f64::from(d.get(i1 - 1, j1 - 1));
    let half_r = 10 / 2;
    let mut dd = vec![vec![0.0f64; m + 1]; n + 2]; // 1-based, plus the inf row
    for i in 1..=n {
        let a = if i > half_r { i - half_r } else { 1 };
        let b = (i + half_r).min(n);
        for j in 1..=m {
            let vals: Vec<f64> = (a..=b).map(|k| at(k, j)).collect();
            let mean = vals.iter().sum::<f64>() / vals.len() as f64;
            let std = (vals.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>()
                / (vals.len() - 1) as f64)
                .sqrt();
            dd[i][j] = if std > 0.0 {
                (at(i, j) - mean) / std
            } else {
                0.0
            };
        }
    }
    let min = (1..=n)
        .flat_map(|i| (1..=m).map(move |j| (i, j)))
        .map(|(i, j)| dd[i][j])
        .fold(f64::INFINITY, f64::min);
    for row in dd.iter_mut().take(n + 1).skip(1) {
        for v in row.iter_mut().skip(1) {
            *v -= min;
        }
    }
    for j in 1..=m {
        dd[n + 1][j] = f64::INFINITY;
    }
    let moves: Vec<usize> = (8..=12).collect(); // vmin·ds : vmax·ds with ds = 10
    let mut scores_all = Vec::new();
    let mut matches = Vec::new();
    for big_n in (ds / 2 + 1)..=(m - ds / 2) {
        let n_start = big_n - ds / 2;
        let mut score = vec![0.0f64; n + 1];
        for (s, sc) in score.iter_mut().enumerate().skip(1) {
            *sc = moves
                .iter()
                .map(|&mv| {
                    (0..=ds)
                        .map(|t| {
                            let y = (s + (t * mv) / ds).min(n + 1);
                            dd[y][n_start + t]
                        })
                        .sum::<f64>()
                })
                .fold(f64::INFINITY, f64::min);
        }
        let mut min_idx = 1;
        for s in 1..=n {
            if score[s] < score[min_idx] {
                min_idx = s;
            }
        }
        let lo = if min_idx > r_window / 2 {
            min_idx - r_window / 2
        } else {
            1
        };
        let hi = (min_idx + r_window / 2).min(n);
        let second = (1..=n)
            .filter(|&s| s < lo || s > hi)
            .map(|s| score[s])
            .fold(f64::INFINITY, f64::min);
        matches.push((big_n, min_idx + ds / 2, score[min_idx] / second));
        scores_all.push(score[1..].to_vec());
    }
    (scores_all, matches)
}

#[test]
fn seqslam_matches_a_naive_matlab_transcription() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let d = random_matrix(&mut rng, 40, 25, MatrixKind::Distance);
    let (naive_scores, naive_matches) = naive_seqslam(&d, 10, 10);
    let enhanced = contrast_enhance(&d, 10).unwrap();
    let res = seqslam_search(&enhanced, &SeqSlamParams::default()).unwrap();
    assert_eq!(res.matches.len(), naive_matches.len());
    for (mt, &(big_n, row1, conf)) in res.matches.iter().zip(&naive_matches) {
        assert_eq!(mt.query_place_id, d.query_place_ids[big_n - 1]);
        assert_eq!(mt.ref_place_id, d.ref_place_ids[row1 - 1]);
        assert!(close(mt.confidence, conf), "{} vs {conf}", mt.confidence);
    }
    // Score matrix: rows = start rows with a finite slowest trajectory, labelled s + ds/2.
    assert_eq!(res.scores.n_ref, 40 - 8);
    assert_eq!(res.scores.ref_place_ids[0], d.ref_place_ids[5]);
    for (c, col) in naive_scores.iter().enumerate() {
        for r in 0..res.scores.n_ref {
            assert!(close(res.scores.get(r, c), col[r]));
        }
    }
}

#[test]
fn seqslam_finds_a_planted_slow_trajectory() {
    // A query driven at 0.8x the reference speed: trajectory row = 10 + floor(0.8 t).
    let (n, m) = (60, 30);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut d = random_matrix(&mut rng, n, m, MatrixKind::Distance);
    for q in 0..m {
        let r = 10 + (q * 4) / 5;
        // A three-row valley, so that every start phase of ⌊t·v⌋ stays on it.
        for rr in r - 1..=r + 1 {
            d.data[rr * m + q] = 0.0;
        }
    }
    let res = seqslam_search(
        &contrast_enhance(&d, 10).unwrap(),
        &SeqSlamParams::default(),
    )
    .unwrap();
    for mt in &res.matches {
        let q = ((mt.query_place_id - 7) / 2) as usize;
        let truth = 10 + (q * 4) / 5;
        let got = ((mt.ref_place_id - 100) / 3) as usize;
        // SeqSLAM reports start + ds/2, the v = 1 centre: at v = 0.8 that is off by
        // ds/2 · (1 - 0.8) = 1, plus at most 1 from the phase of ⌊t·v⌋.
        assert!(
            got.abs_diff(truth) <= 2,
            "query {q}: matched {got}, truth {truth}"
        );
        assert!(
            mt.confidence < 0.9,
            "query {q}: confidence {}",
            mt.confidence
        );
    }
}

#[test]
fn ratio_test_matches_a_sorting_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let d = random_matrix(&mut rng, 30, 12, MatrixKind::Distance);
    let r = ratio_test(&d, 3).unwrap();
    for j in 0..d.n_query {
        let mut order: Vec<usize> = (0..d.n_ref).collect();
        order.sort_by(|&a, &b| d.get(a, j).total_cmp(&d.get(b, j)).then(a.cmp(&b)));
        let best = order[0];
        let second = *order.iter().find(|&&i| i.abs_diff(best) >= 3).unwrap();
        assert_eq!(r.best_ref_index[j], best);
        assert_eq!(r.score[j], d.get(best, j) / d.get(second, j));
    }
}

#[test]
fn seqslam_refuses_bad_input() {
    let d = ScoreMatrix::new(30, 30, vec![1.0; 900], MatrixKind::Distance);
    let odd = SeqSlamParams {
        sequence_length: 9,
        ..Default::default()
    };
    assert!(seqslam_search(&d, &odd)
        .unwrap_err()
        .to_string()
        .contains("even"));
    let s = ScoreMatrix::new(30, 30, vec![1.0; 900], MatrixKind::Similarity);
    assert!(contrast_enhance(&s, 10).is_err());
    let small = ScoreMatrix::new(30, 5, vec![1.0; 150], MatrixKind::Distance);
    assert!(seqslam_search(&small, &SeqSlamParams::default()).is_err());
    // Constant matrix: enhancement gives zeros, not NaN.
    let e = contrast_enhance(&d, 10).unwrap();
    assert!(e.data.iter().all(|&v| v == 0.0));
}
