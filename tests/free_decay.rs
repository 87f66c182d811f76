//! Must-show 2 of the core: free decay in still air reproduces Table 2.5 for both
//! configurations, measured from the simulated time history.

use aerodeck::cases::Suspension;
use aerodeck::fixtures::FreeDecay;
use aerodeck::signal::free_decay;

#[test]
fn free_decay_reproduces_table_2_5() {
    for s in [Suspension::One, Suspension::Two] {
        let fx = FreeDecay::bb3t(s);
        let out = aerodeck::run::run(&fx.config, None).unwrap();
        let t = out.series.channel("time").unwrap();
        for (k, name) in ["z", "theta"].iter().enumerate() {
            let fit = free_decay(t, out.series.channel(name).unwrap()).expect("decay fit");
            // Table 2.5 frequencies are natural frequencies; the record gives the damped
            // one, f_n·sqrt(1−ξ²), which differs by < 1e-5 at ξ < 0.6 %: inside 0.5 %.
            let df = (fit.frequency_hz - fx.frequency[k]).abs() / fx.frequency[k];
            let dz = (fit.damping_ratio - fx.damping_ratio[k]).abs() / fx.damping_ratio[k];
            assert!(
                df < 0.005,
                "{s:?} {name}: f {} Hz vs {} Hz",
                fit.frequency_hz,
                fx.frequency[k]
            );
            assert!(
                dz < 0.05,
                "{s:?} {name}: ξ {} vs {}",
                fit.damping_ratio,
                fx.damping_ratio[k]
            );
        }
    }
}
