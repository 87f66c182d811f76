//! Linearisation, modal analysis, flutter (state space, p-k, k-method) and buffeting
//! (frequency domain vs time domain).

mod support;

use aerodeck::analysis::buffeting::{simulate_std, spectral_response, von_karman_w};
use aerodeck::analysis::modal::{modes_at, sweep};
use aerodeck::analysis::pk::{selberg, FlutterSection};
use aerodeck::analysis::{flutter, linearize, model_at};
use aerodeck::config::Config;
use aerodeck::dataset::{B1Table, Dataset, Provenance, StaticTable};
use aerodeck::section::build_with_dataset;
use nalgebra::Complex;
use std::f64::consts::{PI, TAU};

fn case(name: &str) -> Config {
    aerodeck::cases::get(name).expect("built-in case")
}

/// The case with the RMs switched off: the QSTC-only model these checks are written for.
fn qstc_case(name: &str) -> Config {
    case(name)
        .with_overrides(&[
            "aero.rm.self_excited=false".into(),
            "aero.rm.buffeting=false".into(),
        ])
        .unwrap()
}

fn section_of(cfg: &Config) -> FlutterSection {
    let m = model_at(cfg, 0.0).unwrap();
    FlutterSection {
        structure: m.structure,
        chord: m.aero.qstc.chord,
        air_density: m.aero.qstc.air_density,
        length: m.aero.qstc.length,
    }
}

/// A deliberately nonlinear dataset (curved C_D, C_L, C_M; B1 varying with the angle) so
/// every entry of the QSTC matrices is non-zero.
fn curved_dataset() -> Dataset {
    let angle_deg: Vec<f64> = (-10..=10).map(|a| a as f64).collect();
    let a = |d: f64| d.to_radians();
    let p = vec![Provenance::Reconstructed; angle_deg.len()];
    Dataset {
        name: "curved".into(),
        source: "test".into(),
        chord: 1.17,
        static_coefficients: StaticTable {
            drag: angle_deg
                .iter()
                .map(|&d| 0.8 + 3.0 * a(d) * a(d) + 0.4 * a(d))
                .collect(),
            lift: angle_deg
                .iter()
                .map(|&d| 0.15 + 4.5 * a(d) - 8.0 * a(d).powi(3))
                .collect(),
            moment: angle_deg
                .iter()
                .map(|&d| 0.1 + 1.2 * a(d) - 2.0 * a(d) * a(d))
                .collect(),
            angle_deg: angle_deg.clone(),
            provenance: p.clone(),
        },
        b1: B1Table {
            y: angle_deg.iter().map(|&d| 0.3 + 0.5 * a(d)).collect(),
            z: angle_deg.iter().map(|&d| 0.4 - 0.8 * a(d)).collect(),
            theta: angle_deg.iter().map(|&d| 0.6 + 1.0 * a(d)).collect(),
            angle_deg,
            provenance: p,
        },
        flutter_derivatives: vec![],
        admittances: vec![],
        depth: None,
        drag_reference: Default::default(),
        scanlan_derivatives: vec![],
        admittance: Default::default(),
    }
}

#[test]
fn jacobian_blocks_equal_closed_form_qstc_matrices() {
    let sets = [
        "wind.mean_speed=12.0",
        "structure.restrained.y=false",
        "structure.frequency.y=0.9",
        "structure.damping_ratio.y=0.004",
    ];
    let cfg = qstc_case("bb3t-c1-decay")
        .with_overrides(&sets.map(String::from))
        .unwrap();
    let model = build_with_dataset(&cfg, &curved_dataset()).unwrap();
    let theta0 = model.equilibrium.angle;
    assert!(
        theta0.abs() > 0.01,
        "the test needs a non-trivial static angle, got {theta0} rad"
    );
    let lin = linearize(&model);
    assert_eq!(
        lin.dim(),
        7,
        "3 displacements, 3 velocities, the slow angle"
    );
    let exact = model.aero.qstc.linearization(theta0, 12.0);
    let s = &model.structure;
    for i in 0..3 {
        let row_vel = lin.vel_index(i).unwrap();
        let scale_k = (0..3)
            .map(|j| exact.stiffness[(i, j)].abs())
            .fold(0.0, f64::max);
        let scale_r = (0..3)
            .map(|j| exact.damping[(i, j)].abs())
            .fold(0.0, f64::max);
        let scale_a = (0..2)
            .map(|j| exact.admittance[(i, j)].abs())
            .fold(0.0, f64::max);
        for j in 0..3 {
            // acc_i = (F_i − k_i x_i − c_i ẋ_i)/m_i, so −∂F_i/∂x_j = −(m_i A_ij + k_i δ_ij)
            let delta = if i == j { 1.0 } else { 0.0 };
            let k_num = -(s.mass[i] * lin.a[(row_vel, lin.disp_index(j).unwrap())]
                + s.stiffness[i] * delta);
            let r_num =
                -(s.mass[i] * lin.a[(row_vel, lin.vel_index(j).unwrap())] + s.damping[i] * delta);
            assert!(
                (k_num - exact.stiffness[(i, j)]).abs() <= 1e-6 * scale_k.max(1e-300),
                "K_aQ[{i}{j}] {k_num} vs {}",
                exact.stiffness[(i, j)]
            );
            assert!(
                (r_num - exact.damping[(i, j)]).abs() <= 1e-6 * scale_r,
                "R_aQ[{i}{j}] {r_num} vs {}",
                exact.damping[(i, j)]
            );
        }
        for k in 0..2 {
            let a_num = s.mass[i] * lin.b[(row_vel, k)];
            assert!(
                (a_num - exact.admittance[(i, k)]).abs() <= 1e-6 * scale_a,
                "A_mQ[{i}{k}] {a_num} vs {}",
                exact.admittance[(i, k)]
            );
        }
    }
}

#[test]
fn modal_at_zero_speed_returns_table_2_5() {
    for (name, fz, ft, xz, xt) in [
        ("bb3t-c1-decay", 1.92, 2.38, 0.0037, 0.0038),
        ("bb3t-c2-decay", 1.37, 2.08, 0.0058, 0.0039),
    ] {
        let p = modes_at(&case(name), 0.0, None).unwrap();
        assert_eq!(p.modes.len(), 2, "{name}: y restrained, z and θ free");
        let (h, t) = (&p.modes[0], &p.modes[1]);
        assert_eq!((h.dof.name(), t.dof.name()), ("heave", "torsion"));
        for (got, want, what) in [
            (h.frequency, fz, "f_z"),
            (t.frequency, ft, "f_θ"),
            (h.damping_ratio, xz, "ξ_z"),
            (t.damping_ratio, xt, "ξ_θ"),
        ] {
            assert!(
                (got / want - 1.0).abs() < 1e-6,
                "{name} {what}: {got} vs {want}"
            );
        }
        assert!(
            h.participation[1] > 1.0 - 1e-9 && t.participation[2] > 1.0 - 1e-9,
            "uncoupled at V = 0"
        );
    }
}

/// QSTC flutter derivatives in PoliMi normalisation from the closed-form QSTC matrices
/// (frequency independent except the B1 θ̇ term, which is ∝ iω/V = i2π/(V*B)).
fn qstc_transfer(cfg: &Config) -> impl Fn(f64) -> [[Complex<f64>; 3]; 3] {
    let model = model_at(cfg, 1.0).unwrap();
    let q = &model.aero.qstc;
    let lin = q.linearization(model.equilibrium.angle, 1.0);
    let (b, qs) = (q.chord, 0.5 * q.air_density * q.chord * q.length);
    move |vstar: f64| {
        std::array::from_fn(|r| {
            let s = qs * if r == 2 { b } else { 1.0 };
            [
                Complex::new(lin.damping[(r, 0)] / s, 0.0),
                Complex::new(lin.damping[(r, 1)] / s, 0.0),
                Complex::new(
                    -lin.stiffness[(r, 2)] / s,
                    -TAU / (vstar * b) * lin.damping[(r, 2)] / s,
                ),
            ]
        })
    }
}

#[test]
fn qstc_flutter_to_a_hundredth_consistent_with_modal_damping_and_pk() {
    let cfg = qstc_case("iabse-11a");
    let speeds: Vec<f64> = (1..=90).map(|k| k as f64).collect();
    let f = flutter::find(&cfg, &speeds, 0.01).unwrap();
    assert!(
        f.bracket.1 - f.bracket.0 <= 0.01,
        "bracket {:?} m/s",
        f.bracket
    );
    // the damping of the tracked critical mode changes sign across the located speed
    let s = sweep(
        &cfg,
        &[
            f.flutter_speed - 2.0,
            f.flutter_speed - 0.01,
            f.flutter_speed + 0.01,
        ],
    )
    .unwrap();
    let xi = |k: usize| {
        s.points[k]
            .modes
            .iter()
            .find(|m| m.dof == f.mode)
            .unwrap()
            .damping_ratio
    };
    assert!(
        xi(0) > xi(1) && xi(1) > 0.0 && xi(2) < 0.0,
        "ξ {} {} {}",
        xi(0),
        xi(1),
        xi(2)
    );
    assert!(s.points[2].max_real_part > 0.0 && s.points[1].max_real_part < 0.0);
    // the same QSTC in the frequency domain: identical equations, so only the bisection
    // tolerances (0.01 and 1e-4 m/s) separate the two
    let t = qstc_transfer(&cfg);
    let pk = section_of(&cfg).pk_flutter(&t, &speeds, 1e-4).unwrap();
    assert!(
        (pk.speed - f.flutter_speed).abs() < 0.01,
        "p-k QSTC {} vs state space {} m/s",
        pk.speed,
        f.flutter_speed
    );
    assert!(
        (pk.frequency / f.flutter_frequency - 1.0).abs() < 1e-3,
        "{} vs {} Hz",
        pk.frequency,
        f.flutter_frequency
    );
    println!(
        "IABSE 11a QSTC: flutter {:.3} m/s at {:.4} Hz ({:?}); p-k on the QSTC derivatives {:.4} m/s",
        f.flutter_speed, f.flutter_frequency, f.mode, pk.speed
    );
}

#[test]
fn flat_plate_transfer_matches_spec_derivatives() {
    // model-spec §4: h1..h4, a1..a4 at V* = 5 and 10 (printed to 3 decimals)
    let spec = [
        (
            5.0,
            [3.609, -1.801, 3.874, 0.572],
            [0.902, 0.335, 1.046, -0.107],
        ),
        (
            10.0,
            [4.136, -0.831, 4.311, -0.129],
            [1.034, 0.578, 1.097, -0.282],
        ),
    ];
    for (vs, h, a) in spec {
        let t = support::flat_plate_transfer(vs);
        for (row, want) in [(1, h), (2, a)] {
            let (tz, tt) = (t[row][1], t[row][2]);
            let got = [tz.re, -tt.im * vs / TAU, tt.re, tz.im * vs / (PI * PI)];
            for k in 0..4 {
                assert!(
                    (got[k] - want[k]).abs() < 6e-4,
                    "V* {vs} row {row} d{}: {} vs {}",
                    k + 1,
                    got[k],
                    want[k]
                );
            }
        }
    }
}

#[test]
fn theodorsen_flutter_pk_vs_k_method_and_selberg() {
    let cfg = case("iabse-11a");
    let sec = section_of(&cfg);
    let t = support::flat_plate_transfer;
    let speeds: Vec<f64> = (1..=150).map(|k| k as f64).collect();
    let pk = sec.pk_flutter(&t, &speeds, 1e-4).unwrap();
    let vstars: Vec<f64> = (1..=400).map(|k| 0.1 * k as f64).collect();
    let km = sec.k_flutter(&t, &vstars, 1e-8).unwrap();
    assert!(
        (km.speed / pk.speed - 1.0).abs() < 5e-3,
        "k-method {} vs p-k {} m/s",
        km.speed,
        pk.speed
    );
    assert!(
        (km.frequency / pk.frequency - 1.0).abs() < 5e-3,
        "k-method {} vs p-k {} Hz",
        km.frequency,
        pk.frequency
    );
    // Selberg's formula is empirical: ~5-10 % on flat plates
    let sel = selberg(31.0, 22_740.0, 2.47e6, 0.10, 0.278, 1.22);
    assert!(
        (sel / pk.speed - 1.0).abs() < 0.10,
        "Selberg {sel} vs p-k {} m/s",
        pk.speed
    );
    println!(
        "IABSE 11a Theodorsen: p-k {:.3} m/s at {:.4} Hz (V* {:.2}); k-method {:.3} m/s at {:.4} Hz; Selberg {:.2} m/s",
        pk.speed, pk.frequency, pk.vstar, km.speed, km.frequency, sel
    );
    // with the RM bank fitted to Theodorsen (rheology work), the time-domain model must
    // flutter where the p-k does
    let model = model_at(&cfg, 30.0).unwrap();
    assert!(
        model.aero.rm.n_states() > 0,
        "iabse-11a ships RM parameters (data/rm): the bank must not be empty"
    );
    let f = flutter::find(&cfg, &speeds, 0.01).unwrap();
    assert!(
        (f.flutter_speed / pk.speed - 1.0).abs() < 0.01,
        "RM model {} vs p-k {} m/s",
        f.flutter_speed,
        pk.speed
    );
}

#[test]
fn buffeting_time_domain_matches_frequency_domain() {
    // IABSE-like QSTC section (no admittance on either side), w turbulence I_w = 5 %, L_w = 20 m
    let base = qstc_case("iabse-11a");
    // two speeds below the QSTC flutter speed of the flat-plate data (≈ 24.5 m/s)
    for v in [10.0, 20.0] {
        let cfg = base
            .clone()
            .with_overrides(&[format!("wind.mean_speed={v:?}")])
            .unwrap();
        let model = aerodeck::section::build_model(&cfg).unwrap();
        let lin = linearize(&model);
        let (sigma_w, lw) = (0.05 * v, 20.0);
        let dt = 0.05;
        let f_max = 0.5 / dt;
        let fd = spectral_response(
            &lin,
            &|f| [0.0, von_karman_w(f, sigma_w, lw, v) / (v * v)],
            f_max,
        );
        // record length for a 1.5 % standard error of σ̂ on the less favourable DOF
        let target = 0.015;
        let be = fd.bandwidth[1].min(fd.bandwidth[2]);
        let duration = (1.0 / (4.0 * target * target * be)).ceil();
        let slowest = aerodeck::analysis::eigen::eigenvalues(&lin.a)
            .unwrap()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| -l.re)
            .fold(f64::INFINITY, f64::min);
        let transient = 10.0 / slowest;
        let lines = ((duration + transient) / (2.0 * dt)).log2().ceil().exp2() as usize;
        let w = support::generate_w(&|f| von_karman_w(f, sigma_w, lw, v), lines, dt, 7);
        let wind = support::Sampled {
            mean_speed: v,
            dt,
            w,
        };
        let mut run = cfg.run.clone();
        run.dt = 0.05;
        run.substeps = 2;
        let td = simulate_std(model, &run, &wind, transient, duration).unwrap();
        for (d, name) in [(1, "z"), (2, "θ")] {
            let eps = fd.sigma_error(d, td.duration);
            let rel = td.sigma[d] / fd.sigma[d] - 1.0;
            println!(
                "V {v} m/s σ_{name}: TD {:.5e} FD {:.5e} (rel {:+.4}; standard error {:.4} from B_e {:.4} Hz, T {:.0} s)",
                td.sigma[d], fd.sigma[d], rel, eps, fd.bandwidth[d], td.duration
            );
            // 3 standard errors: a false alarm once in ~370 runs of independent seeds
            assert!(
                rel.abs() < 3.0 * eps,
                "V {v} m/s σ_{name}: TD {} vs FD {} (3ε = {})",
                td.sigma[d],
                fd.sigma[d],
                3.0 * eps
            );
        }
    }
}

#[test]
fn iabse_benchmark_rows_time_domain_within_stated_error() {
    use aerodeck::analysis::benchmark::{run, Settings};
    use aerodeck::wind::{WindError, WindField};
    let cfg = qstc_case("iabse-11a");
    // REPLACE with the crate's generator once it lands (the CLI already uses it)
    let source = |c: &Config, total: f64| -> Result<Box<dyn WindField>, WindError> {
        let v = c.wind.mean_speed;
        let t = c.wind.turbulence.as_ref().unwrap();
        let (sw, lw, dt) = (t.intensity_w * v, t.length_scale_w, c.run.dt);
        let lines = (total / (2.0 * dt)).log2().ceil().exp2() as usize;
        let w = support::generate_w(&|f| von_karman_w(f, sw, lw, v), lines, dt, t.seed);
        Ok(Box::new(support::Sampled {
            mean_speed: v,
            dt,
            w,
        }))
    };
    // one speed below and one above the QSTC flutter speed of the flat-plate data (≈ 24.5 m/s)
    let settings = Settings {
        speeds: vec![15.0, 45.0],
        target_error: 0.02,
        max_duration: 12_000.0,
        nonlinear: false,
    };
    let b = run(&cfg, &settings, Some(&source)).unwrap();
    // the benchmark's flutter speed is the state-space one, located to 0.01 m/s
    let f = flutter::find(&cfg, &(1..=90).map(|k| k as f64).collect::<Vec<_>>(), 0.01).unwrap();
    assert!(
        (b.flutter_speed - f.flutter_speed).abs() < 0.02,
        "benchmark {} vs flutter::find {} m/s",
        b.flutter_speed,
        f.flutter_speed
    );
    let text = serde_json::to_string(&b).unwrap();
    assert!(!text.contains("NaN") && !text.contains("inf"), "{text}");
    for r in &b.rows {
        if r.v > b.flutter_speed {
            assert!(
                r.status.starts_with("unstable") && r.std_z_fd.is_none() && r.std_z_td.is_none(),
                "{r:?}"
            );
            continue;
        }
        assert_eq!(r.status, "stable");
        let pairs = [
            (
                r.std_z_td.unwrap(),
                r.std_z_fd_model.unwrap(),
                r.td_standard_error_z.unwrap(),
            ),
            (
                r.std_theta_half_b_td.unwrap(),
                r.std_theta_half_b_fd_model.unwrap(),
                r.td_standard_error_theta.unwrap(),
            ),
        ];
        for (td, fd, eps) in pairs {
            assert!(
                (td / fd - 1.0).abs() < 3.0 * eps,
                "V {} m/s: TD {td} vs FD {fd} m, 3ε = {}",
                r.v,
                3.0 * eps
            );
        }
        // the Davenport admittance only removes load (χ_D ≤ 1)
        assert!(
            r.std_z_fd.unwrap() < r.std_z_fd_model.unwrap()
                && r.std_theta_half_b_fd.unwrap() < r.std_theta_half_b_fd_model.unwrap()
        );
        println!("benchmark V {} m/s: {r:?}", r.v);
    }
}

/// Issue 3: the flutter speed of the full linearised model (structure + QSTC + RM states)
/// agrees within 1 % with a p-k solution straight from the tabulated derivatives (no RM, no
/// time domain): the shipped RMs were identified for configuration 2, anchored at its p-k
/// flutter V*. The p-k uses the derivatives at the static angle (3° for bb3t, the
/// mounting angle, where C_M = 0 keeps it there). Returns (p-k, RM) flutter speeds [m/s].
fn pk_vs_rm_flutter(name: &str, sets: &[String]) -> (f64, f64) {
    use aerodeck::aero::derivatives::{motion_transfer, FlutterDerivatives};
    let cfg = case("bb3t-c2-test2-1").with_overrides(sets).unwrap();
    let ds = aerodeck::dataset::load(&cfg.aero.dataset).unwrap();
    let fd = FlutterDerivatives::new(&ds.flutter_derivatives).unwrap();
    let angle = cfg.structure.mounting_angle_deg.to_radians();
    let t = move |vstar: f64| motion_transfer(&fd.at(vstar, angle), vstar);
    // from 4 m/s: below V* ≈ 1 (outside the measured range) the RM extrapolation of bb3nt is
    // not a model of anything
    let speeds: Vec<f64> = (8..=40).map(|k| k as f64 * 0.5).collect();
    let pk = section_of(&cfg).pk_flutter(&t, &speeds, 1e-4).unwrap();
    let rm = flutter::find(&cfg, &speeds, 0.01).unwrap();
    println!(
        "{name}: p-k {:.3} m/s at {:.4} Hz, RM model {:.3} m/s at {:.4} Hz",
        pk.speed, pk.frequency, rm.flutter_speed, rm.flutter_frequency
    );
    (pk.speed, rm.flutter_speed)
}

#[test]
fn pk_from_tabulated_derivatives_matches_rm_flutter_bb3t_config_2() {
    let (pk, rm) = pk_vs_rm_flutter("bb3t configuration 2", &[]);
    assert!((rm / pk - 1.0).abs() < 0.01, "RM {rm} vs p-k {pk} m/s");
}

/// bb3nt (0°, the measured PoliMi derivatives) on configuration 2. The flutter sits at
/// V* ≈ 5.4, between the measured points 4.5 and 5.7, where only the anchor of the
/// identification (docs/rheology.md) makes the RMs' curve the table's PCHIP: without it the
/// stable fits gave 10.8–11.4 m/s against p-k 11.61.
#[test]
fn pk_from_tabulated_derivatives_matches_rm_flutter_bb3nt() {
    let sets = [
        "aero.dataset=bb3nt".to_string(),
        "structure.mounting_angle_deg=0".to_string(),
    ];
    let (pk, rm) = pk_vs_rm_flutter("bb3nt on configuration 2", &sets);
    assert!((rm / pk - 1.0).abs() < 0.01, "RM {rm} vs p-k {pk} m/s");
}

/// Issue 3, must show 4: `aerodeck benchmark iabse-11a` — time domain (Theodorsen RMs, the
/// Davenport admittance through its minimum-phase buffeting RM, von Kármán w) against the
/// frequency domain (quasi-steady buffeting times the exact Davenport χ_D on the force
/// amplitude, χ_D² on the PSD) at every speed that is stable in time. Tolerance: 3 standard
/// errors of σ̂ (the benchmark's record length targets 2 %; a false alarm once in ~370
/// independent records) plus the largest fit error of the minimum-phase filter in χ_D
/// (aero::admittance::DAVENPORT_FIT_ERROR), which bounds its relative error in σ.
#[test]
fn iabse_11a_time_and_frequency_domain_agree_at_every_speed() {
    use aerodeck::analysis::benchmark::{run, Settings, WindSource};
    use aerodeck::wind::{Wind, WindField};
    let cfg = case("iabse-11a");
    let source = |c: &Config, d: f64| -> Result<Box<dyn WindField>, aerodeck::wind::WindError> {
        Ok(Box::new(Wind::from_config(&c.wind, d, c.run.dt)?))
    };
    let source: WindSource = &source;
    let b = run(&cfg, &Settings::default(), Some(source)).unwrap();
    let mut compared = 0;
    for r in &b.rows {
        let (Some(z_td), Some(t_td)) = (r.std_z_td, r.std_theta_half_b_td) else {
            println!("V {} m/s: {}", r.v, r.status);
            continue;
        };
        for (name, td, fd, eps) in [
            (
                "z",
                z_td,
                r.std_z_fd.unwrap(),
                r.td_standard_error_z.unwrap(),
            ),
            (
                "θB/2",
                t_td,
                r.std_theta_half_b_fd.unwrap(),
                r.td_standard_error_theta.unwrap(),
            ),
        ] {
            let rel = td / fd - 1.0;
            println!(
                "V {} m/s σ_{name}: TD {td:.4e} FD {fd:.4e} ({:+.2} %, ε {:.2} %)",
                r.v,
                100.0 * rel,
                100.0 * eps
            );
            assert!(
                rel.abs() < 3.0 * eps + aerodeck::aero::admittance::DAVENPORT_FIT_ERROR,
                "V {} m/s σ_{name}: TD {td} vs FD {fd}",
                r.v
            );
        }
        compared += 1;
    }
    // 15, 30, 45, 60 m/s are well below the 76.8 m/s flutter speed; at 75 m/s the
    // turbulent response reaches the divergence angle (σ_θ ≈ 0.2 rad)
    assert!(
        compared >= 4,
        "{:?}",
        b.rows.iter().map(|r| &r.status).collect::<Vec<_>>()
    );
}
