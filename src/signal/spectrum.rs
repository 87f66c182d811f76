//! Welch power spectral density estimates and their statistical errors.
//!
//! References: P. D. Welch, "The use of fast Fourier transform for the estimation of power
//! spectra", IEEE Trans. Audio Electroacoust. AU-15(2), 70–73, 1967; J. S. Bendat &
//! A. G. Piersol, *Random Data*, 4th ed., Wiley 2010, §8.2 (errors of mean-square
//! estimates) and §8.5 (errors of spectral estimates). The error formulas hold for a
//! Gaussian process whose spectrum is smooth on the scale of a few frequency bins.

use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::TAU;

/// One-sided power spectral density of a real series.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Bin frequencies k·fs/segment_len, k = 0..=segment_len/2 \[Hz\].
    pub freq: Vec<f64>,
    /// One-sided density [unit²/Hz]: Σ density·Δf over all bins equals the mean variance
    /// of the (mean-removed) segments.
    pub density: Vec<f64>,
    /// Number of averaged segments K.
    pub segments: usize,
    /// Segment length N \[samples\].
    pub segment_len: usize,
    /// Shift between segment starts D \[samples\].
    pub step: usize,
}

/// Average of a PSD over a frequency band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandAverage {
    /// Mean of the bin frequencies in the band \[Hz\].
    pub frequency: f64,
    /// Mean density over the band [unit²/Hz].
    pub density: f64,
    /// Number of bins averaged.
    pub bins: usize,
    /// Relative standard error of `density` [-].
    pub relative_std_error: f64,
}

/// Periodic Hann window of length n (the DFT-even form used for spectral analysis).
fn hann(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.5 - 0.5 * (TAU * i as f64 / n as f64).cos())
        .collect()
}

/// Welch PSD of `x` sampled at `fs` \[Hz\]: periodic-Hann-windowed segments of `segment_len`
/// samples overlapping by the fraction `overlap` (0 ≤ overlap < 1; 0.5 is the usual choice),
/// each with its mean removed; periodograms averaged, one-sided density scaling
/// (DC and Nyquist bins are not doubled).
///
/// # Panics
/// If `fs ≤ 0`, `segment_len < 2`, `x` is shorter than `segment_len`, or `overlap` is
/// outside [0, 1).
pub fn welch(x: &[f64], fs: f64, segment_len: usize, overlap: f64) -> Psd {
    assert!(fs > 0.0, "welch: sample rate must be positive");
    assert!(segment_len >= 2, "welch: segment_len must be at least 2");
    assert!(
        x.len() >= segment_len,
        "welch: series ({}) shorter than a segment ({segment_len})",
        x.len()
    );
    assert!(
        (0.0..1.0).contains(&overlap),
        "welch: overlap must be in [0, 1)"
    );
    let n = segment_len;
    let step = (((n as f64) * (1.0 - overlap)).round() as usize).clamp(1, n);
    let segments = (x.len() - n) / step + 1;
    let window = hann(n);
    let wss: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::new().plan_fft_forward(n);
    let bins = n / 2 + 1;
    let mut acc = vec![0.0; bins];
    let mut buf = vec![Complex::new(0.0, 0.0); n];
    for s in 0..segments {
        let seg = &x[s * step..s * step + n];
        let mean = seg.iter().sum::<f64>() / n as f64;
        for ((b, &v), &w) in buf.iter_mut().zip(seg).zip(&window) {
            *b = Complex::new((v - mean) * w, 0.0);
        }
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
    }
    let scale = 1.0 / (fs * wss * segments as f64);
    let density = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || 2 * k == n { 1.0 } else { 2.0 };
            one_sided * a * scale
        })
        .collect();
    let freq = (0..bins).map(|k| k as f64 * fs / n as f64).collect();
    Psd {
        freq,
        density,
        segments,
        segment_len: n,
        step,
    }
}

impl Psd {
    /// Frequency resolution Δf = fs/N \[Hz\].
    pub fn resolution(&self) -> f64 {
        self.freq[1] - self.freq[0]
    }

    /// Σ density·Δf: the variance the estimate holds \[unit²\].
    pub fn variance(&self) -> f64 {
        self.density.iter().sum::<f64>() * self.resolution()
    }

    /// Squared normalised cross-spectral window ρ(s, d) between bin k of one segment and
    /// bin k + d of the segment s steps later (Gaussian, locally white process):
    /// |Σ_n w_n w_{n+sD} e^{−2πi d n/N}|² / (Σ w_n²)². For s = 0 this is the correlation of
    /// neighbouring bins; for d = 0 it is Welch's overlap correlation (his eq. for the
    /// variance of overlapped estimates).
    fn window_correlation(&self, s: usize, d: usize) -> f64 {
        let n = self.segment_len;
        let shift = s * self.step;
        if shift >= n {
            return 0.0;
        }
        let w = hann(n);
        let wss: f64 = w.iter().map(|v| v * v).sum();
        let (mut re, mut im) = (0.0, 0.0);
        for i in 0..n - shift {
            let p = w[i] * w[i + shift];
            let phase = TAU * (d * i) as f64 / n as f64;
            re += p * phase.cos();
            im -= p * phase.sin();
        }
        (re * re + im * im) / (wss * wss)
    }

    /// Effective number of independent averages per bin,
    /// K_eff = K / [1 + 2 Σ_{s=1}^{K−1} (1 − s/K) ρ(s)], with ρ(s) the squared overlap
    /// correlation of windows s steps apart (Welch 1967). For the Hann window at 50 %
    /// overlap Σ w_n w_{n+N/2} / Σ w_n² = 1/6, so ρ(1) = 1/36 and ρ(s ≥ 2) = 0: K_eff ≈ 18K/19,
    /// against K/2 independent averages without overlap from the same record.
    pub fn effective_averages(&self) -> f64 {
        let k = self.segments as f64;
        let sum: f64 = (1..self.segments)
            .map(|s| (1.0 - s as f64 / k) * self.window_correlation(s, 0))
            .take_while(|&c| c > 0.0)
            .sum();
        k / (1.0 + 2.0 * sum)
    }

    /// Relative standard error of one bin's density, 1/sqrt(K_eff)
    /// ([`Psd::effective_averages`]; Bendat & Piersol §8.5.4: ε_r = 1/sqrt(n_d)). DC and
    /// Nyquist bins are real-valued and have √2 times this error.
    pub fn relative_std_error(&self) -> f64 {
        1.0 / self.effective_averages().sqrt()
    }

    /// Mean density over the bins with f_lo ≤ f < f_hi \[Hz\], excluding DC and Nyquist; None
    /// if the band holds no such bin. Its relative standard error accounts for the
    /// correlation of neighbouring bins (Hann leakage) and of overlapping segments:
    /// var/S² = (1/(K m)²) Σ_{a,b segments} Σ_{k,l bins} ρ(|a−b|, |k−l|).
    pub fn band_average(&self, f_lo: f64, f_hi: f64) -> Option<BandAverage> {
        let last = self.freq.len() - 1;
        let nyquist_bin = if self.segment_len.is_multiple_of(2) {
            last
        } else {
            usize::MAX
        };
        let idx: Vec<usize> = (1..=last)
            .filter(|&k| k != nyquist_bin && self.freq[k] >= f_lo && self.freq[k] < f_hi)
            .collect();
        if idx.is_empty() {
            return None;
        }
        let m = idx.len();
        let k = self.segments;
        let mut var = 0.0;
        for s in 0..k {
            // Segments this far apart no longer overlap: ρ = 0 for every bin offset.
            if s * self.step >= self.segment_len {
                break;
            }
            let seg_pairs = if s == 0 {
                k as f64
            } else {
                2.0 * (k - s) as f64
            };
            for d in 0..m {
                let c = self.window_correlation(s, d);
                let bin_pairs = if d == 0 {
                    m as f64
                } else {
                    2.0 * (m - d) as f64
                };
                var += seg_pairs * bin_pairs * c;
                // The Hann cross-window spectrum decays fast with d; stop when negligible.
                if d >= 2 && c < 1e-8 {
                    break;
                }
            }
        }
        var /= (k * m) as f64 * (k * m) as f64;
        let density = idx.iter().map(|&i| self.density[i]).sum::<f64>() / m as f64;
        let frequency = idx.iter().map(|&i| self.freq[i]).sum::<f64>() / m as f64;
        Some(BandAverage {
            frequency,
            density,
            bins: m,
            relative_std_error: var.sqrt(),
        })
    }
}

/// Effective number of independent samples in a record of `duration` \[s\] of a Gaussian
/// process with one-sided spectrum `density` sampled every `df` \[Hz\]:
/// N_eff = 2·B_s·T, with the statistical bandwidth B_s = (∫S df)² / ∫S² df (Bendat &
/// Piersol §8.2.1). The variance estimate then has relative variance 2/N_eff, and the
/// standard deviation estimate a relative standard error sqrt(1/(2·N_eff)).
pub fn effective_samples(density: &[f64], df: f64, duration: f64) -> f64 {
    let s1: f64 = density.iter().sum::<f64>() * df;
    let s2: f64 = density.iter().map(|s| s * s).sum::<f64>() * df;
    2.0 * duration * s1 * s1 / s2
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn white(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        // Box–Muller Gaussian samples.
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let (a, b): (f64, f64) = (rng.gen::<f64>().max(1e-300), rng.gen());
                sigma * (-2.0 * a.ln()).sqrt() * (TAU * b).cos()
            })
            .collect()
    }

    #[test]
    fn hann_half_overlap_matches_welch_1967() {
        let psd = welch(&vec![0.0; 1024 * 101], 10.0, 1024, 0.5);
        assert_eq!((psd.segments, psd.step), (201, 512));
        assert!((psd.window_correlation(1, 0) - 1.0 / 36.0).abs() < 1e-12);
        assert_eq!(psd.window_correlation(2, 0), 0.0);
        assert!((psd.window_correlation(0, 1) - 4.0 / 9.0).abs() < 1e-12);
        assert!((psd.window_correlation(0, 2) - 1.0 / 36.0).abs() < 1e-12);
        let k = 201.0;
        let expected = k / (1.0 + 2.0 * (1.0 - 1.0 / k) / 36.0);
        assert!((psd.effective_averages() - expected).abs() < 1e-9);
    }

    #[test]
    fn white_noise_level_variance_and_error() {
        let (fs, sigma) = (50.0, 2.0);
        let x = white(1 << 17, sigma, 7);
        let psd = welch(&x, fs, 512, 0.5);
        let var = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        // Parseval: ∫S df = variance, to the mean-removal of each segment (≈ 1/N).
        assert!(
            (psd.variance() / var - 1.0).abs() < 0.01,
            "{} vs {var}",
            psd.variance()
        );
        let level = 2.0 * sigma * sigma / fs;
        // Scatter of the single-bin estimates agrees with 1/sqrt(K_eff).
        let interior = &psd.density[1..psd.density.len() - 1];
        let rel: Vec<f64> = interior.iter().map(|s| s / level - 1.0).collect();
        let rms = (rel.iter().map(|r| r * r).sum::<f64>() / rel.len() as f64).sqrt();
        let se = psd.relative_std_error();
        assert!(
            (rms / se - 1.0).abs() < 0.15,
            "bin scatter {rms} vs predicted {se}"
        );
        // A band average stays within 4 of its standard errors.
        let band = psd.band_average(5.0, 20.0).unwrap();
        assert!(band.relative_std_error < se / 5.0);
        assert!(
            (band.density / level - 1.0).abs() < 4.0 * band.relative_std_error,
            "{band:?}"
        );
        // The scatter of many 8-bin bands agrees with their predicted error (bin correlation
        // 4/9 and 1/36 from the Hann leakage included).
        let df = psd.resolution();
        let z: Vec<f64> = (0..30)
            .map(|b| {
                let band = psd
                    .band_average((1.0 + 8.0 * b as f64) * df, (9.0 + 8.0 * b as f64) * df)
                    .unwrap();
                assert_eq!(band.bins, 8);
                (band.density / level - 1.0) / band.relative_std_error
            })
            .collect();
        let rms_z = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
        assert!((rms_z - 1.0).abs() < 0.3, "normalised band scatter {rms_z}");
    }

    #[test]
    fn sinusoid_power_lands_at_its_frequency() {
        let (fs, a, f0) = (100.0, 3.0, 12.5);
        let x: Vec<f64> = (0..8192)
            .map(|i| a * (TAU * f0 * i as f64 / fs).sin())
            .collect();
        let psd = welch(&x, fs, 1024, 0.5);
        assert!((psd.variance() - a * a / 2.0).abs() < 1e-6 * a * a);
        let peak = (0..psd.density.len())
            .max_by(|&i, &j| psd.density[i].total_cmp(&psd.density[j]))
            .unwrap();
        assert_eq!(psd.freq[peak], f0);
    }

    #[test]
    fn effective_samples_of_white_band() {
        // A flat band of width B for T seconds holds 2BT independent samples (Nyquist).
        let n = effective_samples(&vec![3.0; 100], 0.1, 50.0);
        assert!((n - 2.0 * 10.0 * 50.0).abs() < 1e-9);
    }
}
