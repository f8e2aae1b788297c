//! The `mosum` binary: parses arguments, maps them onto the libraries' typed configs, reads
//! inputs, runs the work and writes outputs safely. Glue only; the work is in the libraries.

mod args;
mod commands;
mod input;
mod output;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    // clap exits with 2 on bad usage (and 0 for --help / --version).
    let cli = args::Cli::parse();
    output::install_interrupt_handler();
    let ui = commands::Ui { quiet: cli.quiet };
    match commands::run(cli.command, &ui) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::from(1)
        }
    }
}
