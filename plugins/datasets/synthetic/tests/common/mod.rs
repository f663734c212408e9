//! Test-local VPR helpers: count frames, a SAD (L1) matcher and Recall@1.
//!
//! Written here on purpose (the frames, matching and metrics crates are developed in
//! parallel): the synthetic dataset must show the paper's orderings with the simplest
//! method there is, independently of those crates.

#![allow(dead_code)]

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_synthetic::motion::Drive;
use eventlab_dataset_synthetic::{Simulator, SyntheticConfig, TraverseParams};

/// Pooling factor of the count frames (160x120 -> 40x30).
pub const POOL: usize = 4;

/// Count frames of one traverse for one window length.
pub struct Frames {
    /// Window length, ms.
    pub window_ms: u64,
    /// Middle of each frame's time span, µs.
    pub mids_us: Vec<f64>,
    /// Each frame, pooled and normalised to unit sum.
    pub data: Vec<Vec<f32>>,
}

/// A preset traverse, optionally shortened to `route_length_m`.
pub fn preset(name: &str, route_length_m: Option<f64>) -> TraverseParams {
    let mut p = SyntheticConfig::embedded().unwrap().traverse(name).unwrap();
    if let Some(l) = route_length_m {
        p.route_length_m = l;
    }
    p
}

/// Simulates `params` once and builds count frames for every window in `windows_ms`
/// (windows tile the traverse from t = 0; the last partial window is dropped).
pub fn frames_of(params: &TraverseParams, windows_ms: &[u64]) -> (Vec<Frames>, Drive) {
    let (w, h) = (
        usize::from(params.camera.width),
        usize::from(params.camera.height),
    );
    let (pw, ph) = (w / POOL, h / POOL);
    let mut sim = Simulator::new(params);
    let duration = sim.drive().duration_us();
    let mut out: Vec<Frames> = windows_ms
        .iter()
        .map(|&wm| {
            let n = (duration / (wm as f64 * 1000.0)).floor() as usize;
            Frames {
                window_ms: wm,
                mids_us: (0..n)
                    .map(|i| (i as f64 + 0.5) * wm as f64 * 1000.0)
                    .collect(),
                data: vec![vec![0.0; pw * ph]; n],
            }
        })
        .collect();
    let mut chunk = EventChunk::default();
    while sim.next_chunk(&mut chunk, 1 << 16).unwrap() {
        for i in 0..chunk.len() {
            let cell = (usize::from(chunk.y[i]) / POOL).min(ph - 1) * pw
                + (usize::from(chunk.x[i]) / POOL).min(pw - 1);
            for f in out.iter_mut() {
                let k = (chunk.t[i] / (f.window_ms as i64 * 1000)) as usize;
                if let Some(frame) = f.data.get_mut(k) {
                    frame[cell] += 1.0;
                }
            }
        }
    }
    for f in out.iter_mut() {
        for frame in f.data.iter_mut() {
            let s: f32 = frame.iter().sum();
            if s > 0.0 {
                frame.iter_mut().for_each(|v| *v /= s);
            }
        }
    }
    (out, sim.drive().clone())
}

/// Sum of absolute differences, [n_ref][n_query].
pub fn sad_matrix(reference: &Frames, query: &Frames) -> Vec<Vec<f32>> {
    reference
        .data
        .iter()
        .map(|r| {
            query
                .data
                .iter()
                .map(|q| r.iter().zip(q).map(|(a, b)| (a - b).abs()).sum())
                .collect()
        })
        .collect()
}

/// A seeded uniform random distance matrix of the same shape.
pub fn random_matrix(n_ref: usize, n_query: usize, seed: u64) -> Vec<Vec<f32>> {
    let mut s = seed;
    let mut next = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    (0..n_ref)
        .map(|_| (0..n_query).map(|_| next()).collect())
        .collect()
}

/// Camera positions at the frames' middles.
pub fn positions(frames: &Frames, drive: &Drive) -> Vec<[f64; 2]> {
    frames
        .mids_us
        .iter()
        .map(|&t| {
            let p = drive.pose_at_time(t);
            [p.x, p.y]
        })
        .collect()
}

/// Recall@1: the share of queries whose best (smallest-distance) reference lies within
/// `tol_m` metres of the query's true position.
pub fn recall_at_1(
    dist: &[Vec<f32>],
    ref_pos: &[[f64; 2]],
    query_pos: &[[f64; 2]],
    tol_m: f64,
) -> f64 {
    let n_query = query_pos.len();
    let mut hits = 0;
    for (q, qp) in query_pos.iter().enumerate() {
        let best = (0..ref_pos.len())
            .min_by(|&a, &b| dist[a][q].total_cmp(&dist[b][q]))
            .unwrap();
        let rp = ref_pos[best];
        if ((rp[0] - qp[0]).powi(2) + (rp[1] - qp[1]).powi(2)).sqrt() <= tol_m {
            hits += 1;
        }
    }
    hits as f64 / n_query as f64
}
