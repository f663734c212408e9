//! LENS end to end over [`FrameAccess`]: sample the frames, train on (or load a model for)
//! the reference traverse, run every query frame through the spiking network, and return
//! the spike-count similarity matrix with its sequence-filtered version.

use std::path::{Path, PathBuf};

use eventlab_core::{FrameAccess, MatrixKind, ScoreMatrix};
use rayon::prelude::*;

use crate::cache::{inputs_digest, model_key, CacheEntry};
use crate::error::LensError;
use crate::model::LensModel;
use crate::params::LensParams;
use crate::preprocess::{spike_probabilities, training_input, SamplingGrid};
use crate::rng::{Rng, STREAM_TRAINING};
use crate::sequence::lens_sequence_filter;
use crate::simulate::{IafNetwork, RateCoder};
use crate::train::{train, LayerConfig, TrainingConfig};

/// The sampled 8-bit pixels of every frame of a traverse, with the frames' place ids.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SampledTraverse {
    /// Place id of each frame.
    pub place_ids: Vec<u32>,
    /// Sampled pixels of each frame (`grid.n_inputs()` bytes).
    pub pixels: Vec<Vec<u8>>,
    /// The grid used.
    pub grid: SamplingGrid,
}

/// Reads and samples every frame of `frames` (`traverse` names it in errors).
pub fn sample_traverse(
    frames: &mut dyn FrameAccess,
    params: &LensParams,
    traverse: &'static str,
) -> Result<SampledTraverse, LensError> {
    if frames.is_empty() {
        return Err(LensError::EmptyTraverse(traverse));
    }
    let grid = SamplingGrid::new(frames.sensor(), params)
        .map_err(|source| LensError::Grid { traverse, source })?;
    let mut buf = Vec::new();
    let mut place_ids = Vec::with_capacity(frames.len());
    let mut pixels = Vec::with_capacity(frames.len());
    for i in 0..frames.len() {
        frames
            .read_summed(i, &mut buf)
            .map_err(|source| LensError::Frames {
                traverse,
                frame: i,
                source,
            })?;
        if buf.len() != frames.sensor().pixels() {
            return Err(LensError::Frames {
                traverse,
                frame: i,
                source: eventlab_core::FrameAccessError(format!(
                    "frame has {} pixels, the {} sensor has {}",
                    buf.len(),
                    frames.sensor(),
                    frames.sensor().pixels()
                )),
            });
        }
        let mut s = Vec::new();
        grid.sample(&buf, &mut s);
        pixels.push(s);
        place_ids.push(frames.place(i).id);
    }
    Ok(SampledTraverse {
        place_ids,
        pixels,
        grid,
    })
}

/// Feature layer size: upstream's `int(input × feature_multiplier)`.
pub fn feature_size(n_input: usize, params: &LensParams) -> usize {
    (n_input as f64 * params.feature_multiplier) as usize
}

/// The two layer configurations for `n_input` inputs and `n_places` reference places.
pub fn training_config(params: &LensParams, n_input: usize, n_places: usize) -> TrainingConfig {
    let p = params;
    let n_feature = feature_size(n_input, p);
    TrainingConfig {
        feature: LayerConfig {
            n_in: n_input,
            n_out: n_feature,
            thr_range: (p.thr_l_feat, p.thr_h_feat),
            fire_range: (p.fire_l_feat, p.fire_h_feat),
            ip_rate: p.ip_rate_feat,
            stdp_rate: p.stdp_rate_feat,
            p_exc: p.f_exc,
            p_inh: p.f_inh,
            spike_forcing: false,
        },
        output: LayerConfig {
            n_in: n_feature,
            n_out: n_places,
            thr_range: (p.thr_l_out, p.thr_h_out),
            fire_range: (p.fire_l_out, p.fire_h_out),
            ip_rate: p.ip_rate_out,
            stdp_rate: p.stdp_rate_out,
            p_exc: p.o_exc,
            p_inh: p.o_inh,
            spike_forcing: true,
        },
        epoch_feat: p.epoch_feat,
        epoch_out: p.epoch_out,
    }
}

/// Trains a model on a sampled reference traverse (seeded by `params.seed`).
pub fn train_on(reference: &SampledTraverse, params: &LensParams) -> Result<LensModel, LensError> {
    params.validate()?;
    let n_input = reference.grid.n_inputs();
    if feature_size(n_input, params) == 0 {
        return Err(LensError::Params(crate::params::InvalidParams(format!(
            "feature layer would have 0 neurons ({n_input} inputs x feature_multiplier {})",
            params.feature_multiplier
        ))));
    }
    let inputs: Vec<Vec<f32>> = reference.pixels.iter().map(|p| training_input(p)).collect();
    let config = training_config(params, n_input, reference.pixels.len());
    let mut rng = Rng::new(params.seed(), STREAM_TRAINING);
    Ok(train(&inputs, &config, &mut rng))
}

/// Where the model of a run came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ModelSource {
    /// Trained now; saved to `cached` when a cache folder was given.
    Trained {
        /// The cache entry written, if any.
        cached: Option<PathBuf>,
    },
    /// Read from the cache.
    Cache(PathBuf),
    /// Read from a user-given weight file (`params.weights`).
    File(PathBuf),
}

/// The model for `reference`: the user's weight file, else a cached one, else trained
/// (and cached in `cache_dir` when given).
pub fn obtain_model(
    reference: &SampledTraverse,
    params: &LensParams,
    cache_dir: Option<&Path>,
) -> Result<(LensModel, ModelSource), LensError> {
    let n_input = reference.grid.n_inputs();
    let n_places = reference.pixels.len();
    if let Some(path) = &params.weights {
        let model = LensModel::load(path)?;
        check_fits(&model, n_input, n_places)?;
        return Ok((model, ModelSource::File(path.clone())));
    }
    let Some(dir) = cache_dir else {
        return Ok((
            train_on(reference, params)?,
            ModelSource::Trained { cached: None },
        ));
    };
    let key = model_key(
        params,
        &reference.place_ids,
        &inputs_digest(&reference.pixels),
    );
    let entry = CacheEntry::new(dir, &key);
    if let Some(model) = entry.load(n_input, feature_size(n_input, params), n_places) {
        return Ok((model, ModelSource::Cache(entry.weights)));
    }
    let model = train_on(reference, params)?;
    entry.store(&model, &key, params.seed())?;
    Ok((
        model,
        ModelSource::Trained {
            cached: Some(entry.weights),
        },
    ))
}

fn check_fits(model: &LensModel, n_input: usize, n_places: usize) -> Result<(), LensError> {
    if model.n_input != n_input {
        return Err(LensError::ModelMismatch(format!(
            "the model has {} inputs but the sampling grid gives {n_input} (check dims, roi and version)",
            model.n_input
        )));
    }
    if model.n_output != n_places {
        return Err(LensError::ModelMismatch(format!(
            "the model has {} output neurons (reference places) but the reference traverse has {n_places} frames",
            model.n_output
        )));
    }
    Ok(())
}

/// Spike counts of every query frame: the similarity matrix [n_ref, n_query], named `raw`,
/// with the reference and query place ids.
pub fn infer(
    model: &LensModel,
    query: &SampledTraverse,
    ref_place_ids: &[u32],
    params: &LensParams,
) -> Result<ScoreMatrix, LensError> {
    check_fits(model, query.grid.n_inputs(), ref_place_ids.len())?;
    let coder = RateCoder::new(params.seed(), params.timebin as usize, model.n_input);
    let probs: Vec<Vec<f32>> = query
        .pixels
        .iter()
        .map(|p| spike_probabilities(p))
        .collect();
    let net = IafNetwork::new(model);
    let columns: Vec<Vec<f32>> = if params.carry_membrane {
        // Upstream's state carries over from frame to frame: strictly sequential.
        let mut state = net.rest_state();
        probs
            .iter()
            .map(|p| net.run(&mut state, p, &coder))
            .collect()
    } else {
        probs
            .par_iter()
            .map(|p| net.run(&mut net.rest_state(), p, &coder))
            .collect()
    };
    let (n_ref, n_query) = (model.n_output, columns.len());
    let mut data = vec![0.0f32; n_ref * n_query];
    for (q, col) in columns.iter().enumerate() {
        for (r, &v) in col.iter().enumerate() {
            data[r * n_query + q] = v;
        }
    }
    let mut m = ScoreMatrix::new(n_ref, n_query, data, MatrixKind::Similarity);
    m.ref_place_ids = ref_place_ids.to_vec();
    m.query_place_ids = query.place_ids.clone();
    m.name = "raw".into();
    Ok(m)
}

/// Everything a LENS run produces.
#[derive(Debug, Clone)]
pub struct LensOutput {
    /// Output spike counts [n_ref, n_query] (similarity).
    pub raw: ScoreMatrix,
    /// The sequence-filtered matrix (complete runs only), unless `sequence_length` is 0.
    pub sequence: Option<ScoreMatrix>,
    /// The model used.
    pub model: LensModel,
    /// Where it came from.
    pub source: ModelSource,
    /// The seed of every random draw.
    pub seed: u64,
}

/// Runs LENS: model for `reference` (see [`obtain_model`]), then inference on `query`.
pub fn run(
    reference: &mut dyn FrameAccess,
    query: &mut dyn FrameAccess,
    params: &LensParams,
    cache_dir: Option<&Path>,
) -> Result<LensOutput, LensError> {
    params.validate()?;
    let reference = sample_traverse(reference, params, "reference")?;
    let query = sample_traverse(query, params, "query")?;
    let (model, source) = obtain_model(&reference, params, cache_dir)?;
    let raw = infer(&model, &query, &reference.place_ids, params)?;
    let l = params.sequence_length;
    let sequence = if l > 0 {
        Some(lens_sequence_filter(&raw, l, params.version)?)
    } else {
        None
    };
    Ok(LensOutput {
        raw,
        sequence,
        model,
        source,
        seed: params.seed(),
    })
}
