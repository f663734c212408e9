//! The pinhole camera: intrinsics and the per-column and per-row ray geometry.
//!
//! The camera is mounted at a fixed height, level, looking along the direction of travel by
//! default (yaw 0°) as on the vehicles of Brisbane-Event-VPR and QCR-Event-VPR; any yaw
//! works (−90° looks to the right). A forward view keeps the scene's layout (which side is
//! built up, how high, where the gaps are) in place in the image while the texture flows
//! outwards, so accumulating events over longer windows sharpens the place signature, the
//! behaviour the real datasets show.

use serde::{Deserialize, Serialize};

/// Camera intrinsics and mounting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CameraParams {
    /// Image width, pixels.
    pub width: u16,
    /// Image height, pixels.
    pub height: u16,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
    /// Height of the optical centre above the ground, metres.
    pub mount_height_m: f64,
    /// Viewing direction relative to the direction of travel, degrees counter-clockwise
    /// (−90 = looking right).
    pub yaw_deg: f64,
}

/// Precomputed ray geometry for one camera.
#[derive(Debug, Clone)]
pub struct RayTable {
    /// Angle of each column's ray from the optical axis, radians (positive = to the right).
    pub column_angle: Vec<f64>,
    /// 1 / cos(column angle): horizontal length of a ray per unit depth.
    pub column_len: Vec<f32>,
    /// Vertical slope (rise per unit depth) of each row's ray, positive = up.
    pub row_slope: Vec<f32>,
}

impl CameraParams {
    /// Focal length in pixels (square pixels).
    pub fn focal_px(&self) -> f64 {
        0.5 * f64::from(self.width) / (0.5 * self.hfov_deg.to_radians()).tan()
    }

    /// The ray table of this camera.
    pub fn rays(&self) -> RayTable {
        let f = self.focal_px();
        let cx = 0.5 * (f64::from(self.width) - 1.0);
        let cy = 0.5 * (f64::from(self.height) - 1.0);
        let column_angle: Vec<f64> = (0..self.width)
            .map(|c| ((f64::from(c) - cx) / f).atan())
            .collect();
        let column_len = column_angle
            .iter()
            .map(|a| (1.0 / a.cos()) as f32)
            .collect();
        let row_slope = (0..self.height)
            .map(|r| ((cy - f64::from(r)) / f) as f32)
            .collect();
        RayTable {
            column_angle,
            column_len,
            row_slope,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_span_the_field_of_view() {
        let cam = CameraParams {
            width: 160,
            height: 120,
            hfov_deg: 70.0,
            mount_height_m: 1.6,
            yaw_deg: -90.0,
        };
        let t = cam.rays();
        let half = 35f64.to_radians();
        // Column centres sit half a pixel inside the image edge.
        assert!((t.column_angle[159] - half).abs() < 0.01);
        assert!((t.column_angle[0] + half).abs() < 0.01);
        assert!(t.row_slope[0] > 0.0 && t.row_slope[119] < 0.0);
        assert!((t.row_slope[0] + t.row_slope[119]).abs() < 1e-6);
    }
}
