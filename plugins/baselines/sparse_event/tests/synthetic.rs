//! End-to-end runs on a synthetic route: reference and query frames drawn from the same
//! random "places" with independent noise and bursts. The method must find the places
//! (Recall@1 far above a random matrix) and give bit-identical results for a seed.

use eventlab_baseline_sparse_event::descriptors::sparse_descriptors;
use eventlab_baseline_sparse_event::params::SequenceLengths;
use eventlab_baseline_sparse_event::{run, Pixel, SparseEventParams};
use eventlab_core::{FrameAccess, MatrixKind, MemoryFrames, Place, ScoreMatrix, SensorSize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const W: u16 = 96;
const H: u16 = 72;

/// Per-place rate maps: coarse 8x8-pixel blocks of random rates plus a few bright edges.
fn places(n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f32>> {
    let (bw, bh) = (W as usize / 8, H as usize / 8);
    (0..n)
        .map(|_| {
            let blocks: Vec<f32> = (0..bw * bh).map(|_| rng.gen_range(0.0f32..4.0)).collect();
            (0..H as usize * W as usize)
                .map(|k| {
                    let (x, y) = (k % W as usize, k / W as usize);
                    blocks[(y / 8).min(bh - 1) * bw + (x / 8).min(bw - 1)]
                })
                .collect()
        })
        .collect()
}

/// One traverse: frame i observes place i with noise (and a random burst pixel).
fn traverse(rates: &[Vec<f32>], rng: &mut ChaCha8Rng, first_id: u32) -> MemoryFrames {
    let sensor = SensorSize::new(W, H);
    let mut counts = Vec::with_capacity(rates.len() * sensor.pixels());
    let mut places = Vec::new();
    for (i, r) in rates.iter().enumerate() {
        let burst = rng.gen_range(0..sensor.pixels());
        for (k, &rate) in r.iter().enumerate() {
            let noisy = rate + rng.gen_range(-1.5f32..1.5);
            counts.push(if k == burst {
                500
            } else {
                noisy.round().max(0.0) as u32
            });
        }
        let id = first_id + i as u32;
        places.push(Place {
            id,
            t_start: i as i64 * 1000,
            t_end: (i as i64 + 1) * 1000,
            n_events: 0,
        });
    }
    MemoryFrames {
        sensor,
        channels: 1,
        places,
        counts,
    }
}

/// Fraction of query columns whose best reference is within `tol` places of the truth
/// (place ids are offset by `id_shift` between reference and query).
fn recall_at_1(m: &ScoreMatrix, id_shift: i64, tol: i64) -> f64 {
    let mut hits = 0;
    for j in 0..m.n_query {
        let mut best = 0;
        for i in 1..m.n_ref {
            if m.kind.better(m.get(i, j), m.get(best, j)) {
                best = i;
            }
        }
        let truth = i64::from(m.query_place_ids[j]) - id_shift;
        if (i64::from(m.ref_place_ids[best]) - truth).abs() <= tol {
            hits += 1;
        }
    }
    hits as f64 / m.n_query as f64
}

fn scenario(seed: u64, n: usize) -> (MemoryFrames, MemoryFrames) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rates = places(n, &mut rng);
    (
        traverse(&rates, &mut rng, 0),
        traverse(&rates, &mut rng, 1000),
    )
}

fn params() -> SparseEventParams {
    SparseEventParams {
        num_target_pixels: 40,
        sequence_length: SequenceLengths::One(4),
        ..Default::default()
    }
}

#[test]
fn finds_places_far_better_than_chance() {
    let (mut r, mut q) = scenario(1, 60);
    let out = run(&mut r, &mut q, &params()).unwrap();
    assert_eq!(out.matrices.len(), 2);
    let (raw, seq) = (&out.matrices[0], &out.matrices[1]);
    assert_eq!(
        (raw.name.as_str(), raw.n_ref, raw.n_query),
        ("subset", 60, 60)
    );
    assert_eq!(raw.kind, MatrixKind::Distance);
    assert_eq!(
        (seq.name.as_str(), seq.n_ref, seq.n_query),
        ("subset_seq", 57, 57)
    );
    // L = 4: the valid output's first row is reference place 2, first column query place 1002.
    assert_eq!(seq.ref_place_ids[0], 2);
    assert_eq!(seq.query_place_ids[0], 1002);
    let raw_recall = recall_at_1(raw, 1000, 0);
    let seq_recall = recall_at_1(seq, 1000, 0);
    // A random matrix scores about 1/60 here.
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut random = raw.clone();
    random.data.iter_mut().for_each(|v| *v = rng.gen());
    let chance = recall_at_1(&random, 1000, 0);
    assert!(raw_recall >= 0.8, "raw recall {raw_recall}");
    assert!(seq_recall >= 0.95, "seq recall {seq_recall}");
    assert!(chance < 0.15, "chance {chance}");
    assert_eq!(out.pixels.len(), 40);
    // Distances are integer L1 over clipped counts: at most 40 pixels x 10.
    assert!(raw.data.iter().all(|&d| d.fract() == 0.0 && d <= 400.0));
}

#[test]
fn same_seed_same_bits_other_seed_other_pixels() {
    let (r, q) = scenario(2, 30);
    let p = params();
    let a = run(&mut r.clone(), &mut q.clone(), &p).unwrap();
    let b = run(&mut r.clone(), &mut q.clone(), &p).unwrap();
    assert_eq!(a.pixels, b.pixels);
    for (x, y) in a.matrices.iter().zip(&b.matrices) {
        let xb: Vec<u32> = x.data.iter().map(|v| v.to_bits()).collect();
        let yb: Vec<u32> = y.data.iter().map(|v| v.to_bits()).collect();
        assert_eq!(xb, yb);
        assert_eq!(x.ref_place_ids, y.ref_place_ids);
    }
    assert_eq!(a.seed, 42);
    let c = run(
        &mut r.clone(),
        &mut q.clone(),
        &SparseEventParams { seed: Some(7), ..p },
    )
    .unwrap();
    assert_ne!(a.pixels, c.pixels);
}

#[test]
fn bursts_are_clipped_and_bad_traverses_are_refused() {
    let (mut r, mut q) = scenario(3, 12);
    // Frame 0 of the reference gets a burst of 500 events at (3, 2): its descriptor is 10.
    r.counts[2 * W as usize + 3] = 500;
    let px = [Pixel { x: 3, y: 2 }];
    let d = sparse_descriptors(&mut r, "reference", &px, 10).unwrap();
    assert_eq!(d.row(0), &[10.0]);
    assert_eq!(d.place_ids, (0..12).collect::<Vec<u32>>());
    let p = SparseEventParams {
        use_saliency: false,
        num_target_pixels: 5,
        sequence_length: SequenceLengths::One(1),
        ..Default::default()
    };
    let out = run(&mut r, &mut q, &p).unwrap();
    assert_eq!(out.matrices.len(), 1, "length 1 adds no sequence matrix");
    let mut other = q.clone();
    other.sensor = SensorSize::new(W, H - 1);
    other.counts.truncate(other.len() * other.sensor.pixels());
    let e = run(&mut r, &mut other, &p).unwrap_err().to_string();
    assert!(e.contains("96x71"), "{e}");
    let empty = MemoryFrames {
        sensor: r.sensor,
        channels: 1,
        places: vec![],
        counts: vec![],
    };
    let e = run(&mut r.clone(), &mut empty.clone(), &p)
        .unwrap_err()
        .to_string();
    assert!(e.contains("query traverse has no frames"), "{e}");
    let long = SparseEventParams {
        sequence_length: SequenceLengths::One(13),
        ..p
    };
    assert!(run(&mut r, &mut q, &long)
        .unwrap_err()
        .to_string()
        .contains("length 13"));
}
