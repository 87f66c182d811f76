//! `aerodeck modal [--case|--config] [--set …] --speeds A:STEP:B [--out DIR]`
//!
//! Also maps the analysis errors to the command layer, for every analysis sub-command.

use super::progress::Progress;
use super::speeds::SpeedRange;
use super::{io_error, CaseArgs, CliError};
use crate::analysis::modal::{sweep_reporting, Dof};
use crate::analysis::AnalysisError;
use crate::report::plot;
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ModalArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Mean wind speeds A:STEP:B [m/s].
    #[arg(long, value_name = "A:STEP:B", allow_hyphen_values = true)]
    pub speeds: SpeedRange,
    /// Output folder (default: out/<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

impl From<AnalysisError> for CliError {
    fn from(e: AnalysisError) -> Self {
        match e {
            AnalysisError::Config(c) => c.into(),
            AnalysisError::Model(m) => m.into(),
            AnalysisError::Run(r) => r.into(),
            AnalysisError::BadInput(_) => CliError::BadInput(e.to_string()),
            other => CliError::Failed(other.to_string()),
        }
    }
}

pub fn run(a: &ModalArgs, quiet: bool) -> Result<(), CliError> {
    let speeds = &a.speeds.0;
    let cfg = a.case.load()?;
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&cfg.name));
    std::fs::create_dir_all(&out_dir).map_err(|e| io_error(&out_dir, e))?;
    let bar = Progress::new(
        quiet,
        speeds.len() as u64,
        "{msg} [{bar:40}] {pos}/{len} speeds, eta {eta}",
        format!("modal sweep of {}", cfg.name),
    );
    let swept = sweep_reporting(&cfg, speeds, &mut |k, n| bar.update(k as u64, n as u64));
    bar.finish();
    let s = swept?;
    let dofs: Vec<Dof> = s
        .points
        .first()
        .map(|p| p.modes.iter().map(|m| m.dof).collect())
        .unwrap_or_default();

    let mut csv = String::from("# units: V [m/s], static_angle [deg], f_* natural frequency |λ|/2π [Hz], fd_* damped frequency [Hz], zeta_* damping ratio [-]\nV,static_angle");
    for d in &dofs {
        let _ = write!(csv, ",f_{0},fd_{0},zeta_{0}", d.name());
    }
    csv.push('\n');
    for p in &s.points {
        let _ = write!(csv, "{},{:.6}", p.speed, p.static_angle.to_degrees());
        for d in &dofs {
            match p.modes.iter().find(|m| m.dof == *d) {
                Some(m) => {
                    let _ = write!(
                        csv,
                        ",{:.8e},{:.8e},{:.8e}",
                        m.frequency, m.damped_frequency, m.damping_ratio
                    );
                }
                None => csv.push_str(",,,"),
            }
        }
        csv.push('\n');
    }
    let csv_path = out_dir.join("modal.csv");
    std::fs::write(&csv_path, csv).map_err(|e| io_error(&csv_path, e))?;

    let json = serde_json::json!({
        "case": cfg.name,
        "units": {"speed": "m/s", "static_angle": "rad", "frequency": "Hz (|λ|/2π)", "damped_frequency": "Hz (|Im λ|/2π)",
                  "damping_ratio": "-", "participation": "- (energy share on y, z, θ)", "max_real_part": "1/s"},
        "points": s.points,
        "stopped": s.stopped.as_ref().map(|(v, why)| serde_json::json!({"speed": v, "reason": why})),
    });
    let json_path = out_dir.join("modal.json");
    std::fs::write(
        &json_path,
        serde_json::to_string_pretty(&json).expect("JSON of numbers"),
    )
    .map_err(|e| io_error(&json_path, e))?;

    let series = |d: Dof, pick: fn(&crate::analysis::Mode) -> f64| -> (Vec<f64>, Vec<f64>) {
        s.points
            .iter()
            .filter_map(|p| {
                p.modes
                    .iter()
                    .find(|m| m.dof == d)
                    .map(|m| (p.speed, pick(m)))
            })
            .unzip()
    };
    let freq: Vec<(Vec<f64>, Vec<f64>)> =
        dofs.iter().map(|&d| series(d, |m| m.frequency)).collect();
    let damp: Vec<(Vec<f64>, Vec<f64>)> = dofs
        .iter()
        .map(|&d| series(d, |m| 100.0 * m.damping_ratio))
        .collect();
    fn curves<'a>(dofs: &[Dof], data: &'a [(Vec<f64>, Vec<f64>)]) -> Vec<plot::Curve<'a>> {
        dofs.iter()
            .zip(data)
            .map(|(d, (x, y))| plot::Curve {
                label: d.name(),
                x,
                y,
            })
            .collect()
    }
    let png = out_dir.join("modal.png");
    plot::stacked(
        &png,
        &format!(
            "{}: modal frequency and damping vs mean wind speed",
            cfg.name
        ),
        "mean wind speed V [m/s]",
        &[
            plot::Panel {
                y_label: "natural frequency [Hz]",
                curves: curves(&dofs, &freq),
            },
            plot::Panel {
                y_label: "damping ratio [%]",
                curves: curves(&dofs, &damp),
            },
        ],
    )
    .map_err(|e| io_error(&png, e))?;

    println!(
        "{:>9} {:>12} {:>12} {:>12} {:>12}",
        "V [m/s]", "f_z [Hz]", "zeta_z [%]", "f_θ [Hz]", "zeta_θ [%]"
    );
    for p in &s.points {
        let cell = |d: Dof| {
            p.modes.iter().find(|m| m.dof == d).map(|m| {
                (
                    format!("{:.4}", m.frequency),
                    format!("{:.3}", 100.0 * m.damping_ratio),
                )
            })
        };
        let (fz, xz) = cell(Dof::Heave).unwrap_or(("-".into(), "-".into()));
        let (ft, xt) = cell(Dof::Torsion).unwrap_or(("-".into(), "-".into()));
        println!("{:>9.3} {fz:>12} {xz:>12} {ft:>12} {xt:>12}", p.speed);
    }
    if let Some((v, why)) = &s.stopped {
        eprintln!("aerodeck: warning: sweep stopped at V = {v} m/s: {why}");
    }
    println!(
        "wrote {}, {}, {}",
        csv_path.display(),
        json_path.display(),
        png.display()
    );
    Ok(())
}
