//! Bad inputs end in clear errors that name the file and the problem.

mod common;

use common::{drain, meta, random_stream, write_ds};
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{
    info, EventReader, EventsError, LayoutMapping, OnUnsorted, ReadOptions, StandardWriter,
};
use hdf5::types::VarLenUnicode;
use std::path::{Path, PathBuf};

const SENSOR: SensorSize = SensorSize::new(346, 260);

fn string_attr(loc: &hdf5::Location, name: &str, value: &str) {
    let v: VarLenUnicode = value.parse().unwrap();
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .unwrap()
        .write_scalar(&v)
        .unwrap();
}

/// A generic `/events/{t,x,y,p}` file (no writer attributes) with optional unit and size.
fn generic_file(
    dir: &Path,
    name: &str,
    ev: &EventChunk,
    unit: Option<&str>,
    sized: bool,
) -> PathBuf {
    let path = dir.join(name);
    let f = hdf5::File::create(&path).unwrap();
    let g = f.create_group("events").unwrap();
    if let Some(u) = unit {
        string_attr(&g, "time_unit", u);
    }
    if sized {
        g.new_attr::<i64>()
            .shape(())
            .create("width")
            .unwrap()
            .write_scalar(&346i64)
            .unwrap();
        g.new_attr::<i64>()
            .shape(())
            .create("height")
            .unwrap()
            .write_scalar(&260i64)
            .unwrap();
    }
    write_ds(&f, "events/t", &ev.t, Some(1000), true);
    write_ds(&f, "events/x", &ev.x, Some(1000), true);
    write_ds(&f, "events/y", &ev.y, Some(1000), true);
    write_ds(&f, "events/p", &ev.p, Some(1000), true);
    path
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

#[test]
fn truncated_file_is_reported_as_truncated() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.h5");
    let mut w = StandardWriter::create(&path, &meta(SENSOR, TimeUnit::Ns)).unwrap();
    w.append(&random_stream(1, 100_000, SENSOR)).unwrap();
    w.finish().unwrap();
    let len = std::fs::metadata(&path).unwrap().len();
    let f = std::fs::OpenOptions::new().write(true).open(&path).unwrap();
    f.set_len(len * 6 / 10).unwrap();
    let e = EventReader::open(&path).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, EventsError::Truncated { .. }), "{msg}");
    assert!(msg.contains("cut.h5") && msg.contains("truncated"), "{msg}");
}

#[test]
fn garbage_and_missing_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("noise.h5");
    std::fs::write(
        &path,
        (0..10_000u32)
            .map(|i| (i * 7919 % 251) as u8)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let e = EventReader::open(&path).unwrap_err();
    assert!(matches!(e, EventsError::NotHdf5 { .. }), "{e}");
    assert!(e.to_string().contains("noise.h5"));
    let e = EventReader::open(&dir.path().join("absent.h5")).unwrap_err();
    assert!(matches!(e, EventsError::Io { .. }), "{e}");
    assert!(e.to_string().contains("absent.h5"));
}

#[test]
fn units_are_never_guessed() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(2, 2500, SENSOR);
    let none = generic_file(dir.path(), "nounit.h5", &ev, None, true);
    let e = EventReader::open(&none).unwrap_err();
    assert!(matches!(e, EventsError::NoTimeUnit { .. }), "{e}");
    assert!(
        e.to_string().contains("nounit.h5") && e.to_string().contains("time_unit"),
        "{e}"
    );
    // Declared in the mapping: fine.
    let mut m = LayoutMapping::standard();
    m.time_unit = Some(TimeUnit::Us);
    let mut r = EventReader::open_with(&none, &m).unwrap();
    assert_eq!(drain(&mut r, 100), ev);

    let weird = generic_file(dir.path(), "minutes.h5", &ev, Some("minutes"), true);
    let e = EventReader::open(&weird).unwrap_err();
    assert!(matches!(e, EventsError::UnknownUnit { .. }), "{e}");
    assert!(
        e.to_string().contains("/events@time_unit") && e.to_string().contains("minutes"),
        "{e}"
    );

    let ns = generic_file(dir.path(), "ns.h5", &ev, Some("ns"), true);
    let e = EventReader::open_with(&ns, &m).unwrap_err();
    assert!(matches!(e, EventsError::UnitConflict { .. }), "{e}");
    let r = EventReader::open(&ns).unwrap();
    assert_eq!(r.layout_name(), "generic");
    assert_eq!(r.meta().time_unit, TimeUnit::Ns);
}

#[test]
fn backwards_time_is_counted_refused_or_really_sorted() {
    let dir = tempfile::tempdir().unwrap();
    let mut ev = random_stream(3, 4000, SENSOR);
    // Three backward steps, with ties so that stability matters.
    ev.t[100] = ev.t[99] - 5;
    ev.t[2000] = ev.t[0];
    ev.t[3999] = ev.t[3998] - 1;
    let path = generic_file(dir.path(), "unsorted.h5", &ev, Some("us"), true);
    let e = EventReader::open(&path).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(e, EventsError::TimeBackwards { index: 100, .. }),
        "{msg}"
    );
    assert!(
        msg.contains("3 backward steps") && msg.contains("unsorted.h5"),
        "{msg}"
    );

    let opts = ReadOptions {
        on_unsorted: OnUnsorted::Sort,
    };
    let mut r = EventReader::open_with_options(&path, None, opts).unwrap();
    assert!(r.is_sorted_in_memory());
    assert_eq!(r.backwards_steps(), Some(3));
    // Naive stable sort in test code.
    let mut idx: Vec<usize> = (0..ev.len()).collect();
    idx.sort_by_key(|&i| ev.t[i]);
    let expect = EventChunk {
        t: idx.iter().map(|&i| ev.t[i]).collect(),
        x: idx.iter().map(|&i| ev.x[i]).collect(),
        y: idx.iter().map(|&i| ev.y[i]).collect(),
        p: idx.iter().map(|&i| ev.p[i]).collect(),
    };
    assert_eq!(drain(&mut r, 333), expect);
    assert_eq!(r.t_range(), Some((expect.t[0], expect.t[3999])));
    let probe = ev.t[2500];
    assert_eq!(
        r.seek_time(probe).unwrap(),
        expect.t.iter().position(|&v| v >= probe).unwrap() as u64
    );

    let i = info(&path).unwrap();
    assert_eq!(i.backwards_steps, 3);
    assert_eq!(i.n_events, 4000);
}

#[test]
fn backwards_time_in_a_standard_file_fails_while_streaming() {
    let dir = tempfile::tempdir().unwrap();
    let mut ev = random_stream(4, 3000, SENSOR);
    ev.t[2222] = ev.t[2221] - 1;
    let path = generic_file(dir.path(), "std.h5", &ev, Some("ns"), true);
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let g = f.group("events").unwrap();
        g.new_attr::<i64>()
            .shape(())
            .create("eventlab_format")
            .unwrap()
            .write_scalar(&1i64)
            .unwrap();
    }
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(r.layout_name(), "standard");
    let mut buf = EventChunk::default();
    let mut err = None;
    for _ in 0..10 {
        match r.next_chunk(&mut buf, 1000) {
            Ok(true) => continue,
            Ok(false) => break,
            Err(e) => {
                err = Some(e);
                break;
            }
        }
    }
    let e = err.expect("backwards step not detected");
    assert!(
        matches!(e, EventsError::TimeBackwards { index: 2222, .. }),
        "{e}"
    );
    // With a chunk boundary exactly at the step.
    r.seek_index(0).unwrap();
    assert!(r.next_chunk(&mut buf, 2222).unwrap());
    assert!(matches!(
        r.next_chunk(&mut buf, 10).unwrap_err(),
        EventsError::TimeBackwards { index: 2222, .. }
    ));
}

/// With streaming checks off (for consumers that check themselves, like the frame
/// builder) the same bad events are handed out as stored; random access still refuses them.
#[test]
fn stream_checks_can_be_left_to_the_consumer() {
    let dir = tempfile::tempdir().unwrap();
    let mut ev = random_stream(4, 3000, SENSOR);
    ev.t[2222] = ev.t[2221] - 1;
    ev.x[1234] = 400;
    let path = generic_file(dir.path(), "std.h5", &ev, Some("ns"), true);
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let g = f.group("events").unwrap();
        g.new_attr::<i64>()
            .shape(())
            .create("eventlab_format")
            .unwrap()
            .write_scalar(&1i64)
            .unwrap();
    }
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(r.layout_name(), "standard");
    assert!(matches!(
        drain_result(&mut r, 1000),
        Err(EventsError::OutOfSensor { index: 1234, .. })
    ));
    r.set_stream_checks(false);
    for step in [1000, 2222, 5000] {
        r.seek_index(0).unwrap();
        assert_eq!(drain_result(&mut r, step).unwrap(), ev, "step {step}");
    }
    assert!(matches!(
        r.read_range(1000..2000).unwrap_err(),
        EventsError::OutOfSensor { index: 1234, .. }
    ));
    r.set_stream_checks(true);
    r.seek_index(2000).unwrap();
    assert!(matches!(
        drain_result(&mut r, 1000),
        Err(EventsError::TimeBackwards { index: 2222, .. })
    ));
}

fn drain_result(r: &mut EventReader, step: usize) -> Result<EventChunk, EventsError> {
    let mut all = EventChunk::default();
    let mut buf = EventChunk::default();
    while r.next_chunk(&mut buf, step)? {
        all.extend_from(&buf);
    }
    Ok(all)
}

#[test]
fn coordinates_outside_the_sensor_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut ev = random_stream(5, 2000, SENSOR);
    ev.y[1500] = 260;
    let path = generic_file(dir.path(), "outside.h5", &ev, Some("us"), true);
    let mut r = EventReader::open(&path).unwrap();
    let e = r.read_range(1000..2000).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            EventsError::OutOfSensor {
                index: 1500,
                y: 260,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("346x260") && msg.contains("outside.h5"),
        "{msg}"
    );
    assert!(r.read_range(0..1500).is_ok());
}

#[test]
fn ragged_columns_missing_datasets_and_unknown_layouts() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(6, 100, SENSOR);
    let path = dir.path().join("ragged.h5");
    {
        let f = hdf5::File::create(&path).unwrap();
        let g = f.create_group("events").unwrap();
        string_attr(&g, "time_unit", "us");
        write_ds(&f, "events/t", &ev.t, None, false);
        write_ds(&f, "events/x", &ev.x[..99], None, false);
        write_ds(&f, "events/y", &ev.y, None, false);
        write_ds(&f, "events/p", &ev.p, None, false);
    }
    let mut m = LayoutMapping::standard();
    m.sensor = Some(SENSOR);
    let e = EventReader::open_with(&path, &m).unwrap_err();
    assert!(matches!(e, EventsError::ColumnLengths { .. }), "{e}");
    assert!(e.to_string().contains("/events/x=99"), "{e}");

    let mut missing = m.clone();
    missing.p = "polarity".to_string();
    let e = EventReader::open_with(&path, &missing).unwrap_err();
    assert!(e.to_string().contains("/events/polarity not found"), "{e}");

    let other = dir.path().join("other.h5");
    {
        let f = hdf5::File::create(&other).unwrap();
        write_ds(&f, "frames", &[1u8, 2, 3], None, false);
    }
    let e = EventReader::open(&other).unwrap_err();
    assert!(matches!(e, EventsError::UnknownLayout { .. }), "{e}");
    assert!(e.to_string().contains("frames"), "{e}");
}

#[test]
fn h5py_libver_latest_file_is_explained() {
    let path = fixture("libver_latest.h5");
    match EventReader::open(&path) {
        // A libhdf5 new enough to read it is fine too; the events must then be right.
        Ok(r) => {
            eprintln!("opened with libhdf5 {:?}", hdf5::library_version());
            assert!(
                hdf5::library_version() >= (1, 12, 0),
                "libhdf5 1.10 should not read this file"
            );
            assert_eq!(r.len(), 1000)
        }
        Err(e) => {
            let msg = e.to_string();
            eprintln!("{msg}");
            assert!(matches!(e, EventsError::NewerFormat { .. }), "{msg}");
            assert!(
                msg.contains("libver='latest'") && msg.contains("libver_latest.h5"),
                "{msg}"
            );
        }
    }
}

#[test]
fn h5py_lzf_file_matches_its_expected_values() {
    let path = fixture("h5py_lzf_eventlab_v0.h5");
    let expected = std::fs::read_to_string(fixture("h5py_lzf_eventlab_v0.txt")).unwrap();
    let mut ev = EventChunk::default();
    for line in expected.lines() {
        let v: Vec<i64> = line
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        ev.push(v[0], v[1] as u16, v[2] as u16, v[3] as u8);
    }
    let mut m = LayoutMapping::eventlab_v0();
    m.sensor = Some(SENSOR);
    let mut r = EventReader::open_with(&path, &m).unwrap();
    assert_eq!(r.compression(), "lzf");
    assert_eq!(drain(&mut r, 128), ev);
    let i = info(&path).unwrap();
    assert_eq!(i.layout, "eventlab_v0");
    assert_eq!(i.n_on, ev.p.iter().map(|&p| p as u64).sum::<u64>());
}

#[test]
fn plugin_filter_that_is_not_installed_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dsec_blosc.h5");
    let ev = random_stream(7, 2000, SENSOR);
    {
        let f = hdf5::File::create(&path).unwrap();
        f.create_group("events").unwrap();
        // Blosc (HDF5 filter 32001), as DSEC stores its events. The high-level crate
        // refuses to add an absent filter, so the property list is made with the C API,
        // marking the filter optional (libhdf5 then stores the chunks unfiltered).
        fn blosc_dataset<T: hdf5::H5Type>(group: &hdf5::Group, name: &str, data: &[T]) {
            use hdf5_sys::{h5d, h5p, h5z};
            let dcpl = hdf5::plist::DatasetCreate::try_new().unwrap();
            let ty = hdf5::Datatype::from_type::<T>().unwrap();
            let space = hdf5::Dataspace::try_new(data.len()).unwrap();
            let cname = std::ffi::CString::new(name).unwrap();
            let id = hdf5::sync::sync(|| unsafe {
                let chunk: [hdf5_sys::h5::hsize_t; 1] = [500];
                assert!(h5p::H5Pset_chunk(dcpl.id(), 1, chunk.as_ptr()) >= 0);
                let cd: [u32; 7] = [2, 2, 8, 0, 4, 1, 5];
                assert!(
                    h5p::H5Pset_filter(dcpl.id(), 32001, h5z::H5Z_FLAG_OPTIONAL, 7, cd.as_ptr())
                        >= 0
                );
                h5d::H5Dcreate2(
                    group.id(),
                    cname.as_ptr(),
                    ty.id(),
                    space.id(),
                    h5p::H5P_DEFAULT,
                    dcpl.id(),
                    h5p::H5P_DEFAULT,
                )
            });
            assert!(id >= 0);
            // SAFETY: `id` is a fresh dataset id that the wrapper takes ownership of.
            let ds: hdf5::Dataset = unsafe { hdf5::from_id(id) }.unwrap();
            ds.write_raw(data).unwrap();
        }
        let g = f.group("events").unwrap();
        blosc_dataset(&g, "p", &ev.p);
        blosc_dataset(&g, "t", &ev.t);
        blosc_dataset(&g, "x", &ev.x);
        blosc_dataset(&g, "y", &ev.y);
        f.new_dataset::<i64>()
            .create("t_offset")
            .unwrap()
            .write_scalar(&0i64)
            .unwrap();
    }
    let e = EventReader::open(&path).unwrap_err();
    let msg = e.to_string();
    assert!(
        matches!(
            e,
            EventsError::MissingFilter {
                filter_id: 32001,
                ..
            }
        ),
        "{msg}"
    );
    assert!(
        msg.contains("Blosc") && msg.contains("dsec_blosc.h5") && msg.contains("/events/t"),
        "{msg}"
    );
}
