//! "Measured" records made by a truth model, for validating the workflow (tests,
//! benchmark, example): the truth configuration is integrated at a finer time step than
//! the workflow uses, driven by its harmonic gusts plus von Kármán turbulence (the crate's
//! generator, [`crate::wind::turbulence::generate`]), sampled at the record rate,
//! optionally delayed (a sensor lag: a decoy outside the effect library), and given
//! coloured sensor noise.

use super::{DiagnoseError, MeasuredRecord};
use crate::config::{Config, Interpolation};
use crate::run::run_with_wind;
use crate::wind::turbulence::generate;
use crate::wind::{HarmonicGust, TurbulenceConfig, WindRecord};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How to make a synthetic record.
#[derive(Debug, Clone)]
pub struct TruthSpec {
    /// The truth model (its `wind.mean_speed` and `wind.harmonics` are used; its `run`
    /// settings are replaced).
    pub truth: Config,
    /// Record length \[s\].
    pub duration: f64,
    /// Record sample interval \[s\] (the workflow's time step).
    pub dt: f64,
    /// Truth integration steps per record sample (≥ 2 gives a finer step than the workflow).
    pub oversample: usize,
    /// Turbulence intensities I_u, I_w [-] and integral length scale \[m\].
    pub intensity_u: f64,
    pub intensity_w: f64,
    pub length_scale: f64,
    /// Highest turbulence frequency \[Hz\].
    pub turbulence_max_frequency: f64,
    /// Sensor noise standard deviation as a fraction of each channel's standard deviation [-].
    pub noise_fraction: f64,
    /// Correlation time of the AR(1) sensor noise \[s\] (coloured noise).
    pub noise_correlation_time: f64,
    /// Sensor time lag \[s\] on the response channels (0 = none).
    pub sensor_lag: f64,
    /// Response channels written.
    pub channels: Vec<String>,
    /// Seed of turbulence phases and noise.
    pub seed: u64,
}

impl TruthSpec {
    /// Defaults for the test cases: 4× finer truth step, I_u 4 %, I_w 3 %, L 10 m,
    /// turbulence to 10 Hz, 3 % AR(1) noise with 0.05 s correlation time, z and θ.
    pub fn new(truth: Config, duration: f64, dt: f64, seed: u64) -> Self {
        Self {
            truth,
            duration,
            dt,
            oversample: 4,
            intensity_u: 0.04,
            intensity_w: 0.03,
            length_scale: 10.0,
            turbulence_max_frequency: 10.0,
            noise_fraction: 0.03,
            noise_correlation_time: 0.05,
            sensor_lag: 0.0,
            channels: vec!["z".into(), "theta".into()],
            seed,
        }
    }
}

/// AR(1) noise of unit variance with correlation time `tau` [s] at interval `dt` [s].
fn ar1(n: usize, dt: f64, tau: f64, rng: &mut impl Rng) -> Vec<f64> {
    let a = (-dt / tau).exp();
    let b = (1.0 - a * a).sqrt();
    let mut x = 0.0;
    (0..n)
        .map(|_| {
            // sum of 12 uniforms − 6: an exactly-bounded, very nearly Gaussian variate
            let g: f64 = (0..12).map(|_| rng.gen::<f64>()).sum::<f64>() - 6.0;
            x = a * x + b * g;
            x
        })
        .collect()
}

/// The u and w turbulence of `spec` at mean speed `v` [m/s], `n` samples at `dt` [s].
fn turbulence(
    spec: &TruthSpec,
    v: f64,
    dt: f64,
    n: usize,
) -> Result<(Vec<f64>, Vec<f64>), DiagnoseError> {
    let t = generate(
        &TurbulenceConfig {
            intensity_u: spec.intensity_u,
            intensity_w: spec.intensity_w,
            length_scale_u: spec.length_scale,
            length_scale_w: spec.length_scale,
            seed: spec.seed,
            max_frequency: Some(spec.turbulence_max_frequency),
            // the FFT length then follows from the duration alone (lines every 1/T)
            frequency_lines: 1,
        },
        v,
        dt * (n - 1) as f64,
        dt,
    )
    .map_err(|e| DiagnoseError::Invalid {
        path: "<synthetic>".into(),
        message: e.to_string(),
    })?;
    Ok((t.u, t.w))
}

/// Make the record described by `spec`.
pub fn synthesize(spec: &TruthSpec) -> Result<MeasuredRecord, DiagnoseError> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let v = spec.truth.wind.mean_speed;
    let fine_dt = spec.dt / spec.oversample as f64;
    let n_rec = (spec.duration / spec.dt).round() as usize + 1;
    let n_fine = (n_rec - 1) * spec.oversample + 1;
    // the turbulence phases on their own ChaCha streams of the seed (1 and 2), the sensor
    // noise on stream 0: independent; none generated for harmonic gusts only
    let (u, turb_w) = if spec.intensity_u == 0.0 && spec.intensity_w == 0.0 {
        (vec![0.0; n_fine], vec![0.0; n_fine])
    } else {
        turbulence(spec, v, fine_dt, n_fine)?
    };
    let gust = HarmonicGust::from_config(&spec.truth.wind.harmonics);
    let time: Vec<f64> = (0..n_fine).map(|k| k as f64 * fine_dt).collect();
    let w: Vec<f64> = time
        .iter()
        .zip(&turb_w)
        .map(|(t, tw)| gust.w(*t) + tw)
        .collect();
    let fine_wind =
        WindRecord::from_samples(time.clone(), vec![v; n_fine], u, w, Interpolation::Linear)
            .map_err(|e| DiagnoseError::Invalid {
                path: "<synthetic>".into(),
                message: e.to_string(),
            })?;
    let mut cfg = spec.truth.clone();
    cfg.wind.harmonics.clear();
    cfg.wind.turbulence = None;
    cfg.wind.csv = None;
    cfg.run.dt = fine_dt;
    cfg.run.substeps = 1;
    cfg.run.duration = fine_dt * (n_fine - 1) as f64;
    let out =
        run_with_wind(&cfg, &fine_wind, None).map_err(|e| DiagnoseError::Model(e.to_string()))?;
    if let Some(e) = out.diverged {
        return Err(DiagnoseError::Model(format!("truth model: {e}")));
    }
    let lag_samples = spec.sensor_lag / fine_dt;
    let mut channels = Vec::new();
    for name in &spec.channels {
        let fine = out
            .series
            .channel(name)
            .ok_or_else(|| DiagnoseError::Invalid {
                path: "<synthetic>".into(),
                message: format!("unknown channel `{name}`"),
            })?;
        // delayed reading x(t − τ), linear between fine samples, held at the start
        let delayed = |k: usize| {
            let pos = (k as f64 - lag_samples).max(0.0);
            let i = pos.floor() as usize;
            let frac = pos - i as f64;
            let j = (i + 1).min(n_fine - 1);
            fine[i] * (1.0 - frac) + fine[j] * frac
        };
        let mut x: Vec<f64> = (0..n_rec).map(|k| delayed(k * spec.oversample)).collect();
        let s = crate::signal::stats(&x).std;
        let noise = ar1(n_rec, spec.dt, spec.noise_correlation_time, &mut rng);
        x.iter_mut()
            .zip(noise)
            .for_each(|(xi, e)| *xi += spec.noise_fraction * s * e);
        channels.push((name.clone(), x));
    }
    let pick = |c: &[f64]| {
        (0..n_rec)
            .map(|k| c[k * spec.oversample])
            .collect::<Vec<f64>>()
    };
    let wind = WindRecord::from_samples(
        (0..n_rec).map(|k| k as f64 * spec.dt).collect(),
        vec![v; n_rec],
        pick(&fine_wind.u),
        pick(&fine_wind.w),
        Interpolation::Linear,
    )
    .map_err(|e| DiagnoseError::Invalid {
        path: "<synthetic>".into(),
        message: e.to_string(),
    })?;
    Ok(MeasuredRecord {
        origin: format!("synthetic (seed {})", spec.seed),
        dt: spec.dt,
        wind,
        channels,
    })
}

/// A test dataset with BB3-like curvature of the static coefficients and a B1_θ that grows
/// with the mean angle (so angle scheduling matters with QSTC alone), chord 1.17 m:
/// C_L = 0.1 + 3.25α + 12α², C_M = 0.02 + 1.1α + 3.5α², C_D = 0.04 + 0.3α² (α in rad),
/// tabulated every degree on −4°..10°; B1/B = (0, 0.5, 0.6 → 1.5). Values are analytic
/// (made for validation, not measured); it has no flutter derivatives or admittances, so
/// its own RM bank is empty.
pub fn test_dataset_toml() -> String {
    let angles: Vec<f64> = (-4..=10).map(|a| a as f64).collect();
    let list = |f: &dyn Fn(f64) -> f64| {
        angles
            .iter()
            .map(|a| format!("{:.8}", f(a.to_radians())))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let prov = vec!["\"analytic\""; angles.len()].join(", ");
    let b1_angles = [-4.0, 0.0, 3.0, 6.0, 10.0];
    let b1_theta = [0.6, 0.6, 0.8, 1.2, 1.5];
    format!(
        "# Validation dataset of the diagnose workflow (analytic curves, not measured data).\n\
         name = \"diagnose-test\"\nsource = \"aerodeck diagnose validation: analytic BB3-like curves\"\nchord = 1.17\n\n\
         [static_coefficients]\nangle_deg = [{}]\ndrag = [{}]\nlift = [{}]\nmoment = [{}]\nprovenance = [{}]\n\n\
         [b1]\nangle_deg = [{}]\ny = [0, 0, 0, 0, 0]\nz = [0.5, 0.5, 0.5, 0.5, 0.5]\ntheta = [{}]\nprovenance = [{}]\n",
        angles.iter().map(|a| format!("{a:.1}")).collect::<Vec<_>>().join(", "),
        list(&|a| 0.04 + 0.3 * a * a),
        list(&|a| 0.1 + 3.25 * a + 12.0 * a * a),
        list(&|a| 0.02 + 1.1 * a + 3.5 * a * a),
        prov,
        b1_angles.map(|a| format!("{a:.1}")).join(", "),
        b1_theta.map(|a| format!("{a}")).join(", "),
        ["\"analytic\""; 5].join(", "),
    )
}
