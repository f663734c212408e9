//! Builds a report from a results folder: `cargo run -p eventlab-report --example report --
//! <results_root> <out_dir>` (what `eventlab report` does, without the host).

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(root), Some(out)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: report <results_root> <out_dir>");
        std::process::exit(2);
    };
    match eventlab_report::build_report(std::path::Path::new(root), std::path::Path::new(out)) {
        Ok(s) => {
            println!(
                "{} runs ({} failed), {} groups -> {}",
                s.n_runs,
                s.n_failed_runs,
                s.n_groups,
                s.index_html.display()
            );
            for p in s.unreadable.iter().chain(&s.warnings) {
                println!("problem: {p}");
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
