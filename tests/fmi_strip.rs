//! The strip FMU (`AeroDeckStrip`, N sections in one instance) through the `fmi` crate's
//! FMI 2.0 importer, against N `AeroDeckSection` instances given the same inputs: equal
//! outputs bit for bit, whole channels set and got in one call, divergence of one section,
//! state serialisation, the `threads` parameter.

mod common;

use aerodeck::fmi2::error::Status;
use aerodeck::fmi2::instance::Instance;
use aerodeck::fmi2::resources::resource_path;
use aerodeck::fmi2::variables::{Type, Value};
use aerodeck::fmi2::Fmu;
use common::*;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::Fmi2Error;
use fmi::traits::FmiStatus;
use std::sync::{Arc, Mutex};

/// The real outputs of a section, in the table's order.
const CHANNELS: [&str; 11] = [
    "y",
    "z",
    "theta",
    "ydot",
    "zdot",
    "thetadot",
    "Fy",
    "Fz",
    "Ftheta",
    "alpha",
    "slow_angle",
];

/// Value references of the channels `names` of `f`, block after block.
fn blocks(f: Fmu, names: &[&str]) -> Vec<u32> {
    names.iter().flat_map(|n| f.channel(n).unwrap()).collect()
}

/// Gusts (u, w) [m/s] of section `s` at time `t`: the default case's vertical gust, shifted
/// and scaled per section, and a slow along-wind swing, so every section moves differently.
fn gusts(s: usize, t: f64) -> (f64, f64) {
    let u = 0.4 * (2.0 * std::f64::consts::PI * 0.3 * t + s as f64).sin();
    let w = (0.5 + 0.4 * s as f64) * gust(t + 0.37 * s as f64);
    (u, w)
}

/// Every output of every section of a strip: one get of all real channels, one of status.
fn strip_outputs(inst: &mut InstanceCS, f: Fmu) -> Vec<Vec<f64>> {
    let n = f.sections();
    let vrs = blocks(f, &CHANNELS);
    let mut real = vec![0.0; vrs.len()];
    inst.get_real(&vrs, &mut real).expect("get_real");
    let mut status = vec![0; n];
    inst.get_integer(&blocks(f, &["status"]), &mut status)
        .expect("get_integer");
    (0..n)
        .map(|s| {
            let mut row: Vec<f64> = (0..CHANNELS.len()).map(|c| real[c * n + s]).collect();
            row.push(status[s] as f64);
            row
        })
        .collect()
}

fn single_outputs(inst: &mut InstanceCS) -> Vec<f64> {
    let mut row = get(inst, Fmu::Section, &CHANNELS);
    let mut status = [0];
    inst.get_integer(&[vr(Fmu::Section, "status")], &mut status)
        .unwrap();
    row.push(status[0] as f64);
    row
}

/// Parameters set on every instance before initialisation.
struct Case {
    reals: Vec<(&'static str, f64)>,
    switches: Vec<(&'static str, bool)>,
}

fn configure(inst: &mut InstanceCS, f: Fmu, case: &Case) {
    for (name, value) in &case.reals {
        set(inst, f, &[name], &[*value]).unwrap();
    }
    for (name, on) in &case.switches {
        inst.set_boolean(&[vr(f, name)], &[*on as i32]).unwrap();
    }
}

/// Set section `s`'s gusts of time `t` on the strip (one call for all sections).
fn set_strip_gusts(inst: &mut InstanceCS, f: Fmu, t: f64) {
    let n = f.sections();
    let (us, ws): (Vec<f64>, Vec<f64>) = (0..n).map(|s| gusts(s, t)).unzip();
    inst.set_real(&blocks(f, &["u", "w"]), &[us, ws].concat())
        .unwrap();
}

/// Each section of the strip is advanced by the single section's arithmetic
/// (`aerodeck::batch`), so with the same inputs its outputs equal those of an
/// `AeroDeckSection` instance bit for bit: tolerance 0. Swept over V from 0.2 m/s to the
/// default 13.3 m/s, the full model and QSTC only, per-section gusts and variable
/// communication steps; every output, status included, after every step. One lane group
/// and a remainder of 3 sections that advance one by one.
#[test]
fn strip_equals_single_sections_bit_for_bit() {
    let n = aerodeck::section::LANES + 3;
    let strip = Fmu::strip(n).unwrap();
    let (strip_import, single_import) = (import(strip), import(Fmu::Section));
    let steps = [0.01, 0.004, 0.013];
    // 0.2 m/s: just above the still-air speed 0.1 m/s under which the aerodynamics is off
    for v in [0.2, 6.0, 13.3] {
        for rm in [true, false] {
            let case = Case {
                reals: vec![("V", v), ("zeta_z", 0.006)],
                switches: vec![("rm_self_excited", rm), ("rm_buffeting", rm)],
            };
            let mut s = strip_import.instantiate_cs("strip", false, false).unwrap();
            configure(&mut s, strip, &case);
            let mut singles: Vec<InstanceCS> = (0..n)
                .map(|i| {
                    let mut inst = single_import
                        .instantiate_cs(&format!("section{i}"), false, false)
                        .unwrap();
                    configure(&mut inst, Fmu::Section, &case);
                    initialize(&mut inst);
                    inst
                })
                .collect();
            initialize(&mut s);
            let mut t = 0.0;
            let mut swing = vec![(f64::INFINITY, f64::NEG_INFINITY); n];
            for (k, h) in steps.iter().cycle().take(120).enumerate() {
                set_strip_gusts(&mut s, strip, t);
                s.do_step(t, *h, true).unwrap();
                let from_strip = strip_outputs(&mut s, strip);
                for (i, single) in singles.iter_mut().enumerate() {
                    let (u, w) = gusts(i, t);
                    set(single, Fmu::Section, &["u", "w"], &[u, w]).unwrap();
                    single.do_step(t, *h, true).unwrap();
                    let expected = single_outputs(single);
                    let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&from_strip[i]),
                        bits(&expected),
                        "V = {v} m/s, RMs {rm}, section {i}, step {k}: {:?} vs {expected:?}",
                        from_strip[i]
                    );
                    let theta = from_strip[i][2];
                    swing[i] = (swing[i].0.min(theta), swing[i].1.max(theta));
                }
                t += h;
            }
            // the sections respond, each differently: the comparison is not of rest states
            let ranges: Vec<f64> = swing.iter().map(|(lo, hi)| hi - lo).collect();
            assert!(ranges.iter().all(|r| *r > 0.0), "V {v}: {ranges:?}");
            assert!(ranges.windows(2).all(|p| p[0] != p[1]), "{ranges:?}");
            Common::terminate(&mut s).unwrap();
        }
    }
}

/// A channel is one block of consecutive value references; a set of one channel whose
/// value is out of range in one section is refused whole (nothing applied), and a value
/// reference past the table is refused.
#[test]
fn strip_channels_set_and_get_in_one_call() {
    let strip = Fmu::strip(16).unwrap();
    let import = import(strip);
    let mut s = import.instantiate_cs("blocks", false, false).unwrap();
    initialize(&mut s);
    let w = strip.channel("w").unwrap();
    assert_eq!(w.len(), 16);
    let vrs: Vec<u32> = w.clone().collect();
    assert!(vrs.windows(2).all(|p| p[1] == p[0] + 1));
    let values: Vec<f64> = (0..16).map(|i| 0.1 * i as f64).collect();
    s.set_real(&vrs, &values).unwrap();
    let mut back = vec![0.0; 16];
    s.get_real(&vrs, &mut back).unwrap();
    assert_eq!(back, values);
    let mut bad = values.clone();
    bad[5] = 1e6; // |w| ≤ 200 m/s
    assert!(s.set_real(&vrs, &bad).is_err());
    s.get_real(&vrs, &mut back).unwrap();
    assert_eq!(back, values, "a refused set applies nothing");
    let past = strip.variables().len() as u32;
    assert!(s.get_real(&[past], &mut [0.0]).is_err());
    assert_eq!(strip.channel("V").unwrap().len(), 1, "V is the deck's");
    Common::terminate(&mut s).unwrap();
}

/// One section driven past the divergence angle by a strong steady gust while the others
/// stay below it: the strip's step is fmi2Discard at the communication point where a single
/// section with that gust is discarded too, every section is kept at the last successful
/// time (outputs finite and equal to those before the step), status 1, terminated.
#[test]
fn strip_section_divergence_discards_like_the_single_section() {
    let n = 3;
    let strip = Fmu::strip(n).unwrap();
    let (strip_import, single_import) = (import(strip), import(Fmu::Section));
    let h = 0.01;
    let strong = |s: usize| if s == 1 { 4.0 } else { 0.0 };
    // the threshold between the quiet sections' θ and the gusted section's peak, taken from
    // a run without it (so nothing here is tuned to the model's numbers)
    let mut probe = strip_import.instantiate_cs("probe", false, false).unwrap();
    initialize(&mut probe);
    let ws: Vec<f64> = (0..n).map(strong).collect();
    probe.set_real(&blocks(strip, &["w"]), &ws).unwrap();
    let mut peak = vec![0.0f64; n];
    for k in 0..200 {
        probe.do_step(k as f64 * h, h, true).unwrap();
        for (p, row) in peak.iter_mut().zip(strip_outputs(&mut probe, strip)) {
            *p = p.max(row[2].abs());
        }
    }
    assert!(peak[1] > 1.2 * peak[0].max(peak[2]), "{peak:?}");
    let angle = 0.5 * (peak[1] + peak[0].max(peak[2]));

    let run =
        |inst: &mut InstanceCS, f: Fmu, set_w: &dyn Fn(&mut InstanceCS)| -> (f64, Fmi2Error) {
            set(inst, f, &["divergence_angle"], &[angle]).unwrap();
            initialize(inst);
            set_w(inst);
            let mut t = 0.0;
            loop {
                let before = match f {
                    Fmu::Strip(_) => strip_outputs(inst, f),
                    _ => vec![single_outputs(inst)],
                };
                match inst.do_step(t, h, true) {
                    Ok(_) => t += h,
                    Err(e) => {
                        let after = match f {
                            Fmu::Strip(_) => strip_outputs(inst, f),
                            _ => vec![single_outputs(inst)],
                        };
                        for (b, a) in before.iter().zip(&after) {
                            assert!(a.iter().all(|x| x.is_finite()), "{a:?}");
                            assert_eq!(b[..11], a[..11], "kept at the last successful state");
                            assert_eq!(a[11], 1.0, "status");
                        }
                        assert!(inst.terminated().unwrap());
                        assert!((inst.last_successful_time().unwrap() - t).abs() < 1e-12);
                        assert!(inst.do_step(t, h, true).is_err(), "no step after a discard");
                        break (t, e);
                    }
                }
                assert!(t < 2.0 + 1e-9, "no divergence within the probe's 2 s");
            }
        };
    let mut s = strip_import.instantiate_cs("strip", false, false).unwrap();
    let (t_strip, e) = run(&mut s, strip, &|i| {
        i.set_real(&blocks(strip, &["w"]), &ws).unwrap();
    });
    assert!(matches!(e, Fmi2Error::Discard), "{e:?}");
    let mut single = single_import
        .instantiate_cs("single", false, false)
        .unwrap();
    let (t_single, e) = run(&mut single, Fmu::Section, &|i| {
        set(i, Fmu::Section, &["w"], &[strong(1)]).unwrap()
    });
    assert!(matches!(e, Fmi2Error::Discard), "{e:?}");
    assert_eq!(t_strip, t_single);
    Common::terminate(&mut s).unwrap();
}

/// A serialised strip state restores in a fresh instance and continues identically
/// (tolerance 0), for a strip of the remainder only (5) and of a lane group and a remainder
/// of 3; a strip of another N refuses it.
#[test]
fn strip_state_serialises_into_fresh_instance() {
    for n in [5, aerodeck::section::LANES + 3] {
        strip_state_serialises(n);
    }
}

fn strip_state_serialises(n: usize) {
    let strip = Fmu::strip(n).unwrap();
    let import_a = import(strip);
    let mut a = import_a.instantiate_cs("a", false, false).unwrap();
    set(&mut a, strip, &["zeta_theta"], &[0.01]).unwrap();
    initialize(&mut a);
    let continue_run = |inst: &mut InstanceCS, from: usize| {
        (from..from + 40)
            .map(|k| {
                let t = k as f64 * 0.01;
                set_strip_gusts(inst, strip, t);
                inst.do_step(t, 0.01, true).unwrap();
                strip_outputs(inst, strip)
            })
            .collect::<Vec<_>>()
    };
    continue_run(&mut a, 0);
    let state = a.get_fmu_state().unwrap();
    let bytes = a.serialize_fmu_state(&state).unwrap();
    let expected = continue_run(&mut a, 40);

    let import_b = import(strip);
    let mut b = import_b.instantiate_cs("b", false, false).unwrap();
    let restored = b.deserialize_fmu_state(&bytes).unwrap();
    b.set_fmu_state(&restored).ok().unwrap();
    assert_eq!(get(&mut b, strip, &["zeta_theta"]), vec![0.01]);
    assert_eq!(continue_run(&mut b, 40), expected);

    let other = Fmu::strip(n + 1).unwrap();
    let import_c = import(other);
    let mut c = import_c.instantiate_cs("c", false, false).unwrap();
    assert!(c.deserialize_fmu_state(&bytes).is_err(), "another N");
    let single = import(Fmu::Section);
    let mut d = single.instantiate_cs("d", false, false).unwrap();
    initialize(&mut d);
    let st = d.get_fmu_state().unwrap();
    let single_bytes = d.serialize_fmu_state(&st).unwrap();
    assert!(
        b.deserialize_fmu_state(&single_bytes).is_err(),
        "a section's state"
    );
}

/// Inputs of force element `s` at time `t`: its gusts and a prescribed motion (heave and
/// pitch oscillations with their rates and accelerations, different per element).
fn element_inputs(s: usize, t: f64) -> [(&'static str, f64); 11] {
    let (u, w) = gusts(s, t);
    let om = 2.0 * std::f64::consts::PI * (1.9 + 0.1 * s as f64); // [rad/s]
    let (z, th) = (0.002 * (s as f64 + 1.0), 0.004 + 0.001 * s as f64); // [m], [rad]
    let (c, sn) = ((om * t).cos(), (om * t).sin());
    [
        ("u", u),
        ("w", w),
        ("y", 0.0),
        ("z", z * sn),
        ("theta", 0.05 + th * c),
        ("ydot", 0.0),
        ("zdot", z * om * c),
        ("thetadot", -th * om * sn),
        ("ydd", 0.0),
        ("zdd", -z * om * om * sn),
        ("thetadd", -th * om * om * c),
    ]
}

/// The force-element strip against N `AeroDeckForces` instances with the same wind and
/// motion: equal bit for bit (tolerance 0, the single element's arithmetic), every output
/// after every step, full model and QSTC only, V from 0.2 m/s.
#[test]
fn forces_strip_equals_single_elements_bit_for_bit() {
    let n = 3;
    let strip = Fmu::forces_strip(n).unwrap();
    let (strip_import, single_import) = (import(strip), import(Fmu::Forces));
    for v in [0.2, 13.3] {
        for rm in [true, false] {
            let case = Case {
                reals: vec![("V", v)],
                switches: vec![("rm_self_excited", rm), ("rm_buffeting", rm)],
            };
            let mut s = strip_import.instantiate_cs("strip", false, false).unwrap();
            configure(&mut s, strip, &case);
            let mut singles: Vec<InstanceCS> = (0..n)
                .map(|i| {
                    let name = format!("element{i}");
                    let mut inst = single_import.instantiate_cs(&name, false, false).unwrap();
                    configure(&mut inst, Fmu::Forces, &case);
                    initialize(&mut inst);
                    inst
                })
                .collect();
            initialize(&mut s);
            let mut forces = vec![(f64::INFINITY, f64::NEG_INFINITY); n];
            for k in 0..100 {
                let t = k as f64 * 0.01;
                let rows: Vec<_> = (0..n).map(|i| element_inputs(i, t)).collect();
                let names: Vec<&str> = rows[0].iter().map(|(name, _)| *name).collect();
                let values: Vec<f64> = (0..names.len())
                    .flat_map(|c| rows.iter().map(move |r| r[c].1))
                    .collect();
                s.set_real(&blocks(strip, &names), &values).unwrap();
                s.do_step(t, 0.01, true).unwrap();
                let from_strip = strip_outputs(&mut s, strip);
                for (i, single) in singles.iter_mut().enumerate() {
                    let (names, values): (Vec<&str>, Vec<f64>) = rows[i].iter().copied().unzip();
                    set(single, Fmu::Forces, &names, &values).unwrap();
                    single.do_step(t, 0.01, true).unwrap();
                    let mut expected = get(single, Fmu::Forces, &CHANNELS);
                    let mut status = [0];
                    single
                        .get_integer(&[vr(Fmu::Forces, "status")], &mut status)
                        .unwrap();
                    expected.push(status[0] as f64);
                    let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&from_strip[i]),
                        bits(&expected),
                        "V {v}, RMs {rm}, element {i}, step {k}"
                    );
                    let fz = from_strip[i][7];
                    forces[i] = (forces[i].0.min(fz), forces[i].1.max(fz));
                }
            }
            assert!(forces.iter().all(|(lo, hi)| hi > lo), "{forces:?}");
            Common::terminate(&mut s).unwrap();
        }
    }
}

/// A strip instance through the `fmi` importer with `threads` set, initialised.
fn strip_with_threads(import: &fmi::fmi2::import::Fmi2Import, f: Fmu, threads: i32) -> InstanceCS {
    let mut s = import
        .instantiate_cs(&format!("threads{threads}"), false, false)
        .unwrap();
    s.set_integer(&[vr(f, "threads")], &[threads]).unwrap();
    initialize(&mut s);
    s
}

/// The messages an instance logged: (status, message).
type Log = Arc<Mutex<Vec<(Status, String)>>>;

/// An instance of `f` in safe Rust (unpacked by `import`) whose log is kept in the vector
/// returned with it.
fn logged_instance(f: Fmu, import: &fmi::fmi2::import::Fmi2Import) -> (Instance, Log) {
    use fmi::traits::FmiImport;
    let res = resource_path(&import.canonical_resource_path_string()).unwrap();
    let log = Arc::new(Mutex::new(Vec::new()));
    let sink = log.clone();
    let inst = Instance::new(
        f,
        res,
        Box::new(move |status, _, message| sink.lock().unwrap().push((status, message.into()))),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    (inst, log)
}

/// Threads the model of a strip of `f` with `threads` set advances on, after
/// fmi2ExitInitializationMode.
fn threads_in_use(f: Fmu, import: &fmi::fmi2::import::Fmi2Import, threads: i32) -> usize {
    let (mut inst, _) = logged_instance(f, import);
    inst.set(
        &[vr(f, "threads")],
        vec![Value::Integer(threads)],
        Type::Integer,
    )
    .unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.threads().expect("the model is built")
}

/// `threads` splits a large strip over threads and leaves the results as on one thread, bit
/// for bit, every output after every step (section strip, full model, per-section gusts);
/// a strip under MIN_SECTIONS_PER_THREAD sections per thread stays on the calling thread.
#[test]
fn strip_threads_give_the_one_thread_results_bit_for_bit() {
    for (n, expected_threads) in [(1024, 2), (256, 1)] {
        let strip = Fmu::strip(n).unwrap();
        let import = import(strip);
        assert_eq!(threads_in_use(strip, &import, 1), 1);
        assert_eq!(
            threads_in_use(strip, &import, 2),
            expected_threads,
            "N = {n}"
        );
        let mut one = strip_with_threads(&import, strip, 1);
        let mut two = strip_with_threads(&import, strip, 2);
        let vrs = blocks(strip, &["u", "w"]);
        let bits = |r: &[Vec<f64>]| {
            r.iter()
                .flat_map(|row| row.iter().map(|x| x.to_bits()))
                .collect::<Vec<_>>()
        };
        let mut swing = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..60 {
            let t = k as f64 * 0.01;
            // the sections' gusts of the 4-section test, shifted in time per section
            let (us, ws): (Vec<f64>, Vec<f64>) =
                (0..n).map(|s| gusts(s % 4, t + 1e-3 * s as f64)).unzip();
            let values = [us, ws].concat();
            for inst in [&mut one, &mut two] {
                inst.set_real(&vrs, &values).unwrap();
                inst.do_step(t, 0.01, true).unwrap();
            }
            let (a, b) = (
                strip_outputs(&mut one, strip),
                strip_outputs(&mut two, strip),
            );
            assert_eq!(bits(&a), bits(&b), "N = {n}, step {k}");
            swing = (swing.0.min(a[n - 1][2]), swing.1.max(a[n - 1][2]));
        }
        assert!(swing.1 > swing.0, "the sections respond: {swing:?}");
        Common::terminate(&mut one).unwrap();
        Common::terminate(&mut two).unwrap();
    }
    // the force-element strip splits too
    let forces = Fmu::forces_strip(512).unwrap();
    assert_eq!(threads_in_use(forces, &import(forces), 2), 2);
}

/// `threads` out of 1..=64 is refused with fmi2Error and a logged message naming it, as the
/// other parameters are; a fixed parameter, it cannot be set after initialisation. The
/// single-section FMUs have no `threads`.
#[test]
fn strip_threads_out_of_range_or_after_initialisation_is_an_error() {
    for strip in [Fmu::strip(16).unwrap(), Fmu::forces_strip(16).unwrap()] {
        let import = import(strip);
        let threads = vr(strip, "threads");
        let mut s = import.instantiate_cs("range", false, false).unwrap();
        for good in [64, 1, 2] {
            s.set_integer(&[threads], &[good]).unwrap();
        }
        for bad in [0, -1, 65, i32::MIN, i32::MAX] {
            assert!(
                matches!(s.set_integer(&[threads], &[bad]), Err(Fmi2Error::Error)),
                "{strip:?}: threads = {bad} accepted"
            );
        }
        initialize(&mut s);
        assert!(
            matches!(s.set_integer(&[threads], &[1]), Err(Fmi2Error::Error)),
            "{strip:?}: threads set after initialisation"
        );
        let mut back = [0];
        s.get_integer(&[threads], &mut back).unwrap();
        assert_eq!(back, [2], "the refused sets applied nothing");
        s.do_step(0.0, 0.01, true).unwrap();

        // the log message: what the ffi layer logs of the error (Instance::on_error)
        let (mut inst, log) = logged_instance(strip, &import);
        for bad in [0, 65] {
            let e = inst
                .set(&[threads], vec![Value::Integer(bad)], Type::Integer)
                .unwrap_err();
            assert_eq!(e.status(), Status::Error);
            inst.on_error(&e);
            let (status, message) = log.lock().unwrap().last().cloned().unwrap();
            assert_eq!(status, Status::Error);
            assert!(
                message.contains("`threads`") && message.contains("[1, 64]"),
                "{message}"
            );
        }
    }
    for f in Fmu::ALL {
        assert!(f.variables().iter().all(|v| v.name != "threads"), "{f:?}");
    }
}

/// A strip instance advances its sections with the lane kernel of
/// `aerodeck::fmi2::lane_kernel` (AVX2 when the CPU has it, as fmi2Instantiate sets it) and
/// gives the baseline kernel's outputs bit for bit: one lane group and a remainder of 3
/// sections, and 64, QSTC-only and the full model, per-section gusts, every output after
/// every step.
#[test]
fn strip_lane_kernels_give_the_same_bits() {
    let detected = aerodeck::fmi2::lane_kernel();
    if let aerodeck::batch::LaneKernel::Baseline = detected {
        eprintln!("no AVX2 on this CPU: only the baseline kernel runs, nothing to compare");
        return;
    }
    for n in [aerodeck::section::LANES + 3, 64] {
        let strip = Fmu::strip(n).unwrap();
        let import = import(strip);
        for rm in [false, true] {
            let mut instances: Vec<Instance> = [aerodeck::batch::LaneKernel::Baseline, detected]
                .into_iter()
                .map(|kernel| {
                    let (mut inst, _) = logged_instance(strip, &import);
                    inst.set_lane_kernel(kernel);
                    let switches = [vr(strip, "rm_self_excited"), vr(strip, "rm_buffeting")];
                    let on = vec![Value::Boolean(rm); 2];
                    inst.set(&switches, on, Type::Boolean).unwrap();
                    inst.setup_experiment(None, 0.0, None).unwrap();
                    inst.enter_initialization_mode().unwrap();
                    inst.exit_initialization_mode().unwrap();
                    inst
                })
                .collect();
            let (inputs, outputs) = (blocks(strip, &["u", "w"]), blocks(strip, &CHANNELS));
            let mut got = vec![vec![0.0; outputs.len()]; 2];
            for k in 0..80 {
                let t = k as f64 * 0.01;
                let (us, ws): (Vec<f64>, Vec<f64>) = (0..n).map(|s| gusts(s, t)).unzip();
                for (inst, got) in instances.iter_mut().zip(&mut got) {
                    inst.set_real(&inputs, &[us.clone(), ws.clone()].concat())
                        .unwrap();
                    inst.do_step(t, 0.01).unwrap();
                    inst.get_real(&outputs, got).unwrap();
                }
                let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&got[0]), bits(&got[1]), "N = {n}, RMs {rm}, step {k}");
            }
        }
    }
}
