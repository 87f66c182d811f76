//! The discrepancy workflow against truth models (must-show 1–4, 6 of the diagnose issue).
//!
//! "Measured" records come from a truth model integrated 4× finer (200 Hz) than the
//! workflow (50 Hz), driven by harmonic gusts (0.05 Hz + 2.2 Hz, bb3t test 1-1) plus von
//! Kármán turbulence (I_u 4 %, I_w 3 %), with 3 % AR(1) sensor noise (0.05 s correlation
//! time). Records are 200 s: the training block (20–120 s) then holds 5 periods of the
//! slow gust and ~200 of the modes (the bb3t records below hold 2.5 periods of their
//! 0.025 Hz gust and ~200 of the modes in the same block), enough for the surrogate tests
//! at family level 1 %; the held-out block (120–200 s) holds 4 slow periods. Records are
//! synthesised once per process and shared by the tests that use the same truth and seed.
//! 50 Hz samples the ~2 Hz modes and the 2.2 Hz gust 20+ times a period and keeps the
//! 10 Hz turbulence cut-off below Nyquist (25 Hz), as the bb3t case records below; the
//! statistics count periods (the duration), which 100 Hz would not add to.
//! The dataset is the analytic validation dataset (curved static coefficients, B1_θ
//! growing with the angle); the RM tests add the RM bank identified for bb3t.

use aerodeck::cases;
use aerodeck::config::Config;
use aerodeck::diagnose::synthetic::{synthesize, test_dataset_toml, TruthSpec};
use aerodeck::diagnose::{diagnose, noise_floor_of, MeasuredRecord, Options, Report, Verdict};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

const DURATION: f64 = 200.0;
const DT: f64 = 0.02;

fn dataset_path() -> String {
    static PATH: OnceLock<String> = OnceLock::new();
    PATH.get_or_init(|| {
        // under target/tmp (removed by `cargo clean`), overwritten by each run
        let p = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("diagnose-test.toml");
        std::fs::write(&p, test_dataset_toml()).unwrap();
        p.display().to_string()
    })
    .clone()
}

/// bb3t test 1-1 gusts, configuration 1 structure, on the validation dataset at speed v.
fn config(v: f64, sets: &[&str]) -> Config {
    let mut s: Vec<String> = vec![
        format!("aero.dataset={:?}", dataset_path()),
        "section.chord=1.17".into(),
        format!("wind.mean_speed={v}"),
    ];
    s.extend(sets.iter().map(|x| x.to_string()));
    cases::get("bb3t-c1-test1-1")
        .unwrap()
        .with_overrides(&s)
        .unwrap()
}

/// The record made by `make`, once per process for each `key` (the truth model, the
/// record's settings and the seed): tests that use the same record share it.
fn shared(key: String, make: impl FnOnce() -> MeasuredRecord) -> Arc<MeasuredRecord> {
    type Cell = Arc<OnceLock<Arc<MeasuredRecord>>>;
    static MEMO: OnceLock<Mutex<HashMap<String, Cell>>> = OnceLock::new();
    let cell = MEMO
        .get_or_init(Default::default)
        .lock()
        .unwrap()
        .entry(key)
        .or_default()
        .clone();
    cell.get_or_init(|| Arc::new(make())).clone()
}

fn record(truth: &Config, seed: u64, lag: f64) -> MeasuredRecord {
    let key = format!("{}|{DURATION}|{DT}|{seed}|{lag}", truth.to_toml());
    let rec = shared(key, || {
        let mut spec = TruthSpec::new(truth.clone(), DURATION, DT, seed);
        spec.sensor_lag = lag;
        synthesize(&spec).unwrap_or_else(|e| panic!("{e}"))
    });
    (*rec).clone()
}

fn show(label: &str, r: &Report) {
    eprintln!(
        "{label}: verdict {}, effects [{}], held-out gap {:.2} % → {:.2} %",
        r.verdict.as_str(),
        r.missing_effects
            .iter()
            .map(|e| e.name)
            .collect::<Vec<_>>()
            .join(", "),
        r.gap_before.overall_gap_percent,
        r.gap_after.overall_gap_percent
    );
    for e in r.initial_tests.iter().filter(|e| e.significant) {
        eprintln!(
            "   sig: {:?} {} {} {} z={:.1}",
            e.effect, e.statistic, e.channel, e.band, e.z
        );
    }
    for t in &r.trials {
        eprintln!(
            "   trial {} {} gap {:.2} Δ {:.1} {:?}",
            t.round,
            t.name,
            t.held_out_gap_percent,
            t.delta_criterion,
            t.parameters
                .iter()
                .map(|p| (p.value, p.std))
                .collect::<Vec<_>>()
        );
    }
    for n in &r.notes {
        eprintln!("   note: {n}");
    }
    for c in &r.noise_floor.channels {
        eprintln!(
            "   floor {} {}: {:.2} % (noise {:.2} %, inter-sample {:.3} %, free bins {:.2}, {:?})",
            c.record,
            c.channel,
            c.floor_percent,
            c.sensor_noise_percent,
            c.inter_sample_input_percent,
            c.free_bin_fraction,
            c.noise
        );
    }
}

/// The validation dataset has no flutter derivatives or admittances, so its own RM bank is
/// empty: the RM tests give truth and model the bank identified for bb3t (data/rm/bb3t.toml).
fn rm_bank() -> String {
    format!(
        "aero.rm.parameters={:?}",
        concat!(env!("CARGO_MANIFEST_DIR"), "/data/rm/bb3t.toml")
    )
}

/// Truth has the effect, the starting model lacks it: the workflow must name exactly it and
/// the held-out gap must at least halve.
fn names_exactly(effect: &str, v: f64, truth_sets: &[&str], model_sets: &[&str]) {
    let t0 = std::time::Instant::now();
    let rec = record(&config(v, truth_sets), 11, 0.0);
    let r = diagnose(&config(v, model_sets), &[rec], &Options::default()).unwrap();
    show(effect, &r);
    eprintln!("   {:.1} s", t0.elapsed().as_secs_f64());
    assert_eq!(r.verdict, Verdict::EffectsFound, "{effect}");
    let names: Vec<&str> = r.missing_effects.iter().map(|e| e.name).collect();
    assert_eq!(names, vec![effect]);
    assert!(
        r.gap_after.overall_gap_percent <= 0.5 * r.gap_before.overall_gap_percent,
        "{effect}: held-out gap {:.2} % → {:.2} %",
        r.gap_before.overall_gap_percent,
        r.gap_after.overall_gap_percent
    );
}

#[test]
fn structural_damping() {
    names_exactly(
        "structural-damping",
        4.0,
        &[
            "structure.damping_ratio.z=0.02",
            "structure.damping_ratio.theta=0.015",
        ],
        &[],
    );
}

#[test]
fn structural_frequency() {
    names_exactly(
        "structural-frequency",
        4.0,
        &[
            "structure.frequency.z=1.97",
            "structure.frequency.theta=2.44",
        ],
        &[],
    );
}

#[test]
fn static_coefficient_nonlinearity() {
    names_exactly(
        "static-coefficient-nonlinearity",
        10.0,
        &[],
        &["aero.static.linearized=true"],
    );
}

#[test]
fn b1_rate_correction() {
    names_exactly(
        "b1-rate-correction",
        4.0,
        &[],
        &["aero.qstc.b1_correction=false"],
    );
}

#[test]
fn aoa_dependent_unsteady_forces() {
    names_exactly(
        "aoa-dependent-unsteady-forces",
        10.0,
        &[],
        &["aero.rm.schedule_on_slow_angle=false"],
    );
}

#[test]
fn unsteady_self_excited_forces() {
    let rm = rm_bank();
    names_exactly(
        "unsteady-self-excited-forces",
        10.0,
        &[&rm],
        &[&rm, "aero.rm.self_excited=false"],
    );
}

/// Buffeting RMs only (the self-excited ones off in truth and model, so the admittance is the
/// only difference).
#[test]
fn aerodynamic_admittance() {
    let rm = rm_bank();
    names_exactly(
        "aerodynamic-admittance",
        10.0,
        &[&rm, "aero.rm.self_excited=false"],
        &[&rm, "aero.rm.self_excited=false", "aero.rm.buffeting=false"],
    );
}

/// Must-show 2: the starting model's own data plus noise, 10 seeds. A round's family-wise
/// level is 1 %, so at most one false finding in 10: at the nominal rate the test fails
/// by chance with P(≥2 of 10) = 0.4 % (binomial), and a false-finding rate of 30 % passes
/// with P(≤1 of 10) = 15 %.
#[test]
fn negative_control() {
    let cfg = config(10.0, &[]);
    let mut wrong = Vec::new();
    for seed in 1..=10 {
        let r = diagnose(
            &cfg,
            // record seed 11 is the truth record of the slow-angle and static tests
            &[record(&cfg, 10 + seed, 0.0)],
            &Options {
                seed,
                ..Options::default()
            },
        )
        .unwrap();
        if r.verdict != Verdict::NoMissingEffect {
            show(&format!("seed {seed}"), &r);
            wrong.push(seed);
        }
    }
    assert!(wrong.len() <= 1, "seeds with a false finding: {wrong:?}");
}

/// Must-show 3: a sensor lag (outside the library) → unexplained, no name.
#[test]
fn sensor_lag_decoy_is_unexplained() {
    let cfg = config(10.0, &[]);
    let r = diagnose(&cfg, &[record(&cfg, 7, 0.02)], &Options::default()).unwrap();
    show("decoy", &r);
    assert_eq!(r.verdict, Verdict::Unexplained);
    assert!(
        r.missing_effects.is_empty(),
        "named {:?}",
        r.missing_effects.iter().map(|e| e.name).collect::<Vec<_>>()
    );
}

/// Must-show 4: angle-dependent aerodynamic damping vs a wrong structural damping, told
/// apart by records at two wind speeds (5 and 9 m/s), on three realisations (turbulence
/// and noise seeds): a finding that holds for one realisation only is no finding.
#[test]
fn aerodynamic_vs_structural_damping_at_two_speeds() {
    let speeds = [5.0, 9.0];
    let model = config(7.0, &["aero.rm.schedule_on_slow_angle=false"]);
    let names = |r: &Report| r.missing_effects.iter().map(|e| e.name).collect::<Vec<_>>();
    let mut wrong = Vec::new();
    for seed in [30, 50, 70] {
        let recs = |truth_sets: &[&str]| {
            speeds
                .iter()
                .enumerate()
                .map(|(i, v)| record(&config(*v, truth_sets), seed + i as u64, 0.0))
                .collect::<Vec<_>>()
        };
        let aero = diagnose(&model, &recs(&[]), &Options::default()).unwrap();
        show(&format!("aero truth, seed {seed}"), &aero);
        let structural = diagnose(
            &model,
            &recs(&[
                "aero.rm.schedule_on_slow_angle=false",
                "structure.damping_ratio.z=0.02",
                "structure.damping_ratio.theta=0.015",
            ]),
            &Options::default(),
        )
        .unwrap();
        show(&format!("structural truth, seed {seed}"), &structural);
        if names(&aero) != vec!["aoa-dependent-unsteady-forces"] {
            wrong.push(format!(
                "seed {seed}, aerodynamic truth: {:?}",
                names(&aero)
            ));
        }
        if names(&structural) != vec!["structural-damping"] {
            wrong.push(format!(
                "seed {seed}, structural truth: {:?}",
                names(&structural)
            ));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

// ---- must-show 6: bad input → exit 2 and a message naming the file, line and column ----

fn cli(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aerodeck"))
        .args(args)
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "panic on {args:?}: {stderr}");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).to_string(),
        stderr,
    )
}

fn csv_rows(n: usize, dt: f64) -> String {
    let mut s = String::from("time,u,w,z,theta\n");
    for k in 0..n {
        s.push_str(&format!("{},0.1,0.0,0.001,0.002\n", k as f64 * dt));
    }
    s
}

fn expect_bad_csv(text: &str, must_name: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.csv");
    std::fs::write(&p, text).unwrap();
    let out = dir.path().join("out");
    let (code, _, stderr) = cli(&[
        "diagnose",
        "--measured",
        p.to_str().unwrap(),
        "--case",
        "bb3t-c1-test1-3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "stderr: {stderr}");
    assert!(
        stderr.contains(p.to_str().unwrap()),
        "does not name the file: {stderr}"
    );
    for n in must_name {
        assert!(stderr.contains(n), "does not name `{n}`: {stderr}");
    }
}

#[test]
fn bad_input_unknown_channel() {
    let text = csv_rows(3000, 0.05).replacen("time,u,w,z,theta", "time,u,w,z,tehta", 1);
    expect_bad_csv(&text, &["column 5", "`tehta`"]);
}

#[test]
fn bad_input_non_monotonic_time() {
    let mut lines: Vec<String> = csv_rows(3000, 0.05).lines().map(String::from).collect();
    lines[101] = lines[101].replacen("5", "4", 1); // time 5.0 s → 4.0 s on file line 102
    expect_bad_csv(&(lines.join("\n") + "\n"), &[":102:", "`time`"]);
}

#[test]
fn bad_input_too_short_for_the_statistics() {
    expect_bad_csv(&csv_rows(500, 0.01), &["too short", "60 s"]);
}

#[test]
fn bad_input_bad_cell_and_missing_column() {
    let text = csv_rows(3000, 0.05).replacen(
        "\n0.05,0.1,0.0,0.001,0.002",
        "\n0.05,0.1,abc,0.001,0.002",
        1,
    );
    expect_bad_csv(&text, &[":3:", "column `w`", "`abc`"]);
    expect_bad_csv(
        &csv_rows(3000, 0.05)
            .replace(",theta", "")
            .replace(",z", "")
            .replace(",0.001,0.002", ""),
        &["response channel"],
    );
    expect_bad_csv(
        &csv_rows(3000, 0.05).replacen("time,u,w", "time,u,v", 1),
        &["`v`"],
    );
}

/// The CLI end to end on a synthetic record: files written, model.toml runnable.
#[test]
fn cli_writes_report_model_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let truth = config(10.0, &[]);
    let mut spec = TruthSpec::new(truth, 120.0, DT, 3);
    spec.channels = vec!["z".into(), "theta".into()];
    let rec = synthesize(&spec).unwrap();
    let p = dir.path().join("m.csv");
    rec.write_csv(&p).unwrap();
    let cfg_path = dir.path().join("model-in.toml");
    std::fs::write(
        &cfg_path,
        config(10.0, &["aero.static.linearized=true"]).to_toml(),
    )
    .unwrap();
    let out = dir.path().join("out");
    let (code, stdout, stderr) = cli(&[
        "diagnose",
        "--measured",
        p.to_str().unwrap(),
        "--config",
        cfg_path.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("static-coefficient-nonlinearity"),
        "{stdout}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["verdict"], "effects-found");
    assert_eq!(
        json["missing_effects"][0]["name"],
        "static-coefficient-nonlinearity"
    );
    for f in [
        "report.md",
        "model.toml",
        "timeseries_0.png",
        "psd_0.png",
        "envelope_0.png",
        "residual_tf_0_theta.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let model = std::fs::read_to_string(out.join("model.toml")).unwrap();
    assert!(model.contains("linearized = false"), "{model}");
    let (code, _, stderr) = cli(&[
        "simulate",
        "--config",
        out.join("model.toml").to_str().unwrap(),
        "--duration",
        "2",
        "--out",
        dir.path().join("sim").to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "model.toml does not simulate: {stderr}");
}

// ---- the thesis's own protocol: harmonic gusts of several tests, both configurations ----

/// Record of built-in case `case` with `truth_sets`, 200 s at 50 Hz (the training block,
/// 20–120 s, holds 2.5 periods of the slowest 0.025 Hz gust and ~200 of the modes), 3 %
/// AR(1) sensor noise; `turbulent` adds von Kármán turbulence (I_u 4 %, I_w 3 %).
/// Simulated once per process: the noise-floor test shares its 3 % rows with the diagnoses.
fn case_record(
    case: &str,
    truth_sets: &[String],
    turbulent: bool,
    seed: u64,
) -> Arc<MeasuredRecord> {
    let key = format!("case {case}|{truth_sets:?}|{turbulent}|{seed}");
    shared(key, || {
        let truth = cases::get(case)
            .unwrap()
            .with_overrides(truth_sets)
            .unwrap();
        let mut spec = TruthSpec::new(truth, 200.0, 0.02, seed);
        if !turbulent {
            spec.intensity_u = 0.0;
            spec.intensity_w = 0.0;
        }
        synthesize(&spec).unwrap_or_else(|e| panic!("{e}"))
    })
}

/// Seed of the control record of test 2-2 (turbulent), whose diagnosis is shared.
const CONTROL_2_2_SEED: u64 = 23;

/// The control diagnosis of test 2-2 (truth = model, turbulent), run once: its floor is a
/// row of the noise-floor test.
fn control_2_2() -> &'static Report {
    static R: OnceLock<Report> = OnceLock::new();
    R.get_or_init(|| case_diagnosis("bb3t-c2-test2-2", &[], &[], true, CONTROL_2_2_SEED))
}

fn case_diagnosis(
    case: &str,
    truth_sets: &[String],
    model_sets: &[String],
    turbulent: bool,
    seed: u64,
) -> Report {
    let rec = case_record(case, truth_sets, turbulent, seed);
    let model = cases::get(case)
        .unwrap()
        .with_overrides(model_sets)
        .unwrap();
    let r = diagnose(&model, std::slice::from_ref(&*rec), &Options::default()).unwrap();
    show(
        &format!("{case} turbulent={turbulent} truth {truth_sets:?} model {model_sets:?}"),
        &r,
    );
    assert!(r.noise_floor_percent.is_finite() && r.noise_floor_percent > 0.0);
    assert!(r.gap_before.overall_gap_percent.is_finite());
    r
}

/// Seed of the harmonic-only records of the diagnoses.
const HARMONIC_SEED: u64 = 21;

fn names(r: &Report) -> Vec<&'static str> {
    r.missing_effects.iter().map(|e| e.name).collect()
}

/// The fitted sensor noise against the noise injected (the same record made without noise,
/// subtracted): harmonic-only and turbulent records of both configurations and of the
/// validation setup (200 s), sensor noise 1, 3 and 5 %.
#[test]
fn noise_floor_matches_the_injected_noise() {
    let mut rows = Vec::new();
    let mut wrong = Vec::new();
    let mut z2 = Vec::new();
    for (label, truth, dt, duration) in [
        (
            "bb3t-c1-test1-3",
            cases::get("bb3t-c1-test1-3").unwrap(),
            0.02,
            200.0,
        ),
        (
            "bb3t-c2-test2-2",
            cases::get("bb3t-c2-test2-2").unwrap(),
            0.02,
            200.0,
        ),
        ("validation 1-1 10 m/s", config(10.0, &[]), DT, DURATION),
    ] {
        for turbulent in [false, true] {
            for (i, noise) in [0.01, 0.03, 0.05].into_iter().enumerate() {
                // the 3 % rows of test 1-3 (harmonic) and 2-2 (turbulent) are the records
                // the diagnoses below use (same spec and seed), simulated once
                let shared = match (label, turbulent, i) {
                    ("bb3t-c1-test1-3", false, 1) => Some(HARMONIC_SEED),
                    ("bb3t-c2-test2-2", true, 1) => Some(CONTROL_2_2_SEED),
                    _ => None,
                };
                let mut spec =
                    TruthSpec::new(truth.clone(), duration, dt, shared.unwrap_or(40 + i as u64));
                if !turbulent {
                    spec.intensity_u = 0.0;
                    spec.intensity_w = 0.0;
                }
                spec.noise_fraction = noise;
                let rec = match shared {
                    Some(seed) => case_record(label, &[], turbulent, seed),
                    None => Arc::new(synthesize(&spec).unwrap()),
                };
                spec.noise_fraction = 0.0;
                let clean = synthesize(&spec).unwrap();
                let floor = if shared == Some(CONTROL_2_2_SEED) {
                    control_2_2().noise_floor.clone()
                } else {
                    noise_floor_of(&truth, std::slice::from_ref(&*rec), &Options::default())
                        .unwrap()
                };
                for ((name, y), (_, c)) in rec.channels.iter().zip(&clean.channels) {
                    let held = (0.6 * y.len() as f64) as usize..y.len();
                    let e: Vec<f64> = y[held.clone()]
                        .iter()
                        .zip(&c[held.clone()])
                        .map(|(a, b)| a - b)
                        .collect();
                    let injected = aerodeck::signal::stats(&e).std;
                    let f = floor.channels.iter().find(|f| &f.channel == name).unwrap();
                    let ratio = f.noise_std / injected;
                    rows.push(format!(
                        "{label:22} turb={turbulent:5} noise {:.0} % {name:5}: fitted/injected σ {ratio:.3} ± {:.3} (corner {:?} Hz, free bins {:.2})",
                        100.0 * noise,
                        f.noise_std_error / injected,
                        f.noise.and_then(|m| m.corner_hz()),
                        f.free_bin_fraction
                    ));
                    // within three of the fit's own standard errors (the groups' χ²₂
                    // scatter and the pole's profile, see NoiseModel::ln_variance_sd)
                    let rel = f.noise_std_error / f.noise_std;
                    z2.push(((ratio - 1.0) / rel).powi(2));
                    if (ratio - 1.0).abs() > 3.0 * rel {
                        wrong.push(rows.last().unwrap().clone());
                    }
                }
            }
        }
    }
    eprintln!("{}", rows.join("\n"));
    assert!(wrong.is_empty(), "{wrong:#?}");
    // and the errors are not inflated (nor too small): the mean squared standardised
    // deviation of N rows is 1 within three of its standard deviations √(2/N) (χ²₁ rows)
    let n = z2.len() as f64;
    let mean = z2.iter().sum::<f64>() / n;
    assert!(
        (mean - 1.0).abs() <= 3.0 * (2.0 / n).sqrt(),
        "mean squared standardised deviation {mean:.3} over {n} rows"
    );
}

/// The failures: harmonic-only records of tests 1-3, 2-1 (slow-angle schedule
/// hidden) and 1-4, 2-2 (a mode frequency changed) are named, and the gap after is within
/// the noise floor plus a point (the floor's own statistical error on 100 s is ~1 %).
#[test]
fn harmonic_gusts_of_both_configurations_name_the_hidden_effect() {
    let schedule = || vec!["aero.rm.schedule_on_slow_angle=false".to_string()];
    let cases: [(&str, Vec<String>, Vec<String>, &str); 3] = [
        (
            "bb3t-c1-test1-3",
            vec![],
            schedule(),
            "aoa-dependent-unsteady-forces",
        ),
        (
            "bb3t-c2-test2-1",
            vec![],
            schedule(),
            "aoa-dependent-unsteady-forces",
        ),
        (
            "bb3t-c1-test1-4",
            vec!["structure.frequency.z=2.0".into()],
            vec![],
            "structural-frequency",
        ),
    ];
    let mut wrong = Vec::new();
    for (case, t, m, effect) in cases {
        let r = case_diagnosis(case, &t, &m, false, HARMONIC_SEED);
        let ok = r.verdict == Verdict::EffectsFound
            && names(&r) == vec![effect]
            && r.gap_after.overall_gap_percent <= r.noise_floor_percent + 1.0;
        if !ok {
            wrong.push(format!(
                "{case}: {} {:?} gap {:.2} → {:.2} %, floor {:.2} %",
                r.verdict.as_str(),
                names(&r),
                r.gap_before.overall_gap_percent,
                r.gap_after.overall_gap_percent,
                r.noise_floor_percent
            ));
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
}

/// Turbulent record of another gust family (1-1): the slow-angle schedule hidden is named.
#[test]
fn turbulent_record_names_the_slow_angle_schedule() {
    let r = case_diagnosis(
        "bb3t-c1-test1-1",
        &[],
        &["aero.rm.schedule_on_slow_angle=false".into()],
        true,
        22,
    );
    assert_eq!(names(&r), vec!["aoa-dependent-unsteady-forces"]);
}

/// The test 2-2 case, f_θ 2.08 → 2.15 Hz on harmonic gusts.
#[test]
fn harmonic_test2_2_frequency_shift_is_named() {
    let r = case_diagnosis(
        "bb3t-c2-test2-2",
        &["structure.frequency.theta=2.15".into()],
        &[],
        false,
        21,
    );
    assert_eq!(names(&r), vec!["structural-frequency"]);
    assert!(r.gap_after.overall_gap_percent <= r.noise_floor_percent + 1.0);
}

/// Test 1-3 (13.3 m/s) without the B1 rate correction flutters within 3.3 s, while the
/// record (the shared harmonic 1-3 control record: truth = the case) is bounded. The
/// workflow reports the divergence, scores the candidates against the record's own
/// variance, keeps those that stay bounded and names the B1 correction, with the gap after
/// within the floor + 1 point (the floor's statistical error, as above).
#[test]
fn b1_rate_correction_stabilising_a_diverging_model_is_named() {
    let r = case_diagnosis(
        "bb3t-c1-test1-3",
        &[],
        &["aero.qstc.b1_correction=false".into()],
        false,
        HARMONIC_SEED,
    );
    assert_eq!(
        r.given_model_diverges.len(),
        1,
        "{:?}",
        r.given_model_diverges
    );
    let d = &r.given_model_diverges[0];
    assert!(d.time_s.is_finite() && d.time_s > 0.0, "{d:?}");
    assert_eq!(r.verdict, Verdict::EffectsFound);
    assert_eq!(names(&r), vec!["b1-rate-correction"]);
    assert!(r.noise_floor.is_determined());
    assert!(r.gap_after.overall_gap_percent <= r.noise_floor_percent + 1.0);
}

/// A given model no candidate can stabilise (its divergence angle below the measured
/// response's static angle, so every model diverges at once): `unexplained`, with the
/// divergence as the evidence, and nothing non-finite in the report.
#[test]
fn a_diverging_model_no_candidate_stabilises_is_unexplained() {
    let rec = case_record("bb3t-c1-test1-3", &[], false, HARMONIC_SEED);
    let model = cases::get("bb3t-c1-test1-3")
        .unwrap()
        .with_overrides(&["run.divergence_angle=0.0001".to_string()])
        .unwrap();
    let r = diagnose(&model, std::slice::from_ref(&*rec), &Options::default()).unwrap();
    show("no candidate stabilises", &r);
    assert_eq!(r.verdict, Verdict::Unexplained);
    assert!(r.missing_effects.is_empty(), "{:?}", names(&r));
    assert!(!r.given_model_diverges.is_empty());
    assert!(
        r.unexplained_evidence
            .iter()
            .any(|e| e.statistic == "no candidate stabilises the model"),
        "{:?}",
        r.unexplained_evidence
    );
    // serde_json writes a non-finite number as null: every number of the report is finite
    fn finite(v: &serde_json::Value) -> bool {
        match v {
            serde_json::Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
            serde_json::Value::Array(a) => a.iter().all(finite),
            serde_json::Value::Object(o) => o.iter().all(|(k, x)| {
                // the optional fields (None is null)
                ["effect", "noise", "switch", "mode_frequency_hz"].contains(&k.as_str())
                    || finite(x)
            }),
            serde_json::Value::Null => false,
            _ => true,
        }
    }
    assert!(
        finite(&serde_json::to_value(&r).unwrap()),
        "{}",
        serde_json::to_string(&r).unwrap()
    );
}

/// Controls (truth = model): within the floor, turbulent and harmonic-only.
#[test]
fn controls_of_both_configurations_are_within_the_floor() {
    for (case, turbulent) in [("bb3t-c2-test2-2", true), ("bb3t-c1-test1-9", false)] {
        let r = if turbulent {
            control_2_2().clone()
        } else {
            case_diagnosis(case, &[], &[], turbulent, 23)
        };
        assert_eq!(r.verdict, Verdict::NoMissingEffect, "{case}");
        assert!(
            r.gap_before.overall_gap_percent.powi(2)
                <= r.noise_floor_percent.powi(2) * r.noise_floor.tolerance_factor,
            "{case}"
        );
    }
}

/// The simulator's own `timeseries.csv` fed back as the record: no missing effect, a finite
/// gap, and the restrained (constant) `y` channel left out with a note, never NaN.
#[test]
fn own_simulation_fed_back_is_no_missing_effect() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("sim");
    let (code, _, stderr) = cli(&[
        "simulate",
        "--case",
        "bb3t-c1-test1-3",
        "--duration",
        "90",
        "--out",
        sim.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let out = dir.path().join("diag");
    let (code, stdout, stderr) = cli(&[
        "diagnose",
        "--measured",
        sim.join("timeseries.csv").to_str().unwrap(),
        "--case",
        "bb3t-c1-test1-3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stdout.contains("NaN"), "{stdout}");
    let text = std::fs::read_to_string(out.join("report.json")).unwrap();
    assert!(!text.contains("NaN"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["verdict"], "no-missing-effect", "{stdout}");
    assert!(json["gap_before"]["overall_gap_percent"]
        .as_f64()
        .unwrap()
        .is_finite());
    assert!(json["noise_floor_percent"].as_f64().unwrap().is_finite());
    let left = json["records"][0]["channels_left_out"].as_array().unwrap();
    assert!(
        left.iter().any(|c| c.as_str().unwrap().starts_with("y:")),
        "{left:?}"
    );
    assert!(stderr.contains("channel `y` left out"), "{stderr}");
}

/// A 60 s turbulent record with 1 % sensor noise (truth = model, test 1-3): its ~1500
/// held-out samples at 50 Hz leave response-free bins only above the noise corner, so the
/// floor's own standard error (≥ 45 % of ln F² on such records, seeds 1–3 at 1 and 5 %
/// noise) puts its lower three-standard-error bound below what the block resolves
/// (6/√N_eff ≈ 30 %): the floor is undetermined. Every candidate is still fitted, none
/// (and no pair) closes half the gap, and the verdict says the record cannot tell, and why.
#[test]
fn short_turbulent_record_is_inconclusive() {
    let cfg = cases::get("bb3t-c1-test1-3").unwrap();
    let mut spec = TruthSpec::new(cfg.clone(), 60.0, 0.02, 1);
    spec.noise_fraction = 0.01;
    let r = diagnose(&cfg, &[synthesize(&spec).unwrap()], &Options::default()).unwrap();
    show("short turbulent control", &r);
    assert_eq!(r.verdict, Verdict::Inconclusive);
    assert!(!r.noise_floor.is_determined());
    assert!(r.missing_effects.is_empty(), "{:?}", names(&r));
    let candidates: Vec<&str> = aerodeck::diagnose::EFFECTS
        .iter()
        .filter(|e| e.is_candidate(&cfg))
        .map(|e| e.name())
        .collect();
    // each single once (pairs of them follow when none qualifies, `with` set)
    let fitted: Vec<&str> = r
        .trials
        .iter()
        .filter(|t| t.with.is_none())
        .map(|t| t.name)
        .collect();
    assert_eq!(fitted.len(), candidates.len(), "{fitted:?}");
    assert!(candidates.iter().all(|c| fitted.contains(c)), "{fitted:?}");
    let note = r
        .notes
        .iter()
        .find(|n| n.contains("is undetermined"))
        .unwrap_or_else(|| panic!("no note explains the verdict: {:#?}", r.notes));
    assert!(
        note.contains("`z`") || note.contains("`theta`"),
        "the note names no channel: {note}"
    );
    assert!(note.contains("longer record"), "{note}");
}

/// Records whose noise carries most of the measured variance cannot validate the model:
/// a control in still air (V = 0.1 m/s: no aerodynamic force, only the equilibrium's
/// numerical transient of ~1e-8 m, gone before the held-out block) and a control at the
/// case's speed with sensor noise 1.5 times the response (F² = 1.5²/(1 + 1.5²) = 0.69):
/// both gaps are within their floors, and both are `inconclusive` with the reason, not
/// `no-missing-effect`.
#[test]
fn records_dominated_by_noise_are_inconclusive() {
    let case = "bb3t-c1-test1-4";
    let still = vec!["wind.mean_speed=0.1".to_string()];
    for (label, sets, noise, reason) in [
        ("still air", still, 0.03, "still air"),
        (
            "noise 1.5 × response",
            vec![],
            1.5,
            "larger than the model's response",
        ),
    ] {
        let truth = cases::get(case).unwrap().with_overrides(&sets).unwrap();
        let mut spec = TruthSpec::new(truth.clone(), 160.0, 0.02, 31);
        (spec.intensity_u, spec.intensity_w) = (0.0, 0.0);
        spec.noise_fraction = noise;
        let rec = synthesize(&spec).unwrap();
        let r = diagnose(&truth, &[rec], &Options::default()).unwrap();
        show(label, &r);
        let f2 = (r.noise_floor_percent / 100.0).powi(2);
        assert!(f2 > 0.5, "{label}: floor {:.2} %", r.noise_floor_percent);
        assert_eq!(r.verdict, Verdict::Inconclusive, "{label}");
        assert!(r.missing_effects.is_empty(), "{label}");
        assert!(
            r.notes.iter().any(|n| n.contains(reason)),
            "{label}: {:?}",
            r.notes
        );
    }
}
