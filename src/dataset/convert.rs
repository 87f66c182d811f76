//! Scanlan ↔ PoliMi flutter derivatives (model-spec §4, extended to the *5, *6 and P terms).
//!
//! Scanlan (Simiu & Scanlan; K = ωB/V; h and L down, p and D downwind, α and M nose-up):
//!
//!     L = ½ρV²B (K H1 ḣ/V + K H2 Bα̇/V + K² H3 α + K² H4 h/B + K H5 ṗ/V + K² H6 p/B)
//!     D = ½ρV²B (K P1 ṗ/V + K P2 Bα̇/V + K² P3 α + K² P4 p/B + K P5 ḣ/V + K² P6 h/B)
//!     M = ½ρV²B² (K A1 ḣ/V + K A2 Bα̇/V + K² A3 α + K² A4 h/B + K A5 ṗ/V + K² A6 p/B)
//!
//! PoliMi (V* = V/(fB), (π/2)K² = π/(2V_ω*²) with V_ω* = V/(ωB) = 1/K): p1, p4 go with z;
//! p5, p6 with y. With K = ωB/V:
//!
//!     h1 = −K H1, h2 = K H2, h3 = −K² H3, h4 = (2/π) H4, h5 = −K H5, h6 = (2/π) H6
//!     a1 =  K A1, a2 = −K A2, a3 = K² A3, a4 = −(2/π) A4, a5 = K A5, a6 = −(2/π) A6
//!     p1 = −K P5, p2 = K P2, p3 = −K² P3, p4 = (2/π) P6, p5 = −K P1, p6 = (2/π) P4
//!
//! The test `scanlan_import` in `tests/datasets.rs` checks it on the complex transfer
//! functions and against a published Scanlan/PoliMi pair (IABSE TG3.1 step 2a).

use super::{DerivativeSet, ScanlanSet, VelocityBasis};
use std::f64::consts::{PI, TAU};

/// (PoliMi index, Scanlan index, kind) for each derivative: kind 1 is K·X, 2 is K²·X, 0 is
/// (2/π)·X, with the sign. Indices into [p1..p6, h1..h6, a1..a6] / [P1..P6, H1..H6, A1..A6].
const MAP: [(usize, usize, u8, f64); 18] = [
    (0, 4, 1, -1.0),   // p1 = −K P5
    (1, 1, 1, 1.0),    // p2 = K P2
    (2, 2, 2, -1.0),   // p3 = −K² P3
    (3, 5, 0, 1.0),    // p4 = (2/π) P6
    (4, 0, 1, -1.0),   // p5 = −K P1
    (5, 3, 0, 1.0),    // p6 = (2/π) P4
    (6, 6, 1, -1.0),   // h1 = −K H1
    (7, 7, 1, 1.0),    // h2 = K H2
    (8, 8, 2, -1.0),   // h3 = −K² H3
    (9, 9, 0, 1.0),    // h4 = (2/π) H4
    (10, 10, 1, -1.0), // h5 = −K H5
    (11, 11, 0, 1.0),  // h6 = (2/π) H6
    (12, 12, 1, 1.0),  // a1 = K A1
    (13, 13, 1, -1.0), // a2 = −K A2
    (14, 14, 2, 1.0),  // a3 = K² A3
    (15, 15, 0, -1.0), // a4 = −(2/π) A4
    (16, 16, 1, 1.0),  // a5 = K A5
    (17, 17, 0, -1.0), // a6 = −(2/π) A6
];

fn factor(kind: u8, k: f64) -> f64 {
    match kind {
        1 => k,
        2 => k * k,
        _ => 2.0 / PI,
    }
}

/// PoliMi [p1..p6, h1..h6, a1..a6] [-] from Scanlan [P1..P6, H1..H6, A1..A6] [-] at
/// K = ωB/V [-].
pub fn scanlan_to_polimi(scanlan: &[f64; 18], k: f64) -> [f64; 18] {
    let mut d = [0.0; 18];
    for (ip, is, kind, sign) in MAP {
        d[ip] = sign * factor(kind, k) * scanlan[is];
    }
    d
}

/// Scanlan [P1..P6, H1..H6, A1..A6] [-] from PoliMi [p1..p6, h1..h6, a1..a6] [-] at
/// K = ωB/V [-]; the inverse of [`scanlan_to_polimi`].
pub fn polimi_to_scanlan(polimi: &[f64; 18], k: f64) -> [f64; 18] {
    let mut s = [0.0; 18];
    for (ip, is, kind, sign) in MAP {
        s[is] = polimi[ip] / (sign * factor(kind, k));
    }
    s
}

impl VelocityBasis {
    /// PoliMi V* = V/(fB) [-] of a reduced velocity `x` [-] on this basis.
    pub fn to_vstar(self, x: f64) -> f64 {
        match self {
            Self::Frequency => x,
            Self::Circular => TAU * x,
        }
    }
}

/// A Scanlan set in PoliMi notation on V* = V/(fB).
pub fn scanlan_set_to_polimi(set: &ScanlanSet) -> DerivativeSet {
    let vstar: Vec<f64> = set
        .reduced_velocity
        .iter()
        .map(|&x| set.reduced_velocity_basis.to_vstar(x))
        .collect();
    DerivativeSet {
        angle_deg: set.angle_deg,
        values: set
            .values
            .iter()
            .zip(&vstar)
            .map(|(row, &vs)| scanlan_to_polimi(row, TAU / vs))
            .collect(),
        reduced_velocity: vstar,
        provenance: set.provenance,
    }
}

/// A PoliMi set in Scanlan notation on the reduced velocity `basis` (for export and tests).
pub fn polimi_set_to_scanlan(set: &DerivativeSet, basis: VelocityBasis) -> ScanlanSet {
    let to_basis = |vs: f64| match basis {
        VelocityBasis::Frequency => vs,
        VelocityBasis::Circular => vs / TAU,
    };
    ScanlanSet {
        angle_deg: set.angle_deg,
        reduced_velocity: set.reduced_velocity.iter().map(|&v| to_basis(v)).collect(),
        reduced_velocity_basis: basis,
        values: set
            .values
            .iter()
            .zip(&set.reduced_velocity)
            .map(|(row, &vs)| polimi_to_scanlan(row, TAU / vs))
            .collect(),
        provenance: set.provenance,
    }
}
