//! The `aerodeck` command. One file per sub-command; this file holds the argument types,
//! the shared config loading and the mapping of errors to exit codes
//! (0 ok, 1 run failure, 2 bad input, 3 the response diverged).

mod benchmark;
mod bridge;
mod cases;
mod diagnose;
mod equilibrium;
mod flutter;
mod identify;
mod modal;
mod progress;
mod simulate;
mod speeds;

use crate::config::{Config, ConfigError};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use thiserror::Error;

#[derive(Parser, Debug)]
#[command(
    name = "aerodeck",
    version,
    about = "Bridge-deck section in the wind: QSTC + rheological models, one-shot time integration"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// No progress bars (otherwise drawn to stderr when it is a terminal and a run is long).
    #[arg(long, short, global = true)]
    quiet: bool,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// List the built-in cases, or export them as editable TOML files.
    Cases(cases::CasesArgs),
    /// Simulate a case (default: bb3t-c1-test1-3) and write timeseries.csv, summary.json, response.png.
    Simulate(simulate::SimulateArgs),
    /// Print the static equilibrium as JSON.
    Equilibrium(CaseArgs),
    /// Identify the rheological-model parameters of the case's dataset.
    Identify(identify::IdentifyArgs),
    /// Modal frequencies and damping vs mean wind speed: modal.csv, modal.json, modal.png.
    Modal(modal::ModalArgs),
    /// Locate the flutter speed of the linearised model; prints JSON.
    Flutter(flutter::FlutterArgs),
    /// External benchmark (iabse-11a, iabse-11c): modal, buffeting and flutter table.
    Benchmark(benchmark::BenchmarkArgs),
    /// Find the effects a model misses against measured records; write report.json, report.md, model.toml, plots.
    Diagnose(diagnose::DiagnoseArgs),
    /// The IABSE 2a suspension bridge: multimode flutter, buffeting, coherent wind field.
    Bridge(bridge::BridgeArgs),
}

/// Which configuration to use: a built-in case or a file, plus `--set` overrides.
#[derive(Args, Debug, Clone, Default)]
pub struct CaseArgs {
    /// Built-in case name (see `aerodeck cases`).
    #[arg(long, conflicts_with = "config")]
    pub case: Option<String>,
    /// Configuration TOML file.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override a config key, e.g. `--set wind.mean_speed=0` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

impl CaseArgs {
    /// Load the configuration named by these arguments (default case when none).
    pub fn load(&self) -> Result<Config, CliError> {
        let cfg = match (&self.case, &self.config) {
            (_, Some(path)) => Config::from_file(path)?,
            (Some(name), None) => crate::cases::get(name)?,
            (None, None) => crate::cases::get(crate::cases::DEFAULT_CASE)?,
        };
        Ok(cfg.with_overrides(&self.sets)?)
    }
}

/// Errors of the command layer, each with its exit code.
#[derive(Debug, Error)]
pub enum CliError {
    #[error("{0}")]
    BadInput(String),
    #[error("{0}")]
    Failed(String),
    #[error("{0}")]
    Diverged(String),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Failed(_) => 1,
            CliError::BadInput(_) => 2,
            CliError::Diverged(_) => 3,
        }
    }
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        CliError::BadInput(e.to_string())
    }
}

impl From<crate::run::RunError> for CliError {
    fn from(e: crate::run::RunError) -> Self {
        use crate::run::RunError;
        use crate::section::ModelError;
        match e {
            RunError::Model(ModelError::Equilibrium(eq)) => CliError::Failed(eq.to_string()),
            other => CliError::BadInput(other.to_string()),
        }
    }
}

impl From<crate::section::ModelError> for CliError {
    fn from(e: crate::section::ModelError) -> Self {
        crate::run::RunError::Model(e).into()
    }
}

pub(crate) fn io_error(path: &std::path::Path, e: impl std::fmt::Display) -> CliError {
    CliError::Failed(format!("cannot write {}: {e}", path.display()))
}

/// Run the command line; returns the process exit code.
pub fn main() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        None => simulate::run(&simulate::SimulateArgs::default(), cli.quiet),
        Some(Command::Cases(a)) => cases::run(&a),
        Some(Command::Simulate(a)) => simulate::run(&a, cli.quiet),
        Some(Command::Equilibrium(a)) => equilibrium::run(&a),
        Some(Command::Identify(a)) => identify::run(&a, cli.quiet),
        Some(Command::Modal(a)) => modal::run(&a, cli.quiet),
        Some(Command::Flutter(a)) => flutter::run(&a, cli.quiet),
        Some(Command::Benchmark(a)) => benchmark::run(&a, cli.quiet),
        Some(Command::Diagnose(a)) => diagnose::run(&a),
        Some(Command::Bridge(a)) => bridge::run(&a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("aerodeck: error: {e}");
            e.exit_code()
        }
    }
}
