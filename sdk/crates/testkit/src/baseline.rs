//! The baseline conformance suite.
//!
//! Cases: `info` (kind, name, versions), `schema` (params schema is a JSON object),
//! `defaults` (the YAML defaults instantiate), `invalid-params` (an unknown key is refused
//! with `invalid-params`, not a panic), `lifecycle` (format_data → build_execute → run →
//! parse_results on fixture frames: matrices under the output folder, sidecars consistent,
//! place ids within the frames (or within the method's own places when it declares them),
//! one primary), `cleanup` (idempotent), `determinism`
//! (the same seed gives bit-identical matrices).

use std::path::{Path, PathBuf};

use eventlab_core::ScoreMatrix;
use eventlab_plugin_api::client::{BaselineClient, BaselineInstance};
use eventlab_plugin_api::ffi::BaselineMod_Ref;
use eventlab_plugin_api::types::{
    Execution, MethodOutput, RunContext, TimeUnitName, TraverseInput,
};
use eventlab_plugin_api::PluginKind;

use crate::{
    check_info, check_schema, check_unknown_key_refused, fixtures, params_from_defaults, run_cases,
    Case, CaseResult,
};

struct Fixture {
    _dir: tempfile::TempDir,
    root: PathBuf,
    ref_frames: PathBuf,
    query_frames: PathBuf,
    ref_events: PathBuf,
    query_events: PathBuf,
}

fn fixture() -> Result<Fixture, String> {
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let root = dir.path().to_path_buf();
    let p = fixtures::params();
    Ok(Fixture {
        ref_frames: fixtures::frames_file(&root, "reference", 1, &p)?,
        query_frames: fixtures::frames_file(&root, "query", 2, &p)?,
        ref_events: fixtures::events_file(&root, "reference", 1)?,
        query_events: fixtures::events_file(&root, "query", 2)?,
        root,
        _dir: dir,
    })
}

fn context(fx: &Fixture, run: &str, seed: u64) -> Result<RunContext, String> {
    let base = fx.root.join(run);
    for d in ["work", "output", "cache"] {
        std::fs::create_dir_all(base.join(d)).map_err(|e| e.to_string())?;
    }
    let traverse = |seq: &str, events: &Path, frames: &Path| TraverseInput {
        sequence: seq.into(),
        events_path: events.into(),
        frames_path: frames.into(),
        time_unit: TimeUnitName::Us,
        sensor: [fixtures::SENSOR.width, fixtures::SENSOR.height],
    };
    Ok(RunContext {
        run_key: format!("conformance-{run}"),
        dataset: "conformance".into(),
        reference: traverse("reference", &fx.ref_events, &fx.ref_frames),
        query: traverse("query", &fx.query_events, &fx.query_frames),
        frame_params: serde_json::to_value(fixtures::params()).map_err(|e| e.to_string())?,
        work_dir: base.join("work"),
        output_dir: base.join("output"),
        cache_dir: base.join("cache"),
        seed,
        threads: 1,
        extra: Default::default(),
    })
}

fn instance(
    client: &BaselineClient,
    overrides: &serde_json::Value,
) -> Result<BaselineInstance, String> {
    let params = params_from_defaults(&client.default_params_yaml(), overrides)?;
    client.instantiate(&params).map_err(|e| e.to_string())
}

/// Runs the lifecycle once; returns the matrices read back.
fn lifecycle(
    client: &BaselineClient,
    overrides: &serde_json::Value,
    fx: &Fixture,
    run: &str,
    seed: u64,
) -> Result<Vec<ScoreMatrix>, String> {
    let ctx = context(fx, run, seed)?;
    let mut b = instance(client, overrides)?;
    b.format_data(&ctx).map_err(|e| e.to_string())?;
    match b.build_execute(&ctx).map_err(|e| e.to_string())? {
        Execution::InProcess => b.run(&ctx).map_err(|e| e.to_string())?,
        Execution::Process(spec) => {
            if spec.program.is_empty() {
                return Err("build_execute returned a process with an empty program".into());
            }
            // External processes are not run by the suite (they may need a GPU or Python);
            // the shape of the spec is what is checked.
            return Ok(Vec::new());
        }
    }
    let out = b.parse_results(&ctx).map_err(|e| e.to_string())?;
    let MethodOutput::Matrices { matrices } = out else {
        return Err("a VPR baseline must return matrices".into());
    };
    if matrices.is_empty() {
        return Err("parse_results returned no matrix".into());
    }
    if matrices.iter().filter(|m| m.primary).count() != 1 {
        return Err("exactly one matrix must be marked primary".into());
    }
    let ref_ids = frame_ids(&fx.ref_frames)?;
    let query_ids = frame_ids(&fx.query_frames)?;
    let mut read = Vec::new();
    for m in &matrices {
        if !m.path.starts_with(&ctx.output_dir) {
            return Err(format!(
                "matrix {} is outside the output folder {}",
                m.path.display(),
                ctx.output_dir.display()
            ));
        }
        let sm = ScoreMatrix::read(&m.path).map_err(|e| e.to_string())?;
        let kind_ok = matches!(
            (m.kind, sm.kind),
            (
                eventlab_plugin_api::types::MatrixKind::Distance,
                eventlab_core::MatrixKind::Distance
            ) | (
                eventlab_plugin_api::types::MatrixKind::Similarity,
                eventlab_core::MatrixKind::Similarity
            )
        );
        if !kind_ok {
            return Err(format!(
                "matrix {}: kind in parse_results and in the sidecar disagree",
                m.path.display()
            ));
        }
        if let Some(places) = &m.places {
            // Method-defined places (plugin-api 1.1): the ids name those, not frames.
            places
                .check_covers(&sm.ref_place_ids, &sm.query_place_ids)
                .map_err(|e| format!("matrix {}: {e}", m.path.display()))?;
        } else if sm.ref_place_ids.iter().any(|id| !ref_ids.contains(id))
            || sm.query_place_ids.iter().any(|id| !query_ids.contains(id))
        {
            return Err(format!(
                "matrix {} lists place ids that are not in the frames files",
                m.path.display()
            ));
        }
        if sm.n_ref == 0 || sm.n_query == 0 {
            return Err(format!("matrix {} is empty", m.path.display()));
        }
        read.push(sm);
    }
    b.cleanup(&ctx).map_err(|e| format!("cleanup: {e}"))?;
    b.cleanup(&ctx)
        .map_err(|e| format!("cleanup is not idempotent: {e}"))?;
    Ok(read)
}

fn frame_ids(path: &Path) -> Result<Vec<u32>, String> {
    let f = eventlab_frames::FramesFile::open(path).map_err(|e| e.to_string())?;
    Ok(f.places().iter().map(|p| p.id).collect())
}

/// Runs the suite against a loaded baseline with its shipped defaults; `filter` keeps cases
/// whose label contains it.
pub fn run_suite(client: BaselineClient, filter: Option<&str>) -> Vec<CaseResult> {
    run_suite_with(client, &serde_json::json!({}), filter)
}

/// Runs the suite with parameter `overrides` merged over the defaults (a plugin whose
/// defaults cannot fit the suite's small fixture ships them in
/// `tests/conformance_params.yaml`; `eventlab test-plugin` reads that file).
pub fn run_suite_with(
    client: BaselineClient,
    overrides: &serde_json::Value,
    filter: Option<&str>,
) -> Vec<CaseResult> {
    let overrides = if overrides.is_object() {
        overrides.clone()
    } else {
        serde_json::json!({})
    };
    let overrides = &overrides;
    let info = client.info();
    let name = info.name.as_str().to_string();
    let prefix = format!("kind=baseline plugin={name}");
    let fx = std::cell::OnceCell::new();
    let get_fx = || -> Result<&Fixture, String> {
        if fx.get().is_none() {
            let f = fixture()?;
            let _ = fx.set(f);
        }
        fx.get().ok_or_else(|| "fixture".to_string())
    };
    let cases: Vec<Case<'_>> = vec![
        ("info", Box::new(|| check_info(&info, PluginKind::Baseline))),
        ("schema", Box::new(|| check_schema(client.params_schema()))),
        (
            "defaults",
            Box::new(|| instance(&client, overrides).map(|_| ())),
        ),
        (
            "invalid-params",
            Box::new(|| {
                check_unknown_key_refused(&client.default_params_yaml(), overrides, |p| {
                    client.instantiate(p)
                })
            }),
        ),
        (
            "lifecycle",
            Box::new(|| lifecycle(&client, overrides, get_fx()?, "lifecycle", 7).map(|_| ())),
        ),
        (
            "determinism",
            Box::new(|| {
                let fx = get_fx()?;
                let a = lifecycle(&client, overrides, fx, "det-a", 11)?;
                let b = lifecycle(&client, overrides, fx, "det-b", 11)?;
                let same = a.len() == b.len()
                    && a.iter().zip(&b).all(|(x, y)| {
                        x.data
                            .iter()
                            .map(|v| v.to_bits())
                            .eq(y.data.iter().map(|v| v.to_bits()))
                    });
                if same {
                    Ok(())
                } else {
                    Err("two runs with the same seed gave different matrices".into())
                }
            }),
        ),
    ];
    run_cases(&prefix, filter, cases)
}

/// In-process entry point for a plugin's `tests/conformance.rs`.
pub fn assert_conforms(root: fn() -> BaselineMod_Ref) {
    assert_conforms_with(root, &serde_json::json!({}));
}

/// In-process entry point with parameter overrides merged over the defaults.
pub fn assert_conforms_with(root: fn() -> BaselineMod_Ref, overrides: &serde_json::Value) {
    let filter = std::env::var("EVENTLAB_CONFORMANCE_FILTER").ok();
    let results = run_suite_with(BaselineClient::new(root()), overrides, filter.as_deref());
    for r in &results {
        println!("{r}");
    }
    crate::assert_all_passed(&results);
}
