//! Runs the frame benchmark and prints its table.
//!
//! `cargo run --release -p eventlab-frames --example bench_frames -- [--events N]
//! [--seconds S] [--dir DIR] [--python PY | --no-python] [--repeats N] [--json]`

use eventlab_frames::{run_frames_benchmark, BenchOptions};

fn main() {
    let mut opts = BenchOptions::default();
    let mut json = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| {
            args.next().unwrap_or_else(|| {
                eprintln!("{name} needs a value");
                std::process::exit(2)
            })
        };
        let number = |name: &str, v: String| {
            v.parse::<u64>().unwrap_or_else(|_| {
                eprintln!("{name}: {v:?} is not a whole number");
                std::process::exit(2)
            })
        };
        match a.as_str() {
            "--events" => opts.n_events = number("--events", value("--events")),
            "--seconds" => opts.duration_s = number("--seconds", value("--seconds")),
            "--dir" => opts.work_dir = value("--dir").into(),
            "--python" => opts.python = Some(value("--python")),
            "--no-python" => opts.python = None,
            "--json" => json = true,
            "--repeats" => opts.repeats = number("--repeats", value("--repeats")) as usize,
            other => {
                eprintln!("unknown argument {other:?}");
                std::process::exit(2)
            }
        }
    }
    match run_frames_benchmark(&opts) {
        Ok(report) if json => println!(
            "{}",
            serde_json::to_string_pretty(&report).unwrap_or_default()
        ),
        Ok(report) => print!("{report}"),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1)
        }
    }
}
