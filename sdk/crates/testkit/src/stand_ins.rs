//! Writers of stand-in dataset files that more than one plugin's tests need.
//!
//! Why here: the QVPR event datasets on Hugging Face (Brisbane-Event-VPR, QCR-Event-VPR,
//! QCR-Fast-and-Slow) publish their events in one HDF5 layout, and each of those plugins' tests wrote the same
//! stand-in of it. The layout is written from its published description, not with
//! eventlab-events, so a test checks the plugin's reading against an independent writer.
//! HDF5 costs nothing extra here: the suites already link it through eventlab-events.

use std::path::Path;

use eventlab_core::EventChunk;

/// Writes `ev` as `/events/{t u64, x u16, y u16, p bool}`, the layout of the QVPR event
/// HDF5 files (ticks in whatever unit the stand-in's dataset uses; `p` true for ON).
/// Fails, naming the file, where HDF5 refuses or a stamp is negative (the layout is unsigned).
pub fn write_qvpr_events_hdf5(path: &Path, ev: &EventChunk) -> Result<(), String> {
    let fail = |e: hdf5::Error| format!("cannot write the stand-in {}: {e}", path.display());
    let t =
        ev.t.iter()
            .enumerate()
            .map(|(i, &t)| {
                u64::try_from(t).map_err(|_| {
                    format!(
                        "{}: event {i} has a negative stamp {t}, which /events/t (u64) cannot hold",
                        path.display()
                    )
                })
            })
            .collect::<Result<Vec<u64>, String>>()?;
    let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
    let file = hdf5::File::create(path).map_err(fail)?;
    let group = file.create_group("events").map_err(fail)?;
    group
        .new_dataset_builder()
        .with_data(&t)
        .create("t")
        .map_err(fail)?;
    group
        .new_dataset_builder()
        .with_data(&ev.x)
        .create("x")
        .map_err(fail)?;
    group
        .new_dataset_builder()
        .with_data(&ev.y)
        .create("y")
        .map_err(fail)?;
    group
        .new_dataset_builder()
        .with_data(&p)
        .create("p")
        .map_err(fail)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_read_back_with_their_published_types() {
        let mut ev = EventChunk::default();
        ev.push(5, 1, 2, 1);
        ev.push(9, 345, 259, 0);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("stand_in.hdf5");
        write_qvpr_events_hdf5(&path, &ev).unwrap();
        let g = hdf5::File::open(&path).unwrap().group("events").unwrap();
        assert_eq!(g.dataset("t").unwrap().read_raw::<u64>().unwrap(), [5, 9]);
        assert_eq!(g.dataset("x").unwrap().read_raw::<u16>().unwrap(), [1, 345]);
        assert_eq!(g.dataset("y").unwrap().read_raw::<u16>().unwrap(), [2, 259]);
        assert_eq!(
            g.dataset("p").unwrap().read_raw::<bool>().unwrap(),
            [true, false]
        );
    }

    #[test]
    fn a_negative_stamp_is_refused_by_name() {
        let mut ev = EventChunk::default();
        ev.push(-1, 0, 0, 0);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("neg.hdf5");
        let e = write_qvpr_events_hdf5(&path, &ev).unwrap_err();
        assert!(e.contains("neg.hdf5") && e.contains("event 0"), "{e}");
        assert!(!path.exists(), "nothing written");
    }
}
