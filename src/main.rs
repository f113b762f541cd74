//! The `sphflume` binary: parse, set up logging, run, map errors to exit codes
//! (2: bad input, 1: failed run, 130: interrupted with a checkpoint).
mod cli;
mod cli_analysis;
mod cli_error;
mod cli_progress;

use clap::Parser;
use tracing_subscriber::EnvFilter;

fn main() {
    let args = cli::Cli::parse();
    let level = match (args.quiet, args.verbose) {
        (true, _) => "error",
        (false, 0) => "info",
        (false, 1) => "debug",
        _ => "trace",
    };
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(level));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    if let Err(e) = cli::run(args) {
        eprintln!("error: {e}");
        for cause in e.chain().skip(1) {
            eprintln!("  caused by: {cause}");
        }
        let code = match e
            .chain()
            .find_map(|c| c.downcast_ref::<cli_error::CliError>())
        {
            Some(cli_error::CliError::Interrupted { .. }) => 130,
            Some(cli_error::CliError::Input(_)) => 2,
            None => 1,
        };
        std::process::exit(code);
    }
}
