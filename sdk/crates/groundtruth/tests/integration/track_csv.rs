//! The standard track file: round trips of every kind, and errors that point at the line.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::{
    parse_track_csv, read_track_csv, write_track_csv, Geodetic, GtError, MetricFrame,
    PositionTrack, TrackPositions,
};
use std::path::Path;

#[test]
fn metric_enu_local_and_route_percent_round_trip_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let tracks = [
        PositionTrack::new(
            TimeUnit::Us,
            vec![1_587_540_271_650_000, 1_587_540_272_650_000],
            TrackPositions::Metric {
                frame: MetricFrame::Enu {
                    origin: Geodetic {
                        lat_deg: -27.4698,
                        lon_deg: 153.0251,
                        height_m: 12.5,
                    },
                },
                x: vec![0.0, 0.1 + 0.2],
                y: vec![-1e-9, 12345.678901234],
                z: vec![0.0, -3.0],
            },
        )
        .unwrap(),
        PositionTrack::new(
            TimeUnit::Ns,
            vec![-5, 7],
            TrackPositions::Metric {
                frame: MetricFrame::Local {
                    name: "optitrack room".into(),
                },
                x: vec![1.0, 2.0],
                y: vec![0.0; 2],
                z: vec![0.5; 2],
            },
        )
        .unwrap(),
        PositionTrack::new(
            TimeUnit::S,
            vec![0, 6, 13],
            TrackPositions::RoutePercent {
                pct: vec![0.0, 100.0 / 3.0, 100.0],
            },
        )
        .unwrap(),
    ];
    for (i, tr) in tracks.iter().enumerate() {
        let p = dir.path().join(format!("t{i}.csv"));
        write_track_csv(&p, tr).unwrap();
        assert_eq!(
            &read_track_csv(&p).unwrap(),
            tr,
            "{}",
            std::fs::read_to_string(&p).unwrap()
        );
    }
    let text = std::fs::read_to_string(dir.path().join("t0.csv")).unwrap();
    assert!(
        text.contains("\nt_us,x_m,y_m,z_m\n1587540271650000,0,-0.000000001,0\n"),
        "{text}"
    );
}

#[test]
fn a_file_without_frame_line_is_in_the_default_local_frame() {
    let tr = parse_track_csv("t_ms,x_m,y_m,z_m\n0,1,2,3\n10,4,5,6\n", Path::new("x.csv")).unwrap();
    assert_eq!(tr.frame(), Some(&MetricFrame::default_local()));
    assert_eq!(tr.time_unit, TimeUnit::Ms);
}

#[test]
fn errors_name_file_line_and_byte_offset() {
    let p = Path::new("track.csv");
    let cases: [(&str, &str); 7] = [
        ("t_minutes,x_m,y_m,z_m\n", "track.csv:1 (byte 0)"),
        ("t_us,x,y\n", "must be t_<unit>,x_m,y_m,z_m"),
        (
            "t_us,route_pct\n0,1\n1.5,2\n",
            "track.csv:3 (byte 19): time \"1.5\" is not an integer",
        ),
        ("t_us,route_pct\n0,1\n2,abc\n", "value \"abc\""),
        ("t_us,x_m,y_m,z_m\n0,1,2\n", "expected 4 fields, found 3"),
        ("t_us,route_pct\n0,1\n0,2\n", "strictly increase"),
        ("# frame: mars\nt_us,x_m,y_m,z_m\n", "unknown frame"),
    ];
    for (text, want) in cases {
        let err = parse_track_csv(text, p).unwrap_err().to_string();
        assert!(err.contains(want), "{text:?}: {err}");
        assert!(err.contains("track.csv"), "{err}");
    }
    assert!(matches!(
        parse_track_csv("# only comments\n", p),
        Err(GtError::BadFile { .. })
    ));
    assert!(matches!(
        read_track_csv(Path::new("/nonexistent/t.csv")),
        Err(GtError::Io { .. })
    ));
}

#[test]
fn a_failed_write_keeps_the_old_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("t.csv");
    let good = PositionTrack::new(
        TimeUnit::S,
        vec![0, 1],
        TrackPositions::RoutePercent {
            pct: vec![0.0, 1.0],
        },
    )
    .unwrap();
    write_track_csv(&p, &good).unwrap();
    let bad = PositionTrack {
        time_unit: TimeUnit::S,
        t: vec![1, 0],
        pos: TrackPositions::RoutePercent {
            pct: vec![0.0, 1.0],
        },
    };
    assert!(write_track_csv(&p, &bad).is_err());
    assert_eq!(read_track_csv(&p).unwrap(), good);
}
