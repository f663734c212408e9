//! The plugin glue end to end, in-process: synthetic events → frames files (built with
//! eventlab-frames as the host does) → `Baseline::run` → matrices with sidecars →
//! `parse_results`.

use eventlab_baseline_sad::{SadBaseline, SadParams};
use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_plugin_api::types::MethodOutput;
use eventlab_plugin_api::{Baseline, ErrorCode};
use eventlab_plugin_testkit::glue::{block_rates, run_context, write_traverses};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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
    let rates = block_rates(&mut rng, 20);
    write_traverses(dir.path(), &rates, &mut rng, false).unwrap();
    let ctx = run_context(dir.path(), 1).unwrap();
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
    let ctx = run_context(dir.path(), 1).unwrap();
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
