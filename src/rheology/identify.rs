//! Identification of RM elements from difference transfer functions (thesis §4.3, eq. 4-34).
//!
//! Input: for one term (force × input) and one mean angle, a V* grid with the complex
//! difference D(V*) = measured − QSTC and the measured transfer function itself (for the
//! error normalisation), in the RM normalisation (force / ½ρV²B(×B) per unit ψ).
//!
//! Every element is fitted in a parametrisation that makes the constraints hold by
//! construction — stable poles, zero static gain (H → 0 as Ω → 0, so the QSTC alone holds
//! at high V*), and for turbulence inputs no ψ' feed-through — while the gains keep both
//! signs (no passivity constraint):
//!
//! - order 1 (mechanical k2 = 0): H = d1 s + g s/(s + λ), parameters (d1, g, p_λ);
//!   only the first element of a motion term carries d1, turbulence terms have none;
//! - order 2 (mechanical k2 = 0): H = m s (ω² + ρ s)(s + 2ζω − ρ)/(s² + 2ζωs + ω²),
//!   parameters (m, ρ, p_ω, p_ζ); ρ = 0 (no feed-through) on turbulence terms;
//!
//! with λ, ω mapped from p by a logistic function onto [Ω_min/3, 3 Ω_max] of the data and
//! ζ onto [1/√2, 20], no pole decaying slower than the lower bound (poles comparable with the
//! measured band, thesis §4.3). The cost
//! Σ|H − D|² is minimised by Levenberg–Marquardt; structures are tried from the smallest
//! ([1], [1,1], [2], …) until every angle meets the error target; angles are fitted by
//! continuation from the angle nearest 0°, each starting from its neighbour's parameters.
//! With several angles, a joint fit then shares the poles across the angles (only the gains
//! change with the angle), starting from those continuation fits: the bank runs one set of
//! states per element instead of one per element and angle.

use super::element::{Element, Order};
use super::parameters::{
    AngleParameters, ForceComponent, InputComponent, RmParameters, TermParameters,
};
use nalgebra::{Complex, DMatrix, DVector};
use thiserror::Error;

/// Why a term cannot be identified.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum IdentifyError {
    #[error("term {0}: {1}")]
    BadTarget(String, String),
}

/// The data of one term at one mean angle.
#[derive(Debug, Clone, PartialEq)]
pub struct FitTarget {
    /// Reduced velocities V* = V/(fB) [-], > 0.
    pub vstar: Vec<f64>,
    /// Difference transfer function D = measured − QSTC [-] at each V*.
    pub difference: Vec<Complex<f64>>,
    /// Measured (full) transfer function [-] at each V*: normalises the error.
    pub measured: Vec<Complex<f64>>,
    /// Points between the measured ones that the fit is held to (not part of the error).
    pub anchors: Vec<Anchor>,
}

/// A point of the difference transfer function, between measured points, that the fit is
/// held to: the p-k flutter reduced velocity of the structure being identified for, where
/// the flutter speed is decided (weighting the fit near the flutter frequency, as in
/// Karpel's minimum-state rational approximations).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Anchor {
    /// Reduced velocity V* = V/(fB) [-].
    pub vstar: f64,
    /// Difference D = tabulated (interpolated) − QSTC [-] at `vstar`.
    pub difference: Complex<f64>,
}

/// Weight of an anchor [-], in units of all of a target's measured points together: 100
/// makes it an interpolation condition (residual ≈ 0.01 % of the mean modulus on bb3nt,
/// where weight 1 left 1.1 % and a flutter speed 2.1 % off p-k), at the cost of ≤ 1.2
/// points of error at the measured points.
pub const ANCHOR_WEIGHT: f64 = 100.0;

/// Weight of an anchor in measured points [-] ([`ANCHOR_WEIGHT`] × their number).
pub fn anchor_weight(target: &FitTarget) -> f64 {
    ANCHOR_WEIGHT * target.vstar.len() as f64
}

impl FitTarget {
    fn check(&self) -> Result<(), String> {
        let n = self.vstar.len();
        if n < 2 || self.difference.len() != n || self.measured.len() != n {
            return Err("V*, difference and measured must have the same length ≥ 2".into());
        }
        if !self.vstar.iter().all(|v| *v > 0.0 && v.is_finite()) {
            return Err("V* must be positive".into());
        }
        if !self
            .difference
            .iter()
            .chain(&self.measured)
            .all(|c| c.re.is_finite() && c.im.is_finite())
        {
            return Err("non-finite transfer function".into());
        }
        Ok(())
    }

    fn omegas(&self) -> impl Iterator<Item = f64> + '_ {
        self.vstar.iter().map(|v| std::f64::consts::TAU / v)
    }

    /// Eq. 4-34, mean |H − D| over the points, divided by the mean |measured| [-].
    pub fn error(&self, h: impl Fn(f64) -> Complex<f64>) -> f64 {
        self.error_with_floor(h, f64::MIN_POSITIVE)
    }

    /// Largest |H − D| at the anchors over the mean |measured| floored at `floor` [-].
    fn anchor_residual(&self, h: impl Fn(f64) -> Complex<f64>, floor: f64) -> f64 {
        self.anchors
            .iter()
            .map(|a| (h(std::f64::consts::TAU / a.vstar) - a.difference).norm())
            .fold(0.0, f64::max)
            / self.mean_modulus().max(floor).max(f64::MIN_POSITIVE)
    }

    /// The highest measured Ω [-] and the floor of the added damping beyond it: the least of
    /// 0 and the difference's damping part there (the data's own value is allowed, more
    /// negative damping than the data shows is not).
    fn edge_damping(&self, part: DampingPart) -> (f64, f64) {
        let (w_max, d) =
            self.omegas()
                .zip(&self.difference)
                .fold((0.0, Complex::new(0.0, 0.0)), |a, (w, d)| {
                    if w > a.0 {
                        (w, *d)
                    } else {
                        a
                    }
                });
        (w_max, part.of_transfer(d, w_max).min(0.0))
    }

    /// Mean |measured| over the points [-].
    fn mean_modulus(&self) -> f64 {
        self.measured.iter().map(|m| m.norm()).sum::<f64>() / self.measured.len() as f64
    }

    /// [`Self::error`] with the normalising mean modulus floored at `floor` [-]: an angle
    /// where the measured function vanishes (Θ/U of bb3t at 3°, where C_M = 0) is judged
    /// on the term's scale instead of dividing a round-off residual by zero.
    fn error_with_floor(&self, h: impl Fn(f64) -> Complex<f64>, floor: f64) -> f64 {
        let residual: f64 = self
            .omegas()
            .zip(&self.difference)
            .map(|(w, d)| (h(w) - d).norm())
            .sum::<f64>()
            / self.vstar.len() as f64;
        residual / self.mean_modulus().max(floor)
    }
}

/// Fraction of a term's mean modulus over all angles below which one angle's own mean
/// modulus no longer normalises its error [-] (a vanishing measured function, e.g. a
/// moment coefficient through zero).
const NORMALISATION_FLOOR: f64 = 0.1;

/// Fraction of the largest mean modulus of a section's terms [-] below which a term's own
/// no longer normalises its error (its measured function vanishes at every angle).
const NEGLIGIBLE_FRACTION: f64 = 1e-3;

/// Settings of the identification.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Error target of eq. 4-34 normalised [-] (0.02 = 2 %).
    pub error_target: f64,
    /// Largest number of states per term tried (shared by all its angles: the poles are).
    pub max_states: usize,
    /// Levenberg–Marquardt iterations per fit.
    pub max_iterations: usize,
    /// Reduced velocity V* [-] at which the motion terms are anchored ([`Anchor`]): the p-k
    /// flutter V* of the structure the RMs are identified for; None for no anchor.
    pub anchor_vstar: Option<f64>,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            error_target: 0.02,
            max_states: 8,
            max_iterations: 500,
            anchor_vstar: None,
        }
    }
}

/// Structures tried, smallest first (states, then elements).
const STRUCTURES: [&[Order]; 13] = [
    &[Order::One],
    &[Order::One, Order::One],
    &[Order::Two],
    &[Order::One, Order::One, Order::One],
    &[Order::One, Order::Two],
    &[Order::One, Order::One, Order::One, Order::One],
    &[Order::One, Order::One, Order::Two],
    &[Order::Two, Order::Two],
    &[Order::One, Order::Two, Order::Two],
    &[Order::Two, Order::Two, Order::Two],
    &[Order::One, Order::Two, Order::Two, Order::Two],
    &[Order::Two, Order::Two, Order::Two, Order::Two],
    &[Order::One, Order::One, Order::Two, Order::Two, Order::Two],
];

/// Bounds of the poles of the fit, from the measured band.
#[derive(Debug, Clone, Copy)]
struct PoleBounds {
    ln_lo: f64,
    ln_hi: f64,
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

/// Which part of a direct term's transfer function is its aerodynamic damping: Re H for the
/// inputs −ẏ/V, −ż/V (h1*-like), −Im H/Ω for θ (a2*-like: H = a3* − iΩa2*).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DampingPart {
    Real,
    ImagOverOmega,
}

impl DampingPart {
    /// The damping part of a direct term F_`force`/`input` (y/−ẏ, z/−ż, θ/θ), None for the
    /// coupling and buffeting terms.
    pub fn of(force: ForceComponent, input: InputComponent) -> Option<Self> {
        match (force, input) {
            (ForceComponent::Y, InputComponent::Y) | (ForceComponent::Z, InputComponent::Z) => {
                Some(Self::Real)
            }
            (ForceComponent::Theta, InputComponent::Theta) => Some(Self::ImagOverOmega),
            _ => None,
        }
    }

    /// The damping coefficient of `h` at reduced frequency `omega` [-].
    pub fn of_transfer(self, h: Complex<f64>, omega: f64) -> f64 {
        match self {
            Self::Real => h.re,
            Self::ImagOverOmega => -h.im / omega,
        }
    }
}

/// Reduced frequencies beyond the data where a direct term's added damping is checked, as
/// multiples of the highest measured Ω [-] (V* from the first measured point down to 0).
const BEYOND_DATA: [f64; 6] = [1.5, 2.5, 5.0, 10.0, 100.0, 1.0e4];

/// Weight of the no-negative-damping-beyond-the-data rows relative to the residuals [-]:
/// a violation of the fit's size costs 100 times its misfit, so it is a constraint in effect.
const BEYOND_DATA_WEIGHT: f64 = 10.0;

fn logistic(p: f64) -> f64 {
    1.0 / (1.0 + (-p).exp())
}
fn logit(t: f64) -> f64 {
    (t / (1.0 - t)).ln()
}

/// A fitted structure in the identification parametrisation.
#[derive(Debug, Clone)]
struct Parametrisation<'a> {
    orders: &'a [Order],
    turbulence: bool,
    bounds: PoleBounds,
    /// Direct terms: the damping part whose extrapolation beyond the data may not fall
    /// below the least of 0 and its value at the highest measured Ω.
    damping: Option<DampingPart>,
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

    fn n_params(&self) -> usize {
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
    fn n_beyond(&self) -> usize {
        if self.damping.is_some() {
            BEYOND_DATA.len()
        } else {
            0
        }
    }

    /// Beyond-the-data rows: BEYOND_DATA_WEIGHT · max(0, floor − c(Ω)) · (Ω_max for θ), c
    /// the added damping, floor = min(0, c of the difference at the highest measured Ω).
    fn beyond_data(&self, p: &[f64], target: &FitTarget, out: &mut [f64]) {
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

    fn transfer(&self, p: &[f64], omega: f64) -> Complex<f64> {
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
    fn high_frequency_gains(&self, p: &[f64]) -> Vec<[f64; 2]> {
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
    fn elements(&self, p: &[f64]) -> Vec<Element> {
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
    fn linear_indices(&self) -> Vec<usize> {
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
    fn starts(&self, target: &FitTarget) -> Vec<Vec<f64>> {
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
    fn solve_linear(&self, p: &mut [f64], linear: &[usize], target: &FitTarget) {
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

    fn residuals(&self, p: &[f64], target: &FitTarget, out: &mut DVector<f64>) {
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
    fn anchor_rows(&self, p: &[f64], target: &FitTarget, scale: f64, out: &mut [f64]) {
        let w = anchor_weight(target).sqrt() * scale;
        for (k, a) in target.anchors.iter().enumerate() {
            let e = (self.transfer(p, std::f64::consts::TAU / a.vstar) - a.difference) * w;
            out[2 * k] = e.re;
            out[2 * k + 1] = e.im;
        }
    }

    fn least_squares(&self, p0: &[f64], target: &FitTarget, max_iterations: usize) -> Vec<f64> {
        let residuals = |p: &[f64], out: &mut DVector<f64>| self.residuals(p, target, out);
        let m = 2 * (target.vstar.len() + target.anchors.len()) + self.n_beyond();
        levenberg_marquardt(p0, m, &residuals, max_iterations)
    }

    /// Worst shortfall of the added damping below its floor beyond the data [-], in the
    /// units of the error (normalised by `scale`); 0 when it never falls below.
    fn beyond_data_shortfall(&self, p: &[f64], target: &FitTarget, scale: f64) -> f64 {
        let mut rows = vec![0.0; self.n_beyond()];
        self.beyond_data(p, target, &mut rows);
        rows.iter().fold(0.0f64, |a, r| a.max(*r)) / BEYOND_DATA_WEIGHT / scale
    }

    /// Indices of the pole parameters in an element-by-element parameter vector (p_λ of an
    /// order-1 element, p_ω and p_ζ of an order-2 one: the last of each element's slice).
    fn pole_indices(&self) -> Vec<usize> {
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

/// Weight [-] of the gains in the joint fit's cost, relative to the normalised residuals
/// (whose squares sum to about the squared error, 1e-4 at 1 %): Σ μ (d/scale)² over every
/// element's high-frequency gains d0 and Ω_max·d1, d/scale measured against the term's
/// error normalisation. With μ = 1e-9 a gain of 10⁴ times the scale costs 0.1 and one of
/// 10² costs 10⁻⁵, below any fit error that matters; without it the joint fit of bb3t
/// F_z/(−ż/V) paired two resonances with cancelling gains of ±4·10⁵.
const GAIN_WEIGHT: f64 = 1e-9;

/// [`GAIN_WEIGHT`] for the inputs −ẏ/V, −ż/V [-]. There a large high-frequency gain is an
/// aerodynamic added mass in disguise (the ψ' feed-through the bank refuses): with
/// μ = 1e-9, bb3t F_z/(−ż/V) kept a pair of resonances at Ω ≈ 9 with gains ∓370, +440 that
/// coupled with the heave into an unstable eigenvalue (+11 ± 87i 1/s at 13.3 m/s). At
/// μ = 1e-5 (a gain of 10 times the scale costs 10⁻³) its gains stay below 30 and the
/// section is stable, for a fit error 0.2–1.2 points higher (the shipped fit: 13.0, 7.2,
/// 11.4, 16.0 % at 0, 3, 5, 6°, against 12.3, 7.4, 10.6, 14.8 % at μ = 1e-9).
const MOTION_GAIN_WEIGHT: f64 = 1e-5;

/// A joint fit of one structure at every angle with the poles shared across angles: the
/// parameter vector is [pole parameters | gains at angle 0 | gains at angle 1 | …]. Only the
/// gains then change with the angle, so the bank runs one set of states per element instead
/// of one per element and angle (it shares states of equal poles), and blending the angles'
/// outputs is interpolating their gains.
struct SharedPoles<'a> {
    model: &'a Parametrisation<'a>,
    poles: Vec<usize>,
    gains: Vec<usize>,
    /// [`GAIN_WEIGHT`] or [`MOTION_GAIN_WEIGHT`] [-].
    gain_weight: f64,
}

impl<'a> SharedPoles<'a> {
    fn new(model: &'a Parametrisation<'a>, gain_weight: f64) -> Self {
        let poles = model.pole_indices();
        let gains = (0..model.n_params())
            .filter(|i| !poles.contains(i))
            .collect();
        Self {
            model,
            poles,
            gains,
            gain_weight,
        }
    }

    /// The element-by-element parameters of angle `i`.
    fn at_angle(&self, q: &[f64], i: usize) -> Vec<f64> {
        let mut p = vec![0.0; self.model.n_params()];
        for (k, &j) in self.poles.iter().enumerate() {
            p[j] = q[k];
        }
        let gains = &q[self.poles.len() + i * self.gains.len()..];
        for (k, &j) in self.gains.iter().enumerate() {
            p[j] = gains[k];
        }
        p
    }

    /// Joint vector with the poles of `per_angle[reference]` (their mean parameters over the
    /// angles if `reference` is past the last angle) and every angle's gains re-solved by
    /// linear least squares for those poles (ρ kept).
    fn start(&self, per_angle: &[Vec<f64>], reference: usize, targets: &[FitTarget]) -> Vec<f64> {
        let linear = self.model.linear_indices();
        let mut q: Vec<f64> = if reference < per_angle.len() {
            self.poles
                .iter()
                .map(|&j| per_angle[reference][j])
                .collect()
        } else {
            // the mean pole parameter over the angles (continuation keeps element k on one branch)
            self.poles
                .iter()
                .map(|&j| per_angle.iter().map(|p| p[j]).sum::<f64>() / per_angle.len() as f64)
                .collect()
        };
        for (p, target) in per_angle.iter().zip(targets) {
            let mut p = p.clone();
            for (k, &j) in self.poles.iter().enumerate() {
                p[j] = q[k];
            }
            self.model.solve_linear(&mut p, &linear, target);
            q.extend(self.gains.iter().map(|&j| p[j]));
        }
        q
    }

    /// Residuals of every angle, each scaled by 1/(its error normalisation · √points) so
    /// that the angles weigh as in the error of eq. 4-34, then the gain rows of every angle
    /// ([`GAIN_WEIGHT`]).
    fn residuals(&self, q: &[f64], targets: &[FitTarget], scales: &[f64], out: &mut DVector<f64>) {
        let mut row = 0;
        let n_elements = self.model.orders.len();
        for (i, (target, scale)) in targets.iter().zip(scales).enumerate() {
            let p = self.at_angle(q, i);
            let n = target.vstar.len();
            let weight = 1.0 / (scale * (n as f64).sqrt());
            for (r, (w, d)) in target.omegas().zip(&target.difference).enumerate() {
                let e = (self.model.transfer(&p, w) - d) * weight;
                out[row + r] = e.re;
                out[row + n + r] = e.im;
            }
            row += 2 * n;
            let nb = self.model.n_beyond();
            self.model
                .beyond_data(&p, target, &mut out.as_mut_slice()[row..row + nb]);
            for o in &mut out.as_mut_slice()[row..row + nb] {
                *o *= weight;
            }
            row += nb;
            let na = 2 * target.anchors.len();
            self.model
                .anchor_rows(&p, target, weight, &mut out.as_mut_slice()[row..row + na]);
            row += na;
            let w_max = target.omegas().fold(0.0, f64::max);
            for (k, gains) in self.model.high_frequency_gains(&p).into_iter().enumerate() {
                out[row + k] = self.gain_weight.sqrt() * gains[0] / scale;
                out[row + n_elements + k] = self.gain_weight.sqrt() * w_max * gains[1] / scale;
            }
            row += 2 * n_elements;
        }
    }

    /// Levenberg–Marquardt from `q0`.
    fn fit(
        &self,
        q0: &[f64],
        targets: &[FitTarget],
        scales: &[f64],
        max_iterations: usize,
    ) -> Vec<f64> {
        let m = targets
            .iter()
            .map(|t| {
                2 * (t.vstar.len() + t.anchors.len() + self.model.orders.len())
                    + self.model.n_beyond()
            })
            .sum();
        let residuals = |q: &[f64], out: &mut DVector<f64>| self.residuals(q, targets, scales, out);
        levenberg_marquardt(q0, m, &residuals, max_iterations)
    }
}

/// Levenberg–Marquardt (Marquardt's diagonal scaling, central-difference Jacobian) on the
/// `m` residuals that `residuals` writes, from `p0`.
fn levenberg_marquardt(
    p0: &[f64],
    m: usize,
    residuals: &dyn Fn(&[f64], &mut DVector<f64>),
    max_iterations: usize,
) -> Vec<f64> {
    let n = p0.len();
    let mut p = DVector::from_column_slice(p0);
    let mut r = DVector::zeros(m);
    residuals(p.as_slice(), &mut r);
    let mut cost = r.norm_squared();
    let mut mu = 1e-3;
    let (mut rp, mut rm, mut trial_r) = (DVector::zeros(m), DVector::zeros(m), DVector::zeros(m));
    let mut jac = DMatrix::zeros(m, n);
    for _ in 0..max_iterations {
        for j in 0..n {
            let h = 1e-6 * (1.0 + p[j].abs());
            let mut q = p.clone();
            q[j] += h;
            residuals(q.as_slice(), &mut rp);
            q[j] -= 2.0 * h;
            residuals(q.as_slice(), &mut rm);
            jac.set_column(j, &((&rp - &rm) / (2.0 * h)));
        }
        let jtj = jac.transpose() * &jac;
        let grad = jac.transpose() * &r;
        let mut improved = false;
        while mu < 1e12 {
            let mut lhs = jtj.clone();
            for j in 0..n {
                lhs[(j, j)] += mu * jtj[(j, j)].max(1e-12);
            }
            let Some(step) = lhs.cholesky().map(|c| c.solve(&(-&grad))) else {
                mu *= 4.0;
                continue;
            };
            let trial = &p + &step;
            residuals(trial.as_slice(), &mut trial_r);
            let trial_cost = trial_r.norm_squared();
            if trial_cost.is_finite() && trial_cost < cost {
                let relative = (cost - trial_cost) / cost.max(f64::MIN_POSITIVE);
                p = trial;
                std::mem::swap(&mut r, &mut trial_r);
                cost = trial_cost;
                mu = (mu / 3.0).max(1e-12);
                improved = relative > 1e-12;
                break;
            }
            mu *= 4.0;
        }
        if !improved {
            break;
        }
    }
    p.as_slice().to_vec()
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

/// Result of one term at one angle.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleFit {
    pub angle_deg: f64,
    pub elements: Vec<Element>,
    /// Normalised eq. 4-34 error [-].
    pub error: f64,
    /// Modulus of the fitted difference at the highest V* of the data, normalised like the
    /// error [-] (how far from zero the correction still is where QSTC should hold).
    pub high_vstar_residual: f64,
    /// Largest modulus of the fit's residual at the anchors, normalised like the error [-]
    /// (0 without anchors).
    pub anchor_residual: f64,
    /// Direct terms: the largest shortfall of the added aerodynamic damping below the least
    /// of 0 and the data's value at the first measured V*, between V* = 0 and that point,
    /// normalised like the error [-] (0: no negative damping added outside the data).
    pub low_vstar_damping_shortfall: f64,
}

/// Result of one term across angles.
#[derive(Debug, Clone, PartialEq)]
pub struct TermFit {
    pub orders: Vec<Order>,
    pub angles: Vec<AngleFit>,
    /// Every angle meets the error target.
    pub meets_target: bool,
}

impl TermFit {
    /// Largest normalised error over the angles [-].
    pub fn max_error(&self) -> f64 {
        self.angles.iter().map(|a| a.error).fold(0.0, f64::max)
    }

    /// Largest [`AngleFit::low_vstar_damping_shortfall`] over the angles [-].
    pub fn max_low_vstar_shortfall(&self) -> f64 {
        self.angles
            .iter()
            .map(|a| a.low_vstar_damping_shortfall)
            .fold(0.0, f64::max)
    }

    /// Order of preference among fits that miss the target: the error plus ten times the
    /// damping shortfall outside the data [-].
    fn rank(&self) -> f64 {
        self.max_error() + 10.0 * self.max_low_vstar_shortfall()
    }

    /// The fit as the parameter-file term F_`force`/`input` (fit errors kept).
    pub fn parameters(&self, force: ForceComponent, input: InputComponent) -> TermParameters {
        TermParameters {
            force,
            input,
            angles: self
                .angles
                .iter()
                .map(|a| AngleParameters {
                    angle_deg: a.angle_deg,
                    fit_error: Some(a.error),
                    elements: a.elements.clone(),
                })
                .collect(),
        }
    }
}

/// Fit one term at every mean angle (`angles_deg` strictly increasing, one target each).
/// `input`: the term's input (no ψ' feed-through but on θ). Returns the smallest structure meeting
/// `options.error_target` at every angle, or the best tried if none does.
/// `damping`: the damping part of a direct term ([`DampingPart::of`]), kept from falling
/// below the data beyond the measured band; None for the other terms.
pub fn identify_term(
    angles_deg: &[f64],
    targets: &[FitTarget],
    input: InputComponent,
    damping: Option<DampingPart>,
    options: &FitOptions,
) -> Result<TermFit, String> {
    identify_term_on_scale(angles_deg, targets, input, damping, options, 0.0)
}

/// [`identify_term`] with the error normalisation floored at `scale_floor` [-] as well: a
/// term whose measured function is zero at every angle (drag under heave of a flat plate),
/// with a difference of round-off, is judged on the section's scale.
fn identify_term_on_scale(
    angles_deg: &[f64],
    targets: &[FitTarget],
    input: InputComponent,
    damping: Option<DampingPart>,
    options: &FitOptions,
    scale_floor: f64,
) -> Result<TermFit, String> {
    let turbulence = !input.allows_rate_feedthrough();
    if angles_deg.is_empty() || angles_deg.len() != targets.len() {
        return Err("one target per angle, at least one angle".into());
    }
    if !angles_deg.windows(2).all(|w| w[0] < w[1]) {
        return Err("angles must be strictly increasing".into());
    }
    for t in targets {
        t.check()?;
    }
    let (w_lo, w_hi) = targets
        .iter()
        .flat_map(|t| t.omegas())
        .fold((f64::INFINITY, 0.0f64), |(a, b), w| (a.min(w), b.max(w)));
    let bounds = PoleBounds {
        ln_lo: (w_lo / POLE_BAND_FACTOR).ln(),
        ln_hi: (w_hi * POLE_BAND_FACTOR).ln(),
    };
    let floor = (NORMALISATION_FLOOR * targets.iter().map(FitTarget::mean_modulus).sum::<f64>()
        / targets.len() as f64)
        .max(scale_floor);
    let error_of = |t: &FitTarget, h: &dyn Fn(f64) -> Complex<f64>| {
        t.error_with_floor(h, floor.max(f64::MIN_POSITIVE))
    };
    let none = TermFit {
        orders: Vec::new(),
        angles: angles_deg
            .iter()
            .zip(targets)
            .map(|(&angle_deg, t)| AngleFit {
                angle_deg,
                elements: Vec::new(),
                error: error_of(t, &|_| Complex::new(0.0, 0.0)),
                high_vstar_residual: 0.0,
                anchor_residual: t.anchor_residual(|_| Complex::new(0.0, 0.0), floor),
                low_vstar_damping_shortfall: 0.0,
            })
            .collect(),
        meets_target: false,
    };
    if none.max_error() <= options.error_target {
        return Ok(TermFit {
            meets_target: true,
            ..none
        });
    }
    let reference = (0..angles_deg.len())
        .min_by(|&a, &b| angles_deg[a].abs().total_cmp(&angles_deg[b].abs()))
        .unwrap_or(0);
    let mut best = none;
    for orders in STRUCTURES
        .iter()
        .filter(|o| o.iter().map(|x| x.n_states()).sum::<usize>() <= options.max_states)
    {
        let model = Parametrisation {
            orders,
            turbulence,
            bounds,
            damping,
        };
        let fit = |p0: &[f64], t: &FitTarget| model.least_squares(p0, t, options.max_iterations);
        let at_reference = model
            .starts(&targets[reference])
            .iter()
            .map(|p0| fit(p0, &targets[reference]))
            .min_by(|a, b| {
                error_of(&targets[reference], &|w| model.transfer(a, w))
                    .total_cmp(&error_of(&targets[reference], &|w| model.transfer(b, w)))
            })
            .expect("at least one start");
        let mut params = vec![Vec::new(); angles_deg.len()];
        params[reference] = at_reference;
        for i in (reference + 1)..angles_deg.len() {
            params[i] = fit(&params[i - 1], &targets[i]);
        }
        for i in (0..reference).rev() {
            params[i] = fit(&params[i + 1], &targets[i]);
        }
        if angles_deg.len() > 1 {
            // poles shared across angles: joint fits from the poles of each angle's
            // continuation fit and from their mean, the best (smallest worst-angle error) kept
            let motion = matches!(input, InputComponent::Y | InputComponent::Z);
            let shared = SharedPoles::new(
                &model,
                if motion {
                    MOTION_GAIN_WEIGHT
                } else {
                    GAIN_WEIGHT
                },
            );
            let scales: Vec<f64> = targets
                .iter()
                .map(|t| t.mean_modulus().max(floor).max(f64::MIN_POSITIVE))
                .collect();
            let worst = |q: &[f64]| {
                (0..targets.len())
                    .map(|i| error_of(&targets[i], &|w| model.transfer(&shared.at_angle(q, i), w)))
                    .fold(0.0, f64::max)
            };
            let best_joint = (0..=angles_deg.len())
                .map(|j| {
                    shared.fit(
                        &shared.start(&params, j, targets),
                        targets,
                        &scales,
                        options.max_iterations,
                    )
                })
                .min_by(|a, b| worst(a).total_cmp(&worst(b)))
                .expect("at least two angles");
            for (i, p) in params.iter_mut().enumerate() {
                *p = shared.at_angle(&best_joint, i);
            }
        }
        let angles: Vec<AngleFit> = angles_deg
            .iter()
            .zip(targets)
            .zip(&params)
            .map(|((&angle_deg, t), p)| {
                let w_min = t.omegas().fold(f64::INFINITY, f64::min);
                AngleFit {
                    angle_deg,
                    elements: model.elements(p),
                    error: error_of(t, &|w| model.transfer(p, w)),
                    high_vstar_residual: model.transfer(p, w_min).norm()
                        / t.mean_modulus().max(floor),
                    anchor_residual: t.anchor_residual(|w| model.transfer(p, w), floor),
                    low_vstar_damping_shortfall: model.beyond_data_shortfall(
                        p,
                        t,
                        t.mean_modulus().max(floor).max(f64::MIN_POSITIVE),
                    ),
                }
            })
            .collect();
        let candidate = TermFit {
            orders: orders.to_vec(),
            angles,
            meets_target: false,
        };
        // a fit that adds more negative damping outside the data than a tenth of the target
        // is not accepted, however well it fits inside
        let meets = candidate.max_error() <= options.error_target
            && candidate.max_low_vstar_shortfall() <= 0.1 * options.error_target;
        if meets {
            return Ok(TermFit {
                meets_target: true,
                ..candidate
            });
        }
        if candidate.rank() < best.rank() {
            best = candidate;
        }
    }
    Ok(best)
}

/// Targets of one term at several mean angles.
#[derive(Debug, Clone, PartialEq)]
pub struct TermTargets {
    pub force: ForceComponent,
    pub input: InputComponent,
    /// Mean angles [deg], strictly increasing.
    pub angles_deg: Vec<f64>,
    pub targets: Vec<FitTarget>,
}

/// Identify every term; terms the QSTC already fits (no elements) are left out of the file.
/// Returns the parameters and the fit of each term (in the order given).
pub fn identify(
    terms: &[TermTargets],
    options: &FitOptions,
    source: &str,
) -> Result<(RmParameters, Vec<TermFit>), IdentifyError> {
    identify_reporting(terms, options, source, &mut |_| {})
}

/// [`identify`], calling `done(k)` after the k-th term (1-based) is fitted (a progress bar).
pub fn identify_reporting(
    terms: &[TermTargets],
    options: &FitOptions,
    source: &str,
    done: &mut dyn FnMut(usize),
) -> Result<(RmParameters, Vec<TermFit>), IdentifyError> {
    let mut params = RmParameters {
        source: source.to_string(),
        terms: Vec::new(),
    };
    let mut fits = Vec::new();
    let section_scale = terms
        .iter()
        .flat_map(|t| &t.targets)
        .map(FitTarget::mean_modulus)
        .fold(0.0, f64::max);
    for t in terms {
        let name = format!("{:?}/{:?}", t.force, t.input);
        let fit = identify_term_on_scale(
            &t.angles_deg,
            &t.targets,
            t.input,
            DampingPart::of(t.force, t.input),
            options,
            NEGLIGIBLE_FRACTION * section_scale,
        )
        .map_err(|e| IdentifyError::BadTarget(name, e))?;
        if !fit.orders.is_empty() {
            params.terms.push(fit.parameters(t.force, t.input));
        }
        fits.push(fit);
        done(fits.len());
    }
    Ok((params, fits))
}

#[cfg(test)]
mod tests {
    use super::*;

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
