//! von Kármán turbulence (model-spec §7): target spectra, the Davenport admittance and
//! time series by the spectral representation method.
//!
//! Spectra, with the reduced frequency f̂ = f·L/V (f \[Hz\], L integral length scale \[m\],
//! V mean speed [m/s]); von Kármán (Proc. Natl Acad. Sci. 34, 1948) in the form of
//! ESDU 74031 / model-spec §7:
//! - f·S_u/σ_u² = 4f̂ / (1 + 70.8 f̂²)^(5/6),
//! - f·S_w/σ_w² = 4f̂ (1 + 755.2 f̂²) / (1 + 283.2 f̂²)^(11/6).
//!
//! Generation: the spectral representation method of Shinozuka & Deodatis ("Simulation
//! of stochastic processes by spectral representation", Appl. Mech. Rev. 44(4), 1991),
//! x(t) = Σ_{k=1}^{N} sqrt(2 S(f_k) Δf) cos(2π f_k t + φ_k), f_k = k Δf, with independent
//! phases φ_k uniform on [0, 2π). With f_k on the grid of an FFT of length M and
//! Δf = 1/(M dt), the sum at t_j = j dt is the real part of an inverse FFT, so the series
//! costs O(M log M) instead of O(N M). The series is periodic with period 1/Δf = M dt; M is
//! chosen so that this period is at least the duration, i.e. the record never repeats
//! within the simulated time (see [`SpectralGrid`]).

use super::{Interpolation, TurbulenceConfig};
use super::{WindError, WindRecord};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::TAU;

/// Largest FFT length accepted (2^27 points ≈ 2 GiB of complex buffer), a guard against
/// a mistyped duration or time step.
const MAX_FFT_LEN: usize = 1 << 27;

/// ChaCha stream numbers of the u and w phases: one seed, two independent,
/// non-overlapping random streams (ChaCha's 64-bit stream id).
const STREAM_U: u64 = 1;
const STREAM_W: u64 = 2;

/// One-sided von Kármán PSD of the along-wind fluctuation u, S_u(f) [m²/s²/Hz], for f ≥ 0
/// \[Hz\], σ_u [m/s], integral length scale L \[m\], mean speed V [m/s]. ∫₀^∞ S_u df = σ_u²
/// (to the 0.02 % of the rounded constant 70.8).
pub fn von_karman_u(f: f64, sigma: f64, l: f64, v: f64) -> f64 {
    let fr = f * l / v;
    sigma * sigma * 4.0 * (l / v) / (1.0 + 70.8 * fr * fr).powf(5.0 / 6.0)
}

/// One-sided von Kármán PSD of the vertical fluctuation w, S_w(f) [m²/s²/Hz], for f ≥ 0
/// \[Hz\], σ_w [m/s], integral length scale L \[m\], mean speed V [m/s]. ∫₀^∞ S_w df = σ_w².
pub fn von_karman_w(f: f64, sigma: f64, l: f64, v: f64) -> f64 {
    let fr = f * l / v;
    let f2 = fr * fr;
    sigma * sigma * 4.0 * (l / v) * (1.0 + 755.2 * f2) / (1.0 + 283.2 * f2).powf(11.0 / 6.0)
}

/// The frequency grid of a generated record.
///
/// For `n` output intervals of `dt` (n = duration/dt, rounded up unless within 1e-9 of an
/// integer), the FFT length M is the smallest power of two with M ≥ n (so the period
/// M·dt ≥ duration: no repetition) and M ≥ N_req/(f_max dt) (so Δf ≤ f_max/N_req: at least
/// the requested `frequency_lines` up to f_max). The lines are f_k = kΔf, k = 1..=lines,
/// with lines = min(⌊f_max/Δf⌋, M/2 − 1): the Nyquist line, whose cosine is sampled only at
/// its crests, is left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralGrid {
    /// Output intervals n; the record has n + 1 samples t_j = j·dt covering [0, duration].
    pub intervals: usize,
    /// FFT length M (= period / dt).
    pub fft_len: usize,
    /// Line spacing Δf = 1/(M dt) \[Hz\].
    pub df: f64,
    /// Number of lines N.
    pub lines: usize,
}

impl SpectralGrid {
    /// The grid for `cfg` over `duration` \[s\] at `dt` \[s\]; checks the inputs.
    pub fn new(cfg: &TurbulenceConfig, duration: f64, dt: f64) -> Result<Self, WindError> {
        let bad = |m: String| Err(WindError::Turbulence(m));
        if !(dt.is_finite() && dt > 0.0) {
            return bad(format!("time step {dt} s must be positive"));
        }
        if !(duration.is_finite() && duration > 0.0) {
            return bad(format!("duration {duration} s must be positive"));
        }
        let nyquist = 0.5 / dt;
        let f_max = cfg.max_frequency.unwrap_or(nyquist);
        if !(f_max > 0.0 && f_max <= nyquist * (1.0 + 1e-12)) {
            return bad(format!(
                "max_frequency {f_max} Hz must be in (0, {nyquist}] (Nyquist of dt = {dt} s)"
            ));
        }
        if cfg.frequency_lines == 0 {
            return bad("frequency_lines must be at least 1".into());
        }
        let steps = duration / dt;
        let intervals = if (steps - steps.round()).abs() <= 1e-9 * steps.max(1.0) {
            steps.round()
        } else {
            steps.ceil()
        };
        let for_lines = (cfg.frequency_lines as f64 / (f_max * dt)).ceil();
        let need = intervals.max(for_lines).max(4.0);
        if need > MAX_FFT_LEN as f64 {
            return bad(format!(
                "record needs an FFT of {need} points (limit {MAX_FFT_LEN}): check duration and dt"
            ));
        }
        // need ≤ MAX_FFT_LEN, a power of two, so fft_len ≤ MAX_FFT_LEN.
        let fft_len = (need as usize).next_power_of_two();
        let df = 1.0 / (fft_len as f64 * dt);
        let lines = ((f_max / df * (1.0 + 1e-12)).floor() as usize).min(fft_len / 2 - 1);
        Ok(Self {
            intervals: intervals as usize,
            fft_len,
            df,
            lines,
        })
    }

    /// Line frequencies f_k = kΔf, k = 1..=lines \[Hz\].
    pub fn frequencies(&self) -> impl Iterator<Item = f64> + '_ {
        (1..=self.lines).map(move |k| k as f64 * self.df)
    }
}

/// Generate u and w turbulence over [0, duration] \[s\] at step `dt` \[s\] for mean speed
/// `mean_speed` V [m/s]: σ_u = I_u V, σ_w = I_w V, von Kármán spectra with L_u, L_w, on the
/// grid of [`SpectralGrid`], phases from `ChaCha8Rng::seed_from_u64(cfg.seed)` on stream 1
/// (u) and stream 2 (w). The record has linear interpolation and a constant V column.
///
/// The represented variance is Σ S(f_k)Δf, slightly below σ² because the spectrum above
/// f_max (the Nyquist frequency by default) is cut off.
pub fn generate(
    cfg: &TurbulenceConfig,
    mean_speed: f64,
    duration: f64,
    dt: f64,
) -> Result<WindRecord, WindError> {
    if !(mean_speed.is_finite() && mean_speed > 0.0) {
        return Err(WindError::Turbulence(format!(
            "mean speed {mean_speed} m/s must be positive"
        )));
    }
    for (name, value) in [
        ("intensity_u", cfg.intensity_u),
        ("intensity_w", cfg.intensity_w),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(WindError::Turbulence(format!(
                "{name} = {value} must be non-negative"
            )));
        }
    }
    for (name, value) in [
        ("length_scale_u", cfg.length_scale_u),
        ("length_scale_w", cfg.length_scale_w),
    ] {
        if !(value.is_finite() && value > 0.0) {
            return Err(WindError::Turbulence(format!(
                "{name} = {value} m must be positive"
            )));
        }
    }
    let grid = SpectralGrid::new(cfg, duration, dt)?;
    let v = mean_speed;
    let (sigma_u, sigma_w) = (cfg.intensity_u * v, cfg.intensity_w * v);
    let mut planner = FftPlanner::new();
    let ifft = planner.plan_fft_inverse(grid.fft_len);
    let series = |stream: u64, spectrum: &dyn Fn(f64) -> f64| -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        rng.set_stream(stream);
        let mut buf = vec![Complex::new(0.0, 0.0); grid.fft_len];
        for (k, f) in grid.frequencies().enumerate() {
            let amplitude = (2.0 * spectrum(f) * grid.df).sqrt();
            let phase = TAU * rng.gen::<f64>();
            buf[k + 1] = Complex::from_polar(amplitude, phase);
        }
        // Unnormalised inverse FFT: Σ_k c_k e^{+2πi k j/M}; its real part is the cosine sum.
        ifft.process(&mut buf);
        (0..=grid.intervals)
            .map(|j| buf[j % grid.fft_len].re)
            .collect()
    };
    let u = series(STREAM_U, &|f| {
        von_karman_u(f, sigma_u, cfg.length_scale_u, v)
    });
    let w = series(STREAM_W, &|f| {
        von_karman_w(f, sigma_w, cfg.length_scale_w, v)
    });
    let time = (0..=grid.intervals).map(|j| j as f64 * dt).collect();
    WindRecord::from_samples(
        time,
        vec![v; grid.intervals + 1],
        u,
        w,
        Interpolation::Linear,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ∫₀^∞ S df by the trapezoid rule in ln f from 1e-6 Hz to 1e4 Hz, plus the f^(−5/3)
    /// inertial-range tail beyond, plus the flat part below.
    fn integral(s: impl Fn(f64) -> f64) -> f64 {
        let (lo, hi, n) = (1e-6f64, 1e4f64, 200_000);
        let h = (hi / lo).ln() / n as f64;
        let mut sum = 0.0;
        for i in 0..=n {
            let f = lo * (i as f64 * h).exp();
            let wgt = if i == 0 || i == n { 0.5 } else { 1.0 };
            sum += wgt * s(f) * f * h;
        }
        sum + s(0.0) * lo + 1.5 * s(hi) * hi
    }

    #[test]
    fn spectra_integrate_to_the_variance() {
        let (sigma, l, v) = (3.0, 20.0, 30.0);
        let iu = integral(|f| von_karman_u(f, sigma, l, v)) / (sigma * sigma);
        let iw = integral(|f| von_karman_w(f, sigma, l, v)) / (sigma * sigma);
        assert!((iu - 1.0).abs() < 1e-3, "u: {iu}");
        assert!((iw - 1.0).abs() < 1e-3, "w: {iw}");
        // Low-frequency limit S_u(0) = 4σ²L/V, and the reduced form f·S/σ² at f̂ = 1 from
        // the formulas of model-spec §7.
        assert!((von_karman_u(0.0, sigma, l, v) - 4.0 * sigma * sigma * l / v).abs() < 1e-12);
        let f1 = v / l;
        let ru = f1 * von_karman_u(f1, sigma, l, v) / (sigma * sigma);
        let rw = f1 * von_karman_w(f1, sigma, l, v) / (sigma * sigma);
        assert!((ru - 4.0 / 71.8f64.powf(5.0 / 6.0)).abs() < 1e-12);
        assert!((rw - 4.0 * 756.2 / 284.2f64.powf(11.0 / 6.0)).abs() < 1e-12);
    }

    fn cfg(seed: u64) -> TurbulenceConfig {
        TurbulenceConfig {
            intensity_u: 0.1,
            intensity_w: 0.05,
            length_scale_u: 20.0,
            length_scale_w: 20.0,
            seed,
            max_frequency: None,
            frequency_lines: 4096,
        }
    }

    #[test]
    fn grid_never_repeats_within_duration_and_honours_lines() {
        let c = cfg(1);
        for (duration, dt) in [
            (60.0, 0.005),
            (600.0, 0.05),
            (0.3, 0.1),
            (1000.0, 0.01),
            (7.0, 0.5),
        ] {
            let g = SpectralGrid::new(&c, duration, dt).unwrap();
            assert!(
                g.fft_len as f64 * dt >= duration,
                "period {} < {duration}",
                g.fft_len as f64 * dt
            );
            assert!((1.0 / g.df - g.fft_len as f64 * dt).abs() < 1e-9 * duration);
            assert!(g.intervals as f64 * dt >= duration - 1e-9);
            assert!(g.lines >= c.frequency_lines.min(g.fft_len / 2 - 1));
            assert!(g.lines < g.fft_len / 2);
        }
        let g = SpectralGrid::new(&cfg(1), 60.0, 0.005).unwrap();
        assert_eq!(g.intervals, 12_000);
        assert_eq!(g.fft_len, 16_384);
        let capped = TurbulenceConfig {
            max_frequency: Some(5.0),
            ..cfg(1)
        };
        let g = SpectralGrid::new(&capped, 60.0, 0.005).unwrap();
        assert!(g.lines as f64 * g.df <= 5.0 && (g.lines + 1) as f64 * g.df > 5.0);
        let too_high = TurbulenceConfig {
            max_frequency: Some(150.0),
            ..cfg(1)
        };
        assert!(SpectralGrid::new(&too_high, 60.0, 0.005).is_err());
        assert!(SpectralGrid::new(&cfg(1), -1.0, 0.005).is_err());
        assert!(generate(&cfg(1), 0.0, 10.0, 0.01).is_err());
    }

    #[test]
    fn record_shape_and_zero_intensity() {
        let r = generate(&cfg(3), 25.0, 10.0, 0.01).unwrap();
        assert_eq!(r.time.len(), 1001);
        assert_eq!(r.interpolation, Interpolation::Linear);
        assert!(r.mean_speed.iter().all(|&v| v == 25.0));
        assert!((r.time[1000] - 10.0).abs() < 1e-12);
        let calm = TurbulenceConfig {
            intensity_u: 0.0,
            intensity_w: 0.0,
            ..cfg(3)
        };
        let r = generate(&calm, 25.0, 10.0, 0.01).unwrap();
        assert!(r.u.iter().chain(&r.w).all(|&x| x == 0.0));
    }
}
