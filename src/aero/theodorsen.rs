//! Theodorsen's thin flat plate in harmonic motion (model-spec §4): the circulation function
//! C(k), the Sears gust function S(k), the flat-plate forces, and its PoliMi flutter
//! derivatives.
//!
//! Bessel functions J0, J1, Y0, Y1 use the Abramowitz–Stegun polynomial approximations
//! 9.4.1–9.4.6 (absolute error below 1.1·10⁻⁷ on x·Y1 for x ≤ 3, below 9·10⁻⁸ elsewhere),
//! which is ample for aerodynamic transfer functions known to a few per cent.
//!
//! Conventions (model-spec §1): z up, θ nose-up, pitch axis at mid-chord, half-chord
//! b = B/2, reduced frequency k = ωb/U = K/2 = π/V*, time dependence e^{iωt}.

use nalgebra::Complex;
use std::f64::consts::PI;

/// Bessel J0(x), A&S 9.4.1 (|x| ≤ 3) and 9.4.3 (|x| > 3).
pub fn bessel_j0(x: f64) -> f64 {
    let ax = x.abs();
    if ax <= 3.0 {
        let t = (x / 3.0).powi(2);
        poly(
            t,
            &[
                1.0, -2.2499997, 1.2656208, -0.3163866, 0.0444479, -0.0039444, 0.0002100,
            ],
        )
    } else {
        let (f0, th0) = asym0(ax);
        f0 * th0.cos() / ax.sqrt()
    }
}

/// Bessel J1(x), A&S 9.4.4 (|x| ≤ 3) and 9.4.6 (|x| > 3); odd in x.
pub fn bessel_j1(x: f64) -> f64 {
    let ax = x.abs();
    if ax <= 3.0 {
        let t = (x / 3.0).powi(2);
        x * poly(
            t,
            &[
                0.5,
                -0.56249985,
                0.21093573,
                -0.03954289,
                0.00443319,
                -0.00031761,
                0.00001109,
            ],
        )
    } else {
        let (f1, th1) = asym1(ax);
        x.signum() * f1 * th1.cos() / ax.sqrt()
    }
}

/// Bessel Y0(x) for x > 0, A&S 9.4.2 (x ≤ 3) and 9.4.3 (x > 3).
pub fn bessel_y0(x: f64) -> f64 {
    assert!(x > 0.0, "Y0 needs x > 0, got {x}");
    if x <= 3.0 {
        let t = (x / 3.0).powi(2);
        2.0 / PI * (x / 2.0).ln() * bessel_j0(x)
            + poly(
                t,
                &[
                    0.36746691,
                    0.60559366,
                    -0.74350384,
                    0.25300117,
                    -0.04261214,
                    0.00427916,
                    -0.00024846,
                ],
            )
    } else {
        let (f0, th0) = asym0(x);
        f0 * th0.sin() / x.sqrt()
    }
}

/// Bessel Y1(x) for x > 0, A&S 9.4.5 (x ≤ 3) and 9.4.6 (x > 3).
#[allow(clippy::approx_constant)] // −0.6366198 is A&S's printed coefficient (≈ −2/π)
pub fn bessel_y1(x: f64) -> f64 {
    assert!(x > 0.0, "Y1 needs x > 0, got {x}");
    if x <= 3.0 {
        let t = (x / 3.0).powi(2);
        (2.0 / PI * x * (x / 2.0).ln() * bessel_j1(x)
            + poly(
                t,
                &[
                    -0.6366198, 0.2212091, 2.1682709, -1.3164827, 0.3123951, -0.0400976, 0.0027873,
                ],
            ))
            / x
    } else {
        let (f1, th1) = asym1(x);
        f1 * th1.sin() / x.sqrt()
    }
}

/// Modulus f0 and phase θ0 of A&S 9.4.3 (x ≥ 3).
#[allow(clippy::approx_constant)] // −0.78539816 is A&S's printed coefficient (≈ −π/4)
fn asym0(x: f64) -> (f64, f64) {
    let t = 3.0 / x;
    let f = poly(
        t,
        &[
            0.79788456,
            -0.00000077,
            -0.00552740,
            -0.00009512,
            0.00137237,
            -0.00072805,
            0.00014476,
        ],
    );
    let th = x + poly(
        t,
        &[
            -0.78539816,
            -0.04166397,
            -0.00003954,
            0.00262573,
            -0.00054125,
            -0.00029333,
            0.00013558,
        ],
    );
    (f, th)
}

/// Modulus f1 and phase θ1 of A&S 9.4.6 (x ≥ 3).
fn asym1(x: f64) -> (f64, f64) {
    let t = 3.0 / x;
    let f = poly(
        t,
        &[
            0.79788456,
            0.00000156,
            0.01659667,
            0.00017105,
            -0.00249511,
            0.00113653,
            -0.00020033,
        ],
    );
    let th = x + poly(
        t,
        &[
            -2.35619449,
            0.12499612,
            0.00005650,
            -0.00637879,
            0.00074348,
            0.00079824,
            -0.00029166,
        ],
    );
    (f, th)
}

/// Horner evaluation of Σ c_n tⁿ.
fn poly(t: f64, c: &[f64]) -> f64 {
    c.iter().rev().fold(0.0, |acc, &cn| acc * t + cn)
}

/// Theodorsen's function C(k) = F + iG = H1⁽²⁾(k) / (H1⁽²⁾(k) + i H0⁽²⁾(k)) [-] at reduced
/// frequency k = ωb/U [-] (b half-chord). C(0) = 1 (quasi-steady); C(−k) = conj C(k).
pub fn theodorsen(k: f64) -> Complex<f64> {
    if k == 0.0 {
        return Complex::new(1.0, 0.0);
    }
    let ak = k.abs();
    // Hankel functions of the second kind: H_n⁽²⁾ = J_n − i Y_n.
    let h0 = Complex::new(bessel_j0(ak), -bessel_y0(ak));
    let h1 = Complex::new(bessel_j1(ak), -bessel_y1(ak));
    let c = h1 / (h1 + Complex::<f64>::i() * h0);
    if k > 0.0 {
        c
    } else {
        c.conj()
    }
}

/// Sears' gust function S(k) = [J0(k) − i J1(k)] C(k) + i J1(k) [-] (k = ωb/U), with the
/// sinusoidal gust referred to the mid-chord: lift per unit span L = 2πρUb S(k) w.
pub fn sears(k: f64) -> Complex<f64> {
    let (j0, j1) = (bessel_j0(k), bessel_j1(k));
    Complex::new(j0, -j1) * theodorsen(k) + Complex::new(0.0, j1)
}

/// Complex amplitudes of the flat-plate lift L_up [N/m] (up +) and pitching moment M
/// [N m/m] (nose-up +, about mid-chord) for the harmonic motion z = ẑ e^{iωt} \[m\],
/// θ = θ̂ e^{iωt} \[rad\], straight from the Theodorsen expressions of model-spec §4:
///
/// L_up = 2πρUb C(k) [−ż + Uθ + (b/2)θ̇] + πρb² (−z̈ + Uθ̇),
/// M    = −πρb³ [−½ z̈ + Uθ̇ + (b/8) θ̈] + (b/2) L_up.
///
/// `rho` air density [kg/m³], `u` wind speed [m/s], `b` half-chord \[m\], `omega` [rad/s].
pub fn theodorsen_forces(
    rho: f64,
    u: f64,
    b: f64,
    omega: f64,
    z: Complex<f64>,
    theta: Complex<f64>,
) -> (Complex<f64>, Complex<f64>) {
    let iw = Complex::new(0.0, omega);
    let c = theodorsen(omega * b / u);
    let (zd, zdd) = (iw * z, iw * iw * z);
    let (td, tdd) = (iw * theta, iw * iw * theta);
    let lift = 2.0 * PI * rho * u * b * c * (-zd + u * theta + 0.5 * b * td)
        + PI * rho * b * b * (-zdd + u * td);
    let moment = -PI * rho * b.powi(3) * (-0.5 * zdd + u * td + b / 8.0 * tdd) + 0.5 * b * lift;
    (lift, moment)
}

/// PoliMi flutter derivatives [p1..p6, h1..h6, a1..a6] [-] of the Theodorsen flat plate at
/// reduced velocity V* = V/(fB) [-] (V* > 0), matching the complex transfer functions of
/// [`theodorsen_forces`] normalised by ½ρV²B (×B for the moment) with model-spec §4:
///
/// F_z/(−ż/V) = h1 + i(π²/V*)h4, F_z/θ = h3 − i(2π/V*)h2, likewise a_i for F_θ.
///
/// With k = π/V* and C = F + iG:
/// h1 = 2πF, h4 = 1 + 2G/k, h3 = 2π(F − kG/2), h2 = −[2π(G + kF/2) + πk]/(2k),
/// a1 = (π/2)F, a4 = G/(2k), a3 = (π/2)(F − kG/2) + πk²/16,
/// a2 = −[(π/2)(G + kF/2) − πk/4]/(2k).
/// The plate has no drag and no lateral motion terms: p_i = 0, h5 = h6 = a5 = a6 = 0.
pub fn flat_plate_derivatives(vstar: f64) -> [f64; 18] {
    assert!(vstar > 0.0, "V* must be > 0, got {vstar}");
    let k = PI / vstar;
    let c = theodorsen(k);
    let (f, g) = (c.re, c.im);
    let mut d = [0.0; 18];
    // h1..h4 at indices 6..9, a1..a4 at 12..15
    d[6] = 2.0 * PI * f;
    d[7] = -(2.0 * PI * (g + 0.5 * k * f) + PI * k) / (2.0 * k);
    d[8] = 2.0 * PI * (f - 0.5 * k * g);
    d[9] = 1.0 + 2.0 * g / k;
    d[12] = 0.5 * PI * f;
    d[13] = -(0.5 * PI * (g + 0.5 * k * f) - 0.25 * PI * k) / (2.0 * k);
    d[14] = 0.5 * PI * (f - 0.5 * k * g) + PI * k * k / 16.0;
    d[15] = g / (2.0 * k);
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values of J0, J1, Y0, Y1 (Abramowitz–Stegun Table 9.1, 10 digits).
    const TABLE: [(f64, [f64; 4]); 4] = [
        (
            0.5,
            [0.9384698072, 0.2422684577, -0.4445187335, -1.4714723927],
        ),
        (
            1.0,
            [0.7651976866, 0.4400505857, 0.0882569642, -0.7812128213],
        ),
        (
            2.0,
            [0.2238907791, 0.5767248078, 0.5103756726, -0.1070324315],
        ),
        (
            5.0,
            [-0.1775967713, -0.3275791376, -0.3085176252, 0.1478631434],
        ),
    ];

    #[test]
    fn bessel_functions_match_tables() {
        // A&S 9.4.1–9.4.6 guarantee |ε| < 1.1e-7 (x·Y1 on x ≤ 3); 2e-7 covers the /x at x=0.5.
        for (x, [j0, j1, y0, y1]) in TABLE {
            assert!((bessel_j0(x) - j0).abs() < 2e-7, "J0({x})");
            assert!((bessel_j1(x) - j1).abs() < 2e-7, "J1({x})");
            assert!((bessel_y0(x) - y0).abs() < 2e-7, "Y0({x})");
            assert!((bessel_y1(x) - y1).abs() < 2.5e-7, "Y1({x})");
        }
    }

    #[test]
    fn bessel_wronskian_holds_across_the_branch_switch() {
        // J1 Y0 − J0 Y1 = 2/(πx); each factor carries ≤ 1.1e-7 error, products of O(1)
        // values (O(1/x) for small x) give a relative residual below ~1e-6.
        for i in 1..200 {
            let x = 0.05 * i as f64;
            let w = bessel_j1(x) * bessel_y0(x) - bessel_j0(x) * bessel_y1(x);
            let exact = 2.0 / (PI * x);
            assert!(
                (w - exact).abs() < 1e-6 * exact.max(1.0),
                "x={x}: {w} vs {exact}"
            );
        }
    }

    #[test]
    fn theodorsen_matches_tabulated_values() {
        // Classic tables of F(k), G(k) (Bisplinghoff, Ashley & Halfman, 4 decimals): tolerance
        // half a unit of the last printed digit plus rounding, 1e-4.
        for (k, f, g) in [
            (0.1, 0.8319, -0.1723),
            (0.5, 0.5979, -0.1507),
            (1.0, 0.5394, -0.1003),
        ] {
            let c = theodorsen(k);
            assert!(
                (c.re - f).abs() < 1e-4 && (c.im - g).abs() < 1e-4,
                "k={k}: {c}"
            );
        }
        assert_eq!(theodorsen(0.0), Complex::new(1.0, 0.0));
        assert_eq!(theodorsen(-0.3), theodorsen(0.3).conj());
        // C → 1/2 as k → ∞ (asymptotic branch).
        assert!((theodorsen(200.0) - Complex::new(0.5, 0.0)).norm() < 2e-3);
    }

    #[test]
    fn sears_function_limits() {
        // S → 1 as k → 0 (quasi-steady); the deviation is O(k ln k) ≈ 1e-5 at k = 1e-6.
        assert!((sears(1e-6) - Complex::new(1.0, 0.0)).norm() < 1e-4);
        // |S(k)| → 1/√(2πk) for k → ∞; the relative correction is O(1/k), 5 % at k = 50.
        for k in [50.0, 100.0] {
            let asym = 1.0 / (2.0 * PI * k).sqrt();
            assert!((sears(k).norm() / asym - 1.0).abs() < 0.05, "k={k}");
        }
        // |S| decreases with k over the bridge range (V* ≥ 1 ⇒ k ≤ π).
        let mut last = 1.0 + 1e-12;
        for i in 1..=100 {
            let s = sears(0.0314 * i as f64).norm();
            assert!(s < last, "|S| not decreasing at k={}", 0.0314 * i as f64);
            last = s;
        }
    }

    fn assert_printed(got: &[f64], want: &[f64], what: &str) {
        // Spec prints 3 decimals: rounding gives ±5e-4; 1.5e-3 adds margin for the printed
        // values having been computed with a tabulated C(k).
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!((g - w).abs() < 1.5e-3, "{what}[{i}]: {g} vs printed {w}");
        }
    }

    #[test]
    fn flat_plate_derivatives_match_spec_values() {
        let d5 = flat_plate_derivatives(5.0);
        assert_printed(&d5[6..10], &[3.609, -1.801, 3.874, 0.572], "h(V*=5)");
        assert_printed(&d5[12..16], &[0.902, 0.335, 1.046, -0.107], "a(V*=5)");
        let d10 = flat_plate_derivatives(10.0);
        assert_printed(&d10[6..10], &[4.136, -0.831, 4.311, -0.129], "h(V*=10)");
        assert_printed(&d10[12..16], &[1.034, 0.578, 1.097, -0.282], "a(V*=10)");
        for d in [d5, d10] {
            assert!(d[..6]
                .iter()
                .chain(&d[10..12])
                .chain(&d[16..])
                .all(|v| *v == 0.0));
        }
    }

    #[test]
    fn flat_plate_derivatives_reach_quasi_steady_limits() {
        // h1 → K_L + C_D = 2π, h3 → K_L = 2π, a1 = a3 → K_M = π/2. The approach is
        // 1 − F ≈ πk/2 and kG ≈ k² ln k, so at V* = 1e4 (k = 3.1e-4) the gap is < 1e-3·2π.
        let d = flat_plate_derivatives(1e4);
        assert!((d[6] - 2.0 * PI).abs() < 1e-3 * 2.0 * PI);
        assert!((d[8] - 2.0 * PI).abs() < 1e-3 * 2.0 * PI);
        assert!((d[12] - PI / 2.0).abs() < 1e-3 * PI / 2.0);
        assert!((d[14] - PI / 2.0).abs() < 1e-3 * PI / 2.0);
        // The *4 terms vanish in the transfer function, (π²/V*) h4 = πk h4 → 0, but only like
        // k ln k because G ≈ k ln k for small k: bound |πk h4|, |πk a4| by 3πk|ln k|.
        for vstar in [1e4, 1e6] {
            let d = flat_plate_derivatives(vstar);
            let k = PI / vstar;
            let bound = 3.0 * PI * k * k.ln().abs();
            assert!(
                (PI * k * d[9]).abs() < bound && (PI * k * d[15]).abs() < bound,
                "V*={vstar}"
            );
        }
    }

    #[test]
    fn closed_form_derivatives_reproduce_the_theodorsen_forces() {
        // Transfer functions from the derivatives vs the forces evaluated from the spec's
        // expressions; both use the same C(k), so they agree to rounding (1e-12 relative).
        let (rho, u, big_b) = (1.25, 20.0, 2.0);
        for vstar in [2.0, 5.0, 17.0] {
            let omega = 2.0 * PI * u / (vstar * big_b);
            let kk = 2.0 * PI / vstar;
            let d = flat_plate_derivatives(vstar);
            let q = 0.5 * rho * u * u * big_b;
            // unit θ
            let (l, m) = theodorsen_forces(
                rho,
                u,
                big_b / 2.0,
                omega,
                Complex::new(0.0, 0.0),
                Complex::new(1.0, 0.0),
            );
            let lz = Complex::new(d[8], -kk * d[7]);
            let mz = Complex::new(d[14], -kk * d[13]);
            assert!((l / q - lz).norm() < 1e-12 * lz.norm(), "V*={vstar} L/θ");
            assert!(
                (m / (q * big_b) - mz).norm() < 1e-12 * mz.norm(),
                "V*={vstar} M/θ"
            );
            // z such that −ż/V = 1: z = −V/(iω)
            let z = Complex::new(-u, 0.0) / Complex::new(0.0, omega);
            let (l, m) = theodorsen_forces(rho, u, big_b / 2.0, omega, z, Complex::new(0.0, 0.0));
            let c = PI * PI / vstar;
            let lz = Complex::new(d[6], c * d[9]);
            let mz = Complex::new(d[12], c * d[15]);
            assert!(
                (l / q - lz).norm() < 1e-12 * lz.norm(),
                "V*={vstar} L/(−ż/V)"
            );
            assert!(
                (m / (q * big_b) - mz).norm() < 1e-12 * mz.norm(),
                "V*={vstar} M/(−ż/V)"
            );
        }
    }
}
