//! The street scene along the route: buildings, walls, hedges, open lots with trees behind
//! and poles on both sides, placed lot by lot from a seed (plus per-traverse parked cars),
//! and a 2-D ray caster that finds what each camera column sees.
//!
//! Why 2-D: every structure is a vertical extrusion (a wall segment or a pole of some
//! height), so one horizontal ray per image column gives the distance, the surface and the
//! position along it; each row then only needs the height at that distance. That keeps a
//! frame at a few hundred ray tests, which is what lets a one-minute traverse be simulated
//! in seconds.

use crate::hash::{derive_seed, mix64};
use crate::route::{Route, RoutePose};
use crate::texture::{Style, Surface};

/// Longest wall piece, metres: facades follow the road's bends in pieces this long.
const PIECE_M: f64 = 6.0;
/// Rays see at most this far, metres.
pub const MAX_VIEW_M: f64 = 70.0;

/// A vertical wall piece from `a` to `b`.
#[derive(Debug, Clone, Copy)]
struct Wall {
    a: [f64; 2],
    b: [f64; 2],
    /// Distance along the whole facade at `a` (texture coordinate).
    u0: f64,
    height: f32,
    surface: Surface,
}

/// A vertical cylinder.
#[derive(Debug, Clone, Copy)]
struct Pole {
    c: [f64; 2],
    radius: f64,
    height: f32,
    surface: Surface,
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    Wall(Wall),
    Pole(Pole),
}

/// A structure with the arc-length range of the route it stands beside.
#[derive(Debug, Clone, Copy)]
struct Placed {
    s_min: f64,
    s_max: f64,
    shape: Shape,
}

/// What one horizontal ray hits.
#[derive(Debug, Clone, Copy)]
pub struct Hit {
    /// Horizontal distance along the ray, metres.
    pub dist: f32,
    /// Position along the surface, metres.
    pub u: f32,
    /// Height of the structure, metres.
    pub height: f32,
    /// Its appearance.
    pub surface: Surface,
}

/// The scene: structures sorted by where along the route they stand.
#[derive(Debug, Clone)]
pub struct World {
    placed: Vec<Placed>,
    longest_m: f64,
    ground_seed: u64,
}

/// A point beside the route: the pose at `s` (continued straight beyond the ends).
fn pose_ext(route: &Route, s: f64) -> RoutePose {
    let (s_in, extra) = if s < 0.0 {
        (0.0, s)
    } else if s > route.length_m() {
        (route.length_m(), s - route.length_m())
    } else {
        (s, 0.0)
    };
    let mut p = route.pose(s_in);
    p.x += extra * p.heading.cos();
    p.y += extra * p.heading.sin();
    p
}

fn beside(route: &Route, s: f64, offset: f64) -> [f64; 2] {
    let p = pose_ext(route, s);
    let r = p.right();
    [p.x + offset * r[0], p.y + offset * r[1]]
}

/// A deterministic uniform draw in [lo, hi) from a counter-based hash.
struct Draw {
    seed: u64,
    n: u64,
}

impl Draw {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.n += 1;
        let u = (mix64(self.seed ^ mix64(self.n)) >> 11) as f64 / (1u64 << 53) as f64;
        lo + u * (hi - lo)
    }
}

impl World {
    /// Builds the scene along `route` from `seed`: both sides of the street, the left
    /// one set back by the width of the opposite lane.
    pub fn generate(seed: u64, route: &Route) -> Self {
        let mut placed = Vec::new();
        for (side, name, extra) in [(1.0, "right", 0.0), (-1.0, "left", 3.0)] {
            place_side(&mut placed, seed, route, side, name, extra);
        }
        let mut world = Self {
            placed,
            longest_m: 0.0,
            ground_seed: derive_seed(seed, "ground"),
        };
        world.index();
        world
    }

    /// Adds parked cars along the kerb, `per_km` on average, placed from `seed`.
    ///
    /// Why: the scene of two real traverses is never identical; parked cars are the most
    /// common difference along a street. They hide the buildings behind them for a moment,
    /// which hurts short time windows more than long ones, as on real data.
    pub fn add_parked_cars(&mut self, seed: u64, route: &Route, per_km: f64) {
        if per_km <= 0.0 {
            return;
        }
        let mut d = Draw {
            seed: derive_seed(seed, "parked-cars"),
            n: 0,
        };
        let mean_gap = 1000.0 / per_km;
        let mut s = d.next(0.0, 2.0 * mean_gap) - 20.0;
        let mut k = 0u64;
        while s < route.length_m() + 20.0 {
            k += 1;
            let len = d.next(3.8, 5.0);
            let window = 0.5 * len;
            let style = Style::Windows {
                base: d.next(0.08, 0.8) as f32,
                floor_h: 10.0,
                win_w: (0.8 * window) as f32,
                win_period: window as f32,
                sill: d.next(0.8, 0.95) as f32,
                win_h: d.next(0.35, 0.5) as f32,
            };
            let surface = Surface {
                style,
                seed: derive_seed(seed, "car-surface") ^ mix64(k),
            };
            let offset = d.next(2.2, 2.8);
            let height = d.next(1.3, 1.7) as f32;
            push_facade(&mut self.placed, route, s, s + len, offset, height, surface);
            // Cars come in rows: short gaps, sometimes long empty stretches.
            s += len
                + if d.next(0.0, 1.0) < 0.6 {
                    d.next(0.5, 3.0)
                } else {
                    d.next(0.5, 2.0) * mean_gap
                };
        }
        self.index();
    }

    fn index(&mut self) {
        self.placed.sort_by(|a, b| a.s_min.total_cmp(&b.s_min));
        self.longest_m = self
            .placed
            .iter()
            .map(|p| p.s_max - p.s_min)
            .fold(0.0, f64::max);
    }

    /// Number of structures (wall pieces and poles).
    pub fn len(&self) -> usize {
        self.placed.len()
    }

    /// Whether the scene is empty.
    pub fn is_empty(&self) -> bool {
        self.placed.is_empty()
    }

    /// Seed of the ground texture.
    pub fn ground_seed(&self) -> u64 {
        self.ground_seed
    }

    /// Fills `out` with the structures standing beside arc lengths [s_lo, s_hi]; the ray
    /// caster tests only these.
    pub fn candidates(&self, s_lo: f64, s_hi: f64, out: &mut Vec<usize>) {
        out.clear();
        let first = self
            .placed
            .partition_point(|p| p.s_min < s_lo - self.longest_m);
        for (i, p) in self.placed.iter().enumerate().skip(first) {
            if p.s_min > s_hi {
                break;
            }
            if p.s_max >= s_lo {
                out.push(i);
            }
        }
    }

    /// The nearest structure among `candidates` hit by the ray from `o` along unit `dir`.
    pub fn cast(&self, o: [f64; 2], dir: [f64; 2], candidates: &[usize]) -> Option<Hit> {
        let mut best: Option<(f64, f64, f32, Surface)> = None;
        for &i in candidates {
            let (t, u, height, surface) = match self.placed[i].shape {
                Shape::Wall(w) => {
                    let e = [w.b[0] - w.a[0], w.b[1] - w.a[1]];
                    let den = dir[0] * e[1] - dir[1] * e[0];
                    if den.abs() < 1e-12 {
                        continue;
                    }
                    let q = [w.a[0] - o[0], w.a[1] - o[1]];
                    let t = (q[0] * e[1] - q[1] * e[0]) / den;
                    let v = (q[0] * dir[1] - q[1] * dir[0]) / den;
                    if !(0.0..=1.0).contains(&v) {
                        continue;
                    }
                    let len = (e[0] * e[0] + e[1] * e[1]).sqrt();
                    (t, w.u0 + v * len, w.height, w.surface)
                }
                Shape::Pole(p) => {
                    let q = [p.c[0] - o[0], p.c[1] - o[1]];
                    let along = q[0] * dir[0] + q[1] * dir[1];
                    let perp2 = q[0] * q[0] + q[1] * q[1] - along * along;
                    let r2 = p.radius * p.radius;
                    if perp2 > r2 {
                        continue;
                    }
                    let t = along - (r2 - perp2).sqrt();
                    // Around the pole: the angle of the hit point, as an arc length.
                    let hx = o[0] + t * dir[0] - p.c[0];
                    let hy = o[1] + t * dir[1] - p.c[1];
                    (t, hy.atan2(hx) * p.radius, p.height, p.surface)
                }
            };
            if t > 0.05 && t < MAX_VIEW_M && best.is_none_or(|b| t < b.0) {
                best = Some((t, u, height, surface));
            }
        }
        best.map(|(t, u, height, surface)| Hit {
            dist: t as f32,
            u: u as f32,
            height,
            surface,
        })
    }
}

/// Lots and poles along one side of the route (`side` = 1 right, -1 left), `extra` metres
/// further from the centre line than on the right.
fn place_side(
    placed: &mut Vec<Placed>,
    seed: u64,
    route: &Route,
    side: f64,
    name: &str,
    extra: f64,
) {
    let mut d = Draw {
        seed: derive_seed(seed, &format!("world-lots-{name}")),
        n: 0,
    };
    let mut s = -25.0;
    let end = route.length_m() + 25.0;
    let mut lot = 0u64;
    while s < end {
        lot += 1;
        let surface_seed = derive_seed(seed, &format!("surface-{name}")) ^ mix64(lot);
        let kind = d.next(0.0, 1.0);
        let (len, setback, height, style) = if kind < 0.55 {
            let base = d.next(0.25, 0.85) as f32;
            let style = if d.next(0.0, 1.0) < 0.7 {
                let win_period = d.next(1.8, 4.2) as f32;
                let floor_h = d.next(2.7, 3.8) as f32;
                Style::Windows {
                    base,
                    floor_h,
                    win_w: win_period * d.next(0.35, 0.7) as f32,
                    win_period,
                    sill: d.next(0.6, 1.0) as f32,
                    win_h: floor_h * d.next(0.35, 0.6) as f32,
                }
            } else {
                Style::Panels {
                    base,
                    alt: (base * d.next(0.6, 0.85) as f32),
                    panel_w: d.next(1.2, 3.5) as f32,
                }
            };
            (
                d.next(10.0, 36.0),
                d.next(6.0, 12.0),
                d.next(6.0, 22.0) as f32,
                Some(style),
            )
        } else if kind < 0.72 {
            let style = Style::Stone {
                base: d.next(0.3, 0.7) as f32,
                amp: d.next(0.1, 0.35) as f32,
            };
            (
                d.next(8.0, 25.0),
                d.next(4.0, 5.5),
                d.next(1.2, 2.6) as f32,
                Some(style),
            )
        } else if kind < 0.87 {
            let style = Style::Foliage {
                base: d.next(0.15, 0.4) as f32,
            };
            (
                d.next(6.0, 20.0),
                d.next(5.0, 9.0),
                d.next(2.0, 6.0) as f32,
                Some(style),
            )
        } else {
            // An open lot: only what stands behind it is seen.
            (d.next(4.0, 14.0), 0.0, 0.0, None)
        };
        if let Some(style) = style {
            push_facade(
                placed,
                route,
                s,
                s + len,
                side * (setback + extra),
                height,
                Surface {
                    style,
                    seed: surface_seed,
                },
            );
        } else {
            let style = Style::Foliage {
                base: d.next(0.12, 0.3) as f32,
            };
            let behind = d.next(22.0, 35.0);
            let h = d.next(5.0, 10.0) as f32;
            push_facade(
                placed,
                route,
                s - 3.0,
                s + len + 3.0,
                side * (behind + extra),
                h,
                Surface {
                    style,
                    seed: surface_seed,
                },
            );
        }
        s += len + d.next(0.0, 3.0);
    }
    // Street furniture: poles at irregular spacing, near the kerb.
    let mut s = -20.0 + d.next(0.0, 20.0);
    let mut k = 0u64;
    while s < end {
        k += 1;
        let offset = d.next(2.5, 3.6);
        let c = beside(route, s, side * (offset + extra));
        let pole = Pole {
            c,
            radius: d.next(0.1, 0.22),
            height: d.next(4.0, 9.0) as f32,
            surface: Surface {
                style: Style::Plain {
                    base: d.next(0.05, 0.6) as f32,
                },
                seed: derive_seed(seed, &format!("pole-{name}")) ^ mix64(k),
            },
        };
        placed.push(Placed {
            s_min: s - 0.3,
            s_max: s + 0.3,
            shape: Shape::Pole(pole),
        });
        s += d.next(15.0, 60.0);
    }
}

fn push_facade(
    placed: &mut Vec<Placed>,
    route: &Route,
    s0: f64,
    s1: f64,
    setback: f64,
    height: f32,
    surface: Surface,
) {
    let pieces = ((s1 - s0) / PIECE_M).ceil().max(1.0) as usize;
    let mut u0 = 0.0;
    for k in 0..pieces {
        let sa = s0 + (s1 - s0) * k as f64 / pieces as f64;
        let sb = s0 + (s1 - s0) * (k + 1) as f64 / pieces as f64;
        let a = beside(route, sa, setback);
        let b = beside(route, sb, setback);
        // Wall pieces are seen from further along the route the further back they stand.
        let reach = setback.abs() * 1.5;
        placed.push(Placed {
            s_min: sa - reach,
            s_max: sb + reach,
            shape: Shape::Wall(Wall {
                a,
                b,
                u0,
                height,
                surface,
            }),
        });
        u0 += ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_to_the_right_hits_a_structure_and_candidates_cover_it() {
        let route = Route::generate(1, 400.0);
        let world = World::generate(1, &route);
        assert!(world.len() > 50, "only {} structures", world.len());
        let mut cand = Vec::new();
        let mut all: Vec<usize> = Vec::new();
        let mut hits = 0;
        for i in 0..80 {
            let s = 20.0 + i as f64 * 4.5;
            let p = route.pose(s);
            world.candidates(s - MAX_VIEW_M, s + MAX_VIEW_M, &mut cand);
            all.clear();
            all.extend(0..world.len());
            let dir = p.right();
            let a = world.cast([p.x, p.y], dir, &cand);
            let b = world.cast([p.x, p.y], dir, &all);
            assert_eq!(
                a.map(|h| h.dist),
                b.map(|h| h.dist),
                "candidate window missed a structure at s={s}"
            );
            if a.is_some() {
                hits += 1;
            }
            // The left side is further away (the opposite lane).
            let left = [-dir[0], -dir[1]];
            if let Some(h) = world.cast([p.x, p.y], left, &all) {
                assert!(h.dist > 5.0, "left structure at {} m", h.dist);
            }
        }
        assert!(hits > 60, "only {hits} of 80 rays hit");
    }
}
