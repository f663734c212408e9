//! The baseline conformance suite, in-process through this crate's rlib.
//! (`eventlab test-plugin sparse_event` runs the same suite through the built cdylib.)
//!
//! The suite instantiates a plugin with its shipped defaults and runs it on a 48x36
//! fixture. Sparse-Event-VPR's defaults (150 pixels more than 7 px apart) cannot fit on
//! 48x36 pixels, and upstream's behaviour for that case is an error, which the suite would
//! count as a failure. So: the exported root module runs the cases that do not execute the
//! method (info, schema, defaults, invalid-params), and the full suite (lifecycle,
//! determinism, cleanup included) runs against the same plugin type re-exported with
//! `tests/conformance_params.yaml` (10 pixels, sequences of 3) as its defaults.

use eventlab_baseline_sparse_event::{SparseEventBaseline, SparseEventParams};
use eventlab_plugin_api::client::BaselineClient;
use eventlab_plugin_api::info::StaticInfo;
use eventlab_plugin_api::types::{Execution, MethodOutput, RunContext};
use eventlab_plugin_api::{Baseline, PluginError};
use eventlab_plugin_testkit::{assert_all_passed, baseline::run_suite};

/// The real plugin with fixture-sized defaults; every call is delegated.
struct FixtureSized(SparseEventBaseline);

impl Baseline for FixtureSized {
    type Params = SparseEventParams;
    const INFO: StaticInfo = <SparseEventBaseline as Baseline>::INFO;
    const DEFAULT_PARAMS_YAML: &'static str = include_str!("conformance_params.yaml");
    fn new(params: SparseEventParams) -> Result<Self, PluginError> {
        SparseEventBaseline::new(params).map(Self)
    }
    fn format_data(&mut self, ctx: &RunContext) -> Result<(), PluginError> {
        self.0.format_data(ctx)
    }
    fn build_execute(&self, ctx: &RunContext) -> Result<Execution, PluginError> {
        self.0.build_execute(ctx)
    }
    fn run(&mut self, ctx: &RunContext) -> Result<(), PluginError> {
        self.0.run(ctx)
    }
    fn parse_results(&self, ctx: &RunContext) -> Result<MethodOutput, PluginError> {
        self.0.parse_results(ctx)
    }
    fn cleanup(&mut self, ctx: &RunContext) -> Result<(), PluginError> {
        self.0.cleanup(ctx)
    }
}

fn print(results: &[eventlab_plugin_testkit::CaseResult]) {
    for r in results {
        println!("{r}");
    }
}

#[test]
fn exported_module_conforms_without_running() {
    let root = eventlab_baseline_sparse_event::plugin::eventlab_root_module;
    for case in [
        "case=info",
        "case=schema",
        "case=defaults",
        "case=invalid-params",
    ] {
        let results = run_suite(BaselineClient::new(root()), Some(case));
        print(&results);
        assert_eq!(results.len(), 1, "{case} should select one case");
        assert_all_passed(&results);
    }
}

#[test]
fn fixture_sized_plugin_passes_the_whole_suite() {
    let results = run_suite(
        BaselineClient::new(eventlab_plugin_api::__private::baseline_module::<
            FixtureSized,
        >()),
        None,
    );
    print(&results);
    assert!(
        results.len() >= 6,
        "expected the whole suite, got {} cases",
        results.len()
    );
    assert_all_passed(&results);
}

#[test]
fn event_count_variant_passes_the_whole_suite() {
    // multiplier_factor: the method declares its own places (plugin-api 1.1); the suite
    // checks them against every matrix's sidecar instead of the frames.
    let results = eventlab_plugin_testkit::baseline::run_suite_with(
        BaselineClient::new(eventlab_plugin_api::__private::baseline_module::<
            FixtureSized,
        >()),
        &serde_json::json!({"multiplier_factor": 1}),
        None,
    );
    print(&results);
    assert!(results.len() >= 6, "{} cases", results.len());
    assert_all_passed(&results);
}
