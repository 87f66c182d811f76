//! The exported FMI 2.0 common and co-simulation functions: the only `unsafe` code of the
//! crate. Each function converts its C arguments, checks pointers, and delegates to
//! [`Instance`] inside `catch_unwind` (a panic never crosses into C). Errors are logged
//! with the component environment and instance name, then mapped by
//! [`FmuError::status`]. No global state: everything lives in the [`Component`] behind
//! the `fmi2Component` pointer, so any number of instances can run in any threads.
#![allow(non_snake_case, non_camel_case_types)]

use super::error::{FmuError, LogFn, Status};
use super::instance::Instance;
use super::package;
use super::resources::resource_path;
use super::saved_state::SavedState;
use super::state_machine::Function;
use super::variables::{Fmu, Type, Value};
use crate::batch::LaneKernel;
use std::cell::{Cell, RefCell};
use std::ffi::{c_char, c_double, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

type fmi2Component = *mut c_void;
type fmi2ComponentEnvironment = *mut c_void;
type fmi2FMUstate = *mut c_void;
type fmi2ValueReference = c_uint;
type fmi2Real = c_double;
type fmi2Integer = c_int;
type fmi2Boolean = c_int;
type fmi2String = *const c_char;
type fmi2Byte = c_char;
type fmi2Status = c_int;
type fmi2StatusKind = c_int;

const FMI2_CO_SIMULATION: c_int = 1;
const FMI2_LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
const FMI2_TERMINATED: fmi2StatusKind = 3;
const ERROR: fmi2Status = Status::Error as fmi2Status;

type Logger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    component_environment: fmi2ComponentEnvironment,
}

/// What an `fmi2Component` points to.
struct Component {
    instance: Instance,
    /// FMU states handed out by fmi2GetFMUstate / fmi2DeSerializeFMUstate (freed with the
    /// instance); a pointer not in this list is rejected.
    states: Vec<*mut SavedState>,
    /// Strings returned by fmi2GetString, valid until the next call.
    strings: Vec<CString>,
}

impl Drop for Component {
    fn drop(&mut self) {
        for s in self.states.drain(..) {
            // SAFETY: every pointer in `states` came from Box::into_raw and is owned here.
            drop(unsafe { Box::from_raw(s) });
        }
    }
}

fn c_logger(functions: &CallbackFunctions, name: &str) -> LogFn {
    let (logger, env) = (functions.logger, functions.component_environment);
    let name = CString::new(name).unwrap_or_default();
    Box::new(move |status, category, message| {
        if let Some(logger) = logger {
            let category = CString::new(category).unwrap_or_default();
            let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the importer's logger, called with valid C strings; "%s" keeps `%` in
            // messages from being read as format directives.
            unsafe {
                logger(
                    env,
                    name.as_ptr(),
                    status as fmi2Status,
                    category.as_ptr(),
                    c"%s".as_ptr(),
                    message.as_ptr(),
                )
            };
        }
    })
}

thread_local! {
    /// Whether this thread is inside an fmi2 call (its panics go to the FMU's logger).
    static IN_CALL: Cell<bool> = const { Cell::new(false) };
    /// Where the last panic inside an fmi2 call happened (`file:line`).
    static PANIC_AT: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Install, once, a panic hook that keeps panics inside fmi2 calls off the host's stderr
/// (they are logged through the FMU's logger as fmi2Fatal) and leaves every other panic
/// to the previous hook. The hook is this library's own: the host's panics are untouched.
fn install_panic_hook() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if IN_CALL.with(Cell::get) {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}", l.file(), l.line()))
                    .unwrap_or_default();
                PANIC_AT.with(|p| *p.borrow_mut() = at);
            } else {
                previous(info)
            }
        }));
    });
}

/// `f` with panics caught and reported as [`FmuError::Panic`] (message and location).
fn guarded<T>(f: impl FnOnce() -> Result<T, FmuError>) -> Result<T, FmuError> {
    let outer = IN_CALL.with(|c| c.replace(true));
    let result = catch_unwind(AssertUnwindSafe(f));
    IN_CALL.with(|c| c.set(outer));
    result.unwrap_or_else(|p| {
        let at = PANIC_AT.with(|a| std::mem::take(&mut *a.borrow_mut()));
        Err(FmuError::Panic(format!("{} at {at}", panic_message(p))))
    })
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_default()
}

/// Run `f` on the component behind `c` after the state-machine check of `function`;
/// log and map errors and panics to an fmi2Status.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`fmi2Instantiate`], not yet freed, and not in use by
/// another thread (the FMI 2.0 contract on the importer).
unsafe fn with<F>(c: fmi2Component, function: Function, f: F) -> fmi2Status
where
    F: FnOnce(&mut Component) -> Result<(), FmuError>,
{
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null fmi2Component is a pointer returned by fmi2Instantiate and not yet
    // freed (the FMI contract); the importer does not call one instance concurrently.
    let comp = unsafe { &mut *(c as *mut Component) };
    let result = guarded(|| {
        comp.instance.check(function)?;
        f(comp)
    });
    match result {
        Ok(()) => Status::Ok as fmi2Status,
        Err(e) => {
            comp.instance.on_error(&e);
            e.status() as fmi2Status
        }
    }
}

/// A C string argument as &str.
unsafe fn text<'a>(p: fmi2String, name: &'static str) -> Result<&'a str, FmuError> {
    if p.is_null() {
        return Err(FmuError::NullPointer(name));
    }
    CStr::from_ptr(p)
        .to_str()
        .map_err(|_| FmuError::OutOfRange {
            name,
            value: "<bytes>".into(),
            rule: "must be UTF-8".into(),
        })
}

/// A C array argument as a slice (NULL allowed only when empty).
unsafe fn slice<'a, T>(p: *const T, n: usize, name: &'static str) -> Result<&'a [T], FmuError> {
    match (p.is_null(), n) {
        (_, 0) => Ok(&[]),
        (true, _) => Err(FmuError::NullPointer(name)),
        (false, _) => Ok(std::slice::from_raw_parts(p, n)),
    }
}

unsafe fn slice_mut<'a, T>(
    p: *mut T,
    n: usize,
    name: &'static str,
) -> Result<&'a mut [T], FmuError> {
    match (p.is_null(), n) {
        (_, 0) => Ok(&mut []),
        (true, _) => Err(FmuError::NullPointer(name)),
        (false, _) => Ok(std::slice::from_raw_parts_mut(p, n)),
    }
}

unsafe fn out<'a, T>(p: *mut T, name: &'static str) -> Result<&'a mut T, FmuError> {
    p.as_mut().ok_or(FmuError::NullPointer(name))
}

// ---------------------------------------------------------------------------------------
// Inquire version numbers, logging

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with(c, Function::SetDebugLogging, |comp| {
        let names = slice(categories, n, "categories")?
            .iter()
            .map(|p| text(*p, "categories"))
            .collect::<Result<Vec<_>, _>>()?;
        comp.instance.set_debug_logging(logging_on != 0, &names)
    })
}

// ---------------------------------------------------------------------------------------
// The batch's lane kernel

/// The fastest lane kernel this CPU runs ([`crate::batch::SectionBatch::set_lane_kernel`]):
/// [`LaneKernel::Avx2`] when the CPU has AVX2, else [`LaneKernel::Baseline`]. The same
/// results bit for bit either way.
pub fn lane_kernel() -> LaneKernel {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return LaneKernel::Avx2(crate::batch::Avx2Kernels {
            steps: steps_avx2,
            rm_steps: rm_steps_avx2,
            rhs: rhs_avx2,
            outputs: outputs_avx2,
        });
    }
    LaneKernel::Baseline
}

/// [`crate::batch::LaneSteps`] of the AVX2 build; handed out only by [`lane_kernel`].
#[cfg(target_arch = "x86_64")]
fn steps_avx2(
    model: &crate::section::SectionModel,
    winds: &crate::section::WindLanes,
    h: f64,
    n: usize,
    x: &mut crate::batch::LaneState,
    stages: &mut crate::batch::LaneStages,
) {
    // SAFETY: the only requirement of the AVX2 build is a CPU with AVX2, which
    // `lane_kernel` checked before handing out this function.
    unsafe { crate::batch::steps_avx2(model, winds, h, n, x, stages) }
}

/// [`crate::batch::RmLaneSteps`] of the AVX2 build; handed out only by [`lane_kernel`].
#[cfg(target_arch = "x86_64")]
fn rm_steps_avx2(
    model: &crate::section::SectionModel,
    winds: &crate::section::WindLanes,
    h: f64,
    n: usize,
    x: &mut [crate::section::Lane],
    scratch: &mut [crate::section::Lane],
) {
    // SAFETY: as `steps_avx2`: `lane_kernel` checked that the CPU has AVX2.
    unsafe { crate::batch::rm_steps_avx2(model, winds, h, n, x, scratch) }
}

/// [`crate::batch::SectionRhs`] of the AVX2 build; handed out only by [`lane_kernel`].
#[cfg(target_arch = "x86_64")]
fn rhs_avx2(
    model: &crate::section::SectionModel,
    wind: &crate::wind::WindSample,
    x: &[f64],
    dx: &mut [f64],
) {
    // SAFETY: as `steps_avx2`: `lane_kernel` checked that the CPU has AVX2.
    unsafe { crate::batch::rhs_avx2(model, wind, x, dx) }
}

/// [`crate::batch::LaneOutputs`] of the AVX2 build; handed out only by [`lane_kernel`].
#[cfg(target_arch = "x86_64")]
fn outputs_avx2(
    model: &crate::section::SectionModel,
    samples: &[crate::wind::WindSample],
    winds: &crate::section::WindLanes,
    x: &[crate::section::Lane],
    dx: &mut [crate::section::Lane],
) -> Option<[crate::section::SectionOutputs; crate::section::LANES]> {
    // SAFETY: as `steps_avx2`: `lane_kernel` checked that the CPU has AVX2.
    unsafe { crate::batch::outputs_avx2(model, samples, winds, x, dx) }
}

// ---------------------------------------------------------------------------------------
// Creation and destruction

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: fmi2String,
    fmu_type: c_int,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let Some(functions) = functions.as_ref() else {
        return std::ptr::null_mut();
    };
    let name = text(instance_name, "instanceName")
        .ok()
        .filter(|n| !n.is_empty())
        .map(str::to_owned);
    let log = c_logger(functions, name.as_deref().unwrap_or("?"));
    install_panic_hook();
    let result = guarded(|| -> Result<Instance, FmuError> {
        let name = name
            .clone()
            .ok_or_else(|| FmuError::Instantiate("instanceName is NULL or empty".into()))?;
        if fmu_type != FMI2_CO_SIMULATION {
            return Err(FmuError::Instantiate(format!(
                "{name}: fmuType {fmu_type} requested; only fmi2CoSimulation (1) is supported"
            )));
        }
        let guid = text(guid, "fmuGUID")?;
        let resources = resource_path(text(resource_location, "fmuResourceLocation")?)?;
        let strip = package::unpacked_strip(&resources);
        let fmu = Fmu::from_guid(guid)
            .or(strip.filter(|s| s.guid() == guid))
            .ok_or_else(|| {
                FmuError::Instantiate(format!(
                    "GUID {guid} is neither AeroDeckSection's {} nor AeroDeckForces's {}{}",
                    Fmu::Section.guid(),
                    Fmu::Forces.guid(),
                    strip.map_or(String::new(), |s| format!(
                        " nor {}'s {}",
                        s.file_stem(),
                        s.guid()
                    ))
                ))
            })?;
        let mut instance = Instance::new(fmu, resources, c_logger(functions, &name))?;
        instance.set_lane_kernel(lane_kernel());
        instance.set_debug_logging(logging_on != 0, &[])?;
        Ok(instance)
    });
    match result {
        Ok(instance) => Box::into_raw(Box::new(Component {
            instance,
            states: Vec::new(),
            strings: Vec::new(),
        })) as fmi2Component,
        Err(e) => {
            log(e.status(), e.category(), &e.to_string());
            std::ptr::null_mut()
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let mut allowed = false;
    with(c, Function::FreeInstance, |_| {
        allowed = true;
        Ok(())
    });
    if allowed {
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate; it is not used again.
        let _ = catch_unwind(|| drop(Box::from_raw(c as *mut Component)));
    }
}

// ---------------------------------------------------------------------------------------
// Initialisation, termination, reset

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    with(c, Function::SetupExperiment, |comp| {
        comp.instance.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, Function::EnterInitializationMode, |comp| {
        comp.instance.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with(c, Function::ExitInitializationMode, |comp| {
        comp.instance.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with(c, Function::Terminate, |comp| comp.instance.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with(c, Function::Reset, |comp| comp.instance.reset())
}

// ---------------------------------------------------------------------------------------
// Getting and setting variables

unsafe fn get_values(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    ty: Type,
    mut write: impl FnMut(&mut Vec<CString>, usize, Value) -> Result<(), FmuError>,
) -> fmi2Status {
    with(c, Function::GetValue, |comp| {
        let vrs = slice(vr, n, "vr")?;
        let Component {
            instance, strings, ..
        } = comp;
        instance.get_each(vrs, ty, |i, v| write(strings, i, v))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    let Ok(out) = slice_mut(value, n, "value") else {
        return with(c, Function::GetValue, |_| {
            Err(FmuError::NullPointer("value"))
        });
    };
    with(c, Function::GetValue, |comp| {
        comp.instance.get_real(slice(vr, n, "vr")?, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let Ok(out) = slice_mut(value, n, "value") else {
        return with(c, Function::GetValue, |_| {
            Err(FmuError::NullPointer("value"))
        });
    };
    with(c, Function::GetValue, |comp| {
        comp.instance.get_integer(slice(vr, n, "vr")?, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let Ok(out) = slice_mut(value, n, "value") else {
        return with(c, Function::GetValue, |_| {
            Err(FmuError::NullPointer("value"))
        });
    };
    get_values(c, vr, n, Type::Boolean, |_, i, v| {
        out[i] = match v {
            Value::Boolean(x) => x as fmi2Boolean,
            _ => unreachable!("typed get"),
        };
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let Ok(out) = slice_mut(value, n, "value") else {
        return with(c, Function::GetValue, |_| {
            Err(FmuError::NullPointer("value"))
        });
    };
    let mut first = true;
    get_values(c, vr, n, Type::String, |strings, i, v| {
        if std::mem::take(&mut first) {
            strings.clear();
        }
        let s = match v {
            Value::String(s) => CString::new(s).map_err(|_| FmuError::NulInString { index: i })?,
            _ => unreachable!("typed get"),
        };
        out[i] = s.as_ptr();
        strings.push(s);
        Ok(())
    })
}

unsafe fn set_values<T: Copy>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const T,
    ty: Type,
    convert: impl Fn(T) -> Result<Value, FmuError>,
) -> fmi2Status {
    with(c, Function::SetValue, |comp| {
        let vrs = slice(vr, n, "vr")?;
        let values = slice(value, n, "value")?
            .iter()
            .map(|v| convert(*v))
            .collect::<Result<Vec<_>, _>>()?;
        comp.instance.set(vrs, values, ty)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with(c, Function::SetValue, |comp| {
        let vrs = slice(vr, n, "vr")?;
        comp.instance.set_real(vrs, slice(value, n, "value")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_values(c, vr, n, value, Type::Integer, |v| Ok(Value::Integer(v)))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    set_values(c, vr, n, value, Type::Boolean, |v| {
        Ok(Value::Boolean(v != 0))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    value: *const fmi2String,
) -> fmi2Status {
    set_values(c, vr, n, value, Type::String, |v| {
        Ok(Value::String(text(v, "value")?.to_owned()))
    })
}

// ---------------------------------------------------------------------------------------
// FMU states

/// The saved state behind `state`, if this instance handed it out.
fn owned(comp: &Component, state: fmi2FMUstate) -> Result<*mut SavedState, FmuError> {
    let p = state as *mut SavedState;
    comp.states
        .iter()
        .copied()
        .find(|s| *s == p)
        .ok_or_else(|| {
            FmuError::FmuState(
                "the FMU state pointer was not created by this instance (or was freed)".into(),
            )
        })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with(c, Function::FmuState, |comp| {
        let slot = out(state, "FMUstate")?;
        let saved = comp.instance.save()?;
        if slot.is_null() {
            let p = Box::into_raw(Box::new(saved));
            comp.states.push(p);
            *slot = p as fmi2FMUstate;
        } else {
            *owned(comp, *slot)? = saved;
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with(c, Function::FmuState, |comp| {
        let saved = &*owned(comp, state)?;
        comp.instance.restore(saved)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with(c, Function::FmuState, |comp| {
        let slot = out(state, "FMUstate")?;
        if slot.is_null() {
            return Ok(());
        }
        let p = owned(comp, *slot)?;
        comp.states.retain(|s| *s != p);
        drop(Box::from_raw(p));
        *slot = std::ptr::null_mut();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with(c, Function::FmuState, |comp| {
        let size = out(size, "size")?;
        *size = (*owned(comp, state)?).to_bytes().len();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with(c, Function::FmuState, |comp| {
        let data = (*owned(comp, state)?).to_bytes();
        if data.len() != size {
            return Err(FmuError::FmuState(format!(
                "buffer of {size} bytes for a state of {} bytes",
                data.len()
            )));
        }
        let buf = slice_mut(bytes as *mut u8, size, "serializedState")?;
        buf.copy_from_slice(&data);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with(c, Function::FmuState, |comp| {
        let slot = out(state, "FMUstate")?;
        let saved = SavedState::from_bytes(slice(bytes as *const u8, size, "serializedState")?)?;
        comp.instance.validate(&saved)?;
        let p = Box::into_raw(Box::new(saved));
        comp.states.push(p);
        *slot = p as fmi2FMUstate;
        Ok(())
    })
}

// ---------------------------------------------------------------------------------------
// Not provided (capability flags false in modelDescription.xml)

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    with(c, Function::GetDirectionalDerivative, |_| {
        Err(FmuError::Unsupported(
            "fmi2GetDirectionalDerivative (providesDirectionalDerivative = false)",
        ))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    with(c, Function::SetRealInputDerivatives, |_| {
        Err(FmuError::Unsupported(
            "fmi2SetRealInputDerivatives (canInterpolateInputs = false)",
        ))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    with(c, Function::GetRealOutputDerivatives, |_| {
        Err(FmuError::Unsupported(
            "fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder = 0)",
        ))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // allowed only in stepInProgress, which a synchronous fmi2DoStep never leaves behind
    with(c, Function::CancelStep, |_| {
        Err(FmuError::Unsupported(
            "fmi2CancelStep (canRunAsynchronuously = false)",
        ))
    })
}

// ---------------------------------------------------------------------------------------
// Co-simulation stepping and status

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_state_prior: fmi2Boolean,
) -> fmi2Status {
    with(c, Function::DoStep, |comp| comp.instance.do_step(t, h))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    with(c, Function::GetStatus, |_| {
        Err(FmuError::Unsupported(
            "fmi2GetStatus (fmi2DoStep is synchronous: never fmi2Pending)",
        ))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with(c, Function::GetStatus, |comp| match kind {
        FMI2_LAST_SUCCESSFUL_TIME => {
            *out(value, "value")? = comp.instance.last_successful_time();
            Ok(())
        }
        _ => Err(FmuError::Unsupported(
            "fmi2GetRealStatus of a kind other than fmi2LastSuccessfulTime",
        )),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with(c, Function::GetStatus, |_| {
        Err(FmuError::Unsupported(
            "fmi2GetIntegerStatus (FMI 2.0 defines no integer status)",
        ))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with(c, Function::GetStatus, |comp| match kind {
        FMI2_TERMINATED => {
            *out(value, "value")? = comp.instance.terminated() as fmi2Boolean;
            Ok(())
        }
        _ => Err(FmuError::Unsupported(
            "fmi2GetBooleanStatus of a kind other than fmi2Terminated",
        )),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    with(c, Function::GetStatus, |_| {
        Err(FmuError::Unsupported(
            "fmi2GetStringStatus (fmi2DoStep is synchronous: no pending status)",
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    thread_local! {
        /// Whether the host's panic hook saw a panic on this thread.
        static HOST_HOOK_SAW: Cell<bool> = const { Cell::new(false) };
    }

    /// A panic inside a call returns fmi2Fatal with its place, stays off the host's panic
    /// hook, and breaks the instance it happened in: every later call but fmi2FreeInstance
    /// is refused with fmi2Error, and freeing it works.
    #[test]
    fn a_panic_inside_a_call_is_fatal_with_its_place_and_stays_off_the_host_hook() {
        let host = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            HOST_HOOK_SAW.with(|s| s.set(true));
            host(info)
        }));
        install_panic_hook();

        let result: Result<(), FmuError> = guarded(|| panic!("index out of bounds"));
        let err = result.expect_err("a panic is an error");
        assert_eq!(err.status(), Status::Fatal);
        let text = err.to_string();
        assert!(text.contains("index out of bounds"), "{text}");
        assert!(text.contains("ffi.rs:"), "no location in {text}");
        assert!(
            !HOST_HOOK_SAW.with(Cell::get),
            "the host's hook saw an FMU panic"
        );
        assert!(!IN_CALL.with(Cell::get), "IN_CALL left set after the call");

        // A panic outside an fmi2 call is the host's: its hook still sees it.
        let _ = catch_unwind(|| panic!("the host's own panic"));
        assert!(
            HOST_HOOK_SAW.with(Cell::get),
            "the host's hook was replaced"
        );

        // On a real instance the panic breaks it (the panic hook is process-wide, so this
        // runs in the same test): every later call but fmi2FreeInstance is refused.
        let dir = std::env::temp_dir().join(format!("aerodeck-fatal-{}", std::process::id()));
        for (path, bytes) in package::files(Fmu::Section).unwrap() {
            if let Some(rest) = path.strip_prefix("resources/") {
                let file = dir.join("resources").join(rest);
                std::fs::create_dir_all(file.parent().unwrap()).unwrap();
                std::fs::write(file, bytes).unwrap();
            }
        }
        let name = CString::new("panicking").unwrap();
        let guid = CString::new(Fmu::Section.guid()).unwrap();
        let uri = format!("file://{}", dir.join("resources").display());
        let resources = CString::new(uri).unwrap();
        let functions = CallbackFunctions {
            logger: None,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: std::ptr::null_mut(),
        };
        // SAFETY: valid C strings and callbacks; the instance is freed below.
        let c = unsafe {
            fmi2Instantiate(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                resources.as_ptr(),
                &functions,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "instantiate");
        // SAFETY: `c` is the live instance above.
        unsafe {
            let status = with(c, Function::SetValue, |_| panic!("a defect in a setter"));
            assert_eq!(status, Status::Fatal as fmi2Status);
            assert_eq!(fmi2Reset(c), Status::Error as fmi2Status);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Error as fmi2Status);
            fmi2FreeInstance(c);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
