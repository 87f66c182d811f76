//! The Theodorsen flat plate as an analytic identification target (model-spec §4), in the
//! normalisation of the RM terms: force / (½ρV²B (×B)) per unit ψ, ψ ∈ {−ż/V, θ}.
//!
//! This is a self-contained copy for the RM tests (Bessel functions by the Abramowitz &
//! Stegun polynomial approximations 9.4.1–9.4.6, |error| < 1.1e-7); the crate's own
//! `aero::theodorsen` replaces it once merged.

use nalgebra::Complex;
use std::f64::consts::PI;

/// J0, Y0, J1, Y1 at x > 0 (A&S 9.4.1–9.4.6; coefficients as published, some of which
/// happen to round π-related constants).
#[allow(clippy::approx_constant)]
fn bessel(x: f64) -> [f64; 4] {
    let poly = |c: &[f64], t: f64| c.iter().rev().fold(0.0, |acc, &ci| acc * t + ci);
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
        let log = 2.0 / PI * (x / 2.0).ln();
        let y0 = log * j0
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
        let y1 = (log * x * j1
            + poly(
                &[
                    -0.6366198, 0.2212091, 2.1682709, -1.3164827, 0.3123951, -0.0400976, 0.0027873,
                ],
                t,
            ))
            / x;
        [j0, y0, j1, y1]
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
        let p0 = x + poly(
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
        let p1 = x + poly(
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
        let r = x.sqrt();
        [
            f0 * p0.cos() / r,
            f0 * p0.sin() / r,
            f1 * p1.cos() / r,
            f1 * p1.sin() / r,
        ]
    }
}

/// Theodorsen's function C(k) = H1⁽²⁾(k) / (H1⁽²⁾(k) + i H0⁽²⁾(k)), k = ωb/U > 0.
pub fn theodorsen(k: f64) -> Complex<f64> {
    let [j0, y0, j1, y1] = bessel(k);
    let h0 = Complex::new(j0, -y0);
    let h1 = Complex::new(j1, -y1);
    h1 / (h1 + Complex::<f64>::i() * h0)
}

/// The four non-zero flat-plate terms (drag terms are zero: C_D = 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlatPlateTerm {
    /// F_z / (−ż/V)
    LiftHeave,
    /// F_z / θ
    LiftPitch,
    /// F_θ / (−ż/V)
    MomentHeave,
    /// F_θ / θ
    MomentPitch,
}

impl FlatPlateTerm {
    pub const ALL: [FlatPlateTerm; 4] = [
        FlatPlateTerm::LiftHeave,
        FlatPlateTerm::LiftPitch,
        FlatPlateTerm::MomentHeave,
        FlatPlateTerm::MomentPitch,
    ];

    /// Theodorsen transfer function at V* (s = iΩ, Ω = 2π/V*, k = Ω/2, pitch axis at
    /// mid-chord), from L_up = 2πρUbC(−ż + Uθ + (b/2)θ̇) + πρb²(−z̈ + Uθ̇) and
    /// M = −πρb³(−½z̈ + Uθ̇ + (b/8)θ̈) + (b/2)L_up with b = B/2:
    /// 2πC + πs/2, 2πC(1 + s/4) + πs/2, πC/2, πC(1 + s/4)/2 − πs/8 − πs²/64.
    pub fn theodorsen(self, vstar: f64) -> Complex<f64> {
        let omega = 2.0 * PI / vstar;
        let s = Complex::new(0.0, omega);
        let c = theodorsen(omega / 2.0);
        match self {
            FlatPlateTerm::LiftHeave => c * 2.0 * PI + s * (PI / 2.0),
            FlatPlateTerm::LiftPitch => c * (s / 4.0 + 1.0) * 2.0 * PI + s * (PI / 2.0),
            FlatPlateTerm::MomentHeave => c * (PI / 2.0),
            FlatPlateTerm::MomentPitch => {
                c * (s / 4.0 + 1.0) * (PI / 2.0) - s * (PI / 8.0) - s * s * (PI / 64.0)
            }
        }
    }

    /// Linearised QSTC of the flat plate (K_L = 2π, K_M = π/2, C_D = 0):
    /// 2π, 2π(1 − s B1_z/B), π/2, (π/2)(1 − s B1_θ/B), with B1_z/B = h2*/h1* and
    /// B1_θ/B = a2*/a1* of Theodorsen at `vstar_high` (the highest measured V*, eq. 1-52).
    pub fn qstc(self, vstar: f64, vstar_high: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI / vstar);
        let omega_high = 2.0 * PI / vstar_high;
        // h2* = −Im(F_z/θ)/Ω, h1* = Re(F_z/(−ż/V)); likewise a2*, a1*.
        let b1_z = -FlatPlateTerm::LiftPitch.theodorsen(vstar_high).im
            / omega_high
            / FlatPlateTerm::LiftHeave.theodorsen(vstar_high).re;
        let b1_theta = -FlatPlateTerm::MomentPitch.theodorsen(vstar_high).im
            / omega_high
            / FlatPlateTerm::MomentHeave.theodorsen(vstar_high).re;
        match self {
            FlatPlateTerm::LiftHeave => Complex::new(2.0 * PI, 0.0),
            FlatPlateTerm::LiftPitch => (Complex::new(1.0, 0.0) - s * b1_z) * 2.0 * PI,
            FlatPlateTerm::MomentHeave => Complex::new(PI / 2.0, 0.0),
            FlatPlateTerm::MomentPitch => (Complex::new(1.0, 0.0) - s * b1_theta) * (PI / 2.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tabulated C(k) (Bisplinghoff–Ashley–Halfman): k = 0.1: 0.8319 − 0.1723i;
    /// k = 0.5: 0.5979 − 0.1507i; k = 1: 0.5394 − 0.1003i. Four decimals as tabulated.
    #[test]
    fn theodorsen_function_matches_tables() {
        for (k, f, g) in [
            (0.1, 0.8319, -0.1723),
            (0.5, 0.5979, -0.1507),
            (1.0, 0.5394, -0.1003),
        ] {
            let c = theodorsen(k);
            assert!(
                (c.re - f).abs() < 1e-4 && (c.im - g).abs() < 1e-4,
                "C({k}) = {c}"
            );
        }
    }

    /// The two A&S branches meet at x = 3 within their stated errors (≤ 1.1e-7 each, plus
    /// the 1/x of Y1): 1e-6.
    #[test]
    fn bessel_branches_agree_at_three() {
        let (lo, hi) = (bessel(3.0), bessel(3.0 + 1e-12));
        for i in 0..4 {
            assert!((lo[i] - hi[i]).abs() < 1e-6, "{i}: {} vs {}", lo[i], hi[i]);
        }
    }

    /// The PoliMi derivatives of model-spec §4 at V* = 5 and 10 (3 decimals given), from the
    /// transfer functions: h1 + iπ²h4/V* = F_z/(−ż/V), h3 − i2πh2/V* = F_z/θ, same with a.
    #[test]
    fn reproduces_the_spec_derivatives() {
        let cases = [
            (
                5.0,
                [3.609, -1.801, 3.874, 0.572],
                [0.902, 0.335, 1.046, -0.107],
            ),
            (
                10.0,
                [4.136, -0.831, 4.311, -0.129],
                [1.034, 0.578, 1.097, -0.282],
            ),
        ];
        for (vs, h, a) in cases {
            let derivs = |heave: FlatPlateTerm, pitch: FlatPlateTerm| {
                let (th, tp) = (heave.theodorsen(vs), pitch.theodorsen(vs));
                [
                    th.re,
                    -tp.im * vs / (2.0 * PI),
                    tp.re,
                    th.im * vs / (PI * PI),
                ]
            };
            let hh = derivs(FlatPlateTerm::LiftHeave, FlatPlateTerm::LiftPitch);
            let aa = derivs(FlatPlateTerm::MomentHeave, FlatPlateTerm::MomentPitch);
            for i in 0..4 {
                assert!(
                    (hh[i] - h[i]).abs() < 1.5e-3,
                    "V*={vs} h{}: {} vs {}",
                    [1, 2, 3, 4][i],
                    hh[i],
                    h[i]
                );
                assert!(
                    (aa[i] - a[i]).abs() < 1.5e-3,
                    "V*={vs} a{}: {} vs {}",
                    [1, 2, 3, 4][i],
                    aa[i],
                    a[i]
                );
            }
        }
    }
}
