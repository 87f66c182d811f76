//! The thesis's story (chapter 3): a model without angle dependence fails on the bb3t gust
//! test 1-3 (0.025 Hz + 2.2 Hz gusts at 13.3 m/s); the diagnose workflow names
//! `aoa-dependent-unsteady-forces`, adds it, and the gap shrinks.
//!
//! The "measured" record is the truth model (scheduling on the slow angle) integrated 4×
//! finer, with turbulence and 3 % coloured sensor noise. Two runs:
//!
//! 1. the reconstructed bb3t dataset (mounted at 3°) at **10 m/s** with the **self-excited
//!    RMs off** in truth and model (`aero.rm.self_excited=false`; buffeting RMs on): the
//!    full model diverges with the reconstructed data — in test 1-3 at 13.3 m/s at
//!    t ≈ 7.7 s, and also at 4, 6 and 10 m/s within 3–8 s (`aerodeck simulate --case
//!    bb3t-c1-test1-3 --set wind.mean_speed=10`), while with the self-excited RMs off it is
//!    stable over 320 s at 10 m/s (not at 13.3 m/s);
//! 2. the analytic validation dataset (B1_θ grows with the angle, no RM data) at 10 m/s.
//!
//! `cargo run --release --example diagnose_bb3t`

use aerodeck::cases;
use aerodeck::diagnose::synthetic::{synthesize, test_dataset_toml, TruthSpec};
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
    story(
        "bb3t dataset, V = 10 m/s, self-excited RMs off",
        &[
            "wind.mean_speed=10".into(),
            "aero.rm.self_excited=false".into(),
        ],
    )?;
    let path = std::env::temp_dir().join("aerodeck-diagnose-validation-dataset.toml");
    std::fs::write(&path, test_dataset_toml())?;
    // at 10 m/s: with the B1 lengths frozen at the static angle the validation section
    // flutters above about 13 m/s
    story(
        "validation dataset, V = 10 m/s",
        &[
            format!("aero.dataset={:?}", path.display().to_string()),
            "section.chord=1.17".into(),
            "wind.mean_speed=10".into(),
        ],
    )?;
    Ok(())
}
