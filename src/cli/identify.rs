//! `aerodeck identify [--case|--config] [--out FILE]`: fit the RM elements of the dataset's
//! difference transfer functions; write the parameter file, a table of fit errors and plots
//! of measured vs fitted real and imaginary parts against V*.

use super::progress::Progress;
use super::{io_error, CaseArgs, CliError};
use crate::analysis::rm_check::{self, RmCheck};
use crate::report::plot::{self, Curve, Panel};
use crate::rheology::from_dataset::identify_dataset;
use crate::rheology::identify::{FitOptions, TermFit, TermTargets, POLE_BAND_FACTOR, ZETA_MIN};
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
    /// Fit the motion terms without holding them to the tables at the p-k flutter V* of the
    /// case's structure.
    #[arg(long)]
    no_flutter_anchor: bool,
}

/// The p-k flutter V* [-] of the case's structure on the tables (the anchor of the motion
/// terms), None with `--no-flutter-anchor` or when p-k finds no flutter in the scan.
fn flutter_anchor(a: &IdentifyArgs, cfg: &crate::config::Config) -> Result<Option<f64>, CliError> {
    if a.no_flutter_anchor {
        return Ok(None);
    }
    let speeds = crate::analysis::flutter::default_speeds(&rm_check::qstc_only(cfg)?)?;
    let reference = rm_check::reference_flutter(cfg, &speeds)?;
    if let Some(f) = &reference {
        println!(
            "anchoring the motion terms at the p-k flutter of `{}`: {:.2} m/s, {:.3} Hz, V* = {:.3}",
            cfg.name, f.speed, f.frequency, f.vstar
        );
    }
    Ok(reference.map(|f| f.vstar))
}

/// State budgets tried in turn when the assembled section fails the stability check
/// (fewer states: fewer, better-determined poles).
fn state_budgets(max_states: usize) -> Vec<usize> {
    let mut b = vec![max_states];
    b.extend([6, 4].into_iter().filter(|&n| n < max_states));
    b
}

pub fn run(a: &IdentifyArgs, quiet: bool) -> Result<(), CliError> {
    let cfg = a.case.load()?;
    let ds =
        crate::dataset::load(&cfg.aero.dataset).map_err(|e| CliError::BadInput(e.to_string()))?;
    if !(a.error_target > 0.0 && a.error_target.is_finite()) {
        return Err(CliError::BadInput(format!(
            "--error-target {} must be a positive number",
            a.error_target
        )));
    }
    let anchor_vstar = flutter_anchor(a, &cfg)?;
    let mut failures = Vec::new();
    for max_states in state_budgets(a.max_states) {
        let options = FitOptions {
            error_target: a.error_target,
            max_states,
            anchor_vstar,
            ..FitOptions::default()
        };
        let (terms, fits) = identify_and_write(a, &ds, &options, quiet)?;
        let mut checked = cfg.clone();
        checked.aero.rm.parameters = Some(a.out.clone());
        let check = rm_check::check(&checked)?;
        write_report(a, &terms, &fits, &options, &check)?;
        if check.passed() {
            return Ok(());
        }
        let why: Vec<String> = check
            .spurious
            .iter()
            .map(|i| {
                format!(
                    "unstable from {:.2} m/s ({:.3} Hz, Re λ {:+.3} 1/s, {})",
                    i.onset,
                    i.eigenvalue.frequency,
                    i.eigenvalue.real_part,
                    i.eigenvalue.label.name()
                )
            })
            .collect();
        eprintln!(
            "aerodeck: warning: with at most {max_states} states per term the section is {} below {:.2} m/s where the QSTC section is stable; re-fitting with fewer states",
            why.join(", "),
            check.reference_flutter_speed.map_or(f64::INFINITY, |v| rm_check::SPURIOUS_BELOW * v)
        );
        failures.push(format!("{max_states} states: {}", why.join(", ")));
    }
    let rejected = a.out.with_extension("rejected.toml");
    std::fs::rename(&a.out, &rejected).map_err(|e| io_error(&rejected, e))?;
    Err(CliError::Failed(format!(
        "the identified RMs make the assembled section of `{}` unstable below its flutter speed ({}); parameters moved to {} and not used",
        cfg.name,
        failures.join("; "),
        rejected.display()
    )))
}

/// Identify with `options`, write the parameter file, return the targets and fits.
fn identify_and_write(
    a: &IdentifyArgs,
    ds: &crate::dataset::Dataset,
    options: &FitOptions,
    quiet: bool,
) -> Result<(Vec<TermTargets>, Vec<TermFit>), CliError> {
    let bar = Progress::new(
        quiet,
        1,
        "{msg} [{bar:40}] {pos}/{len} terms, eta {eta}",
        format!("identifying {}", ds.name),
    );
    let mut done = |k: usize, n: usize| bar.update(k as u64, n as u64);
    let identified = identify_dataset(ds, options, &mut done);
    bar.finish();
    let (params, terms, fits) = identified.map_err(|e| CliError::Failed(e.to_string()))?;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    }
    params
        .save(&a.out)
        .map_err(|e| CliError::Failed(format!("{}: {e}", a.out.display())))?;
    Ok((terms, fits))
}

/// Bit of [`quality`]: a term misses the error target inside the data.
pub const QUALITY_MISSES_TARGET: u32 = 1;
/// Bit of [`quality`]: a direct term adds more negative damping below the first measured V*
/// than a tenth of the target.
pub const QUALITY_NEGATIVE_DAMPING_OUTSIDE: u32 = 2;
/// Bit of [`quality`]: the assembled section fails the stability check.
pub const QUALITY_UNSTABLE_SECTION: u32 = 4;

/// 0 for a fit that meets every requirement, else the bits of what it misses.
pub fn quality(fits: &[TermFit], options: &FitOptions, check: &RmCheck) -> u32 {
    let mut q = 0;
    if fits.iter().any(|f| f.max_error() > options.error_target) {
        q |= QUALITY_MISSES_TARGET;
    }
    if fits
        .iter()
        .any(|f| f.max_low_vstar_shortfall() > 0.1 * options.error_target)
    {
        q |= QUALITY_NEGATIVE_DAMPING_OUTSIDE;
    }
    if !check.passed() {
        q |= QUALITY_UNSTABLE_SECTION;
    }
    q
}

/// The fit report: error table (CSV), plots, `<out>-report.json` (error inside the data,
/// behaviour outside it, the section check, `quality`), warnings.
fn write_report(
    a: &IdentifyArgs,
    terms: &[TermTargets],
    fits: &[TermFit],
    options: &FitOptions,
    check: &RmCheck,
) -> Result<(), CliError> {
    let params_terms = fits.iter().filter(|f| !f.orders.is_empty()).count();
    let stem = a.out.with_extension("");
    let table = PathBuf::from(format!("{}-errors.csv", stem.display()));
    let mut csv = String::from("# normalised eq. 4-34 error [-] (mean |fit − difference| / mean |QSTC + difference|); low_vstar_damping_shortfall [-]: negative damping added below the first measured V*, same normalisation; anchor_residual [-]: residual at the p-k flutter V* anchor, same normalisation\nforce,input,angle_deg,orders,error,high_vstar_residual,low_vstar_damping_shortfall,anchor_residual\n");
    println!(
        "{:<8} {:<6} {:>9} {:<12} {:>9} {:>14} {:>14} {:>14}",
        "force",
        "input",
        "angle[°]",
        "elements",
        "error[%]",
        "resid@V*max[%]",
        "-damp@V*<min[%]",
        "resid@anchor[%]"
    );
    for (t, f) in terms.iter().zip(fits) {
        let orders: Vec<String> = f.orders.iter().map(|o| format!("{o:?}")).collect();
        for af in &f.angles {
            let o = if orders.is_empty() {
                "none".to_string()
            } else {
                orders.join("+")
            };
            println!(
                "{:<8} {:<6} {:>9.2} {:<12} {:>9.3} {:>14.3} {:>14.3} {:>14.3}",
                format!("{:?}", t.force),
                format!("{:?}", t.input),
                af.angle_deg,
                o,
                100.0 * af.error,
                100.0 * af.high_vstar_residual,
                100.0 * af.low_vstar_damping_shortfall,
                100.0 * af.anchor_residual
            );
            csv.push_str(&format!(
                "{:?},{:?},{},{},{:.6e},{:.6e},{:.6e},{:.6e}\n",
                t.force,
                t.input,
                af.angle_deg,
                o,
                af.error,
                af.high_vstar_residual,
                af.low_vstar_damping_shortfall,
                af.anchor_residual
            ));
        }
    }
    std::fs::write(&table, csv).map_err(|e| io_error(&table, e))?;
    let plots = PathBuf::from(format!("{}-fits", stem.display()));
    std::fs::create_dir_all(&plots).map_err(|e| io_error(&plots, e))?;
    for (t, f) in terms.iter().zip(fits) {
        let path = plots.join(format!("{:?}-{:?}.png", t.force, t.input).to_lowercase());
        fit_plot(&path, t, f).map_err(|e| io_error(&path, e))?;
    }
    let worst = fits.iter().map(TermFit::max_error).fold(0.0, f64::max);
    let q = quality(fits, options, check);
    let report = PathBuf::from(format!("{}-report.json", stem.display()));
    let json = serde_json::json!({
        "parameters": a.out,
        "quality": q,
        "quality_bits": {"1": "a term misses the error target", "2": "negative damping added below the first measured V*", "4": "the assembled section is unstable below its flutter speed"},
        "error_target": options.error_target,
        "max_states": options.max_states,
        "flutter_anchor_vstar": options.anchor_vstar,
        "worst_error": worst,
        "inside_data": terms.iter().zip(fits).map(|(t, f)| serde_json::json!({
            "force": format!("{:?}", t.force), "input": format!("{:?}", t.input),
            "elements": f.orders.iter().map(|o| format!("{o:?}")).collect::<Vec<_>>(),
            "meets_target": f.meets_target,
            "angles": f.angles.iter().map(|af| serde_json::json!({
                "angle_deg": af.angle_deg, "error": af.error,
                "residual_at_highest_vstar": af.high_vstar_residual,
                "negative_damping_below_first_vstar": af.low_vstar_damping_shortfall,
                "residual_at_flutter_anchor": af.anchor_residual,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "outside_data": {
            "high_vstar": "every element has zero static gain: the difference tends to 0 (QSTC) as V* -> infinity",
            "pole_band": format!("poles within [Omega_min/{0}, {0} Omega_max] of the data, damping ratio >= {1:.3}", POLE_BAND_FACTOR, ZETA_MIN),
            "section_check": check,
        },
        "units": {"error": "- (eq. 4-34 normalised)", "speeds": "m/s", "real_part": "1/s", "frequency": "Hz"},
    });
    std::fs::write(
        &report,
        serde_json::to_string_pretty(&json).expect("JSON of numbers"),
    )
    .map_err(|e| io_error(&report, e))?;
    println!(
        "wrote {} ({} terms with elements), {}, {}, plots in {}; worst error {:.2} %, quality {q}",
        a.out.display(),
        params_terms,
        table.display(),
        report.display(),
        plots.display(),
        100.0 * worst
    );
    if q & QUALITY_MISSES_TARGET != 0 {
        eprintln!(
            "aerodeck: warning: worst fit error {:.2} % misses the {:.2} % target (quality {q}, see {})",
            100.0 * worst,
            100.0 * options.error_target,
            report.display()
        );
    }
    if q & QUALITY_NEGATIVE_DAMPING_OUTSIDE != 0 {
        eprintln!("aerodeck: warning: a direct term adds negative damping below the first measured V* (see {})", report.display());
    }
    println!(
        "section check 0.1-{:.1} m/s: {} unstable interval(s) with the RMs, {} without; reference (p-k) flutter {}",
        check.scanned.1,
        check.with_rm.len(),
        check.without_rm.len(),
        check.reference_flutter_speed.map_or("none in the scan".into(), |v| format!("{v:.2} m/s"))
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
