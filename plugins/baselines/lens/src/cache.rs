//! The trained-model cache: one `.pth` per key, beside a JSON record of what made it.
//!
//! Training is the slow part of LENS (128 epochs per layer by default), and the same
//! reference is used against many queries. The key covers everything that changes the
//! trained weights: a digest of the exact training inputs (the sampled 8-bit pixels of
//! every reference frame, in order, which subsumes the frames file's checksum, ROI, dims and
//! version), the place ids, every training parameter, the upstream version and the seed.
//! Inference-only parameters (timebin, sequence length, membrane carry-over) are not in it.

use std::path::{Path, PathBuf};

use eventlab_core::cache_key::CacheKey;
use serde::Serialize;
use sha2::{Digest, Sha256};

use crate::error::LensError;
use crate::model::LensModel;
use crate::params::{LensParams, LensVersion, Roi};

/// Format version of cache entries; bump when the training code changes its results.
pub const CACHE_FORMAT: u32 = 1;

/// The training parameters, as they enter the key.
#[derive(Debug, Serialize)]
struct TrainingKey<'a> {
    version: LensVersion,
    dims: [u16; 2],
    roi: Option<Roi>,
    feature_multiplier: f64,
    seed: u64,
    epochs: [u32; 2],
    feature: [f64; 8],
    output: [f64; 8],
    place_ids: &'a [u32],
}

/// SHA-256 over the sampled training pixels (frame count, then each frame's bytes).
pub fn inputs_digest(sampled: &[Vec<u8>]) -> String {
    let mut h = Sha256::new();
    h.update((sampled.len() as u64).to_le_bytes());
    for s in sampled {
        h.update((s.len() as u64).to_le_bytes());
        h.update(s);
    }
    hex::encode(h.finalize())
}

/// The cache key of a model trained with `params` on these inputs.
pub fn model_key(params: &LensParams, place_ids: &[u32], inputs_digest: &str) -> CacheKey {
    let p = params;
    let key = TrainingKey {
        version: p.version,
        dims: p.dims,
        roi: p.roi,
        feature_multiplier: p.feature_multiplier,
        seed: p.seed(),
        epochs: [p.epoch_feat, p.epoch_out],
        feature: [
            p.thr_l_feat,
            p.thr_h_feat,
            p.fire_l_feat,
            p.fire_h_feat,
            p.ip_rate_feat,
            p.stdp_rate_feat,
            p.f_exc,
            p.f_inh,
        ],
        output: [
            p.thr_l_out,
            p.thr_h_out,
            p.fire_l_out,
            p.fire_h_out,
            p.ip_rate_out,
            p.stdp_rate_out,
            p.o_exc,
            p.o_inh,
        ],
        place_ids,
    };
    CacheKey::new("lens-model", CACHE_FORMAT)
        .part("inputs_sha256", &inputs_digest)
        .part("training", &key)
}

/// The files of one cache entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CacheEntry {
    /// The weights, in upstream's `.pth` format.
    pub weights: PathBuf,
    /// The provenance record (the key's canonical text and the seed).
    pub record: PathBuf,
}

impl CacheEntry {
    /// The entry for `key` in `dir`.
    pub fn new(dir: &Path, key: &CacheKey) -> Self {
        let stem = format!("lens-{}", key.short());
        Self {
            weights: dir.join(format!("{stem}.pth")),
            record: dir.join(format!("{stem}.json")),
        }
    }

    /// The cached model if present, readable and of the expected shape.
    pub fn load(&self, n_input: usize, n_feature: usize, n_output: usize) -> Option<LensModel> {
        if !self.weights.is_file() || !self.record.is_file() {
            return None;
        }
        let m = LensModel::load(&self.weights).ok()?;
        (m.n_input == n_input && m.n_feature == n_feature && m.n_output == n_output).then_some(m)
    }

    /// Stores `model` (weights first, then the record, each atomically: a record exists only
    /// beside complete weights).
    pub fn store(&self, model: &LensModel, key: &CacheKey, seed: u64) -> Result<(), LensError> {
        model.save(&self.weights)?;
        let record = serde_json::json!({
            "key": key.hex(),
            "canonical": key.canonical_text(),
            "seed": seed,
            "format": "torch state dict (upstream LENS key names), float32",
        });
        let text = serde_json::to_string_pretty(&record).map_err(|e| LensError::Cache {
            path: self.record.clone(),
            reason: e.to_string(),
        })?;
        eventlab_core::atomic::write_bytes(&self.record, text.as_bytes()).map_err(|e| {
            LensError::Cache {
                path: self.record.clone(),
                reason: e.to_string(),
            }
        })
    }
}
