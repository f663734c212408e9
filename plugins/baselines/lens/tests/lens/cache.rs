//! Trained models are cached by a key over the training inputs and parameters.

use eventlab_baseline_lens::{run, LensParams, ModelSource};

use crate::support::{small_params, synthetic_route};

#[test]
fn second_run_reads_the_cache_and_changes_invalidate_it() {
    let dir = tempfile::tempdir().unwrap();
    let params = small_params();
    let go = |p: &LensParams| {
        let (mut r, mut q) = synthetic_route(6, 16, 2);
        run(&mut r, &mut q, p, Some(dir.path())).unwrap()
    };
    let first = go(&params);
    let ModelSource::Trained { cached: Some(path) } = &first.source else {
        panic!("{:?}", first.source)
    };
    assert!(path.is_file() && path.with_extension("json").is_file());
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path.with_extension("json")).unwrap())
            .unwrap();
    assert_eq!(record["seed"], params.seed());

    let second = go(&params);
    assert_eq!(second.source, ModelSource::Cache(path.clone()));
    assert_eq!(second.model, first.model);
    assert_eq!(second.raw, first.raw);

    // Inference-only parameters share the model; training parameters do not.
    let longer = go(&LensParams {
        timebin: 80,
        ..params.clone()
    });
    assert_eq!(longer.source, ModelSource::Cache(path.clone()));
    let retrained = go(&LensParams {
        stdp_rate_out: 0.02,
        ..params.clone()
    });
    assert!(matches!(retrained.source, ModelSource::Trained { cached: Some(ref p) } if p != path));

    // A corrupt cache entry is replaced, not trusted.
    std::fs::write(path, b"garbage").unwrap();
    let healed = go(&params);
    assert!(matches!(healed.source, ModelSource::Trained { .. }));
    assert_eq!(healed.model, first.model);
}
