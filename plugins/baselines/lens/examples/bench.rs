//! LENS throughput at Event-LAB's default size (28x28 inputs, 1568 features, T = 1000).
//!
//! Run with `cargo run --release -p eventlab-baseline-lens --example bench [places] [epochs]`.
//! Prints training steps per second, query frames per second, and the ratio of the
//! event-driven (sparse) IAF simulation against a dense matrix-vector simulation of the
//! same network run in the same process.

use std::time::Instant;

use eventlab_baseline_lens::model::LensModel;
use eventlab_baseline_lens::pipeline::{infer, sample_traverse, train_on};
use eventlab_baseline_lens::preprocess::spike_probabilities;
use eventlab_baseline_lens::simulate::RateCoder;
use eventlab_baseline_lens::LensParams;
use eventlab_core::{MemoryFrames, Place, SensorSize};

fn frames(n: usize, sensor: SensorSize, salt: u64) -> MemoryFrames {
    let mut state = 0x9E37_79B9_7F4A_7C15u64 ^ salt;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let counts = (0..n * sensor.pixels())
        .map(|_| {
            if next() % 4 == 0 {
                (next() % 30) as u32
            } else {
                0
            }
        })
        .collect();
    let places = (0..n as u32)
        .map(|id| Place {
            id,
            t_start: 0,
            t_end: 1,
            n_events: 0,
        })
        .collect();
    MemoryFrames {
        sensor,
        channels: 1,
        places,
        counts,
    }
}

/// The same network simulated with dense products (what a framework does per step).
fn dense_counts(m: &LensModel, p: &[f32], coder: &RateCoder) -> Vec<f32> {
    let (mut v1, mut v2) = (vec![0f32; m.n_feature], vec![0f32; m.n_output]);
    let mut counts = vec![0f32; m.n_output];
    let mut active = Vec::new();
    let mut x = vec![0f32; m.n_input];
    let mut s1 = vec![0f32; m.n_feature];
    for t in 0..coder.timebin() {
        coder.active(t, p, &mut active);
        x.fill(0.0);
        active.iter().for_each(|&i| x[i] = 1.0);
        for f in 0..m.n_feature {
            let i: f32 = m.w_feature[f * m.n_input..(f + 1) * m.n_input]
                .iter()
                .zip(&x)
                .map(|(w, x)| w * x)
                .sum();
            let v = v1[f] + i;
            s1[f] = if v > 0.0 { v.trunc() } else { 0.0 };
            v1[f] = (v - s1[f] + 1.0).max(0.0) - 1.0;
        }
        for o in 0..m.n_output {
            let i: f32 = m.w_output[o * m.n_feature..(o + 1) * m.n_feature]
                .iter()
                .zip(&s1)
                .map(|(w, s)| w * s)
                .sum();
            let v = v2[o] + i;
            let s = if v > 0.0 { v.trunc() } else { 0.0 };
            v2[o] = (v - s + 1.0).max(0.0) - 1.0;
            counts[o] += s;
        }
    }
    counts
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let places = args.first().copied().unwrap_or(50);
    let epochs = args.get(1).copied().unwrap_or(4) as u32;
    let sensor = SensorSize::new(346, 260);
    let params = LensParams {
        epoch_feat: epochs,
        epoch_out: epochs,
        ..LensParams::default()
    };
    let mut reference = frames(places, sensor, 1);
    let mut query = frames(places, sensor, 2);
    let r = sample_traverse(&mut reference, &params, "reference").expect("reference");
    let q = sample_traverse(&mut query, &params, "query").expect("query");

    let t = Instant::now();
    let model = train_on(&r, &params).expect("train");
    let train_s = t.elapsed().as_secs_f64();
    let steps = 2.0 * places as f64 * f64::from(epochs);
    println!(
        "training: {places} places x {epochs} epochs x 2 layers ({} -> {} -> {}): {train_s:.2} s, {:.0} steps/s",
        model.n_input,
        model.n_feature,
        model.n_output,
        steps / train_s
    );

    let t = Instant::now();
    let m = infer(&model, &q, &r.place_ids, &params).expect("infer");
    let infer_s = t.elapsed().as_secs_f64();
    println!(
        "inference: {} frames x T={}: {infer_s:.2} s, {:.1} frames/s",
        m.n_query,
        params.timebin,
        m.n_query as f64 / infer_s
    );

    let coder = RateCoder::new(params.seed(), params.timebin as usize, model.n_input);
    let n_dense = 3.min(q.pixels.len());
    let t = Instant::now();
    for p in &q.pixels[..n_dense] {
        std::hint::black_box(dense_counts(&model, &spike_probabilities(p), &coder));
    }
    let dense_per_frame = t.elapsed().as_secs_f64() / n_dense as f64;
    let sparse_per_frame = infer_s / m.n_query as f64;
    println!(
        "dense simulation: {:.3} s/frame; event-driven: {sparse_per_frame:.3} s/frame; ratio {:.1}x",
        dense_per_frame,
        dense_per_frame / sparse_per_frame
    );
}
