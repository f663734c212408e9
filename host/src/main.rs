//! The `eventlab` command line. Each subcommand is one file in `cli/` over the library.
//!
//! Exit codes: 0 success, 1 a failed run or check, 2 a usage or input error. Errors print as
//! one `error:` line (with its causes), never a backtrace.

mod cli;

use clap::Parser;

fn main() {
    let args = cli::Cli::parse();
    cli::init_logging(args.verbose, args.quiet);
    match cli::dispatch(args.command) {
        Ok(code) => std::process::exit(code),
        Err(err) => {
            eprintln!("error: {err:#}");
            std::process::exit(2);
        }
    }
}
