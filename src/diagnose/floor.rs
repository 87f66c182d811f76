//! The noise floor: the part of the held-out gap that sensor noise explains.
//!
//! Method (per channel, on the held-out residual r = y − ŷ of the given model, both
//! Hann-windowed so that the leakage of strong response lines does not mask the noise):
//! bins where the model has no response — the simulated power, max-filtered over ±3 bins,
//! is below a tenth of the local median residual power — hold noise only. Their powers are
//! grouped in log-spaced frequency groups (ratio 1.15, ≥ 16 bins each); each group's
//! median / ln 2 is its mean power (noise periodograms are χ²₂; the median rejects lines an
//! unmodelled effect may put there). A sampled first-order sensor noise (AR(1), density
//! with its aliases, [`NoiseModel`]) is fitted to the groups in log power over a grid of
//! poles; a group more than 3 standard deviations above the fit holds another source's
//! power and is capped, and the fitted density may nowhere exceed the residual's own
//! density (the residual is the noise plus independent parts), nor its part incoherent
//! with the measured wind (which a wind-driven model error does not inflate); this ties
//! the level below the response-free band when turbulence fills the band below the noise
//! corner. The floor
//! is 100·σ_n/σ_y [%] (σ_y the measured deviation over the block), the gap a noise-only
//! residual gives. The wind between samples is not measured either: its part is the change
//! of the simulated response when the wind samples are shifted by the linear-interpolation
//! error −(x₊ − 2x + x₋)/8; the two parts add in quadrature. Other unmeasured inputs that
//! excite the model's own response bands are not in the floor (they cannot be told from a
//! model error there).

use super::spectral::Spectrum;
use serde::Serialize;

/// Fitted sensor-noise density of one channel: a first-order (low-pass) noise sampled at
/// interval Δt, i.e. an AR(1) sequence of pole a = e^(−2π f_c Δt), whose one-sided density
/// including its aliases is D(f) = 2Δt σ²(1 − a²)/(1 − 2a cos 2πfΔt + a²) [unit²/Hz]
/// (white when a = 0). The continuous first-order density D₀/(1 + (f/f_c)²) lacks the
/// aliases: fitted near the Nyquist frequency it reads the corner high and σ low.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NoiseModel {
    /// Noise variance σ² = ∫₀^{f_N} D df \[unit²\].
    pub variance: f64,
    /// AR(1) pole a [-] (0: white).
    pub pole: f64,
    /// Sample interval Δt \[s\].
    pub dt: f64,
    /// Standard error of ln σ² [-]: the least-squares error of the level (the groups'
    /// χ²₂ scatter) and the spread of ln σ² over the poles whose loss is within 1 of the
    /// best (profile likelihood, one standard deviation), in quadrature, scaled by the
    /// Birge ratio √(loss/dof) when the groups scatter more than χ² statistics allow (a
    /// corner the response-free band cannot fix shows up here as a wide spread).
    pub ln_variance_sd: f64,
}

impl NoiseModel {
    /// Shape 1/(1 − 2a cos 2πfΔt + a²) of the density at `f` [Hz], up to its level.
    fn shape(pole: f64, f: f64, dt: f64) -> f64 {
        1.0 / (1.0 - 2.0 * pole * (std::f64::consts::TAU * f * dt).cos() + pole * pole)
    }

    /// One-sided density at `f` [unit²/Hz].
    pub fn density(&self, f: f64) -> f64 {
        let a = self.pole;
        2.0 * self.dt * self.variance * (1.0 - a * a) * Self::shape(a, f, self.dt)
    }

    /// Expected |X_k|² of the DFT of n samples at frequency f (E|X_k|² = n·D/(2Δt)).
    pub fn bin_power(&self, f: f64, n: usize) -> f64 {
        n as f64 * self.density(f) / (2.0 * self.dt)
    }

    /// Corner frequency f_c = −ln a/(2πΔt) of the first-order noise \[Hz\] (None: white).
    pub fn corner_hz(&self) -> Option<f64> {
        (self.pole > 0.0).then(|| -self.pole.ln() / (std::f64::consts::TAU * self.dt))
    }
}

/// Floor of one channel of one record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelFloor {
    pub record: String,
    pub channel: String,
    /// Floor of the channel: the sensor-noise and inter-sample-input parts in quadrature [%].
    pub floor_percent: f64,
    /// Gap a noise-only residual gives, 100·σ_n/σ_y [%].
    pub sensor_noise_percent: f64,
    /// Gap the unmeasured wind between samples can make, 100·‖ŷ(shifted wind) − ŷ‖/σ_y [%].
    pub inter_sample_input_percent: f64,
    /// Sensor-noise standard deviation σ_n [channel unit].
    pub noise_std: f64,
    /// Standard error of σ_n from the fit, σ_n·sd(ln σ²)/2 [channel unit].
    pub noise_std_error: f64,
    pub noise: Option<NoiseModel>,
    /// Share of the positive-frequency bins free of model response [-].
    pub free_bin_fraction: f64,
}

/// The noise floor of a study.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NoiseFloor {
    /// RMS over channels of the channel floors [%] (as the overall gap).
    pub overall_percent: f64,
    /// Standard error of the overall floor's square F² from the channels' fits, relative
    /// to F² [-].
    pub relative_error_of_square: f64,
    pub method: &'static str,
    /// A gap is within the floor when G² ≤ F²·(this factor): three standard deviations of
    /// G² − F², the difference of two mean squares of N_eff independent samples (each of
    /// relative sd √(2/N_eff)) plus the floor's own fit error, 1 + 3√(4/N_eff + e²) with e
    /// [`NoiseFloor::relative_error_of_square`], at the given model's N_eff [-].
    pub tolerance_factor: f64,
    /// Effective independent held-out samples of the model it was estimated against [-].
    pub n_eff: f64,
    /// The model whose held-out residual it was estimated from: the given model, or the
    /// best one of a round (a model error inflates the residual the floor is bounded by).
    pub estimated_against: String,
    pub channels: Vec<ChannelFloor>,
}

/// `estimated_against` of a floor not estimated (the given model diverges).
/// Largest share of the measured variance the floor may carry for a within-floor gap to be
/// called no missing effect [-]: 1/2, where the noise's power equals the response's
/// (F = 70.7 %).
pub const MAX_NOISE_SHARE: f64 = 0.5;

const NOT_ESTIMATED: &str = "none (the given model diverges)";

pub const METHOD: &str = "sensor noise: sampled first-order (AR(1)) density with its aliases fitted to the Hann-windowed held-out residual spectrum in the bins where the given model has no response (simulated power < 0.1 x local median residual power, +-3 bins; else the quietest tenth), group medians / ln 2 in log-spaced groups, groups > 3 sd above the fit capped, the fit bounded by the residual density at every frequency and by its part incoherent with the measured wind u, w (least-squares gains per group, x m/(m-2)), 100 sigma_noise / sigma_measured; in quadrature with the inter-sample input part: the model's response change when the wind samples are shifted by the linear-interpolation error -(x+ - 2x + x-)/8";

/// Power threshold of a response-free bin relative to the local mean residual power.
const FREE_FRACTION: f64 = 0.1;
/// Half-width of the max filter on the simulated power (leakage of a line) [bins].
const LEAK_BINS: usize = 3;
/// Half-width of the running median of the residual power [bins].
const MEDIAN_HALF: usize = 16;
/// Fewest free bins in a group.
const GROUP_MIN: usize = 16;
/// 1/share of the quietest bins used when fewer bins are response-free.
const QUIETEST_SHARE: usize = 10;
/// Ratio of the edges of a frequency group.
const GROUP_RATIO: f64 = 1.15;
/// Corners tried between the frequency resolution and the Nyquist frequency.
const CORNER_GRID: usize = 200;
/// Standard deviations above the fit beyond which a group holds another source's power.
const CAP: f64 = 3.0;
/// Refits of the level with the groups above the cap left out.
const CAP_ITERATIONS: usize = 20;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Fit the noise model to the residual `r` given the simulated response `s` and the
/// measured `inputs` (the wind u, w; same block). Returns the model and the share of
/// response-free bins, or None when fewer than three frequency groups are free of model
/// response.
pub fn noise_model(r: &[f64], s: &[f64], inputs: &[&[f64]], dt: f64) -> Option<(NoiseModel, f64)> {
    let n = r.len();
    // Hann window: the leakage of the strong response lines and of the low-frequency
    // response falls as 1/Δk⁶ instead of 1/Δk², so it does not mask the noise far from them
    let hann: Vec<f64> = (0..n)
        .map(|k| 0.5 * (1.0 - (std::f64::consts::TAU * k as f64 / n as f64).cos()))
        .collect();
    let windowed = |x: &[f64]| {
        let mean = x.iter().sum::<f64>() / n as f64;
        x.iter()
            .zip(&hann)
            .map(|(v, w)| (v - mean) * w)
            .collect::<Vec<f64>>()
    };
    let w2: f64 = hann.iter().map(|w| w * w).sum();
    let (rs, ss) = (
        Spectrum::of(&windowed(r), dt),
        Spectrum::of(&windowed(s), dt),
    );
    let half = n.div_ceil(2);
    if half < 4 * GROUP_MIN {
        return None;
    }
    let xs: Vec<Spectrum> = inputs
        .iter()
        .map(|x| Spectrum::of(&windowed(x), dt))
        .collect();
    let p: Vec<f64> = (0..half).map(|k| rs.bins[k].norm_sqr()).collect();
    let q: Vec<f64> = (0..half).map(|k| ss.bins[k].norm_sqr()).collect();
    // running median of p on every 4th bin, held in between (speed)
    let mut local = vec![0.0; half];
    let mut buf = Vec::with_capacity(2 * MEDIAN_HALF + 1);
    for c in (1..half).step_by(4) {
        buf.clear();
        buf.extend_from_slice(
            &p[c.saturating_sub(MEDIAN_HALF).max(1)..(c + MEDIAN_HALF + 1).min(half)],
        );
        let m = median(&mut buf) / std::f64::consts::LN_2;
        local[c..(c + 4).min(half)].iter_mut().for_each(|l| *l = m);
    }
    // model power (max over the leakage width) relative to the local residual power
    let ratio: Vec<f64> = (0..half)
        .map(|k| {
            let qm = q[k.saturating_sub(LEAK_BINS)..(k + LEAK_BINS + 1).min(half)]
                .iter()
                .fold(0.0f64, |m, v| m.max(*v));
            if local[k] > 0.0 {
                qm / local[k]
            } else {
                f64::INFINITY
            }
        })
        .collect();
    // where the model answers everywhere (turbulence up to the Nyquist frequency), the
    // tenth of the bins where it answers least stands in for the response-free bins
    let mut sorted: Vec<f64> = ratio[1..].to_vec();
    sorted.sort_by(f64::total_cmp);
    let threshold = FREE_FRACTION.max(sorted[sorted.len() / QUIETEST_SHARE]);
    let free: Vec<bool> = (0..half).map(|k| k > 0 && ratio[k] <= threshold).collect();
    let df = 1.0 / (n as f64 * dt);
    // (frequency, density, bins) of log-spaced groups of the bins `use_bin` accepts
    let grouped = |use_bin: &dyn Fn(usize) -> bool, bound: &dyn Fn(usize, usize) -> Option<f64>| {
        let mut groups: Vec<(f64, f64, f64)> = Vec::new();
        let mut lo = 1usize;
        while lo < half {
            let hi = (((lo as f64) * GROUP_RATIO).ceil() as usize)
                .max(lo + GROUP_MIN)
                .min(half);
            let mut vals: Vec<f64> = (lo..hi).filter(|k| use_bin(*k)).map(|k| p[k]).collect();
            if vals.len() >= GROUP_MIN {
                let mut ks: Vec<f64> = (lo..hi).filter(|k| use_bin(*k)).map(|k| k as f64).collect();
                let f = median(&mut ks) * df;
                let mean_power = median(&mut vals) / std::f64::consts::LN_2;
                let density = 2.0 * dt * mean_power / w2;
                let density = bound(lo, hi).map_or(density, |b| b.min(density));
                if density > 0.0 {
                    groups.push((f, density, vals.len() as f64));
                }
            }
            lo = hi;
        }
        groups
    };
    let groups = grouped(&|k| free[k], &|_, _| None);
    // every bin: the residual is the noise plus independent other parts, so its density
    // bounds the noise density from above at every frequency (this is what ties the level
    // below the response-free band when those bins lie above the noise corner only); so
    // does its part incoherent with the measured inputs, which a model error driven by
    // the wind (a mode off, a missing effect) does not inflate
    let bound = grouped(&|_| true, &|lo, hi| {
        incoherent_density(&rs, &xs, lo..hi, 2.0 * dt / w2)
    });
    if groups.len() < 3 {
        return None;
    }
    // for each pole on a grid of corners from the frequency resolution to the Nyquist
    // frequency (and white; the aliases let the sampled first-order shape tell a corner
    // below the response-free band), the level in log density by least squares with a
    // one-sided cap: a group more than CAP standard deviations above the fit holds power
    // from another source (unmodelled response to wind between samples or outside the
    // record, drift), which only adds power; it costs CAP² and does not pull the fit.
    // The standard deviation of ln(median/ln 2) of m exponential bins is √(2.08/m),
    // × √1.5 for the Hann window's correlated neighbours.
    let sd = |m: f64| (1.5 * 2.08 / m).sqrt();
    let ln_level_max = |pole: f64| {
        bound
            .iter()
            .map(|g| g.1.ln() - NoiseModel::shape(pole, g.0, dt).ln() + CAP * sd(g.2))
            .fold(f64::INFINITY, f64::min)
    };
    let fit = |pole: f64| {
        let ln_shape = |f: f64| NoiseModel::shape(pole, f, dt).ln();
        let z =
            |g: &(f64, f64, f64), ln_level: f64| (g.1.ln() - ln_level - ln_shape(g.0)) / sd(g.2);
        let mut keep = vec![true; groups.len()];
        let mut ln_level = 0.0;
        for _ in 0..CAP_ITERATIONS {
            let (num, den) = groups
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .fold((0.0, 0.0), |(a, b), (g, _)| {
                    (a + g.2 * (g.1.ln() - ln_shape(g.0)), b + g.2)
                });
            ln_level = (num / den).min(ln_level_max(pole));
            let next: Vec<bool> = groups.iter().map(|g| z(g, ln_level) <= CAP).collect();
            if next == keep || next.iter().filter(|k| **k).count() < 3 {
                break;
            }
            keep = next;
        }
        let loss: f64 = groups.iter().map(|g| z(g, ln_level).min(CAP).powi(2)).sum();
        // least-squares variance of the level: 1/Σ(1/sd²) over the groups kept
        let kept: Vec<&(f64, f64, f64)> = groups
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(g, _)| g)
            .collect();
        let level_var = 1.0 / kept.iter().map(|g| 1.0 / sd(g.2).powi(2)).sum::<f64>();
        let kept_loss: f64 = kept.iter().map(|g| z(g, ln_level).powi(2)).sum();
        (
            loss,
            NoiseModel {
                variance: ln_level.exp() / (2.0 * dt * (1.0 - pole * pole)),
                pole,
                dt,
                ln_variance_sd: level_var.sqrt(),
            },
            kept.len(),
            kept_loss,
        )
    };
    let (f_lo, f_hi) = (df, 0.5 / dt);
    let profile: Vec<Profiled> = std::iter::once(fit(0.0))
        .chain((0..=CORNER_GRID).map(|i| {
            let fc = f_lo * (f_hi / f_lo).powf(i as f64 / CORNER_GRID as f64);
            fit((-std::f64::consts::TAU * fc * dt).exp())
        }))
        .collect();
    let best = *profile
        .iter()
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("the profile has the white fit");
    let mut model = best.1;
    model.ln_variance_sd = variance_error(&profile, &best);
    let free_fraction = free.iter().filter(|f| **f).count() as f64 / (half - 1) as f64;
    Some((model, free_fraction))
}

/// Mean power over the bins `range` of the residual spectrum `rs` left after a
/// least-squares fit of the input spectra `xs` (one complex gain each over the range: the
/// linear response to the inputs), × m/(m − J) for the J gains fitted to m bins (unbiased
/// for a noise independent of the inputs), as a density (× `scale` = 2Δt/Σw²). None
/// without inputs or input power there.
fn incoherent_density(
    rs: &Spectrum,
    xs: &[Spectrum],
    range: std::ops::Range<usize>,
    scale: f64,
) -> Option<f64> {
    use rustfft::num_complex::Complex;
    let m = range.len();
    let mut r: Vec<Complex<f64>> = rs.bins[range.clone()].to_vec();
    // modified Gram–Schmidt: each input orthogonalised against the ones before
    let mut basis: Vec<Vec<Complex<f64>>> = Vec::new();
    for x in xs {
        let mut v: Vec<Complex<f64>> = x.bins[range.clone()].to_vec();
        for b in &basis {
            let c: Complex<f64> = b.iter().zip(&v).map(|(b, v)| b.conj() * v).sum();
            v.iter_mut().zip(b).for_each(|(v, b)| *v -= c * b);
        }
        let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        if norm > 0.0 {
            v.iter_mut().for_each(|z| *z /= norm);
            basis.push(v);
        }
    }
    let j = basis.len();
    if j == 0 || m <= j + 1 {
        return None;
    }
    for b in &basis {
        let c: Complex<f64> = b.iter().zip(&r).map(|(b, r)| b.conj() * r).sum();
        r.iter_mut().zip(b).for_each(|(r, b)| *r -= c * b);
    }
    Some(scale * r.iter().map(|z| z.norm_sqr()).sum::<f64>() / (m - j) as f64)
}

/// One pole's fit: (loss, model, groups kept, loss of the groups kept).
type Profiled = (f64, NoiseModel, usize, f64);

/// Standard error of ln σ² of the best fit `best` of a `profile` over the poles (see [`NoiseModel::ln_variance_sd`]).
fn variance_error(profile: &[Profiled], best: &Profiled) -> f64 {
    // two parameters (level, pole) fitted to the groups kept; birge is the squared Birge
    // ratio of the groups kept (the capped ones hold other sources by construction)
    let dof = best.2.saturating_sub(2).max(1) as f64;
    let birge = (best.3 / dof).max(1.0);
    let ln_best = best.1.variance.ln();
    let spread = profile
        .iter()
        .filter(|p| p.0 <= best.0 + birge)
        .map(|p| (p.1.variance.ln() - ln_best).abs())
        .fold(0.0f64, f64::max);
    (best.1.ln_variance_sd.powi(2) * birge + spread.powi(2)).sqrt()
}

/// The wind between samples is not measured: linear interpolation misses −(Δt²/8)·ẅ at
/// mid-interval. This returns the samples `x` shifted by that amount, −(x₊ − 2x + x₋)/8, so
/// that the model's response to `x` and to the shifted input differ by what the unmeasured
/// inter-sample wind can make.
pub fn inter_sample_shift(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|k| {
            if k == 0 || k + 1 == n {
                x[k]
            } else {
                x[k] - (x[k + 1] - 2.0 * x[k] + x[k - 1]) / 8.0
            }
        })
        .collect()
}

/// Floor of one channel: measured `y`, simulated `s` and `s_shift` (the model driven by the
/// inter-sample-shifted wind, [`inter_sample_shift`]) and the measured `inputs` (wind u, w)
/// over the held-out block.
pub fn channel_floor(
    record: &str,
    channel: &str,
    (y, s, s_shift): (&[f64], &[f64], &[f64]),
    inputs: &[&[f64]],
    dt: f64,
) -> ChannelFloor {
    let r: Vec<f64> = y.iter().zip(s).map(|(a, b)| a - b).collect();
    let sy = crate::signal::stats(y).std;
    let pct = |x: f64| if sy > 0.0 { 100.0 * x / sy } else { 0.0 };
    let d: Vec<f64> = s_shift.iter().zip(s).map(|(a, b)| a - b).collect();
    let input = pct((d.iter().map(|v| v * v).sum::<f64>() / d.len().max(1) as f64).sqrt());
    let (noise, free, sn) = match noise_model(&r, s, inputs, dt) {
        Some((m, free)) => (Some(m), free, m.variance.sqrt()),
        None => (None, 0.0, 0.0),
    };
    let sn_error = noise.map_or(0.0, |m| 0.5 * sn * m.ln_variance_sd);
    ChannelFloor {
        record: record.into(),
        channel: channel.into(),
        floor_percent: pct(sn).hypot(input),
        sensor_noise_percent: pct(sn),
        inter_sample_input_percent: input,
        noise_std: sn,
        noise_std_error: sn_error,
        noise,
        free_bin_fraction: free,
    }
}

impl NoiseFloor {
    /// Whether a mean squared normalised gap `g2` is within the floor given `n_eff`
    /// independent held-out samples (see [`NoiseFloor::tolerance_factor`]).
    pub fn within(&self, g2: f64, n_eff: f64) -> bool {
        g2 <= (self.overall_percent / 100.0).powi(2) * self.factor(n_eff)
    }

    /// Whether the floor is told from zero. It is not when it was not estimated, or when its own fit error puts its
    /// lower three-standard-error bound at zero: linearised (3e ≥ 1) and also in log
    /// scale (the error is one of ln σ²), where the bound F²·e^(−3e) is below what the
    /// held-out block resolves, three standard deviations 6F²/√N_eff of a mean square of
    /// N_eff samples. An undetermined floor cannot call a gap noise.
    pub fn is_determined(&self) -> bool {
        let e = self.relative_error_of_square;
        self.is_estimated()
            && (3.0 * e < 1.0 || (-3.0 * e).exp() > 6.0 / self.n_eff.max(1.0).sqrt())
    }

    /// Whether the record can tell the model's response from the noise: the floor's share of
    /// the measured variance F² is below [`MAX_NOISE_SHARE`] (signal-to-noise power ratio
    /// (1 − F²)/F² above 1). Still air (no wind-driven response) or sensor noise larger than
    /// the response fails it: a gap within such a floor does not validate the model.
    pub fn resolves_the_response(&self) -> bool {
        (self.overall_percent / 100.0).powi(2) < MAX_NOISE_SHARE
    }

    /// The floor before any is estimated (no channel: undetermined, 0 % for the excess),
    /// when the given model diverges and there is no model response to estimate it against.
    pub fn not_estimated(n_eff: f64) -> Self {
        let mut f = noise_floor(Vec::new(), n_eff);
        f.estimated_against = NOT_ESTIMATED.into();
        f
    }

    /// Whether it was estimated against some model (not [`NoiseFloor::not_estimated`]).
    pub fn is_estimated(&self) -> bool {
        self.estimated_against != NOT_ESTIMATED
    }

    /// The floor's square a candidate's closed excess is measured against [-]: F², or 0
    /// when the floor is undetermined (its lower three-standard-error bound).
    pub fn square_for_excess(&self) -> f64 {
        if self.is_determined() {
            (self.overall_percent / 100.0).powi(2)
        } else {
            0.0
        }
    }

    /// Whether this floor, estimated against a better model, replaces `old`: it is
    /// determined and lower, and `old` is undetermined or lies more than three of its own
    /// standard errors of F² above it (not a fluctuation of the fit).
    pub fn replaces(&self, old: &NoiseFloor) -> bool {
        let (old2, new2) = (
            (old.overall_percent / 100.0).powi(2),
            (self.overall_percent / 100.0).powi(2),
        );
        new2 < old2
            && self.is_determined()
            && (!old.is_determined() || old2 - new2 > 3.0 * old.relative_error_of_square * old2)
    }

    fn factor(&self, n_eff: f64) -> f64 {
        1.0 + 3.0 * (4.0 / n_eff.max(1.0) + self.relative_error_of_square.powi(2)).sqrt()
    }
}

/// The floor of every channel and its overall RMS, `n_eff` independent held-out samples
/// of the model (labelled as the given one).
pub fn noise_floor(channels: Vec<ChannelFloor>, n_eff: f64) -> NoiseFloor {
    let c = channels.len().max(1) as f64;
    let m = channels
        .iter()
        .map(|c| (c.floor_percent / 100.0).powi(2))
        .sum::<f64>()
        / c;
    // F² = mean of the channels' F_c²; the sensor part s_c² of F_c² has the error
    // s_c²·sd(ln σ²) = 2 s_c² (σ_err/σ), the channels' fits are independent
    let var = channels
        .iter()
        .map(|ch| {
            let s2 = (ch.sensor_noise_percent / 100.0).powi(2);
            let rel = if ch.noise_std > 0.0 {
                2.0 * ch.noise_std_error / ch.noise_std
            } else {
                0.0
            };
            (s2 * rel).powi(2)
        })
        .sum::<f64>()
        / (c * c);
    let mut floor = NoiseFloor {
        overall_percent: 100.0 * m.sqrt(),
        relative_error_of_square: if m > 0.0 { var.sqrt() / m } else { 0.0 },
        method: METHOD,
        tolerance_factor: 0.0,
        n_eff,
        estimated_against: "the given model".into(),
        channels,
    };
    floor.tolerance_factor = floor.factor(n_eff);
    floor
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// AR(1) noise of known variance plus a strong line the "model" reproduces: the fitted
    /// noise standard deviation matches the true one within 10 % (the fit uses ~100 groups
    /// of ≥ 16 χ²₂ bins: its statistical error is a few %).
    #[test]
    fn recovers_coloured_noise_level_next_to_a_line() {
        let (n, dt, tau, sigma): (usize, f64, f64, f64) = (20_000, 0.01, 0.05, 0.3);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let a = (-dt / tau).exp();
        let mut x = 0.0;
        let noise: Vec<f64> = (0..n)
            .map(|_| {
                let g: f64 = (0..12).map(|_| rng.gen::<f64>()).sum::<f64>() - 6.0;
                x = a * x + (1.0 - a * a).sqrt() * g;
                sigma * x
            })
            .collect();
        let s: Vec<f64> = (0..n)
            .map(|k| 10.0 * (std::f64::consts::TAU * 2.2 * k as f64 * dt).sin())
            .collect();
        let (m, free) = noise_model(&noise, &s, &[], dt).unwrap();
        let sn = m.variance.sqrt();
        let true_sn = crate::signal::stats(&noise).std;
        assert!((sn / true_sn - 1.0).abs() < 0.1, "{sn} vs {true_sn}");
        assert!(free > 0.9, "{free}");
    }

    /// A re-estimated floor replaces an undetermined one when it is determined, and a
    /// determined one only when more than three of its standard errors lower.
    #[test]
    fn a_lower_floor_replaces_only_beyond_three_standard_errors() {
        let floor = |percent: f64, e: f64| {
            let mut f = noise_floor(Vec::new(), 1e4);
            (f.overall_percent, f.relative_error_of_square) = (percent, e);
            f
        };
        let determined = floor(10.0, 0.05);
        assert!(determined.is_determined());
        assert!(floor(9.0, 0.05).replaces(&determined)); // F² 19 % lower, 3e = 15 %
        assert!(!floor(9.5, 0.05).replaces(&determined)); // 9.75 % lower
        assert!(!floor(11.0, 0.05).replaces(&determined));
        let undetermined = floor(30.0, 2.0);
        assert!(!undetermined.is_determined());
        assert!(floor(29.0, 0.05).replaces(&undetermined));
        assert!(!floor(5.0, 2.0).replaces(&undetermined));
    }
}
