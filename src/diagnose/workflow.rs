//! The loop, one function per step: validate the records → the gap and the noise floor →
//! (while the gap is above the floor) evidence → fit and score every candidate → add the
//! best → prune what no longer earns its place → the report.
//!
//! Decision: every candidate of the library the model lacks is fitted on the training
//! blocks and scored on the held-out blocks, whatever its signature's significance (which
//! ranks the candidates and explains the choice). Score: a BIC-like criterion on the
//! held-out blocks, N·ln(G²) + k·ln(N), with G² the mean over channels of the squared
//! normalised held-out residual ‖y − ŷ‖²/‖y − ȳ‖², N the effective number of independent
//! held-out residual samples of the current model (N_eff = 2·B_s·T from the residual's
//! Welch spectrum, Bendat & Piersol §8.2.1) and k the number of fitted parameters (a switch
//! counts as one). A candidate is added when it lowers the criterion and closes at least
//! half of the excess G² − F² over the noise floor F² (less is a side effect of fitting
//! something else, e.g. a damping that absorbs part of a sensor lag). The search stops when
//! the gap is within the floor. Several records (one per wind speed) share one model, so
//! an aerodynamic effect (which grows with V) and a structural one (which does not) are
//! told apart by which explains all records on their held-out blocks.

use super::blocks::{channel_gap, overall, Band, Blocks, Gap};
use super::fit::{fit, simulate_all, Simulated};
use super::floor::{channel_floor, inter_sample_shift, noise_floor, noise_model, NoiseFloor};
use super::lines::{line_centres, line_tests};
use super::peaks::{mode_peak, shifted_frequency};
use super::report::{AddedEffect, OptionsInfo, Parameter, RecordInfo, Report, Trial, Verdict};
use super::signature::{
    build_tests, line_bins, significance, ChannelData, Evidence, RecordSignals,
};
use super::spectral::Spectrum;
use super::validate::validate;
use super::{DiagnoseError, Effect, MeasuredRecord, EFFECTS};
use crate::config::{Config, Interpolation};
use crate::wind::WindRecord;

/// Settings of the workflow.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Phase-randomised surrogates per test round. Default 199.
    pub surrogates: usize,
    /// Family-wise significance level of a round of tests (Bonferroni). Default 0.01.
    pub alpha: f64,
    /// Warm-up fraction of each record (start transient, not used). Default 0.1.
    pub warmup: f64,
    /// End of the training block as a fraction of the record (the rest is held out). Default 0.6.
    pub train_end: f64,
    /// Seed of the surrogates.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            surrogates: 199,
            alpha: 0.01,
            warmup: 0.1,
            train_end: 0.6,
            seed: 1,
        }
    }
}

/// Share of the excess G² − F² a candidate must close to be added.
const MIN_EXCESS_CLOSED: f64 = 0.5;

/// State of one model against the records.
struct Assessed {
    sims: Vec<Simulated>,
    gap: Gap,
    /// Mean normalised squared held-out residual G² [-].
    g2: f64,
    /// Effective independent held-out samples.
    n_eff_held: f64,
    /// Effective independent training samples.
    n_eff_train: f64,
}

fn n_eff(r: &[f64], dt: f64) -> f64 {
    let seg = (r.len() / 8).clamp(16, 8192);
    if r.len() < seg {
        return r.len() as f64;
    }
    let psd = crate::signal::welch(r, 1.0 / dt, seg, 0.5);
    let n = crate::signal::effective_samples(&psd.density, psd.resolution(), r.len() as f64 * dt);
    if n.is_finite() {
        n.min(r.len() as f64)
    } else {
        r.len() as f64
    }
}

fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

struct Study<'a> {
    recs: Vec<MeasuredRecord>,
    blocks: Vec<Blocks>,
    bands: Vec<Vec<Band>>,
    opts: &'a Options,
}

/// A candidate fitted and scored.
struct Candidate {
    effect: Effect,
    cfg: Config,
    assessed: Assessed,
    /// The candidate's own fitted parameters.
    parameters: Vec<Parameter>,
    /// The parameters of effects already added, refitted with it.
    refitted: Vec<Parameter>,
    delta: f64,
    excess_closed: f64,
}

impl Study<'_> {
    fn assess(&self, cfg: &Config) -> Result<Assessed, String> {
        let sims = simulate_all(cfg, &self.recs, &|r| r.len())?;
        let mut channels = Vec::new();
        let (mut nh, mut nt) = (0.0, 0.0);
        for (((rec, b), sim), bands) in self
            .recs
            .iter()
            .zip(&self.blocks)
            .zip(&sims)
            .zip(&self.bands)
        {
            let (mut h, mut t) = (0.0, 0.0);
            for ((name, y), s) in rec.channels.iter().zip(&sim.channels) {
                let (yh, sh) = (&y[b.held.clone()], &s[b.held.clone()]);
                channels.push(channel_gap(&rec.origin, name, yh, sh, rec.dt, bands));
                h += n_eff(&diff(yh, sh), rec.dt);
                t += n_eff(&diff(&y[b.train.clone()], &s[b.train.clone()]), rec.dt);
            }
            nh += h / rec.channels.len() as f64;
            nt += t / rec.channels.len() as f64;
        }
        let g2 = channels
            .iter()
            .map(|c| (c.gap_percent / 100.0).powi(2))
            .sum::<f64>()
            / channels.len() as f64;
        let gap = Gap {
            overall_gap_percent: overall(&channels),
            channels,
        };
        Ok(Assessed {
            sims,
            gap,
            g2,
            n_eff_held: nh,
            n_eff_train: nt,
        })
    }

    fn criterion(&self, a: &Assessed, n: f64, k: usize) -> f64 {
        n * a.g2.max(1e-300).ln() + k as f64 * n.ln()
    }

    fn channel_data(&self, sims: &[Simulated]) -> (Vec<ChannelData>, Vec<RecordSignals>) {
        let mut data = Vec::new();
        let mut signals = Vec::new();
        for (i, ((rec, b), sim)) in self.recs.iter().zip(&self.blocks).zip(sims).enumerate() {
            let tr = b.train.clone();
            for ((name, y), s) in rec.channels.iter().zip(&sim.channels) {
                data.push(ChannelData {
                    record: i,
                    record_name: rec.origin.clone(),
                    channel: name.clone(),
                    r: Spectrum::of(&diff(&y[tr.clone()], &s[tr.clone()]), rec.dt),
                    y: Spectrum::of(&s[tr.clone()], rec.dt),
                    t0: tr.start as f64 * rec.dt,
                });
            }
            let dev: Vec<f64> = sim.alpha[tr.clone()]
                .iter()
                .map(|a| (a - sim.static_angle).powi(2))
                .collect();
            signals.push(RecordSignals {
                bands: self.bands[i].clone(),
                alpha_dev_sq: Spectrum::of(&dev, rec.dt),
                slow_angle: Spectrum::of(&sim.slow_angle[tr.clone()], rec.dt),
                lines: line_bins(
                    &Spectrum::of(&rec.wind.u[tr.clone()], rec.dt),
                    &Spectrum::of(&rec.wind.w[tr.clone()], rec.dt),
                ),
            });
        }
        (data, signals)
    }

    /// Spectra of the change each RM switch makes to the simulated response (for its score
    /// test); switches that diverge or change nothing are returned as `inert` with a note.
    #[allow(clippy::type_complexity)]
    fn switch_sensitivities(
        &self,
        cfg: &Config,
        sims: &[Simulated],
        round: usize,
        notes: &mut Vec<String>,
    ) -> (Vec<(Effect, Vec<Spectrum>)>, Vec<Effect>) {
        let mut sens = Vec::new();
        let mut inert = Vec::new();
        for e in EFFECTS.iter().copied().filter(|e| {
            e.is_candidate(cfg)
                && matches!(
                    e,
                    Effect::B1RateCorrection
                        | Effect::UnsteadySelfExcitedForces
                        | Effect::AerodynamicAdmittance
                )
        }) {
            let switch = e.switch().map(|s| s.0).unwrap_or("");
            let on = match simulate_all(&e.apply(cfg, &[]), &self.recs, &|r| r.len()) {
                Ok(on) => on,
                Err(err) => {
                    if round == 0 {
                        notes.push(format!(
                            "`{}`: setting `{switch}` makes the model diverge ({err}), so the effect cannot be tested",
                            e.name()
                        ));
                    }
                    inert.push(e);
                    continue;
                }
            };
            let mut g = Vec::new();
            let mut any = false;
            for ((b, s0), s1) in self.blocks.iter().zip(sims).zip(&on) {
                for (c0, c1) in s0.channels.iter().zip(&s1.channels) {
                    let d = diff(&c1[b.train.clone()], &c0[b.train.clone()]);
                    any |= d.iter().any(|v| *v != 0.0);
                    g.push(Spectrum::of(&d, self.recs[0].dt));
                }
            }
            if any {
                sens.push((e, g));
            } else {
                if round == 0 {
                    notes.push(format!(
                        "`{}`: setting `{switch}` changes nothing with this dataset (its rheological-model bank is empty), so the effect cannot be tested",
                        e.name()
                    ));
                }
                inert.push(e);
            }
        }
        (sens, inert)
    }
}

/// Step: the gap of the given model and the noise floor of every channel.
fn gap_and_floor(
    study: &Study,
    base: &Config,
    start: &Assessed,
) -> Result<NoiseFloor, DiagnoseError> {
    let shifted: Vec<MeasuredRecord> = study
        .recs
        .iter()
        .map(|r| {
            let mut s = r.clone();
            s.wind = WindRecord::from_samples(
                r.wind.time.clone(),
                r.wind.mean_speed.clone(),
                inter_sample_shift(&r.wind.u),
                inter_sample_shift(&r.wind.w),
                Interpolation::Linear,
            )
            .map_err(|e| DiagnoseError::Invalid {
                path: r.origin.clone(),
                message: e.to_string(),
            })?;
            Ok(s)
        })
        .collect::<Result<_, DiagnoseError>>()?;
    let sims_shift = simulate_all(base, &shifted, &|r| r.len())
        .map_err(|e| DiagnoseError::Model(format!("the given model: {e}")))?;
    let mut channels = Vec::new();
    for (((rec, b), sim), sh) in study
        .recs
        .iter()
        .zip(&study.blocks)
        .zip(&start.sims)
        .zip(&sims_shift)
    {
        for (((name, y), s), s2) in rec.channels.iter().zip(&sim.channels).zip(&sh.channels) {
            channels.push(channel_floor(
                &rec.origin,
                name,
                &y[b.held.clone()],
                &s[b.held.clone()],
                &s2[b.held.clone()],
                rec.dt,
            ));
        }
    }
    Ok(noise_floor(channels, start.n_eff_held))
}

/// Step: every statistic of a round for model `cfg` with simulations `sims` — the surrogate
/// tests of [`super::signature`] and the line tests of [`super::lines`], Bonferroni over
/// all of them. Returns the evidence and the switch effects that cannot be tested.
fn evidence(
    study: &Study,
    cfg: &Config,
    sims: &[Simulated],
    round: usize,
    notes: &mut Vec<String>,
) -> (Vec<Evidence>, Vec<Effect>) {
    let candidates: Vec<Effect> = EFFECTS
        .iter()
        .copied()
        .filter(|e| e.is_candidate(cfg))
        .collect();
    let (data, signals) = study.channel_data(sims);
    let (sens, inert) = study.switch_sensitivities(cfg, sims, round, notes);
    let tests = build_tests(&data, &signals, &candidates, &sens);
    let mut all = significance(
        &tests,
        &data,
        study.opts.surrogates,
        study.opts.alpha,
        study.opts.seed + round as u64,
    );
    let mut c = 0;
    for ((rec, b), sim) in study.recs.iter().zip(&study.blocks).zip(sims) {
        let sig = &signals[data[c].record];
        let wind: Vec<f64> = {
            let (u, w) = (
                Spectrum::of(&rec.wind.u[b.train.clone()], rec.dt),
                Spectrum::of(&rec.wind.w[b.train.clone()], rec.dt),
            );
            u.bins
                .iter()
                .zip(&w.bins)
                .map(|(a, b)| a.norm_sqr() + b.norm_sqr())
                .collect()
        };
        let centres = line_centres(&sig.lines, &wind);
        for ((_, y), s) in rec.channels.iter().zip(&sim.channels) {
            let (yt, st) = (&y[b.train.clone()], &s[b.train.clone()]);
            if let Some((noise, _)) = noise_model(&diff(yt, st), st, rec.dt) {
                all.extend(line_tests(&data[c], &noise, &centres, sig.bands[0].f_hi_hz));
            }
            c += 1;
        }
    }
    let alpha_per_test = study.opts.alpha / all.len().max(1) as f64;
    for e in &mut all {
        e.alpha_per_test = alpha_per_test;
        e.significant = e.p_value < alpha_per_test;
    }
    (all, inert)
}

/// The effects a piece of evidence points to: its own, and for a significant gap around a
/// mode in that mode's own channel both structural explanations.
fn pointed(e: &Evidence) -> Vec<Effect> {
    let mut v: Vec<Effect> = e
        .effect
        .and_then(|n| EFFECTS.iter().copied().find(|x| x.name() == n))
        .into_iter()
        .collect();
    if e.band.strip_prefix("mode-").is_some_and(|d| d == e.channel) {
        v.extend([Effect::StructuralDamping, Effect::StructuralFrequency]);
    }
    v
}

/// Smallest p-value of the evidence pointing to `eff` (1 when none).
fn best_p(eff: Effect, ev: &[Evidence]) -> f64 {
    ev.iter()
        .filter(|e| pointed(e).contains(&eff))
        .map(|e| e.p_value)
        .fold(1.0, f64::min)
}

fn param_count(e: Effect, cfg: &Config) -> usize {
    e.parameters(cfg).len().max(1)
}

/// Step: fit every candidate (in the order of its significance) on the training blocks and
/// score it on the held-out blocks against `current`. The structural parameters of the
/// effects already `added` are refitted with each candidate: fitted without the candidate,
/// they absorbed part of its signature (a frequency moved to mimic a missing slow-angle
/// schedule), and frozen there they keep the candidate from closing the rest.
#[allow(clippy::too_many_arguments)]
fn trials(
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

fn added_effect(c: Candidate, before: &Gap, ev: &[Evidence]) -> (AddedEffect, Config, Assessed) {
    let eff = c.effect;
    let evidence = ev
        .iter()
        .filter(|t| t.significant && pointed(t).contains(&eff))
        .cloned()
        .collect();
    (
        AddedEffect {
            name: eff.name(),
            kind: if eff.is_aerodynamic() {
                "aerodynamic"
            } else {
                "structural"
            },
            switch: eff.switch().map(|(k, v)| format!("{k}={v}")),
            evidence,
            parameters: c.parameters,
            gap_before: before.clone(),
            gap_after: c.assessed.gap.clone(),
            delta_criterion: c.delta,
            excess_closed: c.excess_closed,
            effect: eff,
        },
        c.cfg,
        c.assessed,
    )
}

/// Step: drop any effect whose removal does not worsen the held-out criterion.
fn prune(
    study: &Study,
    base: &Config,
    added: &mut Vec<AddedEffect>,
    cfg: &mut Config,
    current: &mut Assessed,
) -> Vec<&'static str> {
    let mut dropped = Vec::new();
    if added.len() < 2 {
        return dropped;
    }
    let mut i = 0;
    while i < added.len() {
        let eff = added[i].effect;
        let without = eff.revert(cfg, base);
        let n = current.n_eff_held;
        if let Ok(a) = study.assess(&without) {
            let keep = study.criterion(current, n, param_count(eff, base));
            if study.criterion(&a, n, 0) <= keep {
                dropped.push(eff.name());
                added.remove(i);
                *cfg = without;
                *current = a;
                continue;
            }
        }
        i += 1;
    }
    dropped
}

/// The noise floor of `records` against model `base` alone (the workflow's second step),
/// for checking it against a known sensor noise.
pub fn noise_floor_of(
    base: &Config,
    records: &[MeasuredRecord],
    opts: &Options,
) -> Result<NoiseFloor, DiagnoseError> {
    let v = validate(base, records, opts, &mut Vec::new())?;
    let study = Study {
        recs: v.records,
        blocks: v.blocks,
        bands: v.bands,
        opts,
    };
    let start = study
        .assess(base)
        .map_err(|e| DiagnoseError::Model(format!("the given model: {e}")))?;
    gap_and_floor(&study, base, &start)
}

/// Run the workflow on `records` (one per wind speed) from model `base`.
pub fn diagnose(
    base: &Config,
    records: &[MeasuredRecord],
    opts: &Options,
) -> Result<Report, DiagnoseError> {
    let mut notes = Vec::new();
    let v = validate(base, records, opts, &mut notes)?;
    let study = Study {
        recs: v.records,
        blocks: v.blocks,
        bands: v.bands,
        opts,
    };
    let start = study
        .assess(base)
        .map_err(|e| DiagnoseError::Model(format!("the given model: {e}")))?;
    let floor = gap_and_floor(&study, base, &start)?;
    let f2 = floor.square_for_excess();
    if floor.channels.iter().any(|c| c.noise.is_none()) {
        notes.push("a channel has no frequency band free of model response: its noise floor is taken as 0 %, so any gap there counts as unexplained".into());
    }
    let gap_before = start.gap.clone();
    let sims_before = start.sims.clone();
    let mut cfg = base.clone();
    let mut current = start;
    let mut added: Vec<AddedEffect> = Vec::new();
    let mut log = Vec::new();
    let (mut last_ev, mut skip) = evidence(&study, &cfg, &current.sims, 0, &mut notes);
    let initial_tests = last_ev.clone();
    let mut round = 0;
    let settled = |a: &Assessed| floor.is_determined() && floor.within(a.g2, a.n_eff_held);
    while !settled(&current) && round < EFFECTS.len() {
        if round > 0 {
            (last_ev, skip) = evidence(&study, &cfg, &current.sims, round, &mut notes);
        }
        // structural parameters already refitted are not refitted again
        skip.extend(added.iter().map(|a| a.effect));
        let cands = trials(
            &study, &cfg, &current, f2, round, &last_ev, &skip, &added, &mut log, &mut notes,
        )?;
        let Some(best) = cands
            .into_iter()
            .filter(|c| c.delta < 0.0 && c.excess_closed >= MIN_EXCESS_CLOSED)
            .min_by(|a, b| a.delta.total_cmp(&b.delta))
        else {
            break;
        };
        for p in &best.refitted {
            for q in added.iter_mut().flat_map(|a| a.parameters.iter_mut()) {
                if q.key == p.key {
                    (q.value, q.std) = (p.value, p.std);
                }
            }
        }
        let (a, c, s) = added_effect(best, &current.gap, &last_ev);
        added.push(a);
        cfg = c;
        current = s;
        round += 1;
    }
    let dropped = prune(&study, base, &mut added, &mut cfg, &mut current);
    let explained = floor.within(current.g2, current.n_eff_held);
    let verdict = match (explained, added.is_empty(), floor.is_determined()) {
        (true, true, true) => Verdict::NoMissingEffect,
        (true, true, false) => Verdict::Inconclusive,
        (true, false, _) => Verdict::EffectsFound,
        (false, _, _) => Verdict::Unexplained,
    };
    if !floor.is_determined() {
        notes.push(undetermined_floor_note(&floor));
    }
    let unexplained_evidence = if explained {
        Vec::new()
    } else {
        if round > 0 || !dropped.is_empty() {
            last_ev = evidence(&study, &cfg, &current.sims, round + 1, &mut notes).0;
        }
        notes.push(format!(
            "held-out gap {:.2} % stays above the noise floor {:.2} % (tolerance ×{:.3} on G²): no candidate of the library closes the rest",
            current.gap.overall_gap_percent, floor.overall_percent, floor.tolerance_factor
        ));
        last_ev.into_iter().filter(|t| t.significant).collect()
    };
    Ok(report(
        &study,
        v.left_out,
        verdict,
        base,
        cfg,
        floor,
        gap_before,
        sims_before,
        current,
        added,
        unexplained_evidence,
        initial_tests,
        log,
        dropped,
        notes,
    ))
}

/// Why the floor is undetermined: the channels whose noise level the record cannot fix.
fn undetermined_floor_note(floor: &NoiseFloor) -> String {
    let worst: Vec<String> = floor
        .channels
        .iter()
        .filter(|c| {
            let e = if c.noise_std > 0.0 {
                2.0 * c.noise_std_error / c.noise_std
            } else {
                0.0
            };
            3.0 * e >= 1.0 && (-3.0 * e).exp() <= 6.0 / floor.n_eff.max(1.0).sqrt()
        })
        .map(|c| {
            format!(
                "{} `{}` ({:.2} % ± {:.2} %, corner {})",
                c.record,
                c.channel,
                c.sensor_noise_percent,
                c.sensor_noise_percent * c.noise_std_error / c.noise_std,
                c.noise
                    .and_then(|m| m.corner_hz())
                    .map_or("white".into(), |f| format!("{f:.3} Hz"))
            )
        })
        .collect();
    format!(
        "the noise floor {:.2} % is undetermined (standard error {:.0} % of ln F², against the held-out block's resolution 6/√N_eff = {:.1} %): the response-free bins of {} do not fix the sensor noise's level below its corner; a gap within it is not called noise. A longer record (more response-free bins on both sides of the noise corner) or a less broadband excitation separates them",
        floor.overall_percent,
        100.0 * floor.relative_error_of_square,
        600.0 / floor.n_eff.max(1.0).sqrt(),
        if worst.is_empty() { "the channels".to_string() } else { worst.join(", ") }
    )
}

/// Step: the report.
#[allow(clippy::too_many_arguments)]
fn report(
    study: &Study,
    left_out: Vec<Vec<String>>,
    verdict: Verdict,
    base: &Config,
    cfg: Config,
    floor: NoiseFloor,
    gap_before: Gap,
    sims_before: Vec<Simulated>,
    current: Assessed,
    added: Vec<AddedEffect>,
    unexplained_evidence: Vec<Evidence>,
    initial_tests: Vec<Evidence>,
    trials: Vec<Trial>,
    dropped: Vec<&'static str>,
    notes: Vec<String>,
) -> Report {
    let records = study
        .recs
        .iter()
        .zip(&study.blocks)
        .zip(left_out)
        .map(|((r, b), left)| RecordInfo {
            origin: r.origin.clone(),
            samples: r.len(),
            sample_interval_s: r.dt,
            duration_s: r.duration(),
            mean_speed_m_per_s: r.mean_speed(),
            channels: r.channels.iter().map(|c| c.0.clone()).collect(),
            channels_left_out: left,
            training_block_s: [b.train.start as f64 * r.dt, b.train.end as f64 * r.dt],
            held_out_block_s: [b.held.start as f64 * r.dt, (b.held.end - 1) as f64 * r.dt],
        })
        .collect();
    Report {
        verdict,
        records,
        gap_before,
        gap_after: current.gap.clone(),
        noise_floor_percent: floor.overall_percent,
        noise_floor: floor,
        missing_effects: added,
        unexplained_evidence,
        initial_tests,
        trials,
        dropped,
        notes,
        options: OptionsInfo {
            surrogates: study.opts.surrogates,
            family_alpha: study.opts.alpha,
            criterion: "N_eff·ln(G²) + k·ln(N_eff) on the held-out blocks (G² mean squared normalised residual, k fitted parameters, a switch counts 1); a candidate is added when it lowers it and closes ≥ half of G² − F² (F the noise floor); the search stops within the floor",
        },
        base_config: base.clone(),
        config: cfg,
        used_records: study.recs.clone(),
        sims_before,
        sims_after: current.sims,
        blocks: study.blocks.clone(),
        bands: study.bands.clone(),
    }
}
