//! Run a configuration over its duration and collect the time series: the shared job of
//! `aerodeck simulate`, the tests, the examples and the discrepancy workflow.

use crate::config::Config;
use crate::section::{build_model, Equilibrium, ModelError, SectionOutputs};
use crate::simulation::{Counters, SimError, Simulation, StepSettings};
use crate::wind::{Wind, WindError, WindField};
use thiserror::Error;

/// Errors of a run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RunError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Wind(#[from] WindError),
    /// The run cannot be held in memory (see [`MAX_OUTPUT_SAMPLES`]).
    #[error("{0}")]
    TooLong(String),
}

/// Most output samples a run keeps in memory: 17 channels of 8 bytes each, so about 270 MB
/// (up to twice that while the columns grow). 2·10⁶ samples are 2.8 h at the default run.dt = 5 ms.
pub const MAX_OUTPUT_SAMPLES: f64 = 2e6;

/// Output channels: name and unit, in column order.
pub const CHANNELS: [(&str, &str); 17] = [
    ("time", "s"),
    ("u", "m/s"),
    ("w", "m/s"),
    ("V", "m/s"),
    ("y", "m"),
    ("z", "m"),
    ("theta", "rad"),
    ("ydot", "m/s"),
    ("zdot", "m/s"),
    ("thetadot", "rad/s"),
    ("Fy", "N"),
    ("Fz", "N"),
    ("Ftheta", "N m"),
    ("alpha", "rad"),
    ("slow_angle", "rad"),
    ("zddot", "m/s^2"),
    ("thetaddot", "rad/s^2"),
];

/// Sampled outputs of a run, column-major in [`CHANNELS`] order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimeSeries {
    pub columns: Vec<Vec<f64>>,
}

impl TimeSeries {
    fn new() -> Self {
        Self {
            columns: vec![Vec::new(); CHANNELS.len()],
        }
    }

    fn push(&mut self, t: f64, o: &SectionOutputs) {
        let row = [
            t,
            o.wind.u,
            o.wind.w,
            o.wind.mean_speed,
            o.disp[0],
            o.disp[1],
            o.disp[2],
            o.vel[0],
            o.vel[1],
            o.vel[2],
            o.force[0],
            o.force[1],
            o.force[2],
            o.alpha,
            o.slow_angle,
            o.acc[1],
            o.acc[2],
        ];
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(v);
        }
    }

    /// A channel by name.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        CHANNELS
            .iter()
            .position(|(n, _)| *n == name)
            .map(|i| self.columns[i].as_slice())
    }

    pub fn len(&self) -> usize {
        self.columns[0].len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What a run produced.
#[derive(Debug, Clone)]
pub struct RunOutput {
    pub series: TimeSeries,
    pub equilibrium: Equilibrium,
    pub counters: Counters,
    /// Set when the run stopped because the response diverged.
    pub diverged: Option<SimError>,
    pub warnings: Vec<String>,
}

/// Progress callback: fraction done in [0, 1].
pub type Progress<'a> = &'a mut dyn FnMut(f64);

/// Run `cfg` with its own wind.
pub fn run(cfg: &Config, progress: Option<Progress>) -> Result<RunOutput, RunError> {
    check_length(cfg)?;
    let wind = Wind::from_config(&cfg.wind, cfg.run.duration, cfg.run.dt)?;
    let notes = match &wind {
        Wind::Recorded(record) => check_record(cfg, record)?,
        Wind::Synthetic { .. } => Vec::new(),
    };
    let mut out = run_with_wind(cfg, &wind, progress)?;
    out.warnings.splice(0..0, notes);
    Ok(out)
}

/// Refuse a run whose output would not fit in memory.
fn check_length(cfg: &Config) -> Result<(), RunError> {
    let samples = cfg.run.duration / cfg.run.dt;
    if samples > MAX_OUTPUT_SAMPLES {
        return Err(RunError::TooLong(format!(
            "run.duration = {} s at run.dt = {} s is {samples:.3e} output samples; at most \
             {MAX_OUTPUT_SAMPLES:.0e} are kept in memory (about 270 MB): shorten the run or \
             raise run.dt",
            cfg.run.duration, cfg.run.dt
        )));
    }
    Ok(())
}

/// A recorded wind against the configuration. The static equilibrium (and the frozen RM
/// schedule) is solved at `wind.mean_speed`, so a record whose V at its first sample is
/// another speed is refused; a record ending before `run.duration` is held at its last
/// sample, with a warning.
fn check_record(cfg: &Config, record: &crate::wind::WindRecord) -> Result<Vec<String>, RunError> {
    let path = cfg
        .wind
        .csv
        .as_ref()
        .map(|p| p.display().to_string())
        .unwrap_or_default();
    let (v0, v) = (record.mean_speed[0], cfg.wind.mean_speed);
    if (v0 - v).abs() > 1e-6 * v.abs().max(1.0) {
        return Err(WindError::Invalid {
            path,
            message: format!(
                "V = {v0} m/s at the first sample, but wind.mean_speed = {v} m/s: the static \
                 equilibrium is solved at wind.mean_speed; set --set wind.mean_speed={v0} or \
                 drop the V column"
            ),
        }
        .into());
    }
    let end = *record.time.last().expect("a record has at least 2 samples");
    let mut notes = Vec::new();
    if end < cfg.run.duration - 1e-9 * cfg.run.duration {
        notes.push(format!(
            "the wind record {path} ends at {end} s, before run.duration = {} s: its last \
             sample is held for the remaining {} s",
            cfg.run.duration,
            cfg.run.duration - end
        ));
    }
    Ok(notes)
}

/// Run `cfg` with the wind field `wind`.
pub fn run_with_wind<W: WindField + ?Sized>(
    cfg: &Config,
    wind: &W,
    mut progress: Option<Progress>,
) -> Result<RunOutput, RunError> {
    let model = build_model(cfg)?;
    let equilibrium = model.equilibrium;
    let w0 = wind.at(0.0);
    let offset = cfg.structure.initial_offset.as_array();
    let mut sim = Simulation::new(
        model,
        StepSettings::from_run(&cfg.run),
        0.0,
        &w0,
        cfg.run.start_at_equilibrium,
        offset,
    );
    let n = (cfg.run.duration / cfg.run.dt).round() as usize;
    let mut series = TimeSeries::new();
    series.push(0.0, &sim.outputs(&w0));
    let mut diverged = None;
    let report_every = (n / 200).max(1);
    for k in 1..=n {
        let step = if cfg.run.input_hold {
            sim.advance_held(cfg.run.dt, wind.at((k - 1) as f64 * cfg.run.dt))
        } else {
            sim.advance(cfg.run.dt, wind)
        };
        if let Err(e) = step {
            diverged = Some(e);
            break;
        }
        let t = k as f64 * cfg.run.dt;
        series.push(t, &sim.outputs(&wind.at(t)));
        if k % report_every == 0 {
            if let Some(p) = progress.as_mut() {
                p(k as f64 / n as f64);
            }
        }
    }
    let mut warnings = Vec::new();
    if sim.counters.outside_table > 0 {
        warnings.push(format!(
            "angle of attack outside the static-coefficient table at {} of {} output samples (end slope held)",
            sim.counters.outside_table,
            series.len()
        ));
    }
    if let Some(e) = &diverged {
        warnings.push(e.to_string());
    }
    Ok(RunOutput {
        series,
        equilibrium,
        counters: sim.counters,
        diverged,
        warnings,
    })
}
