//! The plugin glue end to end, in-process: synthetic events → frames files (built with
//! eventlab-frames as the host does) → `Baseline::run` → matrices with sidecars and the run
//! record in the output folder → `parse_results`.

use eventlab_baseline_sparse_event::{SparseEventBaseline, SparseEventParams};
use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_plugin_api::types::{MethodOutput, RunContext};
use eventlab_plugin_api::{Baseline, ErrorCode};
use eventlab_plugin_testkit::glue::{block_rates, run_context, write_traverses, SENSOR, WINDOW_US};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn params() -> SparseEventParams {
    let yaml = eventlab_baseline_sparse_event::DEFAULT_YAML
        .replace("num_target_pixels: 150", "num_target_pixels: 20")
        .replace("sequence_length: 10", "sequence_length: 3");
    SparseEventParams::from_yaml(&yaml).unwrap()
}

#[test]
fn run_writes_matrices_sidecars_and_the_run_record() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let rates = block_rates(&mut rng, 25);
    write_traverses(dir.path(), &rates, &mut rng, false).unwrap();

    let ctx = run_context(dir.path(), 5).unwrap();
    let mut b = SparseEventBaseline::new(params()).unwrap();
    b.format_data(&ctx).unwrap();
    b.run(&ctx).unwrap();
    let MethodOutput::Matrices { matrices } = b.parse_results(&ctx).unwrap() else {
        panic!("expected matrices");
    };
    assert_eq!(
        matrices.iter().map(|m| m.name.as_str()).collect::<Vec<_>>(),
        ["subset", "subset_seq"]
    );
    assert_eq!(
        matrices.iter().map(|m| m.primary).collect::<Vec<_>>(),
        [false, true]
    );
    let raw = ScoreMatrix::read(&matrices[0].path).unwrap();
    let seq = ScoreMatrix::read(&matrices[1].path).unwrap();
    assert_eq!(raw.kind, MatrixKind::Distance);
    assert_eq!((seq.n_ref, seq.n_query), (raw.n_ref - 2, raw.n_query - 2));
    assert_eq!(seq.ref_place_ids[0], raw.ref_place_ids[1]);
    // Most queries find their own place (frame i of both traverses is place i).
    let hits = (0..seq.n_query)
        .filter(|&j| {
            let best =
                (0..seq.n_ref).fold(0, |b, i| if seq.get(i, j) < seq.get(b, j) { i } else { b });
            seq.ref_place_ids[best] == seq.query_place_ids[j]
        })
        .count();
    assert!(hits * 10 >= seq.n_query * 8, "{hits} of {}", seq.n_query);
    let record: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(ctx.output_dir.join("sparse_event_run.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(record["seed"], 5, "seed: null takes the run's seed");
    assert_eq!(record["pixels"].as_array().unwrap().len(), 20);
    b.cleanup(&ctx).unwrap();
    b.cleanup(&ctx).unwrap();

    // Same seed, same bits; the explicit seed in the parameters wins over the run's.
    let ctx2 = run_context(dir.path(), 6).unwrap();
    let mut fixed = params();
    fixed.seed = Some(5);
    let mut b2 = SparseEventBaseline::new(fixed).unwrap();
    b2.run(&ctx2).unwrap();
    for name in ["subset.npy", "subset_seq.npy"] {
        assert_eq!(
            std::fs::read(ctx.output_dir.join(name)).unwrap(),
            std::fs::read(ctx2.output_dir.join(name)).unwrap()
        );
    }
}

#[test]
fn missing_inputs_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let ctx = run_context(dir.path(), 1).unwrap();
    let mut b = SparseEventBaseline::new(params()).unwrap();
    let e = b.run(&ctx).unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(e.message().contains("ref_frames.h5"), "{e}");
    assert!(b
        .parse_results(&ctx)
        .unwrap_err()
        .message()
        .contains("subset.npy"));
    // The event-count variant reads the events files: their absence is named too.
    let mut mf = params();
    mf.multiplier_factor = Some(3);
    let mut b = SparseEventBaseline::new(mf).unwrap();
    let rates = vec![vec![1.0f32; SENSOR.pixels()]; 3];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    write_traverses(dir.path(), &rates, &mut rng, false).unwrap();
    let e = b.run(&ctx).unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(e.message().contains("ref_events.h5"), "{e}");
}

#[test]
fn event_count_variant_declares_its_own_places() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let rates = block_rates(&mut rng, 25);
    write_traverses(dir.path(), &rates, &mut rng, true).unwrap();
    let ctx = run_context(dir.path(), 5).unwrap();
    let mut p = params();
    p.multiplier_factor = Some(3);
    let mut b = SparseEventBaseline::new(p.clone()).unwrap();
    b.run(&ctx).unwrap();
    let MethodOutput::Matrices { matrices } = b.parse_results(&ctx).unwrap() else {
        panic!("expected matrices");
    };
    let raw = ScoreMatrix::read(&matrices[0].path).unwrap();
    for m in &matrices {
        let places = m.places.as_ref().expect("every matrix declares the places");
        let sm = ScoreMatrix::read(&m.path).unwrap();
        places
            .check_covers(&sm.ref_place_ids, &sm.query_place_ids)
            .unwrap();
        assert_eq!(places.reference.len(), raw.n_ref);
        assert_eq!(places.query.len(), raw.n_query);
    }
    let places = matrices[0].places.clone().unwrap();
    // Each place holds K = 3 x 20 selected-pixel events, consecutive and within the
    // frames' span (25 windows of 100 ms).
    for side in [&places.reference, &places.query] {
        assert!(side.len() > 10, "{} places", side.len());
        for (i, w) in side.windows(2).enumerate() {
            assert_eq!(w[0].id as usize, i);
            assert!(w[0].t_end <= w[1].t_start, "{w:?}");
            assert_eq!(w[0].n_events, 60);
        }
        assert!(side[0].t_start >= 0 && side[side.len() - 1].t_end <= 25 * WINDOW_US);
    }
    let record: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(ctx.output_dir.join("sparse_event_run.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(record["variant"], "event_count");
    assert_eq!(record["events_per_place"], 60);

    // Same seed, same bits.
    let ctx2 = run_context(dir.path(), 5).unwrap();
    let ctx2 = RunContext {
        output_dir: dir.path().join("again"),
        ..ctx2
    };
    std::fs::create_dir_all(&ctx2.output_dir).unwrap();
    let mut b2 = SparseEventBaseline::new(p).unwrap();
    b2.run(&ctx2).unwrap();
    for name in ["subset.npy", "subset_seq.npy", "event_count_places.json"] {
        assert_eq!(
            std::fs::read(ctx.output_dir.join(name)).unwrap(),
            std::fs::read(ctx2.output_dir.join(name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn root_module_reports_name_and_defaults() {
    let m = eventlab_baseline_sparse_event::plugin::eventlab_root_module();
    let info = (m.info())();
    assert_eq!(info.name.as_str(), "sparse_event");
    assert_eq!(
        (m.default_params())().as_str(),
        eventlab_baseline_sparse_event::DEFAULT_YAML
    );
    let schema: serde_json::Value = serde_json::from_str((m.params_schema())().as_str()).unwrap();
    assert!(
        schema["properties"]["num_target_pixels"].is_object(),
        "{schema}"
    );
}
