//! `eventlab test-plugin NAME`: the conformance suite through the built library (dlopen).

use eventlab_host::ops::plugins::Resolver;
use eventlab_host::registry::Kind;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plugin's registry name.
    pub name: String,
    /// Only run cases whose label contains this text (e.g. `case=lifecycle`).
    #[arg(long)]
    pub filter: Option<String>,
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    let resolver = Resolver::discover(&std::env::current_dir()?)?;
    let entry = resolver.registry.find_any(&args.name)?;
    let results = match entry.kind {
        Kind::Baseline => {
            let p = resolver.open_baseline(&args.name)?;
            let overrides =
                eventlab_host::ops::plugins::conformance_overrides(entry, &resolver.layout)?;
            eventlab_plugin_testkit::baseline::run_suite_with(
                p.client,
                &overrides,
                args.filter.as_deref(),
            )
        }
        Kind::Dataset => {
            let p = resolver.open_dataset(&args.name)?;
            eventlab_plugin_testkit::dataset::run_suite(
                p.client,
                &Default::default(),
                args.filter.as_deref(),
            )
        }
    };
    let failed = results.iter().filter(|r| !r.passed()).count();
    for r in &results {
        println!("{r}");
    }
    println!("{} passed, {} failed", results.len() - failed, failed);
    Ok(if failed == 0 && !results.is_empty() {
        0
    } else {
        1
    })
}
