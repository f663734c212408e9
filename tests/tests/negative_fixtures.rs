//! Each broken plugin yields its one-sentence error, and none kills the host.

use eventlab_host::plugin::{load_baseline, LoadError};
use eventlab_tests::library;

const FIX: &str = "cargo build -p <crate>";

fn one_sentence(msg: &str) {
    assert!(!msg.contains('\n'), "error is not one line: {msg}");
    assert!(
        !msg.contains("stack backtrace") && !msg.contains("RUST_BACKTRACE"),
        "error leaks a backtrace: {msg}"
    );
}

#[test]
fn not_a_plugin_is_refused() {
    let lib = library("eventlab_fixture_not_a_plugin");
    let err = load_baseline("not_a_plugin", &lib, FIX)
        .err()
        .expect("must fail");
    assert!(matches!(err, LoadError::NotAPlugin { .. }), "{err:?}");
    let msg = err.to_string();
    one_sentence(&msg);
    assert!(
        msg.contains("not an eventlab plugin")
            && msg.contains(&lib.display().to_string())
            && msg.contains(FIX),
        "{msg}"
    );
}

#[test]
fn older_api_version_is_refused_with_both_versions() {
    let lib = library("eventlab_fixture_api_old");
    let err = load_baseline("api_old", &lib, FIX)
        .err()
        .expect("must fail");
    let msg = err.to_string();
    one_sentence(&msg);
    assert!(
        matches!(err, LoadError::IncompatibleVersion { .. }),
        "{err:?}"
    );
    assert!(
        msg.contains("0.9.0")
            && msg.contains(eventlab_plugin_api::API_VERSION)
            && msg.contains(FIX),
        "{msg}"
    );
}

#[test]
fn incompatible_layout_is_refused() {
    let lib = library("eventlab_fixture_api_layout");
    let err = load_baseline("api_layout", &lib, FIX)
        .err()
        .expect("must fail");
    let msg = err.to_string();
    one_sentence(&msg);
    assert!(
        matches!(err, LoadError::IncompatibleLayout { .. }),
        "{err:?}"
    );
    assert!(
        msg.contains("incompatible plugin-api layout") && msg.contains(FIX),
        "{msg}"
    );
}

#[test]
fn panicking_initialiser_is_an_error() {
    let lib = library("eventlab_fixture_init_panics");
    let err = load_baseline("init_panics", &lib, FIX)
        .err()
        .expect("must fail");
    let msg = err.to_string();
    one_sentence(&msg);
    assert!(matches!(err, LoadError::InitFailed { .. }), "{err:?}");
    assert!(msg.contains("panicked"), "{msg}");
}

#[test]
fn panicking_method_is_an_error_and_the_host_survives() {
    let lib = library("eventlab_fixture_method_panics");
    let plugin = load_baseline("method_panics", &lib, FIX).unwrap_or_else(|e| panic!("{e}"));
    let mut b = plugin
        .client
        .instantiate(&serde_json::json!({}))
        .unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let traverse = eventlab_plugin_api::types::TraverseInput {
        sequence: "s".into(),
        events_path: dir.path().join("e.h5"),
        frames_path: dir.path().join("f.h5"),
        time_unit: eventlab_plugin_api::types::TimeUnitName::Us,
        sensor: [4, 4],
    };
    let ctx = eventlab_plugin_api::types::RunContext {
        run_key: "k".into(),
        dataset: "d".into(),
        reference: traverse.clone(),
        query: traverse,
        frame_params: serde_json::json!({}),
        work_dir: dir.path().into(),
        output_dir: dir.path().into(),
        cache_dir: dir.path().into(),
        seed: 0,
        threads: 1,
        extra: Default::default(),
    };
    let err = b.run(&ctx).expect_err("run must fail");
    assert!(err.is_panic(), "{err}");
    let msg = err.to_string();
    one_sentence(&msg);
    assert!(
        msg.contains("index 3 out of bounds on purpose")
            && msg.contains("plugin method_panics failed in run"),
        "{msg}"
    );
    // The host is alive and the instance still answers.
    b.cleanup(&ctx).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn cli_reports_fixture_failures_in_one_line_with_nonzero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let root = eventlab_tests::workspace_root();
    let registry = format!(
        "[[plugin]]\nname = \"init_panics\"\nkind = \"baseline\"\npath = \"{0}/tests/fixtures/init_panics\"\ncrate = \"eventlab-fixture-init-panics\"\n\n\
         [[plugin]]\nname = \"api_old\"\nkind = \"baseline\"\npath = \"{0}/tests/fixtures/api_old\"\ncrate = \"eventlab-fixture-api-old\"\n\n\
         [[plugin]]\nname = \"not_a_plugin\"\nkind = \"baseline\"\npath = \"{0}/tests/fixtures/not_a_plugin\"\ncrate = \"eventlab-fixture-not-a-plugin\"\n",
        root.display()
    );
    std::fs::write(dir.path().join("registry.toml"), registry).unwrap();
    let out = eventlab_tests::run_eventlab(dir.path(), &["plugins", "check"], &[]);
    let t = eventlab_tests::text(&out);
    assert_eq!(out.status.code(), Some(1), "{t}");
    assert_eq!(
        t.lines().filter(|l| l.starts_with("FAILED")).count(),
        3,
        "{t}"
    );
    // The init_panics fixture bypasses the export macro, so its own runtime prints the
    // standard one-line panic note on stderr; the host adds no backtrace, and every
    // reported failure is one line on stdout.
    assert!(!t.contains("stack backtrace"), "{t}");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!stdout.contains("panicked at"), "{stdout}");
}
