//! Must-show 4 of the core: RK4 converges at 4th order on a case with a known solution, and
//! the adaptive Dormand–Prince meets its tolerance.

use aerodeck::fixtures::DampedOscillator;
use aerodeck::integrate::{Dopri5, Rk4};
use nalgebra::DVector;

const OSC: DampedOscillator = DampedOscillator {
    omega: 2.0 * std::f64::consts::PI * 1.92,
    zeta: 0.0037,
};

fn rk4_error(steps: usize, t_end: f64) -> f64 {
    let mut x = DVector::from_vec(vec![0.01, 0.0]);
    let mut rk = Rk4::new(2);
    rk.advance(&OSC, 0.0, &mut x, t_end, steps);
    let exact = OSC.exact(t_end, 0.01, 0.0);
    ((x[0] - exact[0]).powi(2) + ((x[1] - exact[1]) / OSC.omega).powi(2)).sqrt()
}

#[test]
fn rk4_is_fourth_order() {
    // Halving h must divide the global error by 2^4 = 16; observed order within ±0.1 of 4
    // (the asymptotic range: ωh from 0.12 down to 0.015, round-off far below).
    let t_end = 5.0;
    let errors: Vec<f64> = [400, 800, 1600, 3200]
        .iter()
        .map(|&n| rk4_error(n, t_end))
        .collect();
    for w in errors.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() < 0.1,
            "observed order {order} (errors {errors:?})"
        );
    }
}

#[test]
fn dopri_meets_tolerance() {
    for &rtol in &[1e-6, 1e-9] {
        let mut x = DVector::from_vec(vec![0.01, 0.0]);
        let mut dp = Dopri5::new(2, rtol, rtol * 0.01);
        let t_end = 10.0;
        let stats = dp
            .advance(&OSC, 0.0, &mut x, t_end)
            .expect("no step underflow");
        let exact = OSC.exact(t_end, 0.01, 0.0);
        // Global error after ~20 periods: local control keeps it within a small multiple
        // of rtol·|x|; allow 50× (error accumulates over ~N steps).
        let err = (x[0] - exact[0]).abs() / 0.01;
        assert!(
            err < 50.0 * rtol,
            "rtol {rtol}: relative error {err:e}, {stats:?}"
        );
        assert!(stats.accepted > 10);
    }
}
