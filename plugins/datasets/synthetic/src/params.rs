//! Every parameter of a synthetic traverse, with the presets of `synthetic.yaml`.
//!
//! The presets (the traverse names `day`, `day2`, `fast`, `slow`, `night` and how they
//! differ) live in the YAML embedded in the plugin, so a user reads them in one place and
//! can override any of them. A traverse's parameters are the YAML `defaults` deep-merged
//! with its own entry; unknown keys are errors, not silently ignored.

use crate::camera::CameraParams;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The plugin's embedded configuration text.
pub const EMBEDDED_YAML: &str = include_str!("../synthetic.yaml");

/// The DVS pixel model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Mean ON threshold, in log-intensity units.
    pub contrast_on: f64,
    /// Mean OFF threshold, in log-intensity units.
    pub contrast_off: f64,
    /// Standard deviation of the per-pixel thresholds around their means (fixed pattern).
    pub contrast_sigma: f64,
    /// After an event a pixel is blind for this long, microseconds.
    pub refractory_us: u32,
    /// Background-activity noise, events per pixel per second.
    pub background_rate_hz: f64,
    /// Fraction of pixels that are hot.
    pub hot_pixel_fraction: f64,
    /// Event rate of a hot pixel, per second.
    pub hot_pixel_rate_hz: f64,
    /// Photoreceptor dark level added to the intensity before the logarithm: the floor
    /// that compresses contrast in dim light.
    pub dark_level: f64,
}

/// Scene illumination.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LightingParams {
    /// Irradiance on the surfaces (1 = daylight); intensity = illumination × albedo.
    pub illumination: f64,
    /// Intensity of the sky.
    pub sky: f64,
}

/// How the vehicle drives the route.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MotionParams {
    /// Nominal speed, metres per second.
    pub speed_mps: f64,
    /// Relative, smooth speed variation along the route (0.15 = ±15 %).
    pub speed_variation: f64,
    /// Slow-down in bends: speed is divided by (1 + this × |curvature in 1/m|).
    pub bend_slowdown_m: f64,
    /// Mean lateral offset from the route centre line, metres (positive = left).
    pub lane_offset_m: f64,
    /// Smooth lateral wander around that offset, metres.
    pub lane_wander_m: f64,
    /// Amplitude of camera shake (yaw and pitch), degrees.
    pub shake_deg: f64,
    /// Seed of this drive's speed, wander and shake profiles.
    pub profile_seed: u64,
}

/// What differs in the scene from one traverse to the next.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneChangeParams {
    /// Parked cars per kilometre of kerb (placed from the traverse's noise seed).
    pub parked_cars_per_km: f64,
}

/// Everything that determines one traverse's events and track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TraverseParams {
    /// One line on what this traverse stands for.
    pub description: String,
    /// Seed of the scene, the route and the sensor's fixed pattern (shared by traverses).
    pub seed: u64,
    /// Route length driven, metres.
    pub route_length_m: f64,
    /// Seed of this traverse's noise events.
    pub noise_seed: u64,
    /// Camera geometry.
    pub camera: CameraParams,
    /// Pixel model.
    pub sensor: SensorParams,
    /// Illumination.
    pub lighting: LightingParams,
    /// Driving.
    pub motion: MotionParams,
    /// Scene differences of this traverse.
    pub scene_changes: SceneChangeParams,
    /// Distance travelled between rendered frames, metres (events are interpolated in
    /// between).
    pub render_step_m: f64,
    /// Position samples per second in the track.
    pub track_rate_hz: f64,
}

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    /// The YAML could not be parsed.
    #[error("{origin}: invalid YAML: {message}")]
    Yaml {
        /// Where the text came from.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// A traverse that the configuration does not define.
    #[error("unknown synthetic traverse {name:?}: expected one of {known}")]
    UnknownTraverse {
        /// What was asked for.
        name: String,
        /// The defined names.
        known: String,
    },
    /// A traverse's merged parameters do not fit the schema.
    #[error("{origin}: traverse {name:?}: {message}")]
    Schema {
        /// Where the text came from.
        origin: String,
        /// The traverse.
        name: String,
        /// What is wrong.
        message: String,
    },
    /// A configuration that is inconsistent as a whole.
    #[error("{origin}: {message}")]
    Invalid {
        /// Where the text came from.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// A value outside its valid range.
    #[error("traverse {name:?}: {field} = {value} is out of range ({expected})")]
    Range {
        /// The traverse.
        name: String,
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        expected: &'static str,
    },
}

/// The dataset-level facts and the presets, as written in the YAML.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SyntheticConfig {
    /// Dataset facts shown to users.
    pub dataset: DatasetInfo,
    /// Parameters every traverse starts from.
    pub defaults: TraverseParams,
    /// Per traverse: the parameters that differ from `defaults`.
    pub traverses: BTreeMap<String, serde_json::Value>,
    /// The traverse other traverses are matched against, by convention.
    pub reference: String,
}

/// Dataset facts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DatasetInfo {
    /// Dataset name.
    pub name: String,
    /// Dataset description.
    pub description: String,
    /// Camera the events come from.
    pub camera: String,
}

impl SyntheticConfig {
    /// The embedded configuration.
    pub fn embedded() -> Result<Self, ParamsError> {
        Self::from_yaml(EMBEDDED_YAML, "synthetic.yaml (embedded)")
    }

    /// Parses a configuration; `origin` names the text in errors.
    pub fn from_yaml(text: &str, origin: &str) -> Result<Self, ParamsError> {
        let cfg: Self = serde_saphyr::from_str(text).map_err(|e| ParamsError::Yaml {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        cfg.check(origin)?;
        Ok(cfg)
    }

    /// Checks that every traverse resolves, so a bad entry is reported when the
    /// configuration is loaded rather than when that traverse is first asked for.
    pub fn check(&self, origin: &str) -> Result<(), ParamsError> {
        if self.traverses.is_empty() {
            return Err(ParamsError::Invalid {
                origin: origin.to_string(),
                message: "no traverses are defined".into(),
            });
        }
        if !self.traverses.contains_key(&self.reference) {
            return Err(ParamsError::Invalid {
                origin: origin.to_string(),
                message: format!(
                    "reference {:?} is not one of the traverses ({})",
                    self.reference,
                    self.names().join(", ")
                ),
            });
        }
        for name in self.traverses.keys() {
            let p = self.resolve(name, origin)?;
            if (p.camera.width, p.camera.height)
                != (self.defaults.camera.width, self.defaults.camera.height)
            {
                return Err(ParamsError::Invalid {
                    origin: origin.to_string(),
                    message: format!(
                        "traverse {name:?} changes the sensor size to {}x{}; all traverses of a dataset share one sensor",
                        p.camera.width, p.camera.height
                    ),
                });
            }
        }
        Ok(())
    }

    /// The traverse names, in order.
    pub fn names(&self) -> Vec<String> {
        self.traverses.keys().cloned().collect()
    }

    /// The full parameters of traverse `name`.
    pub fn traverse(&self, name: &str) -> Result<TraverseParams, ParamsError> {
        self.resolve(name, "synthetic configuration")
    }

    fn resolve(&self, name: &str, origin: &str) -> Result<TraverseParams, ParamsError> {
        let over = self
            .traverses
            .get(name)
            .ok_or_else(|| ParamsError::UnknownTraverse {
                name: name.to_string(),
                known: self.names().join(", "),
            })?;
        let mut merged = serde_json::to_value(&self.defaults).map_err(|e| ParamsError::Schema {
            origin: origin.to_string(),
            name: name.to_string(),
            message: e.to_string(),
        })?;
        merge(&mut merged, over);
        let params: TraverseParams =
            serde_json::from_value(merged).map_err(|e| ParamsError::Schema {
                origin: origin.to_string(),
                name: name.to_string(),
                message: e.to_string(),
            })?;
        params.validate(name)?;
        Ok(params)
    }
}

/// Deep merge: objects merge key by key, anything else in `over` replaces `base`.
fn merge(base: &mut serde_json::Value, over: &serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

impl TraverseParams {
    /// Checks every value against its valid range.
    pub fn validate(&self, name: &str) -> Result<(), ParamsError> {
        let check = |field: &'static str, value: f64, ok: bool, expected: &'static str| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(ParamsError::Range {
                    name: name.to_string(),
                    field,
                    value,
                    expected,
                })
            }
        };
        let c = &self.camera;
        check(
            "camera.width",
            c.width.into(),
            (8..=2048).contains(&c.width),
            "8..=2048",
        )?;
        check(
            "camera.height",
            c.height.into(),
            (8..=2048).contains(&c.height),
            "8..=2048",
        )?;
        check(
            "camera.hfov_deg",
            c.hfov_deg,
            c.hfov_deg > 5.0 && c.hfov_deg < 150.0,
            "5 < x < 150",
        )?;
        check(
            "camera.mount_height_m",
            c.mount_height_m,
            c.mount_height_m > 0.1,
            "> 0.1",
        )?;
        check(
            "camera.yaw_deg",
            c.yaw_deg,
            c.yaw_deg.abs() <= 180.0,
            "-180..=180",
        )?;
        let s = &self.sensor;
        check(
            "sensor.contrast_on",
            s.contrast_on,
            s.contrast_on >= 0.02,
            ">= 0.02",
        )?;
        check(
            "sensor.contrast_off",
            s.contrast_off,
            s.contrast_off >= 0.02,
            ">= 0.02",
        )?;
        check(
            "sensor.contrast_sigma",
            s.contrast_sigma,
            (0.0..=0.5).contains(&s.contrast_sigma),
            "0..=0.5",
        )?;
        check(
            "sensor.background_rate_hz",
            s.background_rate_hz,
            (0.0..=1000.0).contains(&s.background_rate_hz),
            "0..=1000",
        )?;
        check(
            "sensor.hot_pixel_fraction",
            s.hot_pixel_fraction,
            (0.0..=0.05).contains(&s.hot_pixel_fraction),
            "0..=0.05",
        )?;
        check(
            "sensor.hot_pixel_rate_hz",
            s.hot_pixel_rate_hz,
            (0.0..=10000.0).contains(&s.hot_pixel_rate_hz),
            "0..=10000",
        )?;
        check("sensor.dark_level", s.dark_level, s.dark_level > 0.0, "> 0")?;
        let l = &self.lighting;
        check(
            "lighting.illumination",
            l.illumination,
            l.illumination > 0.0,
            "> 0",
        )?;
        check("lighting.sky", l.sky, l.sky > 0.0, "> 0")?;
        let m = &self.motion;
        check(
            "motion.speed_mps",
            m.speed_mps,
            m.speed_mps >= 0.5 && m.speed_mps <= 100.0,
            "0.5..=100",
        )?;
        check(
            "motion.speed_variation",
            m.speed_variation,
            (0.0..=0.8).contains(&m.speed_variation),
            "0..=0.8",
        )?;
        check(
            "motion.bend_slowdown_m",
            m.bend_slowdown_m,
            m.bend_slowdown_m >= 0.0,
            ">= 0",
        )?;
        check(
            "motion.lane_offset_m",
            m.lane_offset_m,
            m.lane_offset_m.abs() <= 2.0,
            "-2..=2",
        )?;
        check(
            "motion.lane_wander_m",
            m.lane_wander_m,
            (0.0..=1.0).contains(&m.lane_wander_m),
            "0..=1",
        )?;
        check(
            "motion.shake_deg",
            m.shake_deg,
            (0.0..=5.0).contains(&m.shake_deg),
            "0..=5",
        )?;
        let pc = self.scene_changes.parked_cars_per_km;
        check(
            "scene_changes.parked_cars_per_km",
            pc,
            (0.0..=200.0).contains(&pc),
            "0..=200",
        )?;
        check(
            "route_length_m",
            self.route_length_m,
            self.route_length_m >= 20.0 && self.route_length_m <= 20_000.0,
            "20..=20000",
        )?;
        check(
            "render_step_m",
            self.render_step_m,
            self.render_step_m >= 0.005 && self.render_step_m <= 1.0,
            "0.005..=1",
        )?;
        check(
            "track_rate_hz",
            self.track_rate_hz,
            self.track_rate_hz >= 0.5 && self.track_rate_hz <= 1000.0,
            "0.5..=1000",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_presets_resolve_and_differ_as_documented() {
        let cfg = SyntheticConfig::embedded().unwrap();
        assert_eq!(cfg.names(), ["day", "day2", "fast", "night", "slow"]);
        let day = cfg.traverse("day").unwrap();
        let day2 = cfg.traverse("day2").unwrap();
        let night = cfg.traverse("night").unwrap();
        let fast = cfg.traverse("fast").unwrap();
        let slow = cfg.traverse("slow").unwrap();
        assert_eq!(day.seed, day2.seed);
        assert_ne!(day.noise_seed, day2.noise_seed);
        assert!(
            fast.motion.speed_mps > day.motion.speed_mps
                && slow.motion.speed_mps < day.motion.speed_mps
        );
        assert!(night.lighting.illumination <= day.lighting.illumination / 10.0);
        assert!(night.sensor.background_rate_hz > day.sensor.background_rate_hz);
        assert!(night.sensor.contrast_on > day.sensor.contrast_on);
        assert_eq!(cfg.reference, "day");
    }

    #[test]
    fn bad_configurations_are_refused_with_the_reason() {
        let cfg = SyntheticConfig::embedded().unwrap();
        let e = cfg.traverse("dusk").unwrap_err().to_string();
        assert!(e.contains("dusk") && e.contains("day2"), "{e}");
        let bad = EMBEDDED_YAML.replace("speed_mps: 25", "speed_mps: -3");
        let e = SyntheticConfig::from_yaml(&bad, "x.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("fast") && e.contains("motion.speed_mps"), "{e}");
        let bad = EMBEDDED_YAML.replace("speed_mps: 25", "sped_mps: 25");
        let e = SyntheticConfig::from_yaml(&bad, "x.yaml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.yaml") && e.contains("sped_mps"), "{e}");
    }
}
