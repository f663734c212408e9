//! GPS NMEA 0183 logs (RMC and GGA sentences) to a metric track.
//!
//! Why an own parser: only two sentence types matter, the checksum must be verified (the
//! original's pynmea2 path did not reject corrupt lines), and time handling must be explicit.
//! NMEA carries UTC time of day; RMC adds the date. With dates, every fix gets an absolute UTC
//! time, so midnight is crossed correctly; GGA-only logs roll over to the next day when the
//! time of day jumps back by more than 12 hours (the original broke across midnight).
//!
//! Times in the event clock: Brisbane-Event-VPR's GPS comes from a consumer camera whose first
//! fix corresponds to `video_beginning` (epoch seconds, in bag time), so
//! [`NmeaTimeBase::RelativeToFirstFix`] maps the first fix there and keeps the NMEA time
//! differences. Datasets whose events are stamped in UTC use [`NmeaTimeBase::UtcEpoch`].
//!
//! Positions: latitude/longitude (and GGA's altitude plus geoid separation, the ellipsoidal
//! height) become ENU metres around the first fix, or around a given origin. Void RMC fixes
//! (status V) and GGA fixes with quality 0 are skipped. Consecutive sentences with the same
//! time (an RMC/GGA pair) become one fix. A fix whose time is not after the previous fix is
//! dropped and counted. Every skipped line is counted in [`NmeaReport`]; with
//! `strict: true` the first bad line is an error instead.

use std::path::Path;

use eventlab_core::TimeUnit;
use serde::{Deserialize, Serialize};

use crate::error::GtError;
use crate::geo::{geodetic_to_enu, Geodetic};
use crate::track::{MetricFrame, PositionTrack, TrackPositions};

const NS_PER_DAY: i64 = 86_400_000_000_000;

/// How NMEA times map to the traverse's event clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum NmeaTimeBase {
    /// The first fix is at `first_fix_at` (ticks of the output unit); later fixes keep their
    /// UTC time difference to it.
    RelativeToFirstFix {
        /// Event-clock time of the first fix.
        first_fix_at: i64,
    },
    /// Event time = UTC epoch time of the fix + `offset` ticks. Needs RMC dates.
    UtcEpoch {
        /// Added to the UTC epoch time, in ticks of the output unit.
        offset: i64,
    },
}

impl NmeaTimeBase {
    /// The first fix at `seconds` (a decimal epoch time such as Brisbane-Event-VPR's
    /// `video_beginning`, 1587540271.65 for sunset2) in ticks of `unit`, scaled exactly from
    /// its decimal digits. `None` if it does not fit.
    pub fn first_fix_at_seconds(seconds: f64, unit: TimeUnit) -> Option<Self> {
        crate::ticks::parse_ticks(&format!("{seconds}"), TimeUnit::S, unit)
            .map(|first_fix_at| NmeaTimeBase::RelativeToFirstFix { first_fix_at })
    }
}

/// Options of [`read_nmea`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NmeaOptions {
    /// Unit of the track's times.
    pub time_unit: TimeUnit,
    /// How times map to the event clock.
    pub time_base: NmeaTimeBase,
    /// ENU origin; `None` uses the first fix.
    pub origin: Option<Geodetic>,
    /// Fail on the first bad line instead of skipping and counting it.
    pub strict: bool,
}

/// What a log contained.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct NmeaReport {
    /// Lines read.
    pub lines: usize,
    /// Fixes in the track.
    pub fixes: usize,
    /// Valid RMC sentences.
    pub rmc: usize,
    /// Valid GGA sentences.
    pub gga: usize,
    /// Sentences whose checksum did not match (or was missing).
    pub bad_checksum: usize,
    /// RMC/GGA sentences with unparsable fields.
    pub malformed: usize,
    /// Valid sentences without a fix (RMC status V, GGA quality 0, empty fields).
    pub no_fix: usize,
    /// Valid sentences of other types (GSV, VTG, GSA, ...).
    pub other_sentences: usize,
    /// Lines that are not NMEA sentences at all.
    pub not_nmea: usize,
    /// Sentences merged into the previous fix (same time).
    pub merged: usize,
    /// Fixes dropped because their time was not after the previous fix.
    pub out_of_order: usize,
    /// The first skipped line and why, to show the user.
    pub first_problem: Option<String>,
}

/// One fix as parsed, before times are resolved.
#[derive(Debug, Clone, Copy)]
struct RawFix {
    day: Option<i64>,
    tod_ns: i64,
    lat: f64,
    lon: f64,
    height: Option<f64>,
}

/// Reads an NMEA log into an ENU track (with what was skipped).
pub fn read_nmea(
    path: &Path,
    options: &NmeaOptions,
) -> Result<(PositionTrack, NmeaReport), GtError> {
    let bytes = std::fs::read(path).map_err(|e| GtError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    parse_nmea(&bytes, path, options)
}

/// Parses the bytes of an NMEA log (`path` only names it in errors).
pub fn parse_nmea(
    bytes: &[u8],
    path: &Path,
    options: &NmeaOptions,
) -> Result<(PositionTrack, NmeaReport), GtError> {
    let mut report = NmeaReport::default();
    let mut fixes: Vec<RawFix> = Vec::new();
    let mut offset = 0usize;
    for (idx, raw) in bytes.split_inclusive(|&b| b == b'\n').enumerate() {
        let line_no = idx + 1;
        let line_offset = offset;
        offset += raw.len();
        report.lines += 1;
        let trimmed = trim_ascii(raw);
        if trimmed.is_empty() {
            continue;
        }
        match parse_sentence(trimmed) {
            Ok(Sentence::Fix(fix, kind)) => {
                match kind {
                    Kind::Rmc => report.rmc += 1,
                    Kind::Gga => report.gga += 1,
                }
                fixes.push(fix);
            }
            Ok(Sentence::NoFix) => report.no_fix += 1,
            Ok(Sentence::Other) => report.other_sentences += 1,
            Err(problem) => {
                match problem {
                    Problem::NotNmea => report.not_nmea += 1,
                    Problem::Checksum(_) => report.bad_checksum += 1,
                    Problem::Malformed(_) => report.malformed += 1,
                }
                let reason = problem.to_string();
                if options.strict {
                    return Err(GtError::Parse {
                        path: path.to_path_buf(),
                        line: line_no,
                        byte_offset: line_offset,
                        reason,
                    });
                }
                if report.first_problem.is_none() {
                    report.first_problem =
                        Some(format!("line {line_no} (byte {line_offset}): {reason}"));
                }
            }
        }
    }
    if fixes.is_empty() {
        return Err(GtError::BadFile {
            path: path.to_path_buf(),
            reason: format!(
                "no valid RMC/GGA fix in {} lines ({} without fix, {} bad checksums, {} malformed, {} not NMEA)",
                report.lines, report.no_fix, report.bad_checksum, report.malformed, report.not_nmea
            ),
        });
    }
    let has_dates = fixes.iter().any(|f| f.day.is_some());
    if matches!(options.time_base, NmeaTimeBase::UtcEpoch { .. }) && !has_dates {
        return Err(GtError::BadFile {
            path: path.to_path_buf(),
            reason: "UTC epoch times need RMC sentences with a date; this log has none (use RelativeToFirstFix)".into(),
        });
    }
    let absolute = resolve_days(&fixes);

    // Merge same-time sentences, drop non-increasing times.
    let mut kept: Vec<(i64, RawFix)> = Vec::with_capacity(fixes.len());
    for (abs, fix) in absolute.into_iter().zip(fixes) {
        match kept.last_mut() {
            Some((last, prev)) if abs == *last => {
                report.merged += 1;
                if prev.height.is_none() {
                    prev.height = fix.height;
                }
            }
            Some((last, _)) if abs < *last => report.out_of_order += 1,
            _ => kept.push((abs, fix)),
        }
    }
    report.fixes = kept.len();

    let unit = options.time_unit;
    let first_abs = kept[0].0;
    let mut t = Vec::with_capacity(kept.len());
    for (abs, _) in &kept {
        let ticks = match options.time_base {
            NmeaTimeBase::RelativeToFirstFix { first_fix_at } => {
                first_fix_at.checked_add(ns_to_unit(abs - first_abs, unit))
            }
            NmeaTimeBase::UtcEpoch { offset } => ns_to_unit(*abs, unit).checked_add(offset),
        };
        t.push(ticks.ok_or_else(|| GtError::BadFile {
            path: path.to_path_buf(),
            reason: "fix time overflows i64".into(),
        })?);
    }
    // Heights: a missing one takes the previous known height (the first known for leading
    // fixes, 0 if the log has none), so RMC-only stretches do not jump to the ellipsoid.
    let first_height = kept.iter().find_map(|(_, f)| f.height).unwrap_or(0.0);
    let mut last_height = first_height;
    let geo: Vec<Geodetic> = kept
        .iter()
        .map(|(_, f)| {
            last_height = f.height.unwrap_or(last_height);
            Geodetic {
                lat_deg: f.lat,
                lon_deg: f.lon,
                height_m: last_height,
            }
        })
        .collect();
    let origin = options.origin.unwrap_or(geo[0]);
    let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
    for g in &geo {
        let p = geodetic_to_enu(*g, origin);
        x.push(p[0]);
        y.push(p[1]);
        z.push(p[2]);
    }
    let track = PositionTrack::new(
        unit,
        t,
        TrackPositions::Metric {
            frame: MetricFrame::Enu { origin },
            x,
            y,
            z,
        },
    )
    .map_err(|e| GtError::BadFile {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    Ok((track, report))
}

/// Nanoseconds to ticks of `unit`, rounded to the nearest tick.
fn ns_to_unit(ns: i64, unit: TimeUnit) -> i64 {
    let per = 1_000_000_000 / unit.ticks_per_second();
    (ns + per / 2).div_euclid(per)
}

/// Absolute UTC nanoseconds per fix. With dates: undated fixes take the date of the nearest
/// earlier dated fix (leading ones the first date, walking backwards) and roll the day when
/// the time of day wraps. Without dates: day 0 plus the same rollover rule.
fn resolve_days(fixes: &[RawFix]) -> Vec<i64> {
    const HALF_DAY: i64 = NS_PER_DAY / 2;
    let mut days = vec![0i64; fixes.len()];
    let first_dated = fixes.iter().position(|f| f.day.is_some());
    let start = first_dated.unwrap_or(0);
    let mut day = first_dated.and_then(|i| fixes[i].day).unwrap_or(0);
    // Forward from the first dated fix (or the first fix).
    let mut last_tod = fixes[start].tod_ns;
    for i in start..fixes.len() {
        match fixes[i].day {
            Some(d) => day = d,
            None if fixes[i].tod_ns < last_tod - HALF_DAY => day += 1,
            None => {}
        }
        days[i] = day;
        last_tod = fixes[i].tod_ns;
    }
    // Backward over the leading undated fixes.
    let mut day = days[start];
    let mut next_tod = fixes[start].tod_ns;
    for i in (0..start).rev() {
        if fixes[i].tod_ns > next_tod + HALF_DAY {
            day -= 1;
        }
        days[i] = day;
        next_tod = fixes[i].tod_ns;
    }
    fixes
        .iter()
        .zip(days)
        .map(|(f, d)| d * NS_PER_DAY + f.tod_ns)
        .collect()
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Rmc,
    Gga,
}

enum Sentence {
    Fix(RawFix, Kind),
    NoFix,
    Other,
}

#[derive(Debug)]
enum Problem {
    NotNmea,
    Checksum(String),
    Malformed(String),
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Problem::NotNmea => f.write_str("not an NMEA sentence (no leading $)"),
            Problem::Checksum(m) | Problem::Malformed(m) => f.write_str(m),
        }
    }
}

fn trim_ascii(b: &[u8]) -> &[u8] {
    let start = b
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(b.len());
    let end = b
        .iter()
        .rposition(|c| !c.is_ascii_whitespace())
        .map_or(start, |e| e + 1);
    &b[start..end]
}

fn parse_sentence(line: &[u8]) -> Result<Sentence, Problem> {
    if line.first() != Some(&b'$') {
        return Err(Problem::NotNmea);
    }
    let star = line
        .iter()
        .rposition(|&b| b == b'*')
        .ok_or_else(|| Problem::Checksum("no *checksum".into()))?;
    let body = &line[1..star];
    let given = std::str::from_utf8(&line[star + 1..])
        .ok()
        .filter(|h| h.len() == 2)
        .and_then(|h| u8::from_str_radix(h, 16).ok())
        .ok_or_else(|| Problem::Checksum("checksum is not two hex digits".into()))?;
    let computed = body.iter().fold(0u8, |a, &b| a ^ b);
    if given != computed {
        return Err(Problem::Checksum(format!(
            "checksum {given:02X} does not match the sentence ({computed:02X})"
        )));
    }
    let body = std::str::from_utf8(body)
        .map_err(|_| Problem::Malformed("sentence is not ASCII".into()))?;
    let fields: Vec<&str> = body.split(',').collect();
    let address = fields[0];
    if address.len() < 5 {
        return Err(Problem::Malformed(format!(
            "address {address:?} is too short"
        )));
    }
    let kind = if address.ends_with("RMC") {
        Kind::Rmc
    } else if address.ends_with("GGA") {
        Kind::Gga
    } else {
        return Ok(Sentence::Other);
    };
    let field = |i: usize| fields.get(i).copied().unwrap_or("");
    let malformed =
        |what: &str, v: &str| Problem::Malformed(format!("{address}: {what} {v:?} is invalid"));
    let (time, lat, ns, lon, ew) = match kind {
        Kind::Rmc => {
            if fields.len() < 10 {
                return Err(Problem::Malformed(format!(
                    "{address} has {} fields, expected at least 10",
                    fields.len()
                )));
            }
            if field(2) != "A" {
                return Ok(Sentence::NoFix);
            }
            (field(1), field(3), field(4), field(5), field(6))
        }
        Kind::Gga => {
            if fields.len() < 10 {
                return Err(Problem::Malformed(format!(
                    "{address} has {} fields, expected at least 10",
                    fields.len()
                )));
            }
            if field(6).is_empty() || field(6) == "0" {
                return Ok(Sentence::NoFix);
            }
            (field(1), field(2), field(3), field(4), field(5))
        }
    };
    if time.is_empty() || lat.is_empty() || lon.is_empty() {
        return Ok(Sentence::NoFix);
    }
    let tod_ns = parse_time_of_day(time).ok_or_else(|| malformed("time", time))?;
    let lat = parse_angle(lat, 2, 90.0).ok_or_else(|| malformed("latitude", lat))?;
    let lon = parse_angle(lon, 3, 180.0).ok_or_else(|| malformed("longitude", lon))?;
    let lat = match ns {
        "N" => lat,
        "S" => -lat,
        other => return Err(malformed("N/S indicator", other)),
    };
    let lon = match ew {
        "E" => lon,
        "W" => -lon,
        other => return Err(malformed("E/W indicator", other)),
    };
    let (day, height) = match kind {
        Kind::Rmc => {
            let date = field(9);
            let day = if date.is_empty() {
                None
            } else {
                Some(parse_date(date).ok_or_else(|| malformed("date", date))?)
            };
            (day, None)
        }
        Kind::Gga => {
            let alt = field(9);
            let height = if alt.is_empty() {
                None
            } else {
                let a: f64 = alt.parse().map_err(|_| malformed("altitude", alt))?;
                let sep: f64 = if field(11).is_empty() {
                    0.0
                } else {
                    field(11)
                        .parse()
                        .map_err(|_| malformed("geoid separation", field(11)))?
                };
                Some(a + sep)
            };
            (None, height)
        }
    };
    Ok(Sentence::Fix(
        RawFix {
            day,
            tod_ns,
            lat,
            lon,
            height,
        },
        kind,
    ))
}

/// `hhmmss` or `hhmmss.s...` to nanoseconds of the day (a leap second 60 is accepted).
fn parse_time_of_day(s: &str) -> Option<i64> {
    let (whole, frac) = s.split_once('.').unwrap_or((s, ""));
    if whole.len() != 6
        || !whole.bytes().all(|b| b.is_ascii_digit())
        || !frac.bytes().all(|b| b.is_ascii_digit())
        || frac.len() > 9
    {
        return None;
    }
    let num = |r: std::ops::Range<usize>| whole[r].parse::<i64>().ok();
    let (h, m, sec) = (num(0..2)?, num(2..4)?, num(4..6)?);
    if h > 23 || m > 59 || sec > 60 {
        return None;
    }
    let frac_ns = if frac.is_empty() {
        0
    } else {
        frac.parse::<i64>().ok()? * 10i64.pow(9 - frac.len() as u32)
    };
    Some(((h * 60 + m) * 60 + sec) * 1_000_000_000 + frac_ns)
}

/// `ddmm.mmmm` (deg_digits = 2) or `dddmm.mmmm` (3) to degrees.
fn parse_angle(s: &str, deg_digits: usize, max: f64) -> Option<f64> {
    let dot = s.find('.').unwrap_or(s.len());
    if dot != deg_digits + 2 || !s[..dot].bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let deg: f64 = s[..deg_digits].parse().ok()?;
    let min: f64 = s[deg_digits..].parse().ok()?;
    let v = deg + min / 60.0;
    (min < 60.0 && v <= max && v.is_finite()).then_some(v)
}

/// `ddmmyy` to days since 1970-01-01 (years 80-99 are 19xx, 00-79 are 20xx).
fn parse_date(s: &str) -> Option<i64> {
    if s.len() != 6 || !s.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let d: i64 = s[0..2].parse().ok()?;
    let m: i64 = s[2..4].parse().ok()?;
    let yy: i64 = s[4..6].parse().ok()?;
    let y = if yy >= 80 { 1900 + yy } else { 2000 + yy };
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let month_days = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    if !(1..=12).contains(&m) || d < 1 || d > month_days[(m - 1) as usize] {
        return None;
    }
    Some(days_from_civil(y, m, d))
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_times_and_angles() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(parse_date("210420"), Some(18_373)); // 2020-04-21
        assert_eq!(parse_date("290220"), Some(18_321)); // 2020-02-29 (leap year)
        assert_eq!(parse_date("300220"), None);
        assert_eq!(parse_time_of_day("235959.5"), Some(86_399_500_000_000));
        assert_eq!(parse_time_of_day("240000"), None);
        assert_eq!(parse_time_of_day("1200"), None);
        assert_eq!(parse_angle("2728.188", 2, 90.0), Some(27.0 + 28.188 / 60.0));
        assert_eq!(parse_angle("15301.5", 3, 180.0), Some(153.0 + 1.5 / 60.0));
        assert_eq!(parse_angle("2760.0", 2, 90.0), None);
        assert_eq!(parse_angle("27.5", 2, 90.0), None);
        assert_eq!(ns_to_unit(1_500, TimeUnit::Us), 2);
        assert_eq!(ns_to_unit(-1_500, TimeUnit::Us), -1);
    }
}
