//! IABSE TG3.1 steps 11a/11c in the frequency domain from flutter derivatives, and the
//! benchmark's admittance convention (Davenport's χ_D on the force amplitude, model-spec §7).

use aerodeck::aero::admittance::davenport;
use aerodeck::analysis::benchmark::step_11c::{self, section, MODE_SPEEDS, RESPONSE_SPEEDS};
use aerodeck::analysis::derivative_fd::Buffeting;

fn case(name: &str) -> aerodeck::config::Config {
    aerodeck::cases::get(name).expect("built-in case")
}

/// The response PSD with Davenport on is the one without times χ_D² at every frequency and
/// speed of a sweep (amplitude admittance: the force spectrum carries its square). Pure
/// arithmetic: 1e-12 relative.
#[test]
fn davenport_enters_the_response_psd_squared() {
    let cfg = case("iabse-11c");
    let (sec, t, b) = section(&cfg).unwrap();
    let plain = Buffeting {
        davenport: false,
        ..b
    };
    for v in [0.1, 2.0, 15.0, 45.0] {
        for k in 0..40 {
            let f = 0.002 * 1.2f64.powi(k);
            let (with, without) = (
                sec.buffeting_psd(&t, &b, v, f, [1e-3, 2e-3]),
                sec.buffeting_psd(&t, &plain, v, f, [1e-3, 2e-3]),
            );
            let chi2 = davenport(f, sec.chord, v).powi(2);
            for d in 0..3 {
                assert!(
                    (with[d] - chi2 * without[d]).abs() <= 1e-12 * without[d],
                    "V {v} f {f} dof {d}: {} vs χ_D² {chi2} × {}",
                    with[d],
                    without[d]
                );
            }
        }
    }
}

/// The minimum-phase filter the time domain applies fits χ_D (amplitude) within its stated
/// error over the fit band. (Measured: 3 pairs 1.26 %, 4 pairs 1.72 %: the Levenberg–Marquardt
/// start of 4 pairs ends in a worse local optimum than 3; printed for 3–6, not asserted.)
#[test]
fn davenport_filter_fits_the_amplitude_admittance() {
    use aerodeck::aero::admittance::{
        MinimumPhase, DAVENPORT_FIT_ERROR, DAVENPORT_PAIRS, FIT_BAND,
    };
    for n in 3..=6 {
        let e = MinimumPhase::fit_davenport(n).max_relative_error(FIT_BAND);
        println!("{n} pairs: max |H|/χ_D − 1 = {e:.4}");
        if n == DAVENPORT_PAIRS {
            assert!(e < DAVENPORT_FIT_ERROR, "{e}");
        }
    }
}

/// Step 11c: the p-k flutter speed agrees with the k-method on the same derivatives (both
/// solve det = 0 at flutter; 0.5 % is their iteration tolerance), every number is finite,
/// the torsional damping falls with speed, σ grows with speed, and the JSON has no NaN.
#[test]
fn step_11c_frequency_domain_is_consistent() {
    let cfg = case("iabse-11c");
    let b = step_11c::run(&cfg, &RESPONSE_SPEEDS, None).unwrap();
    let (sec, t, _) = section(&cfg).unwrap();
    let vstars: Vec<f64> = (1..=400).map(|k| 0.1 * k as f64).collect();
    let km = sec.k_flutter(&t, &vstars, 1e-8).unwrap();
    println!("{b:#?}\nk-method {km:?}");
    assert!(
        (km.speed / b.flutter_speed - 1.0).abs() < 5e-3,
        "k-method {} vs p-k {} m/s",
        km.speed,
        b.flutter_speed
    );
    assert_eq!(b.torsion.len(), MODE_SPEEDS.len());
    for w in b.torsion.windows(2) {
        assert!(w[1].damping_ratio < w[0].damping_ratio, "{w:?}");
    }
    for r in &b.torsion {
        // the torsional mode stays near its still-air 0.278 Hz (coupled flutter lowers it)
        assert!(r.frequency > 0.15 && r.frequency < 0.3, "{r:?}");
        assert_eq!(r.damping_ratio < 0.0, r.v > b.flutter_speed, "{r:?}");
    }
    let below: Vec<_> = RESPONSE_SPEEDS
        .iter()
        .filter(|&&v| v < b.flutter_speed)
        .collect();
    assert_eq!(b.response.len(), below.len());
    for w in b.response.windows(2) {
        assert!(
            w[1].std_y_fd > w[0].std_y_fd
                && w[1].std_z_fd > w[0].std_z_fd
                && w[1].std_theta_half_b_fd > w[0].std_theta_half_b_fd,
            "{w:?}"
        );
    }
    let text = serde_json::to_string(&b).unwrap();
    assert!(!text.contains("NaN") && !text.contains("null"), "{text}");
}

/// Two independent routes to the 11a frequency-domain σ agree: the benchmark's linearised
/// model (structure + QSTC + Theodorsen RMs, quasi-steady buffeting × exact χ_D²) and the
/// receptance straight from the flat plate's Theodorsen derivatives. Tolerance 3 %: the RM
/// fit of the Theodorsen transfer functions (fit errors 0.3–0.8 %, data/rm/flat-plate-davenport-errors.csv)
/// moves the aeroelastic damping the resonant σ depends on.
#[test]
fn step_11a_derivative_route_matches_the_linearised_model() {
    use aerodeck::analysis::benchmark::{run, Settings};
    let cfg = case("iabse-11a");
    let settings = Settings {
        speeds: vec![15.0, 45.0],
        ..Settings::default()
    };
    let lin = run(&cfg, &settings, None).unwrap();
    let (sec, t, b) = section(&cfg).unwrap();
    let turb = cfg.wind.turbulence.clone().unwrap();
    for r in &lin.rows {
        let v = r.v;
        let psd = |f: f64| {
            [
                0.0,
                aerodeck::wind::turbulence::von_karman_w(
                    f,
                    turb.intensity_w * v,
                    turb.length_scale_w,
                    v,
                ) / (v * v),
            ]
        };
        let modes: Vec<_> = sec
            .pk_eigenvalues(
                &t,
                v,
                &[
                    Some(nalgebra::Complex::new(0.0, std::f64::consts::TAU * 0.1)),
                    Some(nalgebra::Complex::new(0.0, std::f64::consts::TAU * 0.278)),
                ],
            )
            .unwrap()
            .into_iter()
            .flatten()
            .collect();
        let s = sec
            .buffeting_response(&t, &b, v, &psd, &modes, turb.max_frequency.unwrap())
            .unwrap();
        let (z, th) = (s.sigma[1], s.sigma[2] * 15.5);
        println!(
            "V {v}: σz lin {:?} deriv {z:.4e}; σθB/2 lin {:?} deriv {th:.4e}",
            r.std_z_fd, r.std_theta_half_b_fd
        );
        assert!((r.std_z_fd.unwrap() / z - 1.0).abs() < 0.03);
        assert!((r.std_theta_half_b_fd.unwrap() / th - 1.0).abs() < 0.03);
    }
}

/// Step 11c time domain at two speeds (30 m/s, and 60 m/s = 0.83 of the flutter speed, the
/// most resonant row) at the benchmark's full turbulence intensities, records sized for a
/// 5 % standard error on the narrowest-band DOF (y). The time domain is the section
/// linearised about the mean wind (`aero.linearized`), as linear buffeting theory defines
/// the benchmark; the nonlinear section departs from it at these intensities (the README's
/// IABSE 11c table: F_y's −K_L ψ² is 1.5 × its linear part at I_w = 5 %).
/// 1. The linearised RM section's σ_y, σ_z, σ_θ·B/2 agree with its frequency domain
///    within 3 standard errors (a false alarm once in ~370 independent seeds per number).
/// 2. That linearisation agrees with the frequency domain straight from the flutter
///    derivatives within the bound the RM fit error implies. The fit error enters σ through
///    the in-wind modes: the resonant σ² ≈ π f S_F(f)/(4ζ k_eff²) with k_eff ∝ f², so
///    δσ/σ ≤ ½|δζ/ζ| + (10/3)|δf/f| (|d ln σ²/d ln f| ≤ 3 + 5/3 for the von Kármán inertial
///    range + 2 for χ_D² ~ f⁻²), taken between the RM section's and the p-k modes of the
///    same DOF, plus the minimum-phase Davenport fit error on the force amplitude
///    ([`DAVENPORT_FIT_ERROR`]); the background part depends on the admittance only, so
///    the bound is an upper one.
#[test]
fn step_11c_time_domain_agrees_with_its_frequency_domain() {
    use aerodeck::aero::admittance::DAVENPORT_FIT_ERROR;
    use aerodeck::analysis::benchmark::{step_11c::TimeDomainInput, Record};
    use aerodeck::analysis::modal::{self, Dof};
    use aerodeck::config::Config;
    use aerodeck::wind::{Wind, WindError, WindField};
    use std::f64::consts::TAU;
    let started = std::time::Instant::now();
    let cfg = case("iabse-11c");
    let wind = |c: &Config, duration: f64| -> Result<Box<dyn WindField>, WindError> {
        Ok(Box::new(Wind::from_config(&c.wind, duration, c.run.dt)?))
    };
    let target = 0.05;
    let td = TimeDomainInput {
        wind: &wind,
        record: Record::TargetError {
            error: target,
            max_duration: step_11c::RECORD,
        },
        progress: &|_| {},
        nonlinear: false,
    };
    let b = step_11c::run(&cfg, &[30.0, 60.0], Some(td)).unwrap();
    println!("{b:#?}");
    let text = serde_json::to_string(&b).unwrap();
    assert!(!text.contains("NaN") && !text.contains("null"), "{text}");
    let (sec, t, _) = section(&cfg).unwrap();
    for r in &b.response {
        assert_eq!(r.status, "stable", "{r:?}");
        let v = r.v;
        let rows = [
            (
                "y",
                Dof::Sway,
                r.std_y_td,
                r.td_standard_error_y,
                r.std_y_fd_model,
                r.std_y_fd,
            ),
            (
                "z",
                Dof::Heave,
                r.std_z_td,
                r.td_standard_error_z,
                r.std_z_fd_model,
                r.std_z_fd,
            ),
            (
                "θB/2",
                Dof::Torsion,
                r.std_theta_half_b_td,
                r.td_standard_error_theta,
                r.std_theta_half_b_fd_model,
                r.std_theta_half_b_fd,
            ),
        ];
        let rm = modal::modes_at(&cfg, v, None).unwrap().modes;
        let pk = step_11c::modes_at(&sec, &t, v).unwrap();
        for (k, (name, dof, td, eps, model, deriv)) in rows.into_iter().enumerate() {
            let (td, eps, model) = (td.unwrap(), eps.unwrap(), model.unwrap());
            // the record is sized for the target on the narrowest band: no DOF above it
            assert!(eps <= target * 1.001, "V {v} {name}: ε {eps}");
            assert!(
                (td / model - 1.0).abs() < 3.0 * eps,
                "V {v} m/s σ_{name}: TD {td} vs its FD {model} m, 3ε = {}",
                3.0 * eps
            );
            let m = rm.iter().find(|m| m.dof == dof).expect("RM mode");
            let p = pk[k].expect("p-k branch");
            let (f_pk, zeta_pk) = (p.norm() / TAU, -p.re / p.norm());
            let bound = DAVENPORT_FIT_ERROR
                + 0.5 * (m.damping_ratio / zeta_pk - 1.0).abs()
                + 10.0 / 3.0 * (m.frequency / f_pk - 1.0).abs();
            println!(
                "V {v} m/s σ_{name}: TD {td:.4} ± {:.4}, FD model {model:.4}, FD derivatives {deriv:.4} m (model/deriv − 1 = {:+.4}, bound {bound:.4}: ζ RM {:.4} p-k {zeta_pk:.4}, f RM {:.4} p-k {f_pk:.4} Hz)",
                td * eps,
                model / deriv - 1.0,
                m.damping_ratio,
                m.frequency
            );
            assert!(
                (model / deriv - 1.0).abs() < bound,
                "V {v} m/s σ_{name}: FD model {model} vs derivatives {deriv} m, bound {bound}"
            );
        }
    }
    println!("cost {:.1} s", started.elapsed().as_secs_f64());
}

/// `aero.linearized` is the tangent of the nonlinear section: on three decks (Great Belt
/// 3 DOF from published derivatives, bb3t scheduled on four angles at its 3° mounting, the
/// flat plate with Davenport RMs) and speeds from 0.5 m/s to above flutter (bb3t: to 20 m/s,
/// above its 15.7 m/s flutter speed), the central
/// difference Jacobians (A, B) of the two models agree to 1e-6 of each row's largest entry
/// (their truncation error is ~1e-10 of it, analysis::linearize, where the C¹ PCHIP curves
/// are smooth: bb3t is mounted at 3.1°, off its table's 0.25° knots, where the central
/// difference of the nonlinear model would be O(h) = 1e-5); and the linearised
/// forces and RM rates are exactly linear in the motion and the gust: doubling a
/// turbulence-sized excursion (u 0.2 V, w 0.1 V, velocities of that order) doubles the
/// departure from equilibrium to round-off (1e-9), where the nonlinear section departs
/// from linearity by > 1e-3 (the ψ², V_r² and flow-angle terms).
#[test]
fn linearized_section_is_the_exact_tangent_of_the_nonlinear_one() {
    use aerodeck::aero::Motion;
    use aerodeck::aero_state::AeroInputs;
    use aerodeck::analysis::linearize;
    use aerodeck::section::{build_model, StateLayout};
    use aerodeck::wind::WindSample;
    // bb3t up to 20 m/s: its static equilibrium diverges below 45 m/s
    for (name, speeds) in [
        ("iabse-11c", [0.5, 5.0, 20.0, 45.0, 80.0]),
        ("bb3t-c1-decay", [0.5, 2.0, 5.0, 14.0, 20.0]),
        ("iabse-11a", [0.5, 5.0, 20.0, 45.0, 80.0]),
    ] {
        for v in speeds {
            let mut sets = vec![format!("wind.mean_speed={v:?}")];
            if name.starts_with("bb3t") {
                sets.push("structure.mounting_angle_deg=3.1".into());
            }
            let cfg = case(name).with_overrides(&sets).unwrap();
            let nonlinear = build_model(&cfg).unwrap();
            let linear = build_model(
                &cfg.clone()
                    .with_overrides(&["aero.linearized=true".to_string()])
                    .unwrap(),
            )
            .unwrap();
            let (ln, ll) = (linearize(&nonlinear), linearize(&linear));
            assert_eq!(ln.states, ll.states, "{name} V {v}");
            for (mn, ml, what) in [(&ln.a, &ll.a, "A"), (&ln.b, &ll.b, "B")] {
                for r in 0..mn.nrows() {
                    let scale = mn.row(r).amax().max(1e-300);
                    let diff = (mn.row(r) - ml.row(r)).amax();
                    assert!(
                        diff <= 1e-6 * scale,
                        "{name} V {v} m/s {what} row {r}: |Δ| {diff:e} of {scale:e}"
                    );
                }
            }
            // exact linearity of the linearised forces and RM rates (not the slow-angle
            // filter's rate, which follows the kinematic angle and drives nothing here)
            let x0 = ll.x0.clone();
            let aux0: Vec<f64> = x0.as_slice()[StateLayout::AERO..].to_vec();
            let excursion = |model: &aerodeck::section::SectionModel, s: f64| {
                let mut disp = [x0[0], x0[1], x0[2]];
                let mut vel = [0.0; 3];
                for d in 0..3 {
                    disp[d] += s * [0.3, -0.2, 0.01][d];
                    vel[d] = s * [0.05 * v, -0.03 * v, 0.02 * v / 31.0][d];
                }
                let aux: Vec<f64> = aux0.iter().map(|a| a + 0.01 * s).collect();
                let inp = AeroInputs {
                    wind: WindSample {
                        mean_speed: v,
                        u: s * 0.2 * v,
                        w: s * 0.1 * v,
                    },
                    motion: Motion { disp, vel },
                };
                let mut rates = vec![0.0; aux.len()];
                let f = model.aero.evaluate(&inp, &aux, &mut rates);
                let mut out = f.force.to_vec();
                out.extend_from_slice(&rates[1..]);
                out
            };
            let departure = |model: &aerodeck::section::SectionModel| {
                let (f0, f1, f2) = (
                    excursion(model, 0.0),
                    excursion(model, 1.0),
                    excursion(model, 2.0),
                );
                let gap = |r: std::ops::Range<usize>| {
                    let scale = r.clone().map(|i| (f1[i] - f0[i]).abs()).fold(0.0, f64::max);
                    r.map(|i| ((f2[i] - f0[i]) - 2.0 * (f1[i] - f0[i])).abs())
                        .fold(0.0, f64::max)
                        / scale.max(1e-300)
                };
                (gap(0..3), gap(3..f0.len()))
            };
            let ((fl, rl), (fn_, _)) = (departure(&linear), departure(&nonlinear));
            println!("{name} V {v} m/s: departure from linearity: forces {fl:.1e}, RM rates {rl:.1e} linearised; forces {fn_:.1e} nonlinear");
            assert!(
                fl < 1e-9 && rl < 1e-9,
                "{name} V {v} m/s: linearised section {fl:e} {rl:e}"
            );
            assert!(fn_ > 1e-3, "{name} V {v} m/s: nonlinear section {fn_:e}");
        }
    }
}
