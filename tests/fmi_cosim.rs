//! Both FMUs driven through the `fmi` crate's FMI 2.0 importer: lifecycle, equality with the
//! library run, independent instances in threads, FMU state rollback, serialisation into a
//! fresh instance, reset, divergence.

mod common;

use aerodeck::aero::Motion;
use aerodeck::aero_state::AeroInputs;
use aerodeck::config::IntegratorKind;
use aerodeck::fmi2::Fmu;
use aerodeck::force_element::{ElementInputs, ForceElement};
use aerodeck::section::build_model;
use aerodeck::simulation::{Simulation, StepSettings};
use aerodeck::wind::WindSample;
use common::*;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::fmi2::Fmi2Error;
use fmi::traits::{FmiInstance, FmiStatus};

const H: f64 = 0.01;

/// The FMU runs the library's `Simulation` with the same configuration and the same held
/// inputs, so its outputs must be bit-identical to a direct library run: tolerance 0.
#[test]
fn section_equals_library_run_with_held_inputs() {
    let import = import(Fmu::Section);
    let mut inst = import.instantiate_cs("section", false, true).unwrap();
    initialize(&mut inst);
    let fmu = run_section(&mut inst, 0.0, 300, H);

    let cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
    let model = build_model(&cfg).unwrap();
    let settings = StepSettings {
        integrator: IntegratorKind::Rk4,
        max_step: 1e-3,
        ..StepSettings::from_run(&cfg.run)
    };
    let w0 = WindSample {
        mean_speed: cfg.wind.mean_speed,
        u: 0.0,
        w: 0.0,
    };
    let mut sim = Simulation::new(model, settings, 0.0, &w0, true, [0.0; 3]);
    for (k, row) in fmu.iter().enumerate() {
        let t = k as f64 * H;
        sim.advance_held(H, WindSample { w: gust(t), ..w0 })
            .unwrap();
        let o = sim.outputs(&WindSample { w: gust(t), ..w0 });
        let lib = [
            o.disp[1],
            o.disp[2],
            o.vel[1],
            o.vel[2],
            o.force[1],
            o.force[2],
            o.alpha,
            o.slow_angle,
        ];
        assert_eq!(row.as_slice(), lib.as_slice(), "step {k}");
    }
    // the response is not trivial: the gust moves the deck
    let theta: Vec<f64> = fmu.iter().map(|r| r[1]).collect();
    let swing = theta.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - theta.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(swing > 1e-4, "theta swing {swing} rad");
    let mut status = [7];
    inst.get_integer(&[vr(Fmu::Section, "status")], &mut status)
        .unwrap();
    assert_eq!(status, [0]);
    Common::terminate(&mut inst).unwrap();
}

/// Outputs read from the state alone (motion, slow angle) skip the right-hand side that the
/// forces need: read alone they must equal, bit for bit, the same outputs read together with
/// a force (the same state; tolerance 0), in both FMUs, and never come back NaN.
#[test]
fn state_outputs_read_alone_equal_those_read_with_forces() {
    let state = ["y", "z", "theta", "ydot", "zdot", "thetadot", "slow_angle"];
    let with_force = [
        "y",
        "z",
        "theta",
        "ydot",
        "zdot",
        "thetadot",
        "slow_angle",
        "Fz",
    ];
    for f in [Fmu::Section, Fmu::Forces] {
        let import = import(f);
        let mut inst = import
            .instantiate_cs("state-outputs", false, false)
            .unwrap();
        initialize(&mut inst);
        for k in 0..100 {
            let t = k as f64 * H;
            set(&mut inst, f, &["w"], &[gust(t)]).unwrap();
            if f == Fmu::Forces {
                let s = (std::f64::consts::TAU * 2.0 * t).sin();
                set(
                    &mut inst,
                    f,
                    &["z", "theta", "zdot", "thetadot"],
                    &[0.01 * s, 0.02 * s, 0.05 * s, 0.1 * s],
                )
                .unwrap();
            }
            inst.do_step(t, H, true).unwrap();
            let alone = get(&mut inst, f, &state);
            let together = get(&mut inst, f, &with_force);
            assert!(
                alone.iter().all(|v| v.is_finite()),
                "{f:?} step {k}: {alone:?}"
            );
            assert_eq!(alone.as_slice(), &together[..state.len()], "{f:?} step {k}");
        }
        let slow_angle = get(&mut inst, f, &["slow_angle"])[0];
        assert!(
            slow_angle != 0.0,
            "{f:?}: the slow angle follows the flow ({slow_angle} rad)"
        );
    }
}

/// Parameters set through the FMI reach the model (read back after initialisation).
#[test]
fn parameters_apply_and_read_back() {
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = import.instantiate_cs("params", false, false).unwrap();
    set(&mut inst, f, &["f_theta", "zeta_theta"], &[2.5, 0.01]).unwrap();
    inst.set_boolean(&[vr(f, "restrained_z")], &[1]).unwrap();
    initialize(&mut inst);
    assert_eq!(
        get(&mut inst, f, &["f_theta", "zeta_theta", "internal_step"]),
        vec![2.5, 0.01, 1e-3]
    );
    let mut b = [0];
    inst.get_boolean(&[vr(f, "restrained_z")], &mut b).unwrap();
    assert_eq!(b, [1]);
    let rows = run_section(&mut inst, 0.0, 50, H);
    assert!(
        rows.iter().all(|r| r[0] == 0.0 && r[2] == 0.0),
        "z restrained stays at zero"
    );
}

/// Two instances in two threads with different parameters: each equals its own
/// single-threaded run (no shared state) and they differ from each other.
#[test]
fn instances_in_threads_are_independent() {
    let run = |f_theta: f64| {
        let import = import(Fmu::Section);
        let mut inst = import
            .instantiate_cs(&format!("thread-{f_theta}"), false, false)
            .unwrap();
        set(&mut inst, Fmu::Section, &["f_theta"], &[f_theta]).unwrap();
        initialize(&mut inst);
        run_section(&mut inst, 0.0, 200, H)
    };
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| run(2.38));
        let b = s.spawn(|| run(3.0));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, run(2.38));
    assert_eq!(b, run(3.0));
    assert_ne!(a, b);
}

/// Get state, advance, set state back, advance again: identical outputs.
#[test]
fn fmu_state_rollback_reproduces_outputs() {
    let import = import(Fmu::Section);
    let mut inst = import.instantiate_cs("rollback", false, false).unwrap();
    initialize(&mut inst);
    run_section(&mut inst, 0.0, 100, H);
    let state = inst.get_fmu_state().unwrap();
    let first = run_section(&mut inst, 1.0, 50, H);
    inst.set_fmu_state(&state).ok().unwrap();
    let again = run_section(&mut inst, 1.0, 50, H);
    assert_eq!(first, again);
}

/// Serialise, deserialise into a freshly instantiated (not initialised) instance, continue:
/// identical continuation. The byte format is JSON of the full snapshot + parameters.
#[test]
fn serialized_state_continues_in_fresh_instance() {
    let f = Fmu::Section;
    let import_a = import(f);
    let mut a = import_a.instantiate_cs("a", false, false).unwrap();
    set(&mut a, f, &["zeta_z"], &[0.02]).unwrap();
    initialize(&mut a);
    run_section(&mut a, 0.0, 120, H);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let cont_a = run_section(&mut a, 1.2, 60, H);

    let import_b = import(f);
    let mut b = import_b.instantiate_cs("b", false, false).unwrap();
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().unwrap();
    assert_eq!(
        get(&mut b, f, &["zeta_z"]),
        vec![0.02],
        "parameters travel with the state"
    );
    let cont_b = run_section(&mut b, 1.2, 60, H);
    assert_eq!(cont_a, cont_b);
}

/// fmi2Reset returns to the instantiated state with the start values; a second run equals
/// the first.
#[test]
fn reset_reproduces_first_run() {
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = import.instantiate_cs("reset", false, false).unwrap();
    initialize(&mut inst);
    let first = run_section(&mut inst, 0.0, 80, H);
    FmiInstance::reset(&mut inst).unwrap();
    initialize(&mut inst);
    assert_eq!(run_section(&mut inst, 0.0, 80, H), first);
}

/// Variable communication steps: 0.01 s then 0.004 s then 0.013 s steps; the internal
/// step count follows ceil(H / internal_step) so each step is integrated by RK4 steps ≤ 1 ms.
/// Compared with the library doing the same held steps: tolerance 0 (same code path).
#[test]
fn variable_communication_steps() {
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = import.instantiate_cs("variable", false, false).unwrap();
    initialize(&mut inst);
    let cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
    let model = build_model(&cfg).unwrap();
    let settings = StepSettings {
        integrator: IntegratorKind::Rk4,
        max_step: 1e-3,
        ..StepSettings::from_run(&cfg.run)
    };
    let w0 = WindSample {
        mean_speed: cfg.wind.mean_speed,
        u: 0.0,
        w: 0.0,
    };
    let mut sim = Simulation::new(model, settings, 0.0, &w0, true, [0.0; 3]);
    let mut t = 0.0;
    for (k, h) in [0.01, 0.004, 0.013].iter().cycle().take(90).enumerate() {
        let w = WindSample { w: gust(t), ..w0 };
        set(&mut inst, f, &["w"], &[w.w]).unwrap();
        inst.do_step(t, *h, true).unwrap();
        sim.advance_held(*h, w).unwrap();
        let o = sim.outputs(&w);
        assert_eq!(
            get(&mut inst, f, &["z", "theta"]),
            vec![o.disp[1], o.disp[2]],
            "step {k}"
        );
        t += h;
    }
    assert!((inst.last_successful_time().unwrap() - t).abs() < 1e-12);
}

/// Configuration 2 above its flutter speed diverges: fmi2Discard, terminated, last
/// successful time at the last good communication point, status 1, no NaN outputs.
#[test]
fn diverging_run_discards_cleanly() {
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = import.instantiate_cs("flutter", false, false).unwrap();
    // bb3t configuration 2 (Table 2.5) at V = 17 m/s: above its flutter speed (14.9 m/s with
    // the calibrated reconstructed data), below torsional divergence. The flutter grows into a
    // limit cycle of |θ| ≈ 0.5 rad (the RMs at high angles are stabilising), so the run is
    // declared diverging at 0.3 rad.
    set(
        &mut inst,
        f,
        &[
            "f_z",
            "f_theta",
            "zeta_z",
            "zeta_theta",
            "V",
            "divergence_angle",
        ],
        &[1.37, 2.08, 0.0058, 0.0039, 17.0, 0.3],
    )
    .unwrap();
    initialize(&mut inst);
    // a one-step gust: the perturbation the flutter grows from (a steady w would move the
    // slow angle towards 5°, where the RMs of the calibrated data hold the limit cycle lower)
    set(&mut inst, f, &["w"], &[0.5]).unwrap();
    let mut t = 0.0;
    let outcome = loop {
        let step = inst.do_step(t, H, true);
        if t == 0.0 {
            set(&mut inst, f, &["w"], &[0.0]).unwrap();
        }
        match step {
            Ok(_) => t += H,
            Err(e) => break e,
        }
        assert!(t < 300.0, "no divergence within 300 s");
    };
    assert!(matches!(outcome, Fmi2Error::Discard), "{outcome:?}");
    assert!(inst.terminated().unwrap());
    assert!(
        (inst.last_successful_time().unwrap() - t).abs() < 1e-9,
        "last successful {} vs {t}",
        inst.last_successful_time().unwrap()
    );
    let mut status = [0];
    inst.get_integer(&[vr(f, "status")], &mut status).unwrap();
    assert_eq!(status, [1]);
    let out = get(&mut inst, f, &["theta", "z", "Fz", "alpha"]);
    assert!(out.iter().all(|v| v.is_finite()), "{out:?}");
    assert!(
        out[0].abs() <= 0.3,
        "theta kept at the last successful state"
    );
    assert!(inst.do_step(t, H, true).is_err(), "no step after a discard");
    Common::terminate(&mut inst).unwrap();
}

/// The force element equals the library's ForceElement with the same held inputs
/// (tolerance 0, same code path), and the acceleration inputs only act through the RM
/// added mass (zero with the RM bank of the default configuration).
#[test]
fn force_element_equals_library() {
    let f = Fmu::Forces;
    let import = import(f);
    let mut inst = import.instantiate_cs("forces", false, false).unwrap();
    initialize(&mut inst);
    let cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
    let model = build_model(&cfg).unwrap();
    let v = cfg.wind.mean_speed;
    let rest = AeroInputs {
        wind: WindSample {
            mean_speed: v,
            u: 0.0,
            w: 0.0,
        },
        motion: Motion::default(),
    };
    let mut el = ForceElement::new(model.aero.clone(), 1e-3, 0.5, 0.0, &rest);
    let names = [
        "V", "u", "w", "y", "z", "theta", "ydot", "zdot", "thetadot", "ydd", "zdd", "thetadd",
    ];
    for k in 0..200 {
        let t = k as f64 * H;
        let s = (std::f64::consts::TAU * 2.0 * t).sin();
        let x = [
            v,
            0.1 * s,
            gust(t),
            0.0,
            0.01 * s,
            0.02 * s,
            0.0,
            0.05 * s,
            0.1 * s,
            0.0,
            0.3 * s,
            1.0 * s,
        ];
        set(&mut inst, f, &names, &x).unwrap();
        let inputs = ElementInputs {
            aero: AeroInputs {
                wind: WindSample {
                    mean_speed: x[0],
                    u: x[1],
                    w: x[2],
                },
                motion: Motion {
                    disp: [x[3], x[4], x[5]],
                    vel: [x[6], x[7], x[8]],
                },
            },
            acc: [x[9], x[10], x[11]],
        };
        inst.do_step(t, H, true).unwrap();
        el.advance_extrapolated(H, &inputs).unwrap();
        let o = el.outputs(&inputs);
        assert_eq!(
            get(&mut inst, f, &["Fy", "Fz", "Ftheta", "alpha", "slow_angle"]),
            vec![o.force[0], o.force[1], o.force[2], o.alpha, o.slow_angle]
        );
    }
    let lift = get(&mut inst, f, &["Fz"])[0];
    assert!(lift.abs() > 1e-3, "the wind makes a force: Fz = {lift}");
}
