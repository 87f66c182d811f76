//! IABSE TG3.1 step 11a (model-spec §8): at each mean speed the in-wind frequency and
//! damping of both modes, σ_z and σ_θ·B/2 in the frequency domain (Davenport admittance on
//! every buffeting term) and in the time domain, and the flutter speed and frequency.
//!
//! Everything comes from the configured model, so the self-excited forces are whatever the
//! model holds: with an empty RM bank that is the QSTC (no Theodorsen memory, no
//! admittance in the time domain); when the rheology work fits RMs to Theodorsen and a
//! minimum-phase buffeting RM to Davenport, the same code reports the RM model. The
//! frequency-domain σ of the model exactly as simulated (no admittance added) is reported
//! alongside, so the time-domain numbers are checked against their own linearisation.
//!
//! The benchmarks are defined by linear buffeting theory, so their time domain simulates
//! the section linearised about the mean wind (`aero.linearized`), the model the frequency
//! domain describes; the nonlinear section's run is added on request (`nonlinear`) with
//! the same wind realisation, so its difference is the nonlinearity's effect.

use super::buffeting::{
    simulate_std_reporting, spectral_response, von_karman_u, von_karman_w, SpectralStats,
};
use super::modal::{modes_at, Dof, Mode};
use super::{config_at, flutter, linearize, AnalysisError, LinearModel};
use crate::aero::admittance::davenport;
use crate::config::{Config, TurbulenceConfig};
use crate::section::{build_model, SectionModel};
use crate::wind::{WindError, WindField};
use serde::Serialize;
use std::time::Instant;

/// The wind of a configuration over a duration \[s\] (the CLI passes the crate's generator).
pub type WindSource<'a> = &'a dyn Fn(&Config, f64) -> Result<Box<dyn WindField>, WindError>;

/// Benchmark settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Mean wind speeds [m/s].
    pub speeds: Vec<f64>,
    /// Target relative standard error of the time-domain σ̂ [-]; sets the record length.
    pub target_error: f64,
    /// Longest analysed record \[s\] (the achieved error is reported).
    pub max_duration: f64,
    /// Also run the nonlinear section in the same wind (`*_td_nonlinear`).
    pub nonlinear: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            speeds: vec![15.0, 30.0, 45.0, 60.0, 75.0],
            target_error: 0.02,
            max_duration: 36_000.0,
            nonlinear: false,
        }
    }
}

/// One row of the benchmark table (SI units; damping as a ratio).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Mean wind speed [m/s].
    #[serde(rename = "V")]
    pub v: f64,
    /// `stable`, or `unstable: above the flutter speed …` (statistics then absent).
    pub status: String,
    /// Heave natural frequency \[Hz\] and damping ratio [-] (absent when overdamped).
    pub f_heave: Option<f64>,
    pub zeta_heave: Option<f64>,
    /// Torsion natural frequency \[Hz\] and damping ratio [-].
    pub f_torsion: Option<f64>,
    pub zeta_torsion: Option<f64>,
    /// σ_z \[m\] time domain (the linearised section) and frequency domain (with the
    /// Davenport admittance).
    pub std_z_td: Option<f64>,
    pub std_z_fd: Option<f64>,
    /// σ_θ·B/2 \[m\] time domain (the linearised section) and frequency domain (with the
    /// Davenport admittance).
    pub std_theta_half_b_td: Option<f64>,
    pub std_theta_half_b_fd: Option<f64>,
    /// Frequency-domain σ_z \[m\] and σ_θ·B/2 \[m\] of the model as simulated (no admittance
    /// beyond the model's own): the reference of the time-domain numbers.
    pub std_z_fd_model: Option<f64>,
    pub std_theta_half_b_fd_model: Option<f64>,
    /// Relative standard error [-] of the time-domain σ̂_z and σ̂_θ, from B_e and T.
    pub td_standard_error_z: Option<f64>,
    pub td_standard_error_theta: Option<f64>,
    /// Analysed time-domain record length \[s\] (after the transient).
    pub td_duration: Option<f64>,
    /// σ_z \[m\] and σ_θ·B/2 \[m\] of the nonlinear section in the same wind (when asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_z_td_nonlinear: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub std_theta_half_b_td_nonlinear: Option<f64>,
}

/// Length of a time-domain record (after the transient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Record {
    /// Sized for a relative standard error `error` [-] of σ̂ on the free DOF of narrowest
    /// statistical bandwidth B_e: T = 1/(4 ε² B_e) (Bendat & Piersol §8.2), within
    /// [[`MIN_RECORD`], `max_duration`] \[s\].
    TargetError { error: f64, max_duration: f64 },
    /// A fixed record \[s\].
    Duration(f64),
}

/// Shortest record sized by a target error \[s\] (ten periods of the slowest 11a/11c mode).
pub const MIN_RECORD: f64 = 600.0;

impl Record {
    /// Record length \[s\] for the response statistics `stats` of the free DOFs `dofs`.
    pub fn duration(&self, stats: &SpectralStats, dofs: &[usize]) -> f64 {
        match *self {
            Record::Duration(t) => t,
            Record::TargetError {
                error,
                max_duration,
            } => {
                let be = dofs
                    .iter()
                    .map(|&d| stats.bandwidth[d])
                    .filter(|&b| b > 0.0)
                    .fold(f64::INFINITY, f64::min);
                (1.0 / (4.0 * error * error * be))
                    .clamp(MIN_RECORD, max_duration.max(MIN_RECORD))
                    .ceil()
            }
        }
    }
}

/// σ of one time-domain run and their standard errors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeDomain {
    /// σ of y, z, θ [m, m, rad] over the record (0 on restrained DOFs).
    pub sigma: [f64; 3],
    /// Relative standard error of each σ̂ [-], from the linearised model's B_e and the
    /// record length (0 on restrained DOFs).
    pub standard_error: [f64; 3],
    /// Analysed record \[s\] and the transient before it \[s\].
    pub duration: f64,
    pub transient: f64,
    /// Wall time of the run \[s\] (wind generation and integration).
    pub wall_time: f64,
}

/// How a time-domain run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum TdOutcome {
    Done(TimeDomain),
    /// The run diverged (the message says when and which state).
    Diverged(String),
    /// The wind field could not be generated (the message says why).
    NoWind(String),
}

/// The time-domain step of 11a and 11c: the `model` of `cfg_v` (the case at one mean
/// speed, linearised or not) from its static equilibrium in the turbulent wind of `wind`, a transient of
/// ten time constants of the slowest eigenvalue of its linearisation `lin` (every state:
/// structural, RM and slow-angle), then a record of `record`; σ of each DOF and its
/// standard error from the model's own spectrum `as_model`. `progress` gets the simulated
/// fraction [-].
pub fn time_domain(
    cfg_v: &Config,
    model: SectionModel,
    lin: &LinearModel,
    as_model: &SpectralStats,
    record: Record,
    wind: WindSource,
    progress: &dyn Fn(f64),
) -> Result<TdOutcome, AnalysisError> {
    let started = Instant::now();
    let turb =
        cfg_v.wind.turbulence.as_ref().ok_or_else(|| {
            AnalysisError::BadInput("the time domain needs wind.turbulence".into())
        })?;
    let f_max = turb.max_frequency.unwrap_or(0.5 / cfg_v.run.dt);
    let duration = record.duration(as_model, &lin.dofs);
    let slowest = super::eigen::eigenvalues(&lin.a)?
        .iter()
        .map(|l| -l.re)
        .fold(f64::INFINITY, f64::min);
    if !(slowest > 0.0 && slowest.is_finite()) {
        return Err(AnalysisError::BadInput(format!(
            "the section at {} m/s is not asymptotically stable (slowest Re λ {:+.3e} 1/s): no stationary response",
            cfg_v.wind.mean_speed, -slowest
        )));
    }
    let transient = (10.0 / slowest).ceil();
    let total = transient + duration;
    // enough frequency lines that the synthetic record does not repeat within it
    let lines = ((f_max * total).log2().ceil().exp2() as usize).max(turb.frequency_lines);
    let cfg_td = cfg_v.clone().with_overrides(&[
        format!("run.duration={total:?}"),
        format!("wind.turbulence.frequency_lines={lines}"),
    ])?;
    let w = match wind(&cfg_td, total) {
        Ok(w) => w,
        Err(e) => return Ok(TdOutcome::NoWind(e.to_string())),
    };
    match simulate_std_reporting(
        model,
        &cfg_td.run,
        w.as_ref(),
        transient,
        duration,
        progress,
    ) {
        Ok(rec) => {
            let mut standard_error = [0.0; 3];
            for &d in &lin.dofs {
                standard_error[d] = as_model.sigma_error(d, rec.duration);
            }
            Ok(TdOutcome::Done(TimeDomain {
                sigma: rec.sigma,
                standard_error,
                duration: rec.duration,
                transient,
                wall_time: started.elapsed().as_secs_f64(),
            }))
        }
        // linearly stable but the (nonlinear) turbulent run diverges (close to flutter)
        Err(AnalysisError::Simulation(e)) => Ok(TdOutcome::Diverged(e)),
        Err(e) => Err(e),
    }
}

/// `cfg_v` with the section linearised about the mean wind (`aero.linearized`).
fn linearized(cfg_v: &Config) -> Result<Config, AnalysisError> {
    Ok(cfg_v
        .clone()
        .with_overrides(&["aero.linearized=true".into()])?)
}

/// One-sided PSDs [1/Hz] of (u/V, w/V) at `v` [m/s] (von Kármán, model-spec §7).
fn input_psd(turb: &TurbulenceConfig, v: f64) -> impl Fn(f64) -> [f64; 2] + '_ {
    let (su, sw) = (turb.intensity_u * v, turb.intensity_w * v);
    move |f: f64| {
        [
            von_karman_u(f, su, turb.length_scale_u, v) / (v * v),
            von_karman_w(f, sw, turb.length_scale_w, v) / (v * v),
        ]
    }
}

/// The benchmark result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Benchmark {
    /// Flutter speed [m/s] and frequency \[Hz\] of the configured model.
    pub flutter_speed: f64,
    pub flutter_frequency: f64,
    pub flutter_mode: Dof,
    pub rows: Vec<Row>,
    /// What the numbers are (model content, missing pieces).
    pub notes: Vec<String>,
}

fn mode(modes: &[Mode], d: Dof) -> Option<&Mode> {
    modes.iter().find(|m| m.dof == d)
}

/// Run the benchmark for `cfg` (the `iabse-11a` case or a variant); `wind` drives the time
/// domain (None: frequency domain only).
pub fn run(
    cfg: &Config,
    settings: &Settings,
    wind: Option<WindSource>,
) -> Result<Benchmark, AnalysisError> {
    let turb = cfg
        .wind
        .turbulence
        .clone()
        .ok_or_else(|| AnalysisError::BadInput("the benchmark needs wind.turbulence".into()))?;
    let fl = flutter::find(cfg, &flutter::default_speeds(cfg)?, 0.01)?;
    let mut notes = vec![];
    let n_rm = build_model(cfg)?.aero.rm.n_states();
    if n_rm == 0 {
        notes.push(
            "RM bank empty: self-excited forces are QSTC (not Theodorsen) and the time domain has no admittance; the frequency-domain σ applies the Davenport admittance, std_*_fd_model does not"
                .to_string(),
        );
    }
    if wind.is_some() {
        notes.push(
            "time domain: the section linearised about the mean wind (aero.linearized), the model of the frequency domain; *_td_nonlinear (when asked) the nonlinear section in the same wind".to_string(),
        );
    }
    let f_max = turb.max_frequency.unwrap_or(0.5 / cfg.run.dt);
    let mut rows = Vec::new();
    let mut previous: Option<Vec<Mode>> = None;
    let mut td_failed = false;
    for &v in &settings.speeds {
        let p = modes_at(cfg, v, previous.as_deref())?;
        let (h, t) = (mode(&p.modes, Dof::Heave), mode(&p.modes, Dof::Torsion));
        let mut row = Row {
            v,
            status: "stable".into(),
            f_heave: h.map(|m| m.frequency),
            zeta_heave: h.map(|m| m.damping_ratio),
            f_torsion: t.map(|m| m.frequency),
            zeta_torsion: t.map(|m| m.damping_ratio),
            std_z_td: None,
            std_z_fd: None,
            std_theta_half_b_td: None,
            std_theta_half_b_fd: None,
            std_z_fd_model: None,
            std_theta_half_b_fd_model: None,
            td_standard_error_z: None,
            td_standard_error_theta: None,
            td_duration: None,
            std_z_td_nonlinear: None,
            std_theta_half_b_td_nonlinear: None,
        };
        previous = Some(p.modes.clone());
        if v >= fl.flutter_speed || p.max_real_part >= 0.0 {
            row.status = format!(
                "unstable: above the flutter speed {:.2} m/s, no stationary response",
                fl.flutter_speed
            );
            rows.push(row);
            continue;
        }
        let cfg_v = config_at(cfg, v)?;
        let model = build_model(&linearized(&cfg_v)?)?;
        let lin = linearize(&model);
        let half_b = 0.5 * model.aero.qstc.chord;
        let chord = model.aero.qstc.chord;
        let psd = input_psd(&turb, v);
        // the reference: quasi-steady buffeting (buffeting RMs off) times the exact Davenport
        // χ_D on the force amplitude (χ_D² on the PSD, model-spec §7); the time domain applies
        // it through its minimum-phase buffeting RM, so the model's own spectrum (`as_model`)
        // carries the fitted one
        let quasi_steady = linearize(&build_model(
            &cfg_v
                .clone()
                .with_overrides(&["aero.rm.buffeting=false".into()])?,
        )?);
        let with_admittance = spectral_response(
            &quasi_steady,
            &|f| psd(f).map(|s| s * davenport(f, chord, v).powi(2)),
            f_max,
        );
        let as_model: SpectralStats = spectral_response(&lin, &psd, f_max);
        row.std_z_fd = Some(with_admittance.sigma[1]);
        row.std_theta_half_b_fd = Some(with_admittance.sigma[2] * half_b);
        row.std_z_fd_model = Some(as_model.sigma[1]);
        row.std_theta_half_b_fd_model = Some(as_model.sigma[2] * half_b);
        if let (Some(source), false) = (wind, td_failed) {
            let record = Record::TargetError {
                error: settings.target_error,
                max_duration: settings.max_duration,
            };
            match time_domain(&cfg_v, model, &lin, &as_model, record, source, &|_| {})? {
                TdOutcome::Done(td) => {
                    row.std_z_td = Some(td.sigma[1]);
                    row.std_theta_half_b_td = Some(td.sigma[2] * half_b);
                    row.td_standard_error_z = Some(td.standard_error[1]);
                    row.td_standard_error_theta = Some(td.standard_error[2]);
                    row.td_duration = Some(td.duration);
                }
                TdOutcome::Diverged(e) => row.status = format!("time domain diverged: {e}"),
                TdOutcome::NoWind(e) => {
                    notes.push(format!("time domain not run: {e}"));
                    td_failed = true;
                }
            }
            if settings.nonlinear && !td_failed {
                let model = build_model(&cfg_v)?;
                match time_domain(&cfg_v, model, &lin, &as_model, record, source, &|_| {})? {
                    TdOutcome::Done(td) => {
                        row.std_z_td_nonlinear = Some(td.sigma[1]);
                        row.std_theta_half_b_td_nonlinear = Some(td.sigma[2] * half_b);
                    }
                    TdOutcome::Diverged(e) => notes.push(format!(
                        "V = {v} m/s: the nonlinear time domain diverged: {e}"
                    )),
                    TdOutcome::NoWind(e) => notes.push(format!("time domain not run: {e}")),
                }
            }
        }
        rows.push(row);
    }
    Ok(Benchmark {
        flutter_speed: fl.flutter_speed,
        flutter_frequency: fl.flutter_frequency,
        flutter_mode: fl.mode,
        rows,
        notes,
    })
}

/// IABSE TG3.1 step 11c (model-spec §8). Frequency domain straight from the dataset's flutter
/// derivatives at the mounting angle (p-k, no RM), quasi-steady buffeting from u and w times
/// Davenport's amplitude admittance on every term. Time domain (when asked): the section
/// (QSTC + the dataset's RMs, the buffeting RMs realising Davenport's admittance) linearised
/// about the mean wind, in u and w turbulence, next to the frequency domain of that
/// linearisation (its reference); the nonlinear section in the same wind on request.
pub mod step_11c {
    use super::super::derivative_fd::Buffeting;
    use super::super::pk::FlutterSection;
    use super::super::{config_at, flutter, linearize};
    use super::{input_psd, time_domain, AnalysisError, Record, TdOutcome, WindSource};
    use crate::aero::derivatives::{motion_transfer, qstc_admittance, FlutterDerivatives};
    use crate::aero::StaticCoefficients;
    use crate::config::{Config, TurbulenceConfig};
    use crate::section::build_model;
    use crate::structure::Structure;
    use nalgebra::Complex;
    use serde::Serialize;
    use std::f64::consts::TAU;

    /// Speeds [m/s] of the torsional-mode table and of the response table (model-spec §8).
    pub const MODE_SPEEDS: [f64; 3] = [45.0, 60.0, 72.0];
    pub const RESPONSE_SPEEDS: [f64; 4] = [15.0, 30.0, 45.0, 60.0];
    /// Continuation step of the p-k mode tracking [m/s].
    const TRACK_STEP: f64 = 0.5;
    /// Default time-domain record \[s\] (issue 15: 60 000 s runs at 15–60 m/s).
    pub const RECORD: f64 = 60_000.0;

    /// Torsional mode at one speed.
    #[derive(Debug, Clone, PartialEq, Serialize)]
    pub struct TorsionRow {
        /// Mean wind speed [m/s].
        #[serde(rename = "V")]
        pub v: f64,
        /// |Im λ|/2π \[Hz\].
        pub frequency: f64,
        /// −Re λ/|λ| [-] (negative above flutter).
        pub damping_ratio: f64,
    }

    /// Standard deviations at one speed: σ_y \[m\], σ_z \[m\], σ_θ·B/2 \[m\]. `*_fd` from the
    /// flutter derivatives; `*_fd_model` of the RM section's linearisation as simulated
    /// (the reference of the time domain); `*_td` the time domain of that linearised section,
    /// `*_td_nonlinear` of the nonlinear section in the same wind. The RM and time-domain
    /// fields are absent when the time domain is not asked for or not run (`status` says why).
    #[derive(Debug, Clone, PartialEq, Serialize)]
    pub struct ResponseRow {
        /// Mean wind speed [m/s].
        #[serde(rename = "V")]
        pub v: f64,
        /// `stable`, `time domain diverged: …`, or `unstable: …` (the RM section at this speed).
        pub status: String,
        pub std_y_fd: f64,
        pub std_z_fd: f64,
        pub std_theta_half_b_fd: f64,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_y_fd_model: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_z_fd_model: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_theta_half_b_fd_model: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_y_td: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_z_td: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_theta_half_b_td: Option<f64>,
        /// Relative standard error [-] of the time-domain σ̂_y, σ̂_z, σ̂_θ, from B_e and T.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub td_standard_error_y: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub td_standard_error_z: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub td_standard_error_theta: Option<f64>,
        /// Analysed record \[s\] (after the transient) and the transient before it \[s\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub td_duration: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub td_transient: Option<f64>,
        /// Wall time of the time-domain run on this machine \[s\].
        #[serde(skip_serializing_if = "Option::is_none")]
        pub td_wall_time: Option<f64>,
        /// σ_y, σ_z, σ_θ·B/2 \[m\] of the nonlinear section in the same wind and record (when
        /// asked; their standard errors are those of `*_td`).
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_y_td_nonlinear: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_z_td_nonlinear: Option<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        pub std_theta_half_b_td_nonlinear: Option<f64>,
    }

    #[derive(Debug, Clone, PartialEq, Serialize)]
    pub struct Benchmark {
        /// p-k flutter speed [m/s] and frequency \[Hz\].
        pub flutter_speed: f64,
        pub flutter_frequency: f64,
        /// Flutter speed of the RM section [m/s] (every eigenvalue), with the time domain.
        #[serde(skip_serializing_if = "Option::is_none")]
        pub rm_flutter_speed: Option<f64>,
        pub torsion: Vec<TorsionRow>,
        pub response: Vec<ResponseRow>,
        pub notes: Vec<String>,
    }

    /// What the time domain needs.
    pub struct TimeDomainInput<'a> {
        /// The wind of a configuration over a duration (the CLI passes the crate's generator).
        pub wind: WindSource<'a>,
        /// Record length per speed (default [`RECORD`]).
        pub record: Record,
        /// Called with the fraction [-] of the whole time domain (every speed) done.
        pub progress: &'a dyn Fn(f64),
        /// Also run the nonlinear section (`*_td_nonlinear`).
        pub nonlinear: bool,
    }

    /// The section, its motion transfer functions and its buffeting inputs.
    // an `impl Fn` in the tuple cannot go into a type alias
    #[allow(clippy::type_complexity)]
    pub fn section(
        cfg: &Config,
    ) -> Result<
        (
            FlutterSection,
            impl Fn(f64) -> [[Complex<f64>; 3]; 3],
            Buffeting,
        ),
        AnalysisError,
    > {
        let ds = crate::dataset::load(&cfg.aero.dataset)
            .map_err(|e| AnalysisError::BadInput(e.to_string()))?;
        let derivatives = FlutterDerivatives::new(&ds.flutter_derivatives)
            .map_err(|e| AnalysisError::BadInput(e.to_string()))?;
        let angle = cfg.structure.mounting_angle_deg.to_radians();
        let chi =
            qstc_admittance(&StaticCoefficients::from_table(&ds.static_coefficients).at(angle));
        let sec = FlutterSection {
            structure: Structure::from_config(&cfg.structure, cfg.section.length),
            chord: cfg.section.chord.unwrap_or(ds.chord),
            air_density: cfg.section.air_density,
            length: cfg.section.length,
        };
        let t = move |vstar: f64| motion_transfer(&derivatives.at(vstar, angle), vstar);
        let b = Buffeting {
            chi_qs: chi.map(|c| c.re),
            davenport: true,
        };
        Ok((sec, t, b))
    }

    /// p-k eigenvalues [1/s] of every branch (order of the free DOFs y, z, θ) at `v` [m/s],
    /// tracked from still air in steps of [`TRACK_STEP`].
    pub fn modes_at(
        sec: &FlutterSection,
        t: super::super::pk::Transfer,
        v: f64,
    ) -> Result<Vec<Option<Complex<f64>>>, AnalysisError> {
        let s = &sec.structure;
        let mut lam: Vec<Option<Complex<f64>>> = (0..3)
            .filter(|&d| !s.restrained[d])
            .map(|d| Some(Complex::new(0.0, (s.stiffness[d] / s.mass[d]).sqrt())))
            .collect();
        let n = (v / TRACK_STEP).ceil().max(1.0) as usize;
        for k in 1..=n {
            lam = sec.pk_eigenvalues(t, v * k as f64 / n as f64, &lam)?;
        }
        Ok(lam)
    }

    /// Run step 11c for `cfg` (the `iabse-11c` case or a variant) with the response table
    /// at `speeds` [m/s] ([`RESPONSE_SPEEDS`] for the benchmark); the time domain when `td`
    /// is given.
    pub fn run(
        cfg: &Config,
        speeds: &[f64],
        td: Option<TimeDomainInput>,
    ) -> Result<Benchmark, AnalysisError> {
        let turb =
            cfg.wind.turbulence.clone().ok_or_else(|| {
                AnalysisError::BadInput("the benchmark needs wind.turbulence".into())
            })?;
        let (sec, t, b) = section(cfg)?;
        let scan: Vec<f64> = (1..=200).map(|k| k as f64).collect();
        let fl = sec.pk_flutter(&t, &scan, 1e-3)?;
        let torsion_branch = (0..3).filter(|&d| !sec.structure.restrained[d]).count() - 1;
        let mut torsion = vec![];
        for v in MODE_SPEEDS {
            if let Some(p) = modes_at(&sec, &t, v)?[torsion_branch] {
                torsion.push(TorsionRow {
                    v,
                    frequency: p.im.abs() / TAU,
                    damping_ratio: -p.re / p.norm(),
                });
            }
        }
        let f_max = turb.max_frequency.unwrap_or(0.5 / cfg.run.dt);
        let mut response = vec![];
        let mut notes = vec![
            "frequency domain from the flutter derivatives (p-k receptance, no RM); buffeting quasi-steady times Davenport's amplitude admittance on every term".to_string(),
        ];
        let half_b = 0.5 * sec.chord;
        for &v in speeds {
            if v >= fl.speed {
                notes.push(format!("V = {v} m/s: above the flutter speed, no response"));
                continue;
            }
            let modes: Vec<Complex<f64>> = modes_at(&sec, &t, v)?.into_iter().flatten().collect();
            let stats = sec.buffeting_response(&t, &b, v, &input_psd(&turb, v), &modes, f_max)?;
            response.push(ResponseRow {
                v,
                status: "stable".into(),
                std_y_fd: stats.sigma[0],
                std_z_fd: stats.sigma[1],
                std_theta_half_b_fd: stats.sigma[2] * half_b,
                std_y_fd_model: None,
                std_z_fd_model: None,
                std_theta_half_b_fd_model: None,
                std_y_td: None,
                std_z_td: None,
                std_theta_half_b_td: None,
                td_standard_error_y: None,
                td_standard_error_z: None,
                td_standard_error_theta: None,
                td_duration: None,
                td_transient: None,
                td_wall_time: None,
                std_y_td_nonlinear: None,
                std_z_td_nonlinear: None,
                std_theta_half_b_td_nonlinear: None,
            });
        }
        let mut rm_flutter_speed = None;
        match td {
            Some(td) => {
                rm_flutter_speed =
                    Some(flutter::find(cfg, &flutter::default_speeds(cfg)?, 0.01)?.flutter_speed);
                notes.push(
                    "time domain: the section (QSTC + the dataset's RMs, buffeting RMs realising Davenport's admittance by a minimum-phase fit) linearised about the mean wind and its static equilibrium (aero.linearized); *_fd_model is its frequency domain, the reference of *_td; *_td_nonlinear (when asked) the nonlinear section in the same wind".into(),
                );
                let n = response.len();
                for (k, row) in response.iter_mut().enumerate() {
                    let progress = |f: f64| (td.progress)((k as f64 + f) / n as f64);
                    let note = rm_row(cfg, &turb, half_b, &td, &progress, row)?;
                    notes.extend(note);
                }
            }
            None => notes.push("time domain not run (not asked for)".into()),
        }
        Ok(Benchmark {
            flutter_speed: fl.speed,
            flutter_frequency: fl.frequency,
            rm_flutter_speed,
            torsion,
            response,
            notes,
        })
    }

    /// The RM section's frequency domain and the time domain of its linearisation (and of
    /// the nonlinear section when asked) at the row's speed; a note when the wind cannot be
    /// generated or the nonlinear run diverges.
    fn rm_row(
        cfg: &Config,
        turb: &TurbulenceConfig,
        half_b: f64,
        td: &TimeDomainInput,
        progress: &dyn Fn(f64),
        row: &mut ResponseRow,
    ) -> Result<Option<String>, AnalysisError> {
        let v = row.v;
        let cfg_v = config_at(cfg, v)?;
        let model = build_model(&super::linearized(&cfg_v)?)?;
        let lin = linearize(&model);
        let worst = super::super::eigen::eigenvalues(&lin.a)?
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        if worst.is_nan() || worst >= 0.0 {
            row.status = format!(
                "unstable: the RM section at {v} m/s has an eigenvalue with Re λ = {worst:+.3e} 1/s, no stationary response"
            );
            return Ok(None);
        }
        let f_max = turb.max_frequency.unwrap_or(0.5 / cfg.run.dt);
        let as_model = super::spectral_response(&lin, &input_psd(turb, v), f_max);
        row.std_y_fd_model = Some(as_model.sigma[0]);
        row.std_z_fd_model = Some(as_model.sigma[1]);
        row.std_theta_half_b_fd_model = Some(as_model.sigma[2] * half_b);
        let runs = if td.nonlinear { 2.0 } else { 1.0 };
        let first = |f: f64| progress(f / runs);
        match time_domain(&cfg_v, model, &lin, &as_model, td.record, td.wind, &first)? {
            TdOutcome::Done(r) => {
                row.std_y_td = Some(r.sigma[0]);
                row.std_z_td = Some(r.sigma[1]);
                row.std_theta_half_b_td = Some(r.sigma[2] * half_b);
                row.td_standard_error_y = Some(r.standard_error[0]);
                row.td_standard_error_z = Some(r.standard_error[1]);
                row.td_standard_error_theta = Some(r.standard_error[2]);
                row.td_duration = Some(r.duration);
                row.td_transient = Some(r.transient);
                row.td_wall_time = Some(r.wall_time);
            }
            TdOutcome::Diverged(e) => {
                row.status = format!("time domain diverged: {e}");
                return Ok(None);
            }
            TdOutcome::NoWind(e) => {
                row.status = "time domain not run: no wind".into();
                return Ok(Some(format!("V = {v} m/s: time domain not run: {e}")));
            }
        }
        if !td.nonlinear {
            return Ok(None);
        }
        let second = |f: f64| progress(0.5 + 0.5 * f);
        let model = build_model(&cfg_v)?;
        match time_domain(&cfg_v, model, &lin, &as_model, td.record, td.wind, &second)? {
            TdOutcome::Done(r) => {
                row.std_y_td_nonlinear = Some(r.sigma[0]);
                row.std_z_td_nonlinear = Some(r.sigma[1]);
                row.std_theta_half_b_td_nonlinear = Some(r.sigma[2] * half_b);
                Ok(None)
            }
            TdOutcome::Diverged(e) => Ok(Some(format!(
                "V = {v} m/s: the nonlinear time domain diverged: {e}"
            ))),
            TdOutcome::NoWind(e) => Ok(Some(format!("V = {v} m/s: time domain not run: {e}"))),
        }
    }
}
