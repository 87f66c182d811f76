//! `aerodeck identify [--case|--config] [--out FILE]`: fit the RM elements of the dataset's
//! difference transfer functions; write the parameter file, a table of fit errors and plots
//! of measured vs fitted real and imaginary parts against V*.

use super::progress::Progress;
use super::{io_error, CaseArgs, CliError};
use crate::report::plot::{self, Curve, Panel};
use crate::rheology::from_dataset::identify_dataset;
use crate::rheology::identify::{FitOptions, TermFit, TermTargets};
use clap::Args;
use nalgebra::Complex;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct IdentifyArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Parameter file to write (TOML; reference it with `aero.rm.parameters`).
    #[arg(long, value_name = "FILE", default_value = "rm-parameters.toml")]
    out: PathBuf,
    /// Error target of the normalised eq. 4-34 error [-].
    #[arg(long, default_value_t = 0.02)]
    error_target: f64,
    /// Most states per term the structure search may use (its angles share them: the poles are shared).
    #[arg(long, default_value_t = FitOptions::default().max_states)]
    max_states: usize,
}

pub fn run(a: &IdentifyArgs, quiet: bool) -> Result<(), CliError> {
    let cfg = a.case.load()?;
    let ds =
        crate::dataset::load(&cfg.aero.dataset).map_err(|e| CliError::BadInput(e.to_string()))?;
    let options = FitOptions {
        error_target: a.error_target,
        max_states: a.max_states,
        ..FitOptions::default()
    };
    let bar = Progress::new(
        quiet,
        1,
        "{msg} [{bar:40}] {pos}/{len} terms, eta {eta}",
        format!("identifying {}", ds.name),
    );
    let mut done = |k: usize, n: usize| bar.update(k as u64, n as u64);
    let identified = identify_dataset(&ds, &options, &mut done);
    bar.finish();
    let (params, terms, fits) = identified.map_err(|e| CliError::Failed(e.to_string()))?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    }
    params
        .save(&a.out)
        .map_err(|e| CliError::Failed(format!("{}: {e}", a.out.display())))?;

    let stem = a.out.with_extension("");
    let table = PathBuf::from(format!("{}-errors.csv", stem.display()));
    let mut csv = String::from("# normalised eq. 4-34 error [-] (mean |fit − difference| / mean |QSTC + difference|)\nforce,input,angle_deg,orders,error,high_vstar_residual\n");
    println!(
        "{:<8} {:<6} {:>9} {:<12} {:>9} {:>14}",
        "force", "input", "angle[°]", "elements", "error[%]", "resid@V*max[%]"
    );
    for (t, f) in terms.iter().zip(&fits) {
        let orders: Vec<String> = f.orders.iter().map(|o| format!("{o:?}")).collect();
        for af in &f.angles {
            let o = if orders.is_empty() {
                "none".to_string()
            } else {
                orders.join("+")
            };
            println!(
                "{:<8} {:<6} {:>9.2} {:<12} {:>9.3} {:>14.3}",
                format!("{:?}", t.force),
                format!("{:?}", t.input),
                af.angle_deg,
                o,
                100.0 * af.error,
                100.0 * af.high_vstar_residual
            );
            csv.push_str(&format!(
                "{:?},{:?},{},{},{:.6e},{:.6e}\n",
                t.force, t.input, af.angle_deg, o, af.error, af.high_vstar_residual
            ));
        }
    }
    std::fs::write(&table, csv).map_err(|e| io_error(&table, e))?;
    let plots = PathBuf::from(format!("{}-fits", stem.display()));
    std::fs::create_dir_all(&plots).map_err(|e| io_error(&plots, e))?;
    for (t, f) in terms.iter().zip(&fits) {
        let path = plots.join(format!("{:?}-{:?}.png", t.force, t.input).to_lowercase());
        fit_plot(&path, t, f).map_err(|e| io_error(&path, e))?;
    }
    let worst = fits.iter().map(TermFit::max_error).fold(0.0, f64::max);
    println!(
        "wrote {} ({} terms with elements), {}, plots in {}; worst error {:.2} %",
        a.out.display(),
        params.terms.len(),
        table.display(),
        plots.display(),
        100.0 * worst
    );
    Ok(())
}

/// One curve of the fit plot: label, V* [-], real and imaginary part [-].
type FitCurve = (String, Vec<f64>, Vec<f64>, Vec<f64>);

fn fit_plot(path: &Path, t: &TermTargets, f: &TermFit) -> Result<(), String> {
    let mut series: Vec<FitCurve> = Vec::new();
    for (target, af) in t.targets.iter().zip(&f.angles) {
        let fitted: Vec<Complex<f64>> = target
            .vstar
            .iter()
            .map(|v| {
                af.elements
                    .iter()
                    .map(|e| e.transfer(std::f64::consts::TAU / v))
                    .sum()
            })
            .collect();
        let re = |c: &[Complex<f64>]| c.iter().map(|z| z.re).collect::<Vec<f64>>();
        let im = |c: &[Complex<f64>]| c.iter().map(|z| z.im).collect::<Vec<f64>>();
        series.push((
            format!("{}°", af.angle_deg),
            target.vstar.clone(),
            re(&target.difference),
            re(&fitted),
        ));
        series.push((
            format!("{}° Im", af.angle_deg),
            target.vstar.clone(),
            im(&target.difference),
            im(&fitted),
        ));
    }
    let labels: Vec<(String, String)> = series
        .iter()
        .map(|s| (format!("measured {}", s.0), format!("fitted {}", s.0)))
        .collect();
    let panels: Vec<Panel> = series
        .iter()
        .zip(&labels)
        .map(|(s, l)| Panel {
            y_label: if s.0.ends_with("Im") {
                "Im difference [-]"
            } else {
                "Re difference [-]"
            },
            curves: vec![
                Curve {
                    label: &l.0,
                    x: &s.1,
                    y: &s.2,
                },
                Curve {
                    label: &l.1,
                    x: &s.1,
                    y: &s.3,
                },
            ],
        })
        .collect();
    plot::stacked(
        path,
        &format!("{:?}/{:?}: difference transfer function", t.force, t.input),
        "V* [-]",
        &panels,
    )
}
