//! Test support for the analysis tests: private fallbacks for pieces other work provides.
//!
//! REPLACE when they land: `theodorsen`/`flat_plate_transfer` by
//! `aerodeck::aero::theodorsen::{theodorsen, flat_plate_derivatives}` +
//! `aerodeck::aero::derivatives::motion_transfer`; `generate_w`/`Sampled` by
//! `aerodeck::wind::turbulence::generate` and `WindRecord`.
#![allow(dead_code)]
// A&S coefficients are kept as printed (−0.6366198 is their truncation of 2/π, etc.)
#![allow(clippy::approx_constant)]

use aerodeck::wind::{WindField, WindSample};
use nalgebra::Complex;
use rand::{Rng, SeedableRng};
use rustfft::FftPlanner;
use std::f64::consts::{PI, TAU};

fn poly(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * t + k)
}

/// Bessel J0, J1, Y0, Y1 at x > 0 (Abramowitz & Stegun 9.4.1–9.4.6, |error| < 1e-7).
fn bessel(x: f64) -> (f64, f64, f64, f64) {
    if x <= 3.0 {
        let t = (x / 3.0).powi(2);
        let j0 = poly(
            &[
                1.0, -2.2499997, 1.2656208, -0.3163866, 0.0444479, -0.0039444, 0.0002100,
            ],
            t,
        );
        let j1 = x * poly(
            &[
                0.5,
                -0.56249985,
                0.21093573,
                -0.03954289,
                0.00443319,
                -0.00031761,
                0.00001109,
            ],
            t,
        );
        let ln = (2.0 / PI) * (x / 2.0).ln();
        let y0 = ln * j0
            + poly(
                &[
                    0.36746691,
                    0.60559366,
                    -0.74350384,
                    0.25300117,
                    -0.04261214,
                    0.00427916,
                    -0.00024846,
                ],
                t,
            );
        let y1 = (ln * x * j1
            + poly(
                &[
                    -0.6366198, 0.2212091, 2.1682709, -1.3164827, 0.3123951, -0.0400976, 0.0027873,
                ],
                t,
            ))
            / x;
        (j0, j1, y0, y1)
    } else {
        let t = 3.0 / x;
        let f0 = poly(
            &[
                0.79788456,
                -0.00000077,
                -0.00552740,
                -0.00009512,
                0.00137237,
                -0.00072805,
                0.00014476,
            ],
            t,
        );
        let t0 = x + poly(
            &[
                -0.78539816,
                -0.04166397,
                -0.00003954,
                0.00262573,
                -0.00054125,
                -0.00029333,
                0.00013558,
            ],
            t,
        );
        let f1 = poly(
            &[
                0.79788456,
                0.00000156,
                0.01659667,
                0.00017105,
                -0.00249511,
                0.00113653,
                -0.00020033,
            ],
            t,
        );
        let t1 = x + poly(
            &[
                -2.35619449,
                0.12499612,
                0.00005650,
                -0.00637879,
                0.00074348,
                0.00079824,
                -0.00029166,
            ],
            t,
        );
        let s = x.sqrt();
        (
            f0 * t0.cos() / s,
            f1 * t1.cos() / s,
            f0 * t0.sin() / s,
            f1 * t1.sin() / s,
        )
    }
}

/// Theodorsen's C(k) = H1⁽²⁾/(H1⁽²⁾ + iH0⁽²⁾), k = ωb/U.
pub fn theodorsen(k: f64) -> Complex<f64> {
    let (j0, j1, y0, y1) = bessel(k);
    let h1 = Complex::new(j1, -y1);
    let h0 = Complex::new(j0, -y0);
    h1 / (h1 + Complex::new(0.0, 1.0) * h0)
}

/// Flat-plate motion transfer matrix (model-spec §4 Theodorsen forces, pitch axis at
/// mid-chord) in PoliMi normalisation at V*: rows F_y, F_z, F_θ per ½ρV²B (×B), columns
/// −ẏ/V, −ż/V, θ. With k = π/V*:
/// T_zz = 2πC + iπk, T_zθ = 2πC(1 + ik/2) + iπk,
/// T_θz = T_zz/4 − iπk/4, T_θθ = T_zθ/4 − (π/2)(ik − k²/8); the sway row and column are 0.
pub fn flat_plate_transfer(vstar: f64) -> [[Complex<f64>; 3]; 3] {
    let k = PI / vstar;
    let c = theodorsen(k);
    let i = Complex::new(0.0, 1.0);
    let tzz = c * TAU + i * PI * k;
    let tzt = c * TAU * (Complex::new(1.0, 0.5 * k)) + i * PI * k;
    let ttz = tzz / 4.0 - i * PI * k / 4.0;
    let ttt = tzt / 4.0 - (i * k - k * k / 8.0) * (PI / 2.0);
    let z = Complex::new(0.0, 0.0);
    [[z, z, z], [z, tzz, tzt], [z, ttz, ttt]]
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
