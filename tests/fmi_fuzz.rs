//! A call-sequence fuzzer of the FMUs (both single-section FMUs and a strip of [`STRIP`]
//! sections) through the C API: random valid and invalid call
//! sequences, values across the whole float range, mutated states before restore. Each
//! call is judged against the FMI 2.0 co-simulation state model. The sequences run in
//! child processes (a crash is counted, not fatal to the count) with a per-call watchdog
//! (a call longer than [`CALL_LIMIT`] is a hang). Counted, all must be zero: crashes,
//! hangs, illegal calls answered fmi2OK, non-finite outputs under fmi2OK.
//!
//! `AERODECK_FUZZ_SEQUENCES` (default 5000 per FMU, a tenth of it for the strip, whose calls
//! are the section's over N values) sets the length; `scripts/fuzz-fmus`
//! runs a longer one. The counts go to `target/fuzz/<name>.txt` and stderr.

mod common;

use aerodeck::fmi2::variables::{Causality, Type, Variability};
use aerodeck::fmi2::Fmu;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::ffi::{c_char, c_int, c_void, CString};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// A call taking longer is a hang: 1e5 internal steps take about 0.1 s (README Speed).
const CALL_LIMIT: Duration = Duration::from_secs(10);
const CHILD_ENV: &str = "AERODECK_FUZZ_CHILD";
/// The packed FMU a child fuzzes.
const CHILD_FMU_ENV: &str = "AERODECK_FUZZ_CHILD_FMU";
const OK: c_int = 0;
const DISCARD: c_int = 2;
/// The strip fuzzed: 3 sections (per-section blocks of more than one value).
const STRIP: Fmu = Fmu::Strip(3);

type Component = *mut c_void;
type LoggerFixed = unsafe extern "C" fn(
    *mut c_void,
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const c_char,
);

unsafe extern "C" fn quiet(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
}

#[repr(C)]
struct Callbacks {
    logger: Option<LoggerFixed>,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

/// The FMI 2.0 CS states the model tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
enum St {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    Terminated,
}

#[derive(Default, Debug, Clone, Copy)]
struct Counts {
    sequences: u64,
    calls: u64,
    illegal_ok: u64,
    non_finite_ok: u64,
    refused_legal: u64,
}

/// What the model knows of an instance.
#[derive(Clone, Copy)]
struct Model {
    st: St,
    time: f64,
    stop: Option<f64>,
}

struct Api {
    _lib: libloading::Library,
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Component,
    free: unsafe extern "C" fn(Component),
    setup: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int,
    enter: unsafe extern "C" fn(Component) -> c_int,
    exit: unsafe extern "C" fn(Component) -> c_int,
    terminate: unsafe extern "C" fn(Component) -> c_int,
    reset: unsafe extern "C" fn(Component) -> c_int,
    do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int,
    set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> c_int,
    get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int,
    get_bool: unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> c_int,
    get_int: unsafe extern "C" fn(Component, *const u32, usize, *mut c_int) -> c_int,
    get_state: unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int,
    set_state: unsafe extern "C" fn(Component, *mut c_void) -> c_int,
    free_state: unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int,
    state_size: unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> c_int,
    serialize: unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> c_int,
    deserialize: unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> c_int,
    real_status: unsafe extern "C" fn(Component, c_int, *mut f64) -> c_int,
}

impl Api {
    fn load(so: &std::path::Path) -> Api {
        unsafe {
            let lib = libloading::Library::new(so).unwrap();
            macro_rules! sym {
                ($n:literal) => {
                    *lib.get($n).unwrap()
                };
            }
            Api {
                instantiate: sym!(b"fmi2Instantiate"),
                free: sym!(b"fmi2FreeInstance"),
                setup: sym!(b"fmi2SetupExperiment"),
                enter: sym!(b"fmi2EnterInitializationMode"),
                exit: sym!(b"fmi2ExitInitializationMode"),
                terminate: sym!(b"fmi2Terminate"),
                reset: sym!(b"fmi2Reset"),
                do_step: sym!(b"fmi2DoStep"),
                set_real: sym!(b"fmi2SetReal"),
                get_real: sym!(b"fmi2GetReal"),
                get_bool: sym!(b"fmi2GetBoolean"),
                get_int: sym!(b"fmi2GetInteger"),
                get_state: sym!(b"fmi2GetFMUstate"),
                set_state: sym!(b"fmi2SetFMUstate"),
                free_state: sym!(b"fmi2FreeFMUstate"),
                state_size: sym!(b"fmi2SerializedFMUstateSize"),
                serialize: sym!(b"fmi2SerializeFMUstate"),
                deserialize: sym!(b"fmi2DeSerializeFMUstate"),
                real_status: sym!(b"fmi2GetRealStatus"),
                _lib: lib,
            }
        }
    }
}

/// A value from anywhere in the float range, biased to the edges.
fn any_value(rng: &mut ChaCha8Rng) -> f64 {
    const EDGES: [f64; 16] = [
        0.0,
        1e-300,
        5e-324,
        1e-6,
        0.01,
        1.0,
        13.3,
        100.0,
        199.0,
        250.0,
        1e6,
        1e20,
        1e200,
        1e308,
        f64::INFINITY,
        f64::NAN,
    ];
    match rng.gen_range(0..4) {
        0 => rng.gen_range(-1.0..1.0),
        1 => rng.gen_range(-300.0..300.0),
        _ => EDGES[rng.gen_range(0..EDGES.len())] * if rng.gen() { 1.0 } else { -1.0 },
    }
}

fn step_size(rng: &mut ChaCha8Rng) -> f64 {
    if rng.gen_bool(0.8) {
        [1e-3, 0.005, 0.01, 0.02, 0.05, 0.1][rng.gen_range(0..6)]
    } else {
        any_value(rng)
    }
}

/// Mutations of a serialised state that make it invalid for this FMU.
fn mutate(json: &mut serde_json::Value, rng: &mut ChaCha8Rng, other_guid: &str) {
    match rng.gen_range(0..8) {
        0 => {
            json["params"].as_array_mut().unwrap().pop();
        }
        1 => json["guid"] = serde_json::json!(other_guid),
        2 => json["state"] = serde_json::json!("nowhere"),
        // w (input 2 of both FMUs) outside its ±200 m/s; θ of the force element has no bound
        3 => json["inputs"][2] = serde_json::json!(1e300 * if rng.gen() { 1.0 } else { -1.0 }),
        4 => {
            let p = json["params"].as_array_mut().unwrap();
            let i = p.iter().position(|v| v.get("Boolean").is_some()).unwrap();
            p[i] = serde_json::json!({"Real": 0.5});
        }
        5 => {
            let p = json["params"].as_array_mut().unwrap();
            let reals: Vec<usize> = (0..p.len())
                .filter(|&i| p[i].get("Real").is_some())
                .collect();
            p[reals[rng.gen_range(0..reals.len())]] = serde_json::json!({"Real": -1e300});
        }
        6 => json["explicit"] = serde_json::json!([true]),
        _ => {
            if json["engine"].is_null() {
                json["state"] = serde_json::json!("stepComplete");
            } else {
                let snap = json["engine"][1].as_object_mut().unwrap();
                let inner = snap.values_mut().next().unwrap();
                // the section's, the force element's or the strip's state vector
                let key = ["state", "aux", "states"]
                    .into_iter()
                    .find(|k| inner.get(k).is_some())
                    .unwrap();
                inner[key].as_array_mut().unwrap().pop();
            }
        }
    }
}

struct Fuzzer<'a> {
    api: &'a Api,
    fmu: Fmu,
    rng: ChaCha8Rng,
    counts: Counts,
    /// Milliseconds since `epoch` at which the current call started (0: none running).
    call_started: &'a AtomicU64,
    epoch: Instant,
    guid: CString,
    resources: CString,
}

impl Fuzzer<'_> {
    fn call<T>(&mut self, f: impl FnOnce() -> T) -> T {
        self.counts.calls += 1;
        let now = self.epoch.elapsed().as_millis() as u64 + 1;
        self.call_started.store(now, Ordering::SeqCst);
        let out = f();
        self.call_started.store(0, Ordering::SeqCst);
        out
    }

    fn judge(&mut self, what: &str, legal: bool, status: c_int) {
        if !legal && status == OK {
            self.counts.illegal_ok += 1;
            eprintln!("fuzz: illegal call answered OK: {what}");
        }
        if legal && status != OK && status != DISCARD {
            self.counts.refused_legal += 1;
        }
    }

    fn sequence(&mut self) {
        let cb = Callbacks {
            logger: Some(quiet),
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: std::ptr::null_mut(),
        };
        let api = self.api;
        let (guid, res) = (self.guid.clone(), self.resources.clone());
        let c = self.call(|| unsafe {
            (api.instantiate)(c"fuzz".as_ptr(), 1, guid.as_ptr(), res.as_ptr(), &cb, 0, 0)
        });
        assert!(!c.is_null(), "instantiate");
        self.counts.sequences += 1;
        let mut m = Model {
            st: St::Instantiated,
            time: 0.0,
            stop: None,
        };
        let mut saved: Vec<(*mut c_void, Model)> = Vec::new();
        let vars = self.fmu.variables();
        let n = self.rng.gen_range(1..40);
        for _ in 0..n {
            // a valid next call most of the time, anything otherwise
            let pick = self.rng.gen_range(0..16);
            match pick {
                0 => {
                    let stop = self.rng.gen_bool(0.5).then(|| {
                        if self.rng.gen_bool(0.8) {
                            self.rng.gen_range(0.0..2.0)
                        } else {
                            any_value(&mut self.rng)
                        }
                    });
                    let s = self.call(|| unsafe {
                        (api.setup)(c, 0, 0.0, 0.0, stop.is_some() as c_int, stop.unwrap_or(0.0))
                    });
                    let legal =
                        m.st == St::Instantiated && stop.is_none_or(|s| s.is_finite() && s >= 0.0);
                    self.judge(&format!("setup stop {stop:?} in {:?}", m.st), legal, s);
                    if s == OK {
                        m.stop = stop;
                    }
                }
                1 => {
                    let s = self.call(|| unsafe { (api.enter)(c) });
                    self.judge("enter", m.st == St::Instantiated, s);
                    if s == OK {
                        m.st = St::Init;
                    }
                }
                2 => {
                    let s = self.call(|| unsafe { (api.exit)(c) });
                    self.judge("exit", m.st == St::Init, s);
                    if s == OK {
                        m.st = St::StepComplete;
                    } else if m.st == St::Init {
                        // a model that cannot be built ends the instance (FMI 2.0 §2.1.3)
                        m.st = St::Terminated;
                    }
                }
                3..=6 => {
                    let h = step_size(&mut self.rng);
                    let t = if self.rng.gen_bool(0.9) {
                        m.time
                    } else {
                        any_value(&mut self.rng)
                    };
                    let s = self.call(|| unsafe { (api.do_step)(c, t, h, 1) });
                    let within_stop = m
                        .stop
                        .is_none_or(|stop| t + h <= stop + 1e-9 * stop.abs().max(1.0));
                    let at_time = (t - m.time).abs() <= 1e-9 * m.time.abs().max(1.0);
                    let legal = m.st == St::StepComplete
                        && h.is_finite()
                        && h > 0.0
                        && at_time
                        && within_stop;
                    self.judge(
                        &format!("doStep({t}, {h}) in {:?} stop {:?}", m.st, m.stop),
                        legal,
                        s,
                    );
                    match s {
                        OK => m.time += h,
                        DISCARD => m.st = St::StepFailed,
                        _ => {}
                    }
                }
                7 | 8 => {
                    let vr = self.rng.gen_range(0..vars.len() as u32 + 2);
                    let x = any_value(&mut self.rng);
                    let s = self.call(|| unsafe { (api.set_real)(c, &vr, 1, &x) });
                    let legal =
                        vars.get(vr as usize).is_some_and(|v| {
                            v.ty == Type::Real
                                && v.causality != Causality::Output
                                && v.range.check(x).is_ok()
                                && (v.variability != Variability::Fixed
                                    || matches!(m.st, St::Instantiated | St::Init))
                        }) && matches!(m.st, St::Instantiated | St::Init | St::StepComplete);
                    let name = vars.get(vr as usize).map_or("?", |v| v.name);
                    self.judge(&format!("setReal {name} = {x} in {:?}", m.st), legal, s);
                }
                9 | 10 => {
                    let vrs: Vec<u32> = (0..vars.len() as u32)
                        .filter(|&i| vars[i as usize].ty == Type::Real)
                        .collect();
                    let mut out = vec![0.0; vrs.len()];
                    let s = self.call(|| unsafe {
                        (api.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
                    });
                    let legal = m.st != St::Instantiated;
                    self.judge(&format!("getReal in {:?}", m.st), legal, s);
                    if s == OK && out.iter().any(|x| !x.is_finite()) {
                        self.counts.non_finite_ok += 1;
                        eprintln!("fuzz: non-finite output under OK: {out:?}");
                    }
                    let mut b = vec![0; vars.len()];
                    let all: Vec<u32> = (0..vars.len() as u32).collect();
                    let s = self.call(|| unsafe {
                        (api.get_bool)(c, all.as_ptr(), all.len(), b.as_mut_ptr())
                    });
                    self.judge("getBoolean of every variable", false, s);
                    let status_vr = vars.iter().position(|v| v.ty == Type::Integer).unwrap() as u32;
                    let mut i = 0;
                    let s = self.call(|| unsafe { (api.get_int)(c, &status_vr, 1, &mut i) });
                    self.judge(&format!("getInteger status in {:?}", m.st), legal, s);
                }
                11 => {
                    let mut p = std::ptr::null_mut();
                    let s = self.call(|| unsafe { (api.get_state)(c, &mut p) });
                    self.judge("getFMUstate", true, s);
                    if s == OK {
                        saved.push((p, m));
                    }
                }
                12 if !saved.is_empty() => {
                    let (p, at) = saved[self.rng.gen_range(0..saved.len())];
                    let s = self.call(|| unsafe { (api.set_state)(c, p) });
                    self.judge("setFMUstate of its own state", true, s);
                    if s == OK {
                        m = at;
                    }
                }
                12 | 13 => {
                    let mut p = std::ptr::null_mut();
                    if self.call(|| unsafe { (api.get_state)(c, &mut p) }) != OK {
                        continue;
                    }
                    let mut size = 0;
                    let s = self.call(|| unsafe { (api.state_size)(c, p, &mut size) });
                    self.judge("serializedFMUstateSize", true, s);
                    let mut bytes = vec![0u8; size];
                    let s = self
                        .call(|| unsafe { (api.serialize)(c, p, bytes.as_mut_ptr() as _, size) });
                    self.judge("serializeFMUstate", true, s);
                    let mut json: serde_json::Value =
                        serde_json::from_slice(&bytes).expect("a state the FMU serialised is JSON");
                    let other = Fmu::ALL
                        .into_iter()
                        .find(|f| *f != self.fmu)
                        .unwrap()
                        .guid();
                    let valid = self.rng.gen_bool(0.3);
                    if !valid {
                        mutate(&mut json, &mut self.rng, &other);
                    }
                    let text = serde_json::to_vec(&json).unwrap();
                    let mut q = std::ptr::null_mut();
                    let s = self.call(|| unsafe {
                        (api.deserialize)(c, text.as_ptr() as _, text.len(), &mut q)
                    });
                    // a model-size mismatch is only known once the model is built: fmi2DeSerializeFMUstate
                    // may accept such a state as long as fmi2SetFMUstate refuses it
                    self.judge(&format!("deserialize (valid {valid})"), true, s);
                    if s == OK {
                        let s = self.call(|| unsafe { (api.set_state)(c, q) });
                        self.judge(&format!("setFMUstate (valid {valid})"), valid, s);
                        if s == OK && !valid {
                            break; // the model no longer knows the state
                        }
                        self.call(|| unsafe { (api.free_state)(c, &mut q) });
                    }
                    self.call(|| unsafe { (api.free_state)(c, &mut p) });
                }
                14 => {
                    let s = self.call(|| unsafe { (api.terminate)(c) });
                    self.judge(
                        "terminate",
                        matches!(m.st, St::StepComplete | St::StepFailed),
                        s,
                    );
                    if s == OK {
                        m.st = St::Terminated;
                    }
                }
                _ => {
                    if self.rng.gen_bool(0.5) {
                        let mut t = f64::NAN;
                        let s = self.call(|| unsafe { (api.real_status)(c, 2, &mut t) });
                        let legal =
                            matches!(m.st, St::StepComplete | St::StepFailed | St::Terminated);
                        self.judge(&format!("getRealStatus in {:?}", m.st), legal, s);
                        if s == OK && !t.is_finite() {
                            self.counts.non_finite_ok += 1;
                        }
                    } else {
                        let s = self.call(|| unsafe { (api.reset)(c) });
                        self.judge("reset", true, s);
                        if s == OK {
                            m = Model {
                                st: St::Instantiated,
                                time: 0.0,
                                stop: None,
                            };
                        }
                    }
                }
            }
        }
        for (mut p, _) in saved {
            self.call(|| unsafe { (api.free_state)(c, &mut p) });
        }
        self.call(|| unsafe { (api.free)(c) });
    }
}

/// The child side: `AERODECK_FUZZ_CHILD=<Section|Forces|N>,<seed>,<sequences>` (N: the strip
/// of N sections).
#[test]
fn fuzz_child() {
    let Ok(spec) = std::env::var(CHILD_ENV) else {
        return;
    };
    let parts: Vec<&str> = spec.split(',').collect();
    let fmu = match parts[0] {
        "Section" => Fmu::Section,
        "Forces" => Fmu::Forces,
        n => Fmu::strip(n.parse().unwrap()).unwrap(),
    };
    let (seed, sequences): (u64, u64) = (parts[1].parse().unwrap(), parts[2].parse().unwrap());
    // the parent packed it: children packing at once would write the same files
    let packed = std::env::var(CHILD_FMU_ENV).expect("the parent names the packed FMU");
    let import: fmi::fmi2::import::Fmi2Import = fmi::import::from_path(packed).expect("import FMU");
    let so = import
        .archive_path()
        .join(aerodeck::fmi2::package::binary_path(fmu));
    let api = Api::load(&so);
    use fmi::traits::FmiImport;
    let resources = CString::new(import.canonical_resource_path_string()).unwrap();
    static STARTED: AtomicU64 = AtomicU64::new(0);
    let epoch = Instant::now();
    std::thread::spawn(move || loop {
        std::thread::sleep(Duration::from_millis(200));
        let s = STARTED.load(Ordering::SeqCst);
        if s != 0 && epoch.elapsed().as_millis() as u64 + 1 - s > CALL_LIMIT.as_millis() as u64 {
            println!("FUZZ-HANG a call ran over {CALL_LIMIT:?}");
            std::process::exit(42);
        }
    });
    let mut fuzzer = Fuzzer {
        api: &api,
        fmu,
        rng: ChaCha8Rng::seed_from_u64(seed),
        counts: Counts::default(),
        call_started: &STARTED,
        epoch,
        guid: CString::new(fmu.guid()).unwrap(),
        resources,
    };
    for _ in 0..sequences {
        fuzzer.sequence();
    }
    let c = fuzzer.counts;
    println!(
        "FUZZ-COUNTS {} {} {} {} {}",
        c.sequences, c.calls, c.illegal_ok, c.non_finite_ok, c.refused_legal
    );
}

/// How the child is told which FMU to fuzz.
fn child_name(fmu: Fmu) -> String {
    match fmu {
        Fmu::Strip(n) => n.to_string(),
        _ => format!("{fmu:?}"),
    }
}

/// `target/tmp/fuzz-<FMU>.<stream>`: a child's stdout or stderr.
fn log(fmu: Fmu, stream: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("fuzz-{}.{stream}", child_name(fmu)))
}

/// Run `sequences` per FMU in child processes; returns the report.
fn run_fuzz(sequences: u64, seed: u64) -> String {
    let exe = std::env::current_exe().unwrap();
    let mut report = String::new();
    let mut bad = 0;
    // the children run at once (the FMUs are independent; 2 cores halve the wall time)
    let started = Instant::now();
    let children: Vec<_> = Fmu::ALL
        .into_iter()
        .chain([STRIP])
        .map(|fmu| {
            let sequences = match fmu {
                Fmu::Strip(_) => sequences.div_ceil(10),
                _ => sequences,
            };
            let child = std::process::Command::new(&exe)
                .args(["fuzz_child", "--exact", "--nocapture", "--test-threads=1"])
                .env(CHILD_ENV, format!("{},{seed},{sequences}", child_name(fmu)))
                .env(CHILD_FMU_ENV, common::fmu_file(fmu))
                // files, not pipes: a child blocked on a full pipe while the parent waits
                // for another would count as a hang
                .stdout(std::fs::File::create(log(fmu, "out")).unwrap())
                .stderr(std::fs::File::create(log(fmu, "err")).unwrap())
                .spawn()
                .unwrap();
            (fmu, sequences, child)
        })
        .collect();
    for (fmu, sequences, mut child) in children {
        let status = child.wait().unwrap();
        let out = std::process::Output {
            status,
            stdout: std::fs::read(log(fmu, "out")).unwrap(),
            stderr: std::fs::read(log(fmu, "err")).unwrap(),
        };
        let stdout = String::from_utf8_lossy(&out.stdout);
        let (crashes, hangs) = match out.status.code() {
            Some(0) => (0, 0),
            Some(42) => (0, 1),
            _ => (1, 0),
        };
        let counts: Vec<u64> = stdout
            .lines()
            // libtest may print `test fuzz_child ... ` on the same line
            .find_map(|l| l.split_once("FUZZ-COUNTS ").map(|(_, rest)| rest))
            .map(|l| l.split(' ').map(|x| x.parse().unwrap()).collect())
            .unwrap_or_else(|| vec![0; 5]);
        let line = format!(
            "{}: seed {seed}, {} sequences, {} calls, done at {:.1} s: crashes {crashes}, hangs {hangs}, illegal calls answered OK {}, non-finite outputs under OK {} (legal calls refused: {})\n",
            fmu.file_stem(),
            counts[0],
            counts[1],
            started.elapsed().as_secs_f64(),
            counts[2],
            counts[3],
            counts[4]
        );
        if crashes + hangs + counts[2] + counts[3] > 0 || counts[0] != sequences {
            bad += 1;
            report.push_str(&String::from_utf8_lossy(&out.stderr));
        }
        report.push_str(&line);
    }
    assert_eq!(bad, 0, "{report}");
    report
}

#[test]
fn fuzz_both_fmus() {
    let sequences = std::env::var("AERODECK_FUZZ_SEQUENCES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5000);
    let seed = std::env::var("AERODECK_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let report = run_fuzz(sequences, seed);
    eprint!("{report}");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("..")
        .join("fuzz");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("fuzz-{sequences}.txt")), report).unwrap();
}
