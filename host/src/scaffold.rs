//! `eventlab new-plugin baseline|dataset NAME`: one folder and one registry line.
//!
//! The templates in `templates/{baseline,dataset}` are real workspace crates (they build and
//! pass the conformance suite in CI), so a generated plugin starts from code known to work.
//! Generation substitutes the template's names, writes the folder atomically (built beside
//! the destination, then renamed) and appends one `[[plugin]]` entry to `registry.toml`.

use std::path::{Path, PathBuf};

use crate::registry::{Kind, Registry};

/// Why a plugin could not be scaffolded.
#[derive(Debug, thiserror::Error)]
pub enum ScaffoldError {
    /// Invalid name.
    #[error("plugin name {name:?} is not valid: use lowercase letters, digits and _, starting with a letter (for example `my_method`)")]
    BadName {
        /// The name.
        name: String,
    },
    /// Name taken.
    #[error("a plugin named {name:?} already exists ({where_}); pick another name")]
    Exists {
        /// The name.
        name: String,
        /// Where it was found.
        where_: String,
    },
    /// Template missing.
    #[error("the {kind} template {path} is missing; is this an eventlab checkout?")]
    NoTemplate {
        /// Kind.
        kind: Kind,
        /// Expected folder.
        path: PathBuf,
    },
    /// File system error.
    #[error("cannot write {path}: {source}")]
    Io {
        /// Path.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
}

/// What was created.
#[derive(Debug, Clone)]
pub struct Scaffolded {
    /// The new plugin folder.
    pub dir: PathBuf,
    /// Its package name.
    pub crate_name: String,
    /// The registry line(s) added.
    pub registry_entry: String,
}

fn camel(name: &str) -> String {
    name.split('_')
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            match c.next() {
                Some(f) => f.to_ascii_uppercase().to_string() + c.as_str(),
                None => String::new(),
            }
        })
        .collect()
}

fn valid_name(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_lowercase())
        && chars.all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && name != "template"
}

/// Substitutes the template's names in one file's text.
fn substitute(text: &str, kind: Kind, name: &str) -> String {
    let k = kind.as_str();
    let kind_camel = camel(k);
    text.replace(
        &format!("eventlab-{k}-template"),
        &format!("eventlab-{k}-{}", name.replace('_', "-")),
    )
    .replace(
        &format!("eventlab_{k}_template"),
        &format!("eventlab_{k}_{name}"),
    )
    .replace(
        &format!("Template{kind_camel}"),
        &format!("{}{kind_camel}", camel(name)),
    )
    .replace("\"../template.yaml\"", &format!("\"../{name}.yaml\""))
    .replace("name: \"template\"", &format!("name: \"{name}\""))
    .replace("path = \"../../sdk/", "path = \"../../../sdk/")
    .replace(
        "# Default parameters of the template",
        &format!("# Default parameters of the {name}"),
    )
}

fn copy_tree(src: &Path, dst: &Path, kind: Kind, name: &str) -> Result<(), ScaffoldError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |e| ScaffoldError::Io { path, source: e }
    };
    std::fs::create_dir_all(dst).map_err(io(dst))?;
    for entry in std::fs::read_dir(src).map_err(io(src))? {
        let entry = entry.map_err(io(src))?;
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if file_name == "target" || file_name.starts_with('.') {
            continue;
        }
        let from = entry.path();
        let to_name = if file_name == "template.yaml" {
            format!("{name}.yaml")
        } else {
            file_name
        };
        let to = dst.join(to_name);
        if from.is_dir() {
            copy_tree(&from, &to, kind, name)?;
        } else {
            let text = std::fs::read_to_string(&from).map_err(io(&from))?;
            std::fs::write(&to, substitute(&text, kind, name)).map_err(io(&to))?;
        }
    }
    Ok(())
}

/// Creates `plugins/<kind>s/<name>` from the template and registers it.
pub fn new_plugin(
    registry: &Registry,
    kind: Kind,
    name: &str,
) -> Result<Scaffolded, ScaffoldError> {
    if !valid_name(name) {
        return Err(ScaffoldError::BadName { name: name.into() });
    }
    if let Some(e) = registry.entries.iter().find(|e| e.name == name) {
        return Err(ScaffoldError::Exists {
            name: name.into(),
            where_: format!("{} in {}", e.kind, registry.path.display()),
        });
    }
    let root = &registry.root;
    let template = root.join("templates").join(kind.as_str());
    if !template.join("Cargo.toml").is_file() {
        return Err(ScaffoldError::NoTemplate {
            kind,
            path: template,
        });
    }
    let rel = format!("plugins/{}/{name}", kind.folder());
    let dir = root.join(&rel);
    if dir.exists() {
        return Err(ScaffoldError::Exists {
            name: name.into(),
            where_: dir.display().to_string(),
        });
    }
    let parent = dir.parent().unwrap_or(root);
    std::fs::create_dir_all(parent).map_err(|e| ScaffoldError::Io {
        path: parent.into(),
        source: e,
    })?;
    let staging = tempfile::Builder::new()
        .prefix(&format!(".new-{name}-"))
        .tempdir_in(parent)
        .map_err(|e| ScaffoldError::Io {
            path: parent.into(),
            source: e,
        })?;
    copy_tree(&template, staging.path(), kind, name)?;
    let crate_name = format!("eventlab-{}-{}", kind.as_str(), name.replace('_', "-"));
    let entry = format!(
        "\n[[plugin]]\nname = \"{name}\"\nkind = \"{}\"\npath = \"{rel}\"\ncrate = \"{crate_name}\"\n",
        kind.as_str()
    );
    let staged = staging.keep();
    std::fs::rename(&staged, &dir).map_err(|e| ScaffoldError::Io {
        path: dir.clone(),
        source: e,
    })?;
    let mut text = std::fs::read_to_string(&registry.path).map_err(|e| ScaffoldError::Io {
        path: registry.path.clone(),
        source: e,
    })?;
    if !text.ends_with('\n') {
        text.push('\n');
    }
    text.push_str(&entry);
    if let Err(e) = eventlab_core::atomic::write_bytes(&registry.path, text.as_bytes()) {
        let _ = std::fs::remove_dir_all(&dir);
        return Err(ScaffoldError::Io {
            path: registry.path.clone(),
            source: e.source,
        });
    }
    Ok(Scaffolded {
        dir,
        crate_name,
        registry_entry: entry.trim().to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn substitutes_names() {
        let t = "name = \"eventlab-baseline-template\"\nuse eventlab_baseline_template::x;\nstruct TemplateBaseline;\ninclude_str!(\"../template.yaml\")\nname: \"template\",\n";
        let s = substitute(t, Kind::Baseline, "my_method");
        assert!(s.contains("eventlab-baseline-my-method"));
        assert!(s.contains("eventlab_baseline_my_method::x"));
        assert!(s.contains("struct MyMethodBaseline"));
        assert!(s.contains("\"../my_method.yaml\""));
        assert!(s.contains("name: \"my_method\""));
        assert!(
            !valid_name("Foo")
                && !valid_name("1x")
                && !valid_name("template")
                && valid_name("foo_2")
        );
    }
}
