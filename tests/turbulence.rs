//! Statistics of generated von Kármán turbulence against its target (model-spec §7).
//!
//! Error bands are computed, not guessed, for a Gaussian process:
//! - standard deviation: relative standard error sqrt(1/(2 N_eff)), N_eff = 2·B_s·T with
//!   B_s = (∫S df)²/∫S² df (Bendat & Piersol §8.2; `signal::effective_samples`);
//! - Welch band averages: the relative standard error of `Psd::band_average`, from the
//!   number of overlapping Hann segments (Welch 1967) and the leakage correlation of the
//!   bins in the band.
//!
//! Every comparison must fall within 4 of its standard errors. The spectral representation
//! method has deterministic amplitudes, so its estimates scatter less than a Gaussian
//! process's: over a full FFT period the sample variance equals Σ S(f_k)Δf exactly, and
//! band averages typically fall within 1 SE. The Gaussian bands are therefore conservative.

use aerodeck::config::{TurbulenceConfig, WindConfig};
use aerodeck::signal::{effective_samples, stats, welch};
use aerodeck::wind::turbulence::{generate, von_karman_u, von_karman_w, SpectralGrid};
use aerodeck::wind::{Wind, WindField};

const SEGMENT: usize = 4096;
const Z_MAX: f64 = 4.0;

fn config(seed: u64) -> TurbulenceConfig {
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

/// ∫ S df over the band the lines f_k = kΔf represent, [Δf/2, (N + 1/2)Δf], by the
/// trapezoid rule on Δf/8 steps.
fn band_limited_variance(s: &dyn Fn(f64) -> f64, grid: &SpectralGrid) -> f64 {
    let h = grid.df / 8.0;
    let steps = 8 * grid.lines;
    let f0 = 0.5 * grid.df;
    (0..=steps)
        .map(|i| (if i == 0 || i == steps { 0.5 } else { 1.0 }) * s(f0 + i as f64 * h))
        .sum::<f64>()
        * h
}

struct Component<'a> {
    name: &'a str,
    series: &'a [f64],
    sigma_nominal: f64,
    spectrum: Box<dyn Fn(f64) -> f64 + 'a>,
}

fn check_statistics(v: f64, duration: f64, dt: f64) {
    let cfg = config(11);
    let record = generate(&cfg, v, duration, dt).unwrap();
    let grid = SpectralGrid::new(&cfg, duration, dt).unwrap();
    let record_len = record.time.len() as f64 * dt;
    let period = grid.fft_len as f64 * dt;
    eprintln!(
        "V = {v} m/s: {} samples, dt = {dt} s, FFT {} (period {period} s), {} lines, Δf = {:.3e} Hz",
        record.time.len(),
        grid.fft_len,
        grid.lines,
        grid.df
    );
    let (su, sw) = (cfg.intensity_u * v, cfg.intensity_w * v);
    let components = [
        Component {
            name: "u",
            series: &record.u,
            sigma_nominal: su,
            spectrum: Box::new(move |f| von_karman_u(f, su, cfg.length_scale_u, v)),
        },
        Component {
            name: "w",
            series: &record.w,
            sigma_nominal: sw,
            spectrum: Box::new(move |f| von_karman_w(f, sw, cfg.length_scale_w, v)),
        },
    ];
    for c in &components {
        // Standard deviation against the band-limited target.
        let sigma_bl = band_limited_variance(&*c.spectrum, &grid).sqrt();
        let lines: Vec<f64> = grid.frequencies().map(|f| (c.spectrum)(f)).collect();
        let n_eff = effective_samples(&lines, grid.df, record_len);
        let se = (1.0 / (2.0 * n_eff)).sqrt();
        let sigma = stats(c.series).std;
        let deficit = 1.0 - sigma_bl / c.sigma_nominal;
        eprintln!(
            "  σ_{}: {sigma:.5} m/s, I·V = {:.5}, band-limited {sigma_bl:.5} (cut-off deficit {:.2} %), \
             N_eff = {n_eff:.0}, SE = {:.3} %, error {:+.3} % = {:+.2} SE",
            c.name,
            c.sigma_nominal,
            100.0 * deficit,
            100.0 * se,
            100.0 * (sigma / sigma_bl - 1.0),
            (sigma / sigma_bl - 1.0) / se
        );
        assert!(
            (sigma / sigma_bl - 1.0).abs() < Z_MAX * se,
            "σ_{} off the band-limited target",
            c.name
        );
        assert!(
            (sigma / c.sigma_nominal - 1.0).abs() < deficit + Z_MAX * se,
            "σ_{} off I·V",
            c.name
        );
        assert!(deficit > 0.0 && deficit < 0.05, "cut-off deficit {deficit}");

        // Welch spectrum in bands of 1/5 decade from 4 bins to 0.8 × Nyquist.
        let psd = welch(c.series, 1.0 / dt, SEGMENT, 0.5);
        let (lo, hi) = (4.0 * psd.resolution(), 0.8 * 0.5 / dt);
        let bands = (5.0 * (hi / lo).log10()).floor() as usize;
        let mut worst: f64 = 0.0;
        for b in 0..bands {
            let f_lo = lo * 10f64.powf(b as f64 / 5.0);
            let f_hi = lo * 10f64.powf((b + 1) as f64 / 5.0);
            let band = psd.band_average(f_lo, f_hi).unwrap();
            let bins: Vec<f64> = psd
                .freq
                .iter()
                .copied()
                .filter(|&f| f >= f_lo && f < f_hi)
                .collect();
            assert_eq!(bins.len(), band.bins);
            let target = bins.iter().map(|&f| (c.spectrum)(f)).sum::<f64>() / bins.len() as f64;
            let z = (band.density / target - 1.0) / band.relative_std_error;
            worst = worst.max(z.abs());
            assert!(
                z.abs() < Z_MAX,
                "S_{} band {f_lo:.4}–{f_hi:.4} Hz: {:.4e} vs {target:.4e} ({z:+.2} SE, SE {:.2} %)",
                c.name,
                band.density,
                100.0 * band.relative_std_error
            );
        }
        eprintln!(
            "  S_{}: {bands} bands, {} segments (K_eff {:.1}, bin SE {:.1} %), worst band {worst:.2} SE",
            c.name,
            psd.segments,
            psd.effective_averages(),
            100.0 * psd.relative_std_error()
        );
    }

    // u and w are independent: their correlation coefficient is zero within its error,
    // var(r) = ∫S_u S_w df / (2 T σ_u² σ_w²) for independent Gaussian processes.
    let (u, w) = (&record.u, &record.w);
    let (mu, mw) = (stats(u).mean, stats(w).mean);
    let cov = u
        .iter()
        .zip(w)
        .map(|(a, b)| (a - mu) * (b - mw))
        .sum::<f64>()
        / u.len() as f64;
    let r = cov / (stats(u).std * stats(w).std);
    let (vu, vw) = (su * su, sw * sw);
    let cross: f64 = grid
        .frequencies()
        .map(|f| (components[0].spectrum)(f) * (components[1].spectrum)(f))
        .sum::<f64>()
        * grid.df;
    let se_r = (cross / (2.0 * record_len * vu * vw)).sqrt();
    eprintln!("  corr(u, w) = {r:+.4} (SE {se_r:.4})");
    assert!(r.abs() < Z_MAX * se_r);
}

#[test]
fn full_period_record_at_30_m_s_matches_von_karman() {
    // 2^17 samples at 0.05 s: the FFT period, ≈ 6554 s ≈ 9800 integral time scales L/V.
    let dt = 0.05;
    check_statistics(30.0, ((1 << 17) - 1) as f64 * dt, dt);
}

#[test]
fn partial_period_record_at_15_m_s_matches_von_karman() {
    // 3000 s at 0.05 s: 60 001 samples, 92 % of the 65 536-point FFT period.
    check_statistics(15.0, 3000.0, 0.05);
}

#[test]
fn same_seed_same_series_other_seed_other_series() {
    let a = generate(&config(5), 30.0, 200.0, 0.02).unwrap();
    let b = generate(&config(5), 30.0, 200.0, 0.02).unwrap();
    assert_eq!(a, b);
    let c = generate(&config(6), 30.0, 200.0, 0.02).unwrap();
    let rms = |x: &[f64], y: &[f64]| {
        (x.iter().zip(y).map(|(p, q)| (p - q) * (p - q)).sum::<f64>() / x.len() as f64).sqrt()
    };
    // Independent series differ by about sqrt(2)·σ in RMS.
    assert!(rms(&a.u, &c.u) > 0.5 * stats(&a.u).std);
    assert!(rms(&a.w, &c.w) > 0.5 * stats(&a.w).std);
}

#[test]
fn wind_from_config_adds_gusts_and_turbulence() {
    let text = r#"
        mean_speed = 20.0
        [[harmonics]]
        frequency = 1.5
        amplitude = 0.4
        [turbulence]
        intensity_u = 0.08
        intensity_w = 0.04
        seed = 9
    "#;
    let cfg: WindConfig = toml::from_str(text).unwrap();
    let wind = Wind::from_config(&cfg, 30.0, 0.01).unwrap();
    let turb = generate(cfg.turbulence.as_ref().unwrap(), 20.0, 30.0, 0.01).unwrap();
    for &t in &[0.0, 0.013, 7.5, 29.99, 30.0] {
        let s = wind.at(t);
        let f = turb.at(t);
        let gust = 0.4 * (std::f64::consts::TAU * 1.5 * t).sin();
        assert_eq!(s.mean_speed, 20.0);
        assert!((s.u - f.u).abs() < 1e-12);
        assert!((s.w - (gust + f.w)).abs() < 1e-12);
    }
}

#[test]
fn recorded_wind_round_trips_through_csv() {
    let turb = generate(&config(2), 25.0, 20.0, 0.05).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("turb.csv");
    turb.write_csv(&path).unwrap();
    let cfg = WindConfig {
        mean_speed: 99.0,
        harmonics: vec![],
        turbulence: None,
        csv: Some(path),
        interpolation: aerodeck::config::Interpolation::Linear,
    };
    let wind = Wind::from_config(&cfg, 20.0, 0.05).unwrap();
    for &t in &[0.0, 0.025, 3.3, 19.99] {
        assert_eq!(wind.at(t), turb.at(t));
    }
}
