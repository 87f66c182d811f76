//! The data an RM term is fitted to (one term at one mean angle) and its error (eq. 4-34).

use super::TargetError;
use crate::rheology::parameters::{ForceComponent, InputComponent};
use nalgebra::Complex;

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
    pub(super) fn check(&self) -> Result<(), TargetError> {
        let n = self.vstar.len();
        if n < 2 || self.difference.len() != n || self.measured.len() != n {
            return Err(TargetError::Lengths {
                vstar: n,
                difference: self.difference.len(),
                measured: self.measured.len(),
            });
        }
        if !self.vstar.iter().all(|v| *v > 0.0 && v.is_finite()) {
            return Err(TargetError::NonPositiveVstar);
        }
        if !self
            .difference
            .iter()
            .chain(&self.measured)
            .all(|c| c.re.is_finite() && c.im.is_finite())
        {
            return Err(TargetError::NonFinite);
        }
        Ok(())
    }

    pub(super) fn omegas(&self) -> impl Iterator<Item = f64> + '_ {
        self.vstar.iter().map(|v| std::f64::consts::TAU / v)
    }

    /// Eq. 4-34, mean |H − D| over the points, divided by the mean |measured| [-].
    pub fn error(&self, h: impl Fn(f64) -> Complex<f64>) -> f64 {
        self.error_with_floor(h, f64::MIN_POSITIVE)
    }

    /// Largest |H − D| at the anchors over the mean |measured| floored at `floor` [-].
    pub(super) fn anchor_residual(&self, h: impl Fn(f64) -> Complex<f64>, floor: f64) -> f64 {
        self.anchors
            .iter()
            .map(|a| (h(std::f64::consts::TAU / a.vstar) - a.difference).norm())
            .fold(0.0, f64::max)
            / self.mean_modulus().max(floor).max(f64::MIN_POSITIVE)
    }

    /// The highest measured Ω [-] and the floor of the added damping beyond it: the least of
    /// 0 and the difference's damping part there (the data's own value is allowed, more
    /// negative damping than the data shows is not).
    pub(super) fn edge_damping(&self, part: DampingPart) -> (f64, f64) {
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
    pub(super) fn mean_modulus(&self) -> f64 {
        self.measured.iter().map(|m| m.norm()).sum::<f64>() / self.measured.len() as f64
    }

    /// [`Self::error`] with the normalising mean modulus floored at `floor` [-]: an angle
    /// where the measured function vanishes (Θ/U of bb3t at 3°, where C_M = 0) is judged
    /// on the term's scale instead of dividing a round-off residual by zero.
    pub(super) fn error_with_floor(&self, h: impl Fn(f64) -> Complex<f64>, floor: f64) -> f64 {
        let residual: f64 = self
            .omegas()
            .zip(&self.difference)
            .map(|(w, d)| (h(w) - d).norm())
            .sum::<f64>()
            / self.vstar.len() as f64;
        residual / self.mean_modulus().max(floor)
    }
}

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
