//! The plugin glue end to end, in-process: synthetic events → frames files (built with
//! eventlab-frames as the host does) → `Baseline::run` → matrices with sidecars →
//! `parse_results`.

use std::path::Path;

use eventlab_baseline_sad::{SadBaseline, SadParams};
use eventlab_core::{EventChunk, MatrixKind, MemorySource, ScoreMatrix, SensorSize, TimeUnit};
use eventlab_frames::{build_frames_file, FrameParams};
use eventlab_plugin_api::types::{MethodOutput, RunContext, TimeUnitName, TraverseInput};
use eventlab_plugin_api::{Baseline, ErrorCode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SENSOR: SensorSize = SensorSize::new(64, 48);
const WINDOW_US: i64 = 100_000;

fn events(rates: &[Vec<f32>], rng: &mut ChaCha8Rng) -> EventChunk {
    let mut ev = EventChunk::default();
    for (i, r) in rates.iter().enumerate() {
        let mut window: Vec<(i64, u16, u16, u8)> = vec![];
        for (k, &rate) in r.iter().enumerate() {
            let n = (rate + rng.gen_range(-1.0f32..1.0)).round().max(0.0) as usize;
            for _ in 0..n {
                let t = i as i64 * WINDOW_US + rng.gen_range(0..WINDOW_US);
                window.push((t, (k % 64) as u16, (k / 64) as u16, rng.gen_range(0..2)));
            }
        }
        if i == 0 {
            window.push((0, 0, 0, 1));
        }
        window.sort_unstable();
        for (t, x, y, p) in window {
            ev.push(t, x, y, p);
        }
    }
    ev
}

fn frames_file(ev: &EventChunk, dest: &Path) {
    build_frames_file(
        &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR))),
        &FrameParams::time_window(100.0),
        "test-source",
        "test-key",
        dest,
    )
    .unwrap();
}

fn context(dir: &Path) -> RunContext {
    let traverse = |name: &str| TraverseInput {
        sequence: name.into(),
        events_path: dir.join(format!("{name}_events.h5")),
        frames_path: dir.join(format!("{name}_frames.h5")),
        time_unit: TimeUnitName::Us,
        sensor: [SENSOR.width, SENSOR.height],
    };
    let output_dir = dir.join("out");
    std::fs::create_dir_all(&output_dir).unwrap();
    RunContext {
        run_key: "test".into(),
        dataset: "synthetic".into(),
        reference: traverse("ref"),
        query: traverse("qry"),
        frame_params: serde_json::to_value(FrameParams::time_window(100.0)).unwrap(),
        work_dir: dir.join("work"),
        output_dir,
        cache_dir: dir.join("cache"),
        seed: 1,
        threads: 1,
        extra: Default::default(),
    }
}

fn params() -> SadParams {
    SadParams {
        resolution: [16, 12],
        patch_size: 4,
        sequence_length: 3,
        ..Default::default()
    }
}

#[test]
fn run_writes_matrices_with_sidecars() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let rates: Vec<Vec<f32>> = (0..20)
        .map(|_| {
            let blocks: Vec<f32> = (0..48).map(|_| rng.gen_range(0.0f32..3.0)).collect();
            (0..SENSOR.pixels())
                .map(|k| blocks[(k / 64 / 8) * 8 + (k % 64) / 8])
                .collect()
        })
        .collect();
    frames_file(&events(&rates, &mut rng), &dir.path().join("ref_frames.h5"));
    frames_file(&events(&rates, &mut rng), &dir.path().join("qry_frames.h5"));
    let ctx = context(dir.path());
    let mut b = SadBaseline::new(params()).unwrap();
    b.format_data(&ctx).unwrap();
    b.run(&ctx).unwrap();
    let MethodOutput::Matrices { matrices } = b.parse_results(&ctx).unwrap() else {
        panic!("expected matrices");
    };
    assert_eq!(
        matrices
            .iter()
            .map(|m| (m.name.as_str(), m.primary))
            .collect::<Vec<_>>(),
        [("raw", false), ("seq", true)]
    );
    let raw = ScoreMatrix::read(&matrices[0].path).unwrap();
    let seq = ScoreMatrix::read(&matrices[1].path).unwrap();
    assert_eq!(raw.kind, MatrixKind::Distance);
    assert_eq!((seq.n_ref, seq.n_query), (raw.n_ref - 2, raw.n_query - 2));
    assert_eq!(seq.query_place_ids[0], raw.query_place_ids[1]);
    let hits = (0..seq.n_query)
        .filter(|&j| {
            let best =
                (0..seq.n_ref).fold(0, |b, i| if seq.get(i, j) < seq.get(b, j) { i } else { b });
            seq.ref_place_ids[best] == seq.query_place_ids[j]
        })
        .count();
    assert!(hits * 10 >= seq.n_query * 8, "{hits} of {}", seq.n_query);
    b.cleanup(&ctx).unwrap();
    b.cleanup(&ctx).unwrap();
}

#[test]
fn errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let ctx = context(dir.path());
    let mut b = SadBaseline::new(params()).unwrap();
    let e = b.run(&ctx).unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(e.message().contains("ref_frames.h5"), "{e}");
    assert!(b
        .parse_results(&ctx)
        .unwrap_err()
        .message()
        .contains("raw.npy"));
    let bad = SadParams {
        resolution: [0, 12],
        ..params()
    };
    assert_eq!(
        SadBaseline::new(bad).err().unwrap().code,
        ErrorCode::INVALID_PARAMS
    );
}

#[test]
fn root_module_reports_name_and_defaults() {
    let m = eventlab_baseline_sad::plugin::eventlab_root_module();
    assert_eq!((m.info())().name.as_str(), "sad");
    assert_eq!(
        (m.default_params())().as_str(),
        eventlab_baseline_sad::DEFAULT_YAML
    );
    let schema: serde_json::Value = serde_json::from_str((m.params_schema())().as_str()).unwrap();
    assert!(schema["properties"]["resolution"].is_object(), "{schema}");
}
