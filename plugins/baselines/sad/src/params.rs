//! The SAD baseline's parameters, with defaults in `sad.yaml` (embedded).

use eventlab_matching::{DistanceMetric, SequenceVariant};
use serde::{Deserialize, Serialize};

use crate::error::SadError;

/// The defaults, as shipped.
pub const DEFAULT_YAML: &str = include_str!("../sad.yaml");

/// How each downsampled image is normalised before comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Normalisation {
    /// Raw area-averaged counts.
    None,
    /// Each `patch_size` square patch to zero mean and unit (population) std (SeqSLAM).
    Patch,
    /// The whole image to zero mean and unit std.
    Frame,
}

/// Parameters of the SAD baseline (see `sad.yaml` for each key's meaning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SadParams {
    /// Output width and height.
    pub resolution: [u16; 2],
    /// Normalisation of each image.
    pub normalisation: Normalisation,
    /// Patch side for [`Normalisation::Patch`].
    pub patch_size: u16,
    /// `mean_absolute` or `l1`.
    pub metric: String,
    /// Sequence filter length (1 = off).
    pub sequence_length: usize,
    /// `valid`, `centred_zero` or `replicate`.
    pub sequence_variant: String,
}

impl Default for SadParams {
    fn default() -> Self {
        // The embedded YAML is part of the crate and is checked by a unit test.
        Self::from_yaml(DEFAULT_YAML)
            .unwrap_or_else(|e| panic!("embedded sad.yaml is invalid: {e}"))
    }
}

impl SadParams {
    /// Parses a complete parameter set from YAML.
    pub fn from_yaml(text: &str) -> Result<Self, SadError> {
        let p: Self = serde_saphyr::from_str(text).map_err(|e| SadError::Params(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// The distance metric, parsed.
    pub fn distance_metric(&self) -> Result<DistanceMetric, SadError> {
        match self.metric.as_str() {
            "mean_absolute" => Ok(DistanceMetric::MeanAbsolute),
            "l1" | "sad" => Ok(DistanceMetric::L1),
            other => Err(SadError::Params(format!(
                "metric: unknown value {other:?}, expected mean_absolute or l1"
            ))),
        }
    }

    /// The sequence variant, parsed.
    pub fn variant(&self) -> Result<SequenceVariant, SadError> {
        Ok(self.sequence_variant.parse()?)
    }

    /// Checks every value's range; the message names the key.
    pub fn validate(&self) -> Result<(), SadError> {
        if self.resolution[0] == 0 || self.resolution[1] == 0 {
            return Err(SadError::Params(format!(
                "resolution: {}x{} must be at least 1x1",
                self.resolution[0], self.resolution[1]
            )));
        }
        if self.normalisation == Normalisation::Patch && self.patch_size < 2 {
            return Err(SadError::Params(format!(
                "patch_size: {} must be at least 2 for patch normalisation",
                self.patch_size
            )));
        }
        if self.sequence_length == 0 {
            return Err(SadError::Params(
                "sequence_length: must be at least 1 (1 = off)".into(),
            ));
        }
        self.distance_metric()?;
        self.variant()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_parse() {
        let p = SadParams::default();
        assert_eq!(p.resolution, [32, 24]);
        assert_eq!(p.normalisation, Normalisation::Patch);
        assert_eq!((p.patch_size, p.sequence_length), (8, 10));
        assert_eq!(p.distance_metric().unwrap(), DistanceMetric::MeanAbsolute);
    }

    #[test]
    fn bad_values_name_the_key() {
        let e = SadParams::from_yaml(&DEFAULT_YAML.replace("patch_size: 8", "patch_size: 1"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("patch_size"), "{e}");
        let e = SadParams::from_yaml(
            &DEFAULT_YAML.replace("normalisation: patch", "normalisation: zscore"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("zscore"), "{e}");
        let e = SadParams::from_yaml(&format!("{DEFAULT_YAML}\nresolutoin: [1, 2]\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("resolutoin"), "{e}");
    }
}
