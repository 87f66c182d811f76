//! `aerodeck flutter [--case|--config] [--set …] [--speeds A:STEP:B] [--tolerance M/S]`

use super::progress::Progress;
use super::speeds::SpeedRange;
use super::{CaseArgs, CliError};
use crate::analysis::flutter;
use clap::Args;

#[derive(Args, Debug)]
pub struct FlutterArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Scanned mean wind speeds A:STEP:B [m/s] (default: 0.1 m/s up to V* = 40 on the
    /// highest still-air frequency, in 400 steps). Every eigenvalue is watched.
    #[arg(long, value_name = "A:STEP:B", allow_hyphen_values = true)]
    pub speeds: Option<SpeedRange>,
    /// Bisection tolerance on the flutter speed [m/s].
    #[arg(long, value_name = "M/S", default_value_t = 0.01)]
    pub tolerance: f64,
}

pub fn run(a: &FlutterArgs, quiet: bool) -> Result<(), CliError> {
    let cfg = a.case.load()?;
    let restrained = cfg.structure.restrained;
    if restrained.z && restrained.theta {
        return Err(CliError::BadInput(
            "flutter needs z or θ free: with structure.restrained.z and \
             structure.restrained.theta both true no mode can flutter (set one of them to false)"
                .into(),
        ));
    }
    let speeds = match &a.speeds {
        Some(s) => s.0.clone(),
        None => flutter::default_speeds(&cfg)?,
    };
    let bar = Progress::new(
        quiet,
        speeds.len() as u64,
        "{msg} [{bar:40}] {pos}/{len} speeds, eta {eta}",
        format!("flutter of {}", cfg.name),
    );
    let found = flutter::find_reporting(&cfg, &speeds, a.tolerance, &mut |k, n| {
        bar.update(k as u64, n as u64)
    });
    bar.finish();
    let f = found?;
    let json = serde_json::json!({
        "case": cfg.name,
        "flutter_speed": f.flutter_speed,
        "flutter_frequency": f.flutter_frequency,
        "mode": f.mode,
        "bracket": [f.bracket.0, f.bracket.1],
        "unstable_intervals": f.intervals,
        "units": {"flutter_speed": "m/s", "flutter_frequency": "Hz", "bracket": "m/s",
                  "onset": "m/s", "end": "m/s (null: unstable to the top of the scan)",
                  "real_part": "1/s", "imag_part": "1/s", "frequency": "Hz",
                  "participation": "- (eigenvector energy share on y, z, θ)"},
    });
    for i in &f.intervals {
        eprintln!(
            "unstable from {:.3} m/s to {}: {:.4} Hz, Re λ {:+.4} 1/s at the onset, {} (participation y/z/θ {:.2}/{:.2}/{:.2})",
            i.onset,
            i.end.map_or("the top of the scan".to_string(), |e| format!("{e:.3} m/s")),
            i.eigenvalue.frequency,
            i.eigenvalue.real_part,
            i.eigenvalue.label.name(),
            i.eigenvalue.participation[0],
            i.eigenvalue.participation[1],
            i.eigenvalue.participation[2],
        );
    }
    println!(
        "{}",
        serde_json::to_string_pretty(&json).expect("JSON of numbers")
    );
    Ok(())
}
