//! Checks a parsed batch file beyond what the types enforce; every message names the key.

use std::path::Path;

use crate::error::BatchError;
use crate::schema::BatchFile;

/// Returns the first problem of `file` (read from `path`).
pub fn validate(path: &Path, file: &BatchFile) -> Result<(), BatchError> {
    let fail = |key: String, msg: &str| Err(BatchError::schema(path, format!("{key}: {msg}")));
    if file.batch_experiments.is_empty() {
        return fail(
            "batch_experiments".into(),
            "the list is empty: give at least one experiment",
        );
    }
    if file.local.jobs == Some(0) {
        return fail("local.jobs".into(), "must be at least 1");
    }
    if file.slurm.cpus_per_task == 0 {
        return fail("slurm.cpus_per_task".into(), "must be at least 1");
    }
    if file.slurm.max_parallel == Some(0) {
        return fail("slurm.max_parallel".into(), "must be at least 1");
    }
    for (i, exp) in file.batch_experiments.iter().enumerate() {
        let at = |k: &str| format!("batch_experiments[{i}].{k}");
        for (key, value) in [("dataset", &exp.dataset), ("reference", &exp.reference)] {
            check_name(path, &at(key), value)?;
        }
        for (key, list) in [("queries", &exp.queries), ("baselines", &exp.baselines)] {
            if list.is_empty() {
                return fail(at(key), "the list is empty");
            }
            for (j, name) in list.iter().enumerate() {
                check_name(path, &format!("{}[{j}]", at(key)), name)?;
                if list[..j].contains(name) {
                    return fail(
                        format!("{}[{j}]", at(key)),
                        &format!("{name:?} is listed twice"),
                    );
                }
            }
        }
        let cfg = &exp.config;
        if cfg.gps_tolerance.is_some() || cfg.timewindows.as_ref().is_some_and(|w| w.gps_tolerance)
        {
            return fail(at("config.gps_tolerance"), "the original wrote this key but never read it; the ground-truth match distance is `ground_truth_tolerance` (metres)");
        }
        if cfg.reconstruction_model.is_some() {
            return fail(at("config.reconstruction_model"), "frame reconstruction (E2VID/FireNet) is not available in eventlab; remove the key and use frame_generator: frames");
        }
        if let Some(g) = &cfg.frame_generator {
            if g != "frames" {
                return fail(
                    at("config.frame_generator"),
                    &format!("{g:?} is not available; the only frame generator is \"frames\""),
                );
            }
        }
        if let Some(list) = cfg.timewindows.as_ref().and_then(|w| w.list.as_ref()) {
            for (j, w) in list.iter().enumerate() {
                if !(w.is_finite() && *w > 0.0) {
                    return fail(
                        format!("{}[{j}]", at("config.timewindows")),
                        &format!("{w} is not a positive number of milliseconds"),
                    );
                }
            }
        }
        let events = cfg
            .num_events
            .iter()
            .chain(cfg.timewindows.as_ref().and_then(|w| w.num_events.as_ref()));
        for list in events {
            if list.contains(&0) {
                return fail(at("config.num_events"), "event counts must be at least 1");
            }
        }
        if cfg.num_events.is_some()
            && cfg
                .timewindows
                .as_ref()
                .is_some_and(|w| w.num_events.is_some())
        {
            return fail(at("config"), "num_events is given both as config.num_events and config.timewindows.num_events; keep one");
        }
        for (name, params) in &exp.baseline_config.0 {
            if !exp.baselines.contains(name) {
                return fail(
                    at("baseline_config"),
                    &format!(
                        "{name:?} is not one of this experiment's baselines ({})",
                        exp.baselines.join(", ")
                    ),
                );
            }
            for key in params.keys() {
                if key.is_empty() || key.contains('.') || key.contains('=') {
                    return fail(
                        format!("{}.{name}", at("baseline_config")),
                        &format!("parameter name {key:?} must be non-empty without '.' or '='"),
                    );
                }
            }
        }
    }
    Ok(())
}

fn check_name(path: &Path, key: &str, value: &str) -> Result<(), BatchError> {
    eventlab_results::layout::check_component("name", value)
        .map_err(|e| BatchError::schema(path, format!("{key}: {e}")))
}
