//! Places a method defines itself (plugin-api 1.1).
//!
//! Why: the host normally builds ground truth for the frames it made, and a matrix's place
//! ids are frame indices. A method that slices the events itself (Sparse-Event-VPR's
//! constant-event-count frames) has other places; it lists their time spans here, on
//! [`MatrixOutput::places`](crate::types::MatrixOutput::places), and the host builds the
//! ground truth from those spans, never from frames that happen to share an id.

use serde::{Deserialize, Serialize};

/// The places of both traverses when a method defined them itself (plugin-api 1.1).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MethodPlaces {
    /// Reference places; every reference id in the matrix's sidecar must be listed.
    pub reference: Vec<MethodPlace>,
    /// Query places; every query id in the matrix's sidecar must be listed.
    pub query: Vec<MethodPlace>,
}

impl MethodPlaces {
    /// Checks the lists against the ids a matrix's sidecar names: ids unique per traverse,
    /// `t_start <= t_end`, and every sidecar id listed. The error says which rule failed
    /// for which id; the host and the conformance kit both apply it.
    pub fn check_covers(&self, ref_ids: &[u32], query_ids: &[u32]) -> Result<(), String> {
        for (side, places, ids) in [
            ("reference", &self.reference, ref_ids),
            ("query", &self.query, query_ids),
        ] {
            let mut seen = std::collections::HashSet::with_capacity(places.len());
            for p in places.iter() {
                if !seen.insert(p.id) {
                    return Err(format!("{side} place id {} is listed twice", p.id));
                }
                if p.t_end < p.t_start {
                    return Err(format!(
                        "{side} place {} ends ({}) before it starts ({})",
                        p.id, p.t_end, p.t_start
                    ));
                }
            }
            if let Some(id) = ids.iter().find(|id| !seen.contains(id)) {
                return Err(format!(
                    "the matrix names {side} place {id}, which the method's places do not list"
                ));
            }
        }
        Ok(())
    }
}

/// One place a method defined: an id and the event time span it covers, in the traverse's
/// time unit ([`TraverseInput::time_unit`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MethodPlace {
    /// The id the matrix sidecar uses (unique within its traverse).
    pub id: u32,
    /// First tick covered (inclusive).
    pub t_start: i64,
    /// Last tick covered (exclusive); at least `t_start`.
    pub t_end: i64,
    /// Events the place was built from (informational).
    #[serde(default)]
    pub n_events: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn place(id: u32, t_start: i64, t_end: i64) -> MethodPlace {
        MethodPlace {
            id,
            t_start,
            t_end,
            n_events: 0,
        }
    }

    fn places() -> MethodPlaces {
        MethodPlaces {
            reference: vec![place(0, 0, 10), place(1, 10, 20), place(2, 20, 20)],
            query: vec![place(7, 5, 9)],
        }
    }

    #[test]
    fn covering_lists_pass_and_each_rule_is_named() {
        assert_eq!(places().check_covers(&[0, 2], &[7]), Ok(()));
        let missing = places().check_covers(&[0, 3], &[7]).unwrap_err();
        assert!(missing.contains("reference place 3"), "{missing}");
        let missing_q = places().check_covers(&[0], &[8]).unwrap_err();
        assert!(missing_q.contains("query place 8"), "{missing_q}");
        let mut twice = places();
        twice.query.push(place(7, 9, 12));
        let e = twice.check_covers(&[0], &[7]).unwrap_err();
        assert!(e.contains("query place id 7 is listed twice"), "{e}");
        let mut backwards = places();
        backwards.reference[1] = place(1, 20, 10);
        let e = backwards.check_covers(&[0], &[7]).unwrap_err();
        assert!(
            e.contains("reference place 1 ends (10) before it starts (20)"),
            "{e}"
        );
    }

    #[test]
    fn json_without_n_events_reads_and_round_trips() {
        let p: MethodPlace =
            serde_json::from_str(r#"{"id": 3, "t_start": 1, "t_end": 2}"#).unwrap();
        assert_eq!(p, place(3, 1, 2));
        let all = places();
        let back: MethodPlaces =
            serde_json::from_str(&serde_json::to_string(&all).unwrap()).unwrap();
        assert_eq!(back, all);
    }

    #[test]
    fn matrix_outputs_without_places_keep_the_1_0_json() {
        use crate::types::{MatrixKind, MatrixOutput};
        let old = r#"{"path": "/o/raw.npy", "name": "raw", "kind": "distance", "primary": true}"#;
        let m: MatrixOutput = serde_json::from_str(old).unwrap();
        assert_eq!(
            m,
            MatrixOutput::new("/o/raw.npy", "raw", MatrixKind::Distance).with_primary(true)
        );
        assert!(!serde_json::to_string(&m).unwrap().contains("places"));
        let with = m.with_places(places());
        let back: MatrixOutput =
            serde_json::from_str(&serde_json::to_string(&with).unwrap()).unwrap();
        assert_eq!(back.places, Some(places()));
    }
}
