//! The loop: gap → signature tests → fit the significant candidates on the training
//! blocks → score on the held-out blocks → add the best → repeat → drop what no longer
//! earns its place → verdict.
//!
//! Score: a BIC-like criterion on the held-out blocks, N·ln(G²) + k·ln(N), with G² the
//! mean over channels of the squared normalised held-out residual ‖y − ŷ‖²/‖y − ȳ‖²,
//! N the effective number of independent held-out residual samples of the current model
//! (N_eff = 2·B_s·T from the residual's Welch spectrum, Bendat & Piersol §8.2.1) and k the
//! number of fitted parameters (a switch counts as one). Several records (one per wind
//! speed) share one model: structural parameters are fitted jointly over every speed,
//! so an aerodynamic effect (which grows with V) and a structural one (which does not)
//! are told apart by which explains all records on their held-out blocks.

use super::blocks::{bands, channel_gap, overall, Band, Blocks, Gap};
use super::fit::{fit, simulate_all, Simulated};
use super::signature::{
    build_tests, line_bins, significance, ChannelData, Evidence, RecordSignals,
};
use super::spectral::Spectrum;
use super::{DiagnoseError, Effect, MeasuredRecord, EFFECTS};
use crate::config::Config;
use serde::Serialize;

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

/// Outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    EffectsFound,
    NoMissingEffect,
    Unexplained,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::EffectsFound => "effects-found",
            Verdict::NoMissingEffect => "no-missing-effect",
            Verdict::Unexplained => "unexplained",
        }
    }
}

/// A fitted parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Parameter {
    pub key: String,
    pub value: f64,
    /// One standard deviation, from (RSS/N_eff)(JᵀJ)⁻¹ on the training blocks.
    pub std: f64,
    pub unit: &'static str,
    pub start_value: f64,
}

/// An effect the workflow added.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AddedEffect {
    pub name: &'static str,
    pub kind: &'static str,
    pub switch: Option<String>,
    pub evidence: Vec<Evidence>,
    pub parameters: Vec<Parameter>,
    pub gap_before: Gap,
    pub gap_after: Gap,
    /// Change of the held-out criterion when added [-] (negative = better).
    pub delta_criterion: f64,
    #[serde(skip)]
    pub effect: Effect,
}

/// A candidate fitted in a round (also those not added).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trial {
    pub round: usize,
    pub name: &'static str,
    pub parameters: Vec<Parameter>,
    pub held_out_gap_percent: f64,
    pub delta_criterion: f64,
}

/// Everything the workflow found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub verdict: Verdict,
    pub records: Vec<RecordInfo>,
    pub gap_before: Gap,
    pub gap_after: Gap,
    pub missing_effects: Vec<AddedEffect>,
    /// Significant statistics left after the last effect (what is unexplained).
    pub unexplained_evidence: Vec<Evidence>,
    /// Every statistic of the first round.
    pub initial_tests: Vec<Evidence>,
    pub trials: Vec<Trial>,
    /// Effects added and then dropped by the final pass.
    pub dropped: Vec<&'static str>,
    pub notes: Vec<String>,
    pub options: OptionsInfo,
    #[serde(skip)]
    pub base_config: Config,
    #[serde(skip)]
    pub config: Config,
    /// Simulations of the base and final models (for plots).
    #[serde(skip)]
    pub sims_before: Vec<Simulated>,
    #[serde(skip)]
    pub sims_after: Vec<Simulated>,
    #[serde(skip)]
    pub blocks: Vec<Blocks>,
    #[serde(skip)]
    pub bands: Vec<Vec<Band>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct RecordInfo {
    pub origin: String,
    pub samples: usize,
    pub sample_interval_s: f64,
    pub duration_s: f64,
    pub mean_speed_m_per_s: f64,
    pub channels: Vec<String>,
    pub training_block_s: [f64; 2],
    pub held_out_block_s: [f64; 2],
}

#[derive(Debug, Clone, Serialize)]
pub struct OptionsInfo {
    pub surrogates: usize,
    pub family_alpha: f64,
    pub criterion: &'static str,
}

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

struct Study<'a> {
    recs: &'a [MeasuredRecord],
    blocks: Vec<Blocks>,
    bands: Vec<Vec<Band>>,
    opts: &'a Options,
}

impl Study<'_> {
    fn assess(&self, cfg: &Config) -> Result<Assessed, String> {
        let sims = simulate_all(cfg, self.recs, &|r| r.len())?;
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
                channels.push(channel_gap(
                    &rec.origin,
                    name,
                    &y[b.held.clone()],
                    &s[b.held.clone()],
                    rec.dt,
                    bands,
                ));
                let rh: Vec<f64> = y[b.held.clone()]
                    .iter()
                    .zip(&s[b.held.clone()])
                    .map(|(a, c)| a - c)
                    .collect();
                let rt: Vec<f64> = y[b.train.clone()]
                    .iter()
                    .zip(&s[b.train.clone()])
                    .map(|(a, c)| a - c)
                    .collect();
                h += n_eff(&rh, rec.dt);
                t += n_eff(&rt, rec.dt);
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

    fn channel_data(&self, sims: &[Simulated]) -> (Vec<ChannelData>, Vec<RecordSignals>) {
        let mut data = Vec::new();
        let mut signals = Vec::new();
        for (i, ((rec, b), sim)) in self.recs.iter().zip(&self.blocks).zip(sims).enumerate() {
            let tr = b.train.clone();
            for ((name, y), s) in rec.channels.iter().zip(&sim.channels) {
                let r: Vec<f64> = y[tr.clone()]
                    .iter()
                    .zip(&s[tr.clone()])
                    .map(|(a, c)| a - c)
                    .collect();
                data.push(ChannelData {
                    record: i,
                    record_name: rec.origin.clone(),
                    channel: name.clone(),
                    r: Spectrum::of(&r, rec.dt),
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

    /// Every test of a round for model `cfg` with simulations `sims`.
    fn tests(
        &self,
        cfg: &Config,
        sims: &[Simulated],
        round: usize,
        notes: &mut Vec<String>,
    ) -> Result<Vec<Evidence>, String> {
        let candidates: Vec<Effect> = EFFECTS
            .iter()
            .copied()
            .filter(|e| e.is_candidate(cfg))
            .collect();
        let (data, signals) = self.channel_data(sims);
        let mut sens = Vec::new();
        for e in candidates.iter().copied().filter(|e| {
            matches!(
                e,
                Effect::B1RateCorrection
                    | Effect::UnsteadySelfExcitedForces
                    | Effect::AerodynamicAdmittance
            )
        }) {
            // A switch that makes the model diverge cannot be given a signature (and its
            // trial would be skipped): note it and test the rest.
            let on = match simulate_all(&e.apply(cfg, &[]), self.recs, &|r| r.len()) {
                Ok(on) => on,
                Err(err) => {
                    if round == 0 {
                        notes.push(format!(
                            "`{}`: setting `{}` makes the model diverge ({err}), so the effect cannot be tested",
                            e.name(),
                            e.switch().map(|s| s.0).unwrap_or("")
                        ));
                    }
                    continue;
                }
            };
            let mut g = Vec::new();
            let mut any = false;
            for ((b, s0), s1) in self.blocks.iter().zip(sims).zip(&on) {
                for (c0, c1) in s0.channels.iter().zip(&s1.channels) {
                    let d: Vec<f64> = c1[b.train.clone()]
                        .iter()
                        .zip(&c0[b.train.clone()])
                        .map(|(a, c)| a - c)
                        .collect();
                    any |= d.iter().any(|v| *v != 0.0);
                    g.push(Spectrum::of(&d, self.recs[0].dt));
                }
            }
            if any {
                sens.push((e, g));
            } else if round == 0 {
                notes.push(format!(
                    "`{}`: setting `{}` changes nothing with this dataset (its rheological-model bank is empty), so the effect cannot be tested",
                    e.name(),
                    e.switch().map(|s| s.0).unwrap_or("")
                ));
            }
        }
        let tests = build_tests(&data, &signals, &candidates, &sens);
        Ok(significance(
            &tests,
            &data,
            self.opts.surrogates,
            self.opts.alpha,
            self.opts.seed + round as u64,
        ))
    }

    fn criterion(&self, a: &Assessed, n: f64, k: usize) -> f64 {
        n * a.g2.max(1e-300).ln() + k as f64 * n.ln()
    }
}

fn param_count(e: Effect, cfg: &Config) -> usize {
    e.parameters(cfg).len().max(1)
}

/// Run the workflow on `records` (one per wind speed) from model `base`.
pub fn diagnose(
    base: &Config,
    records: &[MeasuredRecord],
    opts: &Options,
) -> Result<Report, DiagnoseError> {
    if records.is_empty() {
        return Err(DiagnoseError::Invalid {
            path: "<arguments>".into(),
            message: "no measured record given".into(),
        });
    }
    let model_err = DiagnoseError::Model;
    let mut study = Study {
        recs: records,
        blocks: Vec::new(),
        bands: Vec::new(),
        opts,
    };
    for rec in records {
        study
            .blocks
            .push(Blocks::new(rec.len(), opts.warmup, opts.train_end));
        let b = bands(base, rec.mean_speed()).map_err(model_err)?;
        let f_min = b
            .iter()
            .filter_map(|b| b.mode_frequency_hz)
            .fold(f64::INFINITY, f64::min);
        let train_s = (opts.train_end - opts.warmup) * rec.duration();
        if f_min.is_finite() && train_s * b[0].f_hi_hz < 4.0 {
            return Err(DiagnoseError::TooShort {
                path: rec.origin.clone(),
                message: format!(
                    "the training block ({train_s:.1} s) holds fewer than 4 periods of the low band's upper edge {:.3} Hz",
                    b[0].f_hi_hz
                ),
            });
        }
        if 0.5 / rec.dt < 1.5 * b.iter().map(|b| b.f_hi_hz).fold(0.0, f64::max) {
            return Err(DiagnoseError::Invalid {
                path: rec.origin.clone(),
                message: format!(
                    "sample rate {:.1} Hz is too low for the structural modes (up to {:.2} Hz)",
                    1.0 / rec.dt,
                    f_min
                ),
            });
        }
        study.bands.push(b);
    }
    let mut notes = Vec::new();
    let mut cfg = base.clone();
    let start = study
        .assess(&cfg)
        .map_err(|e| DiagnoseError::Model(format!("the given model: {e}")))?;
    let gap_before = start.gap.clone();
    let sims_before = start.sims.clone();
    let mut current = start;
    let mut added: Vec<AddedEffect> = Vec::new();
    let mut trials = Vec::new();
    let mut initial_tests = Vec::new();
    let mut last_tests;
    let mut round = 0;
    loop {
        let tests = study
            .tests(&cfg, &current.sims, round, &mut notes)
            .map_err(model_err)?;
        if round == 0 {
            initial_tests = tests.clone();
        }
        last_tests = tests.clone();
        let mut sig: Vec<Effect> = Vec::new();
        for e in tests.iter().filter(|e| e.significant) {
            // a gap concentrated around a mode in that mode's own channel is a case for both
            // structural explanations, whatever statistic shows it
            let own_mode = e.band.strip_prefix("mode-").is_some_and(|d| d == e.channel);
            let named = e.effect.map(|name| {
                EFFECTS
                    .iter()
                    .copied()
                    .find(|x| x.name() == name)
                    .expect("library name")
            });
            let structural = if own_mode {
                vec![Effect::StructuralDamping, Effect::StructuralFrequency]
            } else {
                vec![]
            };
            for eff in named.into_iter().chain(structural) {
                if !sig.contains(&eff)
                    && eff.is_candidate(&cfg)
                    && !added
                        .iter()
                        .any(|a| a.effect == eff && eff.switch().is_some())
                {
                    sig.push(eff);
                }
            }
        }
        if tests.iter().any(|t| t.significant) {
            // a significant gap: every switch effect the model lacks is worth one
            // simulation on the held-out blocks (its signature may be weaker than the
            // structural ones it also produces, e.g. a damping change with the angle)
            for eff in EFFECTS
                .iter()
                .copied()
                .filter(|e| e.switch().is_some() && e.is_candidate(&cfg))
            {
                if !sig.contains(&eff) {
                    sig.push(eff);
                }
            }
        }
        if sig.is_empty() || round >= EFFECTS.len() {
            break;
        }
        let n = current.n_eff_held;
        let base_crit = study.criterion(&current, n, 0);
        let mut best: Option<(f64, Effect, Config, Assessed, Vec<Parameter>)> = None;
        for eff in sig {
            let params = eff.parameters(&cfg);
            let (new_cfg, fitted) = if params.is_empty() {
                (eff.apply(&cfg, &[]), Vec::new())
            } else {
                let start_values: Vec<f64> = params.iter().map(|p| p.1).collect();
                let c0 = cfg.clone();
                let make = move |v: &[f64]| eff.try_apply(&c0, v).ok();
                let f = fit(
                    &make,
                    &start_values,
                    records,
                    &study.blocks,
                    current.n_eff_train,
                )?;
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
                (eff.apply(&cfg, &f.values), ps)
            };
            let Ok(a) = study.assess(&new_cfg) else {
                notes.push(format!(
                    "round {round}: `{}` makes the model diverge; skipped",
                    eff.name()
                ));
                continue;
            };
            let d = study.criterion(&a, n, param_count(eff, &cfg)) - base_crit;
            trials.push(Trial {
                round,
                name: eff.name(),
                parameters: fitted.clone(),
                held_out_gap_percent: a.gap.overall_gap_percent,
                delta_criterion: d,
            });
            if d < 0.0 && best.as_ref().is_none_or(|b| d < b.0) {
                best = Some((d, eff, new_cfg, a, fitted));
            }
        }
        let Some((d, eff, new_cfg, a, fitted)) = best else {
            break;
        };
        added.retain(|x| x.effect != eff); // a refit of the same structural effect replaces it
        added.push(AddedEffect {
            name: eff.name(),
            kind: if eff.is_aerodynamic() {
                "aerodynamic"
            } else {
                "structural"
            },
            switch: eff.switch().map(|(k, v)| format!("{k}={v}")),
            evidence: tests
                .iter()
                .filter(|t| {
                    t.effect == Some(eff.name())
                        || (t.significant
                            && t.effect.is_none()
                            && (eff.is_aerodynamic()
                                || t.band.strip_prefix("mode-").is_some_and(|d| d == t.channel)))
                })
                .cloned()
                .collect(),
            parameters: fitted,
            gap_before: current.gap.clone(),
            gap_after: a.gap.clone(),
            delta_criterion: d,
            effect: eff,
        });
        cfg = new_cfg;
        current = a;
        round += 1;
    }
    // final pass: drop any effect whose removal does not worsen the held-out criterion
    let mut dropped = Vec::new();
    if added.len() > 1 {
        let mut i = 0;
        while i < added.len() {
            let eff = added[i].effect;
            let without = eff.revert(&cfg, base);
            let n = current.n_eff_held;
            if let Ok(a) = study.assess(&without) {
                let keep = study.criterion(&current, n, param_count(eff, base));
                let drop = study.criterion(&a, n, 0);
                if drop <= keep {
                    dropped.push(eff.name());
                    added.remove(i);
                    cfg = without;
                    current = a;
                    last_tests = study
                        .tests(&cfg, &current.sims, round + 1, &mut notes)
                        .map_err(model_err)?;
                    continue;
                }
            }
            i += 1;
        }
    }
    let unexplained: Vec<Evidence> = last_tests.into_iter().filter(|t| t.significant).collect();
    let verdict = if !unexplained.is_empty() {
        Verdict::Unexplained
    } else if added.is_empty() {
        Verdict::NoMissingEffect
    } else {
        Verdict::EffectsFound
    };
    if verdict == Verdict::Unexplained && !added.is_empty() {
        // an effect that leaves a significant signature in the bands it was added for
        // did not explain its gap: do not name it
        let bands_left: Vec<(String, String, String)> = unexplained
            .iter()
            .map(|e| (e.record.clone(), e.channel.clone(), e.band.clone()))
            .collect();
        let mut i = 0;
        while i < added.len() {
            let a = &added[i];
            if a.evidence.iter().any(|e| {
                bands_left.contains(&(e.record.clone(), e.channel.clone(), e.band.clone()))
            }) {
                notes.push(format!(
                    "`{}` was added but left a significant gap in the band it was added for: it did not explain that gap, so it is not named and is taken out of the model",
                    a.name
                ));
                dropped.push(a.name);
                cfg = a.effect.revert(&cfg, base);
                added.remove(i);
                current = study.assess(&cfg).map_err(model_err)?;
            } else {
                i += 1;
            }
        }
    }
    let records_info = records
        .iter()
        .zip(&study.blocks)
        .map(|(r, b)| RecordInfo {
            origin: r.origin.clone(),
            samples: r.len(),
            sample_interval_s: r.dt,
            duration_s: r.duration(),
            mean_speed_m_per_s: r.mean_speed(),
            channels: r.channels.iter().map(|c| c.0.clone()).collect(),
            training_block_s: [b.train.start as f64 * r.dt, b.train.end as f64 * r.dt],
            held_out_block_s: [b.held.start as f64 * r.dt, (b.held.end - 1) as f64 * r.dt],
        })
        .collect();
    Ok(Report {
        verdict,
        records: records_info,
        gap_before,
        gap_after: current.gap.clone(),
        missing_effects: added,
        unexplained_evidence: unexplained,
        initial_tests,
        trials,
        dropped,
        notes,
        options: OptionsInfo {
            surrogates: opts.surrogates,
            family_alpha: opts.alpha,
            criterion: "N_eff·ln(G²) + k·ln(N_eff) on the held-out blocks (G² mean squared normalised residual, k fitted parameters, a switch counts 1)",
        },
        base_config: base.clone(),
        config: cfg,
        sims_before,
        sims_after: current.sims,
        blocks: study.blocks,
        bands: study.bands,
    })
}
