//! Pose CSV with configurable columns: local odometry, geodetic and ECEF.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::geo::geodetic_to_ecef;
use eventlab_groundtruth::{
    parse_pose_csv, read_pose_csv, CsvColumn, CsvPoseSpec, CsvPositions, Geodetic, MetricFrame,
    TrackPositions,
};
use std::path::Path;

fn spec(positions: CsvPositions) -> CsvPoseSpec {
    CsvPoseSpec {
        delimiter: ',',
        has_header: true,
        time: CsvColumn::Name("t".into()),
        time_unit_in_file: TimeUnit::S,
        time_unit: TimeUnit::Us,
        time_offset: 0,
        positions,
        origin: None,
    }
}

fn xyz(tr: &eventlab_groundtruth::PositionTrack) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    match &tr.pos {
        TrackPositions::Metric { x, y, z, .. } => (x.clone(), y.clone(), z.clone()),
        _ => panic!("not metric"),
    }
}

#[test]
fn qcr_fast_slow_style_odometry() {
    // {t (ROS s, float), x, y}; events start at 1629361542.25 s, so the offset moves the
    // track onto the stream-relative microsecond clock.
    let text = "t,x,y\n1629361542.25,0.0,0.0\n1629361543.250001,1.5,-0.25\n";
    let mut s = spec(CsvPositions::Local {
        x: CsvColumn::Name("x".into()),
        y: CsvColumn::Name("y".into()),
        z: None,
        frame_name: "map".into(),
    });
    s.time_offset = -1_629_361_542_250_000;
    let tr = parse_pose_csv(text, Path::new("odom.csv"), &s).unwrap();
    assert_eq!(tr.t, vec![0, 1_000_001]);
    assert_eq!(xyz(&tr), (vec![0.0, 1.5], vec![0.0, -0.25], vec![0.0, 0.0]));
    assert_eq!(tr.frame(), Some(&MetricFrame::Local { name: "map".into() }));
}

#[test]
fn geodetic_and_ecef_columns_become_the_same_enu_track() {
    let o = Geodetic {
        lat_deg: 42.29,
        lon_deg: -83.78,
        height_m: 200.0,
    };
    let p1 = Geodetic {
        lat_deg: 42.2901,
        lon_deg: -83.7799,
        height_m: 201.0,
    };
    let geo_text = format!(
        "lat;lon;h;stamp\n{};{};{};100\n{};{};{};200\n",
        o.lat_deg, o.lon_deg, o.height_m, p1.lat_deg, p1.lon_deg, p1.height_m
    );
    let mut g = spec(CsvPositions::Geodetic {
        lat: CsvColumn::Index(0),
        lon: CsvColumn::Index(1),
        height: Some(CsvColumn::Index(2)),
    });
    g.delimiter = ';';
    g.time = CsvColumn::Name("stamp".into());
    g.time_unit_in_file = TimeUnit::Ms;
    let from_geo = parse_pose_csv(&geo_text, Path::new("g.csv"), &g).unwrap();
    let (e0, e1) = (geodetic_to_ecef(o), geodetic_to_ecef(p1));
    let ecef_text = format!(
        "{} {} {} 0.1\n{} {} {} 0.2\n",
        e0[0], e0[1], e0[2], e1[0], e1[1], e1[2]
    );
    let mut e = spec(CsvPositions::Ecef {
        x: CsvColumn::Index(0),
        y: CsvColumn::Index(1),
        z: CsvColumn::Index(2),
    });
    e.delimiter = ' ';
    e.has_header = false;
    e.time = CsvColumn::Index(3);
    let from_ecef = parse_pose_csv(&ecef_text, Path::new("e.csv"), &e).unwrap();
    assert_eq!(from_geo.t, vec![100_000, 200_000]);
    assert_eq!(from_ecef.t, from_geo.t);
    let (a, b) = (xyz(&from_geo), xyz(&from_ecef));
    // 0.0001 deg north ~ 11.1 m, 0.0001 deg east ~ 8.2 m at 42.29 N, 1 m up.
    assert!(
        (a.0[1] - 8.24).abs() < 0.02
            && (a.1[1] - 11.11).abs() < 0.02
            && (a.2[1] - 1.0).abs() < 0.01,
        "{a:?}"
    );
    for i in 0..2 {
        assert!(
            (a.0[i] - b.0[i]).abs() < 1e-6
                && (a.1[i] - b.1[i]).abs() < 1e-6
                && (a.2[i] - b.2[i]).abs() < 1e-6
        );
    }
}

#[test]
fn missing_columns_and_bad_values_are_reported() {
    let s = spec(CsvPositions::Local {
        x: CsvColumn::Name("x".into()),
        y: CsvColumn::Name("north".into()),
        z: None,
        frame_name: "m".into(),
    });
    let err = parse_pose_csv("t,x,y\n0,0,0\n", Path::new("o.csv"), &s)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("o.csv") && err.contains("no column named \"north\""),
        "{err}"
    );
    let s = spec(CsvPositions::Local {
        x: CsvColumn::Name("x".into()),
        y: CsvColumn::Name("y".into()),
        z: None,
        frame_name: "m".into(),
    });
    let err = parse_pose_csv("t,x,y\n0,0,0\n1,zero,0\n", Path::new("o.csv"), &s)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("o.csv:3 (byte 12)") && err.contains("\"zero\""),
        "{err}"
    );
    let err = parse_pose_csv("t,x,y\n0,0\n", Path::new("o.csv"), &s)
        .unwrap_err()
        .to_string();
    assert!(err.contains("column 2 is missing"), "{err}");
    assert!(read_pose_csv(Path::new("/nonexistent.csv"), &s)
        .unwrap_err()
        .to_string()
        .contains("/nonexistent.csv"));
}
