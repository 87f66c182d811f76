//! Every illegal case returns an error status with a log message, never a crash or a NaN
//! output: through the `fmi` importer where it can express the case, and through raw
//! libloading calls for NULL pointers, foreign FMU states and the logger arguments.

mod common;

use aerodeck::fmi2::Fmu;
use common::*;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

const H: f64 = 0.01;

#[test]
fn illegal_call_order_is_an_error() {
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = import.instantiate_cs("order", false, false).unwrap();
    assert!(
        inst.do_step(0.0, H, true).is_err(),
        "doStep before initialisation"
    );
    assert!(
        inst.get_real(&[vr(f, "z")], &mut [0.0]).is_err(),
        "get before enterInitializationMode"
    );
    assert!(
        Common::exit_initialization_mode(&mut inst).is_err(),
        "exit before enter"
    );
    assert!(
        Common::terminate(&mut inst).is_err(),
        "terminate before initialisation"
    );
    initialize(&mut inst);
    assert!(
        Common::exit_initialization_mode(&mut inst).is_err(),
        "exit twice"
    );
    assert!(
        Common::setup_experiment(&mut inst, None, 0.0, None).is_err(),
        "setup after initialisation"
    );
    assert!(
        inst.cancel_step().is_err(),
        "cancel without an asynchronous step"
    );
    // the instance still works after the rejected calls
    run_section(&mut inst, 0.0, 10, H);
    Common::terminate(&mut inst).unwrap();
    assert!(
        inst.do_step(0.1, H, true).is_err(),
        "doStep after terminate"
    );
    assert!(
        set(&mut inst, f, &["w"], &[0.0]).is_err(),
        "set after terminate"
    );
    assert!(
        get(&mut inst, f, &["z"])[0].is_finite(),
        "get after terminate is allowed"
    );
}

#[test]
fn invalid_arguments_are_errors() {
    let f = Fmu::Section;
    let import = import(f);
    let mut inst = import.instantiate_cs("args", false, false).unwrap();
    assert!(
        set(&mut inst, f, &["B"], &[-1.0]).is_err(),
        "negative chord"
    );
    assert!(
        set(&mut inst, f, &["zeta_z"], &[2.0]).is_err(),
        "damping ratio above 1"
    );
    assert!(
        set(&mut inst, f, &["internal_step"], &[0.0]).is_err(),
        "zero internal step"
    );
    assert!(
        set(&mut inst, f, &["V"], &[-3.0]).is_err(),
        "negative mean speed"
    );
    assert!(
        inst.set_real(&[9999], &[1.0]).is_err(),
        "unknown value reference"
    );
    assert!(
        inst.set_real(&[vr(f, "restrained_z")], &[1.0]).is_err(),
        "Real set of a Boolean"
    );
    assert!(
        inst.set_real(&[vr(f, "z")], &[1.0]).is_err(),
        "outputs cannot be set"
    );
    assert!(
        inst.set_string(
            &[vr(f, "config_file")],
            &[CString::new("missing.toml").unwrap()]
        )
        .is_err(),
        "missing config file"
    );
    initialize(&mut inst);
    let chord = aerodeck::dataset::load("bb3t").unwrap().chord;
    let speed = aerodeck::cases::get(aerodeck::cases::DEFAULT_CASE)
        .unwrap()
        .wind
        .mean_speed;
    assert_eq!(
        get(&mut inst, f, &["B", "V"]),
        vec![chord, speed],
        "rejected sets changed nothing"
    );
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(set(&mut inst, f, &["w"], &[bad]).is_err(), "input {bad}");
    }
    assert!(
        set(&mut inst, f, &["f_theta"], &[3.0]).is_err(),
        "fixed parameter after initialisation"
    );
    set(&mut inst, f, &["internal_step"], &[5e-4]).expect("tunable parameter after initialisation");
    assert!(
        inst.get_integer(&[vr(f, "z")], &mut [0]).is_err(),
        "Integer get of a Real"
    );
    assert!(
        inst.get_real(&[9999], &mut [0.0]).is_err(),
        "unknown value reference"
    );
    for h in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        assert!(inst.do_step(0.0, h, true).is_err(), "step size {h}");
    }
    assert!(
        inst.do_step(0.5, H, true).is_err(),
        "step not starting at the current time"
    );
    run_section(&mut inst, 0.0, 5, H);
    assert!(get(
        &mut inst,
        f,
        &aerodeck::fmi2::Fmu::Section
            .variables()
            .iter()
            .filter(|v| v.ty == aerodeck::fmi2::variables::Type::Real)
            .map(|v| v.name)
            .collect::<Vec<_>>()
    )
    .iter()
    .all(|v| v.is_finite()));
}

// ---------------------------------------------------------------------------------------
// Raw C calls

type Component = *mut c_void;
/// The logger as the FMU calls it: `(env, name, status, category, "%s", message)`. FMI
/// declares it variadic; on x86-64 System V a variadic call with pointer arguments is
/// received correctly by this fixed-arity function (Rust cannot define variadic functions).
type LoggerFixed = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

#[repr(C)]
struct Callbacks {
    logger: Option<LoggerFixed>,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

/// (env, instance name, status, category, message) of a logged message.
type LogEntry = (usize, String, i32, String, String);

/// Every logged message.
static LOG: Mutex<Vec<LogEntry>> = Mutex::new(Vec::new());

unsafe extern "C" fn record(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    fmt: *const c_char,
    msg: *const c_char,
) {
    let s = |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned();
    assert_eq!(s(fmt), "%s");
    LOG.lock()
        .unwrap()
        .push((env as usize, s(name), status, s(category), s(msg)));
}

struct Raw {
    lib: libloading::Library,
    _import: fmi::fmi2::import::Fmi2Import,
    resources: CString,
    guid: CString,
}

impl Raw {
    fn new(fmu: Fmu) -> Self {
        let import = import(fmu);
        let so = import
            .archive_path()
            .join(aerodeck::fmi2::package::binary_path(fmu));
        let resources = CString::new(import.canonical_resource_path_string()).unwrap();
        let lib = unsafe { libloading::Library::new(so) }.unwrap();
        Raw {
            lib,
            _import: import,
            resources,
            guid: CString::new(fmu.guid()).unwrap(),
        }
    }

    fn sym<T>(&self, name: &str) -> libloading::Symbol<'_, T> {
        unsafe { self.lib.get(name.as_bytes()) }.unwrap()
    }

    fn instantiate(
        &self,
        name: &CStr,
        kind: c_int,
        guid: &CStr,
        resources: &CStr,
        cb: *const Callbacks,
    ) -> Component {
        type F = unsafe extern "C" fn(
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const Callbacks,
            c_int,
            c_int,
        ) -> Component;
        unsafe {
            self.sym::<F>("fmi2Instantiate")(
                name.as_ptr(),
                kind,
                guid.as_ptr(),
                resources.as_ptr(),
                cb,
                0,
                0,
            )
        }
    }
}

const ERROR: c_int = 3;

#[test]
fn raw_null_pointers_and_foreign_states() {
    let raw = Raw::new(Fmu::Section);
    let env = 0x5eed_usize as *mut c_void;
    let cb = Callbacks {
        logger: Some(record),
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env,
    };
    let name = c"raw-instance";
    let c = raw.instantiate(name, 1, &raw.guid, &raw.resources, &cb);
    assert!(!c.is_null());

    type GetReal = unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int;
    type NoArg = unsafe extern "C" fn(Component) -> c_int;
    type Setup = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
    type StatePtr = unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int;
    type SetState = unsafe extern "C" fn(Component, *mut c_void) -> c_int;
    type DeSer = unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> c_int;
    let get_real = raw.sym::<GetReal>("fmi2GetReal");
    unsafe {
        assert_eq!(
            raw.sym::<NoArg>("fmi2EnterInitializationMode")(std::ptr::null_mut()),
            ERROR,
            "NULL component"
        );
        assert_eq!(
            raw.sym::<Setup>("fmi2SetupExperiment")(c, 0, 0.0, 0.0, 0, 0.0),
            0
        );
        assert_eq!(raw.sym::<NoArg>("fmi2EnterInitializationMode")(c), 0);
        assert_eq!(raw.sym::<NoArg>("fmi2ExitInitializationMode")(c), 0);
        let vr = [vr(Fmu::Section, "theta")];
        let mut v = [f64::NAN];
        assert_eq!(
            get_real(c, std::ptr::null(), 1, v.as_mut_ptr()),
            ERROR,
            "NULL vr"
        );
        assert_eq!(
            get_real(c, vr.as_ptr(), 1, std::ptr::null_mut()),
            ERROR,
            "NULL value"
        );
        assert_eq!(get_real(c, vr.as_ptr(), 1, v.as_mut_ptr()), 0);
        assert!(v[0].is_finite());
        assert_eq!(
            raw.sym::<StatePtr>("fmi2GetFMUstate")(c, std::ptr::null_mut()),
            ERROR,
            "NULL state slot"
        );
        let mut bogus = 0x1234_usize as *mut c_void;
        assert_eq!(
            raw.sym::<SetState>("fmi2SetFMUstate")(c, bogus),
            ERROR,
            "foreign state pointer"
        );
        assert_eq!(
            raw.sym::<StatePtr>("fmi2FreeFMUstate")(c, &mut bogus),
            ERROR,
            "foreign state pointer freed"
        );
        let garbage = b"not a state";
        let mut s = std::ptr::null_mut();
        assert_eq!(
            raw.sym::<DeSer>("fmi2DeSerializeFMUstate")(
                c,
                garbage.as_ptr() as _,
                garbage.len(),
                &mut s
            ),
            ERROR,
            "garbage bytes"
        );
        assert!(s.is_null());
        let mut state = std::ptr::null_mut();
        assert_eq!(raw.sym::<StatePtr>("fmi2GetFMUstate")(c, &mut state), 0);
        assert_eq!(raw.sym::<StatePtr>("fmi2FreeFMUstate")(c, &mut state), 0);
        assert!(state.is_null(), "freed state slot is cleared");
        // unsupported functions answer fmi2Error
        type DirDer = unsafe extern "C" fn(
            Component,
            *const u32,
            usize,
            *const u32,
            usize,
            *const f64,
            *mut f64,
        ) -> c_int;
        assert_eq!(
            raw.sym::<DirDer>("fmi2GetDirectionalDerivative")(
                c,
                vr.as_ptr(),
                1,
                vr.as_ptr(),
                1,
                v.as_ptr(),
                v.as_mut_ptr()
            ),
            ERROR
        );
        raw.sym::<unsafe extern "C" fn(Component)>("fmi2FreeInstance")(c);
    }
    let log = LOG.lock().unwrap();
    let mine: Vec<_> = log.iter().filter(|l| l.1 == "raw-instance").collect();
    // 7 rejected calls with a valid component (the NULL-component call has no logger to use)
    assert_eq!(mine.len(), 7, "every error is logged once: {mine:?}");
    assert!(mine
        .iter()
        .all(|l| l.0 == env as usize && l.2 == ERROR && l.3 == "logStatusError"));
    assert!(
        mine.iter().any(|l| l.4.contains("NULL pointer")),
        "{mine:?}"
    );
}

#[test]
fn raw_instantiate_checks() {
    let raw = Raw::new(Fmu::Forces);
    let cb = Callbacks {
        logger: Some(record),
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: std::ptr::null_mut(),
    };
    let name = c"checks";
    assert!(
        raw.instantiate(name, 1, c"{not-the-guid}", &raw.resources, &cb)
            .is_null(),
        "wrong GUID"
    );
    assert!(
        raw.instantiate(name, 0, &raw.guid, &raw.resources, &cb)
            .is_null(),
        "model exchange requested"
    );
    assert!(
        raw.instantiate(c"", 1, &raw.guid, &raw.resources, &cb)
            .is_null(),
        "empty instance name"
    );
    assert!(
        raw.instantiate(name, 1, &raw.guid, c"http://example.com/res", &cb)
            .is_null(),
        "not a file URI"
    );
    assert!(
        raw.instantiate(name, 1, &raw.guid, c"file:///nonexistent/dir", &cb)
            .is_null(),
        "no resources there"
    );
    assert!(
        raw.instantiate(name, 1, &raw.guid, &raw.resources, std::ptr::null())
            .is_null(),
        "NULL callbacks"
    );
    // the `file:/` form with percent-encoding is accepted
    let res = raw
        .resources
        .to_str()
        .unwrap()
        .replacen("file:///", "file:/", 1)
        .replacen("resources", "re%73ources", 1);
    let c = raw.instantiate(name, 1, &raw.guid, &CString::new(res).unwrap(), &cb);
    assert!(!c.is_null());
    unsafe { raw.sym::<unsafe extern "C" fn(Component)>("fmi2FreeInstance")(c) };
    let log = LOG.lock().unwrap();
    assert!(
        log.iter().filter(|l| l.1 == "checks").count() >= 4,
        "instantiate failures are logged"
    );
    assert!(log.iter().any(|l| l.4.contains("GUID")));
}
