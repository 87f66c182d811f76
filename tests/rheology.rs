//! Rheological models: time-domain states vs closed-form transfer functions (through the
//! section-facing `RmBank`), identification of the Theodorsen flat plate, and scheduling of
//! the parameters on the mean angle.

use aerodeck::rheology::fixtures::FlatPlateTerm;
use aerodeck::rheology::identify::{
    identify, identify_term, Anchor, DampingPart, FitOptions, FitTarget, TermTargets,
};
use aerodeck::rheology::parameters::{AngleParameters, TermParameters};
use aerodeck::rheology::{
    Element, ForceComponent, InputComponent, Order, RmBank, RmInputs, RmParameters,
};
use nalgebra::Complex;
use std::f64::consts::TAU;

const RHO: f64 = 1.2;
const CHORD: f64 = 1.17;
const LENGTH: f64 = 1.5;

fn single_term_bank(force: ForceComponent, input: InputComponent, element: Element) -> RmBank {
    let params = RmParameters {
        source: "test".into(),
        terms: vec![TermParameters {
            force,
            input,
            angles: vec![AngleParameters {
                angle_deg: 0.0,
                fit_error: None,
                elements: vec![element],
            }],
        }],
    };
    RmBank::new(&params, RHO, CHORD, LENGTH, true, true).unwrap()
}

/// Steady harmonic force of `bank` under ψ_input = sin(ωt) at wind speed `v`, integrated with
/// RK4 in physical time, as amplitude and phase of F_force (projection on sin/cos over an
/// integer number of periods once the transient has decayed to e⁻²⁵).
fn harmonic_response(
    bank: &RmBank,
    force: usize,
    input: usize,
    v: f64,
    omega_reduced: f64,
) -> (f64, f64) {
    let omega = omega_reduced * v / CHORD;
    let period = TAU / omega;
    let realisation = bank.realisations(0.0).next().unwrap().2;
    let (slowest, fastest) = match realisation.order {
        Order::Zero => (1.0, 1.0),
        Order::One => (realisation.den[0], realisation.den[0]),
        Order::Two => (
            realisation.den[1] / 2.0,
            realisation.den[0].sqrt().max(realisation.den[1]),
        ),
    };
    let to_physical = v / CHORD;
    // 200 steps per forcing period and per fastest time constant: RK4 truncation
    // ~ (ω h)⁴/120 ≈ 1e-9 of the amplitude, far inside the 0.5 % / 0.005 rad asserted.
    let per_period = 200usize;
    let dt = period / per_period as f64 / (fastest * to_physical * period / TAU).max(1.0).ceil();
    let steps_per_period = (period / dt).round() as usize;
    let dt = period / steps_per_period as f64;
    let settle_periods = ((25.0 / (slowest * to_physical)) / period).ceil() as usize;
    let n = bank.n_states();
    let inputs_at = |t: f64| {
        let mut inp = RmInputs::default();
        inp.psi[input] = (omega * t).sin();
        if input == 2 {
            inp.rotation_rate = omega * (omega * t).cos();
        }
        inp
    };
    // no acceleration term: the bank refuses a ψ' feed-through on −ż/V, −ẏ/V (no added mass)
    let total_force = |t: f64, x: &[f64]| {
        let mut rates = vec![0.0; n];
        bank.forces(v, 0.0, &inputs_at(t), x, &mut rates)[force]
    };
    let rhs = |t: f64, x: &[f64]| {
        let mut rates = vec![0.0; n];
        bank.forces(v, 0.0, &inputs_at(t), x, &mut rates);
        rates
    };
    let mut x = vec![0.0; n];
    let mut t = 0.0;
    let step = |t: &mut f64, x: &mut Vec<f64>| {
        let k1 = rhs(*t, x);
        let y: Vec<f64> = x.iter().zip(&k1).map(|(a, b)| a + 0.5 * dt * b).collect();
        let k2 = rhs(*t + 0.5 * dt, &y);
        let y: Vec<f64> = x.iter().zip(&k2).map(|(a, b)| a + 0.5 * dt * b).collect();
        let k3 = rhs(*t + 0.5 * dt, &y);
        let y: Vec<f64> = x.iter().zip(&k3).map(|(a, b)| a + dt * b).collect();
        let k4 = rhs(*t + dt, &y);
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        *t += dt;
    };
    for _ in 0..settle_periods * steps_per_period {
        step(&mut t, &mut x);
    }
    // Rectangle rule over 4 whole periods of uniform samples: exact for the harmonics.
    let (mut a, mut b) = (0.0, 0.0);
    let samples = 4 * steps_per_period;
    for _ in 0..samples {
        let f = total_force(t, &x);
        a += f * (omega * t).sin();
        b += f * (omega * t).cos();
        step(&mut t, &mut x);
    }
    let (a, b) = (2.0 * a / samples as f64, 2.0 * b / samples as f64);
    ((a * a + b * b).sqrt(), b.atan2(a))
}

/// Must-show 1: for elements of order 0, 1, 2 on a heave (−ż/V, no feed-through) and a pitch (θ, θ̇ feed-through) input, at three Ω and two V, the simulated
/// steady harmonic force equals ½ρV²BL(·B)·H(iΩ) of eq. 4-10/4-13/4-16 within 0.5 % in
/// amplitude and 0.005 rad in phase.
#[test]
fn time_domain_states_reproduce_closed_form_transfer_functions() {
    let elements = [
        Element {
            order: Order::Zero,
            k1: 0.7,
            r1: -1.3,
            k2: 0.0,
            r2: 0.0,
            m: 0.0,
        },
        Element {
            order: Order::One,
            k1: 0.4,
            r1: 1.1,
            k2: 0.9,
            r2: -0.3,
            m: 0.0,
        },
        Element {
            order: Order::Two,
            k1: 1.2,
            r1: -0.6,
            k2: 2.5,
            r2: 1.8,
            m: 0.9,
        },
    ];
    let mut worst = (0.0f64, 0.0f64);
    for e in elements {
        for (force, input) in [
            (ForceComponent::Z, InputComponent::Z),
            (ForceComponent::Theta, InputComponent::Theta),
        ] {
            // −ż/V allows no ψ' feed-through (no added mass): there the dashpot r1 of orders
            // 1 and 2 is removed (d1 = r1 r2/(r1 + r2), resp. r1) and order 0 (k1 + iΩ r1
            // with r1 ≠ 0) is skipped.
            let e = match (input, e.order) {
                (InputComponent::Z, Order::Zero) => continue,
                // r1 = 0 with the series dashpot kept positive: pole (k1 + k2)/r2 stable
                (InputComponent::Z, Order::One) => Element {
                    r1: 0.0,
                    r2: 0.3,
                    ..e
                },
                (InputComponent::Z, Order::Two) => Element { r1: 0.0, ..e },
                _ => e,
            };
            let bank = single_term_bank(force, input, e);
            for v in [4.0, 15.0] {
                for omega in [0.3, 1.0, 3.0] {
                    let q = 0.5
                        * RHO
                        * v
                        * v
                        * CHORD
                        * LENGTH
                        * if force == ForceComponent::Theta {
                            CHORD
                        } else {
                            1.0
                        };
                    let h = e.transfer(omega) * q;
                    let (amp, phase) =
                        harmonic_response(&bank, force.index(), input.index(), v, omega);
                    let amp_err = (amp - h.norm()).abs() / h.norm();
                    let phase_err = (Complex::from_polar(1.0, phase)
                        / Complex::from_polar(1.0, h.arg()))
                    .arg()
                    .abs();
                    worst = (worst.0.max(amp_err), worst.1.max(phase_err));
                    assert!(amp_err < 5e-3 && phase_err < 5e-3, "{e:?} {force:?}/{input:?} V={v} Ω={omega}: amplitude {amp} vs {}, phase {phase} vs {}", h.norm(), h.arg());
                }
            }
        }
    }
    println!(
        "worst amplitude error {:.2e}, worst phase error {:.2e} rad",
        worst.0, worst.1
    );
}

fn vstar_grid() -> Vec<f64> {
    (0..=56).map(|i| 2.0 + 0.5 * i as f64).collect()
}

fn flat_plate_target(term: FlatPlateTerm, vstar_scale: f64, gain: f64) -> FitTarget {
    let vstar = vstar_grid();
    let vstar_high = vstar[vstar.len() - 1] * vstar_scale;
    let measured: Vec<_> = vstar
        .iter()
        .map(|v| term.theodorsen(v * vstar_scale) * gain)
        .collect();
    let difference = vstar
        .iter()
        .zip(&measured)
        .map(|(v, m)| m - term.qstc(v * vstar_scale, vstar_high) * gain)
        .collect();
    FitTarget {
        vstar,
        difference,
        measured,
        anchors: vec![],
    }
}

fn term_components(term: FlatPlateTerm) -> (ForceComponent, InputComponent) {
    match term {
        FlatPlateTerm::LiftHeave => (ForceComponent::Z, InputComponent::Z),
        FlatPlateTerm::LiftPitch => (ForceComponent::Z, InputComponent::Theta),
        FlatPlateTerm::MomentHeave => (ForceComponent::Theta, InputComponent::Z),
        FlatPlateTerm::MomentPitch => (ForceComponent::Theta, InputComponent::Theta),
    }
}

/// Must-show 2: the Theodorsen-minus-QSTC differences of the four flat-plate terms over
/// V* 2–30 are fitted with normalised eq. 4-34 error < 2 %, every pole stable, and the bank
/// built from the written file reproduces the fitted transfer functions.
#[test]
fn theodorsen_flat_plate_differences_are_fitted() {
    let terms: Vec<TermTargets> = FlatPlateTerm::ALL
        .iter()
        .map(|&t| {
            let (force, input) = term_components(t);
            TermTargets {
                force,
                input,
                angles_deg: vec![0.0],
                targets: vec![flat_plate_target(t, 1.0, 1.0)],
            }
        })
        .collect();
    let options = FitOptions::default();
    let (params, fits) = identify(&terms, &options, "Theodorsen flat plate, V* 2-30").unwrap();
    for (t, fit) in terms.iter().zip(&fits) {
        let a = &fit.angles[0];
        println!(
            "{:?}/{:?}: orders {:?}, error {:.3} %, |H| at V*=30 {:.3} (normalised)",
            t.force,
            t.input,
            fit.orders,
            100.0 * a.error,
            a.high_vstar_residual
        );
        assert!(
            fit.meets_target && a.error < 0.02,
            "{:?}/{:?}: {fit:?}",
            t.force,
            t.input
        );
        assert!(
            !fit.orders.is_empty(),
            "Theodorsen differs from QSTC: elements are needed"
        );
        for e in &a.elements {
            assert!(e.realisation().unwrap().is_stable());
        }
    }
    let reread = RmParameters::from_toml(&params.to_toml().unwrap()).unwrap();
    let bank = RmBank::new(&reread, RHO, CHORD, LENGTH, true, false).unwrap();
    for (t, fit) in terms.iter().zip(&fits) {
        for omega in [0.25, 1.0, 3.0] {
            let from_bank: Complex<f64> = bank
                .realisations(0.0)
                .filter(|(i, j, _)| *i == t.force.index() && *j == t.input.index())
                .map(|(_, _, r)| r.transfer(omega))
                .sum();
            let from_fit: Complex<f64> = fit.angles[0]
                .elements
                .iter()
                .map(|e| e.transfer(omega))
                .sum();
            assert!((from_bank - from_fit).norm() < 1e-9 * (1.0 + from_fit.norm()));
        }
    }
}

/// An anchor between sparse points (the Theodorsen torsional-damping term at V* = 2, 4, 8,
/// 16, 30, like a wind-tunnel table; anchor at V* = 11 with the exact difference there) holds
/// the fit: its residual at the anchor is below the unanchored fit's there and far below the
/// error target (the anchor weighs 100 × all the points), and the points still meet the
/// target (the anchor is consistent with them).
#[test]
fn an_anchor_between_sparse_points_holds_the_fit() {
    let term = FlatPlateTerm::MomentPitch;
    let (force, input) = term_components(term);
    let vstar = vec![2.0, 4.0, 8.0, 16.0, 30.0];
    let measured: Vec<Complex<f64>> = vstar.iter().map(|v| term.theodorsen(*v)).collect();
    let difference = |v: f64| term.theodorsen(v) - term.qstc(v, 30.0);
    let sparse = FitTarget {
        difference: vstar.iter().map(|v| difference(*v)).collect(),
        vstar,
        measured,
        anchors: vec![],
    };
    let anchored = FitTarget {
        anchors: vec![Anchor {
            vstar: 11.0,
            difference: difference(11.0),
        }],
        ..sparse.clone()
    };
    let options = FitOptions::default();
    let residual_at_anchor = |target: &FitTarget| {
        let damping = DampingPart::of(force, input);
        let fit = identify_term(
            &[0.0],
            std::slice::from_ref(target),
            input,
            damping,
            &options,
        )
        .unwrap();
        let h: Complex<f64> = fit.angles[0]
            .elements
            .iter()
            .map(|e| e.transfer(TAU / 11.0))
            .sum();
        let scale = target.measured.iter().map(|m| m.norm()).sum::<f64>() / 5.0;
        ((h - difference(11.0)).norm() / scale, fit)
    };
    let (free, _) = residual_at_anchor(&sparse);
    let (held, fit) = residual_at_anchor(&anchored);
    println!(
        "residual at V* = 11: {:.3e} free, {held:.3e} anchored",
        free
    );
    assert!(held < free, "anchored {held:.3e} vs free {free:.3e}");
    assert!(held < 0.1 * options.error_target, "{held:.3e}");
    assert!((fit.angles[0].anchor_residual - held).abs() < 1e-12);
    assert!(fit.meets_target, "{fit:?}");
}

/// Scheduling: a flat plate whose curves move with the mean angle (V* stretched by
/// 1 + 0.03/° and gain 1 + 0.04/°) is identified at −4…6° by continuation. Sweeping the
/// angle in 0.01° steps, every pole of the bank is stable, the coefficients change by no
/// more than their steepest knot-to-knot slope times the step (no jump), and halfway between
/// knots the interpolated bank still fits the target generated there within 2 × target.
#[test]
fn scheduling_is_continuous_and_stable_in_angle() {
    let term = FlatPlateTerm::MomentPitch;
    let (force, input) = term_components(term);
    let scale = |deg: f64| (1.0 + 0.03 * deg, 1.0 + 0.04 * deg);
    let angles_deg: Vec<f64> = (-2..=3).map(|i| 2.0 * i as f64).collect();
    let targets: Vec<_> = angles_deg
        .iter()
        .map(|&a| flat_plate_target(term, scale(a).0, scale(a).1))
        .collect();
    let options = FitOptions::default();
    let fit = identify_term(
        &angles_deg,
        &targets,
        input,
        DampingPart::of(force, input),
        &options,
    )
    .unwrap();
    assert!(fit.meets_target, "{fit:?}");
    let params = RmParameters {
        source: "test".into(),
        terms: vec![fit.parameters(force, input)],
    };
    let bank = RmBank::new(&params, RHO, CHORD, LENGTH, true, true).unwrap();
    let coefficients = |deg: f64| -> Vec<[f64; 6]> {
        bank.realisations(deg.to_radians())
            .map(|(_, _, r)| r.coefficients())
            .collect()
    };
    // steepest knot-to-knot slope per element and coefficient [1/°]
    let knots: Vec<_> = angles_deg.iter().map(|&a| coefficients(a)).collect();
    let steepest = |e: usize, c: usize| {
        knots
            .windows(2)
            .zip(angles_deg.windows(2))
            .map(|(k, a)| ((k[1][e][c] - k[0][e][c]) / (a[1] - a[0])).abs())
            .fold(0.0, f64::max)
    };
    let step = 0.01;
    let mut previous = coefficients(-5.0);
    for i in 1..=1200 {
        let deg = -5.0 + step * i as f64;
        let now = coefficients(deg);
        for (e, r) in bank.realisations(deg.to_radians()).enumerate() {
            assert!(r.2.is_stable(), "element {e} unstable at {deg}°: {:?}", r.2);
            for c in 0..6 {
                let jump = (now[e][c] - previous[e][c]).abs();
                assert!(
                    jump <= steepest(e, c) * step * (1.0 + 1e-9) + 1e-12,
                    "element {e} coefficient {c} jumps by {jump} at {deg}°"
                );
            }
        }
        previous = now;
    }
    let mut worst_mid = 0.0f64;
    for w in angles_deg.windows(2) {
        let mid = 0.5 * (w[0] + w[1]);
        let target = flat_plate_target(term, scale(mid).0, scale(mid).1);
        let realisations: Vec<_> = bank
            .realisations(mid.to_radians())
            .map(|(_, _, r)| r)
            .collect();
        let error = target.error(|omega| realisations.iter().map(|r| r.transfer(omega)).sum());
        worst_mid = worst_mid.max(error);
        assert!(
            error < 2.0 * options.error_target,
            "at {mid}° the interpolated bank misses the target by {error}"
        );
    }
    println!(
        "orders {:?}, knot errors {:?} %, worst mid-interval error {:.3} %",
        fit.orders,
        fit.angles
            .iter()
            .map(|a| (1e3 * a.error).round() / 10.0)
            .collect::<Vec<_>>(),
        100.0 * worst_mid
    );
}

/// Mean high-band (1.2–3.5 Hz, around both structural modes) envelope of `channel` where the
/// slow angle is in its lowest and in its highest fifth, after a 20 s start-up transient.
fn envelope_by_slow_angle(out: &aerodeck::run::RunOutput, channel: &str) -> (f64, f64) {
    let s = &out.series;
    let (time, slow) = (s.channel("time").unwrap(), s.channel("slow_angle").unwrap());
    let dt = time[1] - time[0];
    let env = aerodeck::diagnose::spectral::envelope(s.channel(channel).unwrap(), dt, 1.2, 3.5);
    let kept: Vec<(f64, f64)> = time
        .iter()
        .zip(slow)
        .zip(env)
        .filter(|((t, _), _)| **t > 20.0)
        .map(|((_, a), e)| (*a, e))
        .collect();
    let mut angles: Vec<f64> = kept.iter().map(|k| k.0).collect();
    angles.sort_by(f64::total_cmp);
    let (p20, p80) = (angles[angles.len() / 5], angles[4 * angles.len() / 5]);
    let mean = |sel: &dyn Fn(f64) -> bool| {
        let v: Vec<f64> = kept.iter().filter(|k| sel(k.0)).map(|k| k.1).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    (mean(&|a| a < p20), mean(&|a| a > p80))
}

/// Issue 3, must show 3 (thesis §3, test 1-3): with the RMs scheduled on the slow angle the
/// high-frequency response is largest where the slow angle is lowest. The thesis reports
/// θ_HF doubling and z_HF growing 2.6× from the highest to the lowest α_LF (test 1-1); here
/// the ratio must exceed 1.5 for θ and 1.3 for z, and the frozen schedule (same QSTC
/// nonlinearity, RMs at the static angle) must show clearly less of it (ratio smaller by more
/// than 0.4) — the modulation is the scheduling's, not the static curves'. The run is the
/// deterministic built-in case (no noise), so the bounds are physical margins, not statistics.
#[test]
fn test_1_3_high_frequency_amplitude_is_largest_at_the_lowest_slow_angle() {
    let cfg = aerodeck::cases::get("bb3t-c1-test1-3").unwrap();
    let scheduled = aerodeck::run::run(&cfg, None).unwrap();
    assert!(scheduled.diverged.is_none(), "{:?}", scheduled.diverged);
    let frozen = aerodeck::run::run(
        &cfg.with_overrides(&["aero.rm.schedule_on_slow_angle=false".into()])
            .unwrap(),
        None,
    )
    .unwrap();
    for (channel, minimum) in [("theta", 1.5), ("z", 1.3)] {
        let (lo, hi) = envelope_by_slow_angle(&scheduled, channel);
        let (flo, fhi) = envelope_by_slow_angle(&frozen, channel);
        println!("{channel}: HF envelope {lo:.4e} at the lowest fifth of the slow angle, {hi:.4e} at the highest: ratio {:.2} (frozen schedule {:.2})", lo / hi, flo / fhi);
        assert!(lo / hi > minimum, "{channel}: ratio {}", lo / hi);
        assert!(
            lo / hi > flo / fhi + 0.4,
            "{channel}: scheduled {} vs frozen {}",
            lo / hi,
            flo / fhi
        );
    }
}

/// The shipped bb3t parameters share their poles across the four tabulated angles (the
/// joint fit), so the bank runs one set of states per element, not one per element and
/// angle: its state count is at most that of one angle's elements summed over the terms.
#[test]
fn shipped_bb3t_elements_share_their_states_across_angles() {
    let params =
        RmParameters::from_toml(aerodeck::rheology::builtin_parameters("bb3t").unwrap()).unwrap();
    let one_angle: usize = params
        .terms
        .iter()
        .map(|t| t.orders().iter().map(|o| o.n_states()).sum::<usize>())
        .sum();
    assert!(params.terms.iter().all(|t| t.angles.len() == 4));
    let bank = RmBank::new(&params, RHO, CHORD, LENGTH, true, true).unwrap();
    println!(
        "bb3t: {} RM states for {} terms at 4 angles ({one_angle} per angle)",
        bank.n_states(),
        params.terms.len()
    );
    assert!(
        bank.n_states() <= one_angle,
        "{} states, {one_angle} per angle",
        bank.n_states()
    );
}

/// The shipped parameters of the single-angle datasets are what the identification writes
/// today: the same element orders per term and the same transfer functions, to 1e-6 of the
/// term's largest modulus over Ω 0.1–5 (Levenberg–Marquardt stops at a relative cost change
/// of 1e-12, so two runs of the same code agree far closer; a change of the fit shows up at
/// the percent level). Error targets as shipped: 2 % (the default) for the measured bb3nt,
/// 1 % for the analytic flat plates (no scatter in the data; `identify --error-target 0.01`,
/// which puts the RM flutter speed within 0.5 % of the exact Theodorsen one). The flutter
/// anchor is the p-k flutter V* of the case each file was identified for (docs/rheology.md),
/// as its report states.
#[test]
fn shipped_bb3nt_parameters_are_reproducible() {
    shipped_parameters_are_reproducible(
        "bb3nt",
        0.02,
        "bb3t-c2-decay",
        &[
            "aero.dataset=\"bb3nt\"".to_string(),
            "structure.mounting_angle_deg=0.0".to_string(),
        ],
    );
}

#[test]
fn shipped_flat_plate_parameters_are_reproducible() {
    shipped_parameters_are_reproducible(
        "flat-plate",
        0.01,
        "iabse-11a",
        &["aero.dataset=\"flat-plate\"".to_string()],
    );
}

#[test]
fn shipped_flat_plate_davenport_parameters_are_reproducible() {
    shipped_parameters_are_reproducible("flat-plate-davenport", 0.01, "iabse-11a", &[]);
}

/// The Great Belt section (IABSE 11c, 3 DOF, from its published flutter derivatives) at the
/// default 2 % target, which its F_y terms miss (quality 1 in its report), and the default
/// state budget (8, which passes the stability check: `max_states` in its report).
/// Passes; costs 40 CPU-s (the bb3nt test beside it 36 CPU-s, same run), more than the
/// suite's budget has room for: run it with `--ignored` after a change of the identification.
#[test]
#[ignore = "40 CPU-s, over the test budget: run with --ignored"]
fn shipped_greatbelt_parameters_are_reproducible() {
    shipped_parameters_are_reproducible("greatbelt", 0.02, "iabse-11c", &[]);
}

/// Re-identify dataset `name` for `case` with `sets` and compare with its shipped file.
fn shipped_parameters_are_reproducible(name: &str, error_target: f64, case: &str, sets: &[String]) {
    use aerodeck::analysis::{flutter::default_speeds, rm_check};
    let ds = aerodeck::dataset::load(name).unwrap();
    let cfg = aerodeck::cases::get(case)
        .unwrap()
        .with_overrides(sets)
        .unwrap();
    let qstc = rm_check::qstc_only(&cfg).unwrap();
    let anchor = rm_check::reference_flutter(&cfg, &default_speeds(&qstc).unwrap())
        .unwrap()
        .expect("p-k flutter")
        .vstar;
    let report: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(format!(
            "{}/data/rm/{name}-report.json",
            env!("CARGO_MANIFEST_DIR")
        ))
        .unwrap(),
    )
    .unwrap();
    assert_eq!(
        report["flutter_anchor_vstar"].as_f64(),
        Some(anchor),
        "{name}"
    );
    let options = FitOptions {
        error_target,
        anchor_vstar: Some(anchor),
        ..FitOptions::default()
    };
    let shipped =
        RmParameters::from_toml(aerodeck::rheology::builtin_parameters(name).unwrap()).unwrap();
    let (now, _, _) =
        aerodeck::rheology::from_dataset::identify_dataset(&ds, &options, &mut |_, _| {}).unwrap();
    assert_eq!(now.terms.len(), shipped.terms.len(), "{name}: terms");
    for (a, b) in now.terms.iter().zip(&shipped.terms) {
        assert_eq!(
            (a.force, a.input, a.orders()),
            (b.force, b.input, b.orders()),
            "{name}"
        );
        let h = |t: &TermParameters, omega: f64| -> Complex<f64> {
            t.angles[0].elements.iter().map(|e| e.transfer(omega)).sum()
        };
        let omegas: Vec<f64> = (0..50).map(|i| 0.1 * 1.083f64.powi(i)).collect();
        let scale = omegas.iter().map(|&w| h(b, w).norm()).fold(0.0, f64::max);
        for &w in &omegas {
            assert!(
                (h(a, w) - h(b, w)).norm() <= 1e-6 * scale,
                "{name} {:?}/{:?} at Ω {w}: {} vs {}",
                a.force,
                a.input,
                h(a, w),
                h(b, w)
            );
        }
    }
}
