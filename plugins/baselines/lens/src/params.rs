//! LENS parameters: one typed struct whose defaults are the embedded `lens.yaml`.
//!
//! Why YAML defaults rather than `Default` in code: the plugin's default file is the one
//! place a user reads to learn the knobs, and it cannot drift from what the code uses.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The default parameter file, embedded.
pub const DEFAULT_PARAMS_YAML: &str = include_str!("../lens.yaml");

/// Which upstream release's behaviour to follow where the two differ (UPSTREAM.md MM1.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
pub enum LensVersion {
    /// git HEAD `v0.1.1`: square kernel `roi / dims`, sampled pixel at `k/2 - 1` (Python
    /// index semantics), sequence label at offset `L - 2`.
    #[serde(rename = "0.1.1")]
    V0_1_1,
    /// lens-vpr 0.1.5: kernel by `calculate_best_conv_params`, sampled pixel at `k/2`,
    /// sequence label at offset `(L - 1) / 2`.
    #[serde(rename = "0.1.5")]
    V0_1_5,
}

impl std::fmt::Display for LensVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::V0_1_1 => "0.1.1",
            Self::V0_1_5 => "0.1.5",
        })
    }
}

/// A rectangle of sensor pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Roi {
    /// Left column.
    pub x: u16,
    /// Top row.
    pub y: u16,
    /// Width in pixels.
    pub width: u16,
    /// Height in pixels.
    pub height: u16,
}

/// Every LENS parameter; the defaults are `lens.yaml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LensParams {
    /// Upstream behaviour to follow where 0.1.1 and 0.1.5 differ.
    pub version: LensVersion,
    /// `[height, width]` of the grid of sampled pixels (one pixel per block of the ROI).
    pub dims: [u16; 2],
    /// Region of interest in sensor pixels; null = the whole frame.
    pub roi: Option<Roi>,
    /// Feature layer size = `int(input size × feature_multiplier)`.
    pub feature_multiplier: f64,
    /// Simulation steps of Bernoulli rate coding per query frame.
    pub timebin: u32,
    /// Diagonal sequence filter length (0 = no filtered matrix).
    pub sequence_length: usize,
    /// Seed of every random draw; null = the host's run seed (library default 50).
    pub seed: Option<u64>,
    /// Carry membrane potentials from one query frame to the next, as upstream does.
    pub carry_membrane: bool,
    /// An upstream LENS weight file (.pth) to use instead of training.
    pub weights: Option<PathBuf>,
    /// Feature layer training epochs.
    pub epoch_feat: u32,
    /// Output layer training epochs.
    pub epoch_out: u32,
    /// Feature layer: low end of the initial threshold range.
    pub thr_l_feat: f64,
    /// Feature layer: high end of the initial threshold range.
    pub thr_h_feat: f64,
    /// Feature layer: lowest target firing rate.
    pub fire_l_feat: f64,
    /// Feature layer: highest target firing rate.
    pub fire_h_feat: f64,
    /// Feature layer: intrinsic threshold plasticity rate (first step; then 2 × STDP rate, annealed).
    pub ip_rate_feat: f64,
    /// Feature layer: STDP learning rate.
    pub stdp_rate_feat: f64,
    /// Output layer: low end of the initial threshold range.
    pub thr_l_out: f64,
    /// Output layer: high end of the initial threshold range.
    pub thr_h_out: f64,
    /// Output layer: lowest target firing rate.
    pub fire_l_out: f64,
    /// Output layer: highest target firing rate.
    pub fire_h_out: f64,
    /// Output layer: intrinsic threshold plasticity rate (first step).
    pub ip_rate_out: f64,
    /// Output layer: spike-forcing learning rate.
    pub stdp_rate_out: f64,
    /// Feature layer: probability of an excitatory connection.
    pub f_exc: f64,
    /// Feature layer: probability of an inhibitory connection.
    pub f_inh: f64,
    /// Output layer: probability of an excitatory connection.
    pub o_exc: f64,
    /// Output layer: probability of an inhibitory connection.
    pub o_inh: f64,
}

/// The seed used when none is given: upstream's `torch.manual_seed(50)` before each frame.
pub const UPSTREAM_SEED: u64 = 50;

/// Parameters that do not make sense.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid LENS parameters: {0}")]
pub struct InvalidParams(pub String);

impl Default for LensParams {
    fn default() -> Self {
        // The embedded file is tested to parse (params::tests), so this cannot fail at run time.
        serde_saphyr::from_str(DEFAULT_PARAMS_YAML)
            .unwrap_or_else(|e| panic!("lens.yaml does not parse: {e}"))
    }
}

impl LensParams {
    /// Defaults overridden by the keys of a JSON object (unknown keys are errors).
    pub fn from_json_overrides(overrides: &serde_json::Value) -> Result<Self, InvalidParams> {
        let mut base =
            serde_json::to_value(Self::default()).map_err(|e| InvalidParams(e.to_string()))?;
        match (overrides, &mut base) {
            (serde_json::Value::Object(o), serde_json::Value::Object(b)) => {
                for (k, v) in o {
                    b.insert(k.clone(), v.clone());
                }
            }
            (serde_json::Value::Null, _) => {}
            _ => return Err(InvalidParams("parameters must be a mapping".into())),
        }
        let p: Self = serde_json::from_value(base).map_err(|e| InvalidParams(e.to_string()))?;
        p.validate()?;
        Ok(p)
    }

    /// The seed of every random draw: `seed`, or [`UPSTREAM_SEED`] when unset.
    pub fn seed(&self) -> u64 {
        self.seed.unwrap_or(UPSTREAM_SEED)
    }

    /// Checks ranges that serde cannot.
    pub fn validate(&self) -> Result<(), InvalidParams> {
        let bad = |m: String| Err(InvalidParams(m));
        if self.dims[0] == 0 || self.dims[1] == 0 {
            return bad(format!("dims must be at least [1, 1], got {:?}", self.dims));
        }
        if !(self.feature_multiplier.is_finite() && self.feature_multiplier > 0.0) {
            return bad(format!(
                "feature_multiplier must be positive, got {}",
                self.feature_multiplier
            ));
        }
        if self.timebin == 0 {
            return bad("timebin must be at least 1 simulation step".into());
        }
        if let Some(r) = self.roi {
            if r.width == 0 || r.height == 0 {
                return bad(format!(
                    "roi must not be empty, got {}x{}",
                    r.width, r.height
                ));
            }
        }
        for (name, p) in [
            ("f_exc", self.f_exc),
            ("f_inh", self.f_inh),
            ("o_exc", self.o_exc),
            ("o_inh", self.o_inh),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(format!(
                    "{name} is a connection probability in [0, 1], got {p}"
                ));
            }
        }
        let rates = [
            ("thr_l_feat", self.thr_l_feat),
            ("thr_h_feat", self.thr_h_feat),
            ("fire_l_feat", self.fire_l_feat),
            ("fire_h_feat", self.fire_h_feat),
            ("ip_rate_feat", self.ip_rate_feat),
            ("stdp_rate_feat", self.stdp_rate_feat),
            ("thr_l_out", self.thr_l_out),
            ("thr_h_out", self.thr_h_out),
            ("fire_l_out", self.fire_l_out),
            ("fire_h_out", self.fire_h_out),
            ("ip_rate_out", self.ip_rate_out),
            ("stdp_rate_out", self.stdp_rate_out),
        ];
        for (name, v) in rates {
            if !v.is_finite() || v < 0.0 {
                return bad(format!("{name} must be a finite value >= 0, got {v}"));
            }
        }
        if self.thr_l_feat > self.thr_h_feat || self.thr_l_out > self.thr_h_out {
            return bad("threshold ranges need thr_l <= thr_h".into());
        }
        if self.fire_l_feat > self.fire_h_feat || self.fire_l_out > self.fire_h_out {
            return bad("firing-rate ranges need fire_l <= fire_h".into());
        }
        if self.fire_l_feat <= 0.0 {
            // The output layer's spike forcing divides by the feature layer's target rates.
            return bad(format!(
                "fire_l_feat must be > 0 (spike forcing divides by it), got {}",
                self.fire_l_feat
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_defaults_parse_and_validate() {
        let p = LensParams::default();
        p.validate().unwrap();
        assert_eq!(p.version, LensVersion::V0_1_5);
        assert_eq!(p.dims, [28, 28]);
        assert_eq!(
            (p.timebin, p.sequence_length, p.epoch_feat, p.epoch_out),
            (1000, 10, 128, 128)
        );
        assert_eq!(
            (p.stdp_rate_feat, p.ip_rate_feat, p.f_exc, p.f_inh),
            (0.01, 0.02, 0.35, 0.75)
        );
    }

    #[test]
    fn overrides_apply_and_unknown_keys_fail() {
        let p = LensParams::from_json_overrides(
            &serde_json::json!({"version": "0.1.1", "dims": [10, 10]}),
        )
        .unwrap();
        assert_eq!((p.version, p.dims), (LensVersion::V0_1_1, [10, 10]));
        let e = LensParams::from_json_overrides(&serde_json::json!({"dimz": [1, 1]})).unwrap_err();
        assert!(e.0.contains("dimz"), "{e}");
        let e = LensParams::from_json_overrides(&serde_json::json!({"f_exc": 1.5})).unwrap_err();
        assert!(e.0.contains("f_exc"), "{e}");
    }
}
