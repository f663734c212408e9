//! `eventlab run <baseline> <dataset> <reference> <query>`: the paper's standard form.

use std::path::PathBuf;

use eventlab_host::config::Config;
use eventlab_host::ops::plugins::Resolver;
use eventlab_host::pipeline::{self, RunRequest};

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The method (a baseline plugin name, e.g. `sparse_event`).
    pub baseline: String,
    /// The dataset plugin name (e.g. `synthetic`, `qcr_event`).
    pub dataset: String,
    /// The reference traverse (the database).
    pub reference: String,
    /// The query traverse.
    pub query: String,
    /// Experiment configuration (default: ./config.yaml if present).
    #[arg(long, env = "EVENTLAB_CONFIG")]
    pub config: Option<PathBuf>,
    /// Override a configuration key (YAML value), e.g. `--set timewindows=[33,66]`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Where run directories go (overrides `results_path`).
    #[arg(long)]
    pub results: Option<PathBuf>,
    /// Print the result records as JSON lines instead of a table.
    #[arg(long)]
    pub json: bool,
    /// A label for this configuration of the baseline (e.g. `method=cosplace`), kept
    /// apart from other variants in results and reports.
    #[arg(long)]
    pub variant: Option<String>,
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    let config_path = args
        .config
        .clone()
        .or_else(|| Some(PathBuf::from("config.yaml")).filter(|p| p.is_file()));
    let mut config = Config::load(config_path.as_deref(), &args.sets)?;
    if let Some(r) = args.results {
        config.results_path = r;
    }
    let resolver = Resolver::discover(&std::env::current_dir()?)?;
    let req = RunRequest {
        baseline: args.baseline,
        dataset: args.dataset,
        reference: args.reference,
        query: args.query,
        variant: args.variant,
        config,
    };
    let outcomes = pipeline::run(&resolver, &req)?;
    for o in &outcomes {
        if args.json {
            println!("{}", serde_json::to_string(&o.record)?);
            continue;
        }
        let id = &o.record.identity;
        println!(
            "{} on {} ({} vs {}), frames {}",
            id.method_label(),
            id.dataset,
            id.reference,
            id.query,
            id.frames.label
        );
        println!(
            "  {:<8} {:>9} {:>9} {:>9} {:>9}",
            "matrix", "R@1", "R@5", "R@10", "PR-AUC"
        );
        for m in &o.record.metrics.vpr {
            let r = |k: u32| {
                m.recall(k)
                    .map(|r| format!("{:.4}", r.optimistic))
                    .unwrap_or_else(|| "-".into())
            };
            println!(
                "  {:<8} {:>9} {:>9} {:>9} {:>9.4}",
                m.matrix,
                r(1),
                r(5),
                r(10),
                m.pr_auc
            );
        }
        let t = &o.record.timings;
        let s = |v: Option<f64>| v.map(|x| format!("{x:.2}s")).unwrap_or_else(|| "-".into());
        println!(
            "  time: data {} frames {} ground truth {} method {} metrics {}",
            s(t.data_s),
            s(t.frames_s),
            s(t.ground_truth_s),
            s(t.method_s),
            s(t.metrics_s)
        );
        println!("  results: {}", o.dir.display());
    }
    Ok(0)
}
