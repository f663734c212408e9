//! One VPR run, end to end: data → frames → ground truth → method → metrics → results.
//!
//! Every method is fed the same frames (built here, cached by a key over the source checksum
//! and every parameter), and every matrix is scored by the same metric code against ground
//! truth built for exactly the places the matrix covers (no resizing). The run directory is
//! written atomically with the full provenance.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use eventlab_core::units::Quantity;
use eventlab_core::{Place, ScoreMatrix};
use eventlab_frames::{
    FrameCache, FrameMode, FrameParams, FramesError, FramesFile, HotPixelDetection, PolarityMode,
    StartOffset,
};
use eventlab_groundtruth::{build_ground_truth_with_report, GtParams, PositionTrack};
use eventlab_metrics::{evaluate, MetricsParams, MetricsReport};
use eventlab_plugin_api::types::{
    Execution, MethodOutput, PreparedSequence, RunContext, TimeUnitName, TraverseInput,
};
use eventlab_results::{
    FileChecksum, GroundTruthSidecar, Metrics, PluginProvenance, PrPoint, Provenance, RecallAtK,
    RunDir, RunIdentity, RunRecord, RunStatus, StageTimings, VprMetrics,
};

use crate::config::{Accumulator, Config};
use crate::ops::datasets::OpenedDataset;
use crate::ops::plugins::Resolver;

/// What to run.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// Baseline plugin name.
    pub baseline: String,
    /// Dataset plugin name.
    pub dataset: String,
    /// Reference traverse.
    pub reference: String,
    /// Query traverse.
    pub query: String,
    /// Variant label (for example `method=cosplace`), if any.
    pub variant: Option<String>,
    /// Configuration.
    pub config: Config,
}

/// The outcome of one run (one window or event count).
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The run directory.
    pub dir: PathBuf,
    /// The record written.
    pub record: RunRecord,
}

/// Anything that stops a run.
#[derive(Debug, thiserror::Error)]
#[error("{stage}: {message}")]
pub struct RunError {
    /// Pipeline stage (`data`, `frames`, `ground truth`, `method`, `metrics`, `results`).
    pub stage: &'static str,
    /// One sentence.
    pub message: String,
}

fn err(stage: &'static str) -> impl Fn(&dyn std::fmt::Display) -> RunError {
    move |e| RunError {
        stage,
        message: e.to_string(),
    }
}

fn unit(u: TimeUnitName) -> eventlab_core::TimeUnit {
    match u {
        TimeUnitName::Ns => eventlab_core::TimeUnit::Ns,
        TimeUnitName::Us => eventlab_core::TimeUnit::Us,
        TimeUnitName::Ms => eventlab_core::TimeUnit::Ms,
        TimeUnitName::S => eventlab_core::TimeUnit::S,
    }
}

/// A sequence made available by its dataset plugin.
struct Traverse {
    name: String,
    prepared: PreparedSequence,
    sha256: String,
}

/// Checksum of a (possibly large) file, cached beside it by size and modification time.
fn checksum(path: &Path) -> Result<String, RunError> {
    let e = err("data");
    let meta = std::fs::metadata(path).map_err(|x| e(&format!("{}: {x}", path.display())))?;
    let stamp = format!("{}:{:?}", meta.len(), meta.modified().ok());
    let side = path.with_extension("sha256.json");
    if let Ok(text) = std::fs::read_to_string(&side) {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) {
            if v["stamp"] == stamp.as_str() {
                if let Some(s) = v["sha256"].as_str() {
                    return Ok(s.to_string());
                }
            }
        }
    }
    let sha = eventlab_core::cache_key::sha256_file(path)
        .map_err(|x| e(&format!("{}: {x}", path.display())))?;
    let _ = eventlab_core::atomic::write_bytes(
        &side,
        serde_json::json!({"stamp": stamp, "sha256": sha})
            .to_string()
            .as_bytes(),
    );
    Ok(sha)
}

fn params_for(
    defaults_yaml: &str,
    origin: &str,
    overrides: Option<&serde_json::Value>,
) -> Result<serde_json::Value, RunError> {
    let mut v =
        crate::yaml::to_json(defaults_yaml, Path::new(origin)).map_err(|e| err("config")(&e))?;
    if let Some(o) = overrides {
        crate::yaml::merge(&mut v, o);
    }
    Ok(v)
}

/// Frame parameters of one sweep entry.
pub fn frame_params(config: &Config, index: usize, prepared: &PreparedSequence) -> FrameParams {
    let mut p = match config.frame_accumulator {
        Accumulator::Eventcount => FrameParams::event_count(config.num_events[index]),
        _ => FrameParams::time_window(config.timewindows[index]),
    };
    p.polarity = match config.frame_accumulator {
        Accumulator::Count => PolarityMode::Summed,
        _ => PolarityMode::Split,
    };
    p.filter_places_sec = config.filter_places_sec;
    if let Some(off) = &prepared.start_offset {
        p.start_offset = StartOffset::AfterFirstEvent(Quantity {
            value: off.value,
            unit: unit(off.unit),
        });
    }
    if let Some(ratio) = config.hot_pixel_detect {
        p.hot_pixels.detect = Some(HotPixelDetection {
            max_count_over_median: ratio,
        });
    }
    if let Some(hp) = &prepared.hot_pixels_path {
        p.hot_pixels.list_file = Some(hp.clone());
    }
    p
}

fn read_track(prepared: &PreparedSequence, seq: &str) -> Result<PositionTrack, RunError> {
    let e = err("ground truth");
    let track = prepared.track.as_ref().ok_or_else(|| {
        e(&format!(
            "sequence {seq} has no position track, so no ground truth can be built"
        ))
    })?;
    match track.format.as_str() {
        "standard_csv" => eventlab_groundtruth::read_track_csv(&track.path).map_err(|x| e(&x)),
        "tum" => eventlab_groundtruth::read_tum(
            &track.path,
            &eventlab_groundtruth::TumOptions {
                time_unit: eventlab_core::TimeUnit::S,
                time_offset: 0,
                frame_name: "mocap".into(),
            },
        )
        .map_err(|x| e(&x)),
        other => Err(e(&format!(
            "position track format {other:?} of {seq} is not supported by this eventlab"
        ))),
    }
}

/// Runs every window (or event count) of the sweep; returns one outcome per entry.
pub fn run(resolver: &Resolver, req: &RunRequest) -> Result<Vec<RunOutcome>, RunError> {
    let started = std::time::SystemTime::now();
    let cfg = &req.config;
    if cfg.frame_generator != "frames" {
        return Err(err("config")(&format!(
            "frame_generator {:?} is not available in this eventlab (only \"frames\"; E2VID/FireNet reconstruction is not implemented yet)",
            cfg.frame_generator
        )));
    }
    if cfg.sweep_len() == 0 {
        return Err(err("config")(
            &"timewindows (or num_events for eventcount) is empty: nothing to run",
        ));
    }
    // 1. Data.
    let t_data = Instant::now();
    let mut dataset =
        OpenedDataset::open(resolver, cfg, &req.dataset).map_err(|e| err("data")(&e))?;
    let baseline_plugin = resolver
        .open_baseline(&req.baseline)
        .map_err(|e| err("method")(&e))?;
    let mut traverses = Vec::new();
    for seq in [&req.reference, &req.query] {
        dataset
            .fetch(seq, cfg.offline)
            .map_err(|e| err("data")(&e))?;
        let prepared = dataset
            .prepare(seq, cfg.threads)
            .map_err(|e| err("data")(&e))?;
        let sha256 = match &prepared.events_sha256 {
            Some(s) => s.clone(),
            None => checksum(&prepared.events_path)?,
        };
        traverses.push(Traverse {
            name: seq.clone(),
            prepared,
            sha256,
        });
    }
    let data_s = t_data.elapsed().as_secs_f64();

    let bl_params = params_for(
        &baseline_plugin.default_params_yaml(),
        &format!("<defaults of {}>", req.baseline),
        cfg.baselines.get(&req.baseline),
    )?;

    let mut outcomes = Vec::new();
    for index in 0..cfg.sweep_len() {
        outcomes.push(run_one(
            req,
            &traverses,
            index,
            &baseline_plugin,
            &bl_params,
            &dataset.meta,
            data_s,
            started,
        )?);
    }
    Ok(outcomes)
}

#[allow(clippy::too_many_arguments)]
fn run_one(
    req: &RunRequest,
    traverses: &[Traverse],
    index: usize,
    baseline_plugin: &crate::plugin::LoadedBaseline,
    bl_params: &serde_json::Value,
    dataset_meta: &crate::plugin::PluginMeta,
    data_s: f64,
    started: std::time::SystemTime,
) -> Result<RunOutcome, RunError> {
    let cfg = &req.config;
    // 2. Frames (identical for every method).
    let t_frames = Instant::now();
    let cache = FrameCache::new(crate::build::cache_root().join("frames"));
    let mut frames = Vec::new();
    let mut fparams = Vec::new();
    for t in traverses {
        let params = frame_params(cfg, index, &t.prepared);
        let path = t.prepared.events_path.clone();
        // Parsed once: the source is opened once per pass (hot pixels, then frames).
        let mapping: Result<Option<eventlab_events::LayoutMapping>, String> = t
            .prepared
            .layout
            .clone()
            .map(serde_json::from_value)
            .transpose()
            .map_err(|e| format!("bad layout mapping for {}: {e}", path.display()));
        let mut open = || -> Result<eventlab_events::EventReader, FramesError> {
            let mapping = mapping
                .as_ref()
                .map_err(|e| FramesError::InvalidParams(e.clone()))?;
            let r = match mapping {
                None => eventlab_events::EventReader::open(&path),
                Some(m) => eventlab_events::EventReader::open_with(&path, m),
            };
            // build_frames_file turns the reader's own streaming checks off (the frame
            // builder checks every event it counts).
            r.map_err(|e| FramesError::Source(Box::new(e)))
        };
        // The builder's errors name the event, not the file: the context names both.
        let entry = cache
            .get_or_build_with(&t.sha256, &params, &mut open)
            .map_err(|e| err("frames")(&format!("{} ({}): {e}", t.name, path.display())))?;
        frames.push(entry.path);
        fparams.push(params);
    }
    let frames_s = t_frames.elapsed().as_secs_f64();

    // 3. Ground truth inputs.
    let t_gt = Instant::now();
    let places: Vec<Vec<Place>> = frames
        .iter()
        .map(|p| {
            FramesFile::open(p)
                .map(|f| f.places())
                .map_err(|e| err("frames")(&e))
        })
        .collect::<Result<_, _>>()?;
    let tracks: Vec<PositionTrack> = traverses
        .iter()
        .map(|t| read_track(&t.prepared, &t.name))
        .collect::<Result<_, _>>()?;
    let time_unit = unit(traverses[0].prepared.time_unit);
    let gt_params = match tracks[0].frame() {
        Some(_) => GtParams::metric(time_unit, cfg.ground_truth_tolerance),
        None => GtParams::route_percent(time_unit, cfg.ground_truth_tolerance),
    };
    let mut gt_s = t_gt.elapsed().as_secs_f64();

    // 4. Method.
    let t_method = Instant::now();
    let frames_json = serde_json::to_value(&fparams[0]).map_err(|e| err("frames")(&e))?;
    let frames_record = eventlab_results::FrameParams::new(record_params(&fparams[0]));
    // The run key covers what defines the result, not where it is written or how many
    // threads computed it.
    let mut keyed_config = serde_json::to_value(cfg).unwrap_or_default();
    if let Some(m) = keyed_config.as_object_mut() {
        for k in [
            "results_path",
            "data_path",
            "threads",
            "offline",
            "method_timeout_s",
        ] {
            m.remove(k);
        }
    }
    let resolved = serde_json::json!({
        "config": keyed_config, "baseline_params": bl_params, "frames": frames_json, "variant": req.variant,
        "baseline": req.baseline, "dataset": req.dataset, "reference": req.reference, "query": req.query,
        "sources": [traverses[0].sha256, traverses[1].sha256],
    });
    let key = eventlab_core::cache_key::CacheKey::new("run", 1).part("resolved", &resolved);
    let run_key = key.short();
    let identity = RunIdentity {
        run_key: run_key.clone(),
        baseline: req.baseline.clone(),
        variant: req.variant.clone().filter(|v| !v.is_empty()),
        dataset: req.dataset.clone(),
        reference: req.reference.clone(),
        query: req.query.clone(),
        frames: frames_record,
        repeat: 0,
    };
    let scratch = tempfile::Builder::new()
        .prefix("eventlab-run-")
        .tempdir()
        .map_err(|e| err("method")(&e))?;
    let traverse_input = |i: usize| TraverseInput {
        sequence: traverses[i].name.clone(),
        events_path: traverses[i].prepared.events_path.clone(),
        frames_path: frames[i].clone(),
        time_unit: traverses[i].prepared.time_unit,
        sensor: traverses[i].prepared.sensor,
    };
    let ctx = RunContext {
        run_key: run_key.clone(),
        dataset: req.dataset.clone(),
        reference: traverse_input(0),
        query: traverse_input(1),
        frame_params: serde_json::to_value(&fparams[0]).unwrap_or_default(),
        work_dir: scratch.path().join("work"),
        output_dir: scratch.path().join("output"),
        cache_dir: crate::build::cache_root()
            .join("baselines")
            .join(&req.baseline),
        seed: cfg.seed,
        threads: crate::ops::datasets::worker_threads(cfg.threads),
        extra: Default::default(),
    };
    for d in [&ctx.work_dir, &ctx.output_dir, &ctx.cache_dir] {
        std::fs::create_dir_all(d).map_err(|e| err("method")(&format!("{}: {e}", d.display())))?;
    }
    let mut method = baseline_plugin
        .client
        .instantiate(bl_params)
        .map_err(|e| err("method")(&e))?;
    method.format_data(&ctx).map_err(|e| err("method")(&e))?;
    match method.build_execute(&ctx).map_err(|e| err("method")(&e))? {
        Execution::InProcess => method.run(&ctx).map_err(|e| err("method")(&e))?,
        Execution::Process(spec) => crate::exec::run_process(
            &spec,
            &scratch.path().join("method.log"),
            cfg.method_timeout_s,
        )
        .map_err(|e| err("method")(&e))?,
    }
    let output = method.parse_results(&ctx).map_err(|e| err("method")(&e))?;
    let method_s = t_method.elapsed().as_secs_f64();

    // 5. Metrics for every matrix, each against GT for exactly its places.
    let t_metrics = Instant::now();
    let MethodOutput::Matrices { matrices } = output else {
        return Err(err("metrics")(
            &"the method returned a trajectory; SLAM evaluation (RMSE-ATE) is not available yet",
        ));
    };
    let results_root = cfg.results_path.clone();
    let mut dir = RunDir::create(&results_root, &identity).map_err(|e| err("results")(&e))?;
    let mut vpr = Vec::new();
    let mut saved_places: Vec<(eventlab_plugin_api::types::MethodPlaces, String)> = Vec::new();
    let mut ordered = matrices.clone();
    ordered.sort_by_key(|m| !m.primary);
    // Place lookup by id, built once: matrices list thousands of ids.
    let by_id: Vec<std::collections::HashMap<u32, Place>> = places
        .iter()
        .map(|ps| ps.iter().map(|p| (p.id, *p)).collect())
        .collect();
    for (i, m) in ordered.iter().enumerate() {
        let sm = ScoreMatrix::read(&m.path).map_err(|e| err("metrics")(&e))?;
        let pick = |all: &std::collections::HashMap<u32, Place>,
                    ids: &[u32],
                    side: &str|
         -> Result<Vec<Place>, RunError> {
            ids.iter()
                .map(|id| {
                    all.get(id).copied().ok_or_else(|| {
                        err("metrics")(&format!(
                            "matrix {} names {side} place {id}, which the frames do not have",
                            m.path.display()
                        ))
                    })
                })
                .collect()
        };
        let name = if m.name.is_empty() {
            format!("m{i}")
        } else {
            m.name.clone()
        };
        // Method-defined places (plugin-api 1.1) replace the frames for this matrix; they
        // are kept in the run directory so the ground truth can be rebuilt from it.
        let method_by_id;
        let (ref_lookup, query_lookup, places_file) = match &m.places {
            None => (&by_id[0], &by_id[1], None),
            Some(mp) => {
                mp.check_covers(&sm.ref_place_ids, &sm.query_place_ids)
                    .map_err(|e| err("metrics")(&format!("matrix {}: {e}", m.path.display())))?;
                method_by_id = [method_lookup(&mp.reference), method_lookup(&mp.query)];
                // Matrices of one run usually share their places (raw and sequence-matched):
                // the list is written once and every GT sidecar names that file.
                let file = match saved_places.iter().find(|(p, _)| p == mp) {
                    Some((_, f)) => f.clone(),
                    None => {
                        let f = format!("places_{name}.json");
                        dir.add_json(&f, mp).map_err(|e| err("results")(&e))?;
                        saved_places.push((mp.clone(), f.clone()));
                        f
                    }
                };
                (&method_by_id[0], &method_by_id[1], Some(file))
            }
        };
        let t0 = Instant::now();
        let rp = pick(ref_lookup, &sm.ref_place_ids, "reference")?;
        let qp = pick(query_lookup, &sm.query_place_ids, "query")?;
        let (gt, _report) =
            build_ground_truth_with_report(&rp, &tracks[0], &qp, &tracks[1], &gt_params)
                .map_err(|e| err("ground truth")(&e))?;
        gt_s += t0.elapsed().as_secs_f64();
        let report = evaluate(
            &sm,
            &gt,
            &MetricsParams {
                ks: cfg.recall_ks.clone(),
                ..Default::default()
            },
        )
        .map_err(|e| err("metrics")(&e))?;
        let stem = format!("matrix_{name}");
        let (npy, _) = dir.add_matrix(&stem, &sm).map_err(|e| err("results")(&e))?;
        let gt_side = GroundTruthSidecar {
            orientation: eventlab_core::matrix::ORIENTATION.into(),
            ref_place_ids: sm.ref_place_ids.clone(),
            query_place_ids: sm.query_place_ids.clone(),
            params: serde_json::json!({
                "tolerance": cfg.ground_truth_tolerance,
                "tolerance_unit": if tracks[0].frame().is_some() { "m" } else { "route_pct" },
                "builder": serde_json::to_value(&gt_params).unwrap_or_default(),
                // Where the place spans came from: the host's frames, or the method's own
                // places saved beside the matrix.
                "places": places_file.as_deref().unwrap_or("frames"),
            }),
        };
        let (gt_npy, _) = dir
            .add_ground_truth(&format!("gt_{name}"), &gt.data, &gt_side)
            .map_err(|e| err("results")(&e))?;
        vpr.push(to_vpr(&name, &report, npy, gt_npy));
    }
    let metrics_s = t_metrics.elapsed().as_secs_f64();
    let mut seeds = BTreeMap::new();
    seeds.insert("method".to_string(), cfg.seed);
    let provenance = Provenance {
        eventlab_version: env!("CARGO_PKG_VERSION").into(),
        plugins: vec![
            PluginProvenance {
                name: baseline_plugin.meta.name.clone(),
                kind: "baseline".into(),
                version: baseline_plugin.meta.version.clone(),
                api_version: baseline_plugin.meta.api_version.clone(),
            },
            PluginProvenance {
                name: dataset_meta.name.clone(),
                kind: "dataset".into(),
                version: dataset_meta.version.clone(),
                api_version: dataset_meta.api_version.clone(),
            },
        ],
        config_hash: key.hex(),
        config: resolved,
        data_files: traverses
            .iter()
            .map(|t| FileChecksum {
                path: t.prepared.events_path.display().to_string(),
                sha256: t.sha256.clone(),
            })
            .collect(),
        upstream_commits: Default::default(),
        seeds,
        host_name: std::fs::read_to_string("/etc/hostname")
            .map(|s| s.trim().to_string())
            .unwrap_or_default(),
        started_utc: eventlab_results::utc_rfc3339(started),
        finished_utc: eventlab_results::utc_rfc3339(std::time::SystemTime::now()),
        status: RunStatus::Ok,
        log_path: None,
    };
    let timings = StageTimings {
        data_s: Some(data_s),
        frames_s: Some(frames_s),
        ground_truth_s: Some(gt_s),
        method_s: Some(method_s),
        metrics_s: Some(metrics_s),
    };
    let record = RunRecord::new(identity, Metrics { vpr, slam: None }, timings, provenance);
    let committed = dir.commit(record.clone()).map_err(|e| err("results")(&e))?;
    let _ = method.cleanup(&ctx);
    Ok(RunOutcome {
        dir: committed.path,
        record,
    })
}

/// The frame parameters as the results store labels them (flat, with units in the names).
/// Id → place for a method's own places (ids were checked unique).
fn method_lookup(
    places: &[eventlab_plugin_api::types::MethodPlace],
) -> std::collections::HashMap<u32, Place> {
    places
        .iter()
        .map(|p| {
            let place = Place {
                id: p.id,
                t_start: p.t_start,
                t_end: p.t_end,
                n_events: p.n_events,
            };
            (p.id, place)
        })
        .collect()
}

fn record_params(p: &FrameParams) -> serde_json::Map<String, serde_json::Value> {
    let mut m = serde_json::Map::new();
    m.insert("generator".into(), "frames".into());
    match p.mode {
        FrameMode::TimeWindow { window_ms } => m.insert("window_ms".into(), window_ms.into()),
        FrameMode::EventCount { events_per_frame } => {
            m.insert("events_per_frame".into(), events_per_frame.into())
        }
    };
    let (StartOffset::AfterFirstEvent(q) | StartOffset::Absolute(q)) = p.start_offset;
    m.insert("offset_s".into(), q.seconds().into());
    if matches!(p.start_offset, StartOffset::Absolute(_)) {
        m.insert("offset_absolute".into(), true.into());
    }
    m.insert(
        "polarity".into(),
        match p.polarity {
            PolarityMode::Split => "split",
            PolarityMode::Summed => "sum",
        }
        .into(),
    );
    let hot = match (&p.hot_pixels.list_file, &p.hot_pixels.detect) {
        (None, None) => "off".to_string(),
        (Some(_), None) => "list".to_string(),
        (None, Some(d)) => format!("detect{}", d.max_count_over_median),
        (Some(_), Some(d)) => format!("list+detect{}", d.max_count_over_median),
    };
    m.insert("hot_pixels".into(), hot.into());
    m.insert("filter_places_sec".into(), p.filter_places_sec.into());
    m
}

fn to_vpr(name: &str, r: &MetricsReport, matrix_file: String, gt_file: String) -> VprMetrics {
    VprMetrics {
        matrix: name.into(),
        recall_at_k: r
            .recall_at_k
            .as_ref()
            .map(|v| {
                v.iter()
                    .map(|x| RecallAtK {
                        k: x.k as u32,
                        optimistic: x.optimistic,
                        pessimistic: x.pessimistic,
                        hits_optimistic: Some(x.hits_optimistic),
                        hits_pessimistic: Some(x.hits_pessimistic),
                    })
                    .collect()
            })
            .unwrap_or_default(),
        pr_curve: r
            .pr_curve
            .as_ref()
            .map(|c| {
                c.precision
                    .iter()
                    .zip(&c.recall)
                    .enumerate()
                    .map(|(i, (p, rc))| PrPoint {
                        threshold: i.checked_sub(1).and_then(|j| c.thresholds.get(j)).copied(),
                        precision: *p,
                        recall: *rc,
                    })
                    .collect()
            })
            .unwrap_or_default(),
        pr_auc: r.pr_auc.unwrap_or(f64::NAN),
        n_ref: r.n_ref,
        n_query: r.n_query,
        n_query_with_match: Some(r.n_queries_with_positive),
        matrix_file: Some(matrix_file),
        ground_truth_file: Some(gt_file),
        kind: Some(r.kind),
        n_nan_scores: Some(r.n_nan_scores),
        recall_at_100_precision: r.recall_at_100_precision,
        precision_at_100_recall: r.precision_at_100_recall,
        unavailable_reason: r.unavailable_reason.clone(),
    }
}
