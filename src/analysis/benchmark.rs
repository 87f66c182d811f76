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

/// IABSE TG3.1 step 11c (model-spec §8): the frequency domain straight from the dataset's
/// flutter derivatives at the mounting angle (p-k, no RM), quasi-steady buffeting from u and
/// w times Davenport's amplitude admittance on every term.
pub mod step_11c {
    use super::super::derivative_fd::Buffeting;
    use super::super::pk::FlutterSection;
    use super::AnalysisError;
    use crate::aero::derivatives::{motion_transfer, qstc_admittance, FlutterDerivatives};
    use crate::aero::StaticCoefficients;
    use crate::config::Config;
    use crate::structure::Structure;
    use nalgebra::Complex;
    use serde::Serialize;
    use std::f64::consts::TAU;

    /// Speeds [m/s] of the torsional-mode table and of the response table (model-spec §8).
    pub const MODE_SPEEDS: [f64; 3] = [45.0, 60.0, 72.0];
    pub const RESPONSE_SPEEDS: [f64; 4] = [15.0, 30.0, 45.0, 60.0];
    /// Continuation step of the p-k mode tracking [m/s].
    const TRACK_STEP: f64 = 0.5;

    /// Torsional mode at one speed.
    #[derive(Debug, Clone, PartialEq, Serialize)]
    pub struct TorsionRow {
        /// Mean wind speed [m/s].
        #[serde(rename = "V")]
        pub v: f64,
        /// |Im λ|/2π [Hz].
        pub frequency: f64,
        /// −Re λ/|λ| [-] (negative above flutter).
        pub damping_ratio: f64,
    }

    /// Frequency-domain standard deviations at one speed [m].
    #[derive(Debug, Clone, PartialEq, Serialize)]
    pub struct ResponseRow {
        #[serde(rename = "V")]
        pub v: f64,
        pub std_y_fd: f64,
        pub std_z_fd: f64,
        pub std_theta_half_b_fd: f64,
    }

    #[derive(Debug, Clone, PartialEq, Serialize)]
    pub struct Benchmark {
        /// p-k flutter speed [m/s] and frequency [Hz].
        pub flutter_speed: f64,
        pub flutter_frequency: f64,
        pub torsion: Vec<TorsionRow>,
        pub response: Vec<ResponseRow>,
        pub notes: Vec<String>,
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
    fn modes_at(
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

    /// Run step 11c for `cfg` (the `iabse-11c` case or a variant).
    pub fn run(cfg: &Config) -> Result<Benchmark, AnalysisError> {
        let turb =
            cfg.wind.turbulence.clone().ok_or_else(|| {
                AnalysisError::BadInput("the benchmark needs wind.turbulence".into())
            })?;
        let (sec, t, b) = section(cfg)?;
        let speeds: Vec<f64> = (1..=200).map(|k| k as f64).collect();
        let fl = sec.pk_flutter(&t, &speeds, 1e-3)?;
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
        for v in RESPONSE_SPEEDS {
            if v >= fl.speed {
                notes.push(format!("V = {v} m/s: above the flutter speed, no response"));
                continue;
            }
            let modes: Vec<Complex<f64>> = modes_at(&sec, &t, v)?.into_iter().flatten().collect();
            let (su, sw) = (turb.intensity_u * v, turb.intensity_w * v);
            let psd = |f: f64| {
                [
                    crate::wind::turbulence::von_karman_u(f, su, turb.length_scale_u, v) / (v * v),
                    crate::wind::turbulence::von_karman_w(f, sw, turb.length_scale_w, v) / (v * v),
                ]
            };
            let stats = sec.buffeting_response(&t, &b, v, &psd, &modes, f_max)?;
            response.push(ResponseRow {
                v,
                std_y_fd: stats.sigma[0],
                std_z_fd: stats.sigma[1],
                std_theta_half_b_fd: stats.sigma[2] * half_b,
            });
        }
        notes.push(
            "time domain not run for 11c: it needs RMs identified on the Great Belt derivatives that are stable at every speed (issue 15 items 1-3)".into(),
        );
        Ok(Benchmark {
            flutter_speed: fl.speed,
            flutter_frequency: fl.frequency,
            torsion,
            response,
            notes,
        })
    }
}
