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
/// most resonant row), records sized for a 5 % standard error on the narrowest-band DOF (y),
/// in the linear regime: the case's turbulence intensities divided by 5 (I_u 2 %, I_w 1 %).
/// At the benchmark's own intensities the nonlinear QSTC is not its linearisation: F_y
/// carries −C_L(θ+ψ) sin ψ ≈ −K_L ψ², 21 × the linear coefficient K_D − C_L, so at
/// I_w = 5 % the quadratic drag force is 1.5 × the linear one and σ_y exceeds the linear FD
/// (README, IABSE 11c); the quadratic share falls with the intensity, the linear σ ratios
/// below do not.
/// 1. The nonlinear RM section's σ_y, σ_z, σ_θ·B/2 agree with the frequency domain of its
///    own linearisation within 3 standard errors (a false alarm once in ~370 independent
///    seeds per number).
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
    let cfg = case("iabse-11c")
        .with_overrides(&[
            "wind.turbulence.intensity_u=0.02".to_string(),
            "wind.turbulence.intensity_w=0.01".to_string(),
        ])
        .unwrap();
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
