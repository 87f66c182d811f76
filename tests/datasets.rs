//! Built-in datasets: load and validate, and honour the numbers they are built from.

use aerodeck::aero::derivatives::{qstc_derivatives, Admittances, FlutterDerivatives};
use aerodeck::aero::theodorsen::flat_plate_derivatives;
use aerodeck::aero::{B1Lengths, StaticCoefficients};
use aerodeck::dataset::{builtin_names, load, Dataset, Provenance};
use std::f64::consts::PI;

fn rad(a: f64) -> f64 {
    a.to_radians()
}

/// |x − printed| within half a unit of the last printed digit (`decimals` decimals), plus
/// 1e-9 for the 10-decimal rounding of the files.
fn assert_printed(x: f64, printed: f64, decimals: i32, what: &str) {
    let tol = 0.5 * 10f64.powi(-decimals) + 1e-9;
    assert!(
        (x - printed).abs() <= tol,
        "{what}: {x} vs printed {printed} (±{tol})"
    );
}

#[test]
fn every_builtin_loads_validates_and_is_labelled() {
    for name in builtin_names() {
        let ds: Dataset = load(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(ds.name, name);
        assert!(!ds.source.is_empty());
        assert!(!ds.flutter_derivatives.is_empty(), "{name} has derivatives");
        FlutterDerivatives::new(&ds.flutter_derivatives).unwrap();
        if !ds.admittances.is_empty() {
            Admittances::new(&ds.admittances).unwrap();
        }
    }
}

#[test]
fn bb3t_static_table_honours_table_2_2() {
    let ds = load("bb3t").unwrap();
    let sc = StaticCoefficients::from_table(&ds.static_coefficients);
    // Table 2.2 at 0, 3, 5, 6°: K_L + C_D, K_L, K_M (printed decimals 3, 3/2, 3)
    let rows = [
        (0.0, 3.288, 3.25, 2, 1.095),
        (3.0, 5.239, 5.201, 3, 1.448),
        (5.0, 5.993, 5.946, 3, 1.481),
        (6.0, 6.524, 6.467, 3, 1.499),
    ];
    for (a, kl_cd, kl, kl_dec, km) in rows {
        let c = sc.at(rad(a));
        assert!(!c.outside);
        assert_printed(c.lift_slope, kl, kl_dec, &format!("K_L({a})"));
        assert_printed(c.lift_slope + c.drag, kl_cd, 3, &format!("K_L+C_D({a})"));
        assert_printed(c.moment_slope, km, 3, &format!("K_M({a})"));
        assert_printed(c.drag, kl_cd - kl, 3, &format!("C_D({a})"));
    }
    assert_printed(sc.at(rad(3.0)).moment, 0.0, 3, "C_M(3°)");
    // the table spans the gust-test angles −0.5°..7° with margin
    let (lo, hi) = sc.range();
    assert!(lo <= rad(-6.0) + 1e-12 && hi >= rad(12.0) - 1e-12);
    assert!(ds
        .static_coefficients
        .provenance
        .iter()
        .all(|p| *p == Provenance::Reconstructed));
}

#[test]
fn bb3t_b1_honours_table_2_2_products() {
    let ds = load("bb3t").unwrap();
    let sc = StaticCoefficients::from_table(&ds.static_coefficients);
    let b1 = B1Lengths::from_table(&ds.b1, ds.chord);
    for (a, z_prod, th_prod) in [
        (0.0, -1.007, 0.541),
        (3.0, -0.232, 0.8313),
        (6.0, 11.724, 1.895),
    ] {
        let c = sc.at(rad(a));
        let [_, bz, bt] = b1.at(rad(a)).map(|x| x / ds.chord);
        let dec = if th_prod == 0.8313 { 4 } else { 3 };
        assert_printed(
            (c.lift_slope + c.drag) * bz,
            z_prod,
            3,
            &format!("(K_L+C_D)B1z/B({a})"),
        );
        assert_printed(
            c.moment_slope * bt,
            th_prod,
            dec,
            &format!("K_M B1θ/B({a})"),
        );
    }
}

#[test]
fn bb3t_derivatives_honour_tables_2_3_2_4_and_chapter_3() {
    let ds = load("bb3t").unwrap();
    let fd = FlutterDerivatives::new(&ds.flutter_derivatives).unwrap();
    assert_eq!(fd.angles_deg(), vec![0.0, 3.0, 5.0, 6.0]);
    let stiff = PI / 2.0 * (2.0 * PI / 25.0f64).powi(2); // (π/2)K² at V* = 25
    let nan = f64::NAN;
    // (angle, h1, h2, h3, h4·(π/2)K², a1, a2, a3, a4·(π/2)K²); NaN = "(−)" in the thesis
    let tables = [
        (
            0.0,
            [2.833, -0.8672, 2.894, -0.2334],
            [0.982, 0.485, 1.032, -0.1072],
        ),
        (
            3.0,
            [3.173, -0.141, 3.181, -0.1510],
            [1.007, 0.5778, 1.031, -0.0709],
        ),
        (5.0, [nan, 5.579, 4.758, nan], [nan, 1.07, 1.293, nan]),
        (
            6.0,
            [6.523, 11.72, 5.483, -0.6370],
            [1.890, 2.389, 1.541, -0.1749],
        ),
    ];
    let decimals = |x: f64| -> i32 {
        let s = format!("{x}");
        s.split('.').nth(1).map(|f| f.len() as i32).unwrap_or(0)
    };
    for (a, h, am) in tables {
        let d = fd.at(25.0, rad(a));
        for (i, (&printed, idx)) in h
            .iter()
            .chain(am.iter())
            .zip([6, 7, 8, 9, 12, 13, 14, 15])
            .enumerate()
        {
            if printed.is_nan() {
                continue;
            }
            let x = if i % 4 == 3 { d[idx] * stiff } else { d[idx] };
            assert_printed(
                x,
                printed,
                decimals(printed),
                &format!("derivative {idx} at {a}°, V*=25"),
            );
        }
    }
    // chapter 3 at V* = 5.17: h1 2.8 (0°) → 2.0–2.2 (6°); a2 0.35 → 0.66–0.70
    assert_printed(fd.at(5.17, 0.0)[6], 2.8, 1, "h1(5.17, 0°)");
    assert_printed(fd.at(5.17, 0.0)[13], 0.35, 2, "a2(5.17, 0°)");
    let d6 = fd.at(5.17, rad(6.0));
    assert!((2.0..=2.2).contains(&d6[6]), "h1(5.17, 6°) = {}", d6[6]);
    assert!((0.66..=0.70).contains(&d6[13]), "a2(5.17, 6°) = {}", d6[13]);
    let adm = Admittances::new(&ds.admittances).unwrap();
    assert_printed(adm.at(5.17, 0.0)[3].norm(), 2.8, 1, "|χ_zw|(5.17, 0°)");
    assert_printed(adm.at(5.17, rad(6.0))[3].norm(), 2.1, 1, "|χ_zw|(5.17, 6°)");
}

#[test]
fn bb3t_high_vstar_end_is_the_qstc_limit() {
    // Last knot: QSTC limits of the file's own static table and B1 (so the RM difference
    // vanishes there); B1 ratio = h2/h1 at the highest V* (eq. 1-52). Rounding of the
    // files to 10 decimals: 1e-8.
    let ds = load("bb3t").unwrap();
    let sc = StaticCoefficients::from_table(&ds.static_coefficients);
    let b1 = B1Lengths::from_table(&ds.b1, 1.0);
    let fd = FlutterDerivatives::new(&ds.flutter_derivatives).unwrap();
    let adm = Admittances::new(&ds.admittances).unwrap();
    for a in [0.0, 3.0, 5.0, 6.0] {
        let (_, vmax) = fd.vstar_range(rad(a));
        let lim = qstc_derivatives(&sc.at(rad(a)), b1.at(rad(a)));
        let d = fd.at(vmax, rad(a));
        for j in 0..18 {
            assert!(
                (d[j] - lim[j]).abs() < 1e-8,
                "{a}° derivative {j}: {} vs {}",
                d[j],
                lim[j]
            );
        }
        let chi = adm.at(vmax, rad(a));
        let c = sc.at(rad(a));
        assert!((chi[3].re - (c.lift_slope + c.drag)).abs() < 1e-8 && chi[3].im.abs() < 1e-8);
        assert!((chi[5].re - c.moment_slope).abs() < 1e-8);
    }
}

#[test]
fn flat_plate_matches_theodorsen_and_thin_aerofoil_theory() {
    let ds = load("flat-plate").unwrap();
    let fd = FlutterDerivatives::new(&ds.flutter_derivatives).unwrap();
    let s = &ds.flutter_derivatives[0];
    // at the knots: 10-decimal rounding of the file
    for (v, row) in s.reduced_velocity.iter().zip(&s.values) {
        let exact = flat_plate_derivatives(*v);
        for j in 0..18 {
            assert!((row[j] - exact[j]).abs() < 1e-9, "V*={v} [{j}]");
        }
    }
    // between knots the PCHIP interpolation error of these smooth curves stays below 1 %
    for v in [1.05, 1.65, 4.5, 11.0, 22.5, 37.5] {
        let (d, exact) = (fd.at(v, 0.0), flat_plate_derivatives(v));
        for j in [6, 7, 8, 12, 13, 14] {
            assert!(
                (d[j] - exact[j]).abs() < 0.01 * exact[j].abs().max(0.1),
                "V*={v} [{j}]: {} vs {}",
                d[j],
                exact[j]
            );
        }
    }
    let sc = StaticCoefficients::from_table(&ds.static_coefficients);
    let c = sc.at(rad(4.0));
    assert!(
        (c.lift_slope - 2.0 * PI).abs() < 1e-8
            && (c.moment_slope - PI / 2.0).abs() < 1e-8
            && c.drag == 0.0
    );
}

#[test]
fn bb3nt_derivatives_equal_the_csv() {
    let csv = include_str!("../data/bb3-no-train-0deg-flutter-derivatives.csv");
    let ds = load("bb3nt").unwrap();
    assert_eq!(ds.flutter_derivatives[0].provenance, Provenance::Measured);
    let fd = FlutterDerivatives::new(&ds.flutter_derivatives).unwrap();
    let mut n = 0;
    for line in csv.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let group = ["p", "h", "a"]
            .iter()
            .position(|g| f[0].starts_with(g))
            .unwrap();
        let j = 6 * group + f[0][1..].parse::<usize>().unwrap() - 1;
        let (v, val): (f64, f64) = (f[1].parse().unwrap(), f[2].parse().unwrap());
        // exact: the CSV value is a knot of the table (PCHIP reproduces knots to rounding)
        assert!((fd.at(v, 0.0)[j] - val).abs() < 1e-12, "{} at V*={v}", f[0]);
        n += 1;
    }
    assert_eq!(n, 144);
    // static coefficients reproduce the CSV's quasi-steady limits at 0°
    let sc = StaticCoefficients::from_table(&ds.static_coefficients);
    let c = sc.at(0.0);
    let top = fd.at(17.0, 0.0);
    assert!((2.0 * c.drag - top[4]).abs() < 1e-9 && (c.drag_slope - top[2]).abs() < 1e-9);
    assert!((2.0 * c.lift - top[10]).abs() < 1e-9 && (c.lift_slope + c.drag - top[6]).abs() < 1e-9);
    assert!((2.0 * c.moment - top[16]).abs() < 1e-9 && (c.moment_slope - top[14]).abs() < 1e-9);
}

/// The project's shared data sit beside the repository (`../shared/`, as on CI); the copy
/// the crate embeds must be that file unchanged.
#[test]
fn shared_csv_copy_is_unchanged() {
    let ours = include_str!("../data/bb3-no-train-0deg-flutter-derivatives.csv");
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/data/bb3-no-train-0deg-flutter-derivatives.csv"
    );
    let shared = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{path}: {e} (the shared data belong beside the repository)"));
    assert_eq!(ours, shared);
}

/// The documented bb3t calibration (docs/datasets.md, "Calibration"): p-k straight from the
/// tabulated derivatives at fixed mean angles, the structure of the two configurations.
/// Thesis facts it must keep: configuration 2 flutters at 14.64 m/s (§3, mean angle 3°);
/// configuration 1 does not flutter in the tunnel (< 15 m/s) at 3°, and tests 1-1..1-11 ran
/// at 13.3 m/s with α_LF between 0.5° and 6.5°, so no mean angle in 0..6° may flutter at or
/// below 13.3 m/s. The 3 % band on configuration 2 is the reconstruction's stated distance
/// (+2.5 %), not a tuning target; the speed grid is 0.1 m/s, bisected to 1 mm/s.
#[test]
fn bb3t_calibration_keeps_the_thesis_flutter_facts() {
    use aerodeck::aero::derivatives::motion_transfer;
    use aerodeck::analysis::{model_at, pk::FlutterSection};
    let fd = FlutterDerivatives::new(&load("bb3t").unwrap().flutter_derivatives).unwrap();
    let flutter = |case: &str, angle_deg: f64| -> Option<f64> {
        let cfg = aerodeck::cases::get(case).unwrap();
        let m = model_at(&cfg, 0.0).unwrap();
        let section = FlutterSection {
            structure: m.structure,
            chord: m.aero.qstc.chord,
            air_density: m.aero.qstc.air_density,
            length: m.aero.qstc.length,
        };
        let t = |vstar: f64| motion_transfer(&fd.at(vstar, rad(angle_deg)), vstar);
        let speeds: Vec<f64> = (40..=300).map(|k| k as f64 * 0.1).collect();
        section.pk_flutter(&t, &speeds, 1e-3).ok().map(|f| f.speed)
    };
    let c2 = flutter("bb3t-c2-test2-1", 3.0).expect("configuration 2 flutters");
    println!("configuration 2 at 3°: {c2:.3} m/s (thesis 14.64)");
    assert!(
        (c2 / 14.64 - 1.0).abs() < 0.03,
        "configuration 2 flutter {c2} m/s"
    );
    for angle in [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0] {
        let c1 = flutter("bb3t-c1-test1-3", angle);
        println!("configuration 1 at {angle}°: {c1:?} m/s");
        assert!(
            c1.is_none_or(|v| v > 13.3),
            "configuration 1 flutters at {c1:?} m/s at {angle}°"
        );
        if angle == 3.0 {
            assert!(
                c1.is_none_or(|v| v > 15.0),
                "configuration 1 at 3° flutters in the tunnel: {c1:?}"
            );
        }
    }
}
