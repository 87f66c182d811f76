//! `aerodeck diagnose --measured FILE.csv [--measured FILE2.csv]… (--case NAME | --config FILE) [--set k=v]… --out DIR`

use super::{CaseArgs, CliError};
use crate::diagnose::{diagnose, write_outputs, DiagnoseError, MeasuredRecord, Options};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
#[command(
    after_help = "Verdicts: `no-missing-effect` when the held-out gap is within the noise floor (report.json `noise_floor_percent`), `effects-found` when added effects bring it there, `unexplained` when no candidate closes a gap above it, `inconclusive` when none closes it and the floor itself is too uncertain to call the gap noise (the notes say why, e.g. a record too short). What a record needs, each effect and its signature, how the floor is found and how to read report.md and the plots: docs/diagnose.md"
)]
pub struct DiagnoseArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Measured record `time,u,w[,V],<response channels>` (repeatable: one file per wind speed).
    #[arg(long, value_name = "FILE.csv", required = true)]
    pub measured: Vec<PathBuf>,
    /// Output folder for report.json, report.md, model.toml and the plots.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seed of the surrogates.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

impl From<DiagnoseError> for CliError {
    fn from(e: DiagnoseError) -> Self {
        if e.is_bad_input() {
            CliError::BadInput(e.to_string())
        } else {
            CliError::Failed(e.to_string())
        }
    }
}

pub fn run(a: &DiagnoseArgs) -> Result<(), CliError> {
    let cfg = a.case.load()?;
    let records = a
        .measured
        .iter()
        .map(|p| MeasuredRecord::from_csv(p, cfg.wind.mean_speed))
        .collect::<Result<Vec<_>, _>>()?;
    let report = diagnose(
        &cfg,
        &records,
        &Options {
            seed: a.seed,
            ..Options::default()
        },
    )?;
    let files = write_outputs(&report, &records, &a.measured, &a.out)?;
    let before = if report.given_model_diverges.is_empty() {
        format!("{:.2} %", report.gap_before.overall_gap_percent)
    } else {
        "diverges".to_string()
    };
    println!(
        "verdict: {}; held-out gap {before} → {:.2} % (noise floor {:.2} %); effects: [{}]",
        report.verdict.as_str(),
        report.gap_after.overall_gap_percent,
        report.noise_floor_percent,
        report
            .missing_effects
            .iter()
            .map(|e| e.name)
            .collect::<Vec<_>>()
            .join(", ")
    );
    for n in &report.notes {
        eprintln!("aerodeck: note: {n}");
    }
    println!(
        "wrote {}",
        files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}
