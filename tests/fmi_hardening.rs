//! The reproducers of the reliability probe (issue 20): every FMI call returns in bounded
//! time with an honest status; states, files and GUIDs are checked before they are used.

mod common;

use aerodeck::fmi2::instance::{Instance, MAX_INTERNAL_STEPS};
use aerodeck::fmi2::resources::resource_path;
use aerodeck::fmi2::variables::{Type, Value};
use aerodeck::fmi2::Fmu;
use common::*;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::Fmi2Error;
use fmi::traits::{FmiImport, FmiInstance, FmiStatus};
use std::ffi::CString;
use std::time::{Duration, Instant};

/// One call's wall-clock budget: MAX_INTERNAL_STEPS internal steps take about 0.1 s (README
/// Speed); 50 times that leaves room for a loaded 2-core CI host.
const CALL_BUDGET: Duration = Duration::from_secs(5);

/// Kill the test process if it has not finished in `limit` (a blocking call is a failure,
/// not a hung CI job).
fn watchdog(limit: Duration) {
    std::thread::spawn(move || {
        std::thread::sleep(limit);
        eprintln!("watchdog: the test did not finish in {limit:?} (a call blocked)");
        std::process::exit(101);
    });
}

fn timed<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    assert!(
        start.elapsed() < CALL_BUDGET,
        "{what} took {:?}",
        start.elapsed()
    );
    out
}

fn start(inst: &mut InstanceCS, stop: Option<f64>) {
    FmiInstance::enter_initialization_mode(inst, None, 0.0, stop).expect("enter initialization");
    Common::exit_initialization_mode(inst).expect("exit initialization");
}

#[test]
fn do_step_past_stop_time_is_an_error() {
    for f in Fmu::ALL {
        for (stop, h) in [(0.05, 0.01), (0.1, 0.03), (1.0, 0.25), (0.02, 0.02)] {
            let import = import(f);
            let mut inst = import.instantiate_cs("stop", false, false).unwrap();
            start(&mut inst, Some(stop));
            let mut t = 0.0;
            // steps ending within 1e-9 relative of stopTime are the last allowed ones
            while t + h <= stop * (1.0 + 1e-12) {
                inst.do_step(t, h, true)
                    .unwrap_or_else(|e| panic!("{f:?}: step to {} ≤ stop {stop}: {e}", t + h));
                t += h;
            }
            assert!(
                matches!(inst.do_step(t, h, true), Err(Fmi2Error::Error)),
                "{f:?}: step [{t}, {}] past stopTime {stop} must be fmi2Error",
                t + h
            );
        }
    }
}

#[test]
fn do_step_is_bounded() {
    watchdog(Duration::from_secs(120));
    for f in Fmu::ALL {
        let import = import(f);
        let mut inst = import.instantiate_cs("bounded", false, false).unwrap();
        for (name, bad) in [
            ("internal_step", 1e308),
            ("internal_step", 1e-300),
            ("internal_step", 0.0),
            ("B", 1e-300),
            ("B", 1e300),
            ("V", 1e8),
            ("V", -1.0),
            ("air_density", 1e300),
            ("slow_angle_vstar", 1e-300),
        ] {
            assert!(
                set(&mut inst, f, &[name], &[bad]).is_err(),
                "{f:?}: {name} = {bad} accepted before initialisation"
            );
        }
        start(&mut inst, None);
        assert!(
            set(&mut inst, f, &["V"], &[1e8]).is_err(),
            "V = 1e8 after init"
        );
        for h in [1e308, 1e6, 1e3] {
            let r = timed(&format!("{f:?} doStep(0, {h})"), || {
                inst.do_step(0.0, h, true)
            });
            assert!(matches!(r, Err(Fmi2Error::Error)), "{f:?}: doStep(0, {h})");
        }
        // the smallest admissible internal step: a 0.1 s step is the bound (1e5 steps)
        set(&mut inst, f, &["internal_step"], &[1e-6]).unwrap();
        let r = timed(&format!("{f:?} doStep(0, 0.2) at 1 µs"), || {
            inst.do_step(0.0, 0.2, true)
        });
        assert!(
            matches!(r, Err(Fmi2Error::Error)),
            "{f:?}: 2e5 internal steps"
        );
        set(&mut inst, f, &["internal_step"], &[1e-3]).unwrap();
        timed(&format!("{f:?} doStep(0, 0.01)"), || {
            inst.do_step(0.0, 0.01, true)
        })
        .expect("a normal step after the refused ones");
    }
    // a 10 s step at 1 ms must stay possible
    const { assert!(MAX_INTERNAL_STEPS >= 1e4) };
}

#[test]
fn admissible_ranges_are_in_the_model_description() {
    for f in Fmu::ALL {
        let xml = aerodeck::fmi2::model_description::model_description(f).unwrap();
        for name in [
            "internal_step",
            "V",
            "B",
            "L",
            "air_density",
            "divergence_angle",
        ] {
            let at = xml
                .find(&format!("name=\"{name}\""))
                .unwrap_or_else(|| panic!("{name} in {f:?}"));
            let element = &xml[at..at + xml[at..].find("</ScalarVariable>").unwrap()];
            assert!(
                element.contains(" min=\"") && element.contains(" max=\""),
                "{f:?}: {name} has no min/max: {element}"
            );
        }
    }
}

/// Outputs of type Real, read one by one (a refused read is allowed, a non-finite value is not).
fn check_outputs_finite(inst: &mut InstanceCS, f: Fmu, context: &str) {
    for (vr, v) in f.variables().iter().enumerate() {
        if v.ty == Type::Real {
            let mut x = [0.0];
            if inst.get_real(&[vr as u32], &mut x).is_ok() {
                assert!(
                    x[0].is_finite(),
                    "{context}: {} = {} under OK",
                    v.name,
                    x[0]
                );
            }
        }
    }
}

/// GetFMUstate → serialise → deserialise → SetFMUstate, all OK.
fn state_round_trip(inst: &mut InstanceCS, context: &str) {
    let Ok(state) = inst.get_fmu_state() else {
        return; // refusing to save is honest; handing out a broken state is not
    };
    let bytes = inst.serialize_fmu_state(&state).expect(context);
    let back = inst
        .deserialize_fmu_state(&bytes)
        .unwrap_or_else(|e| panic!("{context}: the FMU's own state does not deserialise: {e}"));
    assert!(
        inst.set_fmu_state(&back).ok().is_ok(),
        "{context}: restoring the FMU's own state"
    );
}

#[test]
fn huge_finite_inputs_never_give_non_finite_outputs_under_ok() {
    let sweep = [1e308, -1e308, 1e200, 1e20, 1e6, 1e3, 250.0, 199.0, 50.0];
    for f in Fmu::ALL {
        let import = import(f);
        let inputs: Vec<&str> = f
            .variables()
            .iter()
            .filter(|v| v.causality == aerodeck::fmi2::variables::Causality::Input)
            .map(|v| v.name)
            .collect();
        for name in &inputs {
            for x in sweep {
                let context = format!("{f:?} {name} = {x:e}");
                let mut inst = import.instantiate_cs("huge", false, false).unwrap();
                let accepted_before = set(&mut inst, f, &[name], &[x]).is_ok();
                if FmiInstance::enter_initialization_mode(&mut inst, None, 0.0, None).is_err()
                    || Common::exit_initialization_mode(&mut inst).is_err()
                {
                    continue;
                }
                check_outputs_finite(&mut inst, f, &context);
                state_round_trip(&mut inst, &context);
                let accepted_after = set(&mut inst, f, &[name], &[x]).is_ok();
                if accepted_before || accepted_after {
                    let mut t = 0.0;
                    for _ in 0..20 {
                        if timed(&context, || inst.do_step(t, 0.01, true)).is_err() {
                            break;
                        }
                        t += 0.01;
                        check_outputs_finite(&mut inst, f, &context);
                    }
                }
                check_outputs_finite(&mut inst, f, &context);
                state_round_trip(&mut inst, &context);
            }
        }
    }
}

/// The JSON of a state after a few steps of the default case.
fn saved_json(inst: &mut InstanceCS, f: Fmu) -> serde_json::Value {
    start(inst, None);
    let mut t = 0.0;
    for _ in 0..10 {
        set(inst, f, &["w"], &[gust(t)]).unwrap();
        inst.do_step(t, 0.01, true).unwrap();
        t += 0.01;
    }
    let state = inst.get_fmu_state().unwrap();
    serde_json::from_slice(&inst.serialize_fmu_state(&state).unwrap()).unwrap()
}

fn real_outputs(inst: &mut InstanceCS, f: Fmu) -> Vec<f64> {
    let names: Vec<&str> = f
        .variables()
        .iter()
        .filter(|v| v.ty == Type::Real)
        .map(|v| v.name)
        .collect();
    get(inst, f, &names)
}

#[test]
fn crafted_states_are_refused_and_leave_the_instance_as_it_was() {
    type Mutation = (&'static str, fn(&mut serde_json::Value));
    let mutations: &[Mutation] = &[
        ("last parameter dropped", |s| {
            s["params"].as_array_mut().unwrap().pop();
        }),
        ("model-key parameter dropped", |s| {
            s["engine"][0]["params"].as_array_mut().unwrap().pop();
        }),
        ("Real parameter given as Boolean", |s| {
            let p = s["params"].as_array_mut().unwrap();
            let i = p.iter().position(|v| v.get("Real").is_some()).unwrap();
            p[i] = serde_json::json!({"Boolean": true});
        }),
        ("Boolean parameter given as Real", |s| {
            let p = s["params"].as_array_mut().unwrap();
            let i = p.iter().position(|v| v.get("Boolean").is_some()).unwrap();
            p[i] = serde_json::json!({"Real": 1.0});
        }),
        ("model-key Boolean given as String", |s| {
            let p = s["engine"][0]["params"].as_array_mut().unwrap();
            let i = p.iter().position(|v| v.get("Boolean").is_some()).unwrap();
            p[i] = serde_json::json!({"String": "x"});
        }),
        ("value for an output", |s| {
            let p = s["params"].as_array_mut().unwrap();
            let i = p.iter().position(|v| v.is_null()).unwrap();
            p[i] = serde_json::json!({"Real": 0.0});
        }),
        ("parameter out of range", |s| {
            let p = s["params"].as_array_mut().unwrap();
            let i = p.iter().position(|v| v.get("Real").is_some()).unwrap();
            p[i] = serde_json::json!({"Real": -1e300});
        }),
        ("input null (NaN)", |s| {
            s["inputs"][1] = serde_json::Value::Null
        }),
        ("input huge", |s| s["inputs"][2] = serde_json::json!(1e300)),
        ("other FMU's GUID", |s| {
            s["guid"] = serde_json::json!(Fmu::ALL
                .iter()
                .map(|f| f.guid())
                .find(|g| g != s["guid"].as_str().unwrap())
                .unwrap())
        }),
        ("unknown state name", |s| {
            s["state"] = serde_json::json!("flying")
        }),
        ("explicit flags dropped", |s| {
            s["explicit"].as_array_mut().unwrap().pop();
        }),
        ("model state shortened", |s| {
            let snap = &mut s["engine"][1];
            let inner = snap.as_object_mut().unwrap().values_mut().next().unwrap();
            let key = if inner.get("state").is_some() {
                "state"
            } else {
                "aux"
            };
            inner[key].as_array_mut().unwrap().pop();
        }),
        ("model state null (NaN)", |s| {
            let snap = &mut s["engine"][1];
            let inner = snap.as_object_mut().unwrap().values_mut().next().unwrap();
            let key = if inner.get("state").is_some() {
                "state"
            } else {
                "aux"
            };
            inner[key][0] = serde_json::Value::Null;
        }),
        ("model time null", |s| {
            let snap = &mut s["engine"][1];
            let inner = snap.as_object_mut().unwrap().values_mut().next().unwrap();
            inner["time"] = serde_json::Value::Null;
        }),
        ("snapshot of the other model", |s| {
            let snap = s["engine"][1].as_object_mut().unwrap();
            let (k, v) = snap
                .iter()
                .next()
                .map(|(k, v)| (k.clone(), v.clone()))
                .unwrap();
            snap.remove(&k);
            let other = if k == "Section" { "Forces" } else { "Section" };
            snap.insert(other.into(), v);
        }),
        ("model dropped after initialisation", |s| {
            s["engine"] = serde_json::Value::Null
        }),
    ];
    for f in Fmu::ALL {
        let import = import(f);
        let mut inst = import.instantiate_cs("crafted", false, false).unwrap();
        let good = saved_json(&mut inst, f);
        let before = real_outputs(&mut inst, f);
        for (what, mutate) in mutations {
            let mut s = good.clone();
            mutate(&mut s);
            let bytes = serde_json::to_vec(&s).unwrap();
            match inst.deserialize_fmu_state(&bytes) {
                Err(e) => assert_eq!(e.to_string(), "Error", "{f:?} {what}: deserialize"),
                Ok(state) => {
                    let status = inst.set_fmu_state(&state).ok();
                    assert!(
                        matches!(status, Err(Fmi2Error::Error)),
                        "{f:?} {what}: SetFMUstate answered {status:?}"
                    );
                }
            }
            assert_eq!(
                real_outputs(&mut inst, f),
                before,
                "{f:?} {what}: a rejected state changed the instance"
            );
            let mut b = [0];
            let vr = f
                .variables()
                .iter()
                .position(|v| v.ty == Type::Boolean)
                .unwrap();
            inst.get_boolean(&[vr as u32], &mut b)
                .unwrap_or_else(|e| panic!("{f:?} {what}: GetBoolean {e}"));
        }
        // the unmutated state still restores, and stepping continues
        let state = inst
            .deserialize_fmu_state(&serde_json::to_vec(&good).unwrap())
            .unwrap();
        assert!(inst.set_fmu_state(&state).ok().is_ok());
        inst.do_step(0.1, 0.01, true).unwrap();
    }
}

/// The unpacked resources folder of `import`.
fn resources(import: &fmi::fmi2::import::Fmi2Import) -> std::path::PathBuf {
    resource_path(&import.canonical_resource_path_string()).unwrap()
}

fn quiet_instance(f: Fmu, res: std::path::PathBuf) -> Result<Instance, String> {
    Instance::new(f, res, Box::new(|_, _, _| {})).map_err(|e| e.to_string())
}

fn set_config(inst: &mut Instance, f: Fmu, file: &str) -> Result<(), String> {
    inst.set(
        &[vr(f, "config_file")],
        vec![Value::String(file.into())],
        Type::String,
    )
    .map_err(|e| e.to_string())
}

#[test]
fn config_file_reads_only_regular_files_inside_the_resources() {
    watchdog(Duration::from_secs(60));
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    assert!(made.is_ok_and(|s| s.success()), "mkfifo");
    let cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
    let good = dir.path().join("good.toml");
    std::fs::write(&good, cfg.to_toml()).unwrap();
    for f in Fmu::ALL {
        let import = import(f);
        let mut inst = quiet_instance(f, resources(&import)).unwrap();
        for (file, reason) in [
            (fifo.to_str().unwrap(), "regular file"),
            ("/dev/zero", "regular file"),
            ("/dev/stdin", ""),
            ("/tmp", "regular file"),
            ("../modelDescription.xml", "inside the FMU's resources"),
            ("../../../../../../etc/passwd", "inside the FMU's resources"),
            ("missing.toml", "missing.toml"),
        ] {
            let err = timed(file, || set_config(&mut inst, f, file))
                .expect_err(&format!("{f:?}: config_file {file} accepted"));
            assert!(err.contains(reason), "{f:?} {file}: {err}");
        }
        // an absolute path is read as given; a relative one inside resources/
        set_config(&mut inst, f, good.to_str().unwrap()).unwrap();
        set_config(&mut inst, f, aerodeck::fmi2::variables::DEFAULT_CONFIG_FILE).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
    }
}

#[test]
fn a_config_file_that_fails_leaves_the_values_of_the_call_unapplied() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
    let write = |name: &str, angle: f64, cfg: &mut aerodeck::config::Config| {
        cfg.run.divergence_angle = angle;
        let path = dir.path().join(name);
        std::fs::write(&path, cfg.to_toml()).unwrap();
        path.to_str().unwrap().to_string()
    };
    let (first, second) = (
        write("a.toml", 0.3, &mut cfg),
        write("b.toml", 0.25, &mut cfg),
    );
    for f in Fmu::ALL {
        let import = import(f);
        let mut inst = quiet_instance(f, resources(&import)).unwrap();
        set_config(&mut inst, f, &first).unwrap();
        let cf = vr(f, "config_file");
        let err = inst
            .set(
                &[cf, cf],
                vec![
                    Value::String(second.clone()),
                    Value::String("missing.toml".into()),
                ],
                Type::String,
            )
            .expect_err("a missing config_file accepted");
        assert!(err.to_string().contains("missing.toml"), "{f:?}: {err}");
        inst.enter_initialization_mode().unwrap();
        let file = inst.get(&[cf], Type::String).unwrap();
        assert_eq!(
            file,
            vec![Value::String(first.clone())],
            "{f:?}: config_file"
        );
        let angle = inst.get(&[vr(f, "divergence_angle")], Type::Real).unwrap();
        assert_eq!(
            angle,
            vec![Value::Real(0.3)],
            "{f:?}: the failed call's b.toml applied"
        );
    }
}

#[test]
fn errors_name_the_file_and_line_never_its_contents() {
    let dir = tempfile::tempdir().unwrap();
    let secret_text = "token: s3cr3t-value-Do-Not-Print\nsecond line\n";
    let secret = dir.path().join("secret");
    std::fs::write(&secret, secret_text).unwrap();
    let mut cfg = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE).unwrap();
    cfg.aero.rm.parameters = Some(secret.clone());
    let config = dir.path().join("rm-secret.toml");
    std::fs::write(&config, cfg.to_toml()).unwrap();
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = quiet_instance(f, resources(&import)).unwrap();
    let result = set_config(&mut inst, f, config.to_str().unwrap()).and_then(|_| {
        inst.enter_initialization_mode()
            .map_err(|e| e.to_string())?;
        inst.exit_initialization_mode().map_err(|e| e.to_string())
    });
    let err = result.expect_err("an RM parameter file that is not one");
    // file:line, as every error that points into a file
    assert!(
        err.contains(&format!("{}:1:", secret.display())),
        "names the file and the line: {err}"
    );
    for word in ["s3cr3t", "token", "second line"] {
        assert!(!err.contains(word), "quotes the file ({word}): {err}");
    }
    assert_eq!(
        err.matches(secret.to_str().unwrap()).count(),
        1,
        "the path once: {err}"
    );
}

#[test]
fn each_fmu_instantiates_only_from_its_own_archive() {
    for f in Fmu::ALL {
        let import = import(f);
        let res = resources(&import);
        quiet_instance(f, res.clone()).expect("its own GUID and resources");
        for other in Fmu::ALL.into_iter().filter(|o| *o != f) {
            let Err(err) = quiet_instance(other, res.clone()) else {
                panic!("{other:?} instantiated from {f:?}'s resources");
            };
            assert!(err.contains("GUID"), "{err}");
        }
        // through the C API: fmi2Instantiate of the other GUID returns NULL
        let so = import
            .archive_path()
            .join(aerodeck::fmi2::package::binary_path(f));
        let lib = unsafe { libloading::Library::new(so) }.unwrap();
        type Instantiate = unsafe extern "C" fn(
            *const std::ffi::c_char,
            i32,
            *const std::ffi::c_char,
            *const std::ffi::c_char,
            *const [*const u8; 5],
            i32,
            i32,
        ) -> *mut std::ffi::c_void;
        let instantiate: libloading::Symbol<Instantiate> =
            unsafe { lib.get(b"fmi2Instantiate") }.unwrap();
        let callbacks = [std::ptr::null::<u8>(); 5];
        let uri = CString::new(import.canonical_resource_path_string()).unwrap();
        for other in Fmu::ALL.into_iter().filter(|o| *o != f) {
            let guid = CString::new(other.guid()).unwrap();
            let c = unsafe {
                instantiate(
                    c"x".as_ptr(),
                    1,
                    guid.as_ptr(),
                    uri.as_ptr(),
                    &callbacks,
                    0,
                    0,
                )
            };
            assert!(c.is_null(), "{f:?}'s library instantiated {other:?}");
        }
    }
}
