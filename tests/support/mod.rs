//! Test support for the analysis tests: the flat-plate transfer matrix from the library's
//! Theodorsen derivatives, and a sampled vertical-gust record.
//!
//! `generate_w`/`Sampled` could be `aerodeck::wind::turbulence::generate` and `WindRecord`;
//! they are kept because the buffeting test's tolerances were set on these realisations.
#![allow(dead_code)]

use aerodeck::aero::derivatives::motion_transfer;
use aerodeck::aero::theodorsen::flat_plate_derivatives;
use aerodeck::wind::{WindField, WindSample};
use nalgebra::Complex;
use rand::{Rng, SeedableRng};
use rustfft::FftPlanner;
use std::f64::consts::TAU;

/// Flat-plate motion transfer matrix (model-spec §4 Theodorsen forces, pitch axis at
/// mid-chord) in PoliMi normalisation at V*: rows F_y, F_z, F_θ per ½ρV²B (×B), columns
/// −ẏ/V, −ż/V, θ; the sway row and column are 0.
pub fn flat_plate_transfer(vstar: f64) -> [[Complex<f64>; 3]; 3] {
    motion_transfer(&flat_plate_derivatives(vstar), vstar)
}

/// Vertical turbulence by the spectral representation method with random phases:
/// w(t_j) = Σ_k √(2 G(f_k) Δf) cos(2π f_k t_j + φ_k), f_k = kΔf, k = 1..N−1, sampled
/// at dt = 1/(2NΔf) by one inverse FFT of size 2N; the record repeats after 1/Δf.
pub fn generate_w(psd: &dyn Fn(f64) -> f64, lines: usize, dt: f64, seed: u64) -> Vec<f64> {
    let m = 2 * lines;
    let df = 1.0 / (m as f64 * dt);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut x: Vec<Complex<f64>> = (0..m)
        .map(|k| {
            if k == 0 || k >= lines {
                return Complex::new(0.0, 0.0);
            }
            let amp = (2.0 * psd(k as f64 * df) * df).sqrt();
            Complex::from_polar(amp, rng.gen::<f64>() * TAU)
        })
        .collect();
    FftPlanner::new().plan_fft_inverse(m).process(&mut x);
    x.iter().map(|c| c.re).collect()
}

/// Vertical gust sampled at `dt`, linear between samples, constant mean speed.
pub struct Sampled {
    pub mean_speed: f64,
    pub dt: f64,
    pub w: Vec<f64>,
}

impl WindField for Sampled {
    fn at(&self, t: f64) -> WindSample {
        let s = (t / self.dt).max(0.0);
        let i = (s.floor() as usize).min(self.w.len() - 2);
        let f = (s - i as f64).min(1.0);
        WindSample {
            mean_speed: self.mean_speed,
            u: 0.0,
            w: self.w[i] * (1.0 - f) + self.w[i + 1] * f,
        }
    }
}
