//! WGS84 geodetic, ECEF and local ENU coordinates.
//!
//! Why ENU: place matching needs distances in metres. GPS gives latitude/longitude and
//! NSAVP's Applanix gives Earth-centred (ECEF) metres, whose raw x/y are not a ground plane
//! (the original compared raw ECEF x/y). A local East-North-Up frame around an origin near the
//! route gives metric, horizontal x/y and vertical z; two traverses expressed around different
//! origins are re-projected through ECEF before they are compared.

use serde::{Deserialize, Serialize};

/// WGS84 semi-major axis (m).
const A: f64 = 6_378_137.0;
/// WGS84 flattening.
const F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared.
const E2: f64 = F * (2.0 - F);

/// A WGS84 geodetic position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Geodetic {
    /// Latitude in degrees, north positive.
    pub lat_deg: f64,
    /// Longitude in degrees, east positive.
    pub lon_deg: f64,
    /// Height above the ellipsoid in metres.
    pub height_m: f64,
}

/// Geodetic to ECEF metres.
pub fn geodetic_to_ecef(g: Geodetic) -> [f64; 3] {
    let (lat, lon) = (g.lat_deg.to_radians(), g.lon_deg.to_radians());
    let (sl, cl) = lat.sin_cos();
    let n = A / (1.0 - E2 * sl * sl).sqrt();
    let (so, co) = lon.sin_cos();
    [
        (n + g.height_m) * cl * co,
        (n + g.height_m) * cl * so,
        (n * (1.0 - E2) + g.height_m) * sl,
    ]
}

/// ECEF metres to geodetic (iterative; converges to well below a millimetre in a few steps
/// for any point near the Earth's surface).
pub fn ecef_to_geodetic(p: [f64; 3]) -> Geodetic {
    let [x, y, z] = p;
    let lon = y.atan2(x);
    let r = x.hypot(y);
    let mut lat = z.atan2(r * (1.0 - E2));
    let mut h = 0.0;
    for _ in 0..10 {
        let sl = lat.sin();
        let n = A / (1.0 - E2 * sl * sl).sqrt();
        h = if lat.cos().abs() > 1e-12 {
            r / lat.cos() - n
        } else {
            z.abs() / sl.abs() - n * (1.0 - E2)
        };
        let next = z.atan2(r * (1.0 - E2 * n / (n + h)));
        if (next - lat).abs() < 1e-14 {
            lat = next;
            break;
        }
        lat = next;
    }
    Geodetic {
        lat_deg: lat.to_degrees(),
        lon_deg: lon.to_degrees(),
        height_m: h,
    }
}

/// The rotation from ECEF offsets to ENU at `origin` (rows: east, north, up).
fn enu_rotation(origin: Geodetic) -> [[f64; 3]; 3] {
    let (sl, cl) = origin.lat_deg.to_radians().sin_cos();
    let (so, co) = origin.lon_deg.to_radians().sin_cos();
    [
        [-so, co, 0.0],
        [-sl * co, -sl * so, cl],
        [cl * co, cl * so, sl],
    ]
}

/// ECEF point to ENU metres around `origin`.
pub fn ecef_to_enu(p: [f64; 3], origin: Geodetic) -> [f64; 3] {
    let o = geodetic_to_ecef(origin);
    let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
    let m = enu_rotation(origin);
    [
        m[0][0] * d[0] + m[0][1] * d[1] + m[0][2] * d[2],
        m[1][0] * d[0] + m[1][1] * d[1] + m[1][2] * d[2],
        m[2][0] * d[0] + m[2][1] * d[1] + m[2][2] * d[2],
    ]
}

/// ENU metres around `origin` back to ECEF.
pub fn enu_to_ecef(e: [f64; 3], origin: Geodetic) -> [f64; 3] {
    let o = geodetic_to_ecef(origin);
    let m = enu_rotation(origin);
    // The rotation is orthonormal: its inverse is its transpose.
    [
        o[0] + m[0][0] * e[0] + m[1][0] * e[1] + m[2][0] * e[2],
        o[1] + m[0][1] * e[0] + m[1][1] * e[1] + m[2][1] * e[2],
        o[2] + m[0][2] * e[0] + m[1][2] * e[1] + m[2][2] * e[2],
    ]
}

/// Geodetic point to ENU metres around `origin`.
pub fn geodetic_to_enu(g: Geodetic, origin: Geodetic) -> [f64; 3] {
    ecef_to_enu(geodetic_to_ecef(g), origin)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ecef_round_trip_and_known_point() {
        // The equator at the prime meridian lies on the x axis at the semi-major axis.
        let p = geodetic_to_ecef(Geodetic {
            lat_deg: 0.0,
            lon_deg: 0.0,
            height_m: 0.0,
        });
        assert!((p[0] - A).abs() < 1e-9 && p[1].abs() < 1e-9 && p[2].abs() < 1e-9);
        // NSAVP route endpoint (UPSTREAM D4) round-trips through geodetic.
        let e = [512_123.256_980, -4_698_109.353_169, 4_269_242.045_445];
        let g = ecef_to_geodetic(e);
        assert!(
            (g.lat_deg - 42.29).abs() < 0.1 && (g.lon_deg + 83.78).abs() < 0.1,
            "{g:?}"
        );
        let back = geodetic_to_ecef(g);
        for i in 0..3 {
            assert!((back[i] - e[i]).abs() < 1e-6, "{back:?}");
        }
    }

    #[test]
    fn enu_axes_point_east_north_up() {
        let o = Geodetic {
            lat_deg: -27.47,
            lon_deg: 153.02,
            height_m: 20.0,
        };
        // One arc-second of latitude north is about 30.78 m north (meridian radius 6,348,981 m at 27.47 S).
        let n = geodetic_to_enu(
            Geodetic {
                lat_deg: o.lat_deg + 1.0 / 3600.0,
                ..o
            },
            o,
        );
        assert!(
            n[0].abs() < 1e-6 && (n[1] - 30.78).abs() < 0.01 && n[2].abs() < 0.01,
            "{n:?}"
        );
        let e = geodetic_to_enu(
            Geodetic {
                lon_deg: o.lon_deg + 1.0 / 3600.0,
                ..o
            },
            o,
        );
        assert!(e[0] > 27.0 && e[0] < 28.0 && e[1].abs() < 0.01, "{e:?}");
        let u = geodetic_to_enu(
            Geodetic {
                height_m: o.height_m + 10.0,
                ..o
            },
            o,
        );
        assert!((u[2] - 10.0).abs() < 1e-6 && u[0].abs() < 1e-6);
        let p = [123.0, -45.0, 6.0];
        let back = ecef_to_enu(enu_to_ecef(p, o), o);
        assert!((0..3).all(|i| (back[i] - p[i]).abs() < 1e-6), "{back:?}");
    }

    #[test]
    fn the_equator_inverse_is_exact_enough() {
        let g = ecef_to_geodetic(geodetic_to_ecef(Geodetic {
            lat_deg: 0.0,
            lon_deg: 10.0,
            height_m: 5.0,
        }));
        assert!(
            g.lat_deg.abs() < 1e-9 && (g.height_m - 5.0).abs() < 1e-6,
            "{g:?}"
        );
    }
}
