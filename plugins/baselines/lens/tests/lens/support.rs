//! Helpers shared by the integration tests: in-memory traverses and a synthetic route.

use eventlab_baseline_lens::LensParams;
use eventlab_core::{MemoryFrames, Place, SensorSize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One-channel frames from row-major count images, place ids starting at `first_id`.
pub fn frames(sensor: SensorSize, images: &[Vec<u32>], first_id: u32) -> MemoryFrames {
    let places = (0..images.len())
        .map(|i| Place {
            id: first_id + i as u32,
            t_start: i as i64 * 10,
            t_end: i as i64 * 10 + 10,
            n_events: 0,
        })
        .collect();
    MemoryFrames {
        sensor,
        channels: 1,
        places,
        counts: images.concat(),
    }
}

/// A synthetic route: `n` places, each a random sparse count image on a `side`x`side`
/// sensor; the query sees the same places with count noise and a few spurious pixels.
pub fn synthetic_route(n: usize, side: u16, seed: u64) -> (MemoryFrames, MemoryFrames) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pixels = usize::from(side) * usize::from(side);
    let places: Vec<Vec<u32>> = (0..n)
        .map(|_| {
            (0..pixels)
                .map(|_| {
                    if rng.gen_bool(0.3) {
                        rng.gen_range(40..400)
                    } else {
                        0
                    }
                })
                .collect()
        })
        .collect();
    let queries: Vec<Vec<u32>> = places
        .iter()
        .map(|img| {
            img.iter()
                .map(|&c| {
                    let noisy = (c as f64 * rng.gen_range(0.7..1.3)) as u32;
                    if rng.gen_bool(0.05) {
                        rng.gen_range(0..200)
                    } else {
                        noisy
                    }
                })
                .collect()
        })
        .collect();
    let sensor = SensorSize::new(side, side);
    (frames(sensor, &places, 0), frames(sensor, &queries, 1000))
}

/// Small, fast parameters for tests.
pub fn small_params() -> LensParams {
    LensParams {
        dims: [8, 8],
        timebin: 60,
        sequence_length: 3,
        epoch_feat: 8,
        epoch_out: 8,
        ..LensParams::default()
    }
}

/// Recall@1 of a similarity matrix whose true match of query column `q` is row `q`.
pub fn recall_at_1(data: &[f32], n_ref: usize, n_query: usize) -> f64 {
    let mut hits = 0;
    for q in 0..n_query {
        let mut best = 0;
        for r in 1..n_ref {
            if data[r * n_query + q] > data[best * n_query + q] {
                best = r;
            }
        }
        hits += usize::from(best == q);
    }
    hits as f64 / n_query as f64
}
