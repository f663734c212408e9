//! Parquet event tables: written here with the parquet crate's writer (snappy, gzip,
//! several row groups, plain µs and TIMESTAMP(NANOS) columns), read back by the reader.
#![cfg(feature = "parquet")]

mod support;

use eventlab_core::{EventChunk, EventSource, TimeUnit};
use eventlab_formats::{open, Format, FormatError, FormatReader, OpenOptions, TimeOrder};
use parquet::basic::Compression;
use parquet::data_type::{BoolType, Int32Type, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;
use std::path::Path;
use std::sync::Arc;
use support::{read_all, samples};

enum P {
    Bool,
    Int32,
}

fn write_parquet(
    path: &Path,
    schema: &str,
    t: &[i64],
    ev: &EventChunk,
    p_kind: P,
    codec: Compression,
    rows_per_group: usize,
) {
    let schema = Arc::new(parse_message_type(schema).unwrap());
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(codec)
            .set_max_row_group_size(rows_per_group)
            .build(),
    );
    let file = std::fs::File::create(path).unwrap();
    let mut w = SerializedFileWriter::new(file, schema, props).unwrap();
    for start in (0..t.len()).step_by(rows_per_group) {
        let end = (start + rows_per_group).min(t.len());
        let mut rg = w.next_row_group().unwrap();
        let mut index = 0;
        while let Some(mut col) = rg.next_column().unwrap() {
            match index {
                0 => {
                    col.typed::<Int64Type>()
                        .write_batch(&t[start..end], None, None)
                        .unwrap();
                }
                1 | 2 => {
                    let src = if index == 1 { &ev.x } else { &ev.y };
                    let v: Vec<i32> = src[start..end].iter().map(|&v| i32::from(v)).collect();
                    col.typed::<Int32Type>()
                        .write_batch(&v, None, None)
                        .unwrap();
                }
                _ => match p_kind {
                    P::Bool => {
                        let v: Vec<bool> = ev.p[start..end].iter().map(|&p| p == 1).collect();
                        col.typed::<BoolType>().write_batch(&v, None, None).unwrap();
                    }
                    P::Int32 => {
                        let v: Vec<i32> = ev.p[start..end].iter().map(|&p| i32::from(p)).collect();
                        col.typed::<Int32Type>()
                            .write_batch(&v, None, None)
                            .unwrap();
                    }
                },
            }
            col.close().unwrap();
            index += 1;
        }
        rg.close().unwrap();
    }
    w.close().unwrap();
}

fn ecd() -> EventChunk {
    read_all(
        &mut open(
            &samples().join("ecd_slider_depth/events.txt"),
            &OpenOptions::new(),
        )
        .unwrap(),
    )
    .unwrap()
}

#[test]
fn microsecond_table_snappy_many_row_groups() {
    let ev = ecd();
    let t_us: Vec<i64> = ev.t.iter().map(|t| t / 1000).collect();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("traverse.parquet");
    let schema = "message events { required int64 t; required int32 x (INTEGER(16,false)); required int32 y (INTEGER(16,false)); required boolean p; }";
    write_parquet(&p, schema, &t_us, &ev, P::Bool, Compression::SNAPPY, 7_000);
    let mut r = open(&p, &OpenOptions::new()).unwrap();
    assert_eq!(r.format(), Format::Parquet);
    assert_eq!(r.info().time_unit, TimeUnit::Us);
    assert_eq!(r.info().n_events, Some(50_000));
    let mut got = EventChunk::default();
    let mut buf = EventChunk::default();
    while r.next_chunk(&mut buf, 3_333).unwrap() {
        assert!(buf.len() <= 3_333);
        got.extend_from(&buf);
    }
    assert_eq!(got.t, t_us);
    assert_eq!((&got.x, &got.y, &got.p), (&ev.x, &ev.y, &ev.p));
}

#[test]
fn nanosecond_timestamp_table_gzip_keeps_exact_times() {
    let ev = ecd();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ns.parquet");
    let schema = "message events { required int64 timestamp (TIMESTAMP(NANOS,false)); required int32 x; required int32 y; required int32 polarity; }";
    write_parquet(
        &p,
        schema,
        &ev.t,
        &ev,
        P::Int32,
        Compression::GZIP(Default::default()),
        50_000,
    );
    let mut r = open(&p, &OpenOptions::new()).unwrap();
    assert_eq!(r.info().time_unit, TimeUnit::Ns);
    assert_eq!(read_all(&mut r).unwrap(), ev);
}

#[test]
fn bad_parquet_inputs() {
    let ev = ecd();
    let dir = tempfile::tempdir().unwrap();
    // Missing p column: the error lists the columns there are.
    let p = dir.path().join("nop.parquet");
    let schema = "message events { required int64 t; required int32 x; required int32 y; required int32 q; }";
    write_parquet(
        &p,
        schema,
        &ev.t,
        &ev,
        P::Int32,
        Compression::UNCOMPRESSED,
        50_000,
    );
    let err = open(&p, &OpenOptions::new()).err().unwrap().to_string();
    assert!(
        err.contains("nop.parquet") && err.contains("no p column") && err.contains("[t, x, y, q]"),
        "{err}"
    );
    // Backwards time, rejected with the row, or counted.
    let mut t = ev.t.clone();
    t.swap(100, 101);
    let p = dir.path().join("back.parquet");
    let schema = "message events { required int64 t; required int32 x; required int32 y; required int32 p; }";
    write_parquet(&p, schema, &t, &ev, P::Int32, Compression::SNAPPY, 50_000);
    let err = read_all(&mut open(&p, &OpenOptions::new()).unwrap()).unwrap_err();
    assert!(
        matches!(err, FormatError::BackwardsTime { index: 101, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("(row 101)"), "{err}");
    let mut r = open(&p, &OpenOptions::new().time_order(TimeOrder::Count)).unwrap();
    read_all(&mut r).unwrap();
    assert_eq!(r.stats().backwards, 1);
    // Truncated and garbage files.
    let bytes = std::fs::read(&p).unwrap();
    let cut = dir.path().join("cut.parquet");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let err = open(&cut, &OpenOptions::new()).err().unwrap().to_string();
    assert!(
        err.contains("cut.parquet") && err.contains("byte offset 0"),
        "{err}"
    );
    let junk = dir.path().join("junk.parquet");
    std::fs::write(&junk, b"PAR1 this is not parquet at all PAR1").unwrap();
    let err = open(&junk, &OpenOptions::new()).err().unwrap().to_string();
    assert!(
        err.contains("junk.parquet") && err.contains("Parquet"),
        "{err}"
    );
}
