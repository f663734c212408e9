//! End-to-end runs on a synthetic route: reference and query frames drawn from the same
//! random "places" with independent noise and a different overall event rate (as when the
//! query drives faster). SAD must find the places far better than chance, and repeated runs
//! must give the same bits.

use eventlab_baseline_sad::{run, Normalisation, SadParams};
use eventlab_core::{MatrixKind, MemoryFrames, Place, ScoreMatrix, SensorSize};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const W: u16 = 96;
const H: u16 = 72;

fn places(n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec<f32>> {
    let (bw, bh) = (W as usize / 8, H as usize / 8);
    (0..n)
        .map(|_| {
            let blocks: Vec<f32> = (0..bw * bh).map(|_| rng.gen_range(0.0f32..4.0)).collect();
            (0..H as usize * W as usize)
                .map(|k| blocks[(k / W as usize / 8) * bw + (k % W as usize) / 8])
                .collect()
        })
        .collect()
}

fn traverse(rates: &[Vec<f32>], gain: f32, rng: &mut ChaCha8Rng, first_id: u32) -> MemoryFrames {
    let sensor = SensorSize::new(W, H);
    let mut counts = Vec::new();
    let mut places = Vec::new();
    for (i, r) in rates.iter().enumerate() {
        for &rate in r {
            counts.push((gain * rate + rng.gen_range(-2.0f32..2.0)).round().max(0.0) as u32);
        }
        places.push(Place {
            id: first_id + i as u32,
            t_start: i as i64,
            t_end: i as i64 + 1,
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

fn recall_at_1(m: &ScoreMatrix, id_shift: i64) -> f64 {
    let hits = (0..m.n_query)
        .filter(|&j| {
            let best = (0..m.n_ref).fold(0, |b, i| {
                if m.kind.better(m.get(i, j), m.get(b, j)) {
                    i
                } else {
                    b
                }
            });
            i64::from(m.ref_place_ids[best]) == i64::from(m.query_place_ids[j]) - id_shift
        })
        .count();
    hits as f64 / m.n_query as f64
}

fn scenario(seed: u64, n: usize) -> (MemoryFrames, MemoryFrames) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rates = places(n, &mut rng);
    (
        traverse(&rates, 1.0, &mut rng, 0),
        traverse(&rates, 2.5, &mut rng, 500),
    )
}

#[test]
fn finds_places_far_better_than_chance() {
    let (mut r, mut q) = scenario(1, 50);
    let p = SadParams {
        sequence_length: 5,
        ..Default::default()
    };
    let out = run(&mut r, &mut q, &p).unwrap();
    let (raw, seq) = (&out[0], &out[1]);
    assert_eq!(
        (raw.name.as_str(), raw.n_ref, raw.n_query, raw.kind),
        ("raw", 50, 50, MatrixKind::Distance)
    );
    assert_eq!((seq.name.as_str(), seq.n_ref, seq.n_query), ("seq", 46, 46));
    assert_eq!((seq.ref_place_ids[0], seq.query_place_ids[0]), (2, 502));
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut random = raw.clone();
    random.data.iter_mut().for_each(|v| *v = rng.gen());
    let (rr, sr, chance) = (
        recall_at_1(raw, 500),
        recall_at_1(seq, 500),
        recall_at_1(&random, 500),
    );
    assert!(rr >= 0.9, "raw recall {rr}");
    assert!(sr >= 0.95, "seq recall {sr}");
    assert!(chance < 0.15, "chance {chance}");
}

#[test]
fn patch_normalisation_removes_the_rate_difference() {
    // With a 2.5x rate difference the unnormalised SAD prefers the busiest reference frames;
    // patch normalisation must do at least as well as none.
    let (r, q) = scenario(2, 40);
    let raw_only = |norm| {
        let p = SadParams {
            normalisation: norm,
            sequence_length: 1,
            ..Default::default()
        };
        recall_at_1(&run(&mut r.clone(), &mut q.clone(), &p).unwrap()[0], 500)
    };
    let (patch, none) = (
        raw_only(Normalisation::Patch),
        raw_only(Normalisation::None),
    );
    assert!(patch >= none, "patch {patch} < none {none}");
    assert!(patch >= 0.9, "patch {patch}");
}

#[test]
fn repeated_runs_give_the_same_bits() {
    let (r, q) = scenario(3, 20);
    let p = SadParams::default();
    let a = run(
        &mut r.clone(),
        &mut q.clone(),
        &SadParams {
            sequence_length: 3,
            ..p.clone()
        },
    )
    .unwrap();
    let b = run(
        &mut r.clone(),
        &mut q.clone(),
        &SadParams {
            sequence_length: 3,
            ..p
        },
    )
    .unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(
            x.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            y.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn bad_input_is_refused_clearly() {
    let (mut r, mut q) = scenario(4, 5);
    let big = SadParams {
        resolution: [200, 24],
        ..Default::default()
    };
    let e = run(&mut r, &mut q, &big).unwrap_err().to_string();
    assert!(e.contains("200x24") && e.contains("96x72"), "{e}");
    let long = SadParams::default(); // sequence_length 10 > 5 places
    assert!(run(&mut r, &mut q, &long)
        .unwrap_err()
        .to_string()
        .contains("length 10"));
    let mut short = q.clone();
    short.counts.truncate(100);
    let e = run(
        &mut r,
        &mut short,
        &SadParams {
            sequence_length: 1,
            ..Default::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("query traverse, frame 0"), "{e}");
}
