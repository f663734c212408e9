//! Motion capture in the TUM layout, on the real Event Camera Dataset sample.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::{parse_tum, read_tum, TrackPositions, TumOptions};
use std::path::{Path, PathBuf};

/// The shared samples folder (`EVENTLAB_SAMPLES` overrides); missing samples fail loudly.
fn samples() -> PathBuf {
    let dir = std::env::var_os("EVENTLAB_SAMPLES")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/work/shared/data/samples"));
    assert!(
        dir.is_dir(),
        "sample recordings not found at {} (set EVENTLAB_SAMPLES)",
        dir.display()
    );
    dir
}

fn opts() -> TumOptions {
    TumOptions {
        time_unit: TimeUnit::Ns,
        time_offset: 0,
        frame_name: "optitrack".into(),
    }
}

#[test]
fn ecd_slider_depth_groundtruth() {
    // SOURCES.md: 339 poses, 0.0223 .. 3.40 s, 1-D slider motion.
    let p = samples().join("ecd_slider_depth/groundtruth.txt");
    let tr = read_tum(&p, &opts()).unwrap();
    assert_eq!(tr.len(), 339);
    assert_eq!(tr.span(), (22_291_582, 3_402_486_198));
    let TrackPositions::Metric { x, y, z, .. } = &tr.pos else {
        panic!()
    };
    assert_eq!((x[0], x[338]), (0.1116875, 1.0924375));
    assert!(
        y.iter().chain(z).all(|&v| v == 0.0),
        "slider moves along x only"
    );
}

#[test]
fn offsets_comments_and_errors() {
    let text = "# t x y z qx qy qz qw\n1.5 1 2 3 0 0 0 1\n2.5,4,5,6,0,0,0,1\n";
    let mut o = opts();
    o.time_unit = TimeUnit::Us;
    o.time_offset = 10;
    let tr = parse_tum(text, Path::new("g.txt"), &o).unwrap();
    assert_eq!(tr.t, vec![1_500_010, 2_500_010]);
    let bad_q = "1.0 0 0 0 0 0 0 2\n";
    let err = parse_tum(bad_q, Path::new("g.txt"), &o)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("g.txt:1 (byte 0)") && err.contains("quaternion norm"),
        "{err}"
    );
    let short = "1.0 0 0 0 0 0 0 1\n2.0 0 0 0\n";
    let err = parse_tum(short, Path::new("g.txt"), &o)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("g.txt:2 (byte 18)") && err.contains("expected 8 fields"),
        "{err}"
    );
    let backwards = "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n";
    assert!(parse_tum(backwards, Path::new("g.txt"), &o)
        .unwrap_err()
        .to_string()
        .contains("not after"));
}
