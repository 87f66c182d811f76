//! Simulating a configuration against measured records, and fitting an effect's
//! parameters on the training blocks by Levenberg–Marquardt in log-parameters (all are
//! positive: damping ratios, frequencies), with forward-difference Jacobians whose
//! simulations run in parallel threads.

use super::error::SimulationFailure;
use super::{blocks::Blocks, DiagnoseError, MeasuredRecord};
use crate::config::Config;
use crate::least_squares;
use crate::run::run_with_wind;
use nalgebra::{DMatrix, DVector};

/// Simulated channels of one record: the measured channels in the record's order, plus
/// the kinematic angle of attack and the slow angle [rad].
#[derive(Debug, Clone)]
pub struct Simulated {
    pub channels: Vec<Vec<f64>>,
    pub alpha: Vec<f64>,
    pub slow_angle: Vec<f64>,
    /// Static equilibrium angle θ0 of the model at the record's mean speed [rad].
    pub static_angle: f64,
}

/// The configuration `cfg` run against record `rec`: its wind, time step and mean speed.
pub fn record_config(cfg: &Config, rec: &MeasuredRecord, samples: usize) -> Config {
    let mut c = cfg.clone();
    c.wind.mean_speed = rec.mean_speed();
    c.wind.harmonics.clear();
    c.wind.turbulence = None;
    c.wind.csv = None;
    c.run.dt = rec.dt;
    c.run.duration = rec.dt * (samples - 1) as f64;
    c
}

/// Simulate the first `samples` samples of `rec` with `cfg`; why not when the model cannot
/// be built or the response diverges.
pub fn simulate(
    cfg: &Config,
    rec: &MeasuredRecord,
    samples: usize,
) -> Result<Simulated, SimulationFailure> {
    let c = record_config(cfg, rec, samples);
    let out = run_with_wind(&c, &rec.wind, None)?;
    if let Some(e) = out.diverged {
        return Err(SimulationFailure::Diverged(e));
    }
    let s = &out.series;
    let get = |n: &str| {
        s.channel(n)
            .map(|c| c[..samples.min(c.len())].to_vec())
            .unwrap_or_default()
    };
    Ok(Simulated {
        channels: rec.channels.iter().map(|(n, _)| get(n)).collect(),
        alpha: get("alpha"),
        slow_angle: get("slow_angle"),
        static_angle: out.equilibrium.angle,
    })
}

/// Simulate every record (in parallel threads), the first `upto(rec)` samples each.
pub fn simulate_all(
    cfg: &Config,
    recs: &[MeasuredRecord],
    upto: &dyn Fn(&MeasuredRecord) -> usize,
) -> Result<Vec<Simulated>, SimulationFailure> {
    let lengths: Vec<usize> = recs.iter().map(upto).collect();
    std::thread::scope(|s| {
        let handles: Vec<_> = recs
            .iter()
            .zip(lengths)
            .map(|(r, n)| s.spawn(move || simulate(cfg, r, n)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("simulation thread"))
            .collect()
    })
}

/// Residual on the training blocks, each channel scaled by its measured deviation
/// ‖y − ȳ‖ over the block (so the cost Σr² is the sum of squared normalised gaps).
pub fn training_residual(
    recs: &[MeasuredRecord],
    blocks: &[Blocks],
    sims: &[Simulated],
) -> Vec<f64> {
    let mut out = Vec::new();
    for ((rec, b), sim) in recs.iter().zip(blocks).zip(sims) {
        for ((_, y), s) in rec.channels.iter().zip(&sim.channels) {
            let y = &y[b.train.clone()];
            let m = y.iter().sum::<f64>() / y.len() as f64;
            let scale = y
                .iter()
                .map(|v| (v - m).powi(2))
                .sum::<f64>()
                .sqrt()
                .max(f64::MIN_POSITIVE);
            out.extend(
                y.iter()
                    .zip(&s[b.train.clone()])
                    .map(|(a, b)| (a - b) / scale),
            );
        }
    }
    out
}

/// Training cost Σr² of the parameter set `values` built by `make` (None: refused or
/// diverging).
pub fn training_cost(
    make: &(dyn Fn(&[f64]) -> Option<Config> + Sync),
    values: &[f64],
    recs: &[MeasuredRecord],
    blocks: &[Blocks],
) -> Option<f64> {
    let cfg = make(values)?;
    let sims = simulate_all(&cfg, recs, &|r| blocks_of(recs, blocks, r).train.end).ok()?;
    Some(
        training_residual(recs, blocks, &sims)
            .iter()
            .map(|v| v * v)
            .sum(),
    )
}

/// Coordinate scan of the training cost from `start` (of cost `start_cost`): each
/// parameter with a non-empty grid in turn, the others at the best point so far, every
/// grid value evaluated (in parallel threads, as many as the machine has cores) and the
/// lowest cost kept. Returns the best point and its cost (`start` when no admissible grid
/// value is cheaper).
pub fn coordinate_scan(
    make: &(dyn Fn(&[f64]) -> Option<Config> + Sync),
    (start, start_cost): (&[f64], f64),
    grids: &[Vec<f64>],
    recs: &[MeasuredRecord],
    blocks: &[Blocks],
) -> (Vec<f64>, f64) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut best = (start.to_vec(), start_cost);
    for (j, grid) in grids.iter().enumerate() {
        let points: Vec<Vec<f64>> = grid
            .iter()
            .map(|v| {
                let mut p = best.0.clone();
                p[j] = *v;
                p
            })
            .collect();
        for chunk in points.chunks(threads) {
            let costs: Vec<Option<f64>> = std::thread::scope(|s| {
                let hs: Vec<_> = chunk
                    .iter()
                    .map(|p| s.spawn(move || training_cost(make, p, recs, blocks)))
                    .collect();
                hs.into_iter()
                    .map(|h| h.join().expect("scan thread"))
                    .collect()
            });
            for (p, c) in chunk.iter().zip(costs) {
                if let Some(c) = c.filter(|c| *c < best.1) {
                    best = (p.clone(), c);
                }
            }
        }
    }
    best
}

/// A fitted parameter set.
#[derive(Debug, Clone)]
pub struct FitResult {
    pub values: Vec<f64>,
    /// Standard deviations in the parameters' units.
    pub std: Vec<f64>,
    /// Training cost Σr² at `values` (sum of squared normalised gaps) [-].
    pub cost: f64,
}

/// Fit `values0` of the parameters set by `make(values)` to the training blocks; a trial
/// set `make` refuses (`None`: outside the admissible range) counts as a failed step.
/// `n_eff` is the effective number of independent residual samples (coloured residual),
/// used for the covariance (RSS/N_eff)(JᵀJ)⁻¹ of the log-parameters.
pub fn fit(
    make: &(dyn Fn(&[f64]) -> Option<Config> + Sync),
    values0: &[f64],
    recs: &[MeasuredRecord],
    blocks: &[Blocks],
    n_eff: f64,
) -> Result<FitResult, DiagnoseError> {
    // forward-difference step in ln(parameter): well inside the relative half-power bandwidth
    // 2ζ of a lightly damped mode (ζ ≈ 0.3–0.6 % on the decks), across which a frequency's
    // residual is not linear (a 1 % step stalled f_θ 0.5 % short of the truth)
    const STEP: f64 = 1e-3;
    // iterations: LM stops earlier when the cost changes by < 1e-5; 8 left a lightly damped
    // frequency short of its optimum after a 3 % shift
    const MAX_ITER: usize = 16;
    let options = least_squares::Options {
        max_iterations: MAX_ITER,
        differences: least_squares::Differences::Forward { step: STEP },
        // each residual is a simulation of every training block: one thread per parameter
        parallel_jacobian: true,
        initial_damping: 1e-2,
        damping_growth: 10.0,
        damping_decrease: 1.0 / 0.3,
        min_damping: 1e-6,
        max_damping: f64::INFINITY,
        max_trials: 6,
        // ln-parameters: at most a factor e^1.5 ≈ 4.5 per step
        max_step: 1.5,
        min_relative_decrease: 1e-5,
    };
    let p = values0.len();
    let eval = |theta: &[f64]| -> Option<Vec<f64>> {
        let values: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
        let cfg = make(&values)?;
        let sims = simulate_all(&cfg, recs, &|r| blocks_of(recs, blocks, r).train.end).ok()?;
        Some(training_residual(recs, blocks, &sims))
    };
    let theta0: Vec<f64> = values0.iter().map(|v| v.max(1e-6).ln()).collect();
    let r0 = DVector::from_vec(eval(&theta0).ok_or_else(|| {
        DiagnoseError::Model("the starting model diverges on the training block".into())
    })?);
    let m = r0.len();
    let residuals = |theta: &[f64], out: &mut DVector<f64>| match eval(theta) {
        Some(r) if r.len() == m => {
            out.copy_from_slice(&r);
            true
        }
        _ => false,
    };
    let solution =
        least_squares::minimise_from(&theta0, r0, &residuals, &options).map_err(|_| {
            DiagnoseError::Model(
                "a trial parameter set diverges (a finite-difference step from the start)".into(),
            )
        })?;
    let jac = &solution.jacobian;
    let jtj = jac.transpose() * jac;
    let cov = jtj
        .try_inverse()
        .unwrap_or_else(|| DMatrix::from_element(p, p, f64::NAN))
        * (solution.cost / n_eff.max(1.0));
    let values: Vec<f64> = solution.params.iter().map(|t| t.exp()).collect();
    let std = (0..p)
        .map(|j| values[j] * cov[(j, j)].max(0.0).sqrt())
        .collect();
    Ok(FitResult {
        values,
        std,
        cost: solution.cost,
    })
}

fn blocks_of<'a>(recs: &[MeasuredRecord], blocks: &'a [Blocks], r: &MeasuredRecord) -> &'a Blocks {
    let i = recs
        .iter()
        .position(|x| std::ptr::eq(x, r))
        .expect("record of the study");
    &blocks[i]
}
