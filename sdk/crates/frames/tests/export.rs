//! Exporters round trip: PNGs decoded back, `.npy` read back, E2VID text checked line by line
//! and unzipped.

use eventlab_core::{
    EventChunk, FrameAccess, MemoryFrames, MemorySource, Place, SensorSize, TimeUnit,
};
use eventlab_frames::export::e2vid::{export_e2vid_text, export_e2vid_zip, E2vidRange};
use eventlab_frames::export::npy::export_npy_stack;
use eventlab_frames::export::png::{export_png_folder, PngStyle};
use std::io::Read;

const SENSOR: SensorSize = SensorSize::new(4, 3);

fn frames(channels: usize, values: &[Vec<u32>]) -> MemoryFrames {
    let places = (0..values.len())
        .map(|i| Place {
            id: i as u32,
            t_start: 1_000_000 * i as i64 + 5,
            t_end: 1_000_000 * (i as i64 + 1) + 5,
            n_events: values[i].iter().map(|&v| v as u64).sum(),
        })
        .collect();
    MemoryFrames {
        sensor: SENSOR,
        channels,
        places,
        counts: values.concat(),
    }
}

fn decode(path: &std::path::Path) -> (png::ColorType, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (4, 3));
    buf.truncate(info.buffer_size());
    (info.color_type, buf)
}

#[test]
fn png_counts_are_summed_and_clipped() {
    let dir = tempfile::tempdir().unwrap();
    let off: Vec<u32> = (0..12).map(|i| i * 30).collect(); // up to 330
    let on: Vec<u32> = (0..12).map(|i| if i == 0 { 300 } else { 1 }).collect();
    let mut f = frames(2, &[[off.clone(), on.clone()].concat(), vec![0; 24]]);
    let dest = dir.path().join("png");
    assert_eq!(
        export_png_folder(&mut f, TimeUnit::Us, &dest, PngStyle::CountsClipped).unwrap(),
        2
    );
    let (color, px) = decode(&dest.join("frame_000000.png"));
    assert_eq!(color, png::ColorType::Grayscale);
    let want: Vec<u8> = off
        .iter()
        .zip(&on)
        .map(|(a, b)| (a + b).min(255) as u8)
        .collect();
    assert_eq!(px, want);
    assert_eq!(decode(&dest.join("frame_000001.png")).1, vec![0; 12]);
    let ts = std::fs::read_to_string(dest.join("timestamps.txt")).unwrap();
    let lines: Vec<&str> = ts.lines().collect();
    assert!(lines[0].starts_with('#'));
    assert_eq!(
        lines[1],
        format!(
            "frame_000000.png 0.000005000 1.000005000 {}",
            f.places[0].n_events
        )
    );
    assert_eq!(lines[2], "frame_000001.png 1.000005000 2.000005000 0");
    // re-export replaces the folder atomically, no leftovers
    export_png_folder(&mut f, TimeUnit::Us, &dest, PngStyle::CountsClipped).unwrap();
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn png_red_blue_marks_the_majority_polarity_on_white() {
    let dir = tempfile::tempdir().unwrap();
    let mut off = vec![0u32; 12];
    let mut on = vec![0u32; 12];
    off[1] = 2; // blue
    on[2] = 1; // red
    off[3] = 4;
    on[3] = 5; // red (more ON)
    off[4] = 3;
    on[4] = 3; // tie -> red
    let mut f = frames(2, &[[off, on].concat()]);
    let dest = dir.path().join("rb");
    export_png_folder(&mut f, TimeUnit::Us, &dest, PngStyle::RedBlue).unwrap();
    let (color, px) = decode(&dest.join("frame_000000.png"));
    assert_eq!(color, png::ColorType::Rgb);
    let rgb: Vec<[u8; 3]> = px.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
    assert_eq!(
        &rgb[..6],
        &[
            [255, 255, 255],
            [0, 0, 255],
            [255, 0, 0],
            [255, 0, 0],
            [255, 0, 0],
            [255, 255, 255]
        ]
    );
    let mut summed = frames(1, &[vec![1; 12]]);
    assert!(export_png_folder(
        &mut summed,
        TimeUnit::Us,
        &dir.path().join("x"),
        PngStyle::RedBlue
    )
    .is_err());
}

#[test]
fn npy_stack_round_trips_in_the_smallest_dtype() {
    let dir = tempfile::tempdir().unwrap();
    let a: Vec<u32> = (0..24).collect();
    let b: Vec<u32> = (0..24).map(|i| i * 1000).collect();
    let mut f = frames(2, &[a.clone(), b.clone()]);
    let p = dir.path().join("s.npy");
    assert_eq!(export_npy_stack(&mut f, &p).unwrap(), "<u2");
    let arr = eventlab_core::npy::read::<u16>(&p).unwrap();
    assert_eq!(arr.shape, vec![2, 2, 3, 4]);
    assert_eq!(
        arr.data,
        [a.clone(), b]
            .concat()
            .iter()
            .map(|&v| v as u16)
            .collect::<Vec<_>>()
    );
    let big: Vec<u32> = (0..24).map(|i| i * 10_000).collect();
    let mut f = frames(2, &[a.clone(), big.clone()]);
    assert_eq!(export_npy_stack(&mut f, &p).unwrap(), "<u4");
    let arr = eventlab_core::npy::read::<u32>(&p).unwrap();
    assert_eq!(arr.data, [a, big].concat());
}

fn e2vid_source() -> MemorySource {
    let mut ev = EventChunk::default();
    ev.push(1_587_452_582_350_000_123, 3, 2, 1);
    ev.push(1_587_452_582_350_000_124, 0, 0, 0);
    ev.push(1_587_452_583_350_000_000, 1, 1, 1);
    MemorySource::new(ev, TimeUnit::Ns, Some(SENSOR))
}

#[test]
fn e2vid_text_has_the_header_and_exact_relative_seconds() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ev.txt");
    let s = export_e2vid_text(&mut e2vid_source(), E2vidRange::default(), &p).unwrap();
    assert_eq!(s.events, 3);
    let text = std::fs::read_to_string(&p).unwrap();
    assert_eq!(
        text,
        "4 3\n0.000000000 3 2 1\n0.000000001 0 0 0\n0.999999877 1 1 1\n"
    );
    // a range: zero at the given start, end exclusive
    let range = E2vidRange {
        start_tick: Some(1_587_452_582_350_000_124),
        end_tick: Some(1_587_452_583_350_000_000),
    };
    export_e2vid_text(&mut e2vid_source(), range, &p).unwrap();
    assert_eq!(
        std::fs::read_to_string(&p).unwrap(),
        "4 3\n0.000000000 0 0 0\n"
    );
}

#[test]
fn e2vid_zip_holds_the_same_text() {
    let dir = tempfile::tempdir().unwrap();
    let txt = dir.path().join("ev.txt");
    export_e2vid_text(&mut e2vid_source(), E2vidRange::default(), &txt).unwrap();
    let zp = dir.path().join("ev.zip");
    export_e2vid_zip(&mut e2vid_source(), E2vidRange::default(), &zp).unwrap();
    let mut z = zip::ZipArchive::new(std::fs::File::open(&zp).unwrap()).unwrap();
    assert_eq!(z.len(), 1);
    let mut entry = z.by_index(0).unwrap();
    assert_eq!(entry.name(), "ev.txt");
    let mut s = String::new();
    entry.read_to_string(&mut s).unwrap();
    assert_eq!(s, std::fs::read_to_string(&txt).unwrap());
}

#[test]
fn frames_file_exports_like_memory_frames() {
    // The exporters take any FrameAccess; a FramesFile gives the same PNGs as its frames.
    let dir = tempfile::tempdir().unwrap();
    let mut ev = EventChunk::default();
    for i in 0..4000i64 {
        ev.push(i, (i % 4) as u16, (i % 3) as u16, (i % 2) as u8);
    }
    let params = eventlab_frames::FrameParams::time_window(0.5);
    let dest = dir.path().join("f.h5");
    eventlab_frames::build_frames_file(
        &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR))),
        &params,
        "s",
        "",
        &dest,
    )
    .unwrap();
    let mut file = eventlab_frames::FramesFile::open(&dest).unwrap();
    let mut mem = eventlab_frames::generate_in_memory(
        &mut MemorySource::new(ev, TimeUnit::Us, Some(SENSOR)),
        &params,
        eventlab_frames::HotPixelSet::empty(SENSOR),
    )
    .unwrap()
    .0;
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    export_png_folder(&mut file, TimeUnit::Us, &a, PngStyle::CountsClipped).unwrap();
    export_png_folder(&mut mem, TimeUnit::Us, &b, PngStyle::CountsClipped).unwrap();
    assert_eq!(file.len(), 7);
    for i in 0..file.len() {
        let n = format!("frame_{i:06}.png");
        assert_eq!(decode(&a.join(&n)), decode(&b.join(&n)));
    }
    assert_eq!(
        std::fs::read(a.join("timestamps.txt")).unwrap(),
        std::fs::read(b.join("timestamps.txt")).unwrap()
    );
}
