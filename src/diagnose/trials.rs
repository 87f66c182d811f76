//! The trials step: every candidate the model lacks fitted on the training blocks and
//! scored on the held-out blocks; a fit of structural frequencies is started from the best
//! of the given values, the measured mode peaks and a coarse scan of each frequency.

use super::blocks::{Blocks, MODE_BAND_HALF_WIDTH};
use super::fit::{coordinate_scan, fit, simulate_all, training_cost, Simulated};
use super::peaks::{mode_peak, shifted_frequency};
use super::report::{Parameter, Trial};
use super::signature::{line_bins, Evidence};
use super::spectral::Spectrum;
use super::study::{Assessed, Study};
use super::workflow::best_p;
use super::{DiagnoseError, Effect, MeasuredRecord, EFFECTS};
use crate::config::Config;

/// A candidate fitted and scored.
pub(super) struct Candidate {
    pub effect: Effect,
    pub cfg: Config,
    pub assessed: Assessed,
    /// The candidate's own fitted parameters.
    pub parameters: Vec<Parameter>,
    /// The parameters of effects already added, refitted with it.
    pub refitted: Vec<Parameter>,
    pub delta: f64,
    pub excess_closed: f64,
    /// Rank by the significance of its signature in the round (1 = most significant).
    pub significance_rank: usize,
    /// The other effect of a pair ([`super::pairs`]) and its parameters, fitted together
    /// with this one; None for a single candidate.
    pub with: Option<(Effect, Vec<Parameter>)>,
}

pub(super) fn param_count(e: Effect, cfg: &Config) -> usize {
    e.parameters(cfg).len().max(1)
}

/// The inputs a round's trials share: the records, the current model's state, the floor's
/// square F² the closed excess is measured against, the round's index and evidence, and
/// the effects whose structural parameters are refitted with each candidate.
pub(super) struct Round<'a> {
    pub study: &'a Study<'a>,
    pub current: &'a Assessed,
    pub f2: f64,
    pub index: usize,
    pub evidence: &'a [Evidence],
    pub refit_with: &'a [Effect],
}

/// Step: fit every candidate of model `cfg` but those in `skip` (in the order of its
/// significance) on the training blocks and score it on the held-out blocks against
/// `r.current`. The structural parameters of the effects in `r.refit_with` (those already
/// added) are refitted with each candidate: fitted without the candidate, they absorbed
/// part of its signature (a frequency moved to mimic a missing slow-angle schedule), and
/// frozen there they keep the candidate from closing the rest.
pub(super) fn trials(
    r: &Round,
    cfg: &Config,
    skip: &[Effect],
    log: &mut Vec<Trial>,
    notes: &mut Vec<String>,
) -> Result<Vec<Candidate>, DiagnoseError> {
    let (study, current, f2, round, ev, refit_with) =
        (r.study, r.current, r.f2, r.index, r.evidence, r.refit_with);
    let mut order: Vec<(Effect, f64)> = EFFECTS
        .iter()
        .copied()
        .filter(|e| e.is_candidate(cfg) && !skip.contains(e))
        .map(|e| (e, best_p(e, ev)))
        .collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    let refit: Vec<(String, f64, &'static str)> = refit_with
        .iter()
        .filter(|e| !e.is_aerodynamic())
        .flat_map(|e| e.parameters(cfg))
        .collect();
    let n = current.n_eff_held;
    let base_crit = study.criterion(current, n, 0);
    let mut out = Vec::new();
    for (rank, (eff, p)) in order.into_iter().enumerate() {
        let own = eff.parameters(cfg);
        let n_own = own.len();
        let params: Vec<(String, f64, &'static str)> = own.iter().chain(&refit).cloned().collect();
        let (new_cfg, mut fitted) = if params.is_empty() {
            (eff.apply(cfg, &[]), Vec::new())
        } else {
            let start_values: Vec<f64> = params.iter().map(|p| p.1).collect();
            let c0 = cfg.clone();
            let keys: Vec<String> = refit.iter().map(|r| r.0.clone()).collect();
            let make = move |v: &[f64]| {
                let sets: Vec<String> = keys
                    .iter()
                    .zip(&v[n_own..])
                    .map(|(k, x)| format!("{k}={x:?}"))
                    .collect();
                eff.try_apply(&c0, &v[..n_own])
                    .and_then(|c| c.with_overrides(&sets))
                    .ok()
            };
            let fit_from = |start: &[f64]| {
                fit(
                    &make,
                    start,
                    &study.recs,
                    &study.blocks,
                    current.n_eff_train,
                )
            };
            let f = if params.iter().any(|p| is_frequency_key(&p.0)) {
                let sims = if eff == Effect::StructuralFrequency && refit.is_empty() {
                    Some(current.sims.clone())
                } else {
                    make(&start_values)
                        .and_then(|c| simulate_all(&c, &study.recs, &|r| r.len()).ok())
                };
                let peaks = sims.and_then(|s| peak_start(study, &s, &params));
                let grids: Vec<Vec<f64>> = params
                    .iter()
                    .enumerate()
                    .map(|(j, (key, v, _))| {
                        if j < n_own {
                            frequency_grid(cfg, key, *v)
                        } else {
                            Vec::new()
                        }
                    })
                    .collect();
                let starts = frequency_starts(
                    &make,
                    &start_values,
                    peaks,
                    &grids,
                    &study.recs,
                    &scan_blocks(cfg, &params, &grids, &study.recs, &study.blocks),
                );
                let mut best: Option<super::fit::FitResult> = None;
                for s in &starts {
                    if let Ok(g) = fit_from(s) {
                        if best.as_ref().is_none_or(|b| g.cost < b.cost) {
                            best = Some(g);
                        }
                    }
                }
                match best {
                    Some(b) => Ok(b),
                    None => fit_from(&start_values),
                }
            } else {
                fit_from(&start_values).or_else(|e| {
                    // the start diverges (the given model does): from the cheapest bounded
                    // point of a scan, else the start's error
                    let grids: Vec<Vec<f64>> = params
                        .iter()
                        .enumerate()
                        .map(|(j, (key, v, _))| {
                            if j < n_own {
                                damping_grid(key, *v)
                            } else {
                                Vec::new()
                            }
                        })
                        .collect();
                    let (at, cost) = coordinate_scan(
                        &make,
                        (&start_values, f64::INFINITY),
                        &grids,
                        &study.recs,
                        &study.blocks,
                    );
                    if cost.is_finite() {
                        fit_from(&at)
                    } else {
                        Err(e)
                    }
                })
            };
            let f = match f {
                Ok(f) => f,
                Err(e) => {
                    notes.push(format!(
                        "round {round}: `{}` cannot be fitted ({e}); skipped",
                        eff.name()
                    ));
                    continue;
                }
            };
            let ps = params
                .iter()
                .zip(f.values.iter().zip(&f.std))
                .map(|((key, v0, unit), (v, s))| Parameter {
                    key: key.clone(),
                    value: *v,
                    std: *s,
                    unit,
                    start_value: *v0,
                })
                .collect::<Vec<_>>();
            (
                make(&f.values).expect("a fitted parameter set is admissible"),
                ps,
            )
        };
        let Ok(a) = study.assess(&new_cfg) else {
            notes.push(format!(
                "round {round}: `{}` makes the model diverge; skipped",
                eff.name()
            ));
            continue;
        };
        let delta = study.criterion(&a, n, param_count(eff, cfg)) - base_crit;
        let excess = current.g2 - f2;
        let excess_closed = if excess > 0.0 {
            (current.g2 - a.g2) / excess
        } else {
            0.0
        };
        log.push(Trial {
            round,
            name: eff.name(),
            significance_rank: rank + 1,
            best_p_value: p,
            parameters: fitted.clone(),
            held_out_gap_percent: a.gap.overall_gap_percent,
            delta_criterion: delta,
            excess_closed,
            with: None,
        });
        let refitted = fitted.split_off(n_own.min(fitted.len()));
        out.push(Candidate {
            effect: eff,
            cfg: new_cfg,
            assessed: a,
            parameters: fitted,
            refitted,
            delta,
            excess_closed,
            significance_rank: rank + 1,
            with: None,
        });
    }
    Ok(out)
}

fn is_frequency_key(key: &str) -> bool {
    key.starts_with("structure.frequency.")
}

/// Step of the frequency scan as a share of the mode's relative half-power bandwidth 2ζ
/// [-]: the training cost of a lightly damped mode changes over about one bandwidth, so a
/// grid at half of it cannot step over the basin of the truth.
const SCAN_STEP_OF_BANDWIDTH: f64 = 0.5;
/// Damping ratio below which the scan step stops shrinking [-] (bounds the grid to ~100
/// points per frequency; the local fit resolves the rest).
const SCAN_MIN_DAMPING: f64 = 0.002;

/// Grid of the coarse scan of a frequency-like parameter `key` (`structure.frequency.<dof>`)
/// at `value` [Hz]; empty for any other key. Range: ±[`MODE_BAND_HALF_WIDTH`] around
/// `value`, the band in which the evidence calls a resonance this mode's (a record whose
/// mode lies further off shows it in no mode band; the in-wind frequency moves with the
/// structural one, by less). Steps in ln f of [`SCAN_STEP_OF_BANDWIDTH`] × 2ζ, ζ the DOF's
/// structural damping ratio (the aerodynamic damping only widens the peak, so this is the
/// finest the cost needs).
fn frequency_grid(cfg: &Config, key: &str, value: f64) -> Vec<f64> {
    let Some(dof) = key.strip_prefix("structure.frequency.") else {
        return Vec::new();
    };
    let Some(d) = ["y", "z", "theta"].iter().position(|x| *x == dof) else {
        return Vec::new();
    };
    let zeta = cfg.structure.damping_ratio.as_array()[d].max(SCAN_MIN_DAMPING);
    let step = SCAN_STEP_OF_BANDWIDTH * 2.0 * zeta;
    let (lo, hi) = (
        (1.0 - MODE_BAND_HALF_WIDTH).ln(),
        (1.0 + MODE_BAND_HALF_WIDTH).ln(),
    );
    let (k_lo, k_hi) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (k_lo..=k_hi)
        .filter(|k| *k != 0)
        .map(|k| value * (k as f64 * step).exp())
        .collect()
}

/// Factor between the points of the damping scan [-] and the largest factor scanned
/// [-]: a structural damping that stabilises a diverging model must outweigh the negative
/// aerodynamic damping, which can be several times the structural one near flutter; √2
/// steps leave no gap the local fit cannot bridge (its first step may change ln ζ by 1.5).
const DAMPING_SCAN_STEP: f64 = std::f64::consts::SQRT_2;
const DAMPING_SCAN_MAX_FACTOR: f64 = 16.0;

/// Grid of the scan of a damping ratio `key` (`structure.damping_ratio.<dof>`) at `value`
/// [-] upwards, used only when the start diverges: ×√2 … ×16, below critical damping;
/// empty for any other key.
fn damping_grid(key: &str, value: f64) -> Vec<f64> {
    if !key.starts_with("structure.damping_ratio.") {
        return Vec::new();
    }
    std::iter::successors(Some(value * DAMPING_SCAN_STEP), |z| {
        Some(z * DAMPING_SCAN_STEP)
    })
    .take_while(|z| *z <= value * DAMPING_SCAN_MAX_FACTOR * 1.0001 && *z < 1.0)
    .collect()
}

/// Time constants 1/(2πζf) of the slowest scanned mode a scan's training block holds [-]:
/// the response to a frequency error builds up over about one, so five leave the start
/// (e⁻⁵ < 1 %) out of the comparison of the grid points.
const SCAN_TIME_CONSTANTS: f64 = 5.0;

/// The training blocks of the scan: the first [`SCAN_TIME_CONSTANTS`] time constants of
/// the slowest mode whose frequency has a grid (ζ as in [`frequency_grid`]), or the whole
/// block when it is shorter.
fn scan_blocks(
    cfg: &Config,
    params: &[(String, f64, &'static str)],
    grids: &[Vec<f64>],
    recs: &[MeasuredRecord],
    blocks: &[Blocks],
) -> Vec<Blocks> {
    let tau = params
        .iter()
        .zip(grids)
        .filter(|(_, g)| !g.is_empty())
        .filter_map(|((key, f, _), _)| {
            let dof = key.strip_prefix("structure.frequency.")?;
            let d = ["y", "z", "theta"].iter().position(|x| *x == dof)?;
            let zeta = cfg.structure.damping_ratio.as_array()[d].max(SCAN_MIN_DAMPING);
            Some(1.0 / (std::f64::consts::TAU * zeta * f))
        })
        .fold(0.0f64, f64::max);
    recs.iter()
        .zip(blocks)
        .map(|(r, b)| {
            let n = (SCAN_TIME_CONSTANTS * tau / r.dt).ceil() as usize;
            Blocks {
                train: b.train.start..b.train.end.min(b.train.start + n.max(1)),
                held: b.held.clone(),
            }
        })
        .collect()
}

/// Starts of a fit with structural frequencies: the two lowest in training cost (on the
/// `blocks` given, [`scan_blocks`]) of the
/// given values, the measured mode peaks' values ([`peak_start`]) and the best point of
/// the coarse scan of the `grids` from the given values ([`coordinate_scan`]); none when
/// none can be evaluated (every point diverges).
fn frequency_starts(
    make: &(dyn Fn(&[f64]) -> Option<Config> + Sync),
    given: &[f64],
    peaks: Option<Vec<f64>>,
    grids: &[Vec<f64>],
    recs: &[MeasuredRecord],
    blocks: &[Blocks],
) -> Vec<Vec<f64>> {
    // a diverging start (the given model diverges) is scanned from, never started from
    let given_cost = training_cost(make, given, recs, blocks);
    let scan = coordinate_scan(
        make,
        (given, given_cost.unwrap_or(f64::INFINITY)),
        grids,
        recs,
        blocks,
    );
    let mut scored = Vec::new();
    if let Some(c) = given_cost.filter(|_| scan.0 != given) {
        scored.push((given.to_vec(), c));
    }
    if scan.1.is_finite() {
        scored.push(scan);
    }
    if let Some(p) = peaks.filter(|p| scored.iter().all(|s| s.0 != *p)) {
        if let Some(c) = training_cost(make, &p, recs, blocks) {
            scored.push((p, c));
        }
    }
    scored.sort_by(|a, b| a.1.total_cmp(&b.1));
    scored.into_iter().take(2).map(|s| s.0).collect()
}

/// Start values of `params`: the structural frequencies (keys `structure.frequency.<dof>`)
/// from the measured mode peaks of the training blocks against those of `sims` (the model
/// at the current values), averaged over the records ([`super::peaks`]); other keys, and a
/// frequency no record shows its mode's peak for, keep their value. None when a frequency
/// key names no DOF.
fn peak_start(
    study: &Study,
    sims: &[Simulated],
    params: &[(String, f64, &'static str)],
) -> Option<Vec<f64>> {
    let mut out = Vec::new();
    for (key, f_s, _) in params {
        if !is_frequency_key(key) {
            out.push(*f_s);
            continue;
        }
        let dof = key.rsplit('.').next()?;
        let mut shifted = Vec::new();
        for (((rec, b), sim), bands) in study
            .recs
            .iter()
            .zip(&study.blocks)
            .zip(sims)
            .zip(&study.bands)
        {
            let Some(band) = bands.iter().find(|x| x.name == format!("mode-{dof}")) else {
                continue;
            };
            let Some(c) = rec.channels.iter().position(|(n, _)| n == dof) else {
                continue;
            };
            let tr = b.train.clone();
            let lines = line_bins(
                &Spectrum::of(&rec.wind.u[tr.clone()], rec.dt),
                &Spectrum::of(&rec.wind.w[tr.clone()], rec.dt),
            );
            let y = mode_peak(&rec.channels[c].1[tr.clone()], rec.dt, band, &lines);
            let s = mode_peak(&sim.channels[c][tr.clone()], rec.dt, band, &lines);
            if let (Some(y), Some(s)) = (y, s) {
                shifted.push(shifted_frequency(*f_s, y, s));
            }
        }
        if shifted.is_empty() {
            out.push(*f_s);
        } else {
            out.push(shifted.iter().sum::<f64>() / shifted.len() as f64);
        }
    }
    Some(out)
}
