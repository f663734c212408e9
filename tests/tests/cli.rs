//! The `eventlab` command line, end to end.

use std::path::Path;

use eventlab_plugin_testkit::samples::samples_dir;
use eventlab_tests::{run_eventlab, text, workspace_root};

fn copy_tree(src: &Path, dst: &Path, top: bool) {
    std::fs::create_dir_all(dst).unwrap();
    for e in std::fs::read_dir(src).unwrap().flatten() {
        let name = e.file_name();
        let n = name.to_string_lossy();
        if n == "target" || n.starts_with('.') || (top && (n == "results" || n == "datasets")) {
            continue;
        }
        let to = dst.join(&name);
        if e.path().is_dir() {
            copy_tree(&e.path(), &to, false);
        } else {
            std::fs::copy(e.path(), &to).unwrap();
        }
    }
}

#[test]
fn plugins_list_shows_missing_and_incompatible_entries() {
    let root = workspace_root();
    let dir = tempfile::tempdir().unwrap();
    let registry = format!(
        "[[plugin]]\nname = \"sad\"\nkind = \"baseline\"\npath = \"{0}/plugins/baselines/sad\"\ncrate = \"eventlab-baseline-sad\"\n\n\
         [[plugin]]\nname = \"ghost\"\nkind = \"baseline\"\npath = \"{0}/plugins/baselines/sad\"\ncrate = \"eventlab-baseline-ghost\"\n\n\
         [[plugin]]\nname = \"api_old\"\nkind = \"baseline\"\npath = \"{0}/tests/fixtures/api_old\"\ncrate = \"eventlab-fixture-api-old\"\n\n\
         [[plugin]]\nname = \"broken\"\nkind = \"baseline\"\ncrate = \"x\"\n",
        root.display()
    );
    std::fs::write(dir.path().join("registry.toml"), registry).unwrap();
    let out = run_eventlab(dir.path(), &["plugins", "list"], &[]);
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    let line = |name: &str| {
        t.lines()
            .find(|l| l.starts_with(name))
            .unwrap_or_else(|| panic!("no row for {name}:\n{t}"))
            .to_string()
    };
    assert!(
        line("sad ").contains("built") || line("sad ").contains("stale"),
        "{t}"
    );
    assert!(
        line("sad ").contains(eventlab_plugin_api::API_VERSION),
        "{t}"
    );
    assert!(line("ghost").ends_with("missing"), "{t}");
    assert!(
        line("api_old").contains("incompatible") && line("api_old").contains("0.9.0"),
        "{t}"
    );
    assert!(t.contains("entry 4 (broken): missing source"), "{t}");
}

/// `eventlab run <args> --results <dir>/results` on the synthetic dataset with its data and
/// caches inside `dir`; returns the output text and the run's `record.json`.
fn run_synthetic(dir: &Path, args: &[&str]) -> (String, std::path::PathBuf) {
    let results = dir.join("results");
    let data = format!("data_path={}", dir.join("data").display());
    let mut all = vec!["run"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--results", results.to_str().unwrap(), "--set", &data]);
    let cache = dir.join("cache");
    let out = run_eventlab(
        &workspace_root(),
        &all,
        &[("EVENTLAB_CACHE_DIR", cache.to_str().unwrap())],
    );
    let t = text(&out);
    assert!(out.status.success(), "{t}");
    let record = find_file(&results, "record.json")
        .unwrap_or_else(|| panic!("no record.json under {}:\n{t}", results.display()));
    (t, record)
}

#[test]
fn run_on_the_synthetic_dataset_writes_a_run_directory() {
    let dir = tempfile::tempdir().unwrap();
    let (t, record) = run_synthetic(
        dir.path(),
        &[
            "sad",
            "synthetic",
            "day",
            "night",
            "--set",
            "timewindows=[500]",
        ],
    );
    assert!(t.contains("R@1") && t.contains("PR-AUC"), "{t}");
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    assert_eq!(rec["baseline"], "sad");
    assert!(
        rec["metrics"]["vpr"][0]["recall_at_k"][0]["optimistic"]
            .as_f64()
            .is_some(),
        "{rec}"
    );
    assert!(rec["timings"]["frames_s"].as_f64().is_some());
}

#[test]
fn event_count_sparse_event_scores_against_its_own_places() {
    // sparse_event with multiplier_factor slices the events itself and declares its places
    // (plugin-api 1.1); the host must build the ground truth from those spans. Were the
    // ids read as frame indices (1 s frames, other spans), day vs day2 would not score.
    let dir = tempfile::tempdir().unwrap();
    let (t, record) = run_synthetic(
        dir.path(),
        &[
            "sparse_event",
            "synthetic",
            "day",
            "day2",
            "--json",
            "--set",
            "ground_truth_tolerance=25",
            "--set",
            "baselines.sparse_event.multiplier_factor=3",
        ],
    );
    let run_dir = record.parent().unwrap();
    let rec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    let seq = rec["metrics"]["vpr"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["matrix"] == "subset_seq")
        .unwrap_or_else(|| panic!("no subset_seq in {rec}"));
    let r1 = seq["recall_at_k"][0]["optimistic"].as_f64().unwrap();
    assert!(r1 > 0.8, "R@1 {r1} against the method's places:\n{t}");
    let gt: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("gt_subset_seq.json")).unwrap())
            .unwrap();
    // subset and subset_seq share the places: written once, named by both GT sidecars.
    let places_file = gt["params"]["places"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    // The primary matrix is scored first, so the file carries its name.
    assert_eq!(places_file, "places_subset_seq.json", "{gt}");
    let raw_gt: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join("gt_subset.json")).unwrap())
            .unwrap();
    assert_eq!(raw_gt["params"]["places"], places_file.as_str());
    assert!(!run_dir.join("places_subset.json").exists());
    let places: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run_dir.join(&places_file)).unwrap())
            .unwrap();
    let reference = places["reference"].as_array().unwrap();
    assert!(reference.len() > 20, "{} reference places", reference.len());
    assert_eq!(
        reference[0]["n_events"], 450,
        "3 x 150 selected-pixel events"
    );
}

/// `slider_depth.zip` as the ECD publishes it, from the real sample files.
fn slider_depth_zip(samples: &Path) -> Vec<u8> {
    let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let stored =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    for name in ["events.txt", "groundtruth.txt", "calib.txt"] {
        let bytes = std::fs::read(samples.join("ecd_slider_depth").join(name)).unwrap();
        zip.start_file(name, stored).unwrap();
        std::io::Write::write_all(&mut zip, &bytes).unwrap();
    }
    zip.finish().unwrap().into_inner()
}

#[test]
fn data_list_and_fetch_download_verify_and_prepare_a_sequence() {
    let root = workspace_root();
    let samples = samples_dir();
    let server = eventlab_download::loopback::Server::start().unwrap();
    let body = slider_depth_zip(&samples);
    // The first request is cut short: fetch must resume, not start over or keep junk.
    server.route(
        "/ecd/slider_depth.zip",
        body.clone(),
        eventlab_download::loopback::Behaviour::DropAfter {
            after: body.len() / 3,
            times: 1,
        },
    );
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let sets = [
        "--set".to_string(),
        format!("data_path={}", data.display()),
        "--set".to_string(),
        format!("datasets.ecd.mirror={}", server.url("/ecd")),
    ];
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let envs = [("EVENTLAB_CACHE_DIR", dir.path().join("cache"))];
    let envs: Vec<(&str, &str)> = envs
        .iter()
        .map(|(k, v)| (*k, v.to_str().unwrap()))
        .collect();
    let list = |extra: &[&str]| {
        let mut args = vec!["data", "list", "ecd", "--json"];
        args.extend_from_slice(&sets);
        args.extend_from_slice(extra);
        let out = run_eventlab(&root, &args, &envs);
        assert!(out.status.success(), "{}", text(&out));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let seq = v["sequences"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["name"] == "slider_depth")
            .cloned()
            .unwrap_or_else(|| panic!("no slider_depth in {v}"));
        seq
    };
    assert_eq!(list(&[])["local"], "missing");

    // Unknown names are refused before anything is downloaded; offline names URL and path.
    let mut args = vec!["data", "fetch", "ecd", "slider_depth", "no_such_seq"];
    args.extend_from_slice(&sets);
    let out = run_eventlab(&root, &args, &envs);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("no sequence \"no_such_seq\""),
        "{}",
        text(&out)
    );
    assert!(
        server.seen().is_empty(),
        "nothing is fetched for a bad request"
    );
    let mut args = vec![
        "data",
        "fetch",
        "ecd",
        "slider_depth",
        "--set",
        "offline=true",
    ];
    args.extend_from_slice(&sets);
    let out = run_eventlab(&root, &args, &envs);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let t = text(&out);
    assert!(t.contains(&server.url("/ecd/slider_depth.zip")), "{t}");
    assert!(t.contains("raw/slider_depth.zip"), "{t}");

    let mut args = vec!["data", "fetch", "ecd", "slider_depth", "--prepare"];
    args.extend_from_slice(&sets);
    let out = run_eventlab(&root, &args, &envs);
    assert!(out.status.success(), "{}", text(&out));
    assert!(text(&out).contains("prepared"), "{}", text(&out));
    let local = data.join("ecd/slider_depth/raw/slider_depth.zip");
    assert_eq!(
        std::fs::read(&local).unwrap(),
        body,
        "resumed bytes are exact"
    );
    assert!(
        server.seen().iter().any(|s| s.range.is_some()),
        "the second request resumes with Range"
    );
    let seq = list(&[]);
    assert_eq!(seq["local"], "present", "{seq}");
    assert_eq!(
        seq["files"][0]["local_bytes"].as_u64(),
        Some(body.len() as u64)
    );

    // The prepared events are the sample's 50,000.
    let h5 = find_file(&data.join("ecd/slider_depth"), "events.h5")
        .unwrap_or_else(|| panic!("no events.h5 under {}", data.display()));
    let out = run_eventlab(
        dir.path(),
        &["data", "info", h5.to_str().unwrap(), "--json"],
        &[],
    );
    let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(info["n_events"], 50_000, "{info}");

    // A second fetch finds the file and asks the server for nothing.
    let before = server.seen().len();
    let mut args = vec!["data", "fetch", "ecd", "slider_depth"];
    args.extend_from_slice(&sets);
    let out = run_eventlab(&root, &args, &envs);
    assert!(out.status.success(), "{}", text(&out));
    assert_eq!(server.seen().len(), before);
}

fn find_file(dir: &Path, name: &str) -> Option<std::path::PathBuf> {
    for e in std::fs::read_dir(dir).ok()?.flatten() {
        let p = e.path();
        if p.is_dir() {
            if let Some(f) = find_file(&p, name) {
                return Some(f);
            }
        } else if p.file_name().is_some_and(|n| n == name) {
            return Some(p);
        }
    }
    None
}

#[test]
fn unknown_names_and_bad_config_are_clear_errors() {
    let root = workspace_root();
    let out = run_eventlab(&root, &["run", "sda", "synthetic", "day", "night"], &[]);
    let t = text(&out);
    assert_eq!(out.status.code(), Some(2), "{t}");
    assert!(t.contains("did you mean \"sad\""), "{t}");
    assert!(!t.contains("panicked"), "{t}");
    let out = run_eventlab(
        &root,
        &[
            "run",
            "sad",
            "synthetic",
            "day",
            "night",
            "--set",
            "timewindow=[5]",
        ],
        &[],
    );
    let t = text(&out);
    assert_eq!(out.status.code(), Some(2), "{t}");
    assert!(t.contains("did you mean \"timewindows\""), "{t}");
}

/// `eventlab new-plugin baseline foo && eventlab test-plugin foo` in a scratch copy, and the
/// same for a dataset: the generated crates build and conform with no edits.
#[test]
fn new_plugins_build_and_conform_in_a_scratch_copy() {
    let root = workspace_root();
    let scratch = tempfile::tempdir().unwrap();
    copy_tree(&root, scratch.path(), true);
    let target = eventlab_tests::profile_dir()
        .parent()
        .unwrap()
        .to_path_buf();
    for (kind, name) in [("baseline", "foo"), ("dataset", "bar")] {
        let out = run_eventlab(scratch.path(), &["new-plugin", kind, name], &[]);
        assert!(out.status.success(), "{}", text(&out));
        let out = run_eventlab(
            scratch.path(),
            &["test-plugin", name],
            &[
                ("EVENTLAB_NO_BUILD", "0"),
                (
                    "EVENTLAB_PLUGIN_DIR",
                    target.join("debug").to_str().unwrap(),
                ),
            ],
        );
        let t = text(&out);
        assert!(out.status.success(), "test-plugin {name} failed:\n{t}");
        assert!(t.contains(" passed, 0 failed"), "{t}");
    }
    let registry = std::fs::read_to_string(scratch.path().join("registry.toml")).unwrap();
    assert!(registry.contains("name = \"foo\"") && registry.contains("name = \"bar\""));
    let out = run_eventlab(scratch.path(), &["new-plugin", "baseline", "foo"], &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out).contains("already exists"));
}

/// `eventlab data convert` then `eventlab data info` on every real sample recording
/// reproduces the event counts of ../shared/data/samples/SOURCES.md.
#[test]
fn data_convert_and_info_reproduce_the_sample_counts() {
    let samples = samples_dir();
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[&str], u64); 5] = [
        (
            "ecd_slider_depth/events.txt",
            &["--sensor", "240x180"],
            50_000,
        ),
        ("aedat4/davis346.aedat4", &[], 78_830),
        ("aedat4/dvxplorer_320x240.aedat4", &[], 111_954),
        ("prophesee/evt2_gen3_640x480.raw", &[], 521_252),
        ("rosbag/event_camera_msgs_evt3_640x480.bag", &[], 343_474),
    ];
    for (i, (file, extra, expected)) in cases.iter().enumerate() {
        let input = samples.join(file);
        let output = dir.path().join(format!("{i}.h5"));
        let mut args = vec![
            "data",
            "convert",
            input.to_str().unwrap(),
            output.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = run_eventlab(dir.path(), &args, &[]);
        assert!(out.status.success(), "{file}: {}", text(&out));
        let out = run_eventlab(
            dir.path(),
            &["data", "info", output.to_str().unwrap(), "--json"],
            &[],
        );
        assert!(out.status.success(), "{file}: {}", text(&out));
        let info: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(info["n_events"].as_u64(), Some(*expected), "{file}: {info}");
        assert_eq!(info["backwards_steps"].as_u64(), Some(0), "{file}");
        // `data info` on the original recording agrees with the converted file.
        let mut args = vec!["data", "info", input.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let out = run_eventlab(dir.path(), &args, &[]);
        assert!(out.status.success(), "{file}: {}", text(&out));
        let direct: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        for key in ["n_events", "n_on", "t_min", "t_max", "sensor", "time_unit"] {
            assert_eq!(direct[key], info[key], "{file}: {key}: {direct} vs {info}");
        }
    }
    // A truncated or garbage input is one clear error, and nothing is left under the output name.
    let garbage = dir.path().join("garbage.aedat4");
    std::fs::write(&garbage, b"#!AER-DAT4.0\r\nnot really").unwrap();
    let output = dir.path().join("garbage.h5");
    let out = run_eventlab(
        dir.path(),
        &[
            "data",
            "convert",
            garbage.to_str().unwrap(),
            output.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("garbage.aedat4"), "{}", text(&out));
    assert!(!output.exists());
}
