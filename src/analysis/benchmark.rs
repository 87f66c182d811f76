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

use super::buffeting::{
    simulate_std, spectral_response, von_karman_u, von_karman_w, SpectralStats,
};
use super::modal::{modes_at, Dof, Mode};
use super::{config_at, flutter, linearize, AnalysisError};
use crate::aero::admittance::davenport;
use crate::config::Config;
use crate::section::build_model;
use crate::wind::{WindError, WindField};
use serde::Serialize;

/// The wind of a configuration over a duration [s] (the CLI passes the crate's generator).
pub type WindSource<'a> = &'a dyn Fn(&Config, f64) -> Result<Box<dyn WindField>, WindError>;

/// Benchmark settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// Mean wind speeds [m/s].
    pub speeds: Vec<f64>,
    /// Target relative standard error of the time-domain σ̂ [-]; sets the record length.
    pub target_error: f64,
    /// Longest analysed record [s] (the achieved error is reported).
    pub max_duration: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            speeds: vec![15.0, 30.0, 45.0, 60.0, 75.0],
            target_error: 0.02,
            max_duration: 36_000.0,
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
    /// Heave natural frequency [Hz] and damping ratio [-] (absent when overdamped).
    pub f_heave: Option<f64>,
    pub zeta_heave: Option<f64>,
    /// Torsion natural frequency [Hz] and damping ratio [-].
    pub f_torsion: Option<f64>,
    pub zeta_torsion: Option<f64>,
    /// σ_z [m] time domain and frequency domain (with the Davenport admittance).
    pub std_z_td: Option<f64>,
    pub std_z_fd: Option<f64>,
    /// σ_θ·B/2 [m] time domain and frequency domain (with the Davenport admittance).
    pub std_theta_half_b_td: Option<f64>,
    pub std_theta_half_b_fd: Option<f64>,
    /// Frequency-domain σ_z [m] and σ_θ·B/2 [m] of the model as simulated (no admittance
    /// beyond the model's own): the reference of the time-domain numbers.
    pub std_z_fd_model: Option<f64>,
    pub std_theta_half_b_fd_model: Option<f64>,
    /// Relative standard error [-] of the time-domain σ̂_z and σ̂_θ, from B_e and T.
    pub td_standard_error_z: Option<f64>,
    pub td_standard_error_theta: Option<f64>,
    /// Analysed time-domain record length [s] (after the transient).
    pub td_duration: Option<f64>,
}

/// The benchmark result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Benchmark {
    /// Flutter speed [m/s] and frequency [Hz] of the configured model.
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
        let model = build_model(&cfg_v)?;
        let lin = linearize(&model);
        let half_b = 0.5 * model.aero.qstc.chord;
        let chord = model.aero.qstc.chord;
        let (su, sw) = (turb.intensity_u * v, turb.intensity_w * v);
        let psd = |f: f64| {
            [
                von_karman_u(f, su, turb.length_scale_u, v) / (v * v),
                von_karman_w(f, sw, turb.length_scale_w, v) / (v * v),
            ]
        };
        // the reference: quasi-steady buffeting (buffeting RMs off) times the exact Davenport
        // |χ|²; the time domain applies Davenport through its minimum-phase buffeting RM, so
        // the model's own spectrum (`as_model`) carries the fitted one
        let quasi_steady = linearize(&build_model(
            &cfg_v
                .clone()
                .with_overrides(&["aero.rm.buffeting=false".into()])?,
        )?);
        let with_admittance = spectral_response(
            &quasi_steady,
            &|f| psd(f).map(|s| s * davenport(f, chord, v)),
            f_max,
        );
        let as_model: SpectralStats = spectral_response(&lin, &psd, f_max);
        row.std_z_fd = Some(with_admittance.sigma[1]);
        row.std_theta_half_b_fd = Some(with_admittance.sigma[2] * half_b);
        row.std_z_fd_model = Some(as_model.sigma[1]);
        row.std_theta_half_b_fd_model = Some(as_model.sigma[2] * half_b);
        if let (Some(source), false) = (wind, td_failed) {
            let be = as_model.bandwidth[1].min(as_model.bandwidth[2]);
            let duration = (1.0 / (4.0 * settings.target_error.powi(2) * be))
                .clamp(600.0, settings.max_duration)
                .ceil();
            let slowest = super::eigen::eigenvalues(&lin.a)?
                .iter()
                .filter(|l| l.im > 0.0)
                .map(|l| -l.re)
                .fold(f64::INFINITY, f64::min);
            let transient = (10.0 / slowest).ceil();
            let total = transient + duration;
            // enough frequency lines that the synthetic record does not repeat within it
            let lines = ((f_max * total).log2().ceil().exp2() as usize).max(turb.frequency_lines);
            let cfg_td = cfg_v.clone().with_overrides(&[
                format!("run.duration={total:?}"),
                format!("wind.turbulence.frequency_lines={lines}"),
            ])?;
            match source(&cfg_td, total) {
                Ok(w) => match simulate_std(model, &cfg_td.run, w.as_ref(), transient, duration) {
                    Ok(rec) => {
                        row.std_z_td = Some(rec.sigma[1]);
                        row.std_theta_half_b_td = Some(rec.sigma[2] * half_b);
                        row.td_standard_error_z = Some(as_model.sigma_error(1, rec.duration));
                        row.td_standard_error_theta = Some(as_model.sigma_error(2, rec.duration));
                        row.td_duration = Some(rec.duration);
                    }
                    // linearly stable but the nonlinear, turbulent run diverges (close to
                    // flutter): the row says so, the other speeds still run
                    Err(AnalysisError::Simulation(e)) => {
                        row.status = format!("time domain diverged: {e}");
                    }
                    Err(e) => return Err(e),
                },
                Err(e) => {
                    notes.push(format!("time domain not run: {e}"));
                    td_failed = true;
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
