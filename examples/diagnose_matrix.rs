//! Detection benchmark of `aerodeck diagnose`: every built-in bb3t gust case of both
//! configurations × every effect of the library hidden (the truth has it, the starting model
//! lacks it) × {harmonic gusts only, harmonic + von Kármán turbulence (I_u 4 %, I_w 3 %,
//! L 10 m)} × AR(1) sensor noise {1, 3, 5 %} × seeds, plus negative controls (truth = model)
//! and two effects hidden at once (slow-angle schedule + structural frequency). Prints the
//! confusion matrix (hidden → named), the detection rate, the false-effect rate on the
//! controls, the median held-out gap before → after and the time per record.
//!
//! Records are synthetic (a truth model integrated 4× finer, `diagnose::synthetic`), of
//! `--duration` s at `--dt` s. Hidden structural changes: damping ratios ×2.5, frequencies
//! +4 % (f_z 1.92 → 2.00 Hz is the case).
//!
//! `cargo run --release --example diagnose_matrix -- [--seeds N] [--duration S] [--dt S]
//! [--cases 1-3,2-2] [--noise 0.03] [--excitation harmonic|turbulent|both]`: the lists
//! filter the matrix (cases by the end of their name, noise fractions) so that a reduced
//! matrix runs in minutes; `--records 3,17` runs only those records of the filtered list
//! (same seeds); `--workers N` diagnoses N records at a time; `--trials` also prints every
//! candidate fitted and the notes of each record; `--controls-only` runs only the negative
//! controls (the false-effect rate needs many: 0 false in n bounds it below 3/n at 95 %);
//! `--speed V` runs every case at mean speed V [m/s] instead of its own, with the gust
//! amplitudes scaled by V / V_case (the gust generator's vanes keep their angle, so the gust
//! angle w/V is the case's).

use aerodeck::cases;
use aerodeck::config::Config;
use aerodeck::diagnose::synthetic::{synthesize, TruthSpec};
use aerodeck::diagnose::{diagnose, Effect, Options, Report, EFFECTS};
use indicatif::{ProgressBar, ProgressStyle};
use std::collections::BTreeMap;

/// (truth overrides, model overrides) that hide `e` from the model of `cfg`.
fn hide(e: Effect, cfg: &Config) -> (Vec<String>, Vec<String>) {
    let s = &cfg.structure;
    match e.switch() {
        Some((key, on)) => (vec![], vec![format!("{key}={}", !on)]),
        None => match e {
            Effect::StructuralDamping => (
                vec![
                    format!("structure.damping_ratio.z={}", 2.5 * s.damping_ratio.z),
                    format!(
                        "structure.damping_ratio.theta={}",
                        2.5 * s.damping_ratio.theta
                    ),
                ],
                vec![],
            ),
            _ => (
                vec![
                    format!("structure.frequency.z={}", 1.04 * s.frequency.z),
                    format!("structure.frequency.theta={}", 1.04 * s.frequency.theta),
                ],
                vec![],
            ),
        },
    }
}

/// `cfg` at `--speed V` [m/s] if given: mean speed V and gust amplitudes × V / V_case.
fn at_speed(mut cfg: Config) -> Config {
    let v = arg("--speed", cfg.wind.mean_speed);
    if cfg.wind.mean_speed > 0.0 {
        let scale = v / cfg.wind.mean_speed;
        for h in &mut cfg.wind.harmonics {
            h.amplitude *= scale;
        }
    }
    cfg.wind.mean_speed = v;
    cfg
}

struct Row {
    hidden: Vec<&'static str>,
    named: Vec<&'static str>,
    verdict: &'static str,
    /// The starting model diverges on the record (its gap before is undefined).
    diverges: bool,
    gap_before: f64,
    gap_after: f64,
    floor: f64,
    seconds: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn arg(name: &str, default: f64) -> f64 {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .map(|v| v.parse().expect("a number"))
        .unwrap_or(default)
}

/// The comma-separated list after `name`, or None.
fn list(name: &str) -> Option<Vec<String>> {
    let a: Vec<String> = std::env::args().collect();
    a.iter()
        .position(|x| x == name)
        .and_then(|i| a.get(i + 1))
        .map(|v| v.split(',').map(|s| s.trim().to_string()).collect())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seeds = arg("--seeds", 2.0) as u64;
    let duration = arg("--duration", 160.0);
    let dt = arg("--dt", 0.02);
    let gust_cases: Vec<String> = cases::all()
        .into_iter()
        .filter(|c| c.name.starts_with("bb3t-c") && !c.config.wind.harmonics.is_empty())
        .map(|c| c.name)
        .filter(|n| {
            list("--cases").is_none_or(|l| l.iter().any(|c| n.ends_with(&format!("test{c}"))))
        })
        .collect();
    let noises: Vec<f64> = match list("--noise") {
        Some(l) => l
            .iter()
            .map(|v| v.parse().expect("--noise: fractions such as 0.03"))
            .collect(),
        None => vec![0.01, 0.03, 0.05],
    };
    let excitations: Vec<bool> = match list("--excitation").as_deref() {
        Some([e]) if e == "harmonic" => vec![false],
        Some([e]) if e == "turbulent" => vec![true],
        Some([e]) if e == "both" => vec![false, true],
        None => vec![false, true],
        Some(other) => panic!("--excitation: harmonic, turbulent or both, not {other:?}"),
    };
    // --controls-only: only the negative controls (truth = model), for the false-effect rate
    let controls_only = std::env::args().any(|a| a == "--controls-only");
    let mut jobs: Vec<Job> = Vec::new();
    for c in &gust_cases {
        for &turb in &excitations {
            for &noise in &noises {
                for seed in 1..=seeds {
                    if !controls_only {
                        for e in EFFECTS {
                            jobs.push((c.clone(), vec![e], turb, noise, seed));
                        }
                    }
                    jobs.push((c.clone(), vec![], turb, noise, seed));
                }
            }
            for seed in (1..=seeds).filter(|_| !controls_only) {
                jobs.push((
                    c.clone(),
                    vec![
                        Effect::AoaDependentUnsteadyForces,
                        Effect::StructuralFrequency,
                    ],
                    turb,
                    0.03,
                    seed,
                ));
            }
        }
    }
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} records, {elapsed} elapsed, eta {eta}")
            .expect("template"),
    );
    // --records 3,17: only those job indices, with the seeds the full list gives them
    let only: Option<Vec<usize>> = list("--records").map(|l| {
        l.iter()
            .map(|v| v.parse().expect("--records: job indices"))
            .collect()
    });
    let todo: Vec<usize> = (0..jobs.len())
        .filter(|k| only.as_ref().is_none_or(|o| o.contains(k)))
        .collect();
    bar.set_length(todo.len() as u64);
    // --workers N: records diagnosed N at a time (each record's figures do not depend on it)
    let workers = (arg("--workers", 1.0) as usize).max(1);
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut results: Vec<(usize, Result<Row, String>)> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                        let Some(&k) = todo.get(i) else { break };
                        let r = run_job(k, &jobs[k], (duration, dt), &bar);
                        bar.inc(1);
                        out.push((k, r));
                    }
                    out
                })
            })
            .collect();
        hs.into_iter()
            .flat_map(|h| h.join().expect("worker"))
            .collect()
    });
    results.sort_by_key(|r| r.0);
    let failed = results.iter().filter(|r| r.1.is_err()).count();
    let rows: Vec<Row> = results.into_iter().filter_map(|r| r.1.ok()).collect();
    bar.finish();
    print_summary(&rows, failed, seeds, duration, dt);
    Ok(())
}

/// One record of the matrix: job `k` (case, hidden effects, turbulent, noise, seed) of
/// `duration` s at `dt` s, synthesised and diagnosed; its line on stderr.
fn run_job(
    k: usize,
    job: &Job,
    (duration, dt): (f64, f64),
    bar: &ProgressBar,
) -> Result<Row, String> {
    let (case, hidden, turb, noise, seed) = job;
    let base = at_speed(cases::get(case).map_err(|e| e.to_string())?);
    let (mut ts, mut ms) = (Vec::new(), Vec::new());
    for e in hidden {
        let (t, m) = hide(*e, &base);
        ts.extend(t);
        ms.extend(m);
    }
    let truth = base
        .clone()
        .with_overrides(&ts)
        .map_err(|e| e.to_string())?;
    let model = base
        .clone()
        .with_overrides(&ms)
        .map_err(|e| e.to_string())?;
    let mut spec = TruthSpec::new(truth, duration, dt, 1000 * seed + k as u64);
    spec.noise_fraction = *noise;
    if !turb {
        spec.intensity_u = 0.0;
        spec.intensity_w = 0.0;
    }
    let t0 = std::time::Instant::now();
    let r: Result<Report, _> = synthesize(&spec).and_then(|rec| {
        diagnose(
            &model,
            &[rec],
            &Options {
                seed: *seed,
                ..Options::default()
            },
        )
    });
    let label = format!(
        "{case} V={} m/s turbulent={turb} noise={noise} seed={seed} hidden=[{}]",
        base.wind.mean_speed,
        hidden
            .iter()
            .map(|e| e.name())
            .collect::<Vec<_>>()
            .join(" + ")
    );
    // one line per record on stderr (bar.println is silent when stderr is no terminal)
    match r {
        Ok(r) => {
            let row = Row {
                hidden: hidden.iter().map(|e| e.name()).collect(),
                named: r.missing_effects.iter().map(|e| e.name).collect(),
                verdict: r.verdict.as_str(),
                diverges: !r.given_model_diverges.is_empty(),
                gap_before: r.gap_before.overall_gap_percent,
                gap_after: r.gap_after.overall_gap_percent,
                floor: r.noise_floor_percent,
                seconds: t0.elapsed().as_secs_f64(),
            };
            if std::env::args().any(|a| a == "--trials") {
                bar.suspend(|| print_trials(&label, &r));
            }
            bar.suspend(|| {
                let before = match r.given_model_diverges.first() {
                    Some(d) => format!("diverges at {:.2} s", d.time_s),
                    None => format!("{:.2} %", row.gap_before),
                };
                eprintln!(
                    "{label}: {} [{}] gap {before} → {:.2} %, floor {:.2} % (against {}), {:.1} s",
                    row.verdict,
                    row.named.join(" + "),
                    row.gap_after,
                    row.floor,
                    r.noise_floor.estimated_against,
                    row.seconds
                )
            });
            Ok(row)
        }
        Err(e) => {
            bar.suspend(|| eprintln!("{label}: failed to run: {e}"));
            Err(e.to_string())
        }
    }
}

/// `--trials`: every candidate fitted for record `label`, and the notes, on stderr.
fn print_trials(label: &str, r: &Report) {
    for t in &r.trials {
        let ps: Vec<String> = t
            .parameters
            .iter()
            .map(|p| {
                format!(
                    "{}={:.4}",
                    p.key.rsplit('.').next().unwrap_or(&p.key),
                    p.value
                )
            })
            .collect();
        eprintln!(
            "  {label} round {}: {}{} gap {:.2} %, Δcriterion {:.1}, excess closed {:.2} [{}]",
            t.round,
            t.with.map_or(String::new(), |w| format!("{w} + ")),
            t.name,
            t.held_out_gap_percent,
            t.delta_criterion,
            t.excess_closed,
            ps.join(", ")
        );
    }
    for n in &r.notes {
        eprintln!("  {label} note: {n}");
    }
}

/// (case, hidden effects, turbulent, noise, seed)
type Job = (String, Vec<Effect>, bool, f64, u64);

fn print_summary(rows: &[Row], failed: usize, seeds: u64, duration: f64, dt: f64) {
    println!(
        "\n{} records ({} failed to run), {seeds} seed(s), {duration} s at {} Hz each\n",
        rows.len(),
        failed,
        1.0 / dt
    );
    // confusion: hidden (single) → named set
    let mut conf: BTreeMap<(String, String), usize> = BTreeMap::new();
    for r in rows {
        let h = if r.hidden.is_empty() {
            "(control)".to_string()
        } else {
            r.hidden.join(" + ")
        };
        let n = if r.named.is_empty() {
            format!("({})", r.verdict)
        } else {
            let mut v = r.named.clone();
            v.sort();
            v.join(" + ")
        };
        *conf.entry((h, n)).or_default() += 1;
    }
    println!("| hidden | named | records |\n|---|---|---|");
    for ((h, n), c) in &conf {
        println!("| {h} | {n} | {c} |");
    }
    let exact = |r: &Row| {
        let (mut a, mut b) = (r.hidden.clone(), r.named.clone());
        a.sort();
        b.sort();
        a == b
    };
    let hidden: Vec<&Row> = rows.iter().filter(|r| !r.hidden.is_empty()).collect();
    let controls: Vec<&Row> = rows.iter().filter(|r| r.hidden.is_empty()).collect();
    // a diverging starting model's gap is undefined (unbounded): above 3× any floor
    let big: Vec<&&Row> = hidden
        .iter()
        .filter(|r| r.diverges || r.gap_before > 3.0 * r.floor)
        .collect();
    let pct = |a: usize, b: usize| 100.0 * a as f64 / b.max(1) as f64;
    println!("\n| figure | value |\n|---|---|");
    println!(
        "| hidden effects named exactly | {:.1} % ({}/{}) |",
        pct(hidden.iter().filter(|r| exact(r)).count(), hidden.len()),
        hidden.iter().filter(|r| exact(r)).count(),
        hidden.len()
    );
    println!(
        "| … of those with gap > 3× floor | {:.1} % ({}/{}) |",
        pct(big.iter().filter(|r| exact(r)).count(), big.len()),
        big.iter().filter(|r| exact(r)).count(),
        big.len()
    );
    println!(
        "| false effects on controls | {:.1} % ({}/{}) |",
        pct(
            controls.iter().filter(|r| !r.named.is_empty()).count(),
            controls.len()
        ),
        controls.iter().filter(|r| !r.named.is_empty()).count(),
        controls.len()
    );
    println!(
        "| controls called no-missing-effect | {:.1} % |",
        pct(
            controls
                .iter()
                .filter(|r| r.verdict == "no-missing-effect")
                .count(),
            controls.len()
        )
    );
    println!(
        "| median held-out gap before → after (hidden, starting model bounded) | {:.2} % → {:.2} % |",
        median(hidden.iter().filter(|r| !r.diverges).map(|r| r.gap_before).collect()),
        median(hidden.iter().filter(|r| !r.diverges).map(|r| r.gap_after).collect())
    );
    let diverging: Vec<&&Row> = hidden.iter().filter(|r| r.diverges).collect();
    let after = median(diverging.iter().map(|r| r.gap_after).collect());
    println!(
        "| starting model diverges (hidden): named exactly, median gap after | {}/{}, {} |",
        diverging.iter().filter(|r| exact(r)).count(),
        diverging.len(),
        if after.is_finite() {
            format!("{after:.2} %")
        } else {
            "none".into()
        }
    );
    println!(
        "| median noise floor (hidden) | {:.2} % |",
        median(hidden.iter().map(|r| r.floor).collect())
    );
    println!(
        "| gap after within floor + 1 point (hidden, named exactly) | {:.1} % |",
        pct(
            hidden
                .iter()
                .filter(|r| exact(r) && r.gap_after <= r.floor + 1.0)
                .count(),
            hidden.iter().filter(|r| exact(r)).count()
        )
    );
    println!(
        "| median time per record (synthesis + diagnosis) | {:.2} s |",
        median(rows.iter().map(|r| r.seconds).collect())
    );
}
