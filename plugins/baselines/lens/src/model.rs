//! The trained LENS network: two weight matrices and their (training-only) thresholds.
//!
//! Names and shapes follow upstream's state dict (MM1.3), so a model converts to and from
//! a `.pth` file without renaming: `feature_layer.w.weight` [feature, input],
//! `feature_layer.thr` [1, feature], `output_layer.w.weight` [output, feature],
//! `output_layer.thr` [1, output]. One output neuron per reference place.

use std::path::Path;

use crate::torch::{self, StateDict, Tensor, WeightFault, WeightFileError};

/// State-dict key of the feature layer's weights.
pub const KEY_FEATURE_W: &str = "feature_layer.w.weight";
/// State-dict key of the feature layer's thresholds.
pub const KEY_FEATURE_THR: &str = "feature_layer.thr";
/// State-dict key of the output layer's weights.
pub const KEY_OUTPUT_W: &str = "output_layer.w.weight";
/// State-dict key of the output layer's thresholds.
pub const KEY_OUTPUT_THR: &str = "output_layer.thr";

/// A LENS network.
#[derive(Debug, Clone, PartialEq)]
pub struct LensModel {
    /// Input neurons (sampled pixels).
    pub n_input: usize,
    /// Feature neurons.
    pub n_feature: usize,
    /// Output neurons (reference places).
    pub n_output: usize,
    /// Feature weights, row-major [n_feature, n_input].
    pub w_feature: Vec<f32>,
    /// Feature thresholds (used only in training).
    pub thr_feature: Vec<f32>,
    /// Output weights, row-major [n_output, n_feature].
    pub w_output: Vec<f32>,
    /// Output thresholds (used only in training).
    pub thr_output: Vec<f32>,
}

impl LensModel {
    /// Upstream's file name for this model: `{reference}_LENS_IN{input}_FN{feature}_DB{places}.pth`.
    pub fn upstream_file_name(&self, reference: &str) -> String {
        format!(
            "{reference}_LENS_IN{}_FN{}_DB{}.pth",
            self.n_input, self.n_feature, self.n_output
        )
    }

    /// The model in a state dict (upstream key names and order).
    pub fn to_state_dict(&self) -> StateDict {
        let t = |shape: Vec<usize>, data: &[f32]| Tensor {
            shape,
            data: data.to_vec(),
        };
        StateDict {
            entries: vec![
                (
                    KEY_FEATURE_THR.into(),
                    t(vec![1, self.n_feature], &self.thr_feature),
                ),
                (
                    KEY_FEATURE_W.into(),
                    t(vec![self.n_feature, self.n_input], &self.w_feature),
                ),
                (
                    KEY_OUTPUT_THR.into(),
                    t(vec![1, self.n_output], &self.thr_output),
                ),
                (
                    KEY_OUTPUT_W.into(),
                    t(vec![self.n_output, self.n_feature], &self.w_output),
                ),
            ],
        }
    }

    /// The model in a state dict; thresholds may be absent (they are zero-filled: inference
    /// never uses them, and upstream loads with `strict=False`).
    pub fn from_state_dict(sd: &StateDict) -> Result<Self, WeightFault> {
        let fmt = |m: String| WeightFault::Format(m);
        let matrix = |key: &str| -> Result<(usize, usize, Vec<f32>), WeightFault> {
            let t = sd.get(key).ok_or_else(|| {
                let have: Vec<&str> = sd.entries.iter().map(|(n, _)| n.as_str()).collect();
                fmt(format!(
                    "no tensor {key:?} (the file has {have:?}); is this a LENS model?"
                ))
            })?;
            match t.shape.as_slice() {
                [rows, cols] => Ok((*rows, *cols, t.data.clone())),
                other => Err(fmt(format!(
                    "{key} has shape {other:?}, expected 2 dimensions"
                ))),
            }
        };
        let (n_feature, n_input, w_feature) = matrix(KEY_FEATURE_W)?;
        let (n_output, n_feature2, w_output) = matrix(KEY_OUTPUT_W)?;
        if n_feature2 != n_feature {
            return Err(fmt(format!(
                "{KEY_OUTPUT_W} has {n_feature2} inputs but {KEY_FEATURE_W} has {n_feature} outputs"
            )));
        }
        let thr = |key: &str, n: usize| -> Result<Vec<f32>, WeightFault> {
            match sd.get(key) {
                None => Ok(vec![0.0; n]),
                Some(t) if t.data.len() == n => Ok(t.data.clone()),
                Some(t) => Err(fmt(format!(
                    "{key} has shape {:?}, expected [1, {n}]",
                    t.shape
                ))),
            }
        };
        let model = Self {
            n_input,
            n_feature,
            n_output,
            w_feature,
            thr_feature: thr(KEY_FEATURE_THR, n_feature)?,
            w_output,
            thr_output: thr(KEY_OUTPUT_THR, n_output)?,
        };
        if let Some(bad) = model
            .w_feature
            .iter()
            .chain(&model.w_output)
            .find(|v| !v.is_finite())
        {
            return Err(fmt(format!(
                "the weights contain a non-finite value ({bad})"
            )));
        }
        Ok(model)
    }

    /// Loads an upstream (or our) `.pth` file.
    pub fn load(path: &Path) -> Result<Self, WeightFileError> {
        let sd = torch::read_state_dict(path)?;
        Self::from_state_dict(&sd).map_err(|fault| WeightFileError {
            path: path.to_path_buf(),
            fault,
        })
    }

    /// Saves in upstream's format (readable by `torch.load` and LENS), atomically.
    pub fn save(&self, path: &Path) -> Result<(), WeightFileError> {
        let sd = self.to_state_dict();
        let entries: Vec<(&str, &Tensor)> =
            sd.entries.iter().map(|(n, t)| (n.as_str(), t)).collect();
        torch::write_state_dict(path, &entries)
    }
}
