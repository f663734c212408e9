//! NMEA: checksums, RMC/GGA, date rollover at midnight, the Brisbane time base, ENU
//! positions, and counted or strict handling of bad lines.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::{
    parse_nmea, read_nmea, GtError, NmeaOptions, NmeaTimeBase, TrackPositions,
};
use std::path::Path;

/// `$<body>*<xor of body bytes>` (the NMEA checksum, computed here independently).
fn sentence(body: &str) -> String {
    let x = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{x:02X}")
}

fn rmc(time: &str, lat: &str, lon: &str, date: &str) -> String {
    sentence(&format!(
        "GPRMC,{time},A,{lat},S,{lon},E,10.0,90.0,{date},,"
    ))
}

fn gga(time: &str, lat: &str, lon: &str, alt: &str) -> String {
    sentence(&format!(
        "GPGGA,{time},{lat},S,{lon},E,1,08,0.9,{alt},M,40.0,M,,"
    ))
}

fn opts(time_base: NmeaTimeBase) -> NmeaOptions {
    NmeaOptions {
        time_unit: TimeUnit::Ns,
        time_base,
        origin: None,
        strict: false,
    }
}

fn xyz(tr: &eventlab_groundtruth::PositionTrack) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    match &tr.pos {
        TrackPositions::Metric { x, y, z, .. } => (x.clone(), y.clone(), z.clone()),
        _ => panic!("not metric"),
    }
}

#[test]
fn the_textbook_sentences_parse() {
    // The classic NMEA examples (checksums 47 and 6A as published), same time -> one fix.
    let text = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\r\n\
                $GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\r\n";
    let (tr, rep) = parse_nmea(
        text.as_bytes(),
        Path::new("t.nmea"),
        &opts(NmeaTimeBase::UtcEpoch { offset: 0 }),
    )
    .unwrap();
    assert_eq!((rep.gga, rep.rmc, rep.merged, rep.fixes), (1, 1, 1, 1));
    // 1994-03-23 12:35:19 UTC = 764426119 s since the epoch.
    assert_eq!(tr.t, vec![764_426_119_000_000_000]);
    match tr.frame().unwrap() {
        eventlab_groundtruth::MetricFrame::Enu { origin } => {
            assert!((origin.lat_deg - (48.0 + 7.038 / 60.0)).abs() < 1e-12);
            assert!((origin.lon_deg - (11.0 + 31.0 / 60.0)).abs() < 1e-12);
            assert!(
                (origin.height_m - (545.4 + 46.9)).abs() < 1e-9,
                "{origin:?}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn brisbane_time_base_and_enu_metres() {
    // Three fixes 1 s apart, moving north by 0.001' of latitude each (about 1.84 m at 27.5 S).
    // First fix mapped to video_beginning = 1587540271.65 s (sunset2).
    let lines = [
        rmc("072431.00", "2728.0000", "15301.0000", "220420"),
        rmc("072432.00", "2727.9990", "15301.0000", "220420"),
        rmc("072433.00", "2727.9980", "15301.0000", "220420"),
    ];
    let text = lines.join("\n");
    let base = NmeaTimeBase::RelativeToFirstFix {
        first_fix_at: 1_587_540_271_650_000_000,
    };
    let (tr, rep) = parse_nmea(text.as_bytes(), Path::new("b.nmea"), &opts(base)).unwrap();
    assert_eq!(rep.fixes, 3);
    assert_eq!(
        tr.t,
        vec![
            1_587_540_271_650_000_000,
            1_587_540_272_650_000_000,
            1_587_540_273_650_000_000
        ]
    );
    let (x, y, _) = xyz(&tr);
    assert_eq!((x[0], y[0]), (0.0, 0.0));
    // 0.001 arc-minute at 27.47 S: meridian radius 6,348,981 m * 0.001/60 deg in rad = 1.8467 m.
    assert!(
        (y[1] - 1.8467).abs() < 0.001 && x[1].abs() < 1e-6,
        "{x:?} {y:?}"
    );
    assert!((y[2] - 2.0 * 1.8467).abs() < 0.002);
}

#[test]
fn midnight_is_crossed_with_and_without_dates() {
    // With dates: 23:59:59 on 2020-04-21 then 00:00:01 on 2020-04-22 -> 2 s apart.
    let dated = [
        rmc("235959", "2728.0000", "15301.0000", "210420"),
        rmc("000001", "2728.0000", "15301.0010", "220420"),
    ]
    .join("\n");
    let base = NmeaTimeBase::RelativeToFirstFix { first_fix_at: 0 };
    let (tr, _) = parse_nmea(dated.as_bytes(), Path::new("d.nmea"), &opts(base)).unwrap();
    assert_eq!(tr.t, vec![0, 2_000_000_000]);
    // GGA only (no dates): the time of day jumps back by ~24 h -> next day.
    let undated = [
        gga("235959.5", "2728.0000", "15301.0000", "10.0"),
        gga("000000.5", "2728.0000", "15301.0010", "10.0"),
    ]
    .join("\n");
    let (tr, _) = parse_nmea(undated.as_bytes(), Path::new("u.nmea"), &opts(base)).unwrap();
    assert_eq!(tr.t, vec![0, 1_000_000_000]);
    // Leading GGA before the first dated RMC, across midnight: the GGA belongs to the day before.
    let mixed = [
        gga("235959", "2728.0000", "15301.0000", "10.0"),
        rmc("000001", "2728.0000", "15301.0010", "220420"),
    ]
    .join("\n");
    let (tr, _) = parse_nmea(
        mixed.as_bytes(),
        Path::new("m.nmea"),
        &opts(NmeaTimeBase::UtcEpoch { offset: 0 }),
    )
    .unwrap();
    // 2020-04-22 00:00:01 UTC = 1587513601 s.
    assert_eq!(
        tr.t,
        vec![1_587_513_599_000_000_000, 1_587_513_601_000_000_000]
    );
    // UTC epoch needs dates.
    let err = parse_nmea(
        undated.as_bytes(),
        Path::new("u.nmea"),
        &opts(NmeaTimeBase::UtcEpoch { offset: 0 }),
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("need RMC sentences with a date"),
        "{err}"
    );
}

#[test]
fn bad_lines_are_counted_or_fatal_in_strict_mode() {
    let good1 = rmc("120000", "2728.0000", "15301.0000", "210420");
    let good2 = rmc("120001", "2728.0000", "15301.0010", "210420");
    let mut corrupt = rmc("120002", "2728.0000", "15301.0020", "210420");
    corrupt.replace_range(10..11, "9"); // change a digit, keep the old checksum
    let void = sentence("GPRMC,120003,V,,,,,,,210420,,");
    let gsv = sentence("GPGSV,3,1,11,03,03,111,00,04,15,270,00,06,01,010,00,13,06,292,00");
    let back = rmc("115959", "2728.0000", "15301.0030", "210420"); // before the previous fix
    let text = [
        good1.as_str(),
        "garbage line",
        &corrupt,
        &void,
        &gsv,
        &good2,
        &back,
        "",
        "$GPRMC,no checksum",
    ]
    .join("\n");
    let (tr, rep) = parse_nmea(
        text.as_bytes(),
        Path::new("x.nmea"),
        &opts(NmeaTimeBase::RelativeToFirstFix { first_fix_at: 0 }),
    )
    .unwrap();
    assert_eq!(tr.len(), 2);
    assert_eq!(
        (
            rep.not_nmea,
            rep.bad_checksum,
            rep.no_fix,
            rep.other_sentences,
            rep.out_of_order
        ),
        (1, 2, 1, 1, 1)
    );
    assert_eq!(rep.rmc, 3);
    assert!(
        rep.first_problem
            .as_deref()
            .unwrap()
            .starts_with("line 2 (byte "),
        "{:?}",
        rep.first_problem
    );

    let mut strict = opts(NmeaTimeBase::RelativeToFirstFix { first_fix_at: 0 });
    strict.strict = true;
    let err = parse_nmea(text.as_bytes(), Path::new("x.nmea"), &strict).unwrap_err();
    let offset = good1.len() + 1;
    assert!(matches!(err, GtError::Parse { line: 2, .. }), "{err}");
    assert!(
        err.to_string()
            .contains(&format!("x.nmea:2 (byte {offset})")),
        "{err}"
    );
}

#[test]
fn a_log_without_fixes_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("empty.nmea");
    std::fs::write(&p, sentence("GPRMC,120003,V,,,,,,,210420,,")).unwrap();
    let err = read_nmea(
        &p,
        &opts(NmeaTimeBase::RelativeToFirstFix { first_fix_at: 0 }),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("empty.nmea") && err.contains("no valid RMC/GGA fix"),
        "{err}"
    );
    let malformed = rmc("126099", "2728.0000", "15301.0000", "210420"); // 60 minutes
    std::fs::write(&p, malformed).unwrap();
    let err = read_nmea(
        &p,
        &opts(NmeaTimeBase::RelativeToFirstFix { first_fix_at: 0 }),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("1 malformed"), "{err}");
}
