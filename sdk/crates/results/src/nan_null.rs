//! Serde helpers that store NaN as JSON `null` and read `null` back as NaN.
//!
//! Recall is undefined (NaN) when no query has a true match; JSON has no NaN, and
//! serde_json writes NaN as `null` but refuses to read `null` into an `f64`. These helpers
//! make such values round-trip instead of making a whole record unreadable.

use serde::{Deserialize, Deserializer, Serializer};

/// Serialises an `f64`, writing NaN (and infinities) as `null`.
pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// Deserialises an `f64`, reading `null` as NaN.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The same for `Option<f64>`: `None` and NaN both become `null`; `null` reads as `None`.
pub mod option {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Serialises an optional `f64`, writing `None` and non-finite values as `null`.
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) if x.is_finite() => s.serialize_f64(*x),
            _ => s.serialize_none(),
        }
    }

    /// Deserialises an optional `f64`.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Option::<f64>::deserialize(d)
    }
}
