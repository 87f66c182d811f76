//! The deck of the batch benchmarks (`benches/batch.rs`, `scripts/bench_kernels.rs`): N
//! sections of the default case's bb3t model, QSTC-only or the full model, each section in
//! gusts of its own, advanced one RK4 step per call.

use aerodeck::batch::{LaneKernel, SectionBatch};
use aerodeck::cases;
use aerodeck::section::build_model;
use aerodeck::simulation::{rk4_step, StepSettings};
use aerodeck::wind::WindSample;

/// The two models timed: (label, overrides of the default case).
pub const MODELS: [(&str, &[&str]); 2] = [
    (
        "qstc_only",
        &["aero.rm.self_excited=false", "aero.rm.buffeting=false"],
    ),
    ("full_model", &[]),
];

/// N sections of one model, their winds and the span of one RK4 step [s].
pub struct Deck {
    pub batch: SectionBatch,
    pub winds: Vec<WindSample>,
    pub span: f64,
}

/// `n` sections of the default case with `sets`, on `threads` threads with `kernel`: the
/// mean speed the case's (13.3 m/s), gusts u = 0.5 sin i, w = 0.4 cos i [m/s] for section i,
/// started at equilibrium with offsets (0, 1 mm, 1 mrad).
pub fn deck(sets: &[&str], n: usize, threads: usize, kernel: LaneKernel) -> Deck {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let cfg = cases::get(cases::DEFAULT_CASE)
        .unwrap()
        .with_overrides(&sets)
        .unwrap();
    let model = build_model(&cfg).unwrap();
    let settings = StepSettings::from_run(&cfg.run);
    let v = cfg.wind.mean_speed;
    let span = rk4_step(&model, settings.max_step, v);
    let winds: Vec<WindSample> = (0..n)
        .map(|i| WindSample {
            mean_speed: v,
            u: 0.5 * (i as f64).sin(),
            w: 0.4 * (i as f64).cos(),
        })
        .collect();
    let offsets = vec![[0.0, 0.001, 0.001]; n];
    let mut batch = SectionBatch::new(model, settings, 0.0, &winds, true, &offsets).unwrap();
    batch.set_threads(threads);
    batch.set_lane_kernel(kernel);
    Deck { batch, winds, span }
}
