//! Multimode buffeting in the frequency domain.
//!
//! Buffeting force per metre at node j (README §4 of the data, model-spec §7), u along-wind,
//! w vertical: F_r = ½ρVB s_r χ(f) (b_ru u_j + b_rw w_j), s = (1, 1, B), b the quasi-steady
//! admittances ([`crate::aero::derivatives::qstc_admittance`]: 2C_D, K_D − C_L; 2C_L,
//! K_L + C_D; 2C_M, K_M) and χ Davenport's function on the force AMPLITUDE (so the force
//! PSD scales with χ²). Lumped on the nodes (strip L_j) and projected: the modal force
//! cross-spectrum is S_Q(f) = (½ρVBχ)² Σ_c S_c(f) P_c Coh_c(f) P_cᵀ, with
//! `P_c[m][j]` = L_j Σ_r φ^m_jr s_r b_rc and Coh_c Davenport's coherence between the nodes.
//! Modal response S_q = H S_Q Hᴴ, H(ω) = (K − ω²M + iωC − Q(ω, V))⁻¹, nodal DOF r:
//! S_x = φ_rᵀ S_q φ_r. σ² = ∫ S_x df by the trapezoid rule on a grid of spacing
//! ≤ 1/8 of the narrowest half-power bandwidth 2ζf of the in-wind modes.
//!
//! The statistical bandwidth B_e = (∫S df)²/∫S² df gives the standard error of a
//! time-domain σ̂ over T seconds: ε(σ̂)/σ = 1/(2√(B_e T)) (Bendat & Piersol, Random Data,
//! §8.2, as in [`crate::analysis::buffeting::SpectralStats`]).

use super::aeroelastic::Aeroelastic;
use super::BridgeError;
use crate::aero::admittance::davenport;
use crate::aero::derivatives::qstc_admittance;
use crate::wind::field::scaled_separation;
use crate::wind::turbulence::{von_karman_u, von_karman_w};
use nalgebra::{Complex, DMatrix};
use std::f64::consts::TAU;

/// Options of the buffeting integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuffetingOptions {
    /// Frequency band \[Hz\] (the benchmark: 0.0001–4 rad/s).
    pub band: (f64, f64),
    /// Apply Davenport's admittance (false: quasi-steady, χ = 1).
    pub admittance: bool,
    /// Spanwise coherence (false: full coherence, Coh = 1).
    pub coherence: bool,
}

impl Default for BuffetingOptions {
    fn default() -> Self {
        Self {
            band: (1e-4 / TAU, 4.0 / TAU),
            admittance: true,
            coherence: true,
        }
    }
}

/// Response statistics at one node.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NodeStats {
    /// Node number (1-based).
    pub node: usize,
    /// σ of y \[m\], z \[m\] and θ·B/2 \[m\].
    pub sigma: [f64; 3],
    /// Statistical bandwidths B_e of y, z, θ \[Hz\].
    pub bandwidth: [f64; 3],
}

impl NodeStats {
    /// Relative standard error of a time-domain σ̂ of `dof` over `duration` \[s\] [-].
    pub fn sigma_error(&self, dof: usize, duration: f64) -> f64 {
        0.5 / (self.bandwidth[dof] * duration).sqrt()
    }
}

/// The buffeting response at `v` [m/s].
pub struct Buffeting<'a> {
    ae: &'a Aeroelastic<'a>,
    v: f64,
    options: BuffetingOptions,
    /// P_r[m][j] = L_j φ^m_jr s_r (modes × nodes) for r = y, z, θ.
    p: [DMatrix<f64>; 3],
    /// The admittances b_rc(V*) [-]: the quasi-steady ones, or a section model's gust
    /// transfer ([`Self::with_gust_transfer`]).
    gust: Box<dyn Fn(f64) -> [[Complex<f64>; 2]; 3] + 'a>,
    /// Scaled separations √((C_x Δx)² + (C_z Δz)²) [m] per component.
    distance: [DMatrix<f64>; 2],
}

impl<'a> Buffeting<'a> {
    pub fn new(
        ae: &'a Aeroelastic<'a>,
        v: f64,
        options: BuffetingOptions,
    ) -> Result<Self, BridgeError> {
        if !(v.is_finite() && v > 0.0) {
            return Err(BridgeError::BadInput(format!(
                "mean speed {v} m/s must be positive"
            )));
        }
        let (lo, hi) = options.band;
        if !(lo >= 0.0 && hi > lo && hi.is_finite()) {
            return Err(BridgeError::BadInput(format!(
                "frequency band ({lo}, {hi}) Hz is empty"
            )));
        }
        let model = ae.model;
        let s = [1.0, 1.0, model.section.chord];
        let b = qstc_admittance(&model.section.coefficients);
        let (n, nodes) = (model.modes.len(), model.nodes.len());
        let p = std::array::from_fn(|r| {
            DMatrix::from_fn(n, nodes, |m, j| {
                model.strip[j] * model.modes[m].shape[j][r] * s[r]
            })
        });
        let gust = Box::new(move |_: f64| std::array::from_fn(|r| [b[2 * r], b[2 * r + 1]]));
        let distance = std::array::from_fn(|c| {
            let d = model.turbulence.decay[c];
            DMatrix::from_fn(nodes, nodes, |i, j| {
                let (a, b) = (model.nodes[i], model.nodes[j]);
                scaled_separation(d, [a.x, a.z], [b.x, b.z])
            })
        });
        Ok(Self {
            ae,
            v,
            options,
            p,
            gust,
            distance,
        })
    }

    /// The buffeting forces from a section model's gust transfer G_rc(V*) [-]
    /// (F_r = ½ρVB s_r χ Σ_c G_rc g_c, e.g.
    /// [`super::section_transfer::LinearisedSection::gust_transfer`]) instead of the
    /// quasi-steady admittances of the data.
    pub fn with_gust_transfer(mut self, gust: impl Fn(f64) -> [[Complex<f64>; 2]; 3] + 'a) -> Self {
        self.gust = Box::new(gust);
        self
    }

    /// Cross-spectrum S_Q(f) [N²/Hz for shapes in m] of the generalised buffeting forces
    /// Q_m = Σ_j φ^m_j·F_j at `f` \[Hz\] (> 0).
    pub fn modal_force_psd(&self, f: f64) -> DMatrix<Complex<f64>> {
        let (model, v) = (self.ae.model, self.v);
        let t = &model.turbulence;
        let sec = &model.section;
        let chi = if self.options.admittance {
            davenport(f, sec.chord, v)
        } else {
            1.0
        };
        let q = 0.5 * sec.air_density * v * sec.chord * chi;
        let spectra = [
            von_karman_u(f, t.intensity[0] * v, t.length_scale[0], v),
            von_karman_w(f, t.intensity[1] * v, t.length_scale[1], v),
        ];
        let n = self.ae.dim();
        let g = (self.gust)(v / (f * sec.chord));
        let mut sq = DMatrix::<Complex<f64>>::zeros(n, n);
        for (c, spectrum) in spectra.iter().enumerate() {
            let coh = if self.options.coherence {
                self.distance[c].map(|d| (-f * d / v).exp())
            } else {
                DMatrix::from_element(self.distance[c].nrows(), self.distance[c].ncols(), 1.0)
            };
            let pc = (0..3).fold(DMatrix::<Complex<f64>>::zeros(n, coh.nrows()), |acc, r| {
                acc + self.p[r].map(|x| g[r][c] * x)
            });
            // P Coh Pᴴ with the real Coh in real products: (A + iB)(Re − i Im)ᵀ
            let (re, im) = (pc.map(|x| x.re), pc.map(|x| x.im));
            let (a, b) = (&re * &coh, &im * &coh);
            let real = &a * re.transpose() + &b * im.transpose();
            let imag = &b * re.transpose() - &a * im.transpose();
            let w = q * q * spectrum;
            sq += real.zip_map(&imag, |x, y| Complex::new(w * x, w * y));
        }
        sq
    }

    /// Modal response cross-spectrum S_q(f) [unit²/Hz] at `f` \[Hz\] (> 0).
    pub fn modal_psd(&self, f: f64) -> DMatrix<Complex<f64>> {
        let (n, v) = (self.ae.dim(), self.v);
        let sq = self.modal_force_psd(f);
        let omega = TAU * f;
        let [m, c, k] = self.ae.structure();
        let mut z = -self.ae.modal_aero(omega, v);
        for i in 0..n {
            z[(i, i)] += Complex::new(k[i] - omega * omega * m[i], omega * c[i]);
        }
        let h = z
            .lu()
            .try_inverse()
            .unwrap_or_else(|| DMatrix::from_element(n, n, Complex::new(f64::INFINITY, 0.0)));
        &h * sq * h.adjoint()
    }

    /// PSD [m²/Hz] of y, z and θ·B/2 at node index `j` from the modal cross-spectrum.
    pub fn node_psd(&self, sq: &DMatrix<Complex<f64>>, j: usize) -> [f64; 3] {
        let model = self.ae.model;
        let half_b = 0.5 * model.section.chord;
        std::array::from_fn(|r| {
            let scale = if r == 2 { half_b * half_b } else { 1.0 };
            let phi: Vec<f64> = model.modes.iter().map(|m| m.shape[j][r]).collect();
            let mut s = 0.0;
            for a in 0..phi.len() {
                for b in 0..phi.len() {
                    s += phi[a] * sq[(a, b)].re * phi[b];
                }
            }
            s * scale
        })
    }

    /// σ and B_e at the nodes numbered `nodes` (1-based). `narrowest` \[Hz\] is the
    /// smallest half-power bandwidth 2ζf of the in-wind modes, which sets the grid.
    pub fn node_stats(
        &self,
        nodes: &[usize],
        narrowest: f64,
    ) -> Result<Vec<NodeStats>, BridgeError> {
        Ok(self.stats(nodes, narrowest)?.0)
    }

    /// As [`Self::node_stats`], and the σ of every modal coordinate [unit of the shapes'
    /// normalisation] on the same grid.
    pub fn stats(
        &self,
        nodes: &[usize],
        narrowest: f64,
    ) -> Result<(Vec<NodeStats>, Vec<f64>), BridgeError> {
        let idx: Vec<usize> = nodes
            .iter()
            .map(|&id| self.ae.model.node_index(id))
            .collect::<Result<_, _>>()?;
        let (lo, hi) = self.options.band;
        let df = (narrowest.max(1e-6) / 8.0).min((hi - lo) / 400.0);
        let n = ((hi - lo) / df).ceil() as usize;
        if n > 2_000_000 {
            return Err(BridgeError::BadInput(format!(
                "{n} frequency points needed (a mode is nearly undamped): refused"
            )));
        }
        let h = (hi - lo) / n as f64;
        let mut acc = vec![[[0.0; 3]; 2]; idx.len()];
        let mut modal = vec![0.0; self.ae.dim()];
        for i in 0..=n {
            let f = (lo + i as f64 * h).max(1e-9);
            let wgt = if i == 0 || i == n { 0.5 * h } else { h };
            let sq = self.modal_psd(f);
            for (m, x) in modal.iter_mut().enumerate() {
                *x += wgt * sq[(m, m)].re;
            }
            for (a, &j) in acc.iter_mut().zip(&idx) {
                let s = self.node_psd(&sq, j);
                for r in 0..3 {
                    a[0][r] += wgt * s[r];
                    a[1][r] += wgt * s[r] * s[r];
                }
            }
        }
        let node_stats = nodes
            .iter()
            .zip(acc)
            .map(|(&node, a)| NodeStats {
                node,
                sigma: a[0].map(|x| x.max(0.0).sqrt()),
                bandwidth: std::array::from_fn(|r| {
                    if a[1][r] > 0.0 {
                        a[0][r] * a[0][r] / a[1][r]
                    } else {
                        0.0
                    }
                }),
            })
            .collect();
        Ok((
            node_stats,
            modal.into_iter().map(|x| x.max(0.0).sqrt()).collect(),
        ))
    }
}
