//! Surface appearance: albedo as a function of a point on a surface.
//!
//! Places must be distinguishable, so every facade draws its own style and proportions
//! (window grids of different storey heights and spacings, windows darker or lighter than
//! the wall, cladding panels, stone walls, foliage). Textures are hashed per cell, so a wall
//! point looks the same whenever and from whichever traverse it is seen. Cells are kept at
//! least a few pixels wide at typical distances: finer texture would only alias into
//! flicker.
//!
//! Evaluation is split in two because an image column sees one point along a surface at
//! every height: [`Surface::column`] does the work that depends on the position along the
//! surface once per column, [`ColumnTexture::albedo`] the per-pixel rest.

use crate::fastmath::{floor_f, floor_i};
use crate::hash::cell01;

/// How a vertical surface looks. Lengths are metres; albedos are in (0, 1].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A building with rows of windows.
    Windows {
        /// Wall albedo.
        base: f32,
        /// Storey height.
        floor_h: f32,
        /// Window width.
        win_w: f32,
        /// Distance between window centres.
        win_period: f32,
        /// Height of the sill above the storey's floor.
        sill: f32,
        /// Window height.
        win_h: f32,
    },
    /// Cladding panels of alternating albedo with darker seams.
    Panels {
        /// Albedo of even panels.
        base: f32,
        /// Albedo of odd panels.
        alt: f32,
        /// Panel width.
        panel_w: f32,
    },
    /// A stone or brick wall of large blocks.
    Stone {
        /// Mean albedo.
        base: f32,
        /// Block-to-block variation.
        amp: f32,
    },
    /// Hedges and trees: blotchy, darker, irregular.
    Foliage {
        /// Mean albedo.
        base: f32,
    },
    /// A uniform surface (poles).
    Plain {
        /// Albedo.
        base: f32,
    },
}

/// A style with its own hash seed (so two walls of one style still differ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Appearance.
    pub style: Style,
    /// Seed of the per-cell variation.
    pub seed: u64,
}

/// Stone block geometry, metres.
const STONE_W: f32 = 1.4;
const STONE_H: f32 = 0.6;

/// One vertical line of a surface, ready for per-height lookups.
#[derive(Debug, Clone, Copy)]
pub enum ColumnTexture {
    /// See [`Style::Windows`].
    Windows {
        /// Wall albedo.
        base: f32,
        /// 1 / storey height.
        inv_floor_h: f32,
        /// Storey height.
        floor_h: f32,
        /// Sill height.
        sill: f32,
        /// Top of the window above the storey's floor.
        top: f32,
        /// Whether this line crosses the windows.
        in_window: bool,
        /// Window column index.
        col: i64,
        /// Wall-variation column index.
        wall_col: i64,
        /// Seed.
        seed: u64,
    },
    /// See [`Style::Panels`].
    Panels {
        /// Albedo of even panels.
        base: f32,
        /// Albedo of odd panels.
        alt: f32,
        /// Whether this line is on a seam.
        seam: bool,
        /// Panel index.
        k: i64,
        /// Seed.
        seed: u64,
    },
    /// See [`Style::Stone`]; index 0 for even block rows, 1 for odd ones.
    Stone {
        /// Mean albedo.
        base: f32,
        /// Variation.
        amp: f32,
        /// Block index per row parity.
        k: [i64; 2],
        /// Vertical joint per row parity.
        joint: [bool; 2],
        /// Seed.
        seed: u64,
    },
    /// See [`Style::Foliage`].
    Foliage {
        /// Mean albedo.
        base: f32,
        /// Coarse cell column.
        coarse: i64,
        /// Fine cell column.
        fine: i64,
        /// Seed.
        seed: u64,
    },
    /// A uniform line.
    Plain(f32),
}

impl Surface {
    /// The line of this surface `u` metres along it.
    #[inline]
    pub fn column(&self, u: f32) -> ColumnTexture {
        let seed = self.seed;
        match self.style {
            Style::Windows {
                base,
                floor_h,
                win_w,
                win_period,
                sill,
                win_h,
            } => {
                let col = floor_f(u / win_period);
                let uf = u - col * win_period;
                let margin = 0.5 * (win_period - win_w);
                ColumnTexture::Windows {
                    base,
                    inv_floor_h: 1.0 / floor_h,
                    floor_h,
                    sill,
                    top: sill + win_h,
                    in_window: uf >= margin && uf < margin + win_w,
                    col: col as i64,
                    wall_col: floor_i(u * (1.0 / 1.5)),
                    seed,
                }
            }
            Style::Panels { base, alt, panel_w } => {
                let k = floor_f(u / panel_w);
                ColumnTexture::Panels {
                    base,
                    alt,
                    seam: u - k * panel_w < 0.12,
                    k: k as i64,
                    seed,
                }
            }
            Style::Stone { base, amp } => {
                let mut k = [0i64; 2];
                let mut joint = [false; 2];
                for (parity, shift) in [0.0, 0.5 * STONE_W].into_iter().enumerate() {
                    let kk = floor_f((u + shift) * (1.0 / STONE_W));
                    k[parity] = kk as i64;
                    joint[parity] = (u + shift) - kk * STONE_W < 0.08;
                }
                ColumnTexture::Stone {
                    base,
                    amp,
                    k,
                    joint,
                    seed,
                }
            }
            Style::Foliage { base } => ColumnTexture::Foliage {
                base,
                coarse: floor_i(u * (1.0 / 1.3)),
                fine: floor_i(u * (1.0 / 0.45)),
                seed,
            },
            Style::Plain { base } => ColumnTexture::Plain(base),
        }
    }

    /// Albedo at `u` metres along the surface and `z` metres above the ground.
    pub fn albedo(&self, u: f32, z: f32) -> f32 {
        self.column(u).albedo(z)
    }
}

impl ColumnTexture {
    /// Albedo `z` metres above the ground.
    #[inline]
    pub fn albedo(&self, z: f32) -> f32 {
        // Plinth: a darker band at the foot of every structure.
        let plinth = if z < 0.4 { 0.6 } else { 1.0 };
        let a = match *self {
            ColumnTexture::Windows {
                base,
                inv_floor_h,
                floor_h,
                sill,
                top,
                in_window,
                col,
                wall_col,
                seed,
            } => {
                let storey = floor_f(z * inv_floor_h);
                let zf = z - storey * floor_h;
                if in_window && zf >= sill && zf < top {
                    // Glass: darker or lighter than the wall, per window.
                    base * (0.55 + 0.7 * cell01(seed, col, storey as i64))
                } else {
                    base * (0.95 + 0.1 * cell01(seed ^ 1, wall_col, storey as i64))
                }
            }
            ColumnTexture::Panels {
                base,
                alt,
                seam,
                k,
                seed,
            } => {
                if seam {
                    0.8 * base.min(alt)
                } else if cell01(seed, k, floor_i(z * (1.0 / 2.5))) < 0.5 {
                    base
                } else {
                    alt
                }
            }
            ColumnTexture::Stone {
                base,
                amp,
                k,
                joint,
                seed,
            } => {
                let row = floor_i(z * (1.0 / STONE_H));
                let parity = (row & 1) as usize;
                if joint[parity] || z - row as f32 * STONE_H < 0.06 {
                    base * 0.75
                } else {
                    base + amp * (cell01(seed, k[parity], row) - 0.5)
                }
            }
            ColumnTexture::Foliage {
                base,
                coarse,
                fine,
                seed,
            } => {
                let c = cell01(seed, coarse, floor_i(z * (1.0 / 1.1)));
                let f = cell01(seed ^ 2, fine, floor_i(z * (1.0 / 0.4)));
                base * (0.55 + 0.6 * c * (0.8 + 0.2 * f))
            }
            ColumnTexture::Plain(base) => base,
        };
        (a * plinth).clamp(0.01, 1.0)
    }
}

/// Albedo of the ground at world point (x, y), `dist` metres from the camera: paving
/// cells whose contrast fades with distance (far ground is below one pixel per cell and
/// would only alias).
#[inline]
pub fn ground_albedo(seed: u64, x: f32, y: f32, dist: f32) -> f32 {
    let fade = 6.0 / (6.0 + dist);
    let cell = cell01(seed, floor_i(x * (1.0 / 0.7)), floor_i(y * (1.0 / 0.7)));
    0.28 + 0.22 * fade * (cell - 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_differ_from_the_wall_and_albedo_stays_in_range() {
        let s = Surface {
            style: Style::Windows {
                base: 0.5,
                floor_h: 3.0,
                win_w: 1.2,
                win_period: 3.0,
                sill: 0.9,
                win_h: 1.4,
            },
            seed: 4,
        };
        // Inside the first window of storey 1: u = 1.5, z = 3 + 1.5.
        let glass = s.albedo(1.5, 4.5);
        let wall = s.albedo(0.2, 4.5);
        assert!((0.27..=0.63).contains(&glass), "glass {glass}");
        assert!((0.47..=0.53).contains(&wall), "wall {wall}");
        let styles = [
            s.style,
            Style::Panels {
                base: 0.6,
                alt: 0.4,
                panel_w: 2.0,
            },
            Style::Stone {
                base: 0.5,
                amp: 0.3,
            },
            Style::Foliage { base: 0.3 },
            Style::Plain { base: 0.2 },
        ];
        for style in styles {
            let s = Surface { style, seed: 9 };
            let mut distinct = std::collections::BTreeSet::new();
            for i in 0..200 {
                for j in 0..50 {
                    let a = s.albedo(i as f32 * 0.13 - 5.0, j as f32 * 0.21);
                    assert!((0.01..=1.0).contains(&a), "{style:?}: {a}");
                    distinct.insert(a.to_bits());
                }
            }
            let textured = !matches!(style, Style::Plain { .. });
            assert_eq!(
                distinct.len() > 4,
                textured,
                "{style:?}: {} values",
                distinct.len()
            );
        }
        let g_near = ground_albedo(1, 0.3, 0.3, 0.0);
        assert!((0.17..=0.39).contains(&g_near));
    }
}
