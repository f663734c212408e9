//! `eventlab plugins list|check|build|schema`.

use eventlab_host::ops::plugins::{Resolver, Status};

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub action: Action,
}

/// Actions.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Show every registry entry: name, kind, version, API version, source, status.
    List {
        /// Output format.
        #[arg(long, value_enum, default_value = "table")]
        format: Format,
    },
    /// Load every registry entry (or the named ones) and report failures.
    Check {
        /// Plugin names (default: all).
        names: Vec<String>,
    },
    /// Build every in-tree and community plugin (or the named ones).
    Build {
        /// Plugin names (default: all).
        names: Vec<String>,
    },
    /// Print a plugin's parameter schema and defaults.
    Schema {
        /// Plugin name.
        name: String,
    },
}

/// Output formats for `list`.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum Format {
    /// Aligned columns.
    Table,
    /// JSON lines.
    Json,
    /// A Markdown table (for docs).
    Markdown,
}

fn resolver() -> anyhow::Result<Resolver> {
    Ok(Resolver::discover(&std::env::current_dir()?)?)
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    let r = resolver()?;
    match args.action {
        Action::List { format } => list(&r, format),
        Action::Check { names } => check(&r, &names),
        Action::Build { names } => build(&r, &names),
        Action::Schema { name } => schema(&r, &name),
    }
}

fn selected<'a>(
    r: &'a Resolver,
    names: &[String],
) -> anyhow::Result<Vec<&'a eventlab_host::registry::Entry>> {
    if names.is_empty() {
        return Ok(r.registry.entries.iter().collect());
    }
    names.iter().map(|n| Ok(r.registry.find_any(n)?)).collect()
}

fn list(r: &Resolver, format: Format) -> anyhow::Result<i32> {
    let rows: Vec<_> = r.registry.entries.iter().map(|e| r.row(e)).collect();
    match format {
        Format::Json => {
            for row in &rows {
                println!("{}", serde_json::to_string(row)?);
            }
        }
        Format::Table | Format::Markdown => {
            let md = matches!(format, Format::Markdown);
            let header = ["name", "kind", "version", "api", "source", "status"];
            let mut table: Vec<[String; 6]> = rows
                .iter()
                .map(|row| {
                    let (v, api) = row
                        .meta
                        .as_ref()
                        .map(|m| (m.version.clone(), m.api_version.clone()))
                        .unwrap_or(("-".into(), "-".into()));
                    let status = match &row.status {
                        Status::Incompatible { reason } => format!("incompatible: {reason}"),
                        Status::Stale { newer_source } => {
                            format!("stale (newer: {})", newer_source.display())
                        }
                        s => s.to_string(),
                    };
                    [
                        row.name.clone(),
                        row.kind.to_string(),
                        v,
                        api,
                        row.source.clone(),
                        status,
                    ]
                })
                .collect();
            table.insert(0, header.map(String::from));
            if md {
                for (i, row) in table.iter().enumerate() {
                    println!("| {} |", row.join(" | "));
                    if i == 0 {
                        println!("|{}", "---|".repeat(6));
                    }
                }
            } else {
                let widths: Vec<usize> = (0..5)
                    .map(|c| table.iter().map(|r| r[c].len()).max().unwrap_or(0))
                    .collect();
                for row in &table {
                    let mut line = String::new();
                    for c in 0..5 {
                        line.push_str(&format!("{:<w$}  ", row[c], w = widths[c]));
                    }
                    line.push_str(&row[5]);
                    println!("{}", line.trim_end());
                }
            }
        }
    }
    for bad in &r.registry.bad {
        eprintln!(
            "warning: {} entry {}{}: {}",
            r.registry.path.display(),
            bad.index,
            bad.name
                .as_ref()
                .map(|n| format!(" ({n})"))
                .unwrap_or_default(),
            bad.reason
        );
    }
    Ok(0)
}

fn check(r: &Resolver, names: &[String]) -> anyhow::Result<i32> {
    let mut failed = 0;
    for entry in selected(r, names)? {
        let result = match entry.kind {
            eventlab_host::registry::Kind::Baseline => r.open_baseline(&entry.name).map(|p| p.meta),
            eventlab_host::registry::Kind::Dataset => r.open_dataset(&entry.name).map(|p| p.meta),
        };
        match result {
            Ok(m) => println!(
                "ok      {} {} {} (plugin-api {})",
                entry.kind, m.name, m.version, m.api_version
            ),
            Err(e) => {
                failed += 1;
                println!("FAILED  {} {}: {e}", entry.kind, entry.name);
            }
        }
    }
    Ok(if failed == 0 { 0 } else { 1 })
}

fn build(r: &Resolver, names: &[String]) -> anyhow::Result<i32> {
    for entry in selected(r, names)? {
        let lib = r.build(entry)?;
        println!("built {} → {}", entry.name, lib.display());
    }
    Ok(0)
}

fn schema(r: &Resolver, name: &str) -> anyhow::Result<i32> {
    let entry = r.registry.find_any(name)?;
    let (schema, defaults) = match entry.kind {
        eventlab_host::registry::Kind::Baseline => {
            let p = r.open_baseline(name)?;
            (p.params_schema(), p.default_params_yaml())
        }
        eventlab_host::registry::Kind::Dataset => {
            let p = r.open_dataset(name)?;
            (p.params_schema(), p.default_params_yaml())
        }
    };
    println!(
        "# defaults ({name}.yaml)\n{defaults}\n# JSON Schema\n{}",
        serde_json::to_string_pretty(&schema)?
    );
    Ok(0)
}
