//! Flutter derivatives and admittances of a dataset as functions of V* and the mean angle,
//! their complex transfer functions (model-spec §4, thesis eq. 4-19..4-33), the QSTC
//! linearisation in the same normalisation, and the Scanlan ↔ PoliMi conversion.
//!
//! Transfer-function layout: rows F_y, F_z, F_θ normalised by ½ρV²B (F_θ by ½ρV²B²),
//! columns the motion terms of the angle of attack (−ẏ/V, −ż/V, θ); time dependence e^{iωt},
//! reduced velocity V* = V/(fB), K = ωB/V = 2π/V*.
//!
//! Derivative order everywhere: [p1..p6, h1..h6, a1..a6] (indices 0..6, 6..12, 12..18).

use super::pchip::Pchip;
use super::Coefficients;
use crate::dataset::{AdmittanceSet, DatasetError, DerivativeSet};
use nalgebra::Complex;
use std::f64::consts::PI;

/// Curves against V* tabulated at several mean angles, interpolated by PCHIP along V* and
/// linearly between mean angles.
#[derive(Debug, Clone, PartialEq)]
struct AngleVstarTable {
    /// Per mean angle (sorted): angle [rad], V* range, one PCHIP per column.
    rows: Vec<(f64, (f64, f64), Vec<Pchip>)>,
    /// The tabulated mean angles [deg] as written in the dataset.
    angles_deg: Vec<f64>,
}

impl AngleVstarTable {
    fn new(what: &str, sets: Vec<(f64, Vec<f64>, Vec<Vec<f64>>)>) -> Result<Self, DatasetError> {
        let invalid = |reason: String| DatasetError::Invalid {
            file: what.into(),
            field: "angle_deg".into(),
            reason,
        };
        if sets.is_empty() {
            return Err(invalid("no tabulated mean angle".into()));
        }
        let mut angles_deg: Vec<f64> = sets.iter().map(|s| s.0).collect();
        let mut rows: Vec<(f64, (f64, f64), Vec<Pchip>)> = sets
            .into_iter()
            .map(|(angle_deg, v, cols)| {
                let range = (v[0], v[v.len() - 1]);
                let curves = cols.into_iter().map(|c| Pchip::new(v.clone(), c)).collect();
                (angle_deg.to_radians(), range, curves)
            })
            .collect();
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        angles_deg.sort_by(f64::total_cmp);
        if let Some(w) = angles_deg.windows(2).find(|w| w[0] == w[1]) {
            return Err(invalid(format!("mean angle {}° appears twice", w[0])));
        }
        Ok(Self { rows, angles_deg })
    }

    /// Columns at one tabulated angle, V* held at the table ends.
    fn at_row(&self, row: usize, vstar: f64, out: &mut [f64]) {
        let (_, (lo, hi), curves) = &self.rows[row];
        let v = vstar.clamp(*lo, *hi);
        for (o, c) in out.iter_mut().zip(curves) {
            *o = c.sample(v).value;
        }
    }

    fn at(&self, vstar: f64, angle: f64, out: &mut [f64]) {
        let (lo, hi) = self.bracket(angle);
        self.at_row(lo, vstar, out);
        if lo != hi {
            let (a0, a1) = (self.rows[lo].0, self.rows[hi].0);
            let w = (angle - a0) / (a1 - a0);
            let mut upper = vec![0.0; out.len()];
            self.at_row(hi, vstar, &mut upper);
            for (o, u) in out.iter_mut().zip(upper) {
                *o += w * (u - *o);
            }
        }
    }

    /// Indices of the tabulated angles bracketing `angle` (equal when held at an end).
    fn bracket(&self, angle: f64) -> (usize, usize) {
        let n = self.rows.len();
        if angle <= self.rows[0].0 {
            return (0, 0);
        }
        if angle >= self.rows[n - 1].0 {
            return (n - 1, n - 1);
        }
        let hi = self.rows.iter().position(|r| r.0 > angle).unwrap_or(n - 1);
        (hi - 1, hi)
    }

    fn angles_deg(&self) -> Vec<f64> {
        self.angles_deg.clone()
    }

    fn vstar_range(&self, angle: f64) -> (f64, f64) {
        let (lo, hi) = self.bracket(angle);
        let (a, b) = (self.rows[lo].1, self.rows[hi].1);
        (a.0.max(b.0), a.1.min(b.1))
    }
}

/// The 18 PoliMi flutter derivatives of a dataset as functions of V* [-] and the mean angle
/// \[rad\].
///
/// Interpolation: PCHIP along V* at each tabulated mean angle, values held constant outside
/// that angle's V* range (the high-V* end is the quasi-steady plateau, the low end is the
/// last measured value); linear between neighbouring mean angles, held beyond the first and
/// last angle.
#[derive(Debug, Clone, PartialEq)]
pub struct FlutterDerivatives {
    table: AngleVstarTable,
}

impl FlutterDerivatives {
    /// From the dataset's derivative sets (at least one; mean angles distinct).
    pub fn new(sets: &[DerivativeSet]) -> Result<Self, DatasetError> {
        let sets = sets
            .iter()
            .map(|s| {
                (
                    s.angle_deg,
                    s.reduced_velocity.clone(),
                    (0..18)
                        .map(|j| s.values.iter().map(|r| r[j]).collect())
                        .collect(),
                )
            })
            .collect();
        Ok(Self {
            table: AngleVstarTable::new("flutter_derivatives", sets)?,
        })
    }

    /// [p1..p6, h1..h6, a1..a6] [-] at reduced velocity `vstar` [-] and mean angle `angle` \[rad\].
    pub fn at(&self, vstar: f64, angle_rad: f64) -> [f64; 18] {
        let mut d = [0.0; 18];
        self.table.at(vstar, angle_rad, &mut d);
        d
    }

    /// Tabulated mean angles \[deg\], increasing.
    pub fn angles_deg(&self) -> Vec<f64> {
        self.table.angles_deg()
    }

    /// V* range [-] tabulated at both mean angles bracketing `angle` \[rad\] (the range where
    /// [`Self::at`] holds no value).
    pub fn vstar_range(&self, angle: f64) -> (f64, f64) {
        self.table.vstar_range(angle)
    }
}

/// The six complex admittances χ_yu, χ_yw, χ_zu, χ_zw, χ_θu, χ_θw [-] of a dataset as
/// functions of V* [-] and mean angle \[rad\]; real and imaginary parts interpolated like
/// [`FlutterDerivatives`] (PCHIP along V*, held at the ends, linear between angles).
#[derive(Debug, Clone, PartialEq)]
pub struct Admittances {
    table: AngleVstarTable,
}

impl Admittances {
    /// From the dataset's admittance sets (at least one; mean angles distinct).
    pub fn new(sets: &[AdmittanceSet]) -> Result<Self, DatasetError> {
        let sets = sets
            .iter()
            .map(|s| {
                (
                    s.angle_deg,
                    s.reduced_velocity.clone(),
                    (0..12)
                        .map(|j| s.values.iter().map(|r| r[j / 2][j % 2]).collect())
                        .collect(),
                )
            })
            .collect();
        Ok(Self {
            table: AngleVstarTable::new("admittances", sets)?,
        })
    }

    /// [χ_yu, χ_yw, χ_zu, χ_zw, χ_θu, χ_θw] [-] at `vstar` [-], mean angle `angle_rad` \[rad\].
    pub fn at(&self, vstar: f64, angle_rad: f64) -> [Complex<f64>; 6] {
        let mut v = [0.0; 12];
        self.table.at(vstar, angle_rad, &mut v);
        std::array::from_fn(|i| Complex::new(v[2 * i], v[2 * i + 1]))
    }

    /// Tabulated mean angles \[deg\], increasing.
    pub fn angles_deg(&self) -> Vec<f64> {
        self.table.angles_deg()
    }

    /// V* range [-] tabulated at both mean angles bracketing `angle` \[rad\].
    pub fn vstar_range(&self, angle: f64) -> (f64, f64) {
        self.table.vstar_range(angle)
    }
}

/// Motion-induced transfer functions [-] of derivatives `d` = [p1..p6, h1..h6, a1..a6] at
/// reduced velocity `vstar` (eq. 4-19..4-27): row r ∈ (F_y, F_z, F_θ) with derivatives
/// (x1..x6) = (p, h, a):
///
/// F/(−ẏ/V) = x5 + i(π²/V*) x6,  F/(−ż/V) = x1 + i(π²/V*) x4,  F/θ = x3 − i(2π/V*) x2.
pub fn motion_transfer(d: &[f64; 18], vstar: f64) -> [[Complex<f64>; 3]; 3] {
    let c = PI * PI / vstar;
    let kk = 2.0 * PI / vstar;
    std::array::from_fn(|r| {
        let x = &d[6 * r..6 * r + 6];
        [
            Complex::new(x[4], c * x[5]),
            Complex::new(x[0], c * x[3]),
            Complex::new(x[2], -kk * x[1]),
        ]
    })
}

/// Quasi-steady (QSTC) high-V* limits of the derivatives (Table 2.1 with the errata of
/// model-spec §2): p1 = K_D − C_L, p2 = p1·B1y/B, p3 = K_D, p5 = 2C_D; h1 = K_L + C_D,
/// h2 = h1·B1z/B, h3 = K_L, h5 = 2C_L; a1 = K_M, a2 = K_M·B1θ/B, a3 = K_M, a5 = 2C_M; every
/// *4 and *6 zero. `c` static coefficients [-] and slopes [1/rad]; `b1_over_b` = B1/B [-]
/// of (y, z, θ).
pub fn qstc_derivatives(c: &Coefficients, b1_over_b: [f64; 3]) -> [f64; 18] {
    let rows = [
        (c.drag_slope - c.lift, c.drag_slope, 2.0 * c.drag),
        (c.lift_slope + c.drag, c.lift_slope, 2.0 * c.lift),
        (c.moment_slope, c.moment_slope, 2.0 * c.moment),
    ];
    let mut d = [0.0; 18];
    for (r, (damp, stiff, drag2)) in rows.into_iter().enumerate() {
        d[6 * r..6 * r + 6].copy_from_slice(&[damp, damp * b1_over_b[r], stiff, 0.0, drag2, 0.0]);
    }
    d
}

/// Motion transfer functions [-] of the linearised QSTC (eq. 1-43/1-44 divided by ½ρV²B,
/// ×B for the moment) at reduced velocity `vstar`: per row (F_y, F_z, F_θ) with
/// (damping coefficient D, stiffness S, drag-like term T) = (K_D−C_L, K_D, 2C_D),
/// (K_L+C_D, K_L, 2C_L), (K_M, K_M, 2C_M):
///
/// F/(−ẏ/V) = T,  F/(−ż/V) = D,  F/θ = S − i(2π/V*)·D·B1_i/B.
///
/// Only the θ column depends on V* (through the B1 θ̇ term).
pub fn qstc_motion_transfer(
    c: &Coefficients,
    b1_over_b: [f64; 3],
    vstar: f64,
) -> [[Complex<f64>; 3]; 3] {
    let kk = 2.0 * PI / vstar;
    let rows = [
        (c.drag_slope - c.lift, c.drag_slope, 2.0 * c.drag),
        (c.lift_slope + c.drag, c.lift_slope, 2.0 * c.lift),
        (c.moment_slope, c.moment_slope, 2.0 * c.moment),
    ];
    std::array::from_fn(|r| {
        let (damp, stiff, drag2) = rows[r];
        [
            Complex::new(drag2, 0.0),
            Complex::new(damp, 0.0),
            Complex::new(stiff, -kk * damp * b1_over_b[r]),
        ]
    })
}

/// Quasi-steady admittances [χ_yu, χ_yw, χ_zu, χ_zw, χ_θu, χ_θw] [-] (model-spec §4):
/// 2C_D, K_D − C_L, 2C_L, K_L + C_D, 2C_M, K_M (real, V*-independent).
pub fn qstc_admittance(c: &Coefficients) -> [Complex<f64>; 6] {
    [
        2.0 * c.drag,
        c.drag_slope - c.lift,
        2.0 * c.lift,
        c.lift_slope + c.drag,
        2.0 * c.moment,
        c.moment_slope,
    ]
    .map(|v| Complex::new(v, 0.0))
}

/// Scanlan (H1*..H4*, A1*..A4*) [-] → PoliMi (h1..h4, a1..a4) [-] at reduced frequency
/// `k` = K = ωB/V = 2π/V* [-] (model-spec §4; Scanlan h and L positive down):
/// h1 = −K H1, h2 = K H2, h3 = −K² H3, h4 = (2/π) H4,
/// a1 = K A1, a2 = −K A2, a3 = K² A3, a4 = −(2/π) A4.
pub fn scanlan_to_polimi(h: [f64; 4], a: [f64; 4], k: f64) -> ([f64; 4], [f64; 4]) {
    (
        [-k * h[0], k * h[1], -k * k * h[2], 2.0 / PI * h[3]],
        [k * a[0], -k * a[1], k * k * a[2], -2.0 / PI * a[3]],
    )
}

/// PoliMi (h1..h4, a1..a4) [-] → Scanlan (H1*..H4*, A1*..A4*) [-] at K = ωB/V [-]; the
/// inverse of [`scanlan_to_polimi`].
pub fn polimi_to_scanlan(h: [f64; 4], a: [f64; 4], k: f64) -> ([f64; 4], [f64; 4]) {
    (
        [-h[0] / k, h[1] / k, -h[2] / (k * k), PI / 2.0 * h[3]],
        [a[0] / k, -a[1] / k, a[2] / (k * k), -PI / 2.0 * a[3]],
    )
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // 3×3 transfer matrices are clearer indexed
mod tests {
    use super::*;
    use crate::aero::theodorsen::{flat_plate_derivatives, theodorsen_forces};
    use crate::aero::{B1Lengths, Qstc, StaticCoefficients};
    use crate::dataset::{B1Table, Provenance, StaticTable};

    fn some_derivatives() -> [f64; 18] {
        std::array::from_fn(|i| 0.3 + 0.17 * i as f64 - 0.011 * (i * i) as f64)
    }

    #[test]
    fn transfer_matches_time_domain_force_expression() {
        // Harmonic y, z, θ with phases; the spec's real-valued force at several instants must
        // equal Re(Σ T_j · input_j(t)) times ½ρV²B (×B). Pure arithmetic: 1e-10 relative.
        let d = some_derivatives();
        let (rho, v, b, vstar) = (1.2, 12.0, 1.5, 4.3);
        let f = v / (vstar * b);
        let w = 2.0 * PI * f;
        let kk = w * b / v;
        let amp = [
            Complex::from_polar(0.02, 0.3),
            Complex::from_polar(0.05, -1.1),
            Complex::from_polar(0.04, 2.0),
        ];
        let t = motion_transfer(&d, vstar);
        let q = 0.5 * rho * v * v * b;
        for step in 0..7 {
            let time = 0.037 * step as f64;
            let e = Complex::from_polar(1.0, w * time);
            let x: [Complex<f64>; 3] = std::array::from_fn(|j| amp[j] * e);
            let xd: [Complex<f64>; 3] = std::array::from_fn(|j| Complex::new(0.0, w) * x[j]);
            let inputs = [-xd[0] / v, -xd[1] / v, x[2]];
            for r in 0..3 {
                let dd = &d[6 * r..6 * r + 6];
                let scale = if r == 2 { q * b } else { q };
                let stiff = PI / 2.0 * kk * kk;
                // F = ½ρV²B(−x1 ż/V − x2 Bθ̇/V + x3 θ + x4 (π/2)K² z/B − x5 ẏ/V + x6 (π/2)K² y/B)
                let spec = scale
                    * (-dd[0] * xd[1].re / v - dd[1] * b * xd[2].re / v
                        + dd[2] * x[2].re
                        + dd[3] * stiff * x[1].re / b
                        - dd[4] * xd[0].re / v
                        + dd[5] * stiff * x[0].re / b);
                let tf: Complex<f64> = (0..3).map(|j| t[r][j] * inputs[j]).sum();
                let tf = scale * tf.re;
                assert!(
                    (spec - tf).abs() < 1e-10 * scale,
                    "row {r} t={time}: {spec} vs {tf}"
                );
            }
        }
    }

    #[test]
    fn flat_plate_transfer_equals_theodorsen_forces() {
        // Cross-module check: the derivative route and the direct Theodorsen forces share
        // C(k) only, so the agreement is to rounding (1e-12 relative).
        let (rho, u, b) = (1.22, 30.0, 31.0);
        for vstar in [1.5, 6.0, 30.0] {
            let omega = 2.0 * PI * u / (vstar * b);
            let t = motion_transfer(&flat_plate_derivatives(vstar), vstar);
            let q = 0.5 * rho * u * u * b;
            let z = Complex::new(-u, 0.0) / Complex::new(0.0, omega); // −ż/V = 1
            for (col, (zz, th)) in [
                (1, (z, Complex::new(0.0, 0.0))),
                (2, (Complex::new(0.0, 0.0), Complex::new(1.0, 0.0))),
            ] {
                let (l, m) = theodorsen_forces(rho, u, b / 2.0, omega, zz, th);
                assert!(
                    (l / q - t[1][col]).norm() < 1e-12 * t[1][col].norm(),
                    "V*={vstar} lift col {col}"
                );
                assert!(
                    (m / (q * b) - t[2][col]).norm() < 1e-12 * t[2][col].norm(),
                    "V*={vstar} moment col {col}"
                );
            }
        }
    }

    fn coefficients() -> Coefficients {
        Coefficients {
            drag: 0.05,
            lift: -0.2,
            moment: 0.12,
            drag_slope: -0.15,
            lift_slope: 4.0,
            moment_slope: 1.1,
            outside: false,
        }
    }

    #[test]
    fn qstc_transfer_equals_transfer_of_qstc_limits() {
        // Two independent writings of Table 2.1 (+errata); exact up to rounding.
        let c = coefficients();
        let b1 = [0.9, -0.3, 0.26];
        for vstar in [2.0, 8.0, 40.0] {
            let a = qstc_motion_transfer(&c, b1, vstar);
            let b = motion_transfer(&qstc_derivatives(&c, b1), vstar);
            for r in 0..3 {
                for j in 0..3 {
                    assert!((a[r][j] - b[r][j]).norm() < 1e-14, "V*={vstar} [{r}][{j}]");
                }
            }
        }
        // V*-dependence only in the θ column
        let (a, b) = (
            qstc_motion_transfer(&c, b1, 2.0),
            qstc_motion_transfer(&c, b1, 20.0),
        );
        for r in 0..3 {
            assert_eq!(a[r][0], b[r][0]);
            assert_eq!(a[r][1], b[r][1]);
            assert!((a[r][2] - b[r][2]).norm() > 1e-3);
        }
    }

    #[test]
    fn qstc_transfer_equals_normalised_qstc_linearisation() {
        // The closed-form matrices of `Qstc::linearization` (eq. 1-43/1-44) turned into
        // transfer functions: F = −K x − R ẋ. Linear table ⇒ exact PCHIP slopes; 1e-10.
        let angle = vec![-10.0, 0.0, 10.0];
        let lin = |c0: f64, s: f64| {
            angle
                .iter()
                .map(|a: &f64| c0 + s * a.to_radians())
                .collect::<Vec<_>>()
        };
        let table = StaticTable {
            angle_deg: angle.clone(),
            drag: lin(0.05, -0.15),
            lift: lin(-0.2, 4.0),
            moment: lin(0.12, 1.1),
            provenance: vec![Provenance::Analytic; 3],
        };
        let b1t = B1Table {
            angle_deg: vec![-10.0, 10.0],
            y: vec![0.9; 2],
            z: vec![-0.3; 2],
            theta: vec![0.26; 2],
            provenance: vec![Provenance::Analytic; 2],
        };
        let (rho, chord, v) = (1.2, 1.17, 11.0);
        let qstc = Qstc {
            coefficients: StaticCoefficients::from_table(&table),
            b1: B1Lengths::from_table(&b1t, chord),
            air_density: rho,
            chord,
            length: 1.0,
            b1_correction: true,
        };
        let m = qstc.linearization(0.0, v);
        let c = qstc.coefficients.at(0.0);
        let vstar = 3.7;
        let omega = 2.0 * PI * v / (vstar * chord);
        let t = qstc_motion_transfer(&c, [0.9, -0.3, 0.26], vstar);
        let q = 0.5 * rho * v * v * chord;
        let iw = Complex::new(0.0, omega);
        for r in 0..3 {
            let scale = if r == 2 { q * chord } else { q };
            for j in 0..3 {
                // unit input: −ẋ_j/V = 1 ⇒ x_j = −V/(iω) for j < 2; θ = 1 for j = 2
                let x = if j < 2 {
                    Complex::new(-v, 0.0) / iw
                } else {
                    Complex::new(1.0, 0.0)
                };
                let f = -(m.stiffness[(r, j)] + iw * m.damping[(r, j)]) * x;
                assert!(
                    (f / scale - t[r][j]).norm() < 1e-10,
                    "[{r}][{j}]: {} vs {}",
                    f / scale,
                    t[r][j]
                );
            }
        }
        // admittance A_mQ per (u/V, w/V) equals the quasi-steady χ
        let chi = qstc_admittance(&c);
        for r in 0..3 {
            let scale = if r == 2 { q * chord } else { q };
            for j in 0..2 {
                assert!(
                    (m.admittance[(r, j)] / scale - chi[2 * r + j].re).abs() < 1e-10,
                    "A_m[{r}][{j}]"
                );
            }
        }
    }

    /// Scanlan transfer functions in Scanlan's coordinates (h, L down; α, M nose-up), per
    /// unit h/B and unit α: L/(½ρU²B) = K²(H4 + iH1) h/B + K²(H3 + iH2) α, same with A for M.
    fn scanlan_transfer(h: [f64; 4], a: [f64; 4], kk: f64) -> [[Complex<f64>; 2]; 2] {
        let k2 = kk * kk;
        [
            [Complex::new(h[3], h[0]) * k2, Complex::new(h[2], h[1]) * k2],
            [Complex::new(a[3], a[0]) * k2, Complex::new(a[2], a[1]) * k2],
        ]
    }

    #[test]
    fn scanlan_conversion_preserves_transfer_functions() {
        let (hs, as_) = ([-2.1, -0.4, 1.3, 0.7], [-0.5, 0.3, 0.2, -0.1]);
        for vstar in [3.0, 11.0] {
            let kk = 2.0 * PI / vstar;
            let (h, a) = scanlan_to_polimi(hs, as_, kk);
            let mut d = [0.0; 18];
            d[6..10].copy_from_slice(&h);
            d[12..16].copy_from_slice(&a);
            let t = motion_transfer(&d, vstar);
            let s = scanlan_transfer(hs, as_, kk);
            // ours per z/B: T(−ż/V)·(−iK); z = −h, F_z = −L, θ = α, F_θ = M.
            let per_z = |tz: Complex<f64>| tz * Complex::new(0.0, -kk);
            // L per h/B = (−F_z) per (−z/B) = F_z per z/B
            assert!((per_z(t[1][1]) - s[0][0]).norm() < 1e-12, "V*={vstar} L/h");
            assert!((-t[1][2] - s[0][1]).norm() < 1e-12, "V*={vstar} L/α");
            assert!((-per_z(t[2][1]) - s[1][0]).norm() < 1e-12, "V*={vstar} M/h");
            assert!((t[2][2] - s[1][1]).norm() < 1e-12, "V*={vstar} M/α");
            let (hb, ab) = polimi_to_scanlan(h, a, kk);
            for i in 0..4 {
                assert!(
                    (hb[i] - hs[i]).abs() < 1e-13 && (ab[i] - as_[i]).abs() < 1e-13,
                    "round trip {i}"
                );
            }
        }
    }

    fn set(angle: f64, scale: f64) -> DerivativeSet {
        let v = vec![2.0, 5.0, 10.0, 20.0];
        DerivativeSet {
            angle_deg: angle,
            reduced_velocity: v.clone(),
            values: v
                .iter()
                .map(|x| std::array::from_fn(|i| scale * (i as f64 + 1.0) * x.sqrt()))
                .collect(),
            provenance: Provenance::Reconstructed,
        }
    }

    #[test]
    fn derivatives_interpolate_knots_angles_and_hold_ends() {
        let fd = FlutterDerivatives::new(&[set(6.0, 2.0), set(0.0, 1.0)]).unwrap();
        assert_eq!(fd.angles_deg(), vec![0.0, 6.0]);
        assert_eq!(fd.vstar_range(0.05), (2.0, 20.0));
        // knots reproduced exactly (PCHIP interpolates)
        assert!((fd.at(5.0, 0.0)[3] - 4.0 * 5f64.sqrt()).abs() < 1e-12);
        // halfway between the angles: mean of the two sets
        let mid = fd.at(10.0, 3f64.to_radians());
        assert!((mid[0] - 1.5 * 10f64.sqrt()).abs() < 1e-12);
        // held beyond V* and angle ends
        assert_eq!(fd.at(50.0, 0.0), fd.at(20.0, 0.0));
        assert_eq!(fd.at(1.0, -0.5), fd.at(2.0, 0.0));
        assert!(FlutterDerivatives::new(&[]).is_err());
        assert!(FlutterDerivatives::new(&[set(1.0, 1.0), set(1.0, 2.0)]).is_err());
    }

    #[test]
    fn admittances_interpolate_complex_values() {
        let a = AdmittanceSet {
            angle_deg: 0.0,
            reduced_velocity: vec![1.0, 2.0, 4.0],
            values: (0..3)
                .map(|k| std::array::from_fn(|i| [i as f64 + k as f64, -(i as f64)]))
                .collect(),
            provenance: Provenance::Reconstructed,
        };
        let adm = Admittances::new(&[a]).unwrap();
        let x = adm.at(2.0, 0.3);
        for (i, xi) in x.iter().enumerate() {
            assert_eq!(*xi, Complex::new(i as f64 + 1.0, -(i as f64)));
        }
        assert_eq!(adm.vstar_range(0.0), (1.0, 4.0));
    }
}
