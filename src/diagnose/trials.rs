//! The trials step: every candidate the model lacks fitted on the training blocks and
//! scored on the held-out blocks; a structural-frequency fit is also started from the
//! measured mode peaks.

use super::fit::{fit, simulate_all, Simulated};
use super::peaks::{mode_peak, shifted_frequency};
use super::report::{AddedEffect, Parameter, Trial};
use super::signature::{line_bins, Evidence};
use super::spectral::Spectrum;
use super::study::{Assessed, Study};
use super::workflow::best_p;
use super::{DiagnoseError, Effect, EFFECTS};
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
}

pub(super) fn param_count(e: Effect, cfg: &Config) -> usize {
    e.parameters(cfg).len().max(1)
}

/// Step: fit every candidate (in the order of its significance) on the training blocks and
/// score it on the held-out blocks against `current`. The structural parameters of the
/// effects already `added` are refitted with each candidate: fitted without the candidate,
/// they absorbed part of its signature (a frequency moved to mimic a missing slow-angle
/// schedule), and frozen there they keep the candidate from closing the rest.
#[allow(clippy::too_many_arguments)]
pub(super) fn trials(
    study: &Study,
    cfg: &Config,
    current: &Assessed,
    f2: f64,
    round: usize,
    ev: &[Evidence],
    skip: &[Effect],
    added: &[AddedEffect],
    log: &mut Vec<Trial>,
    notes: &mut Vec<String>,
) -> Result<Vec<Candidate>, DiagnoseError> {
    let mut order: Vec<(Effect, f64)> = EFFECTS
        .iter()
        .copied()
        .filter(|e| e.is_candidate(cfg) && !skip.contains(e))
        .map(|e| (e, best_p(e, ev)))
        .collect();
    order.sort_by(|a, b| a.1.total_cmp(&b.1));
    let refit: Vec<(String, f64, &'static str)> = added
        .iter()
        .filter(|a| !a.effect.is_aerodynamic())
        .flat_map(|a| a.effect.parameters(cfg))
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
            let mut f = fit_from(&start_values)?;
            // a fit of structural frequencies is also started where the measured mode
            // peaks say (against the candidate's own simulation); the lower training
            // cost wins
            if params.iter().any(|p| is_frequency_key(&p.0)) {
                let sims = if eff == Effect::StructuralFrequency && refit.is_empty() {
                    Some(current.sims.clone())
                } else {
                    make(&start_values)
                        .and_then(|c| simulate_all(&c, &study.recs, &|r| r.len()).ok())
                };
                if let Some(g) = sims
                    .and_then(|s| peak_start(study, &s, &params))
                    .filter(|s| *s != start_values)
                    .and_then(|s| fit_from(&s).ok())
                {
                    if g.cost < f.cost {
                        f = g;
                    }
                }
            }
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
        });
    }
    Ok(out)
}

fn is_frequency_key(key: &str) -> bool {
    key.starts_with("structure.frequency.")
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
