//! Output files of a run: `timeseries.csv` (units in a header comment), `summary.json` and
//! PNG plots. Plotting lives in [`plot`] and is shared by every command that draws.

pub mod heatmap;
pub mod plot;

use crate::config::Config;
use crate::run::{RunOutput, CHANNELS};
use crate::signal::stats;
use serde_json::json;
use std::io::Write;
use std::path::Path;

/// Write the time series as CSV with a `# units:` comment line.
pub fn write_timeseries(path: &Path, out: &RunOutput) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let units: Vec<String> = CHANNELS.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
    writeln!(f, "# units: {}", units.join(", "))?;
    writeln!(
        f,
        "{}",
        CHANNELS.iter().map(|c| c.0).collect::<Vec<_>>().join(",")
    )?;
    let cols = &out.series.columns;
    for i in 0..out.series.len() {
        let row: Vec<String> = cols.iter().map(|c| format!("{:.10e}", c[i])).collect();
        writeln!(f, "{}", row.join(","))?;
    }
    f.flush()
}

/// The summary of a run as JSON.
pub fn summary(cfg: &Config, out: &RunOutput, dataset_source: &str) -> serde_json::Value {
    let mut channels = serde_json::Map::new();
    for (i, (name, unit)) in CHANNELS.iter().enumerate().skip(1) {
        let s = stats(&out.series.columns[i]);
        channels.insert(
            (*name).into(),
            json!({"unit": unit, "mean": s.mean, "std": s.std, "min": s.min, "max": s.max}),
        );
    }
    json!({
        "case": cfg.name,
        "settings": cfg,
        "dataset": {"name": cfg.aero.dataset, "source": dataset_source},
        "static_equilibrium": {
            "mean_speed_m_per_s": out.equilibrium.mean_speed,
            "y_m": out.equilibrium.disp[0],
            "z_m": out.equilibrium.disp[1],
            "theta_rad": out.equilibrium.disp[2],
            "theta_deg": out.equilibrium.disp[2].to_degrees(),
            "force_N_N_Nm": out.equilibrium.force,
        },
        "channels": channels,
        "samples": out.series.len(),
        "integration_steps": out.counters.steps,
        "status": if out.diverged.is_some() { "diverged" } else { "ok" },
        "warnings": out.warnings,
    })
}
