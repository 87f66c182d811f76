//! The thesis's story (chapter 3): a model without angle dependence fails on the bb3t gust
//! test 1-3 (0.025 Hz + 2.2 Hz gusts at 13.3 m/s); the diagnose workflow names
//! `aoa-dependent-unsteady-forces`, adds it, and the gap shrinks.
//!
//! The "measured" record is the truth model (scheduling on the slow angle) integrated 4×
//! finer (400 Hz against the workflow's 100 Hz), with turbulence and 3 % coloured sensor
//! noise. The case is the thesis's own: the reconstructed bb3t dataset (mounted at 3°), full
//! model (self-excited and buffeting RMs) at 13.3 m/s; the starting model has the RMs frozen
//! at the static angle (`aero.rm.schedule_on_slow_angle=false`).
//!
//! `cargo run --release --example diagnose_bb3t`

use aerodeck::cases;
use aerodeck::diagnose::synthetic::{synthesize, TruthSpec};
use aerodeck::diagnose::{diagnose, Options};

fn story(label: &str, extra: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let truth = cases::get("bb3t-c1-test1-3")?.with_overrides(extra)?;
    let mut off = extra.to_vec();
    off.push("aero.rm.schedule_on_slow_angle=false".into());
    let model = cases::get("bb3t-c1-test1-3")?.with_overrides(&off)?;
    // 320 s: 8 periods of the 0.025 Hz gust, 5 in the training block
    let rec = synthesize(&TruthSpec::new(truth, 320.0, 0.01, 13))?;
    let t = std::time::Instant::now();
    let r = diagnose(&model, &[rec], &Options::default())?;
    println!(
        "== {label}: verdict {} ({:.1} s wall)",
        r.verdict.as_str(),
        t.elapsed().as_secs_f64()
    );
    println!(
        "   held-out gap (RMS over z, θ): {:.2} % before, {:.2} % after",
        r.gap_before.overall_gap_percent, r.gap_after.overall_gap_percent
    );
    for (b, a) in r.gap_before.channels.iter().zip(&r.gap_after.channels) {
        println!(
            "   {}: fit {:.2} % → {:.2} % (held-out block)",
            b.channel, b.fit_percent, a.fit_percent
        );
    }
    for e in &r.missing_effects {
        println!(
            "   added `{}` ({}), Δcriterion {:.1}",
            e.name,
            e.switch.clone().unwrap_or_default(),
            e.delta_criterion
        );
    }
    for n in &r.notes {
        println!("   note: {n}");
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    story("bb3t test 1-3, V = 13.3 m/s, full model", &[])?;
    Ok(())
}
