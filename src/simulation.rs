//! A stateful run of a [`SectionModel`]: time, state, integrator buffers and divergence
//! watch. The CLI, the benchmarks and the FMUs all advance the model through this type, so
//! they share one code path.

use crate::config::{IntegratorKind, RunConfig};
use crate::integrate::{substeps, Dopri5, Rk4};
use crate::section::{Driven, SectionModel, SectionOutputs};
use crate::wind::{Steady, WindField, WindSample};
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Errors while advancing.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    #[error("the response diverges (flutter or divergence) at t = {time:.4} s: {reason}; the state is kept at that time")]
    Diverged { time: f64, reason: String },
    #[error("invalid step: {0}")]
    InvalidStep(String),
}

/// Run counters reported in summaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Integration steps taken.
    pub steps: u64,
    /// Output evaluations where some angle of attack was outside the static table.
    pub outside_table: u64,
    /// Adaptive integrator: rejected steps.
    pub rejected: u64,
}

/// A serialisable snapshot of a run (used by FMU get/set/serialise state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub time: f64,
    pub state: Vec<f64>,
    pub counters: Counters,
    pub adaptive_step: f64,
    pub diverged: Option<f64>,
}

/// Largest |hλ| allowed for the RM poles with RK4: its real-axis stability limit is 2.785;
/// 2 leaves margin for complex poles (the region reaches ±2.83i on the imaginary axis).
pub const RK4_STABLE_STEP: f64 = 2.0;

/// Integrator settings of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSettings {
    pub integrator: IntegratorKind,
    /// Largest RK4 step \[s\].
    pub max_step: f64,
    pub rtol: f64,
    pub atol: f64,
    /// |θ| above which the run is declared diverging \[rad\].
    pub divergence_angle: f64,
}

impl StepSettings {
    pub fn from_run(run: &RunConfig) -> Self {
        Self {
            integrator: run.integrator,
            max_step: run.dt / run.substeps as f64,
            rtol: run.rtol,
            atol: run.atol,
            divergence_angle: run.divergence_angle,
        }
    }
}

/// [`Simulation::rk4_step`] of `model` with the largest step `max_step` \[s\].
pub fn rk4_step(model: &SectionModel, max_step: f64, v: f64) -> f64 {
    let rate = model.aero.rm.fastest_reduced_rate() * v.abs() / model.aero.qstc.chord;
    let divisions = (max_step * rate / RK4_STABLE_STEP).ceil().max(1.0);
    max_step / divisions
}

/// Why section state `state` counts as diverged: a non-finite component or |θ| above
/// `divergence_angle` \[rad\]; `None` if it does not.
pub fn divergence_reason(state: &[f64], divergence_angle: f64) -> Option<String> {
    // one pass without an exit per component (it vectorises), the search only on failure
    if !state.iter().fold(true, |finite, v| finite & v.is_finite()) {
        let i = state.iter().position(|v| !v.is_finite()).unwrap_or(0);
        return Some(format!("state component {i} is not finite"));
    }
    let theta = state[2];
    if theta.abs() > divergence_angle {
        return Some(format!(
            "|θ| = {:.3} rad exceeds run.divergence_angle = {} rad",
            theta.abs(),
            divergence_angle
        ));
    }
    None
}

/// Whether no lane of the section states `x` (lane form: `x[j][l]`, component j of section
/// l) has a [`divergence_reason`]: every component finite and every |θ| ≤
/// `divergence_angle` \[rad\].
pub fn lanes_within<const L: usize>(x: &[[f64; L]], divergence_angle: f64) -> bool {
    // 0·v is ±0 for a finite v and NaN otherwise: the sums stay 0 only if all are finite
    // (four rows at a time, so the adds do not wait on one another)
    let (rows, tail) = x.as_chunks::<4>();
    let mut sums = [[0.0; L]; 4];
    for four in rows {
        for (sum, row) in sums.iter_mut().zip(four) {
            for (s, v) in sum.iter_mut().zip(row) {
                *s += 0.0 * v;
            }
        }
    }
    for row in tail {
        for (s, v) in sums[0].iter_mut().zip(row) {
            *s += 0.0 * v;
        }
    }
    let finite = sums.iter().flatten().all(|&s| s == 0.0);
    finite && x[2].iter().all(|theta| theta.abs() <= divergence_angle)
}

/// A section being simulated.
#[derive(Debug, Clone)]
pub struct Simulation {
    pub model: SectionModel,
    pub settings: StepSettings,
    state: DVector<f64>,
    time: f64,
    rk4: Rk4,
    dopri: Dopri5,
    scratch: DVector<f64>,
    backup: DVector<f64>,
    pub counters: Counters,
    diverged: Option<f64>,
}

impl Simulation {
    /// Start at time `t0` from the model's initial state for wind `wind0`.
    pub fn new(
        model: SectionModel,
        settings: StepSettings,
        t0: f64,
        wind0: &WindSample,
        from_equilibrium: bool,
        offset: [f64; 3],
    ) -> Self {
        let state = model.initial_state(wind0, from_equilibrium, offset);
        let n = state.len();
        Self {
            rk4: Rk4::new(n),
            dopri: Dopri5::new(n, settings.rtol, settings.atol),
            scratch: DVector::zeros(n),
            backup: DVector::zeros(n),
            model,
            settings,
            state,
            time: t0,
            counters: Counters::default(),
            diverged: None,
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }

    pub fn state(&self) -> &DVector<f64> {
        &self.state
    }

    /// Time at which divergence was detected, if it was.
    pub fn diverged_at(&self) -> Option<f64> {
        self.diverged
    }

    /// Advance by `span` \[s\] with the wind given by `wind` as a function of time.
    pub fn advance<W: WindField + ?Sized>(&mut self, span: f64, wind: &W) -> Result<(), SimError> {
        if !(span.is_finite() && span > 0.0) {
            return Err(SimError::InvalidStep(format!(
                "step size {span} s must be finite and > 0"
            )));
        }
        if let Some(t) = self.diverged {
            return Err(SimError::Diverged {
                time: t,
                reason: "the run already diverged".into(),
            });
        }
        self.backup.copy_from(&self.state);
        let sys = Driven {
            model: &self.model,
            wind,
        };
        match self.settings.integrator {
            IntegratorKind::Rk4 => {
                let n = substeps(span, self.rk4_step(wind.at(self.time).mean_speed));
                self.rk4.advance(&sys, self.time, &mut self.state, span, n);
                self.counters.steps += n as u64;
            }
            IntegratorKind::Dopri5 => {
                match self
                    .dopri
                    .advance(&sys, self.time, &mut self.state, self.time + span)
                {
                    Some(s) => {
                        self.counters.steps += s.accepted as u64;
                        self.counters.rejected += s.rejected as u64;
                    }
                    None => self.state.fill(f64::NAN),
                }
            }
        }
        if let Some(reason) = self.divergence_reason() {
            self.state.copy_from(&self.backup);
            self.diverged = Some(self.time);
            return Err(SimError::Diverged {
                time: self.time,
                reason,
            });
        }
        self.time += span;
        Ok(())
    }

    /// Advance by `span` with the wind held at `sample` (zero-order hold, as an FMI master
    /// sets inputs once per communication step).
    pub fn advance_held(&mut self, span: f64, sample: WindSample) -> Result<(), SimError> {
        self.advance(span, &Steady(sample))
    }

    /// RK4 step \[s\] at mean speed `v`: `settings.max_step`, divided by the smallest integer
    /// that keeps the fastest RM pole inside the stability region, |hλ| ≤
    /// [`RK4_STABLE_STEP`]. An integer fraction keeps steps that are multiples of
    /// `max_step` on one uniform grid (variable communication steps give the same arithmetic).
    pub fn rk4_step(&self, v: f64) -> f64 {
        rk4_step(&self.model, self.settings.max_step, v)
    }

    fn divergence_reason(&self) -> Option<String> {
        divergence_reason(self.state.as_slice(), self.settings.divergence_angle)
    }

    /// Outputs at the current time for the wind `wind` now.
    pub fn outputs(&mut self, wind: &WindSample) -> SectionOutputs {
        let out = self.model.outputs(&self.state, wind, &mut self.scratch);
        if out.outside_table {
            self.counters.outside_table += 1;
        }
        out
    }

    /// A serialisable copy of the run state.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            time: self.time,
            state: self.state.as_slice().to_vec(),
            counters: self.counters,
            adaptive_step: self.dopri.h,
            diverged: self.diverged,
        }
    }

    /// Restore a snapshot taken from a run of the same model.
    pub fn restore(&mut self, s: &Snapshot) -> Result<(), SimError> {
        if s.state.len() != self.state.len() {
            return Err(SimError::InvalidStep(format!(
                "snapshot has {} states, the model {}",
                s.state.len(),
                self.state.len()
            )));
        }
        self.state.copy_from_slice(&s.state);
        self.time = s.time;
        self.counters = s.counters;
        self.dopri.h = s.adaptive_step;
        self.diverged = s.diverged;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lane group is within the limits exactly when no lane has a divergence reason: one
    /// bad component or angle in any lane (NaN, ±∞, |θ| one ulp over the limit) flips it,
    /// |θ| at the limit does not.
    #[test]
    fn lanes_within_agrees_with_each_lanes_divergence_reason() {
        let limit: f64 = 0.5;
        let over = f64::from_bits(limit.to_bits() + 1);
        let good: Vec<[f64; 4]> = (0..9)
            .map(|j| std::array::from_fn(|l| 0.01 * (j * 4 + l) as f64))
            .collect();
        assert!(lanes_within(&good, limit));
        let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for (j, l) in [(0, 0), (2, 3), (8, 1)] {
            for value in bad
                .into_iter()
                .chain(if j == 2 { vec![over, -over] } else { vec![] })
            {
                let mut x = good.clone();
                x[j][l] = value;
                let lane: Vec<f64> = x.iter().map(|c| c[l]).collect();
                assert!(divergence_reason(&lane, limit).is_some());
                assert!(!lanes_within(&x, limit), "component {j}, lane {l}: {value}");
            }
        }
        let mut edge = good.clone();
        edge[2] = [limit, -limit, 0.0, -0.0];
        assert!(lanes_within(&edge, limit));
        assert!((0..4).all(|l| {
            let lane: Vec<f64> = edge.iter().map(|c| c[l]).collect();
            divergence_reason(&lane, limit).is_none()
        }));
    }
}
