//! Signature statistics of the residual r = y − ŷ on the training block, and their
//! significance from phase-randomised surrogates of r.
//!
//! Each statistic is a number computed from the residual spectrum R (and the simulated
//! response spectrum Ŷ, slow angle, …). Under the null "the residual is noise unrelated to
//! the model's signals", a surrogate with r's amplitude spectrum and random phases is as
//! likely as r itself (Theiler et al., Physica D 58, 1992). The p-value is the two-sided
//! normal tail of z = (T − mean_s)/sd_s over the surrogate ensemble (the statistics are
//! sums over many bins, so their null is close to normal; the count of surrogates at least
//! as extreme is reported too). A test is significant at the family level `alpha` with
//! Bonferroni's correction over every test computed in the same round.
//!
//! Mode bands (per channel, band around each in-wind mode f_m, weights s = ±1 below/above
//! the simulated peak): with P_k = Ŷ_k* R_k,
//! - in-phase symmetric  Σ Re P / Σ|Ŷ|²: amplitude error at the mode → `structural-damping`
//!   (a damping error scales the resonant amplitude: the response's quadrature to the force);
//! - spectral centroid of |Ŷ + R|² minus that of |Ŷ|² [Hz]: the peak moved →
//!   `structural-frequency` (a sensor lag leaves the spectrum, hence this, unchanged);
//! - quadrature symmetric / antisymmetric Σ Im P, Σ s Im P: phase errors (a sensor lag gives
//!   the symmetric one) — generic, outside the library.
//!
//! Low band: in-phase and quadrature projections on Ŷ (generic), and the correlation of r
//! with (α − α0)² → `static-coefficient-nonlinearity`.
//!
//! Envelope: correlation of the measured-minus-simulated envelope of the high band with the
//! slow angle → `aoa-dependent-unsteady-forces`.
//!
//! Switch effects without a closed-form signature (`b1-rate-correction`,
//! `unsteady-self-excited-forces`, `aerodynamic-admittance`): the score statistic, the
//! correlation of r with the change g the switch makes to the simulated response.

use super::blocks::Band;
use super::spectral::{phase_randomised, Spectrum};
use super::Effect;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rustfft::{num_complex::Complex, FftPlanner};
use serde::Serialize;
use std::ops::Range;

/// One measured channel of one record on the training block.
#[derive(Debug, Clone)]
pub struct ChannelData {
    pub record: usize,
    pub record_name: String,
    pub channel: String,
    /// Residual spectrum R.
    pub r: Spectrum,
    /// Simulated response spectrum Ŷ.
    pub y: Spectrum,
    /// Time of the first training sample [s].
    pub t0: f64,
}

/// Per record: bands, (α − α0)² and slow-angle spectra, switch sensitivities per channel.
#[derive(Debug, Clone)]
pub struct RecordSignals {
    pub bands: Vec<Band>,
    pub alpha_dev_sq: Spectrum,
    pub slow_angle: Spectrum,
    /// Bins of spectral lines of the wind (harmonic gusts): deterministic forcing, left out
    /// of the resonance statistics, which read the broadband resonant response.
    pub lines: Vec<bool>,
}

/// Bins where the power of `u` or `w` exceeds `LINE_FACTOR` times its median over ±20 bins,
/// widened by ±2 bins (Hann-free DFT leakage of a line that falls between bins).
pub fn line_bins(u: &Spectrum, w: &Spectrum) -> Vec<bool> {
    const LINE_FACTOR: f64 = 30.0;
    let n = u.len();
    let half = n.div_ceil(2);
    let mut line = vec![false; n];
    for s in [u, w] {
        let p: Vec<f64> = s.bins[..half].iter().map(|c| c.norm_sqr()).collect();
        for k in 1..half {
            let (a, b) = (k.saturating_sub(20).max(1), (k + 21).min(half));
            let mut local: Vec<f64> = p[a..b].to_vec();
            local.sort_by(f64::total_cmp);
            if p[k] > LINE_FACTOR * local[local.len() / 2] {
                line[k.saturating_sub(2)..(k + 3).min(half)]
                    .iter_mut()
                    .for_each(|l| *l = true);
            }
        }
    }
    line
}

/// (effect, statistic, meaning, bins, norm, weights) of a projection statistic.
type ProjectionDef<'a> = (
    Option<Effect>,
    &'static str,
    &'static str,
    &'a Vec<usize>,
    f64,
    Vec<Complex<f64>>,
);

#[derive(Debug, Clone)]
enum Part {
    /// Σ_k Re(conj(w_k) R_k) / norm over `bins` of channel `ch`.
    Projection {
        ch: usize,
        bins: Vec<usize>,
        w: Vec<Complex<f64>>,
        norm: f64,
    },
    /// Spectral centroid of |Ŷ + R|² over `bins` (at frequencies `f` [Hz]) minus `sim`.
    Centroid {
        ch: usize,
        bins: Vec<usize>,
        f: Vec<f64>,
        sim: f64,
    },
    /// Correlation over the low bins of (|analytic(Ŷ + R) in hf| − env_sim) with the slow angle.
    Envelope {
        ch: usize,
        hf: Range<usize>,
        lf: Range<usize>,
        env_sim: Vec<f64>,
        slow: Vec<Complex<f64>>,
        slow_norm: f64,
    },
}

/// A statistic and what it stands for.
#[derive(Debug, Clone)]
pub struct Test {
    pub effect: Option<Effect>,
    pub statistic: &'static str,
    pub meaning: &'static str,
    pub unit: &'static str,
    pub ch: usize,
    pub band: Band,
    parts: Vec<Part>,
}

/// A computed statistic with its significance, where it sits in time and frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evidence {
    /// Effect the statistic is the signature of (None: generic, outside the library).
    pub effect: Option<&'static str>,
    pub statistic: &'static str,
    pub meaning: &'static str,
    pub record: String,
    pub channel: String,
    pub band: String,
    pub f_lo_hz: f64,
    pub f_hi_hz: f64,
    pub value: f64,
    pub value_unit: &'static str,
    /// (T − surrogate mean) / surrogate standard deviation [-].
    pub z: f64,
    pub p_value: f64,
    pub surrogates: usize,
    /// Surrogates at least as far from the surrogate mean as T.
    pub surrogates_as_extreme: usize,
    /// Per-test level after Bonferroni's correction [-].
    pub alpha_per_test: f64,
    pub significant: bool,
    /// Training-block window \[s\] holding the most band-limited residual energy, and the
    /// fraction of that energy in it (10 equal windows: 0.1 = spread evenly).
    pub gap_window_s: [f64; 2],
    pub gap_energy_fraction_in_window: f64,
}

/// All tests for the channels `data`, with `signals` per record and `sensitivities`
/// (effect, per-channel spectrum of the change in simulated response the switch makes).
pub fn build_tests(
    data: &[ChannelData],
    signals: &[RecordSignals],
    candidates: &[Effect],
    sensitivities: &[(Effect, Vec<Spectrum>)],
) -> Vec<Test> {
    let mut tests = Vec::new();
    let dof_channel = ["y", "z", "theta"];
    for (ch, d) in data.iter().enumerate() {
        let sig = &signals[d.record];
        for band in &sig.bands {
            let bins = d.y.band(band.f_lo_hz, band.f_hi_hz);
            if bins.is_empty() {
                continue;
            }
            let power: f64 = bins
                .clone()
                .map(|k| d.y.bins[k].norm_sqr())
                .sum::<f64>()
                .max(f64::MIN_POSITIVE);
            let y = |k: usize| d.y.bins[k];
            match band.dof {
                Some(dof) => {
                    let own = d.channel == dof_channel[dof];
                    let i = Complex::new(0.0, 1.0);
                    // resonance statistics on the broadband part, about the smoothed peak
                    let broad: Vec<usize> = bins.clone().filter(|k| !sig.lines[*k]).collect();
                    if broad.len() < 3 {
                        continue;
                    }
                    let smooth = |k: usize| {
                        let h = (broad.len() / 20).max(1);
                        let pos = broad.iter().position(|x| *x == k).expect("in band");
                        let sl = &broad[pos.saturating_sub(h)..(pos + h + 1).min(broad.len())];
                        sl.iter().map(|j| y(*j).norm_sqr()).sum::<f64>() / sl.len() as f64
                    };
                    let peak = *broad
                        .iter()
                        .max_by(|a, b| smooth(**a).total_cmp(&smooth(**b)))
                        .expect("non-empty");
                    let sgn = |k: usize| {
                        if k < peak {
                            -1.0
                        } else if k > peak {
                            1.0
                        } else {
                            0.0
                        }
                    };
                    let broad_power: f64 = broad
                        .iter()
                        .map(|k| y(*k).norm_sqr())
                        .sum::<f64>()
                        .max(f64::MIN_POSITIVE);
                    let all: Vec<usize> = bins.clone().collect();
                    let defs: [ProjectionDef; 3] = [
                        (
                            own.then_some(Effect::StructuralDamping),
                            "in-phase-amplitude-error",
                            "Σ Re(Ŷ*R)/Σ|Ŷ|² over the broadband part of the mode band: relative error of the resonant amplitude (in phase with the response, i.e. in quadrature with the force)",
                            &broad,
                            broad_power,
                            broad.iter().map(|k| y(*k)).collect(),
                        ),
                        (None, "phase-error", "Σ Im(Ŷ*R)/Σ|Ŷ|² over the mode band: the measured response leads or lags the simulated one", &all, power, all.iter().map(|k| i * y(*k)).collect()),
                        (
                            None,
                            "antisymmetric-phase-error",
                            "Σ s·Im(Ŷ*R)/Σ|Ŷ|²: phase error of opposite sign on the two sides of the resonance peak",
                            &broad,
                            broad_power,
                            broad.iter().map(|k| i * y(*k) * sgn(*k)).collect(),
                        ),
                    ];
                    for (effect, statistic, meaning, b, norm, w) in defs {
                        tests.push(Test {
                            effect,
                            statistic,
                            meaning,
                            unit: "-",
                            ch,
                            band: band.clone(),
                            parts: vec![Part::Projection {
                                ch,
                                bins: b.clone(),
                                w,
                                norm,
                            }],
                        });
                    }
                    let f: Vec<f64> = broad.iter().map(|k| d.y.freq(*k)).collect();
                    let centroid = f
                        .iter()
                        .zip(&broad)
                        .map(|(f, k)| f * y(*k).norm_sqr())
                        .sum::<f64>()
                        / broad_power;
                    tests.push(Test {
                        effect: own.then_some(Effect::StructuralFrequency),
                        statistic: "peak-shift",
                        meaning: "spectral centroid of the measured minus that of the simulated response over the broadband part of the mode band: the resonance peak moved",
                        unit: "Hz",
                        ch,
                        band: band.clone(),
                        parts: vec![Part::Centroid { ch, bins: broad.clone(), f, sim: centroid }],
                    });
                }
                None => {
                    let i = Complex::new(0.0, 1.0);
                    for (statistic, meaning, w) in [
                        (
                            "low-band-gain-error",
                            "Σ Re(Ŷ*R)/Σ|Ŷ|² over the low band: quasi-static gain error",
                            bins.clone().map(y).collect::<Vec<_>>(),
                        ),
                        (
                            "low-band-phase-error",
                            "Σ Im(Ŷ*R)/Σ|Ŷ|² over the low band",
                            bins.clone().map(|k| i * y(k)).collect(),
                        ),
                    ] {
                        tests.push(Test {
                            effect: None,
                            statistic,
                            meaning,
                            unit: "-",
                            ch,
                            band: band.clone(),
                            parts: vec![Part::Projection {
                                ch,
                                bins: bins.clone().collect(),
                                w,
                                norm: power,
                            }],
                        });
                    }
                    if candidates.contains(&Effect::StaticCoefficientNonlinearity) {
                        let q = &sig.alpha_dev_sq;
                        let qn: f64 = bins
                            .clone()
                            .map(|k| q.bins[k].norm_sqr())
                            .sum::<f64>()
                            .sqrt();
                        let rn: f64 = bins
                            .clone()
                            .map(|k| d.r.bins[k].norm_sqr())
                            .sum::<f64>()
                            .sqrt();
                        if qn > 0.0 && rn > 0.0 {
                            tests.push(Test {
                                effect: Some(Effect::StaticCoefficientNonlinearity),
                                statistic: "curvature-correlation",
                                meaning: "correlation over the low band of the residual with (α − α0)², α0 the static angle: the force error of a curved C(α) replaced by its tangent",
                                unit: "-",
                                ch,
                                band: band.clone(),
                                parts: vec![Part::Projection { ch, bins: bins.clone().collect(), w: bins.clone().map(|k| q.bins[k]).collect(), norm: qn * rn }],
                            });
                        }
                    }
                }
            }
        }
        if candidates.contains(&Effect::AoaDependentUnsteadyForces) {
            let low = &sig.bands[0];
            let f_top = sig.bands.iter().map(|b| b.f_hi_hz).fold(0.0, f64::max);
            let hf = d.y.band(low.f_hi_hz, 1.5 * f_top);
            let lf = d.y.band(0.0, low.f_hi_hz);
            let slow: Vec<Complex<f64>> = lf.clone().map(|k| sig.slow_angle.bins[k]).collect();
            let slow_norm = slow.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
            if !hf.is_empty() && !lf.is_empty() && slow_norm > 0.0 {
                let env_sim = analytic_envelope(&d.y, hf.clone());
                tests.push(Test {
                    effect: Some(Effect::AoaDependentUnsteadyForces),
                    statistic: "envelope-slow-angle-correlation",
                    meaning: "correlation of (measured − simulated) envelope of the high band with the slow angle: high-frequency response modulated by the low-frequency angle",
                    unit: "-",
                    ch,
                    band: Band { name: "high-band-envelope".into(), f_lo_hz: low.f_hi_hz, f_hi_hz: 1.5 * f_top, mode_frequency_hz: None, dof: None },
                    parts: vec![Part::Envelope { ch, hf, lf, env_sim, slow, slow_norm }],
                });
            }
        }
    }
    // score tests of the switches without a closed-form signature: one statistic over all channels
    for (effect, g) in sensitivities {
        let gn: f64 = g
            .iter()
            .map(|s| s.bins.iter().map(|c| c.norm_sqr()).sum::<f64>())
            .sum::<f64>()
            .sqrt();
        let rn: f64 = data
            .iter()
            .map(|d| d.r.bins.iter().map(|c| c.norm_sqr()).sum::<f64>())
            .sum::<f64>()
            .sqrt();
        if !(gn > 0.0 && rn > 0.0) {
            continue;
        }
        let parts = g
            .iter()
            .enumerate()
            .map(|(ch, s)| Part::Projection {
                ch,
                bins: (1..s.len().div_ceil(2)).collect(),
                w: s.bins[1..s.len().div_ceil(2)].to_vec(),
                norm: gn * rn,
            })
            .collect();
        tests.push(Test {
            effect: Some(*effect),
            statistic: "score",
            meaning: "correlation of the residual with the change the switch makes to the simulated response (score test)",
            unit: "-",
            ch: 0,
            band: Band { name: "all".into(), f_lo_hz: 0.0, f_hi_hz: 0.5 / data[0].r.dt, mode_frequency_hz: None, dof: None },
            parts,
        });
    }
    tests
}

fn analytic_envelope(s: &Spectrum, hf: Range<usize>) -> Vec<f64> {
    s.synthesize(hf, true).iter().map(|c| c.norm()).collect()
}

fn evaluate(parts: &[Part], r: &[Spectrum], y: &[&Spectrum]) -> f64 {
    parts
        .iter()
        .map(|p| match p {
            Part::Projection { ch, bins, w, norm } => {
                bins.iter()
                    .zip(w)
                    .map(|(&k, wk)| (wk.conj() * r[*ch].bins[k]).re)
                    .sum::<f64>()
                    / norm
            }
            Part::Centroid { ch, bins, f, sim } => {
                let (mut num, mut den) = (0.0, 0.0);
                for (k, fk) in bins.iter().zip(f) {
                    let p = (y[*ch].bins[*k] + r[*ch].bins[*k]).norm_sqr();
                    num += fk * p;
                    den += p;
                }
                num / den - sim
            }
            Part::Envelope {
                ch,
                hf,
                lf,
                env_sim,
                slow,
                slow_norm,
            } => {
                let total = Spectrum {
                    bins: y[*ch]
                        .bins
                        .iter()
                        .zip(&r[*ch].bins)
                        .map(|(a, b)| a + b)
                        .collect(),
                    dt: r[*ch].dt,
                };
                let env = analytic_envelope(&total, hf.clone());
                let mut d: Vec<Complex<f64>> = env
                    .iter()
                    .zip(env_sim)
                    .map(|(a, b)| Complex::new(a - b, 0.0))
                    .collect();
                FftPlanner::new().plan_fft_forward(d.len()).process(&mut d);
                let dn = lf.clone().map(|k| d[k].norm_sqr()).sum::<f64>().sqrt();
                if dn == 0.0 {
                    return 0.0;
                }
                lf.clone()
                    .zip(slow)
                    .map(|(k, s)| (s.conj() * d[k]).re)
                    .sum::<f64>()
                    / (dn * slow_norm)
            }
        })
        .sum()
}

/// Two-sided normal tail probability of |z|.
pub fn two_sided_p(z: f64) -> f64 {
    erfc(z.abs() / std::f64::consts::SQRT_2)
}

/// Complementary error function (Numerical Recipes' erfcc, |relative error| < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398
                                    + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Evaluate every test on the residuals and on `n_surrogates` phase-randomised surrogates
/// (seeded), with Bonferroni's correction at family level `alpha`.
pub fn significance(
    tests: &[Test],
    data: &[ChannelData],
    n_surrogates: usize,
    alpha: f64,
    seed: u64,
) -> Vec<Evidence> {
    let r: Vec<Spectrum> = data.iter().map(|d| d.r.clone()).collect();
    let y: Vec<&Spectrum> = data.iter().map(|d| &d.y).collect();
    let observed: Vec<f64> = tests.iter().map(|t| evaluate(&t.parts, &r, &y)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut samples = vec![Vec::with_capacity(n_surrogates); tests.len()];
    for _ in 0..n_surrogates {
        let rs: Vec<Spectrum> = data
            .iter()
            .map(|d| phase_randomised(&d.r, &mut rng))
            .collect();
        for (t, s) in tests.iter().zip(samples.iter_mut()) {
            s.push(evaluate(&t.parts, &rs, &y));
        }
    }
    let alpha_per_test = alpha / tests.len().max(1) as f64;
    tests
        .iter()
        .zip(observed)
        .zip(samples)
        .map(|((t, value), s)| {
            let m = s.iter().sum::<f64>() / s.len().max(1) as f64;
            let sd = (s.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (s.len().max(2) - 1) as f64)
                .sqrt();
            let z = if sd > 0.0 { (value - m) / sd } else { 0.0 };
            let extreme = s
                .iter()
                .filter(|v| (*v - m).abs() >= (value - m).abs())
                .count();
            let p = two_sided_p(z);
            let d = &data[t.ch];
            let (window, fraction) = gap_window(&d.r, &t.band, d.t0);
            Evidence {
                effect: t.effect.map(Effect::name),
                statistic: t.statistic,
                meaning: t.meaning,
                record: d.record_name.clone(),
                channel: if t.statistic == "score" {
                    "all".into()
                } else {
                    d.channel.clone()
                },
                band: t.band.name.clone(),
                f_lo_hz: t.band.f_lo_hz,
                f_hi_hz: t.band.f_hi_hz,
                value,
                value_unit: t.unit,
                z,
                p_value: p,
                surrogates: n_surrogates,
                surrogates_as_extreme: extreme,
                alpha_per_test,
                significant: p < alpha_per_test,
                gap_window_s: window,
                gap_energy_fraction_in_window: fraction,
            }
        })
        .collect()
}

/// The tenth of the block with the most residual energy in `band`.
fn gap_window(r: &Spectrum, band: &Band, t0: f64) -> ([f64; 2], f64) {
    let bins = r.band(band.f_lo_hz, band.f_hi_hz);
    let x: Vec<f64> = r.synthesize(bins, false).iter().map(|c| c.re).collect();
    let n = x.len();
    let w = (n / 10).max(1);
    let energy: Vec<f64> = x.chunks(w).map(|c| c.iter().map(|v| v * v).sum()).collect();
    let total: f64 = energy.iter().sum();
    let (i, e) = energy
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, e)| (i, *e))
        .unwrap_or((0, 0.0));
    let t = |k: usize| t0 + (k * w) as f64 * r.dt;
    (
        [t(i), t((i + 1).min(energy.len()))],
        if total > 0.0 { e / total } else { 0.0 },
    )
}
