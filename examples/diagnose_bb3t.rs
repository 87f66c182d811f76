//! The thesis's story (chapter 3): a model without angle dependence fails on the bb3t gust
//! test 1-3 (0.025 Hz + 2.2 Hz gusts at 13.3 m/s); the diagnose workflow names
//! `aoa-dependent-unsteady-forces`, adds it, and the gap shrinks.
//!
//! The "measured" record is the full model (scheduling on the slow angle) integrated 4×
//! finer, with turbulence and 3 % coloured sensor noise. Until the reconstructed bb3t
//! dataset and the RM bank land, bb3t is a flat-plate placeholder whose B1 lengths do not
//! depend on the angle, so the story is also run on the validation dataset (B1_θ grows
//! with the angle), where angle scheduling matters with QSTC alone.
//!
//! (at 10 m/s, the same gusts in m/s). `cargo run --release --example diagnose_bb3t`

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
    if let Err(e) = story("bb3t dataset (placeholder in this build)", &[]) {
        println!("== bb3t dataset (placeholder in this build): cannot run the story: {e}");
    }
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
