//! Rendering: the log intensity each pixel sees from a camera pose.
//!
//! Per frame, one horizontal ray per column finds the structure it hits (distance, surface,
//! position along it); per pixel, the row's slope gives the height at that distance, which
//! selects the wall's texture, the ground in front of it or the sky above. The DVS responds
//! to log intensity, so that is what the renderer returns: `ln(intensity + dark_level)`
//! with `intensity = illumination × albedo` (or the sky's), where the dark level is the
//! floor that compresses contrast in dim light. The logarithm comes from a table with
//! linear interpolation (error below 1.5e-3, far under any contrast threshold): it was the
//! single largest cost per pixel.

use crate::camera::{CameraParams, RayTable};
use crate::motion::CameraPose;
use crate::params::{LightingParams, SensorParams};
use crate::texture::{ground_albedo, ColumnTexture};
use crate::world::{World, MAX_VIEW_M};

/// Entries of the logarithm table.
const LOG_TABLE: usize = 1 << 12;

/// `ln(v + dark)` for v in [0, max], by table.
#[derive(Debug, Clone)]
struct LogTable {
    inv_step: f32,
    table: Vec<f32>,
}

impl LogTable {
    fn new(max: f32, dark: f32) -> Self {
        let step = max / (LOG_TABLE - 2) as f32;
        let table = (0..LOG_TABLE)
            .map(|i| (f64::from(i as f32 * step + dark)).ln() as f32)
            .collect();
        Self {
            inv_step: 1.0 / step,
            table,
        }
    }

    #[inline(always)]
    fn ln(&self, v: f32) -> f32 {
        let f = (v * self.inv_step).clamp(0.0, (LOG_TABLE - 2) as f32);
        let i = f as usize;
        let w = f - i as f32;
        let a = self.table[i];
        a + w * (self.table[i + 1] - a)
    }
}

/// What one column sees, set up once per frame.
#[derive(Debug, Clone, Copy)]
enum ColumnView {
    /// A structure at `depth` (distance / ray length) up to `height`.
    Hit {
        depth: f32,
        height: f32,
        texture: ColumnTexture,
    },
    /// Nothing within view: ground then sky.
    Open,
}

/// Renders log-intensity images of the world.
#[derive(Debug, Clone)]
pub struct Renderer {
    world: World,
    rays: RayTable,
    mount_height: f32,
    illumination: f32,
    sky: f32,
    log: LogTable,
    candidates: Vec<usize>,
    columns: Vec<ColumnView>,
    dirs: Vec<[f32; 2]>,
    origin: [f32; 2],
    /// Per row, for the prepared pose: slope including pitch.
    slope: Vec<f32>,
    /// Per row: ground distance per unit ray length (infinite at and above the horizon).
    ground_k: Vec<f32>,
    /// Per row: log intensity of the sky.
    sky_log: Vec<f32>,
}

impl Renderer {
    /// A renderer of `world` through `camera` under `lighting`, with the sensor's dark level.
    pub fn new(
        world: World,
        camera: &CameraParams,
        lighting: &LightingParams,
        sensor: &SensorParams,
    ) -> Self {
        let rays = camera.rays();
        let (w, h) = (usize::from(camera.width), usize::from(camera.height));
        let max = (lighting.illumination.max(lighting.sky) * 1.01) as f32;
        Self {
            world,
            rays,
            mount_height: camera.mount_height_m as f32,
            illumination: lighting.illumination as f32,
            sky: lighting.sky as f32,
            log: LogTable::new(max, sensor.dark_level as f32),
            candidates: Vec::new(),
            columns: vec![ColumnView::Open; w],
            dirs: vec![[0.0; 2]; w],
            origin: [0.0; 2],
            slope: vec![0.0; h],
            ground_k: vec![0.0; h],
            sky_log: vec![0.0; h],
        }
    }

    /// Image width.
    pub fn width(&self) -> usize {
        self.columns.len()
    }

    /// Image height.
    pub fn height(&self) -> usize {
        self.slope.len()
    }

    /// Casts the column rays for `pose`; call before [`Renderer::render_rows`].
    pub fn prepare(&mut self, pose: &CameraPose) {
        self.world.candidates(
            pose.s - MAX_VIEW_M,
            pose.s + MAX_VIEW_M,
            &mut self.candidates,
        );
        let o = [pose.x, pose.y];
        for (c, angle) in self.rays.column_angle.iter().enumerate() {
            // Image x grows to the right, i.e. clockwise from the optical axis.
            let a = pose.yaw - angle;
            let dir = [a.cos(), a.sin()];
            self.dirs[c] = [dir[0] as f32, dir[1] as f32];
            self.columns[c] = match self.world.cast(o, dir, &self.candidates) {
                Some(h) => ColumnView::Hit {
                    depth: h.dist / self.rays.column_len[c],
                    height: h.height,
                    texture: h.surface.column(h.u),
                },
                None => ColumnView::Open,
            };
        }
        // f32 keeps ~0.1 mm resolution over the few kilometres a route spans.
        self.origin = [pose.x as f32, pose.y as f32];
        let pitch = pose.pitch as f32;
        for (r, &s0) in self.rays.row_slope.iter().enumerate() {
            let s = s0 + pitch;
            self.slope[r] = s;
            self.ground_k[r] = if s < 0.0 {
                self.mount_height / -s
            } else {
                f32::INFINITY
            };
            self.sky_log[r] = self.log.ln(self.sky * (0.8 + 0.2 * (2.0 * s).min(1.0)));
        }
    }

    /// Renders rows `row0..row0 + out.len() / width` of the prepared pose into `out`
    /// (row-major log intensities).
    pub fn render_rows(&self, row0: usize, out: &mut [f32]) {
        let w = self.width();
        let rows = out.len() / w;
        let seed = self.world.ground_seed();
        for (col, view) in self.columns.iter().enumerate() {
            let len = self.rays.column_len[col];
            let dir = self.dirs[col];
            let ground = |r: usize| {
                let d = len * self.ground_k[r];
                let x = self.origin[0] + d * dir[0];
                let y = self.origin[1] + d * dir[1];
                self.log
                    .ln(self.illumination * ground_albedo(seed, x, y, d))
            };
            for i in 0..rows {
                let r = row0 + i;
                let slope = self.slope[r];
                out[i * w + col] = match view {
                    ColumnView::Hit {
                        depth,
                        height,
                        texture,
                    } => {
                        let z = self.mount_height + depth * slope;
                        if z < 0.0 {
                            ground(r)
                        } else if z < *height {
                            self.log.ln(self.illumination * texture.albedo(z))
                        } else {
                            self.sky_log[r]
                        }
                    }
                    ColumnView::Open if slope < 0.0 => ground(r),
                    ColumnView::Open => self.sky_log[r],
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Drive;
    use crate::params::SyntheticConfig;
    use crate::route::Route;

    #[test]
    fn log_table_matches_ln() {
        let t = LogTable::new(1.5, 0.004);
        for i in 0..10_000 {
            let v = i as f32 * 1.5e-4;
            let exact = (f64::from(v) + 0.004).ln() as f32;
            assert!((t.ln(v) - exact).abs() < 1.5e-3, "ln({v})");
        }
    }

    #[test]
    fn day_images_have_sky_above_ground_below_and_structure_between() {
        let p = SyntheticConfig::embedded()
            .unwrap()
            .traverse("day")
            .unwrap();
        let route = Route::generate(p.seed, p.route_length_m);
        let world = World::generate(p.seed, &route);
        let drive = Drive::plan(&p, route);
        let mut r = Renderer::new(world, &p.camera, &p.lighting, &p.sensor);
        let (w, h) = (r.width(), r.height());
        let mut img = vec![0.0f32; w * h];
        let mut textured = 0;
        for k in (0..drive.frames()).step_by(500) {
            r.prepare(&drive.frame_pose(k));
            r.render_rows(0, &mut img);
            assert!(img.iter().all(|v| v.is_finite()));
            // Rendering in two bands gives the same image.
            let mut halves = vec![0.0f32; w * h];
            let (a, b) = halves.split_at_mut(w * (h / 2));
            r.render_rows(0, a);
            r.render_rows(h / 2, b);
            assert_eq!(halves, img);
            // The bottom rows are ground (albedo ~0.28).
            let bottom = img[(h - 3) * w..].iter().sum::<f32>() / (3 * w) as f32;
            assert!((bottom - 0.284f32.ln()).abs() < 0.3, "bottom {bottom}");
            let row = &img[(h / 3) * w..(h / 3 + 1) * w];
            let spread = row.iter().cloned().fold(f32::MIN, f32::max)
                - row.iter().cloned().fold(f32::MAX, f32::min);
            if spread > 0.5 {
                textured += 1;
            }
        }
        assert!(
            textured >= 12,
            "only {textured} of 21 frames show structure"
        );
    }
}
