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
//! (\[1\], \[1,1\], \[2\], …) until every angle meets the error target; angles are fitted by
//! continuation from the angle nearest 0°, each starting from its neighbour's parameters.
//! With several angles, a joint fit then shares the poles across the angles (only the gains
//! change with the angle), starting from those continuation fits: the bank runs one set of
//! states per element instead of one per element and angle.

mod parametrisation;
mod shared_poles;
mod target;

pub use parametrisation::{POLE_BAND_FACTOR, ZETA_MIN};
pub use target::{anchor_weight, Anchor, DampingPart, FitTarget, ANCHOR_WEIGHT};

use super::element::{Element, Order};
use super::parameters::{
    AngleParameters, ForceComponent, InputComponent, RmParameters, TermParameters,
};
use crate::dataset::DatasetError;
use nalgebra::Complex;
use parametrisation::{Parametrisation, PoleBounds};
use shared_poles::{SharedPoles, GAIN_WEIGHT, MOTION_GAIN_WEIGHT};
use thiserror::Error;

/// Why a section's RMs cannot be identified.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum IdentifyError {
    /// The targets of term `term` (e.g. `Z/Theta`) are malformed.
    #[error("term {term}: {source}")]
    Target { term: String, source: TargetError },
    /// The flutter anchor needs the flutter-derivative table interpolated, and it cannot be.
    #[error("flutter_derivatives (the flutter anchor): {0}")]
    Anchor(#[source] DatasetError),
}

/// Why one term's targets cannot be fitted.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum TargetError {
    #[error("{angles} angles for {targets} targets: one target per angle, at least one angle")]
    AngleCount { angles: usize, targets: usize },
    #[error("the mean angles must be strictly increasing")]
    AnglesNotIncreasing,
    #[error("V*, difference and measured must have the same length ≥ 2 (V*: {vstar}, difference: {difference}, measured: {measured})")]
    Lengths {
        vstar: usize,
        difference: usize,
        measured: usize,
    },
    #[error("V* must be positive and finite")]
    NonPositiveVstar,
    #[error("non-finite transfer function value")]
    NonFinite,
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
) -> Result<TermFit, TargetError> {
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
) -> Result<TermFit, TargetError> {
    let term = Term::new(angles_deg, targets, input, damping, scale_floor)?;
    let mut best = term.unfitted();
    if best.max_error() <= options.error_target {
        return Ok(TermFit {
            meets_target: true,
            ..best
        });
    }
    for orders in STRUCTURES
        .iter()
        .filter(|o| o.iter().map(|x| x.n_states()).sum::<usize>() <= options.max_states)
    {
        let candidate = term.fit(orders, options);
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

/// One term's targets at its angles, checked, with the pole band and the error
/// normalisation that every structure tried shares.
struct Term<'a> {
    angles_deg: &'a [f64],
    targets: &'a [FitTarget],
    input: InputComponent,
    damping: Option<DampingPart>,
    bounds: PoleBounds,
    /// Floor of the error normalisation [-] (see [`NORMALISATION_FLOOR`]).
    floor: f64,
    /// The angle nearest 0°, where the continuation starts.
    reference: usize,
}

impl<'a> Term<'a> {
    fn new(
        angles_deg: &'a [f64],
        targets: &'a [FitTarget],
        input: InputComponent,
        damping: Option<DampingPart>,
        scale_floor: f64,
    ) -> Result<Self, TargetError> {
        if angles_deg.is_empty() || angles_deg.len() != targets.len() {
            return Err(TargetError::AngleCount {
                angles: angles_deg.len(),
                targets: targets.len(),
            });
        }
        if !angles_deg.windows(2).all(|w| w[0] < w[1]) {
            return Err(TargetError::AnglesNotIncreasing);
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
        let reference = (0..angles_deg.len())
            .min_by(|&a, &b| angles_deg[a].abs().total_cmp(&angles_deg[b].abs()))
            .unwrap_or(0);
        Ok(Self {
            angles_deg,
            targets,
            input,
            damping,
            bounds,
            floor: (NORMALISATION_FLOOR * targets.iter().map(FitTarget::mean_modulus).sum::<f64>()
                / targets.len() as f64)
                .max(scale_floor),
            reference,
        })
    }

    /// Eq. 4-34 error of `h` against `t`, normalised with the floor.
    fn error_of(&self, t: &FitTarget, h: &dyn Fn(f64) -> Complex<f64>) -> f64 {
        t.error_with_floor(h, self.floor.max(f64::MIN_POSITIVE))
    }

    /// The fit with no elements (the QSTC alone).
    fn unfitted(&self) -> TermFit {
        let zero = |_: f64| Complex::new(0.0, 0.0);
        TermFit {
            orders: Vec::new(),
            angles: self
                .angles_deg
                .iter()
                .zip(self.targets)
                .map(|(&angle_deg, t)| AngleFit {
                    angle_deg,
                    elements: Vec::new(),
                    error: self.error_of(t, &zero),
                    high_vstar_residual: 0.0,
                    anchor_residual: t.anchor_residual(zero, self.floor),
                    low_vstar_damping_shortfall: 0.0,
                })
                .collect(),
            meets_target: false,
        }
    }

    /// The structure `orders` fitted at every angle: continuation from the reference angle,
    /// then (several angles) the poles shared.
    fn fit(&self, orders: &[Order], options: &FitOptions) -> TermFit {
        let model = Parametrisation {
            orders,
            turbulence: !self.input.allows_rate_feedthrough(),
            bounds: self.bounds,
            damping: self.damping,
        };
        let mut params = self.continuation(&model, options.max_iterations);
        if self.angles_deg.len() > 1 {
            params = self.shared_poles(&model, &params, options.max_iterations);
        }
        TermFit {
            orders: orders.to_vec(),
            angles: self.angle_fits(&model, &params),
            meets_target: false,
        }
    }

    /// Per-angle parameters: the best of the starts at the reference angle, then each angle
    /// from its neighbour's parameters, outwards.
    fn continuation(&self, model: &Parametrisation, max_iterations: usize) -> Vec<Vec<f64>> {
        let (targets, reference) = (self.targets, self.reference);
        let fit = |p0: &[f64], t: &FitTarget| model.least_squares(p0, t, max_iterations);
        let error = |p: &[f64]| self.error_of(&targets[reference], &|w| model.transfer(p, w));
        let at_reference = model
            .starts(&targets[reference])
            .iter()
            .map(|p0| fit(p0, &targets[reference]))
            .min_by(|a, b| error(a).total_cmp(&error(b)))
            .expect("at least one start");
        let mut params = vec![Vec::new(); targets.len()];
        params[reference] = at_reference;
        for i in (reference + 1)..targets.len() {
            params[i] = fit(&params[i - 1], &targets[i]);
        }
        for i in (0..reference).rev() {
            params[i] = fit(&params[i + 1], &targets[i]);
        }
        params
    }

    /// Poles shared across the angles: joint fits from the poles of each angle's
    /// continuation fit and from their mean, the best (smallest worst-angle error) kept.
    fn shared_poles(
        &self,
        model: &Parametrisation,
        params: &[Vec<f64>],
        max_iterations: usize,
    ) -> Vec<Vec<f64>> {
        let targets = self.targets;
        let motion = matches!(self.input, InputComponent::Y | InputComponent::Z);
        let gain_weight = if motion {
            MOTION_GAIN_WEIGHT
        } else {
            GAIN_WEIGHT
        };
        let shared = SharedPoles::new(model, gain_weight);
        let scales: Vec<f64> = targets
            .iter()
            .map(|t| t.mean_modulus().max(self.floor).max(f64::MIN_POSITIVE))
            .collect();
        let worst = |q: &[f64]| {
            (0..targets.len())
                .map(|i| self.error_of(&targets[i], &|w| model.transfer(&shared.at_angle(q, i), w)))
                .fold(0.0, f64::max)
        };
        let best_joint = (0..=targets.len())
            .map(|j| {
                let start = shared.start(params, j, targets);
                shared.fit(&start, targets, &scales, max_iterations)
            })
            .min_by(|a, b| worst(a).total_cmp(&worst(b)))
            .expect("at least two angles");
        (0..targets.len())
            .map(|i| shared.at_angle(&best_joint, i))
            .collect()
    }

    /// The fit report of every angle.
    fn angle_fits(&self, model: &Parametrisation, params: &[Vec<f64>]) -> Vec<AngleFit> {
        self.angles_deg
            .iter()
            .zip(self.targets)
            .zip(params)
            .map(|((&angle_deg, t), p)| {
                let w_min = t.omegas().fold(f64::INFINITY, f64::min);
                let scale = t.mean_modulus().max(self.floor);
                AngleFit {
                    angle_deg,
                    elements: model.elements(p),
                    error: self.error_of(t, &|w| model.transfer(p, w)),
                    high_vstar_residual: model.transfer(p, w_min).norm() / scale,
                    anchor_residual: t.anchor_residual(|w| model.transfer(p, w), self.floor),
                    low_vstar_damping_shortfall: model.beyond_data_shortfall(
                        p,
                        t,
                        scale.max(f64::MIN_POSITIVE),
                    ),
                }
            })
            .collect()
    }
}

/// Targets of one term at several mean angles.
#[derive(Debug, Clone, PartialEq)]
pub struct TermTargets {
    pub force: ForceComponent,
    pub input: InputComponent,
    /// Mean angles \[deg\], strictly increasing.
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
        .map_err(|source| IdentifyError::Target { term: name, source })?;
        if !fit.orders.is_empty() {
            params.terms.push(fit.parameters(t.force, t.input));
        }
        fits.push(fit);
        done(fits.len());
    }
    Ok((params, fits))
}
