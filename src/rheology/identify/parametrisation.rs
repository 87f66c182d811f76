//! The identification parametrisation of a structure of elements: stable poles in the
//! measured band, zero static gain and no turbulence feed-through by construction.

use super::target::{anchor_weight, DampingPart, FitTarget};
use crate::least_squares;
use crate::rheology::element::{Element, Order};
use nalgebra::{Complex, DMatrix, DVector};

/// Bounds of the poles of the fit, from the measured band.
#[derive(Debug, Clone, Copy)]
pub(super) struct PoleBounds {
    pub(super) ln_lo: f64,
    pub(super) ln_hi: f64,
}

/// The poles of a fit lie in [Ω_min/F, F·Ω_max] of the measured reduced frequencies, F this
/// factor [-]: a pole far outside the band is not determined by the data, and its gain acts
/// in the band as a pure damping or stiffness that turns into anything outside it (a Great
/// Belt F_z/(−ż/V) element with its pole 30 Ω_max had k1 = −2394, a negative heave damping
/// below the first measured V* that destabilised the section from 3 m/s).
pub const POLE_BAND_FACTOR: f64 = 3.0;

/// Smallest damping ratio of an order-2 element's pole pair [-]: 1/√2, the least at which
/// the pair has no resonant peak (|1/(s² + 2ζωs + ω²)| decreasing in frequency). An RM
/// state is an aerodynamic memory (Wagner/Küssner-type lags are real exponentials), not an
/// oscillator: a lighter pair is a mode of its own whose frequency grows with V (ω_RM =
/// ΩV/B) and crosses every structural mode at some speed, where it can coalesce with it
/// and flutter; the bb3t fits with ζ down to 0.02 did so at 1–2 m/s.
pub const ZETA_MIN: f64 = std::f64::consts::FRAC_1_SQRT_2;

const LN_ZETA: (f64, f64) = (-0.346_573_590_279_972_6, 2.995_732_273_553_991); // ln ZETA_MIN, ln 20

/// Reduced frequencies beyond the data where a direct term's added damping is checked, as
/// multiples of the highest measured Ω [-] (V* from the first measured point down to 0).
const BEYOND_DATA: [f64; 6] = [1.5, 2.5, 5.0, 10.0, 100.0, 1.0e4];

/// Weight of the no-negative-damping-beyond-the-data rows relative to the residuals [-]:
/// a violation of the fit's size costs 100 times its misfit, so it is a constraint in effect.
const BEYOND_DATA_WEIGHT: f64 = 10.0;

/// Levenberg–Marquardt on residuals defined everywhere, from `p0` (central differences of
/// relative step 1e-6; μ from 1e-3, ×4 on a rejected trial, ÷3 on an accepted step).
pub(super) fn minimise(
    p0: &[f64],
    m: usize,
    residuals: &dyn least_squares::Residuals,
    max_iterations: usize,
) -> Vec<f64> {
    let options = least_squares::Options {
        max_iterations,
        differences: least_squares::Differences::Central { relative: 1e-6 },
        parallel_jacobian: false,
        initial_damping: 1e-3,
        damping_growth: 4.0,
        damping_decrease: 3.0,
        min_damping: 1e-12,
        max_damping: 1e12,
        max_trials: usize::MAX,
        max_step: f64::INFINITY,
        min_relative_decrease: 1e-12,
    };
    least_squares::minimise(p0, m, residuals, &options)
        .expect("residuals defined everywhere")
        .params
}

fn logistic(p: f64) -> f64 {
    1.0 / (1.0 + (-p).exp())
}
fn logit(t: f64) -> f64 {
    (t / (1.0 - t)).ln()
}

/// A fitted structure in the identification parametrisation.
#[derive(Debug, Clone)]
pub(super) struct Parametrisation<'a> {
    pub(super) orders: &'a [Order],
    pub(super) turbulence: bool,
    pub(super) bounds: PoleBounds,
    /// Direct terms: the damping part whose extrapolation beyond the data may not fall
    /// below the least of 0 and its value at the highest measured Ω.
    pub(super) damping: Option<DampingPart>,
}

impl Parametrisation<'_> {
    fn carries_rate(&self, k: usize) -> bool {
        !self.turbulence && k == 0
    }

    fn n_params_of(&self, k: usize) -> usize {
        match self.orders[k] {
            Order::Zero => 1,
            Order::One => 2 + self.carries_rate(k) as usize,
            Order::Two => 3 + !self.turbulence as usize,
        }
    }

    pub(super) fn n_params(&self) -> usize {
        (0..self.orders.len()).map(|k| self.n_params_of(k)).sum()
    }

    fn pole(&self, p: f64) -> f64 {
        (self.bounds.ln_lo + (self.bounds.ln_hi - self.bounds.ln_lo) * logistic(p)).exp()
    }

    /// ln ζ bounds of an order-2 element of natural frequency `omega`: ζ ∈ [ZETA_MIN, 20], 2ζω
    /// within the upper pole bound, so the fast real pole of an overdamped pair (≈ −2ζω)
    /// stays in the band too — it, not ω, sets the explicit integrator's step — and the
    /// slowest pole decaying no slower than the lower pole bound b: ζω ≥ b for a light
    /// pair, ω(ζ − √(ζ² − 1)) ≥ b, i.e. ζ ≤ (ω/b + b/ω)/2, for an overdamped one. Without
    /// the last two, the joint bb3t fit put a pair at ω = b with ζ = 0.02 (a 120 s period at
    /// 14 m/s) and an overdamped one with a pole at b/40: they carry the step force of an
    /// initial offset for minutes, and the full-bridge growth rates drifted with it.
    fn ln_zeta_bounds(&self, omega: f64) -> (f64, f64) {
        let (ln_w, ln_b) = (omega.ln(), self.bounds.ln_lo);
        let overdamped_slowest = (0.5 * ((ln_w - ln_b).exp() + (ln_b - ln_w).exp())).ln();
        let lo = LN_ZETA.0.max(ln_b - ln_w);
        let hi = LN_ZETA
            .1
            .min(self.bounds.ln_hi - (2.0 * omega).ln())
            .min(overdamped_slowest);
        // at the top of the band ζ_min wins over 2ζω ≤ the bound (a fast pole √2 above it)
        (lo, hi.max(lo))
    }

    /// Number of beyond-the-data rows of one target.
    pub(super) fn n_beyond(&self) -> usize {
        if self.damping.is_some() {
            BEYOND_DATA.len()
        } else {
            0
        }
    }

    /// Beyond-the-data rows: BEYOND_DATA_WEIGHT · max(0, floor − c(Ω)) · (Ω_max for θ), c
    /// the added damping, floor = min(0, c of the difference at the highest measured Ω).
    pub(super) fn beyond_data(&self, p: &[f64], target: &FitTarget, out: &mut [f64]) {
        let Some(part) = self.damping else { return };
        let (w_max, floor) = target.edge_damping(part);
        let unit = match part {
            DampingPart::Real => 1.0,
            DampingPart::ImagOverOmega => w_max,
        };
        for (o, f) in out.iter_mut().zip(BEYOND_DATA) {
            let w = f * w_max;
            let c = part.of_transfer(self.transfer(p, w), w);
            *o = BEYOND_DATA_WEIGHT * (floor - c).max(0.0) * unit;
        }
    }

    fn pole_param(&self, pole: f64) -> f64 {
        let t = (pole.ln() - self.bounds.ln_lo) / (self.bounds.ln_hi - self.bounds.ln_lo);
        logit(t.clamp(1e-6, 1.0 - 1e-6))
    }

    /// Element k's natural parameters from its slice of p: order 1 (d1, g, λ); order 2
    /// (m, ρ, ω², 2ζω); order 0 (d1).
    fn natural(&self, k: usize, p: &[f64]) -> [f64; 4] {
        match self.orders[k] {
            Order::Zero => [p[0], 0.0, 0.0, 0.0],
            Order::One => {
                let (d1, rest) = if self.carries_rate(k) {
                    (p[0], &p[1..])
                } else {
                    (0.0, p)
                };
                [d1, rest[0], self.pole(rest[1]), 0.0]
            }
            Order::Two => {
                let (m, rho, rest) = if self.turbulence {
                    (p[0], 0.0, &p[1..])
                } else {
                    (p[0], p[1], &p[2..])
                };
                let omega = self.pole(rest[0]);
                let (lo, hi) = self.ln_zeta_bounds(omega);
                let zeta = (lo + (hi - lo) * logistic(rest[1])).exp();
                [m, rho, omega * omega, 2.0 * zeta * omega]
            }
        }
    }

    fn slices<'s, 'p: 's>(&'s self, p: &'p [f64]) -> impl Iterator<Item = (usize, &'p [f64])> + 's {
        let mut start = 0;
        (0..self.orders.len()).map(move |k| {
            let n = self.n_params_of(k);
            let s = &p[start..start + n];
            start += n;
            (k, s)
        })
    }

    pub(super) fn transfer(&self, p: &[f64], omega: f64) -> Complex<f64> {
        let s = Complex::new(0.0, omega);
        self.slices(p)
            .map(|(k, pk)| {
                let q = self.natural(k, pk);
                match self.orders[k] {
                    Order::Zero => s * q[0],
                    Order::One => s * q[0] + s * q[1] / (s + q[2]),
                    Order::Two => {
                        let (m, rho, a0, a1) = (q[0], q[1], q[2], q[3]);
                        s * m * (s * rho + a0) * (s + a1 - rho) / (s * s + s * a1 + a0)
                    }
                }
            })
            .sum()
    }

    /// Every element's high-frequency gains [d0, d1] (H → d1 s + d0 as s → ∞).
    pub(super) fn high_frequency_gains(&self, p: &[f64]) -> Vec<[f64; 2]> {
        self.slices(p)
            .map(|(k, pk)| {
                let q = self.natural(k, pk);
                match self.orders[k] {
                    Order::Zero => [0.0, q[0]],
                    Order::One => [q[1], q[0]],
                    Order::Two => [q[0] * (q[2] - q[1] * q[1]), q[0] * q[1]],
                }
            })
            .collect()
    }

    /// Mechanical elements (k1, r1, k2 = 0, r2, m) with the same transfer function.
    pub(super) fn elements(&self, p: &[f64]) -> Vec<Element> {
        self.slices(p)
            .map(|(k, pk)| {
                let q = self.natural(k, pk);
                match self.orders[k] {
                    Order::Zero => Element {
                        order: Order::Zero,
                        k1: 0.0,
                        r1: q[0],
                        k2: 0.0,
                        r2: 0.0,
                        m: 0.0,
                    },
                    Order::One => {
                        // d1 = r1 r2/R, g = k1 r2²/R², λ = k1/R with R = r1 + r2 (k2 = 0):
                        // a = g/λ = r2²/R and r2 = a + d1.
                        let (d1, g, lambda) = (q[0], q[1], q[2]);
                        if g == 0.0 && d1 == 0.0 {
                            return disconnected(Order::One, [lambda, 0.0]);
                        }
                        let a = g / lambda;
                        let r2 = a + d1;
                        let r = r2 * r2 / a;
                        Element {
                            order: Order::One,
                            k1: lambda * r,
                            r1: r - r2,
                            k2: 0.0,
                            r2,
                            m: 0.0,
                        }
                    }
                    Order::Two => {
                        let (m, rho, a0, a1) = (q[0], q[1], q[2], q[3]);
                        if m == 0.0 {
                            return disconnected(Order::Two, [a0, a1]);
                        }
                        Element {
                            order: Order::Two,
                            k1: a0 * m,
                            r1: m * rho,
                            k2: 0.0,
                            r2: m * (a1 - rho),
                            m,
                        }
                    }
                }
            })
            .collect()
    }

    /// Indices of the parameters the model is linear in when every ρ is 0 (d1, g, m).
    pub(super) fn linear_indices(&self) -> Vec<usize> {
        let mut out = Vec::new();
        let mut start = 0;
        for k in 0..self.orders.len() {
            match self.orders[k] {
                Order::Zero => out.push(start),
                Order::One => {
                    out.push(start);
                    if self.carries_rate(k) {
                        out.push(start + 1);
                    }
                }
                Order::Two => out.push(start),
            }
            start += self.n_params_of(k);
        }
        out
    }

    /// Starting points: poles spread over the measured band (shifted per start, in both
    /// orders of the elements), ζ = 1 (or its bound),
    /// ρ = 0, linear gains by least squares.
    pub(super) fn starts(&self, target: &FitTarget) -> Vec<Vec<f64>> {
        let (w_lo, w_hi) = target
            .omegas()
            .fold((f64::INFINITY, 0.0f64), |(a, b), w| (a.min(w), b.max(w)));
        let n_dyn = self
            .orders
            .iter()
            .filter(|o| **o != Order::Zero)
            .count()
            .max(1);
        let linear = self.linear_indices();
        let shifts = [-0.6, -0.3, 0.0, 0.3, 0.6, 1.0];
        shifts
            .iter()
            .flat_map(|&shift| [(shift, false), (shift, true)])
            .map(|(shift, reversed)| {
                let mut p = vec![0.0; self.n_params()];
                let mut dyn_index = 0;
                let mut start = 0;
                for k in 0..self.orders.len() {
                    let n = self.n_params_of(k);
                    if self.orders[k] != Order::Zero {
                        let slot = if reversed {
                            n_dyn - 1 - dyn_index
                        } else {
                            dyn_index
                        };
                        let t = ((slot as f64 + 0.5 + shift) / n_dyn as f64).clamp(-0.5, 1.5);
                        let pole = (w_lo.ln() + t * (w_hi.ln() - w_lo.ln())).exp();
                        match self.orders[k] {
                            Order::One => p[start + n - 1] = self.pole_param(pole),
                            _ => {
                                p[start + n - 2] = self.pole_param(pole);
                                let (lo, hi) = self.ln_zeta_bounds(pole);
                                p[start + n - 1] =
                                    logit(((1.0f64.ln() - lo) / (hi - lo)).clamp(1e-6, 1.0 - 1e-6));
                            }
                        }
                        dyn_index += 1;
                    }
                    start += n;
                }
                self.solve_linear(&mut p, &linear, target);
                p
            })
            .collect()
    }

    /// Least-squares values of the `linear` parameters with the others fixed (and ρ = 0).
    pub(super) fn solve_linear(&self, p: &mut [f64], linear: &[usize], target: &FitTarget) {
        let n = target.vstar.len();
        let mut a = DMatrix::zeros(2 * n, linear.len());
        for &i in linear {
            p[i] = 0.0;
        }
        for (c, &i) in linear.iter().enumerate() {
            p[i] = 1.0;
            for (r, w) in target.omegas().enumerate() {
                let h = self.transfer(p, w);
                a[(r, c)] = h.re;
                a[(n + r, c)] = h.im;
            }
            p[i] = 0.0;
        }
        let b = DVector::from_iterator(
            2 * n,
            target
                .difference
                .iter()
                .map(|d| d.re)
                .chain(target.difference.iter().map(|d| d.im)),
        );
        if let Ok(x) = a.svd(true, true).solve(&b, 1e-12) {
            for (c, &i) in linear.iter().enumerate() {
                p[i] = x[c];
            }
        }
    }

    pub(super) fn residuals(&self, p: &[f64], target: &FitTarget, out: &mut DVector<f64>) {
        let n = target.vstar.len();
        for (r, (w, d)) in target.omegas().zip(&target.difference).enumerate() {
            let e = self.transfer(p, w) - d;
            out[r] = e.re;
            out[n + r] = e.im;
        }
        let nb = self.n_beyond();
        self.beyond_data(p, target, &mut out.as_mut_slice()[2 * n..2 * n + nb]);
        self.anchor_rows(p, target, 1.0, &mut out.as_mut_slice()[2 * n + nb..]);
    }

    /// Two rows (re, im) per anchor: its residual × √(its weight), times `scale`.
    pub(super) fn anchor_rows(&self, p: &[f64], target: &FitTarget, scale: f64, out: &mut [f64]) {
        let w = anchor_weight(target).sqrt() * scale;
        for (k, a) in target.anchors.iter().enumerate() {
            let e = (self.transfer(p, std::f64::consts::TAU / a.vstar) - a.difference) * w;
            out[2 * k] = e.re;
            out[2 * k + 1] = e.im;
        }
    }

    pub(super) fn least_squares(
        &self,
        p0: &[f64],
        target: &FitTarget,
        max_iterations: usize,
    ) -> Vec<f64> {
        let residuals = |p: &[f64], out: &mut DVector<f64>| {
            self.residuals(p, target, out);
            true
        };
        let m = 2 * (target.vstar.len() + target.anchors.len()) + self.n_beyond();
        minimise(p0, m, &residuals, max_iterations)
    }

    /// Worst shortfall of the added damping below its floor beyond the data [-], in the
    /// units of the error (normalised by `scale`); 0 when it never falls below.
    pub(super) fn beyond_data_shortfall(&self, p: &[f64], target: &FitTarget, scale: f64) -> f64 {
        let mut rows = vec![0.0; self.n_beyond()];
        self.beyond_data(p, target, &mut rows);
        rows.iter().fold(0.0f64, |a, r| a.max(*r)) / BEYOND_DATA_WEIGHT / scale
    }

    /// Indices of the pole parameters in an element-by-element parameter vector (p_λ of an
    /// order-1 element, p_ω and p_ζ of an order-2 one: the last of each element's slice).
    pub(super) fn pole_indices(&self) -> Vec<usize> {
        let mut out = Vec::new();
        let mut start = 0;
        for k in 0..self.orders.len() {
            let n = self.n_params_of(k);
            // as many pole parameters as states: none, λ, or ω and ζ
            let poles = self.orders[k].n_states();
            out.extend(start + n - poles..start + n);
            start += n;
        }
        out
    }
}

/// An element of zero transfer function that keeps its poles (so that it shares the states
/// of the same element at other angles): the deck-side pair is cut (k1 = r1 = 0) and the
/// ground side holds the poles, s + a0 (k2 = a0, r2 = 1) or s² + a1 s + a0 (m = 1, r2 = a1,
/// k2 = a0). A gain that the linear least squares solves to exactly zero (a measured
/// function that vanishes at one angle, Θ/U of bb3t at 3°) gives one.
fn disconnected(order: Order, den: [f64; 2]) -> Element {
    match order {
        Order::Two => Element {
            order,
            k1: 0.0,
            r1: 0.0,
            k2: den[0],
            r2: den[1],
            m: 1.0,
        },
        _ => Element {
            order,
            k1: 0.0,
            r1: 0.0,
            k2: den[0],
            r2: 1.0,
            m: 0.0,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::super::{identify_term, FitOptions};
    use super::*;
    use crate::rheology::InputComponent;

    fn model(orders: &[Order], turbulence: bool) -> Parametrisation<'_> {
        Parametrisation {
            orders,
            turbulence,
            bounds: PoleBounds {
                ln_lo: (0.01f64).ln(),
                ln_hi: (100.0f64).ln(),
            },
            damping: None,
        }
    }

    /// The identification parametrisation and the mechanical elements it writes have the
    /// same transfer function (exact algebra: 1e-10 relative covers the rounding of the
    /// r2²/a division).
    #[test]
    fn parametrisation_maps_to_mechanical_elements() {
        let orders = [Order::One, Order::One, Order::Two, Order::Two];
        for turbulence in [false, true] {
            let m = model(&orders, turbulence);
            let p: Vec<f64> = (0..m.n_params())
                .map(|i| 0.7 * ((i as f64) * 1.3).sin() - 0.2)
                .collect();
            let elements = m.elements(&p);
            for &w in &[0.05, 0.4, 2.0, 9.0] {
                let h: Complex<f64> = elements.iter().map(|e| e.transfer(w)).sum();
                let hm = m.transfer(&p, w);
                assert!((h - hm).norm() < 1e-10 * (1.0 + h.norm()), "{h} vs {hm}");
            }
            for e in &elements {
                let r = e.realisation().unwrap();
                assert!(r.static_gain.abs() < 1e-12);
                if turbulence {
                    assert!(r.rate_gain.abs() < 1e-12, "{e:?}");
                }
            }
        }
    }

    /// A disconnected element (a gain solved to exactly zero) has a zero transfer function
    /// and keeps its poles, so it shares the states of the same element at other angles.
    #[test]
    fn zero_gain_elements_keep_their_poles() {
        for (order, den) in [(Order::One, [0.7, 0.0]), (Order::Two, [2.5, 0.4])] {
            let e = disconnected(order, den);
            let r = e.realisation().unwrap();
            assert_eq!(r.den[0], den[0]);
            if order == Order::Two {
                assert_eq!(r.den[1], den[1]);
            }
            for w in [0.1, 1.0, 10.0] {
                assert_eq!(e.transfer(w).norm(), 0.0, "{e:?}");
            }
        }
    }

    /// A target made of known elements (one order-1, one order-2 buffeting element, poles
    /// within the band the identification admits for these V*) is recovered: normalised
    /// error ≤ 1e-8 with no more than their 3 states.
    #[test]
    fn recovers_a_synthetic_buffeting_target() {
        let orders = [Order::One, Order::Two];
        let vstar: Vec<f64> = (0..40).map(|i| 2.0 + 0.7 * i as f64).collect();
        let (w_lo, w_hi) = (
            std::f64::consts::TAU / vstar[vstar.len() - 1],
            std::f64::consts::TAU / vstar[0],
        );
        let truth = Parametrisation {
            bounds: PoleBounds {
                ln_lo: (w_lo / POLE_BAND_FACTOR).ln(),
                ln_hi: (w_hi * POLE_BAND_FACTOR).ln(),
            },
            ..model(&orders, true)
        };
        let p_true = [-0.8, 0.4, 1.1, -0.3, 0.2];
        let difference: Vec<_> = vstar
            .iter()
            .map(|v| truth.transfer(&p_true, std::f64::consts::TAU / v))
            .collect();
        let measured = difference.iter().map(|d| d + 2.0).collect();
        let target = FitTarget {
            vstar,
            difference,
            measured,
            anchors: vec![],
        };
        let fit = identify_term(
            &[0.0],
            &[target],
            InputComponent::W,
            None,
            &FitOptions {
                error_target: 1e-8,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(fit.meets_target, "{fit:?}");
        assert!(fit.orders.iter().map(|o| o.n_states()).sum::<usize>() <= 3);
    }
}
