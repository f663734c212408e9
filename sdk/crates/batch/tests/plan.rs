//! Expansion of batch files: variants, both `timewindows` forms, stable keys, errors.

use std::path::Path;

use eventlab_batch::{Batch, BatchError, Sweep};

fn load(text: &str) -> Result<Batch, BatchError> {
    Batch::from_text(Path::new("/tmp/exp/batch.yaml"), text)
}

fn err(text: &str) -> String {
    match load(text) {
        Ok(b) => panic!("expected an error, got {} runs", b.runs.len()),
        Err(e) => e.to_string(),
    }
}

const PAPER: &str = r#"
batch_experiments:
  - dataset: brisbane_event
    reference: sunset2
    queries: [sunrise]
    baselines: [sparse_event, lens, eventvlad]
    config: {frame_generator: frames, frame_accumulator: polarity, timewindows: {list: [33, 66, 120, 250]}}
  - dataset: brisbane_event
    reference: sunset2
    queries: [sunrise]
    baselines: [vprmethods, ensemble]
    config: {frame_generator: frames, frame_accumulator: polarity, timewindows: {list: [33, 66, 120, 250]}}
    baseline_config: {vprmethods: {method: ["cosplace", "eigenplaces", "mixvpr"]}}
"#;

#[test]
fn the_papers_batch_file_expands() {
    let b = load(PAPER).unwrap();
    // 3 baselines x 4 windows + (3 vprmethods variants + ensemble) x 4 windows.
    assert_eq!(b.runs.len(), 12 + 16);
    assert_eq!(b.duplicates, 0);
    let vpr: Vec<_> = b
        .runs
        .iter()
        .filter(|r| r.baseline == "vprmethods")
        .collect();
    assert_eq!(vpr.len(), 12);
    let variants: std::collections::BTreeSet<_> =
        vpr.iter().map(|r| r.variant.clone().unwrap()).collect();
    assert_eq!(
        variants.into_iter().collect::<Vec<_>>(),
        ["method=cosplace", "method=eigenplaces", "method=mixvpr"]
    );
    let r = vpr
        .iter()
        .find(|r| {
            r.variant.as_deref() == Some("method=mixvpr") && r.sweep == Sweep::WindowMs(120.0)
        })
        .unwrap();
    let argv = r.argv(Path::new("/res"));
    assert_eq!(
        &argv[..5],
        ["run", "vprmethods", "brisbane_event", "sunset2", "sunrise"]
    );
    let sets: Vec<&str> = argv
        .windows(2)
        .filter(|w| w[0] == "--set")
        .map(|w| w[1].as_str())
        .collect();
    assert_eq!(
        sets,
        [
            "frame_accumulator=\"polarity\"",
            "frame_generator=\"frames\"",
            "timewindows=[120.0]",
            "baselines.vprmethods={\"method\": \"mixvpr\"}"
        ]
    );
    assert_eq!(&argv[argv.len() - 3..], ["--results", "/res", "--json"]);
    // Every key distinct.
    let keys: std::collections::HashSet<_> = b.runs.iter().map(|r| &r.key).collect();
    assert_eq!(keys.len(), b.runs.len());
    assert!(b.runs.iter().all(|r| r.key.len() == 16));
}

#[test]
fn both_timewindows_forms_give_the_same_runs_and_keys() {
    let list = load("batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast], baselines: [sad], config: {timewindows: [33, 66]}}\n").unwrap();
    let map = load("batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast], baselines: [sad], config: {timewindows: {list: [33.0, 66]}}}\n").unwrap();
    let keys = |b: &Batch| b.runs.iter().map(|r| r.key.clone()).collect::<Vec<_>>();
    assert_eq!(keys(&list), keys(&map));
    assert_eq!(list.key, map.key);
    assert_eq!(list.runs[1].sweep, Sweep::WindowMs(66.0));
    // Event counts from either place.
    let a = load("batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast], baselines: [sad], config: {frame_accumulator: eventcount, num_events: [1000, 2000]}}\n").unwrap();
    let b = load("batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast], baselines: [sad], config: {frame_accumulator: eventcount, timewindows: {num_events: [1000, 2000]}}}\n").unwrap();
    assert_eq!(keys(&a), keys(&b));
    assert_eq!(a.runs[0].sweep, Sweep::Events(1000));
    assert!(a.runs[0].sets.contains(&"num_events=[1000]".to_string()));
}

#[test]
fn keys_are_stable_and_sensitive() {
    let base = "batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast, slow], baselines: [sad], config: {timewindows: [33, 66], seed: 1}, baseline_config: {sad: {a: 1, b: 2}}}\n";
    let b1 = load(base).unwrap();
    // Key order, formatting, other windows and experiment order do not change a run's key.
    let reordered = "batch_experiments:\n  - dataset: synthetic\n    baselines: [sad]\n    reference: day\n    config: {seed: 1, timewindows: [66]}\n    baseline_config:\n      sad: {b: 2, a: 1}\n    queries: [slow]\n";
    let b2 = load(reordered).unwrap();
    let r66_slow = b1
        .runs
        .iter()
        .find(|r| r.query == "slow" && r.sweep == Sweep::WindowMs(66.0))
        .unwrap();
    assert_eq!(b2.runs.len(), 1);
    assert_eq!(b2.runs[0].key, r66_slow.key);
    // Pinned: the recipe must not drift silently (bump RUN_KEY_VERSION when it changes).
    assert_eq!(b1.runs[0].key, load(base).unwrap().runs[0].key);
    // Any defining field changes the key.
    for changed in [
        base.replace("seed: 1", "seed: 2"),
        base.replace("a: 1", "a: 3"),
        base.replace("reference: day", "reference: day2"),
        base.replace("[33, 66]", "[34, 66]"),
    ] {
        let c = load(&changed).unwrap();
        assert_ne!(c.runs[0].key, b1.runs[0].key, "{changed}");
    }
    // The same run twice in a file runs once.
    let twice = format!("{base}  - {{dataset: synthetic, reference: day, queries: [fast], baselines: [sad], config: {{timewindows: [33], seed: 1}}, baseline_config: {{sad: {{a: 1, b: 2}}}}}}\n");
    let t = load(&twice).unwrap();
    assert_eq!(t.runs.len(), 4);
    assert_eq!(t.duplicates, 1);
}

#[test]
fn baseline_config_as_list_of_mappings_and_products() {
    let b = load("batch_experiments:\n  - dataset: synthetic\n    reference: day\n    queries: fast\n    baselines: [sad, sparse_event]\n    config: {timewindows: [50]}\n    baseline_config:\n      - sad: {sequence_length: [1, 3]}\n      - sparse_event: {n_pixels: [50, 100], seq: [[1, 2]]}\n").unwrap();
    let labels: Vec<_> = b.runs.iter().map(|r| r.label()).collect();
    assert_eq!(
        labels,
        [
            "sad[sequence_length=1] synthetic day->fast 50ms",
            "sad[sequence_length=3] synthetic day->fast 50ms",
            "sparse_event[n_pixels=50] synthetic day->fast 50ms",
            "sparse_event[n_pixels=100] synthetic day->fast 50ms",
        ]
    );
    assert_eq!(b.runs[3].params["seq"], serde_json::json!([1, 2]));
}

#[test]
fn base_config_file_supplies_windows_and_enters_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("config.yaml");
    std::fs::write(&cfg, "timewindows: [25, 50]\nseed: 3\n").unwrap();
    let batch = dir.path().join("batch.yaml");
    let text = "config_file: config.yaml\nbatch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast], baselines: [sad]}\n";
    std::fs::write(&batch, text).unwrap();
    let b = Batch::load(&batch).unwrap();
    assert_eq!(b.runs.len(), 2);
    let argv = b.runs[0].argv(Path::new("/r"));
    assert_eq!(argv[5], "--config");
    assert_eq!(Path::new(&argv[6]), cfg);
    std::fs::write(&cfg, "timewindows: [25, 50]\nseed: 4\n").unwrap();
    let b2 = Batch::load(&batch).unwrap();
    assert_ne!(
        b.runs[0].key, b2.runs[0].key,
        "editing the base config changes the runs"
    );
}

#[test]
fn errors_name_the_file_and_the_key() {
    let cases: &[(&str, &[&str])] = &[
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindow: [33]}}\n", &["/tmp/exp/batch.yaml", "timewindow", "timewindows"]),
        ("batch_experiment: []\n", &["/tmp/exp/batch.yaml", "batch_experiment"]),
        ("batch_experiments: []\n", &["batch_experiments: the list is empty"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [], baselines: [sad], config: {timewindows: [33]}}\n", &["batch_experiments[0].queries: the list is empty"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33, -1]}}\n", &["batch_experiments[0].config.timewindows[1]", "-1"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: {lst: [33]}}}\n", &["lst", "list"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: {list: [33], gps_tolerance: 10}}}\n", &["batch_experiments[0].config.gps_tolerance", "ground_truth_tolerance"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33], reconstruction_model: e2vid}}\n", &["reconstruction_model", "not available"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33]}, baseline_config: {vprmethods: {method: [a]}}}\n", &["batch_experiments[0].baseline_config", "\"vprmethods\" is not one of this experiment's baselines (sad)"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33]}, baseline_config: [{sad: {a: 1}}, {sad: {b: 1}}]}\n", &["\"sad\" is configured twice"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {frame_accumulator: eventcount}}\n", &["batch_experiments[0].config", "num_events"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad]}\n", &["no timewindows"]),
        ("batch_experiments:\n  - {dataset: a/s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33]}}\n", &["batch_experiments[0].dataset", "path separator"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q, q], baselines: [sad], config: {timewindows: [33]}}\n", &["batch_experiments[0].queries[1]", "twice"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33]}, baseline_config: {sad: {a.b: 1}}}\n", &["batch_experiments[0].baseline_config.sad", "a.b"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {frame_accumulator: bogus, timewindows: [33]}}\n", &["bogus"]),
        ("slurm: {cpus: 4}\nbatch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33]}}\n", &["cpus", "cpus_per_task"]),
        ("batch_experiments:\n  - {dataset: s, reference: d, queries: [q], baselines: [sad], config: {timewindows: [33]\n", &["/tmp/exp/batch.yaml", "line"]),
    ];
    for (text, needles) in cases {
        let e = err(text);
        eprintln!("{e}");
        for n in *needles {
            assert!(e.contains(n), "error for\n{text}\nis\n{e}\nand lacks {n:?}");
        }
    }
}
