//! The cache key of a ground-truth matrix.
//!
//! The original cached its ground truth under `{ref}_{qry}_GT.npy`, so changing the
//! tolerance, the window or the offset silently reused a stale file. This key covers every
//! input: the places (ids and time spans, in order), the content of both tracks as used
//! (after the reader applied offsets and frame conversions, so reader options are covered
//! too), every parameter, and the algorithm version.

use eventlab_core::cache_key::CacheKey;
use eventlab_core::Place;
use sha2::{Digest, Sha256};

use crate::ground_truth::GtParams;
use crate::track::{PositionTrack, TrackPositions};

/// Bump when the ground-truth rule changes, so old cache entries are never reused.
pub const GT_ALGORITHM_VERSION: u32 = 1;

/// Hex SHA-256 of the places' ids and time spans, in order (`n_events` does not change the
/// ground truth and is left out).
pub fn places_fingerprint(places: &[Place]) -> String {
    let mut h = Sha256::new();
    h.update((places.len() as u64).to_le_bytes());
    for p in places {
        h.update(p.id.to_le_bytes());
        h.update(p.t_start.to_le_bytes());
        h.update(p.t_end.to_le_bytes());
    }
    hex::encode(h.finalize())
}

/// Hex SHA-256 of a track's content (unit, times, frame, positions bit for bit).
pub fn track_fingerprint(track: &PositionTrack) -> String {
    let mut h = Sha256::new();
    h.update(track.time_unit.as_str().as_bytes());
    h.update((track.t.len() as u64).to_le_bytes());
    for t in &track.t {
        h.update(t.to_le_bytes());
    }
    let mut floats = |v: &[f64]| {
        h.update((v.len() as u64).to_le_bytes());
        for x in v {
            h.update(x.to_bits().to_le_bytes());
        }
    };
    match &track.pos {
        TrackPositions::Metric { frame, x, y, z } => {
            floats(x);
            floats(y);
            floats(z);
            h.update(b"metric");
            h.update(serde_json::to_string(frame).unwrap_or_default().as_bytes());
        }
        TrackPositions::RoutePercent { pct } => {
            floats(pct);
            h.update(b"route_pct");
        }
    }
    hex::encode(h.finalize())
}

/// The cache key of `build_ground_truth` with these inputs.
pub fn gt_cache_key(
    ref_places: &[Place],
    ref_track: &PositionTrack,
    query_places: &[Place],
    query_track: &PositionTrack,
    params: &GtParams,
) -> CacheKey {
    CacheKey::new("ground_truth", GT_ALGORITHM_VERSION)
        .part("ref_places", &places_fingerprint(ref_places))
        .part("ref_track", &track_fingerprint(ref_track))
        .part("query_places", &places_fingerprint(query_places))
        .part("query_track", &track_fingerprint(query_track))
        .part("params", params)
}
