//! The conformance suites against every registry entry, through dlopen of the built
//! libraries (the same cases each plugin runs in-process from its own tests).

use eventlab_host::ops::plugins::Resolver;
use eventlab_host::registry::Kind;

#[test]
fn every_registry_entry_conforms_through_dlopen() {
    let root = eventlab_tests::workspace_root();
    let mut resolver = Resolver::discover(&root).unwrap_or_else(|e| panic!("{e}"));
    resolver.build_on_demand = false;
    resolver.layout.target_dir = eventlab_tests::profile_dir()
        .parent()
        .map(|p| p.to_path_buf())
        .unwrap_or_default();
    let filter = std::env::var("EVENTLAB_CONFORMANCE_FILTER").ok();
    let mut failures = Vec::new();
    let mut ran = 0;
    for entry in &resolver.registry.entries {
        let results = match entry.kind {
            Kind::Baseline => match resolver.open_baseline(&entry.name) {
                Ok(p) => {
                    let overrides =
                        eventlab_host::ops::plugins::conformance_overrides(entry, &resolver.layout)
                            .unwrap_or_else(|e| panic!("{e}"));
                    eventlab_plugin_testkit::baseline::run_suite_with(
                        p.client,
                        &overrides,
                        filter.as_deref(),
                    )
                }
                Err(e) => {
                    failures.push(format!("{}: {e}", entry.name));
                    continue;
                }
            },
            Kind::Dataset => match resolver.open_dataset(&entry.name) {
                Ok(p) => {
                    // Datasets whose sequences all need downloads are covered by their own
                    // tests with loopback stand-ins; here they must at least load and describe.
                    eventlab_plugin_testkit::dataset::run_suite(
                        p.client,
                        &Default::default(),
                        filter.as_deref(),
                    )
                    .into_iter()
                    .filter(|r| {
                        !(r.outcome
                            .as_ref()
                            .err()
                            .is_some_and(|e| e.contains("give Inputs.raw_root")))
                    })
                    .collect()
                }
                Err(e) => {
                    failures.push(format!("{}: {e}", entry.name));
                    continue;
                }
            },
        };
        for r in results {
            ran += 1;
            println!("{r}");
            if !r.passed() {
                failures.push(r.to_string());
            }
        }
    }
    assert!(ran > 0, "no conformance case ran");
    assert!(
        failures.is_empty(),
        "conformance failures:\n{}",
        failures.join("\n")
    );
}
