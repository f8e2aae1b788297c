//! The subcommands, one module each, and what they share: messages to the user.

mod analyze;
mod batch;
#[cfg(feature = "neural")]
mod bench_models;
mod compare;
mod demo;
mod eval;
mod fit;
#[cfg(feature = "neural")]
mod fit_model;
mod info;
mod render;
#[cfg(feature = "neural")]
mod train;
mod view;

use anyhow::Result;

use crate::args::Command;

/// How to talk to the user.
#[derive(Debug)]
pub(crate) struct Ui {
    /// Print only errors.
    pub(crate) quiet: bool,
}

impl Ui {
    /// A warning on stderr, unless quiet.
    pub(crate) fn warn(&self, message: &str) {
        if !self.quiet {
            eprintln!("warning: {message}");
        }
    }

    /// A progress or result line on stderr, unless quiet (stdout is kept for data).
    pub(crate) fn note(&self, message: &str) {
        if !self.quiet {
            eprintln!("{message}");
        }
    }
}

/// Runs one subcommand.
pub(crate) fn run(command: Command, ui: &Ui) -> Result<()> {
    match command {
        Command::Info(args) => info::run(&args, ui),
        Command::Demo(args) => demo::run(&args, ui),
        Command::Fit(args) => fit::run(&args, ui),
        Command::Analyze(args) => analyze::run(&args, ui),
        Command::Codebook(args) => analyze::codebook(&args, ui),
        Command::Eval(args) => eval::run(&args, ui),
        Command::Render(args) => render::run(&args, ui),
        Command::Compare(args) => compare::run(&args, ui),
        Command::View(args) => view::run(&args, ui),
        #[cfg(feature = "neural")]
        Command::Train(args) => train::run(&args, ui),
        #[cfg(feature = "neural")]
        Command::BenchModels(args) => bench_models::run(&args, ui),
    }
}
