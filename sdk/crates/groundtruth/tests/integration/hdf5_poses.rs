//! HDF5 poses: an NSAVP-like Applanix file (u64 TAI ns, ECEF N x 3) written here.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::geo::geodetic_to_ecef;
use eventlab_groundtruth::{read_hdf5_poses, Geodetic, Hdf5Frame, Hdf5PoseSpec, TrackPositions};

fn write(path: &std::path::Path, times: &[u64], positions: &[f64], cols: usize) {
    let f = hdf5::File::create(path).unwrap();
    let g = f.create_group("pose_base_link").unwrap();
    g.new_dataset::<u64>()
        .shape(times.len())
        .create("timestamps")
        .unwrap()
        .write_raw(times)
        .unwrap();
    g.new_dataset::<f64>()
        .shape((positions.len() / cols, cols))
        .create("positions")
        .unwrap()
        .write_raw(positions)
        .unwrap();
}

#[test]
fn nsavp_layout_reads_as_enu() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("R0_FA0_applanix.h5");
    let o = Geodetic {
        lat_deg: 42.2934,
        lon_deg: -83.7757,
        height_m: 250.0,
    };
    let north = Geodetic {
        lat_deg: o.lat_deg + 0.001,
        ..o
    }; // about 111.1 m north
    let mut flat = Vec::new();
    for g in [o, north] {
        flat.extend_from_slice(&geodetic_to_ecef(g));
    }
    let t0 = 1_700_000_037_000_000_000u64;
    write(&p, &[t0, t0 + 5_000_000], &flat, 3);
    let tr = read_hdf5_poses(&p, &Hdf5PoseSpec::nsavp(TimeUnit::Us)).unwrap();
    assert_eq!(tr.t, vec![1_700_000_037_000_000, 1_700_000_037_005_000]);
    let TrackPositions::Metric { x, y, z, .. } = &tr.pos else {
        panic!()
    };
    assert!(x[0].abs() < 1e-6 && y[0].abs() < 1e-6 && z[0].abs() < 1e-6);
    assert!(
        x[1].abs() < 1e-6 && (y[1] - 111.1).abs() < 0.1 && z[1].abs() < 1.0,
        "{x:?} {y:?} {z:?}"
    );
}

#[test]
fn shapes_and_paths_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.h5");
    write(&p, &[0, 1, 2], &[0.0; 6], 2); // 3 times, 3 x 2 positions: ECEF needs 3 columns
    let err = read_hdf5_poses(&p, &Hdf5PoseSpec::nsavp(TimeUnit::Ns))
        .unwrap_err()
        .to_string();
    assert!(err.contains("bad.h5") && err.contains("3 columns"), "{err}");
    let mut local = Hdf5PoseSpec::nsavp(TimeUnit::Ns);
    local.frame = Hdf5Frame::Local {
        name: "odom".into(),
    };
    let tr = read_hdf5_poses(&p, &local).unwrap();
    assert_eq!(tr.len(), 3);
    write(&p, &[0, 1], &[0.0; 9], 3); // 2 times, 3 rows
    let err = read_hdf5_poses(&p, &local).unwrap_err().to_string();
    assert!(err.contains("must be 2 x 2 or 2 x 3"), "{err}");
    local.time_dataset = "/nope".into();
    let err = read_hdf5_poses(&p, &local).unwrap_err().to_string();
    assert!(err.contains("/nope"), "{err}");
    std::fs::write(&p, b"not hdf5").unwrap();
    assert!(read_hdf5_poses(&p, &local)
        .unwrap_err()
        .to_string()
        .contains("bad.h5"));
}
