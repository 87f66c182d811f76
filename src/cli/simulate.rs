//! `aerodeck simulate [--case|--config] [--wind FILE.csv] [--set k=v]… [--duration S] [--out DIR]`

use super::progress::Progress;
use super::{io_error, CaseArgs, CliError};
use crate::report::{self, plot};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args, Debug, Default)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Recorded wind `time,u,w[,V]` replacing the case's wind.
    #[arg(long, value_name = "FILE.csv")]
    pub wind: Option<PathBuf>,
    /// Simulated duration [s] (overrides run.duration).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Output folder (default: out/<case>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

pub fn run(a: &SimulateArgs, quiet: bool) -> Result<(), CliError> {
    let mut sets = a.case.sets.clone();
    if let Some(d) = a.duration {
        if !(d.is_finite() && d > 0.0) {
            return Err(CliError::BadInput(format!(
                "--duration {d}: the simulated duration must be a number of seconds > 0"
            )));
        }
        sets.push(format!("run.duration={d:?}"));
    }
    if let Some(w) = &a.wind {
        sets.push(format!("wind.csv={:?}", w.display().to_string()));
    }
    let cfg = CaseArgs {
        sets,
        ..a.case.clone()
    }
    .load()?;
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&cfg.name));
    std::fs::create_dir_all(&out_dir).map_err(|e| io_error(&out_dir, e))?;

    let started = Instant::now();
    const PER_MILLE: u64 = 1000;
    let bar = Progress::new(
        quiet,
        PER_MILLE,
        "{msg} [{bar:40}] {percent}% eta {eta}",
        format!("simulating {} ({} s)", cfg.name, cfg.run.duration),
    );
    let mut progress = |f: f64| bar.update((f * PER_MILLE as f64) as u64, PER_MILLE);
    let out = crate::run::run(&cfg, Some(&mut progress));
    bar.finish();
    let out = out?;

    let ts = out_dir.join("timeseries.csv");
    report::write_timeseries(&ts, &out).map_err(|e| io_error(&ts, e))?;
    let source = crate::dataset::load(&cfg.aero.dataset)
        .map(|d| d.source)
        .unwrap_or_default();
    let summary = report::summary(&cfg, &out, &source);
    let sj = out_dir.join("summary.json");
    std::fs::write(&sj, serde_json::to_string_pretty(&summary).expect("JSON"))
        .map_err(|e| io_error(&sj, e))?;
    let png = out_dir.join("response.png");
    response_plot(&png, &cfg.name, &out).map_err(|e| io_error(&png, e))?;

    let s = &out.series;
    let z = crate::signal::stats(s.channel("z").unwrap_or_default());
    let th = crate::signal::stats(s.channel("theta").unwrap_or_default());
    println!(
        "{}: {} samples over {:.1} s in {:.2} s wall; z mean {:.4e} m std {:.3e} m; θ mean {:.3}° std {:.3}°; static θ0 {:.3}°",
        cfg.name,
        s.len(),
        s.columns[0].last().copied().unwrap_or(0.0),
        started.elapsed().as_secs_f64(),
        z.mean,
        z.std,
        th.mean.to_degrees(),
        th.std.to_degrees(),
        out.equilibrium.angle.to_degrees()
    );
    for w in &out.warnings {
        eprintln!("aerodeck: warning: {w}");
    }
    println!(
        "wrote {}, {}, {}",
        ts.display(),
        sj.display(),
        png.display()
    );
    match out.diverged {
        Some(e) => Err(CliError::Diverged(e.to_string())),
        None => Ok(()),
    }
}

fn response_plot(
    path: &std::path::Path,
    title: &str,
    out: &crate::run::RunOutput,
) -> Result<(), String> {
    let s = &out.series;
    let ch = |n: &str| s.channel(n).unwrap_or_default();
    let t = ch("time");
    let deg = |v: &[f64]| v.iter().map(|x| x.to_degrees()).collect::<Vec<f64>>();
    let (alpha, slow, theta) = (deg(ch("alpha")), deg(ch("slow_angle")), deg(ch("theta")));
    let z_mm: Vec<f64> = ch("z").iter().map(|z| z * 1e3).collect();
    use plot::{Curve, Panel};
    plot::stacked(
        path,
        title,
        "time [s]",
        &[
            Panel {
                y_label: "wind [m/s]",
                curves: vec![
                    Curve {
                        label: "w",
                        x: t,
                        y: ch("w"),
                    },
                    Curve {
                        label: "u",
                        x: t,
                        y: ch("u"),
                    },
                ],
            },
            Panel {
                y_label: "angle of attack [deg]",
                curves: vec![
                    Curve {
                        label: "alpha",
                        x: t,
                        y: &alpha,
                    },
                    Curve {
                        label: "slow angle",
                        x: t,
                        y: &slow,
                    },
                ],
            },
            Panel {
                y_label: "z [mm]",
                curves: vec![Curve {
                    label: "z",
                    x: t,
                    y: &z_mm,
                }],
            },
            Panel {
                y_label: "theta [deg]",
                curves: vec![Curve {
                    label: "theta",
                    x: t,
                    y: &theta,
                }],
            },
        ],
    )
}
