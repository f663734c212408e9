//! `eventlab new-plugin baseline|dataset NAME`.

use eventlab_host::registry::Kind;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// `baseline` or `dataset`.
    pub kind: Kind,
    /// The plugin's name (lowercase, digits, _).
    pub name: String,
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    let registry = super::registry()?;
    let made = eventlab_host::scaffold::new_plugin(&registry, args.kind, &args.name)?;
    println!("created {} ({})", made.dir.display(), made.crate_name);
    println!(
        "registered in {}:\n{}",
        registry.path.display(),
        made.registry_entry
    );
    println!(
        "next: grep -rn FIXME {} ; eventlab test-plugin {}",
        made.dir.display(),
        args.name
    );
    Ok(0)
}
