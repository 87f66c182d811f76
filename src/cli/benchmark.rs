//! `aerodeck benchmark (iabse-11a | iabse-11c) [--set …] [--json] [--no-time-domain]
//! [--target-error E]`

use super::{CaseArgs, CliError};
use crate::analysis::benchmark::{self, Settings, WindSource};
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
    /// Target relative standard error of the time-domain σ [-] (sets the record length).
    #[arg(long, value_name = "E", default_value_t = 0.02)]
    pub target_error: f64,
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

fn run_11c(a: &BenchmarkArgs) -> Result<(), CliError> {
    let cfg = CaseArgs {
        case: Some("iabse-11c".into()),
        config: None,
        sets: a.sets.clone(),
    }
    .load()?;
    let b = benchmark::step_11c::run(&cfg)?;
    if a.json {
        let mut json = serde_json::to_value(&b).expect("JSON of numbers");
        json["units"] = serde_json::json!({
            "flutter_speed": "m/s", "flutter_frequency": "Hz", "V": "m/s", "frequency": "Hz",
            "damping_ratio": "- (ratio)", "std_y_fd": "m", "std_z_fd": "m", "std_theta_half_b_fd": "m"
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of numbers")
        );
        return Ok(());
    }
    println!(
        "IABSE TG3.1 step 11c: flutter speed {:.2} m/s, flutter frequency {:.4} Hz",
        b.flutter_speed, b.flutter_frequency
    );
    println!("{:>7} {:>10} {:>9}", "V [m/s]", "f_θ [Hz]", "ξ_θ [%]");
    for r in &b.torsion {
        println!(
            "{:>7.1} {:>10.4} {:>9.3}",
            r.v,
            r.frequency,
            100.0 * r.damping_ratio
        );
    }
    println!(
        "{:>7} {:>11} {:>11} {:>11}",
        "V [m/s]", "σy FD [m]", "σz FD [m]", "σθB/2 FD[m]"
    );
    for r in &b.response {
        println!(
            "{:>7.1} {:>11.4} {:>11.4} {:>11.4}",
            r.v, r.std_y_fd, r.std_z_fd, r.std_theta_half_b_fd
        );
    }
    for n in &b.notes {
        println!("note: {n}");
    }
    Ok(())
}

pub fn run(a: &BenchmarkArgs) -> Result<(), CliError> {
    match a.name.as_str() {
        "iabse-11a" => {}
        "iabse-11c" => return run_11c(a),
        _ => {
            return Err(CliError::BadInput(format!(
                "unknown benchmark `{}` (available: iabse-11a, iabse-11c)",
                a.name
            )))
        }
    }
    if !(a.target_error > 0.0 && a.target_error < 1.0) {
        return Err(CliError::BadInput(format!(
            "--target-error {} must be in (0, 1)",
            a.target_error
        )));
    }
    let cfg = CaseArgs {
        case: Some("iabse-11a".into()),
        config: None,
        sets: a.sets.clone(),
    }
    .load()?;
    let settings = Settings {
        target_error: a.target_error,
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
    for n in &b.notes {
        println!("note: {n}");
    }
    Ok(())
}
