//! The method's parameters, with their defaults in `sparse_event.yaml` (embedded).
//!
//! Why typed and strict: a misspelt key in a user's YAML must be an error naming the key,
//! not a silently ignored option that changes the published numbers. Frame parameters
//! (upstream `-l`, `-lf`, `-ec`: frame length or event count of the all-pixel frames) and
//! ground-truth tolerances (`-gtp`, `-gtm`) are the host's, shared by every method, so they
//! are not here. Upstream's `-uf` (DAVIS APS frames) has no counterpart: eventlab's frames
//! are event frames.

use eventlab_matching::{DistanceMetric, SequenceVariant};
use serde::{Deserialize, Serialize};

use crate::error::SparseEventError;

/// The defaults, as shipped.
pub const DEFAULT_YAML: &str = include_str!("../sparse_event.yaml");

/// The seed used when neither the parameters nor a host give one.
pub const DEFAULT_SEED: u64 = 42;

/// One sequence length or several (upstream's `-s` takes a list).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum SequenceLengths {
    /// A single length.
    One(usize),
    /// Several lengths, each evaluated.
    Many(Vec<usize>),
}

impl SequenceLengths {
    /// The lengths as a list.
    pub fn as_vec(&self) -> Vec<usize> {
        match self {
            Self::One(l) => vec![*l],
            Self::Many(v) => v.clone(),
        }
    }
}

/// Parameters of Sparse-Event-VPR (see `sparse_event.yaml` for each key's meaning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SparseEventParams {
    /// Sequence length(s); 1 disables the sequence matcher for that entry.
    pub sequence_length: SequenceLengths,
    /// `valid`, `centred_zero` or `replicate`.
    pub sequence_variant: String,
    /// Number of sparse pixels.
    pub num_target_pixels: usize,
    /// Sample by reference activity (true) or uniformly.
    pub use_saliency: bool,
    /// Suppress likely hot pixels (mean + 2 std) before sampling.
    pub outlier_correction: bool,
    /// Burst clipping threshold (counts above are set to it).
    pub burst_threshold: u32,
    /// Minimum distance (exclusive) between accepted pixels.
    pub local_suppression_radius: f64,
    /// Consecutive rejections after which sampling fails.
    pub max_consecutive_rejections: usize,
    /// Constant-event-count sparse frames of `multiplier_factor * num_target_pixels` events.
    pub multiplier_factor: Option<u32>,
    /// `l1`, `l2` or `cosine`.
    pub metric: String,
    /// Seed of the pixel sampler; `None` (YAML `null`) uses the run's seed from the host, or
    /// [`DEFAULT_SEED`] when the algorithm is called as a library.
    pub seed: Option<u64>,
}

impl Default for SparseEventParams {
    fn default() -> Self {
        // The embedded YAML is part of the crate and is checked by a unit test.
        Self::from_yaml(DEFAULT_YAML)
            .unwrap_or_else(|e| panic!("embedded sparse_event.yaml is invalid: {e}"))
    }
}

impl SparseEventParams {
    /// Parses a complete parameter set from YAML.
    pub fn from_yaml(text: &str) -> Result<Self, SparseEventError> {
        let p: Self =
            serde_saphyr::from_str(text).map_err(|e| SparseEventError::Params(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// The seed the pixels are drawn with.
    pub fn effective_seed(&self) -> u64 {
        self.seed.unwrap_or(DEFAULT_SEED)
    }

    /// The sequence variant, parsed.
    pub fn variant(&self) -> Result<SequenceVariant, SparseEventError> {
        Ok(self.sequence_variant.parse()?)
    }

    /// The descriptor metric, parsed (`mean_absolute` is not offered: upstream has no such option).
    pub fn distance_metric(&self) -> Result<DistanceMetric, SparseEventError> {
        match self.metric.as_str() {
            "l1" | "cityblock" => Ok(DistanceMetric::L1),
            "l2" | "euclidean" => Ok(DistanceMetric::L2),
            "cosine" => Ok(DistanceMetric::Cosine),
            other => Err(SparseEventError::Params(format!(
                "metric: unknown value {other:?}, expected l1 (cityblock), l2 (euclidean) or cosine"
            ))),
        }
    }

    /// Checks every value's range; the message names the key.
    pub fn validate(&self) -> Result<(), SparseEventError> {
        let bad = |m: String| Err(SparseEventError::Params(m));
        let lengths = self.sequence_length.as_vec();
        if lengths.is_empty() || lengths.contains(&0) {
            return bad(format!(
                "sequence_length: {lengths:?} must be one or more lengths >= 1"
            ));
        }
        self.variant()?;
        self.distance_metric()?;
        if self.num_target_pixels == 0 {
            return bad("num_target_pixels: must be at least 1".into());
        }
        if self.burst_threshold == 0 {
            return bad("burst_threshold: must be at least 1 (0 would erase every event)".into());
        }
        if !(self.local_suppression_radius.is_finite() && self.local_suppression_radius >= 0.0) {
            return bad(format!(
                "local_suppression_radius: {} must be a finite number >= 0",
                self.local_suppression_radius
            ));
        }
        if self.multiplier_factor == Some(0) {
            return bad("multiplier_factor: must be null or at least 1".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_parse_and_match_upstream() {
        let p = SparseEventParams::default();
        assert_eq!(p.sequence_length.as_vec(), vec![10]);
        assert_eq!(p.num_target_pixels, 150);
        assert!(p.use_saliency && p.outlier_correction);
        assert_eq!(
            (
                p.burst_threshold,
                p.local_suppression_radius,
                p.max_consecutive_rejections
            ),
            (10, 7.0, 100)
        );
        assert_eq!(p.multiplier_factor, None);
        assert_eq!((p.seed, p.effective_seed()), (None, DEFAULT_SEED));
        assert_eq!(p.variant().unwrap(), SequenceVariant::Valid);
        assert_eq!(p.distance_metric().unwrap(), DistanceMetric::L1);
    }

    #[test]
    fn bad_yaml_names_the_key() {
        let typo = DEFAULT_YAML.replace("use_saliency", "use_salency");
        let e = SparseEventParams::from_yaml(&typo).unwrap_err().to_string();
        assert!(e.contains("use_salency"), "{e}");
        let zero = DEFAULT_YAML.replace("sequence_length: 10", "sequence_length: [10, 0]");
        assert!(SparseEventParams::from_yaml(&zero)
            .unwrap_err()
            .to_string()
            .contains("sequence_length"));
        let list = DEFAULT_YAML.replace("sequence_length: 10", "sequence_length: [1, 5, 10]");
        assert_eq!(
            SparseEventParams::from_yaml(&list)
                .unwrap()
                .sequence_length
                .as_vec(),
            vec![1, 5, 10]
        );
        let metric = DEFAULT_YAML.replace("metric: l1", "metric: manhattan");
        assert!(SparseEventParams::from_yaml(&metric)
            .unwrap_err()
            .to_string()
            .contains("metric"));
    }
}
