//! Speed of the whole diagnose workflow on a 600 s record at 200 Hz (120 001 samples of
//! z and θ): prints the median wall time of 3 runs. The record is the validation-dataset
//! model with its full static curves; the starting model has them linearised, so the run
//! goes through one full round of tests, fits and scoring, a second round and the verdict.
//!
//! `cargo bench --bench diagnose` (under `cargo test --all-targets` it only says so: the
//! 600 s record is a benchmark, not a test).

use aerodeck::cases;
use aerodeck::diagnose::synthetic::{synthesize, test_dataset_toml, TruthSpec};
use aerodeck::diagnose::{diagnose, Options};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    if !std::env::args().any(|a| a == "--bench") {
        println!("diagnose benchmark: run with `cargo bench --bench diagnose`");
        return Ok(());
    }
    let path = std::env::temp_dir().join("aerodeck-diagnose-bench-dataset.toml");
    std::fs::write(&path, test_dataset_toml())?;
    let sets = [
        format!("aero.dataset={:?}", path.display().to_string()),
        "section.chord=1.17".into(),
        "wind.mean_speed=10".into(),
    ];
    let truth = cases::get("bb3t-c1-test1-1")?.with_overrides(&sets)?;
    let mut model_sets = sets.to_vec();
    model_sets.push("aero.static.linearized=true".into());
    let model = cases::get("bb3t-c1-test1-1")?.with_overrides(&model_sets)?;
    let rec = synthesize(&TruthSpec::new(truth, 600.0, 0.005, 5))?;
    let mut times = Vec::new();
    for run in 0..3 {
        let t = std::time::Instant::now();
        let r = diagnose(&model, std::slice::from_ref(&rec), &Options::default())?;
        let s = t.elapsed().as_secs_f64();
        println!(
            "run {run}: {s:.2} s, verdict {}, effects [{}]",
            r.verdict.as_str(),
            r.missing_effects
                .iter()
                .map(|e| e.name)
                .collect::<Vec<_>>()
                .join(", ")
        );
        times.push(s);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "median wall time of the workflow, 600 s at 200 Hz: {:.2} s (budget 60 s)",
        times[1]
    );
    Ok(())
}
