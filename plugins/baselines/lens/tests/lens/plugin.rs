//! The plugin in-process on real frames files: outputs, seed resolution, errors.

use std::path::{Path, PathBuf};

use eventlab_baseline_lens::plugin::{LensBaseline, RAW_FILE, RECORD_FILE, SEQ_FILE};
use eventlab_baseline_lens::LensParams;
use eventlab_core::{EventChunk, MemorySource, ScoreMatrix, SensorSize, TimeUnit};
use eventlab_frames::{build_frames_file, FrameParams};
use eventlab_plugin_api::types::{
    Execution, MethodOutput, RunContext, TimeUnitName, TraverseInput,
};
use eventlab_plugin_api::{Baseline, ErrorCode};

const SENSOR: SensorSize = SensorSize::new(32, 24);

/// 8 places of 50 ms, each lighting its own pixels; `noise` shifts a few events.
fn frames_file(dir: &Path, name: &str, noise: u64) -> PathBuf {
    let mut c = EventChunk::default();
    let mut s = 0x2545_F491_4F6C_DD1Du64 ^ noise;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    for place in 0..8i64 {
        for k in 0..400i64 {
            let pix = (place as u64 * 7919 + (k as u64 % 40) * 104_729) % SENSOR.pixels() as u64;
            let jitter = usize::from(next() % 10 == 0);
            let pix = (pix as usize + jitter) % SENSOR.pixels();
            let (x, y) = ((pix % 32) as u16, (pix / 32) as u16);
            c.push(place * 50_000 + k * 50_000 / 400, x, y, (k & 1) as u8);
        }
    }
    let mut params = FrameParams::time_window(50.0);
    params.polarity = eventlab_frames::PolarityMode::Summed;
    let dest = dir.join(format!("{name}.frames.h5"));
    let mut open = || Ok(MemorySource::new(c.clone(), TimeUnit::Us, Some(SENSOR)));
    build_frames_file(&mut open, &params, name, name, &dest)
        .unwrap()
        .0
}

fn context(dir: &Path, seed: u64) -> RunContext {
    let t = |name: &str, noise| TraverseInput {
        sequence: name.into(),
        events_path: dir.join("unused.h5"),
        frames_path: frames_file(dir, name, noise),
        time_unit: TimeUnitName::Us,
        sensor: [SENSOR.width, SENSOR.height],
    };
    for d in ["work", "output", "cache"] {
        std::fs::create_dir_all(dir.join(d)).unwrap();
    }
    RunContext {
        run_key: "test".into(),
        dataset: "synthetic".into(),
        reference: t("reference", 1),
        query: t("query", 2),
        frame_params: serde_json::Value::Null,
        work_dir: dir.join("work"),
        output_dir: dir.join("output"),
        cache_dir: dir.join("cache"),
        seed,
        threads: 2,
        extra: Default::default(),
    }
}

fn small() -> LensParams {
    LensParams {
        dims: [6, 8],
        timebin: 40,
        sequence_length: 3,
        epoch_feat: 4,
        epoch_out: 4,
        ..LensParams::default()
    }
}

#[test]
fn run_writes_matrices_and_a_record_with_the_resolved_seed() {
    let dir = tempfile::tempdir().unwrap();
    let ctx = context(dir.path(), 1234);
    let mut b = LensBaseline::new(small()).unwrap();
    b.format_data(&ctx).unwrap();
    assert_eq!(b.build_execute(&ctx).unwrap(), Execution::InProcess);
    b.run(&ctx).unwrap();
    let MethodOutput::Matrices { matrices } = b.parse_results(&ctx).unwrap() else {
        panic!()
    };
    assert_eq!(matrices.len(), 2);
    let seq = matrices.iter().find(|m| m.primary).unwrap();
    assert_eq!(seq.name, "seq");
    let raw = ScoreMatrix::read(&ctx.output_dir.join(RAW_FILE)).unwrap();
    let filtered = ScoreMatrix::read(&ctx.output_dir.join(SEQ_FILE)).unwrap();
    let n = raw.n_ref as u32;
    assert!(n >= 6 && raw.n_query == n as usize, "{n} reference places");
    assert_eq!(filtered.n_ref, n as usize - 2);
    assert_eq!(raw.ref_place_ids, (0..n).collect::<Vec<u32>>());
    assert_eq!(filtered.ref_place_ids, (1..n - 1).collect::<Vec<u32>>());
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ctx.output_dir.join(RECORD_FILE)).unwrap())
            .unwrap();
    assert_eq!(record["seed"], 1234, "seed: null takes the host's run seed");
    assert_eq!(record["model"]["source"], "trained");
    b.cleanup(&ctx).unwrap();
    b.cleanup(&ctx).unwrap();

    // A fixed seed wins over the host's; the second run of the same training reads the cache.
    let mut fixed = LensBaseline::new(LensParams {
        seed: Some(5),
        ..small()
    })
    .unwrap();
    fixed.run(&ctx).unwrap();
    fixed.run(&ctx).unwrap();
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(ctx.output_dir.join(RECORD_FILE)).unwrap())
            .unwrap();
    assert_eq!(
        (record["seed"].as_u64(), record["model"]["source"].as_str()),
        (Some(5), Some("cache"))
    );
}

#[test]
fn bad_parameters_and_inputs_are_clear_errors() {
    let e = LensBaseline::new(LensParams {
        f_exc: 2.0,
        ..small()
    })
    .err()
    .unwrap();
    assert_eq!(e.code, ErrorCode::INVALID_PARAMS);
    let e = LensBaseline::new(LensParams {
        weights: Some("/nonexistent/m.pth".into()),
        ..small()
    })
    .err()
    .unwrap();
    assert!(
        e.message.as_str().contains("/nonexistent/m.pth"),
        "{}",
        e.message
    );

    let dir = tempfile::tempdir().unwrap();
    let mut ctx = context(dir.path(), 1);
    ctx.query.frames_path = dir.path().join("missing.frames.h5");
    let mut b = LensBaseline::new(small()).unwrap();
    let e = b.run(&ctx).err().unwrap();
    assert!(
        e.message.as_str().contains("missing.frames.h5"),
        "{}",
        e.message
    );
    assert_eq!(
        b.parse_results(&ctx).err().unwrap().code,
        ErrorCode::MISSING_INPUT
    );

    // A weight file whose size does not match the sampling grid (12x10 here).
    let ctx = context(dir.path(), 1);
    let weights = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/example-reference_LENS_IN100_FN200_DB100.pth");
    let mut b = LensBaseline::new(LensParams {
        weights: Some(weights),
        dims: [10, 10],
        ..small()
    })
    .unwrap();
    let e = b.run(&ctx).err().unwrap();
    assert!(
        e.message.as_str().contains("100 inputs") && e.message.as_str().contains("120"),
        "{}",
        e.message
    );
    assert!(e.hint.is_some());
}
