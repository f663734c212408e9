//! Runs LENS on upstream's example data (80x80 event-count PNGs, 100 reference and 100
//! query places, identity ground truth) and prints Recall@1 with a ±3-place tolerance,
//! the check of UPSTREAM.md MM1.8.
//!
//! `cargo run --release --example upstream_example -- <reference_png_dir> <query_png_dir> [weights.pth]`
//! With a weights file (upstream's `example-reference_LENS_IN100_FN200_DB100.pth`) it runs
//! inference only; without, it trains on the reference first (128 + 128 epochs).

use std::path::{Path, PathBuf};

use eventlab_baseline_lens::pipeline::{infer, obtain_model, sample_traverse};
use eventlab_baseline_lens::sequence::lens_sequence_filter;
use eventlab_baseline_lens::{LensParams, LensVersion};
use eventlab_core::{MemoryFrames, Place, ScoreMatrix, SensorSize};

fn read_pngs(dir: &Path) -> Result<MemoryFrames, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .collect();
    files.sort();
    let mut counts = Vec::new();
    let mut sensor = None;
    for f in &files {
        let file = std::fs::File::open(f).map_err(|e| format!("{}: {e}", f.display()))?;
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .map_err(|e| format!("{}: {e}", f.display()))?;
        let mut buf = vec![0; reader.output_buffer_size().ok_or("png too large")?];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| format!("{}: {e}", f.display()))?;
        if info.color_type != png::ColorType::Grayscale || info.bit_depth != png::BitDepth::Eight {
            return Err(format!("{}: expected 8-bit grayscale", f.display()));
        }
        sensor = Some(SensorSize::new(info.width as u16, info.height as u16));
        counts.extend(buf[..info.buffer_size()].iter().map(|&v| u32::from(v)));
    }
    let places = (0..files.len() as u32)
        .map(|id| Place {
            id,
            t_start: 0,
            t_end: 1,
            n_events: 0,
        })
        .collect();
    Ok(MemoryFrames {
        sensor: sensor.ok_or("no png files")?,
        channels: 1,
        places,
        counts,
    })
}

fn recall_at_1_tol(m: &ScoreMatrix, tol: u32) -> f64 {
    let mut hits = 0;
    for q in 0..m.n_query {
        let best = (0..m.n_ref).fold(0, |b, r| if m.get(r, q) > m.get(b, q) { r } else { b });
        hits += usize::from(m.ref_place_ids[best].abs_diff(m.query_place_ids[q]) <= tol);
    }
    hits as f64 / m.n_query as f64
}

/// Range and sign fractions of both weight matrices, and the threshold maxima (compare
/// UPSTREAM.md MM1.3 / MM1.8).
fn print_weight_stats(m: &eventlab_baseline_lens::LensModel) {
    for (name, w) in [("W1", &m.w_feature), ("W2", &m.w_output)] {
        let (lo, hi) = w
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let pos = w.iter().filter(|&&v| v > 0.0).count() as f64 / w.len() as f64;
        let neg = w.iter().filter(|&&v| v < 0.0).count() as f64 / w.len() as f64;
        println!(
            "{name}: [{lo:.3}, {hi:.3}], {:.0} % > 0, {:.0} % < 0",
            pos * 100.0,
            neg * 100.0
        );
    }
    let max = |t: &[f32]| t.iter().fold(0f32, |a, &v| a.max(v));
    println!(
        "max thr: feature {}, output {}",
        max(&m.thr_feature),
        max(&m.thr_output)
    );
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [ref_dir, qry_dir, rest @ ..] = args.as_slice() else {
        return Err(
            "usage: upstream_example <reference_png_dir> <query_png_dir> [weights.pth]".into(),
        );
    };
    let mut reference = read_pngs(Path::new(ref_dir))?;
    let mut query = read_pngs(Path::new(qry_dir))?;
    let weights = rest.first().map(PathBuf::from);
    println!("timebin version carry | R@1(±3) L=0  L=2  L=3");
    for (timebin, version) in [
        (250, LensVersion::V0_1_1),
        (1000, LensVersion::V0_1_1),
        (1000, LensVersion::V0_1_5),
    ] {
        for carry in [false, true] {
            let params = LensParams {
                version,
                dims: [10, 10],
                timebin,
                weights: weights.clone(),
                carry_membrane: carry,
                ..LensParams::default()
            };
            let r =
                sample_traverse(&mut reference, &params, "reference").map_err(|e| e.to_string())?;
            let q = sample_traverse(&mut query, &params, "query").map_err(|e| e.to_string())?;
            let (model, _) = obtain_model(&r, &params, None).map_err(|e| e.to_string())?;
            if timebin == 250 && !carry {
                print_weight_stats(&model);
            }
            let raw = infer(&model, &q, &r.place_ids, &params).map_err(|e| e.to_string())?;
            let spikes: f32 = raw.data.iter().sum::<f32>() / raw.n_query as f32;
            let s2 = lens_sequence_filter(&raw, 2, version).map_err(|e| e.to_string())?;
            let s3 = lens_sequence_filter(&raw, 3, version).map_err(|e| e.to_string())?;
            println!(
                "{timebin:7} {version:>7} {carry:5} |         {:.2} {:.2} {:.2}   ({spikes:.0} output spikes/query)",
                recall_at_1_tol(&raw, 3),
                recall_at_1_tol(&s2, 3),
                recall_at_1_tol(&s3, 3)
            );
        }
    }
    Ok(())
}
