//! The assembled sections (structure + QSTC + RMs) are stable wherever nothing physical is
//! unstable: every eigenvalue in the left half-plane from 0.1 m/s to 0.95 of the flutter
//! speed, in-wind free decays that decay, a user's deck (Great Belt, IABSE 11c) identified
//! with default options stable below its flutter speed, and the identification cache.

use aerodeck::aero::derivatives::motion_transfer;
use aerodeck::analysis::flutter::{self, UNSTABLE_REAL_PART};
use aerodeck::analysis::pk::FlutterSection;
use aerodeck::analysis::{model_at, rm_check};
use aerodeck::config::Config;
use aerodeck::rheology::cache::{identify_cached_in, path_in, CacheOutcome};
use aerodeck::rheology::identify::FitOptions;

fn case(name: &str, sets: &[&str]) -> Config {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    aerodeck::cases::get(name)
        .expect("built-in case")
        .with_overrides(&sets)
        .unwrap()
}

/// IABSE TG3.1 step 11c (model-spec §8): the built-in 3-DOF Great Belt case (dataset
/// `greatbelt`, no shipped RMs), RMs from `parameters`.
fn greatbelt(parameters: &std::path::Path) -> Config {
    case(
        "iabse-11c",
        &[&format!(
            "aero.rm.parameters={:?}",
            parameters.display().to_string()
        )],
    )
}

/// p-k flutter speed [m/s] of the tabulated derivatives (no RM): the reference.
fn pk_flutter(cfg: &Config, top: f64) -> f64 {
    let speeds: Vec<f64> = (1..=200).map(|k| top * k as f64 / 200.0).collect();
    rm_check::reference_flutter(cfg, &speeds)
        .unwrap()
        .expect("p-k flutter below the top of the scan")
        .speed
}

/// Largest real part of every eigenvalue [1/s] over 0.1 m/s … 0.95 V_f, with the speed.
fn worst_below(cfg: &Config, v_flutter: f64, n: usize) -> (f64, f64) {
    (0..n)
        .map(|k| 0.1 + (0.95 * v_flutter - 0.1) * k as f64 / (n - 1) as f64)
        .map(|v| {
            let e = flutter::eigenvalues_at(cfg, v).unwrap();
            (e[0].real_part, v)
        })
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

/// The shipped sections: name, configuration, top of the p-k scan [m/s].
fn shipped_decks() -> [(&'static str, Config, f64); 4] {
    [
        ("bb3t config 1", case("bb3t-c1-decay", &[]), 30.0),
        ("bb3t config 2", case("bb3t-c2-decay", &[]), 30.0),
        (
            "bb3nt config 2",
            case(
                "bb3t-c2-decay",
                &["aero.dataset=\"bb3nt\"", "structure.mounting_angle_deg=0.0"],
            ),
            30.0,
        ),
        ("flat plate 11a", case("iabse-11a", &[]), 150.0),
    ]
}

/// Flutter speed [m/s] of the RM section of `cfg` (every eigenvalue, 120 speeds from 0.1 m/s
/// to 1.2 × the p-k speed `pk`), with its unstable intervals printed.
fn rm_flutter(name: &str, cfg: &Config, pk: f64) -> f64 {
    let speeds: Vec<f64> = (0..120)
        .map(|k| 0.1 + (1.2 * pk - 0.1) * k as f64 / 119.0)
        .collect();
    let f = flutter::find(cfg, &speeds, 0.01).unwrap();
    println!(
        "{name}: RM section flutter {:.3} m/s, p-k {pk:.3} m/s, intervals {:?}",
        f.flutter_speed,
        f.intervals
            .iter()
            .map(|i| (i.onset, i.end))
            .collect::<Vec<_>>()
    );
    f.flutter_speed
}

/// Per shipped deck: name, configuration, p-k and RM flutter speeds [m/s]; computed once
/// for the two tests that use them.
type DeckFlutter = (&'static str, Config, f64, f64);

fn deck_flutter() -> &'static [DeckFlutter] {
    static DECKS: std::sync::OnceLock<Vec<DeckFlutter>> = std::sync::OnceLock::new();
    DECKS.get_or_init(|| {
        shipped_decks()
            .into_iter()
            .map(|(name, cfg, top)| {
                let pk = pk_flutter(&cfg, top);
                let rm = rm_flutter(name, &cfg, pk);
                (name, cfg, pk, rm)
            })
            .collect()
    })
}

/// Every eigenvalue of the shipped sections in the left half-plane from 0.1 m/s to 0.95 of
/// the flutter speed (the RM section's own, from the full-eigenvalue scan), swept on 60
/// speeds (≈ 0.2 m/s apart for bb3t: finer than the 1.0–2.1 m/s band that was unstable).
#[test]
fn every_eigenvalue_stable_from_0_1_ms_to_0_95_of_flutter() {
    for (name, cfg, _, v_flutter) in deck_flutter() {
        let (re, v) = worst_below(cfg, *v_flutter, 60);
        println!("{name}: largest Re λ {re:+.3e} 1/s (at {v:.2} m/s) below 0.95 V_F");
        assert!(
            re <= UNSTABLE_REAL_PART,
            "{name}: Re λ = {re:+.3e} 1/s at {v:.2} m/s"
        );
    }
}

/// The RM section's flutter speed (every eigenvalue) agrees with p-k on the tabulated
/// derivatives within 3 % (the RM fit's documented accuracy on flutter being ≤ 1 %).
#[test]
fn rm_flutter_speed_within_3_percent_of_pk_from_the_tables() {
    let mut off = Vec::new();
    for &(name, _, pk, rm) in deck_flutter() {
        if (rm / pk - 1.0).abs() >= 0.03 {
            off.push(format!("{name}: RM {rm:.3} vs p-k {pk:.3} m/s"));
        }
    }
    assert!(off.is_empty(), "{off:?}");
}

/// Peak |x| [m or rad] of `x` over the samples where `t` is in [a, b) [s].
fn peak(t: &[f64], x: &[f64], a: f64, b: f64) -> f64 {
    t.iter()
        .zip(x)
        .filter(|(ti, _)| **ti >= a && **ti < b)
        .map(|(_, xi)| xi.abs())
        .fold(0.0, f64::max)
}

/// In-wind free decay at 1.2 and 2 m/s of bb3t configurations 1 and 2, bb3nt (on
/// configuration 2) and the IABSE 11a flat plate (before: bb3t configuration 1 diverged at
/// 38.9 s at 1.2 m/s and grew 50× in 120 s at 2 m/s): the oscillation about the equilibrium
/// decays from the first sixth of the run to the last. bb3t/bb3nt: 60 s, f 1.4–2.4 Hz,
/// ξ ≈ 0.4–0.6 %, the structural damping alone takes the amplitude over 50 s to
/// exp(−2.2…−3.0) ≈ 0.05–0.11; flat plate: 600 s, f 0.10 / 0.278 Hz, ξ 0.3 %: exp(−0.94) ≈
/// 0.39 in heave (plus its aerodynamic damping, ζ ≈ 0.5–0.8 % at these speeds) and
/// exp(−2.6) in torsion. Asserting < 0.5 leaves room for a lower aerodynamic damping, never
/// growth.
#[test]
fn in_wind_free_decay_decays_at_1_2_and_2_ms() {
    let bb3nt = ["aero.dataset=\"bb3nt\"", "structure.mounting_angle_deg=0.0"];
    let flat_plate = [
        "wind.turbulence.intensity_u=0.0",
        "wind.turbulence.intensity_w=0.0",
        "structure.initial_offset.z=0.3",
        "structure.initial_offset.theta=0.01",
        "run.duration=600.0",
        "run.dt=0.05",
    ];
    let decks: [(&str, &str, &[&str]); 4] = [
        ("bb3t config 1", "bb3t-c1-decay", &[]),
        ("bb3t config 2", "bb3t-c2-decay", &[]),
        ("bb3nt config 2", "bb3t-c2-decay", &bb3nt),
        ("flat plate 11a", "iabse-11a", &flat_plate),
    ];
    for (deck, name, sets) in decks {
        for v in [1.2, 2.0] {
            let speed = format!("wind.mean_speed={v}");
            let mut sets = sets.to_vec();
            sets.push(&speed);
            let cfg = case(name, &sets);
            let out = aerodeck::run::run(&cfg, None).unwrap();
            let t = out.series.channel("time").unwrap();
            let end = cfg.run.duration;
            for dof in ["z", "theta"] {
                let x = out.series.channel(dof).unwrap();
                let x_end = *x.last().unwrap();
                assert!(x.iter().all(|xi| xi.is_finite()), "{deck} {dof} at {v} m/s");
                // about the final (equilibrium) value: the static deflection is not decay
                let dev: Vec<f64> = x.iter().map(|xi| xi - x_end).collect();
                let first = peak(t, &dev, 0.0, end / 6.0);
                let last = peak(t, &dev, 5.0 * end / 6.0, end);
                println!("{deck} {v} m/s {dof}: peak {first:.3e} in the first sixth, {last:.3e} in the last");
                assert!(
                    last < 0.5 * first,
                    "{deck} {dof} at {v} m/s: {first:.3e} -> {last:.3e}"
                );
            }
        }
    }
}

/// The Great Belt section (built-in dataset `greatbelt`, no shipped RMs) identified with default
/// options through the cache: stored on the first call, read back unchanged on the second,
/// keyed elsewhere when the dataset's content changes; and with those RMs every eigenvalue
/// is stable from 0.1 m/s to 0.95 of its flutter speed, which is within 5 % of p-k (the
/// derivatives are given at 7 points only, V* 5–35), and the acceptance check passes.
#[test]
fn greatbelt_identified_by_default_is_stable_below_flutter_and_cached() {
    let dir = tempfile::tempdir().unwrap();
    let ds = aerodeck::dataset::load("greatbelt").unwrap();
    let options = FitOptions::default();
    let (params, first) =
        identify_cached_in(Some(dir.path()), &ds, &options, &mut |_, _| {}).unwrap();
    assert_eq!(first, CacheOutcome::Stored);
    let (again, second) =
        identify_cached_in(Some(dir.path()), &ds, &options, &mut |_, _| {}).unwrap();
    assert_eq!(second, CacheOutcome::Hit);
    assert_eq!(params, again);
    let mut changed = ds.clone();
    changed.flutter_derivatives[0].values[0][6] += 0.01; // h1 at V* = 5
    assert_ne!(
        path_in(dir.path(), &ds, &options),
        path_in(dir.path(), &changed, &options)
    );
    assert!(
        !path_in(dir.path(), &changed, &options).exists(),
        "changed content must miss the cache"
    );

    let cfg = greatbelt(&path_in(dir.path(), &ds, &options));
    let pk = pk_flutter(&cfg, 120.0);
    let speeds: Vec<f64> = (0..100)
        .map(|k| 0.1 + (1.2 * pk - 0.1) * k as f64 / 99.0)
        .collect();
    let f = flutter::find(&cfg, &speeds, 0.05).unwrap();
    println!(
        "Great Belt: RM flutter {:.2} m/s ({:?}), p-k {pk:.2} m/s",
        f.flutter_speed, f.mode
    );
    assert!(
        (f.flutter_speed / pk - 1.0).abs() < 0.05,
        "RM {} vs p-k {pk}",
        f.flutter_speed
    );
    let (re, v) = worst_below(&cfg, f.flutter_speed, 60);
    assert!(
        re <= UNSTABLE_REAL_PART,
        "Re λ = {re:+.3e} 1/s at {v:.2} m/s"
    );
    let check = rm_check::check(&cfg).unwrap();
    assert!(check.passed(), "{:?}", check.spurious);
}

/// IABSE 11a: the flutter speed of the flat-plate RM section (every eigenvalue) within 0.5 %
/// of the p-k solution on the exact Theodorsen derivatives (closed form, no table), for both
/// flat-plate datasets (their motion terms are fitted separately). 0.5 %: the issue's
/// requirement; the motion fits are within 1.8 % (data/rm/flat-plate*-errors.csv) and the
/// flutter speed moves far less than the transfer functions' error.
#[test]
fn flat_plate_rm_flutter_within_half_a_percent_of_exact_theodorsen() {
    use aerodeck::aero::theodorsen::flat_plate_derivatives;
    for dataset in ["flat-plate-davenport", "flat-plate"] {
        let cfg = case("iabse-11a", &[&format!("aero.dataset={dataset:?}")]);
        let m = model_at(&cfg, 0.0).unwrap();
        let section = FlutterSection {
            structure: m.structure,
            chord: m.aero.qstc.chord,
            air_density: m.aero.qstc.air_density,
            length: m.aero.qstc.length,
        };
        let exact = |vstar: f64| motion_transfer(&flat_plate_derivatives(vstar), vstar);
        let speeds: Vec<f64> = (1..=150).map(|k| k as f64).collect();
        let pk = section.pk_flutter(&exact, &speeds, 1e-4).unwrap().speed;
        let rm = flutter::find(&cfg, &speeds, 0.01).unwrap().flutter_speed;
        println!("{dataset}: RM section {rm:.3} m/s, exact Theodorsen p-k {pk:.3} m/s");
        assert!(
            (rm / pk - 1.0).abs() < 5e-3,
            "{dataset}: RM {rm} vs {pk} m/s"
        );
    }
}

/// `aerodeck identify` and its report, run on the flat plate (2.5 s each).
fn identify_report(dir: &std::path::Path, args: &[&str]) -> (i32, String, serde_json::Value) {
    let out_file = dir.join("fp.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aerodeck"))
        .args(["identify", "--case", "iabse-11a", "--out"])
        .arg(&out_file)
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    let report = std::fs::read_to_string(dir.join("fp-report.json")).unwrap();
    (
        out.status.code().unwrap_or(-1),
        stderr,
        serde_json::from_str(&report).unwrap(),
    )
}

/// A fit that misses its error target says so: with at most 2 states per term the
/// flat plate's motion terms stay above 10 % (they need 2-4 states for 2 %), so a 0.5 %
/// target is missed: a warning on stderr naming the worst error and the target, quality
/// bit 1 in the report, and still exit 0 (the section is stable: the parameters are usable).
/// A 20 % target with the same fit is met: no warning, quality 0.
#[test]
fn identify_missing_its_error_target_warns_and_sets_quality() {
    let dir = tempfile::tempdir().unwrap();
    let (code, stderr, report) = identify_report(
        dir.path(),
        &["--max-states", "2", "--error-target", "0.005"],
    );
    assert_eq!(code, 0, "{stderr}");
    let worst = report["worst_error"].as_f64().unwrap();
    assert!(worst > 0.005, "worst error {worst}");
    assert_eq!(report["quality"].as_u64().unwrap() & 1, 1, "{report}");
    assert!(
        stderr.contains("warning") && stderr.contains("misses the 0.50 % target"),
        "{stderr}"
    );

    let (code, stderr, report) =
        identify_report(dir.path(), &["--max-states", "2", "--error-target", "0.2"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(report["worst_error"].as_f64().unwrap() <= 0.2);
    assert_eq!(report["quality"].as_u64().unwrap(), 0, "{report}");
    assert!(!stderr.contains("warning"), "{stderr}");
}

/// The Great Belt section identified for its structure, `aerodeck identify --case iabse-11c`
/// (a deck the flutter anchor was not developed on: 7 derivative points, V* 5–35, 3 DOF):
/// the report names the anchor, the RM flutter speed (every eigenvalue) is within 1 % of p-k
/// on the tables (the anchor gives the RMs the tables' transfer functions at the flutter
/// frequency; 1 %: the agreement), and every eigenvalue is stable from 0.1 m/s to
/// 0.95 of it.
#[test]
fn greatbelt_identified_for_its_structure_flutters_at_the_pk_speed() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("greatbelt.toml");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_aerodeck"))
        .args(["identify", "--case", "iabse-11c", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("anchoring the motion terms"), "{stdout}");
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("greatbelt-report.json")).unwrap(),
    )
    .unwrap();
    assert!(
        report["flutter_anchor_vstar"].as_f64().unwrap() > 0.0,
        "{report}"
    );

    let cfg = greatbelt(&file);
    let pk = pk_flutter(&cfg, 120.0);
    let rm = rm_flutter("Great Belt (anchored)", &cfg, pk);
    assert!((rm / pk - 1.0).abs() < 0.01, "RM {rm} vs p-k {pk} m/s");
    let (re, v) = worst_below(&cfg, rm, 60);
    assert!(
        re <= UNSTABLE_REAL_PART,
        "Re λ = {re:+.3e} 1/s at {v:.2} m/s"
    );
}
