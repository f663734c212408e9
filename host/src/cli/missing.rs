//! Stand-ins for the subcommands a build leaves out with cargo features (the offline demo
//! builds without them, see host/Cargo.toml): the subcommand still parses, and says which
//! feature is missing and how to get it, instead of clap's "unrecognized subcommand".

/// A module `$module` with `Args` (accepting anything) and an `exec` that refuses.
macro_rules! missing_subcommand {
    ($module:ident, $feature:literal, $what:literal) => {
        pub mod $module {
            /// Whatever was given (ignored: the subcommand is not in this build).
            #[derive(Debug, clap::Args)]
            pub struct Args {
                #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
                rest: Vec<String>,
            }

            /// Refuses with the rebuild command.
            pub fn exec(args: Args) -> anyhow::Result<i32> {
                let _ = args.rest;
                anyhow::bail!(concat!(
                    "this eventlab was built without the `",
                    $feature,
                    "` feature (",
                    $what,
                    "); rebuild it with `cargo build --release -p eventlab-host` (default features)"
                ))
            }
        }
    };
}

#[cfg(not(feature = "report"))]
missing_subcommand!(report, "report", "xlsx, CSV, plots and the HTML page");
#[cfg(not(feature = "batch"))]
missing_subcommand!(batch, "batch", "local and Slurm batches");
#[cfg(not(feature = "conformance"))]
missing_subcommand!(test_plugin, "conformance", "the plugin conformance suite");
