//! The loop, one function per step: validate the records ([`super::study`]) → the gap and
//! the noise floor → (while the gap is above the floor) evidence → fit and score every
//! candidate ([`super::trials`]) → add the best → prune what no longer earns its place →
//! the verdict → the report.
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
//! something else, e.g. a damping that absorbs part of a sensor lag); from the second round
//! on, the structural parameters already added are refitted with each candidate. When none
//! qualifies, pairs of candidates are fitted ([`super::pairs`]) and the floor is
//! re-estimated against the best model so far. The search stops when the gap is within
//! the floor. Several records (one per wind speed) share one model, so
//! an aerodynamic effect (which grows with V) and a structural one (which does not) are
//! told apart by which explains all records on their held-out blocks.

use super::blocks::Gap;
use super::fit::{simulate_all, Simulated};
use super::floor::{channel_floor, inter_sample_shift, noise_floor, noise_model, NoiseFloor};
use super::lines::{line_centres, line_tests};
use super::pairs::pair_trials;
use super::report::{
    AddedEffect, Divergence, OptionsInfo, Parameter, RecordInfo, Report, Trial, Verdict,
};
use super::signature::{build_tests, significance, Evidence};
use super::spectral::Spectrum;
use super::study::{diff, Assessed, Study};
use super::trials::{param_count, trials, Candidate, Round};
use super::{DiagnoseError, Effect, MeasuredRecord, SimulationFailure, EFFECTS};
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

/// Step: the noise floor of every channel against model `base` (assessed as `start`).
fn gap_and_floor(
    study: &Study,
    base: &Config,
    start: &Assessed,
    notes: &mut Vec<String>,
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
        let h = b.held.clone();
        let wind = [&rec.wind.u[h.clone()], &rec.wind.w[h.clone()]];
        for (((name, y), s), s2) in rec.channels.iter().zip(&sim.channels).zip(&sh.channels) {
            channels.push(channel_floor(
                &rec.origin,
                name,
                (&y[h.clone()], &s[h.clone()], &s2[h.clone()]),
                &wind,
                rec.dt,
            ));
        }
    }
    let floor = noise_floor(channels, start.n_eff_held);
    if floor.channels.iter().any(|c| c.noise.is_none()) {
        notes.push("a channel has no frequency band free of model response: its noise floor is taken as 0 %, so any gap there counts as unexplained".into());
    }
    Ok(floor)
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
        let inputs = [&rec.wind.u[b.train.clone()], &rec.wind.w[b.train.clone()]];
        for ((_, y), s) in rec.channels.iter().zip(&sim.channels) {
            let (yt, st) = (&y[b.train.clone()], &s[b.train.clone()]);
            if let Some((noise, _)) = noise_model(&diff(yt, st), st, &inputs, rec.dt) {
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
pub(super) fn best_p(eff: Effect, ev: &[Evidence]) -> f64 {
    ev.iter()
        .filter(|e| pointed(e).contains(&eff))
        .map(|e| e.p_value)
        .fold(1.0, f64::min)
}

/// The effect `eff` with `parameters` as added by candidate `c` (a single one, or a
/// member of the pair `c`, `with` naming the other member).
fn added_effect(
    eff: Effect,
    parameters: Vec<Parameter>,
    with: Option<Effect>,
    c: &Candidate,
    before: &Gap,
    ev: &[Evidence],
) -> AddedEffect {
    let evidence = ev
        .iter()
        .filter(|t| t.significant && pointed(t).contains(&eff))
        .cloned()
        .collect();
    AddedEffect {
        name: eff.name(),
        kind: if eff.is_aerodynamic() {
            "aerodynamic"
        } else {
            "structural"
        },
        switch: eff.switch().map(|(k, v)| format!("{k}={v}")),
        evidence,
        parameters,
        gap_before: before.clone(),
        gap_after: c.assessed.gap.clone(),
        delta_criterion: c.delta,
        excess_closed: c.excess_closed,
        added_with: with.map(|w| w.name()),
        effect: eff,
    }
}

/// The state of the search: the model so far, its assessment, the effects added, every
/// trial, and the evidence of the last round.
struct Search {
    cfg: Config,
    current: Assessed,
    added: Vec<AddedEffect>,
    trials: Vec<Trial>,
    /// Every statistic of the first round.
    initial_tests: Vec<Evidence>,
    last_evidence: Vec<Evidence>,
    /// Rounds that added an effect.
    round: usize,
    /// Effects added and then dropped by [`prune`].
    dropped: Vec<&'static str>,
}

impl Search {
    /// Add candidate `best` (both members of a pair): the parameters it refitted (of the
    /// earlier effects and of its pair's other member) take its values.
    fn add(&mut self, mut best: Candidate) {
        let refit = |ps: &mut [Parameter]| {
            for q in ps {
                if let Some(p) = best.refitted.iter().find(|p| p.key == q.key) {
                    (q.value, q.std) = (p.value, p.std);
                }
            }
        };
        for a in &mut self.added {
            refit(&mut a.parameters);
        }
        let ev = &self.last_evidence;
        let with = best.with.as_ref().map(|(other, _)| *other);
        if let Some((other, mut ps)) = best.with.take() {
            refit(&mut ps);
            let a = added_effect(other, ps, Some(best.effect), &best, &self.current.gap, ev);
            self.added.push(a);
        }
        let ps = std::mem::take(&mut best.parameters);
        let a = added_effect(best.effect, ps, with, &best, &self.current.gap, ev);
        self.added.push(a);
        self.cfg = best.cfg;
        self.current = best.assessed;
        self.round += 1;
    }
}

/// Whether candidate `c` earns its place: it lowers the criterion and closes at least
/// [`MIN_EXCESS_CLOSED`] of the excess.
fn qualifies(c: &Candidate) -> bool {
    c.delta < 0.0 && c.excess_closed >= MIN_EXCESS_CLOSED
}

/// The candidate to add: the lowest criterion among those that qualify.
fn best_candidate(cands: Vec<Candidate>) -> Option<Candidate> {
    cands
        .into_iter()
        .filter(qualifies)
        .min_by(|a, b| a.delta.total_cmp(&b.delta))
}

/// Step (no candidate qualifies against `floor`): the floor re-estimated against the best
/// model so far (the lowest held-out criterion among `cands` when one lowers it, else the
/// round's current model, `so_far` its name and config), and taken when it is lower: a model error the given model leaves inflates
/// the residual the floor is bounded by (under turbulence the noise corner can lie below
/// the response-free bins, where the level is only bounded), while the noise on the
/// held-out block is the same for every model ([`NoiseFloor::replaces`]). The candidates' and this round's trials' shares of
/// the excess closed are rescored against it.
fn refloor(
    r: &Round,
    floor: &mut NoiseFloor,
    cands: &mut [Candidate],
    log: &mut [Trial],
    so_far: (&str, &Config),
    notes: &mut Vec<String>,
) -> Result<bool, DiagnoseError> {
    let (study, current, round) = (r.study, r.current, r.index);
    let (cfg, assessed, against) = match cands
        .iter()
        .filter(|c| c.delta < 0.0)
        .min_by(|a, b| a.delta.total_cmp(&b.delta))
    {
        Some(best) => {
            let name = match &best.with {
                Some((w, _)) => format!("{} + {}", w.name(), best.effect.name()),
                None => best.effect.name().to_string(),
            };
            (
                &best.cfg,
                &best.assessed,
                format!("{} + {name} (round {round}'s best trial)", so_far.0),
            )
        }
        // a floor not estimated yet: the given model diverges and no trial is better
        None if !floor.is_estimated() => return Ok(false),
        None => (so_far.1, current, so_far.0.to_string()),
    };
    if against == floor.estimated_against {
        return Ok(false);
    }
    let mut new = gap_and_floor(study, cfg, assessed, &mut Vec::new())?;
    if floor.is_estimated() && !new.replaces(floor) {
        return Ok(false);
    }
    new.estimated_against = against;
    let old = if !floor.is_estimated() {
        "not estimated (the given model diverges)".to_string()
    } else if floor.is_determined() {
        format!("{:.2} % (determined)", floor.overall_percent)
    } else {
        format!("{:.2} % (undetermined)", floor.overall_percent)
    };
    notes.push(format!(
        "round {round}: the noise floor re-estimated against {}: {old} → {:.2} %",
        new.estimated_against, new.overall_percent
    ));
    *floor = new;
    let excess = current.g2 - floor.square_for_excess();
    let share = |g2: f64| {
        if excess > 0.0 {
            (current.g2 - g2) / excess
        } else {
            0.0
        }
    };
    for c in cands.iter_mut() {
        c.excess_closed = share(c.assessed.g2);
    }
    for t in log.iter_mut().filter(|t| t.round == round) {
        let g2 = (t.held_out_gap_percent / 100.0).powi(2);
        t.excess_closed = share(g2);
    }
    Ok(true)
}

/// Step: rounds of evidence → trials (pairs when no single candidate qualifies, then the
/// floor re-estimated against the round's best model) → add the best, from model `base`,
/// until the gap is within a determined floor or no candidate earns its place. Returns
/// the search and the floor in use at its end.
fn search(
    study: &Study,
    base: &Config,
    mut floor: NoiseFloor,
    start: Assessed,
    notes: &mut Vec<String>,
) -> Result<(Search, NoiseFloor), DiagnoseError> {
    // a diverging given model has no response to test a signature against
    let (first, mut skip) = if floor.is_estimated() {
        evidence(study, base, &start.sims, 0, notes)
    } else {
        (Vec::new(), Vec::new())
    };
    let mut s = Search {
        cfg: base.clone(),
        current: start,
        added: Vec::new(),
        trials: Vec::new(),
        initial_tests: first.clone(),
        last_evidence: first,
        round: 0,
        dropped: Vec::new(),
    };
    let settled = |a: &Assessed, f: &NoiseFloor| f.is_determined() && f.within(a.g2, a.n_eff_held);
    while !settled(&s.current, &floor) && s.round < EFFECTS.len() {
        if s.round > 0 {
            (s.last_evidence, skip) = evidence(study, &s.cfg, &s.current.sims, s.round, notes);
        }
        // an effect already added is no candidate again (its structural parameters are
        // refitted with each candidate)
        skip.extend(s.added.iter().map(|a| a.effect));
        let added: Vec<Effect> = s.added.iter().map(|a| a.effect).collect();
        let r = Round {
            study,
            current: &s.current,
            f2: floor.square_for_excess(),
            index: s.round,
            evidence: &s.last_evidence,
            refit_with: &added,
        };
        let mut cands = trials(&r, &s.cfg, &skip, &mut s.trials, notes)?;
        if !floor.is_estimated() {
            // the given model diverges: the floor against the round's best bounded model
            let so_far = ("the given model", &s.cfg);
            refloor(&r, &mut floor, &mut cands, &mut s.trials, so_far, notes)?;
        }
        if !cands.iter().any(qualifies) {
            let pairs = pair_trials(&r, &cands, &mut s.trials, notes)?;
            cands.extend(pairs);
        }
        if !cands.iter().any(qualifies) {
            let so_far = std::iter::once("the given model")
                .chain(s.added.iter().map(|a| a.name))
                .collect::<Vec<_>>()
                .join(" + ");
            let round = r.index;
            let lowered = refloor(
                &r,
                &mut floor,
                &mut cands,
                &mut s.trials,
                (&so_far, &s.cfg),
                notes,
            )?;
            // the current model within the lower floor: what a trial closes beyond it is noise
            if lowered && settled(&s.current, &floor) {
                notes.push(format!(
                    "round {round}: {so_far} is within the re-estimated floor; the search stops"
                ));
                break;
            }
        }
        let Some(best) = best_candidate(cands) else {
            break;
        };
        s.add(best);
    }
    Ok((s, floor))
}

/// Step: drop any effect whose removal does not worsen the held-out criterion.
fn prune(study: &Study, base: &Config, s: &mut Search) {
    if s.added.len() < 2 {
        return;
    }
    let mut i = 0;
    while i < s.added.len() {
        let eff = s.added[i].effect;
        let without = eff.revert(&s.cfg, base);
        let n = s.current.n_eff_held;
        if let Ok(a) = study.assess(&without) {
            let keep = study.criterion(&s.current, n, param_count(eff, base));
            if study.criterion(&a, n, 0) <= keep {
                s.dropped.push(eff.name());
                s.added.remove(i);
                s.cfg = without;
                s.current = a;
                continue;
            }
        }
        i += 1;
    }
}

/// Step: the verdict from whether the final gap is `explained` by the floor, whether effects
/// were added, and whether the floor is `telling`: determined, and resolving the response
/// from the noise ([`NoiseFloor::resolves_the_response`]).
fn verdict(explained: bool, none_added: bool, telling: bool) -> Verdict {
    match (explained, none_added, telling) {
        (true, true, true) => Verdict::NoMissingEffect,
        (true, true, false) => Verdict::Inconclusive,
        (true, false, _) => Verdict::EffectsFound,
        (false, _, _) => Verdict::Unexplained,
    }
}

/// Step (gap above the floor at the end): the significant statistics of the final model,
/// and a note saying the library closes no more; when the given model `diverges` and no
/// candidate stabilises it, the divergence itself.
fn unexplained_evidence(
    study: &Study,
    floor: &NoiseFloor,
    s: &mut Search,
    diverges: &[Divergence],
    notes: &mut Vec<String>,
) -> Vec<Evidence> {
    if s.round > 0 || !s.dropped.is_empty() {
        s.last_evidence = evidence(study, &s.cfg, &s.current.sims, s.round + 1, notes).0;
    }
    let mut out: Vec<Evidence> = std::mem::take(&mut s.last_evidence)
        .into_iter()
        .filter(|t| t.significant)
        .collect();
    if s.added.is_empty() && !diverges.is_empty() {
        notes.push("the given model diverges and no candidate of the library stabilises it (every fitted candidate diverges over the record, or none lowers the held-out criterion against the record's own variance)".into());
        out.extend(diverges.iter().map(|d| divergence_evidence(d, study)));
    } else {
        notes.push(format!(
            "held-out gap {:.2} % stays above the noise floor {:.2} % (tolerance ×{:.3} on G²): no candidate of the library closes the rest",
            s.current.gap.overall_gap_percent, floor.overall_percent, floor.tolerance_factor
        ));
    }
    out
}

/// The evidence that the given model diverges on a bounded record (deterministic: p = 0,
/// no surrogates): the time of the divergence and what diverged.
fn divergence_evidence(d: &Divergence, study: &Study) -> Evidence {
    let end = study
        .recs
        .iter()
        .find(|r| r.origin == d.record)
        .map_or(d.time_s, |r| r.duration());
    Evidence {
        effect: None,
        statistic: "no candidate stabilises the model",
        meaning: "the given model diverges on a record whose measured response is bounded, and no candidate of the library fitted on the training blocks stays bounded over the whole record while lowering the held-out criterion",
        record: d.record.clone(),
        channel: d.reason.clone(),
        band: "whole record".into(),
        f_lo_hz: 0.0,
        f_hi_hz: 0.0,
        value: d.time_s,
        value_unit: "s (time of divergence)",
        z: 0.0,
        p_value: 0.0,
        surrogates: 0,
        surrogates_as_extreme: 0,
        alpha_per_test: 0.0,
        significant: true,
        gap_window_s: [d.time_s, end],
        gap_energy_fraction_in_window: 0.0,
    }
}

/// The noise floor of `records` against model `base` alone (the workflow's second step),
/// for checking it against a known sensor noise.
pub fn noise_floor_of(
    base: &Config,
    records: &[MeasuredRecord],
    opts: &Options,
) -> Result<NoiseFloor, DiagnoseError> {
    let (study, _) = Study::new(base, records, opts, &mut Vec::new())?;
    let start = study.assess_given(base)?;
    gap_and_floor(&study, base, &start, &mut Vec::new())
}

/// Run the workflow on `records` (one per wind speed) from model `base`.
pub fn diagnose(
    base: &Config,
    records: &[MeasuredRecord],
    opts: &Options,
) -> Result<Report, DiagnoseError> {
    let mut notes = Vec::new();
    let (study, left_out) = Study::new(base, records, opts, &mut notes)?;
    let (start, diverges) = given_start(&study, base, &mut notes)?;
    let floor = if diverges.is_empty() {
        gap_and_floor(&study, base, &start, &mut notes)?
    } else {
        NoiseFloor::not_estimated(start.n_eff_held)
    };
    let before = (start.gap.clone(), start.sims.clone());
    let (mut s, floor) = search(&study, base, floor, start, &mut notes)?;
    prune(&study, base, &mut s);
    let explained = floor.within(s.current.g2, s.current.n_eff_held);
    let telling = floor.is_determined() && floor.resolves_the_response();
    let verdict = verdict(explained, s.added.is_empty(), telling);
    if !floor.is_determined() {
        notes.push(undetermined_floor_note(&floor));
    } else if !floor.resolves_the_response() {
        notes.push(noise_dominated_note(&floor, &study));
    }
    let unexplained = if explained {
        Vec::new()
    } else {
        unexplained_evidence(&study, &floor, &mut s, &diverges, &mut notes)
    };
    Ok(report(
        &study,
        (left_out, diverges),
        verdict,
        base,
        floor,
        before,
        s,
        unexplained,
        notes,
    ))
}

/// Step: the given model's state, and where it diverges. A model that diverges on a
/// record (a measured record is finite, so its response is bounded) is itself evidence of
/// a missing effect that stabilises it (e.g. aerodynamic damping): the search starts from
/// the baseline ŷ = the block means ([`Study::baseline`], G² = 1, the record's own
/// variance), so that the first round's Δcriterion and closed excess are defined, and
/// keeps only candidates whose fitted model stays bounded. A model that cannot be built
/// is an error.
fn given_start(
    study: &Study,
    base: &Config,
    notes: &mut Vec<String>,
) -> Result<(Assessed, Vec<Divergence>), DiagnoseError> {
    let given = |e: SimulationFailure| DiagnoseError::Model(format!("the given model: {e}"));
    match study.assess(base) {
        Ok(a) => Ok((a, Vec::new())),
        Err(SimulationFailure::Diverged(_)) => {
            let d = study.divergences(base).map_err(given)?;
            for x in &d {
                notes.push(format!(
                    "the given model diverges on {} at t = {:.2} s ({}) while the measured response is bounded: every candidate is fitted from it, kept only if its fitted model stays bounded over the whole record, and scored against the record's own variance (gap before: 100 % by definition, ŷ = the block means)",
                    x.record, x.time_s, x.reason
                ));
            }
            Ok((study.baseline(), d))
        }
        Err(e) => Err(given(e)),
    }
}

/// Why a floor that carries most of the measured variance tells nothing; still air named.
fn noise_dominated_note(floor: &NoiseFloor, study: &Study) -> String {
    let f2 = (floor.overall_percent / 100.0).powi(2);
    let still: Vec<&str> = study
        .recs
        .iter()
        .filter(|r| r.is_still_air())
        .map(|r| r.origin.as_str())
        .collect();
    let why = if still.is_empty() {
        "the sensor noise, or motion the model does not drive, is larger than the model's response"
            .to_string()
    } else {
        format!(
            "{} {} still air for the model (mean speed <= {} m/s): no wind-driven response",
            still.join(", "),
            if still.len() == 1 { "is" } else { "are" },
            crate::aero_state::STILL_AIR_SPEED
        )
    };
    format!(
        "the noise floor {:.2} % carries {:.0} % of the measured variance (signal-to-noise power ratio {:.2} < 1): {why}; a gap within it does not validate the model, so it is not called no missing effect",
        floor.overall_percent,
        100.0 * f2,
        (1.0 - f2).max(0.0) / f2
    )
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
    (left_out, given_model_diverges): (Vec<Vec<String>>, Vec<Divergence>),
    verdict: Verdict,
    base: &Config,
    floor: NoiseFloor,
    (gap_before, sims_before): (Gap, Vec<Simulated>),
    s: Search,
    unexplained_evidence: Vec<Evidence>,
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
        given_model_diverges,
        gap_before,
        gap_after: s.current.gap.clone(),
        noise_floor_percent: floor.overall_percent,
        noise_floor: floor,
        missing_effects: s.added,
        unexplained_evidence,
        initial_tests: s.initial_tests,
        trials: s.trials,
        dropped: s.dropped,
        notes,
        options: OptionsInfo {
            surrogates: study.opts.surrogates,
            family_alpha: study.opts.alpha,
            criterion: "N_eff·ln(G²) + k·ln(N_eff) on the held-out blocks (G² mean squared normalised residual, k fitted parameters, a switch counts 1); a candidate is added when it lowers it and closes ≥ half of G² − F² (F the noise floor); the search stops within the floor",
        },
        base_config: base.clone(),
        config: s.cfg,
        used_records: study.recs.clone(),
        sims_before,
        sims_after: s.current.sims,
        blocks: study.blocks.clone(),
        bands: study.bands.clone(),
    }
}
