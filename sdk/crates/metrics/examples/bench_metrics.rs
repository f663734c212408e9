//! Benchmark: every metric on a Brisbane-sized matrix (15,000 x 13,000 by default).
//!
//! Run: `cargo run --release -p eventlab-metrics --example bench_metrics [-- ROWS COLS]`
//!
//! Prints the time of `evaluate` (Recall@1/5/10/15/20/25 with both tie policies, the
//! 100-threshold PR curve, PR-AUC, R@100P, P@100R), the peak resident memory against the
//! matrix size, and two ratios measured in the same process:
//! - against the memory-read floor: one parallel pass that only reads every score and
//!   truth value (the least any exact metric must do);
//! - against the literal sort-per-column recall (what an argsort-based implementation
//!   does), timed on a sample of columns and scaled to the full matrix.
//!
//! The matrix is synthetic but traverse-like: scores peak along the diagonal, positives lie
//! in a band of +-3 rows around it. Seed: SEED below (SplitMix64 per cell).

use std::time::Instant;

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_metrics::{evaluate, GtMatrix, MetricsParams, EXTENDED_KS};
use rayon::prelude::*;

const SEED: u64 = 20_261_214;

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

fn mib(bytes: u64) -> f64 {
    bytes as f64 / (1024.0 * 1024.0)
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n_ref = args.first().copied().unwrap_or(15_000);
    let n_query = args.get(1).copied().unwrap_or(13_000);
    let ratio = n_ref as f64 / n_query as f64;
    println!(
        "matrix {n_ref} x {n_query} (similarity, seed {SEED}), {} threads",
        rayon::current_num_threads()
    );

    let t = Instant::now();
    let mut data = vec![0f32; n_ref * n_query];
    let mut truth = vec![false; n_ref * n_query];
    data.par_chunks_mut(n_query)
        .zip(truth.par_chunks_mut(n_query))
        .enumerate()
        .for_each(|(r, (row, gt_row))| {
            for (q, (v, g)) in row.iter_mut().zip(gt_row.iter_mut()).enumerate() {
                let offset = (r as f64 - q as f64 * ratio).abs();
                let noise = (splitmix(SEED ^ ((r * n_query + q) as u64)) >> 40) as f32
                    / (1u64 << 24) as f32;
                *v = (-offset / 50.0).exp() as f32 + 0.5 * noise;
                *g = offset <= 3.0;
            }
        });
    let matrix = ScoreMatrix::new(n_ref, n_query, data, MatrixKind::Similarity);
    let gt = GtMatrix::new(n_ref, n_query, truth).expect("shape");
    let matrix_bytes = (n_ref * n_query * 4) as u64;
    let gt_bytes = (n_ref * n_query) as u64;
    println!("generated in {:.2} s", t.elapsed().as_secs_f64());
    let rss_inputs = peak_rss_bytes().unwrap_or(0);

    // Memory-read floor.
    let mut floor = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let (sum, count) = matrix
            .data
            .par_chunks(1 << 16)
            .zip(gt.data.par_chunks(1 << 16))
            .map(|(s, g)| {
                (
                    s.iter().map(|&v| v as f64).sum::<f64>(),
                    g.iter().filter(|&&b| b).count(),
                )
            })
            .reduce(|| (0.0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        floor = floor.min(t.elapsed().as_secs_f64());
        std::hint::black_box((sum, count));
    }

    let params = MetricsParams {
        ks: EXTENDED_KS.to_vec(),
        ..MetricsParams::default()
    };
    let mut best = f64::INFINITY;
    let mut report = None;
    for i in 0..3 {
        let t = Instant::now();
        let rep = evaluate(&matrix, &gt, &params).expect("evaluate");
        let secs = t.elapsed().as_secs_f64();
        println!("evaluate run {i}: {secs:.3} s");
        best = best.min(secs);
        report = Some(rep);
    }
    let report = report.expect("ran");
    let rss_peak = peak_rss_bytes().unwrap_or(0);

    // Literal sort-per-column recall on a sample of columns, scaled up.
    let sample: Vec<usize> = (0..n_query).step_by((n_query / 64).max(1)).collect();
    let t = Instant::now();
    let sorted_hits: usize = sample
        .par_iter()
        .map(|&q| {
            let mut col: Vec<(f32, bool)> = (0..n_ref)
                .map(|r| (matrix.get(r, q), gt.get(r, q)))
                .collect();
            col.sort_by(|a, b| b.0.total_cmp(&a.0));
            col.iter().take(1).filter(|c| c.1).count()
        })
        .sum();
    let sort_full = t.elapsed().as_secs_f64() * n_query as f64 / sample.len() as f64;
    std::hint::black_box(sorted_hits);

    let r = |k: usize| {
        report
            .recall(k)
            .map(|r| (r.optimistic, r.pessimistic))
            .unwrap_or((f64::NAN, f64::NAN))
    };
    println!(
        "R@1 {:?} R@5 {:?} R@10 {:?} PR-AUC {:?} R@100P {:?}",
        r(1),
        r(5),
        r(10),
        report.pr_auc,
        report.recall_at_100_precision
    );
    println!("evaluate (best of 3): {best:.3} s");
    println!(
        "memory-read floor:    {floor:.3} s  -> evaluate / floor = {:.2}",
        best / floor
    );
    println!(
        "sort-per-column R@1:  {sort_full:.1} s (scaled from {} columns) -> speed-up {:.0}x",
        sample.len(),
        sort_full / best
    );
    println!(
        "peak RSS {:.0} MiB (inputs alone {:.0} MiB; matrix {:.0} MiB + truth {:.0} MiB) -> peak / matrix = {:.2}",
        mib(rss_peak),
        mib(rss_inputs),
        mib(matrix_bytes),
        mib(gt_bytes),
        rss_peak as f64 / matrix_bytes as f64
    );
}
