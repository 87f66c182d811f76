//! Numerical linearisation of [`SectionModel::evaluate`] about the static equilibrium with
//! steady wind: ẋ ≈ A (x − x0) + B b, b = (u/V, w/V). Central differences with a step
//! scaled per state; restrained DOFs (whose displacement and velocity stay zero) are
//! removed. Generic in the number of auxiliary (slow-angle and RM) states.

use crate::section::{SectionModel, StateLayout};
use crate::wind::WindSample;
use nalgebra::{DMatrix, DVector};

/// Relative step of the central differences. The truncation error is O(h²) ≈ 1e-10 of the
/// nonlinearity scale and the round-off O(ε/h) ≈ 1e-11, both far below the 1e-6 asked of
/// the Jacobian.
const REL_STEP: f64 = 1e-5;

/// The linearised model at one mean speed.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// Mean wind speed V [m/s].
    pub mean_speed: f64,
    /// State matrix on the kept states [1/s].
    pub a: DMatrix<f64>,
    /// Input matrix for b = (u/V, w/V) [state units / s].
    pub b: DMatrix<f64>,
    /// Index in the full state of each kept state.
    pub states: Vec<usize>,
    /// Full equilibrium state.
    pub x0: DVector<f64>,
    /// Free structural DOFs (0 = y, 1 = z, 2 = θ).
    pub dofs: Vec<usize>,
}

impl LinearModel {
    /// Row of the displacement of `dof` among the kept states (None when restrained).
    pub fn disp_index(&self, dof: usize) -> Option<usize> {
        self.states
            .iter()
            .position(|&s| s == StateLayout::DISP + dof)
    }

    /// Row of the velocity of `dof` among the kept states (None when restrained).
    pub fn vel_index(&self, dof: usize) -> Option<usize> {
        self.states
            .iter()
            .position(|&s| s == StateLayout::VEL + dof)
    }

    /// Number of kept states.
    pub fn dim(&self) -> usize {
        self.states.len()
    }
}

/// Typical magnitude of state `i` used to scale its difference step.
fn state_scale(model: &SectionModel, v: f64, i: usize) -> f64 {
    let chord = model.aero.qstc.chord;
    let speed = v.max(1.0);
    match i {
        0 | 1 => chord,
        2 => 0.1,
        3 | 4 => 0.1 * speed,
        5 => 0.1 * speed / chord,
        _ => 0.1,
    }
}

/// Linearise `model` about its static equilibrium (at `model.equilibrium.mean_speed`).
pub fn linearize(model: &SectionModel) -> LinearModel {
    let v = model.equilibrium.mean_speed;
    let wind = WindSample {
        mean_speed: v,
        u: 0.0,
        w: 0.0,
    };
    let x0 = model.initial_state(&wind, true, [0.0; 3]);
    let n = x0.len();
    let dofs: Vec<usize> = (0..3).filter(|&d| !model.structure.restrained[d]).collect();
    let states: Vec<usize> = dofs
        .iter()
        .map(|d| StateLayout::DISP + d)
        .chain(dofs.iter().map(|d| StateLayout::VEL + d))
        .chain(StateLayout::AERO..n)
        .collect();
    let m = states.len();
    let rhs = |x: &DVector<f64>, w: &WindSample| {
        let mut dx = DVector::zeros(n);
        model.evaluate(x, w, &mut dx);
        DVector::from_iterator(m, states.iter().map(|&s| dx[s]))
    };
    let mut a = DMatrix::zeros(m, m);
    for (col, &j) in states.iter().enumerate() {
        let h = REL_STEP * x0[j].abs().max(state_scale(model, v, j));
        let (mut xp, mut xm) = (x0.clone(), x0.clone());
        xp[j] += h;
        xm[j] -= h;
        a.set_column(col, &((rhs(&xp, &wind) - rhs(&xm, &wind)) / (2.0 * h)));
    }
    let mut b = DMatrix::zeros(m, 2);
    if v > 0.0 {
        let h = REL_STEP;
        for k in 0..2 {
            let gust = |s: f64| {
                let d = s * h * v;
                if k == 0 {
                    WindSample { u: d, ..wind }
                } else {
                    WindSample { w: d, ..wind }
                }
            };
            b.set_column(
                k,
                &((rhs(&x0, &gust(1.0)) - rhs(&x0, &gust(-1.0))) / (2.0 * h)),
            );
        }
    }
    LinearModel {
        mean_speed: v,
        a,
        b,
        states,
        x0,
        dofs,
    }
}
