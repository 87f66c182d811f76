//! `aerodeck benchmark (iabse-11a | iabse-11c) [--set …] [--json] [--no-time-domain]
//! [--target-error E | --record S] [--nonlinear]`

use super::progress::Progress;
use super::{CaseArgs, CliError};
use crate::analysis::benchmark::step_11c::{self, TimeDomainInput, RESPONSE_SPEEDS};
use crate::analysis::benchmark::{self, Record, Settings, WindSource};
use crate::config::Config;
use crate::wind::{Wind, WindError, WindField};
use clap::Args;

#[derive(Args, Debug)]
pub struct BenchmarkArgs {
    /// Benchmark name: `iabse-11a` or `iabse-11c`.
    pub name: String,
    /// Override a config key of the benchmark case (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Print JSON instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Frequency domain only.
    #[arg(long)]
    pub no_time_domain: bool,
    /// Target relative standard error of the time-domain σ [-]: sets the record length
    /// (default 0.02 for iabse-11a; iabse-11c runs a fixed record, see --record).
    #[arg(long, value_name = "E", conflicts_with = "record")]
    pub target_error: Option<f64>,
    /// iabse-11c: time-domain record per speed after the transient [s] (default 60000).
    #[arg(long, value_name = "S")]
    pub record: Option<f64>,
    /// Also run the nonlinear section in the same wind (the time domain of the benchmark is
    /// the section linearised about the mean wind, as linear buffeting theory defines it).
    #[arg(long, conflicts_with = "no_time_domain")]
    pub nonlinear: bool,
}

/// Default target error of the 11a time domain [-].
const TARGET_ERROR_11A: f64 = 0.02;

fn check_target_error(e: f64) -> Result<f64, CliError> {
    if e > 0.0 && e < 1.0 {
        Ok(e)
    } else {
        Err(CliError::BadInput(format!(
            "--target-error {e} must be in (0, 1)"
        )))
    }
}

fn crate_wind(cfg: &Config, duration: f64) -> Result<Box<dyn WindField>, WindError> {
    Ok(Box::new(Wind::from_config(
        &cfg.wind, duration, cfg.run.dt,
    )?))
}

fn cell(v: Option<f64>, scale: f64, prec: usize) -> String {
    v.map(|x| format!("{:.prec$}", x * scale))
        .unwrap_or_else(|| "-".into())
}

/// The 11c time-domain record from `--target-error` / `--record`.
fn record_11c(a: &BenchmarkArgs) -> Result<Record, CliError> {
    match (a.target_error, a.record) {
        (Some(e), _) => Ok(Record::TargetError {
            error: check_target_error(e)?,
            max_duration: step_11c::RECORD,
        }),
        (None, Some(t)) if t.is_finite() && t > 0.0 => Ok(Record::Duration(t)),
        (None, Some(t)) => Err(CliError::BadInput(format!(
            "--record {t}: the record must be a number of seconds > 0"
        ))),
        (None, None) => Ok(Record::Duration(step_11c::RECORD)),
    }
}

fn run_11c(a: &BenchmarkArgs, quiet: bool) -> Result<(), CliError> {
    let cfg = CaseArgs {
        case: Some("iabse-11c".into()),
        config: None,
        sets: a.sets.clone(),
    }
    .load()?;
    const PER_MILLE: u64 = 1000;
    let bar = Progress::new(
        quiet,
        PER_MILLE,
        "{msg} [{bar:40}] {percent}% eta {eta}",
        "iabse-11c time domain".into(),
    );
    let progress = |f: f64| bar.update((f * PER_MILLE as f64) as u64, PER_MILLE);
    let td = if a.no_time_domain {
        None
    } else {
        Some(TimeDomainInput {
            wind: &crate_wind,
            record: record_11c(a)?,
            progress: &progress,
            nonlinear: a.nonlinear,
        })
    };
    let b = step_11c::run(&cfg, &RESPONSE_SPEEDS, td);
    bar.finish();
    let b = b?;
    if a.json {
        let mut json = serde_json::to_value(&b).expect("JSON of numbers");
        json["units"] = serde_json::json!({
            "flutter_speed": "m/s", "flutter_frequency": "Hz", "rm_flutter_speed": "m/s", "V": "m/s",
            "frequency": "Hz", "damping_ratio": "- (ratio)", "std_y_*": "m", "std_z_*": "m",
            "std_theta_half_b_*": "m", "td_standard_error_*": "- (relative, one standard error)",
            "td_duration": "s", "td_transient": "s", "td_wall_time": "s"
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of numbers")
        );
        return Ok(());
    }
    print_11c(&b);
    Ok(())
}

fn print_11c(b: &step_11c::Benchmark) {
    println!(
        "IABSE TG3.1 step 11c: flutter speed {:.2} m/s, flutter frequency {:.4} Hz",
        b.flutter_speed, b.flutter_frequency
    );
    if let Some(v) = b.rm_flutter_speed {
        println!("RM section (time domain): flutter speed {v:.2} m/s");
    }
    println!("{:>7} {:>10} {:>9}", "V [m/s]", "f_θ [Hz]", "ξ_θ [%]");
    for r in &b.torsion {
        println!(
            "{:>7.1} {:>10.4} {:>9.3}",
            r.v,
            r.frequency,
            100.0 * r.damping_ratio
        );
    }
    println!("σ [m]: TD ± one standard error (RM section linearised about the mean wind), FD model (its frequency domain), FD derivatives");
    println!(
        "{:>7} {:>8} {:>17} {:>9} {:>9} {:>17} {:>9} {:>9} {:>17} {:>9} {:>9}  status",
        "V [m/s]",
        "T [s]",
        "σy TD",
        "σy FDm",
        "σy FD",
        "σz TD",
        "σz FDm",
        "σz FD",
        "σθB/2 TD",
        "σθB/2 FDm",
        "σθB/2 FD",
    );
    let td = |x: Option<f64>, e: Option<f64>| match (x, e) {
        (Some(x), Some(e)) => format!("{x:.4} ± {:.4}", x * e),
        _ => "-".into(),
    };
    for r in &b.response {
        println!(
            "{:>7.1} {:>8} {:>17} {:>9} {:>9.4} {:>17} {:>9} {:>9.4} {:>17} {:>9} {:>9.4}  {}",
            r.v,
            cell(r.td_duration, 1.0, 0),
            td(r.std_y_td, r.td_standard_error_y),
            cell(r.std_y_fd_model, 1.0, 4),
            r.std_y_fd,
            td(r.std_z_td, r.td_standard_error_z),
            cell(r.std_z_fd_model, 1.0, 4),
            r.std_z_fd,
            td(r.std_theta_half_b_td, r.td_standard_error_theta),
            cell(r.std_theta_half_b_fd_model, 1.0, 4),
            r.std_theta_half_b_fd,
            r.status
        );
    }
    if b.response.iter().any(|r| r.std_y_td_nonlinear.is_some()) {
        println!("nonlinear section, same wind: σ [m] and its excess over the linearised TD [%]");
        println!(
            "{:>7} {:>18} {:>18} {:>18}",
            "V [m/s]", "σy NL", "σz NL", "σθB/2 NL"
        );
        for r in &b.response {
            println!(
                "{:>7.1} {:>18} {:>18} {:>18}",
                r.v,
                excess(r.std_y_td_nonlinear, r.std_y_td),
                excess(r.std_z_td_nonlinear, r.std_z_td),
                excess(r.std_theta_half_b_td_nonlinear, r.std_theta_half_b_td)
            );
        }
    }
    for n in &b.notes {
        println!("note: {n}");
    }
}

/// `σ_nl (+x.x %)` over the linear σ, or `-`.
fn excess(nonlinear: Option<f64>, linear: Option<f64>) -> String {
    match (nonlinear, linear) {
        (Some(n), Some(l)) => format!("{n:.4} ({:+.1} %)", 100.0 * (n / l - 1.0)),
        _ => "-".into(),
    }
}

pub fn run(a: &BenchmarkArgs, quiet: bool) -> Result<(), CliError> {
    match a.name.as_str() {
        "iabse-11a" => {}
        "iabse-11c" => return run_11c(a, quiet),
        _ => {
            return Err(CliError::BadInput(format!(
                "unknown benchmark `{}` (available: iabse-11a, iabse-11c)",
                a.name
            )))
        }
    }
    if a.record.is_some() {
        return Err(CliError::BadInput(
            "--record is an iabse-11c option (iabse-11a sizes its records by --target-error)"
                .into(),
        ));
    }
    let target_error = check_target_error(a.target_error.unwrap_or(TARGET_ERROR_11A))?;
    let cfg = CaseArgs {
        case: Some("iabse-11a".into()),
        config: None,
        sets: a.sets.clone(),
    }
    .load()?;
    let settings = Settings {
        target_error,
        nonlinear: a.nonlinear,
        ..Settings::default()
    };
    let source: WindSource = &crate_wind;
    let b = benchmark::run(
        &cfg,
        &settings,
        if a.no_time_domain { None } else { Some(source) },
    )?;
    if a.json {
        let mut json = serde_json::to_value(&b).expect("JSON of numbers");
        json["units"] = serde_json::json!({
            "flutter_speed": "m/s", "flutter_frequency": "Hz", "V": "m/s", "f_*": "Hz", "zeta_*": "- (ratio)",
            "std_z_*": "m", "std_theta_half_b_*": "m", "td_standard_error_*": "- (relative, one standard error)", "td_duration": "s"
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of numbers")
        );
        return Ok(());
    }
    println!(
        "IABSE TG3.1 step 11a: flutter speed {:.2} m/s, flutter frequency {:.4} Hz ({} mode)",
        b.flutter_speed,
        b.flutter_frequency,
        b.flutter_mode.name()
    );
    println!(
        "{:>7} {:>10} {:>9} {:>10} {:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11}  status",
        "V [m/s]",
        "f_z [Hz]",
        "ξ_z [%]",
        "f_θ [Hz]",
        "ξ_θ [%]",
        "σz TD [m]",
        "σz FD [m]",
        "σθB/2 TD[m]",
        "σθB/2 FD[m]",
        "ε_z TD [%]",
        "ε_θ TD [%]"
    );
    println!(
        "TD: the section linearised about the mean wind; FD: quasi-steady buffeting × Davenport"
    );
    for r in &b.rows {
        println!(
            "{:>7.1} {:>10} {:>9} {:>10} {:>9} {:>11} {:>11} {:>11} {:>11} {:>11} {:>11}  {}",
            r.v,
            cell(r.f_heave, 1.0, 4),
            cell(r.zeta_heave, 100.0, 2),
            cell(r.f_torsion, 1.0, 4),
            cell(r.zeta_torsion, 100.0, 2),
            cell(r.std_z_td, 1.0, 4),
            cell(r.std_z_fd, 1.0, 4),
            cell(r.std_theta_half_b_td, 1.0, 4),
            cell(r.std_theta_half_b_fd, 1.0, 4),
            cell(r.td_standard_error_z, 100.0, 2),
            cell(r.td_standard_error_theta, 100.0, 2),
            r.status
        );
    }
    if b.rows.iter().any(|r| r.std_z_td_nonlinear.is_some()) {
        println!("nonlinear section, same wind: σ [m] and its excess over the linearised TD [%]");
        println!("{:>7} {:>18} {:>18}", "V [m/s]", "σz NL", "σθB/2 NL");
        for r in &b.rows {
            println!(
                "{:>7.1} {:>18} {:>18}",
                r.v,
                excess(r.std_z_td_nonlinear, r.std_z_td),
                excess(r.std_theta_half_b_td_nonlinear, r.std_theta_half_b_td)
            );
        }
    }
    for n in &b.notes {
        println!("note: {n}");
    }
    Ok(())
}
