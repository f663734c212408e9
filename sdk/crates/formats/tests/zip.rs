//! ECD text inside a zip: stored and deflated members, found by name, CRC-checked.

mod support;

use eventlab_core::EventSource;
use eventlab_formats::{open, zip_entries, Format, FormatError, FormatReader, OpenOptions};
use std::io::Write;
use std::path::Path;
use support::{read_all, samples};

/// Writes a zip archive by hand (local headers, central directory, end record), so the
/// test does not depend on the reader's own parsing code.
fn write_zip(path: &Path, members: &[(&str, &[u8], bool)]) {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data, deflate) in members {
        let crc = crc32fast::hash(data);
        let body = if *deflate {
            let mut e =
                flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::default());
            e.write_all(data).unwrap();
            e.finish().unwrap()
        } else {
            data.to_vec()
        };
        let method: u16 = if *deflate { 8 } else { 0 };
        let offset = out.len() as u32;
        let mut local = Vec::new();
        local.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        local.extend_from_slice(&[20, 0, 0, 0]);
        local.extend_from_slice(&method.to_le_bytes());
        local.extend_from_slice(&[0; 4]);
        local.extend_from_slice(&crc.to_le_bytes());
        local.extend_from_slice(&(body.len() as u32).to_le_bytes());
        local.extend_from_slice(&(data.len() as u32).to_le_bytes());
        local.extend_from_slice(&(name.len() as u16).to_le_bytes());
        local.extend_from_slice(&3u16.to_le_bytes());
        local.extend_from_slice(name.as_bytes());
        local.extend_from_slice(b"xyz"); // local extra field, different from the central one
        out.extend_from_slice(&local);
        out.extend_from_slice(&body);
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&[20, 0, 20, 0, 0, 0]);
        central.extend_from_slice(&method.to_le_bytes());
        central.extend_from_slice(&[0; 4]);
        central.extend_from_slice(&crc.to_le_bytes());
        central.extend_from_slice(&(body.len() as u32).to_le_bytes());
        central.extend_from_slice(&(data.len() as u32).to_le_bytes());
        central.extend_from_slice(&(name.len() as u16).to_le_bytes());
        central.extend_from_slice(&[0; 12]);
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let cd_offset = out.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0; 4]);
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(central.len() as u32).to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    std::fs::write(path, out).unwrap();
}

fn txt() -> Vec<u8> {
    std::fs::read(samples().join("ecd_slider_depth/events.txt")).unwrap()
}

#[test]
fn zip_members_decode_like_the_text_file() {
    let want = read_all(
        &mut open(
            &samples().join("ecd_slider_depth/events.txt"),
            &OpenOptions::new(),
        )
        .unwrap(),
    )
    .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let text = txt();
    for deflate in [false, true] {
        let p = dir.path().join(format!("slider_depth_{deflate}.zip"));
        write_zip(
            &p,
            &[
                ("calib.txt", b"1 2 3", false),
                ("images/frame_00000000.png", b"\x89PNG", false),
                ("slider_depth/events.txt", &text, deflate),
            ],
        );
        assert_eq!(zip_entries(&p).unwrap().len(), 3);
        let mut r = open(&p, &OpenOptions::new()).unwrap();
        assert_eq!(r.format(), Format::EcdZip);
        assert!(r
            .path()
            .to_string_lossy()
            .ends_with(".zip!slider_depth/events.txt"));
        assert_eq!(read_all(&mut r).unwrap(), want, "deflate={deflate}");
    }
    // The only .txt member is taken when there is no events.txt; or one named explicitly.
    let p = dir.path().join("one.zip");
    write_zip(
        &p,
        &[("seq.txt", b"0.5 1 2 1\n", true), ("x.png", b"", false)],
    );
    assert_eq!(
        read_all(&mut open(&p, &OpenOptions::new()).unwrap())
            .unwrap()
            .t,
        vec![500_000_000]
    );
    let p = dir.path().join("named.zip");
    write_zip(
        &p,
        &[
            ("a.txt", b"0.5 1 2 1\n", false),
            ("b.txt", b"0.25 1 2 0\n", false),
        ],
    );
    let r = open(&p, &OpenOptions::new().zip_member("b.txt"));
    assert_eq!(read_all(&mut r.unwrap()).unwrap().t, vec![250_000_000]);
    let err = open(&p, &OpenOptions::new()).err().unwrap().to_string();
    assert!(
        err.contains("[a.txt, b.txt]") && err.contains("named.zip"),
        "{err}"
    );
}

#[test]
fn damaged_and_truncated_zips_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let text = txt();
    let p = dir.path().join("ok.zip");
    write_zip(&p, &[("events.txt", &text, false)]);
    let good = std::fs::read(&p).unwrap();
    // Flip a polarity inside the stored data: the text still parses, the CRC does not match.
    let mut b = good.clone();
    let newline = text[5000..].iter().position(|&c| c == b'\n').unwrap() + 5000;
    let at = 30 + 10 + 3 + newline - 1;
    b[at] = if b[at] == b'1' { b'0' } else { b'1' };
    let p = dir.path().join("crc.zip");
    std::fs::write(&p, &b).unwrap();
    let mut r = open(&p, &OpenOptions::new()).unwrap();
    let mut c = eventlab_core::EventChunk::default();
    let err = loop {
        match r.next_chunk(&mut c, 10_000) {
            Ok(true) => continue,
            Ok(false) => panic!("damaged member read without error"),
            Err(e) => break e,
        }
    };
    let msg = err.to_string();
    assert!(
        matches!(err, FormatError::Corrupt { .. })
            && msg.contains("damaged")
            && msg.contains("crc.zip!events.txt"),
        "{msg}"
    );
    // Truncated: the end record is gone.
    let p = dir.path().join("cut.zip");
    std::fs::write(&p, &good[..good.len() / 2]).unwrap();
    let err = open(&p, &OpenOptions::new()).err().unwrap().to_string();
    assert!(
        err.contains("cut.zip") && err.contains("truncated") && err.contains("byte offset "),
        "{err}"
    );
}
