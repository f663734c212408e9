//! One source of truth: every plugin folder is registered and every in-tree registry entry
//! has its folder; pixi.toml parses and its tasks call real subcommands.

use std::collections::BTreeSet;

use eventlab_host::registry::{Registry, Source};

#[test]
fn plugin_folders_and_registry_agree() {
    let root = eventlab_tests::workspace_root();
    let registry = Registry::load(&root.join("registry.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        registry.bad.is_empty(),
        "bad registry entries: {:?}",
        registry.bad
    );
    let mut folders = BTreeSet::new();
    for kind in ["baselines", "datasets"] {
        for e in std::fs::read_dir(root.join("plugins").join(kind))
            .unwrap()
            .flatten()
        {
            if e.path().join("Cargo.toml").is_file() {
                folders.insert(e.path().canonicalize().unwrap());
            }
        }
    }
    let registered: BTreeSet<_> = registry
        .entries
        .iter()
        .filter_map(|e| match &e.source {
            Source::Path(p) => Some(p.canonicalize().unwrap_or_else(|_| {
                panic!(
                    "{} is registered but {} does not exist",
                    e.name,
                    p.display()
                )
            })),
            Source::Git { .. } => None,
        })
        .collect();
    let unregistered: Vec<_> = folders.difference(&registered).collect();
    assert!(
        unregistered.is_empty(),
        "plugin folders missing from registry.toml: {unregistered:?}"
    );
    for e in &registry.entries {
        if let Source::Path(p) = &e.source {
            let manifest = std::fs::read_to_string(p.join("Cargo.toml")).unwrap();
            assert!(
                manifest.contains(&format!("name = \"{}\"", e.crate_name)),
                "{}: crate {} is not the package in {}",
                e.name,
                e.crate_name,
                p.display()
            );
        }
    }
}

#[test]
fn pixi_tasks_name_real_subcommands() {
    let root = eventlab_tests::workspace_root();
    let text = std::fs::read_to_string(root.join("pixi.toml")).unwrap();
    let pixi: toml::Table = toml::from_str(&text).unwrap_or_else(|e| panic!("pixi.toml: {e}"));
    let tasks = pixi["tasks"].as_table().expect("[tasks]");
    for name in ["eventlab", "batch", "demo"] {
        assert!(
            tasks.contains_key(name),
            "pixi task {name} missing (the paper's `pixi run {name}`)"
        );
    }
    let help = eventlab_tests::run_eventlab(&root, &["--help"], &[]);
    let help = eventlab_tests::text(&help);
    for (name, task) in tasks {
        let cmd = task.as_str().unwrap_or_default();
        if let Some(script) = cmd.strip_prefix("bash ") {
            // A task may run one of the project's scripts (the demo): it must exist.
            assert!(
                root.join(script.trim()).is_file(),
                "pixi task {name} runs {script}, which is not in the repository"
            );
            continue;
        }
        let after = cmd
            .split(" -- ")
            .nth(1)
            .unwrap_or_else(|| panic!("task {name} does not call the eventlab binary: {cmd}"));
        let sub = after.split_whitespace().next().unwrap_or_default();
        assert!(
            help.lines().any(|l| l.trim_start().starts_with(sub)),
            "pixi task {name} calls `eventlab {sub}`, which is not a subcommand:\n{help}"
        );
    }
}
