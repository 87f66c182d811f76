//! Frequency-domain tools of the workflow on whole blocks (one FFT per block): band-pass
//! by spectral mask, the analytic-signal envelope, and phase-randomised surrogates.

use rand::Rng;
use rustfft::{num_complex::Complex, FftPlanner};
use std::f64::consts::TAU;

/// The spectrum of a real block, with its sample interval.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Complex DFT, all n bins.
    pub bins: Vec<Complex<f64>>,
    /// Sample interval \[s\].
    pub dt: f64,
}

impl Spectrum {
    /// DFT of `x` with its mean removed.
    pub fn of(x: &[f64], dt: f64) -> Self {
        let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
        let mut bins: Vec<Complex<f64>> = x.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
        FftPlanner::new()
            .plan_fft_forward(bins.len())
            .process(&mut bins);
        Self { bins, dt }
    }

    pub fn len(&self) -> usize {
        self.bins.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// Frequency of positive bin k \[Hz\].
    pub fn freq(&self, k: usize) -> f64 {
        k as f64 / (self.len() as f64 * self.dt)
    }

    /// Positive-frequency bins with f_lo ≤ f < f_hi \[Hz\] (DC and Nyquist excluded).
    pub fn band(&self, f_lo: f64, f_hi: f64) -> std::ops::Range<usize> {
        let df = 1.0 / (self.len() as f64 * self.dt);
        let lo = ((f_lo / df).ceil() as usize).max(1);
        let hi = ((f_hi / df).ceil() as usize).min(self.len().div_ceil(2));
        lo..hi.max(lo)
    }

    /// Back to the time domain keeping only the positive bins in `keep` (and their
    /// mirror images), times `gain(k)`.
    pub fn synthesize(&self, keep: std::ops::Range<usize>, analytic: bool) -> Vec<Complex<f64>> {
        let n = self.len();
        let mut buf = vec![Complex::new(0.0, 0.0); n];
        for k in keep {
            if analytic {
                buf[k] = 2.0 * self.bins[k];
            } else {
                buf[k] = self.bins[k];
                buf[n - k] = self.bins[n - k];
            }
        }
        FftPlanner::new().plan_fft_inverse(n).process(&mut buf);
        let scale = 1.0 / n as f64;
        buf.iter_mut().for_each(|c| *c *= scale);
        buf
    }
}

/// Zero-phase band-pass of `x` to f_lo ≤ f < f_hi \[Hz\] (mean removed).
pub fn band_pass(x: &[f64], dt: f64, f_lo: f64, f_hi: f64) -> Vec<f64> {
    let s = Spectrum::of(x, dt);
    let b = s.band(f_lo, f_hi);
    s.synthesize(b, false).iter().map(|c| c.re).collect()
}

/// Envelope `|x + i H[x]|` of `x` band-passed to [f_lo, f_hi) \[Hz\].
pub fn envelope(x: &[f64], dt: f64, f_lo: f64, f_hi: f64) -> Vec<f64> {
    let s = Spectrum::of(x, dt);
    let b = s.band(f_lo, f_hi);
    s.synthesize(b, true).iter().map(|c| c.norm()).collect()
}

/// A phase-randomised surrogate of the spectrum `s`: same amplitude in every bin, phases
/// uniform and independent, Hermitian so the series is real (Theiler et al. 1992). It
/// keeps the residual's spectrum (its colour) and destroys any relation to other signals.
pub fn phase_randomised(s: &Spectrum, rng: &mut impl Rng) -> Spectrum {
    let n = s.len();
    let mut bins = s.bins.clone();
    for k in 1..n.div_ceil(2) {
        let phase = rng.gen::<f64>() * TAU;
        bins[k] = Complex::from_polar(s.bins[k].norm(), phase);
        bins[n - k] = bins[k].conj();
    }
    Spectrum { bins, dt: s.dt }
}

/// Real time series of a spectrum (all bins).
pub fn to_time(s: &Spectrum) -> Vec<f64> {
    s.synthesize(1..s.len().div_ceil(2), false)
        .iter()
        .map(|c| c.re)
        .collect()
}
