//! From stored values to eventlab's columns (`t` i64, `x`/`y` u16, `p` u8 0/1), checked.
//!
//! Every value that does not fit (a u64 timestamp beyond i64, a NaN time, a negative or
//! too large coordinate, a polarity that is neither OFF nor ON in the declared encoding)
//! is an error that names the file, the dataset and the event index; nothing is clamped
//! or wrapped silently. The standard layout's own types pass through without a copy.

use crate::column::ColumnData;
use crate::error::EventsError;
use crate::layout::PolarityEncoding;
use std::path::Path;

/// Where the values came from, for error messages.
pub(crate) struct Ctx<'a> {
    pub(crate) path: &'a Path,
    pub(crate) dataset: &'a str,
    /// Event index of the first value.
    pub(crate) base: u64,
}

impl Ctx<'_> {
    fn bad(&self, i: usize, value: impl std::fmt::Display, problem: &str) -> EventsError {
        EventsError::BadValue {
            path: self.path.to_path_buf(),
            dataset: self.dataset.to_string(),
            index: self.base + i as u64,
            value: value.to_string(),
            problem: problem.to_string(),
        }
    }
}

/// How stored timestamps become output ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum TimeScale {
    /// Integer storage: output = stored + offset (same unit).
    Integer {
        /// Offset added to every timestamp.
        offset: i64,
    },
    /// Float storage: output = round(stored * factor) + offset.
    Float {
        /// Output ticks per stored unit.
        factor: f64,
        /// Offset in output ticks.
        offset: i64,
    },
}

macro_rules! int_to_time {
    ($v:expr, $ctx:expr, $offset:expr) => {{
        let mut out = Vec::with_capacity($v.len());
        for (i, &raw) in $v.iter().enumerate() {
            let wide = i128::from(raw) + i128::from($offset);
            let t = i64::try_from(wide)
                .map_err(|_| $ctx.bad(i, raw, "timestamp does not fit in int64"))?;
            out.push(t);
        }
        out
    }};
}

macro_rules! float_to_time {
    ($v:expr, $ctx:expr, $factor:expr, $offset:expr) => {{
        let mut out = Vec::with_capacity($v.len());
        for (i, &raw) in $v.iter().enumerate() {
            let scaled = (f64::from(raw) * $factor).round() + $offset as f64;
            if !scaled.is_finite() || scaled.abs() >= 9.2e18 {
                return Err($ctx.bad(i, raw, "timestamp is not a finite number in int64 range"));
            }
            out.push(scaled as i64);
        }
        out
    }};
}

/// Converts stored timestamps to output ticks.
pub(crate) fn to_time(
    data: ColumnData,
    scale: TimeScale,
    ctx: &Ctx<'_>,
) -> Result<Vec<i64>, EventsError> {
    match scale {
        TimeScale::Integer { offset } => Ok(match data {
            ColumnData::I64(v) if offset == 0 => v,
            ColumnData::I64(v) => int_to_time!(v, ctx, offset),
            ColumnData::U64(v) => int_to_time!(v, ctx, offset),
            ColumnData::I32(v) => int_to_time!(v, ctx, offset),
            ColumnData::U32(v) => int_to_time!(v, ctx, offset),
            ColumnData::I16(v) => int_to_time!(v, ctx, offset),
            ColumnData::U16(v) => int_to_time!(v, ctx, offset),
            ColumnData::I8(v) => int_to_time!(v, ctx, offset),
            ColumnData::U8(v) => int_to_time!(v, ctx, offset),
            ColumnData::F32(_) | ColumnData::F64(_) | ColumnData::Bool(_) => {
                return Err(ctx.bad(
                    0,
                    "?",
                    "internal: integer time scale on a non-integer column",
                ))
            }
        }),
        TimeScale::Float { factor, offset } => Ok(match data {
            ColumnData::F64(v) => float_to_time!(v, ctx, factor, offset),
            ColumnData::F32(v) => float_to_time!(v, ctx, factor, offset),
            _ => return Err(ctx.bad(0, "?", "internal: float time scale on a non-float column")),
        }),
    }
}

macro_rules! int_to_coord {
    ($v:expr, $ctx:expr) => {{
        let mut out = Vec::with_capacity($v.len());
        for (i, &raw) in $v.iter().enumerate() {
            let c = u16::try_from(i128::from(raw))
                .map_err(|_| $ctx.bad(i, raw, "coordinate is negative or larger than 65535"))?;
            out.push(c);
        }
        out
    }};
}

macro_rules! float_to_coord {
    ($v:expr, $ctx:expr) => {{
        let mut out = Vec::with_capacity($v.len());
        for (i, &raw) in $v.iter().enumerate() {
            let f = f64::from(raw);
            if f.fract() != 0.0 || !(0.0..=65535.0).contains(&f) {
                return Err($ctx.bad(i, raw, "coordinate is not a whole number in 0..=65535"));
            }
            out.push(f as u16);
        }
        out
    }};
}

/// Converts stored coordinates to u16.
pub(crate) fn to_coord(data: ColumnData, ctx: &Ctx<'_>) -> Result<Vec<u16>, EventsError> {
    Ok(match data {
        ColumnData::U16(v) => v,
        ColumnData::U8(v) => v.into_iter().map(u16::from).collect(),
        ColumnData::I8(v) => int_to_coord!(v, ctx),
        ColumnData::I16(v) => int_to_coord!(v, ctx),
        ColumnData::I32(v) => int_to_coord!(v, ctx),
        ColumnData::U32(v) => int_to_coord!(v, ctx),
        ColumnData::I64(v) => int_to_coord!(v, ctx),
        ColumnData::U64(v) => int_to_coord!(v, ctx),
        ColumnData::F32(v) => float_to_coord!(v, ctx),
        ColumnData::F64(v) => float_to_coord!(v, ctx),
        ColumnData::Bool(_) => {
            return Err(ctx.bad(0, "bool", "a boolean dataset cannot hold coordinates"))
        }
    })
}

macro_rules! int_to_polarity {
    ($v:expr, $ctx:expr, $enc:expr) => {{
        let mut out = Vec::with_capacity($v.len());
        for (i, &raw) in $v.iter().enumerate() {
            out.push(
                polarity_of(i128::from(raw), $enc)
                    .ok_or_else(|| polarity_error($ctx, i, raw, $enc))?,
            );
        }
        out
    }};
}

macro_rules! float_to_polarity {
    ($v:expr, $ctx:expr, $enc:expr) => {{
        let mut out = Vec::with_capacity($v.len());
        for (i, &raw) in $v.iter().enumerate() {
            let f = f64::from(raw);
            let p = if f.fract() == 0.0 && f.abs() <= 1.0 {
                polarity_of(f as i128, $enc)
            } else {
                None
            };
            out.push(p.ok_or_else(|| polarity_error($ctx, i, raw, $enc))?);
        }
        out
    }};
}

fn polarity_of(v: i128, enc: PolarityEncoding) -> Option<u8> {
    match (enc, v) {
        (PolarityEncoding::ZeroOne | PolarityEncoding::Bool, 0) => Some(0),
        (PolarityEncoding::ZeroOne | PolarityEncoding::Bool, 1) => Some(1),
        (PolarityEncoding::MinusOnePlusOne, -1) => Some(0),
        (PolarityEncoding::MinusOnePlusOne, 1) => Some(1),
        _ => None,
    }
}

fn polarity_error(
    ctx: &Ctx<'_>,
    i: usize,
    raw: impl std::fmt::Display,
    enc: PolarityEncoding,
) -> EventsError {
    let expected = match enc {
        PolarityEncoding::ZeroOne | PolarityEncoding::Bool => {
            "polarity must be 0 (OFF) or 1 (ON) in the declared encoding; if the file uses -1/+1, declare polarity: minus_one_plus_one"
        }
        PolarityEncoding::MinusOnePlusOne => {
            "polarity must be -1 (OFF) or +1 (ON) in the declared encoding; if the file uses 0/1, declare polarity: zero_one"
        }
    };
    ctx.bad(i, raw, expected)
}

/// Converts stored polarities to 0/1.
pub(crate) fn to_polarity(
    data: ColumnData,
    enc: PolarityEncoding,
    ctx: &Ctx<'_>,
) -> Result<Vec<u8>, EventsError> {
    Ok(match data {
        ColumnData::U8(v) | ColumnData::Bool(v) if enc != PolarityEncoding::MinusOnePlusOne => {
            // A vectorised maximum first; the search for the bad value only on failure.
            if crate::checks::max_u8(&v) > 1 {
                let i = v.iter().position(|&b| b > 1).unwrap_or(0);
                return Err(polarity_error(ctx, i, v[i], enc));
            }
            v
        }
        ColumnData::U8(v) | ColumnData::Bool(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::I8(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::I16(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::U16(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::I32(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::U32(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::I64(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::U64(v) => int_to_polarity!(v, ctx, enc),
        ColumnData::F32(v) => float_to_polarity!(v, ctx, enc),
        ColumnData::F64(v) => float_to_polarity!(v, ctx, enc),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> Ctx<'static> {
        Ctx {
            path: Path::new("f.h5"),
            dataset: "/events/x",
            base: 100,
        }
    }

    #[test]
    fn times_convert_with_offset_and_scale() {
        let t = to_time(
            ColumnData::U64(vec![1, 2]),
            TimeScale::Integer { offset: 10 },
            &ctx(),
        )
        .unwrap();
        assert_eq!(t, vec![11, 12]);
        let t = to_time(
            ColumnData::F64(vec![0.5, 1.0000005]),
            TimeScale::Float {
                factor: 1e6,
                offset: 3,
            },
            &ctx(),
        )
        .unwrap();
        assert_eq!(t, vec![500_003, 1_000_004]);
        let e = to_time(
            ColumnData::U64(vec![0, u64::MAX]),
            TimeScale::Integer { offset: 0 },
            &ctx(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("[101]"), "{e}");
        assert!(to_time(
            ColumnData::F64(vec![f64::NAN]),
            TimeScale::Float {
                factor: 1.0,
                offset: 0
            },
            &ctx()
        )
        .is_err());
    }

    #[test]
    fn coordinates_reject_negative_and_fractional() {
        assert_eq!(
            to_coord(ColumnData::I16(vec![0, 345]), &ctx()).unwrap(),
            vec![0, 345]
        );
        let e = to_coord(ColumnData::I16(vec![3, -1]), &ctx()).unwrap_err();
        assert!(e.to_string().contains("/events/x[101] = -1"), "{e}");
        assert!(to_coord(ColumnData::F32(vec![1.5]), &ctx()).is_err());
    }

    #[test]
    fn polarity_encodings() {
        let enc = PolarityEncoding::MinusOnePlusOne;
        assert_eq!(
            to_polarity(ColumnData::I8(vec![-1, 1, 1]), enc, &ctx()).unwrap(),
            vec![0, 1, 1]
        );
        assert!(to_polarity(ColumnData::I8(vec![0]), enc, &ctx()).is_err());
        assert_eq!(
            to_polarity(ColumnData::F32(vec![-1.0, 1.0]), enc, &ctx()).unwrap(),
            vec![0, 1]
        );
        let e = to_polarity(
            ColumnData::U8(vec![0, 1, 2]),
            PolarityEncoding::ZeroOne,
            &ctx(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("[102] = 2"), "{e}");
        let e =
            to_polarity(ColumnData::I8(vec![-1]), PolarityEncoding::ZeroOne, &ctx()).unwrap_err();
        assert!(e.to_string().contains("minus_one_plus_one"), "{e}");
    }
}
