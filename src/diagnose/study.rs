//! The records under study and one model's state against them: the held-out gap, the
//! mean squared normalised residual G², the effective sample counts; the spectra the
//! evidence is computed from.

use super::blocks::{channel_gap, overall, Band, Blocks, Gap};
use super::error::SimulationFailure;
use super::fit::{simulate, simulate_all, Simulated};
use super::report::Divergence;
use super::signature::{line_bins, ChannelData, RecordSignals};
use super::spectral::Spectrum;
use super::validate::validate;
use super::workflow::Options;
use super::{DiagnoseError, Effect, MeasuredRecord, EFFECTS};
use crate::config::Config;
use crate::simulation::SimError;

/// State of one model against the records.
pub(super) struct Assessed {
    pub sims: Vec<Simulated>,
    pub gap: Gap,
    /// Mean normalised squared held-out residual G² [-].
    pub g2: f64,
    /// Effective independent held-out samples.
    pub n_eff_held: f64,
    /// Effective independent training samples.
    pub n_eff_train: f64,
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

pub(super) fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// The validated records with their blocks and bands, and the workflow's options.
pub(super) struct Study<'a> {
    pub recs: Vec<MeasuredRecord>,
    pub blocks: Vec<Blocks>,
    pub bands: Vec<Vec<Band>>,
    pub opts: &'a Options,
}

impl<'a> Study<'a> {
    /// Step: the records checked against `base`, the channels the statistics cannot use
    /// left out (a note each, and per record the list for the report).
    pub fn new(
        base: &Config,
        records: &[MeasuredRecord],
        opts: &'a Options,
        notes: &mut Vec<String>,
    ) -> Result<(Self, Vec<Vec<String>>), DiagnoseError> {
        let v = validate(base, records, opts, notes)?;
        let study = Study {
            recs: v.records,
            blocks: v.blocks,
            bands: v.bands,
            opts,
        };
        Ok((study, v.left_out))
    }

    /// The given model's state; its failure is an error of the workflow.
    pub fn assess_given(&self, base: &Config) -> Result<Assessed, DiagnoseError> {
        self.assess(base)
            .map_err(|e| DiagnoseError::Model(format!("the given model: {e}")))
    }

    pub fn assess(&self, cfg: &Config) -> Result<Assessed, SimulationFailure> {
        Ok(self.assess_sims(simulate_all(cfg, &self.recs, &|r| r.len())?))
    }

    /// The baseline when the given model diverges: ŷ = the measured mean of each block
    /// (training mean up to the held-out block, held-out mean on it), so that G² = 1, the
    /// record's own variance, and a candidate's closed excess and Δcriterion are defined.
    /// Angles are zero (no evidence is computed against it).
    pub fn baseline(&self) -> Assessed {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let sims = self
            .recs
            .iter()
            .zip(&self.blocks)
            .map(|(rec, b)| Simulated {
                channels: rec
                    .channels
                    .iter()
                    .map(|(_, y)| {
                        let (t, h) = (mean(&y[b.train.clone()]), mean(&y[b.held.clone()]));
                        (0..y.len())
                            .map(|k| if k < b.held.start { t } else { h })
                            .collect()
                    })
                    .collect(),
                alpha: vec![0.0; rec.len()],
                slow_angle: vec![0.0; rec.len()],
                static_angle: 0.0,
            })
            .collect();
        self.assess_sims(sims)
    }

    /// Where `cfg` diverges, record by record (empty when it runs through every record).
    pub fn divergences(&self, cfg: &Config) -> Result<Vec<Divergence>, SimulationFailure> {
        let mut out = Vec::new();
        for rec in &self.recs {
            match simulate(cfg, rec, rec.len()) {
                Ok(_) => {}
                Err(SimulationFailure::Diverged(SimError::Diverged { time, reason })) => {
                    out.push(Divergence {
                        record: rec.origin.clone(),
                        time_s: time,
                        reason,
                    })
                }
                Err(e) => return Err(e),
            }
        }
        Ok(out)
    }

    fn assess_sims(&self, sims: Vec<Simulated>) -> Assessed {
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
        Assessed {
            sims,
            gap,
            g2,
            n_eff_held: nh,
            n_eff_train: nt,
        }
    }

    pub fn criterion(&self, a: &Assessed, n: f64, k: usize) -> f64 {
        n * a.g2.max(1e-300).ln() + k as f64 * n.ln()
    }

    pub fn channel_data(&self, sims: &[Simulated]) -> (Vec<ChannelData>, Vec<RecordSignals>) {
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
    pub fn switch_sensitivities(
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
