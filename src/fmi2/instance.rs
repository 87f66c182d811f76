//! One FMU instance in safe Rust: parameters, inputs, the model (a [`Simulation`] of the
//! section, a [`ForceElement`], or a [`SectionBatch`] or [`ElementBatch`] of a strip), time, status, logging and FMU state snapshots. The
//! `ffi` layer only converts C arguments and calls these methods.

use super::state_machine::{check, Function, State};
use super::variables::{
    config_value, Causality, Fmu, In, Out, Param, Role, Type, Value, Variability, Variable,
};
use crate::aero::Motion;
use crate::aero_state::{AeroInputs, AeroModel, AeroOutputs};
use crate::batch::{BatchError, BatchSnapshot, ElementBatch, SectionBatch};
use crate::config::{Config, ConfigError, IntegratorKind};
use crate::force_element::{ElementInputs, ElementSnapshot, ForceElement};
use crate::section::{build_model, ModelError, SectionModel, SectionOutputs, StateLayout};
use crate::simulation::{rk4_step, SimError, Simulation, Snapshot, StepSettings};
use crate::wind::WindSample;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// fmi2Status values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Log categories declared in modelDescription.xml: (name, description).
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    ("logStatusWarning", "Warnings"),
    (
        "logStatusDiscard",
        "Discarded steps (the response diverged)",
    ),
    (
        "logStatusError",
        "Errors: illegal calls, invalid arguments, failed model set-up",
    ),
    (
        "logAll",
        "Debug messages of every call that changes the instance",
    ),
];

/// The logger: (status, category, message); the ffi layer adds the component environment
/// and the instance name.
pub type LogFn = Box<dyn Fn(Status, &str, &str)>;

/// Errors of the FMI layer; [`FmuError::status`] maps each to an fmi2Status.
#[derive(Debug, Error)]
pub enum FmuError {
    #[error("fmi2{function:?} is not allowed in state {state}")]
    IllegalCall {
        function: Function,
        state: &'static str,
    },
    #[error("argument `{0}` is a NULL pointer")]
    NullPointer(&'static str),
    #[error("unknown value reference {0}")]
    UnknownValueReference(u32),
    #[error("`{name}` is of type {actual:?}, not {requested:?}")]
    WrongType {
        name: &'static str,
        actual: Type,
        requested: Type,
    },
    #[error("`{name}` = {value}: {rule}")]
    OutOfRange {
        name: &'static str,
        value: String,
        rule: String,
    },
    #[error("`{name}` cannot be set now: {reason}")]
    NotSettable {
        name: &'static str,
        reason: &'static str,
    },
    #[error("fmi2Instantiate: {0}")]
    Instantiate(String),
    #[error("configuration: {0}")]
    Config(#[from] ConfigError),
    #[error("model: {0}")]
    Model(#[from] ModelError),
    #[error("fmi2DoStep: {0}")]
    Step(String),
    #[error("fmi2DoStep: {0}")]
    Diverged(SimError),
    /// A section or element of a strip diverged (every section kept at the last successful time).
    #[error("fmi2DoStep: {0}")]
    StripDiverged(BatchError),
    #[error("strip: {0}")]
    Batch(BatchError),
    #[error("{0} is not supported by this FMU")]
    Unsupported(&'static str),
    #[error("FMU state: {0}")]
    FmuState(String),
    #[error("string value {index} of the call contains a NUL byte, which a C string cannot carry")]
    NulInString { index: usize },
    #[error("output `{name}` = {value} is not finite: the inputs or parameters are outside what the model can represent")]
    NotFinite { name: &'static str, value: f64 },
    #[error("internal error (panic): {0}")]
    Panic(String),
}

impl FmuError {
    /// The fmi2Status an entry point returns for this error.
    pub fn status(&self) -> Status {
        match self {
            FmuError::Diverged(_) | FmuError::StripDiverged(_) => Status::Discard,
            FmuError::Panic(_) => Status::Fatal,
            _ => Status::Error,
        }
    }

    /// The log category of this error.
    pub fn category(&self) -> &'static str {
        match self.status() {
            Status::Discard => "logStatusDiscard",
            _ => "logStatusError",
        }
    }
}

/// Local path of an FMU resource location URI: `file:///abs/path`, `file:/abs/path` or
/// `file://localhost/abs/path`, percent-encoded (RFC 3986).
pub fn resource_path(uri: &str) -> Result<PathBuf, FmuError> {
    let rest = uri
        .strip_prefix("file://localhost/")
        .or_else(|| uri.strip_prefix("file:///"))
        .or_else(|| uri.strip_prefix("file:/"))
        .ok_or_else(|| {
            FmuError::Instantiate(format!("resource location `{uri}` is not a file: URI"))
        })?;
    let bytes = rest.as_bytes();
    let mut out = vec![b'/'];
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            let byte = hex.ok_or_else(|| {
                FmuError::Instantiate(format!("bad percent-encoding in resource location `{uri}`"))
            })?;
            out.push(byte);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out)
        .map_err(|_| FmuError::Instantiate(format!("resource location `{uri}` is not UTF-8")))?;
    Ok(PathBuf::from(text))
}

/// `cfg` with `section.chord` made explicit (the dataset's chord when unset), so every
/// parameter has a value to show.
pub fn resolve_chord(mut cfg: Config) -> Result<Config, FmuError> {
    if cfg.section.chord.is_none() {
        cfg.section.chord = Some(
            crate::dataset::load(&cfg.aero.dataset)
                .map_err(ModelError::from)?
                .chord,
        );
    }
    Ok(cfg)
}

/// A serialisable model snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum EngineSnapshot {
    Section(Snapshot),
    Forces(ElementSnapshot),
    /// Either strip's (the GUID tells which).
    Strip(BatchSnapshot),
}

/// What a model was built from (parameters and inputs at initialisation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct BuildKey {
    params: Vec<Option<Value>>,
    inputs: Vec<f64>,
    start_time: f64,
}

// One model per instance, never moved in a loop: boxing the larger variant would only add
// an indirection to every DoStep.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
enum Model {
    Section(Simulation),
    Forces(ForceElement),
    Strip(SectionBatch),
    ForcesStrip(ElementBatch),
}

#[derive(Debug, Clone)]
struct Engine {
    key: BuildKey,
    model: Model,
}

/// A saved FMU state (fmi2GetFMUstate); self-contained, so its JSON bytes
/// (fmi2SerializeFMUstate) restore in another process with the same FMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedState {
    format: String,
    version: u32,
    guid: String,
    state: String,
    params: Vec<Option<Value>>,
    explicit: Vec<bool>,
    inputs: Vec<f64>,
    start_time: f64,
    last_successful_time: f64,
    terminated: bool,
    engine: Option<(BuildKey, EngineSnapshot)>,
    #[serde(default)]
    stop_time: Option<f64>,
}

/// Most internal RK4 steps one fmi2DoStep takes (about 0.1 s of work at the section's
/// 0.6 µs per step, README Speed): a communication step needing more is refused with
/// fmi2Error, so every call returns in bounded time.
pub const MAX_INTERNAL_STEPS: f64 = 1e5;

const STATE_FORMAT: &str = "aerodeck-fmu-state";
const STATE_VERSION: u32 = 1;

impl SavedState {
    /// GUID of the FMU the state belongs to.
    pub fn guid(&self) -> &str {
        &self.guid
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("FMU state is always serialisable")
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Self, FmuError> {
        let s: SavedState = serde_json::from_slice(bytes)
            .map_err(|e| FmuError::FmuState(format!("cannot read serialised state: {e}")))?;
        if s.format != STATE_FORMAT || s.version != STATE_VERSION {
            return Err(FmuError::FmuState(format!(
                "format {} v{} is not {STATE_FORMAT} v{STATE_VERSION}",
                s.format, s.version
            )));
        }
        Ok(s)
    }
}

/// Values of the outputs of one section at one instant.
struct Outputs {
    /// In the order of [`Out`]: y, z, θ, their rates, F_y, F_z, F_θ, α, α_s.
    real: [f64; 11],
    status: i32,
}

impl Outputs {
    fn new(
        disp: [f64; 3],
        vel: [f64; 3],
        force: [f64; 3],
        alpha: f64,
        slow_angle: f64,
        status: i32,
    ) -> Self {
        let ([y, z, th], [yd, zd, thd], [fy, fz, ft]) = (disp, vel, force);
        Self {
            real: [y, z, th, yd, zd, thd, fy, fz, ft, alpha, slow_angle],
            status,
        }
    }
}

/// The outputs of every section at the model's current time and inputs, evaluated at the
/// first get after a change and kept until the next change (a step, a set, a restored
/// state): a master getting whole channels pays one evaluation per step, not one per call.
#[derive(Debug, Default)]
struct OutputCache {
    /// Whether `values` belong to the current model, inputs and parameters.
    current: bool,
    /// Whether the forces and α of `values` were evaluated (otherwise they are NaN).
    right_hand_side: bool,
    /// The Real outputs, channel after channel in the order of [`Out`] (N values each), so
    /// a channel's block of value references reads one run of memory.
    real: Vec<f64>,
    /// The status of each section.
    status: Vec<i32>,
    /// Scratch of a section strip's evaluation.
    sections: Vec<SectionOutputs>,
    /// Scratch of a force-element strip's evaluation.
    elements: Vec<AeroOutputs>,
}

impl OutputCache {
    fn new(sections: usize) -> Self {
        Self {
            current: false,
            right_hand_side: false,
            real: vec![f64::NAN; Out::Status as usize * sections],
            status: vec![0; sections],
            sections: vec![SectionOutputs::default(); sections],
            elements: vec![AeroOutputs::default(); sections],
        }
    }

    /// Store the outputs `o` of section `section`.
    fn put(&mut self, section: usize, o: Outputs) {
        let n = self.status.len();
        for (which, x) in o.real.into_iter().enumerate() {
            self.real[which * n + section] = x;
        }
        self.status[section] = o.status;
    }

    /// Whether `values` answer a get that needs the right-hand side or not.
    fn answers(&self, right_hand_side: bool) -> bool {
        self.current && (self.right_hand_side || !right_hand_side)
    }
}

/// Where the value of one variable lives.
#[derive(Debug, Clone, Copy)]
enum Slot {
    /// `inputs[index]`.
    Input { index: u32 },
    /// Output `which` in the [`OutputCache`] at `index` of its Real values (`which` Real) or
    /// its statuses.
    Output { index: u32, which: Out },
    /// `params[vr]`.
    Param,
}

/// A variable's type and [`Slot`], one per value reference, made once per instance so a
/// get or set of a whole channel reads one small record per value.
#[derive(Debug, Clone, Copy)]
struct Access {
    ty: Type,
    slot: Slot,
}

impl Access {
    /// The access of `v` in an FMU of `sections` sections.
    fn of(v: &Variable, sections: usize) -> Self {
        let slot = match v.role {
            Role::Input(i) => Slot::Input {
                index: slot(v, i) as u32,
            },
            Role::Output(which) => {
                let section = v.section.unwrap_or(0) as usize;
                let index = match which {
                    Out::Status => section,
                    _ => which as usize * sections + section,
                };
                Slot::Output {
                    index: index as u32,
                    which,
                }
            }
            Role::Param(_) => Slot::Param,
        };
        Self { ty: v.ty, slot }
    }
}

/// Every section's model inputs gathered from [`Instance::inputs`] (the winds for a section
/// FMU, the element inputs for a force FMU), buffers kept so a step allocates nothing.
#[derive(Debug, Default)]
struct ModelInputs {
    winds: Vec<WindSample>,
    elements: Vec<ElementInputs>,
}

/// One instance of any of the FMUs.
pub struct Instance {
    pub fmu: Fmu,
    /// The variable table of `fmu` (looked up once).
    vars: &'static [Variable],
    /// [`Access`] of each variable of `vars`.
    access: Vec<Access>,
    log: LogFn,
    debug_logging: bool,
    /// Categories logged when debug logging is on.
    categories: Vec<&'static str>,
    state: State,
    resources: PathBuf,
    /// Parameter values by value reference (`None` for inputs and outputs).
    params: Vec<Option<Value>>,
    /// Parameters set explicitly (kept when `config_file` changes).
    explicit: Vec<bool>,
    /// Input values, [`In::COUNT`] per section ([`slot`]).
    inputs: Vec<f64>,
    /// Values at instantiation (fmi2Reset returns to them).
    initial: (Vec<Option<Value>>, Vec<f64>),
    engine: Option<Engine>,
    start_time: f64,
    /// stopTime of fmi2SetupExperiment, when defined: fmi2DoStep never steps past it.
    stop_time: Option<f64>,
    last_successful_time: f64,
    terminated: bool,
    outputs: OutputCache,
    model_inputs: ModelInputs,
}

impl Instance {
    /// A new instance reading its default configuration from `resources`.
    pub fn new(fmu: Fmu, resources: PathBuf, log: LogFn) -> Result<Self, FmuError> {
        super::package::check_unpacked_from(fmu, &resources)?;
        let file = super::variables::DEFAULT_CONFIG_FILE;
        let cfg = load_config(&resources, file)?;
        let vars = fmu.variables();
        let params: Vec<Option<Value>> = vars
            .iter()
            .map(|v| {
                if v.is_parameter() {
                    v.start(&cfg)
                } else {
                    None
                }
            })
            .collect();
        let mut inputs = vec![0.0; fmu.sections() * In::COUNT];
        for v in vars {
            if let (Role::Input(i), Some(Value::Real(x))) = (v.role, v.start(&cfg)) {
                inputs[slot(v, i)] = x;
            }
        }
        Ok(Self {
            fmu,
            vars,
            access: vars.iter().map(|v| Access::of(v, fmu.sections())).collect(),
            log,
            debug_logging: false,
            categories: LOG_CATEGORIES.iter().map(|c| c.0).collect(),
            state: State::INSTANTIATED,
            resources,
            explicit: vec![false; vars.len()],
            initial: (params.clone(), inputs.clone()),
            params,
            inputs,
            engine: None,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            terminated: false,
            outputs: OutputCache::new(fmu.sections()),
            model_inputs: ModelInputs::default(),
        })
    }

    /// Check that `function` may be called now.
    pub fn check(&self, function: Function) -> Result<(), FmuError> {
        check(function, self.state)
    }

    /// Log an error (always, as the Reference FMUs do).
    pub fn log_error(&self, e: &FmuError) {
        (self.log)(e.status(), e.category(), &e.to_string());
    }

    fn debug(&self, message: impl FnOnce() -> String) {
        if self.debug_logging && self.categories.contains(&"logAll") {
            (self.log)(Status::Ok, "logAll", &message());
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmuError> {
        let mut chosen = Vec::new();
        for c in categories {
            let known =
                LOG_CATEGORIES
                    .iter()
                    .find(|k| k.0 == *c)
                    .ok_or_else(|| FmuError::OutOfRange {
                        name: "categories",
                        value: c.to_string(),
                        rule: format!(
                            "unknown log category (declared: {})",
                            LOG_CATEGORIES.map(|k| k.0).join(", ")
                        ),
                    })?;
            chosen.push(known.0);
        }
        self.debug_logging = on;
        self.categories = if chosen.is_empty() {
            LOG_CATEGORIES.iter().map(|c| c.0).collect()
        } else {
            chosen
        };
        Ok(())
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmuError> {
        for (name, v) in [
            ("startTime", Some(start_time)),
            ("tolerance", tolerance),
            ("stopTime", stop_time),
        ] {
            if let Some(v) = v.filter(|v| !v.is_finite()) {
                return Err(FmuError::OutOfRange {
                    name,
                    value: v.to_string(),
                    rule: "must be finite".into(),
                });
            }
        }
        if let Some(stop) = stop_time.filter(|s| *s < start_time) {
            return Err(FmuError::OutOfRange {
                name: "stopTime",
                value: stop.to_string(),
                rule: format!("must be >= startTime {start_time}"),
            });
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.last_successful_time = start_time;
        self.engine = None;
        self.changed();
        self.debug(|| {
            format!(
                "fmi2SetupExperiment: startTime {start_time} s (tolerance ignored: fixed-step RK4)"
            )
        });
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.state = State::INITIALIZATION_MODE;
        Ok(())
    }

    /// Build the model from the parameters and the current inputs.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        self.ensure_engine()?;
        self.state = State::STEP_COMPLETE;
        self.debug(|| {
            format!(
                "fmi2ExitInitializationMode: model built at t = {} s",
                self.start_time
            )
        });
        Ok(())
    }

    pub fn terminate(&mut self) -> Result<(), FmuError> {
        self.state = State::TERMINATED;
        Ok(())
    }

    /// Back to the state after fmi2Instantiate.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        (self.params, self.inputs) = self.initial.clone();
        self.explicit.iter_mut().for_each(|e| *e = false);
        self.engine = None;
        self.changed();
        self.start_time = 0.0;
        self.stop_time = None;
        self.last_successful_time = 0.0;
        self.terminated = false;
        self.state = State::INSTANTIATED;
        Ok(())
    }

    fn variable(&self, vr: u32) -> Result<&'static Variable, FmuError> {
        self.vars
            .get(vr as usize)
            .ok_or(FmuError::UnknownValueReference(vr))
    }

    fn typed(&self, vr: u32, requested: Type) -> Result<&'static Variable, FmuError> {
        let v = self.variable(vr)?;
        if v.ty != requested {
            return Err(FmuError::WrongType {
                name: v.name,
                actual: v.ty,
                requested,
            });
        }
        Ok(v)
    }

    /// The model, its inputs or its parameters changed: the outputs are evaluated anew.
    fn changed(&mut self) {
        self.outputs.current = false;
    }

    /// Values of `vrs` of type `ty` (see [`Self::get_each`]).
    pub fn get(&mut self, vrs: &[u32], ty: Type) -> Result<Vec<Value>, FmuError> {
        let mut values = Vec::with_capacity(vrs.len());
        self.get_each(vrs, ty, |_, v| {
            values.push(v);
            Ok(())
        })?;
        Ok(values)
    }

    /// Check that every one of `vrs` is a variable of type `ty` and make the outputs among
    /// them current: from the [`OutputCache`], evaluated with the right-hand side only when
    /// a force or α is asked for.
    fn prepare_get(&mut self, vrs: &[u32], ty: Type) -> Result<(), FmuError> {
        self.check(Function::GetValue)?;
        let (mut outputs, mut right_hand_side) = (false, false);
        for &vr in vrs {
            match self.access.get(vr as usize) {
                Some(a) if a.ty == ty => {
                    if let Slot::Output { which, .. } = a.slot {
                        outputs = true;
                        right_hand_side |= which.needs_right_hand_side();
                    }
                }
                _ => return Err(self.access_error(vr, ty)),
            }
        }
        if outputs && !self.outputs.answers(right_hand_side) {
            self.evaluate_outputs(right_hand_side)?;
        }
        Ok(())
    }

    /// Why `vr` is not a variable of type `ty`.
    #[cold]
    fn access_error(&self, vr: u32, ty: Type) -> FmuError {
        match self.typed(vr, ty) {
            Err(e) => e,
            Ok(v) => unreachable!("`{}` is a variable of type {ty:?}", v.name),
        }
    }

    /// The value of `vr` at `slot` after [`Self::prepare_get`].
    fn value_at(&self, vr: u32, slot: Slot) -> Value {
        match slot {
            Slot::Input { index } => Value::Real(self.inputs[index as usize]),
            Slot::Param => self.params[vr as usize]
                .clone()
                .expect("every parameter has a value"),
            Slot::Output { index, which } => match which {
                Out::Status => Value::Integer(self.outputs.status[index as usize]),
                _ => Value::Real(self.outputs.real[index as usize]),
            },
        }
    }

    /// An error naming `vr` if its Real value `x` is not finite.
    fn finite(&self, vr: u32, x: f64) -> Result<f64, FmuError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(FmuError::NotFinite {
                name: self.vars[vr as usize].name,
                value: x,
            })
        }
    }

    /// Pass the value of each of `vrs` (type `ty`) with its index to `write`, allocating
    /// nothing. Every reference is checked before any value is written; a non-finite output
    /// stops the call with an error naming it.
    pub fn get_each(
        &mut self,
        vrs: &[u32],
        ty: Type,
        mut write: impl FnMut(usize, Value) -> Result<(), FmuError>,
    ) -> Result<(), FmuError> {
        self.prepare_get(vrs, ty)?;
        for (i, &vr) in vrs.iter().enumerate() {
            let value = self.value_at(vr, self.access[vr as usize].slot);
            if let Value::Real(x) = value {
                self.finite(vr, x)?;
            }
            write(i, value)?;
        }
        Ok(())
    }

    /// [`Self::get_each`] of Real values into `out` (fmi2GetReal: a whole channel is one
    /// pass over small records).
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        self.prepare_get(vrs, Type::Real)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match self.access[vr as usize].slot {
                Slot::Input { index } => self.inputs[index as usize],
                Slot::Output { index, .. } => self.outputs.real[index as usize],
                slot => match self.value_at(vr, slot) {
                    Value::Real(x) => x,
                    other => unreachable!("a Real variable holds {other:?}"),
                },
            };
        }
        match out.iter().position(|x| !x.is_finite()) {
            Some(i) => self.finite(vrs[i], out[i]).map(|_| ()),
            None => Ok(()),
        }
    }

    /// [`Self::get_each`] of Integer values into `out` (fmi2GetInteger).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmuError> {
        self.prepare_get(vrs, Type::Integer)?;
        for (o, &vr) in out.iter_mut().zip(vrs) {
            *o = match self.access[vr as usize].slot {
                Slot::Output { index, .. } => self.outputs.status[index as usize],
                slot => match self.value_at(vr, slot) {
                    Value::Integer(x) => x,
                    other => unreachable!("an Integer variable holds {other:?}"),
                },
            };
        }
        Ok(())
    }

    /// Set `vrs` to `values`: all checked before any is applied, and a `config_file` that
    /// fails to load leaves every value as it was before the call.
    pub fn set(&mut self, vrs: &[u32], values: Vec<Value>, ty: Type) -> Result<(), FmuError> {
        self.check(Function::SetValue)?;
        let before_init =
            self.state == State::INSTANTIATED || self.state == State::INITIALIZATION_MODE;
        let mut checked = Vec::with_capacity(vrs.len());
        for (vr, value) in vrs.iter().zip(values) {
            let v = self.settable(*vr, ty, &value, before_init)?;
            checked.push((*vr, v, value));
        }
        let reads_file = checked
            .iter()
            .any(|(_, v, _)| matches!(v.role, Role::Param(Param::ConfigFile)));
        let saved = reads_file.then(|| {
            (
                self.inputs.clone(),
                self.params.clone(),
                self.explicit.clone(),
            )
        });
        let applied = self.apply_checked(checked, before_init);
        if let (Err(_), Some((inputs, params, explicit))) = (&applied, saved) {
            self.inputs = inputs;
            self.params = params;
            self.explicit = explicit;
        }
        self.changed();
        applied
    }

    /// [`Self::set`] of Real values, allocating nothing when every reference is an input
    /// in its range (a master's per-step call); anything else takes [`Self::set`]'s path.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        self.check(Function::SetValue)?;
        let plain_input = |vr: u32, x: f64| match self.access.get(vr as usize) {
            Some(Access {
                ty: Type::Real,
                slot: Slot::Input { .. },
            }) => self.vars[vr as usize].range.allows(x),
            _ => false,
        };
        if !vrs.iter().zip(values).all(|(&vr, &x)| plain_input(vr, x)) {
            let values = values.iter().map(|x| Value::Real(*x)).collect();
            return self.set(vrs, values, Type::Real);
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            if let Slot::Input { index } = self.access[vr as usize].slot {
                self.inputs[index as usize] = x;
            }
        }
        let before_init =
            self.state == State::INSTANTIATED || self.state == State::INITIALIZATION_MODE;
        if before_init && !vrs.is_empty() {
            self.engine = None;
        }
        self.changed();
        Ok(())
    }

    /// The variable `vr` of type `ty` if `value` may be set to it now: in its range, not an
    /// output, a fixed parameter only before initialisation ends.
    fn settable(
        &self,
        vr: u32,
        ty: Type,
        value: &Value,
        before_init: bool,
    ) -> Result<&'static Variable, FmuError> {
        let v = self.typed(vr, ty)?;
        if let Value::Real(x) = *value {
            v.range.check(x).map_err(|rule| FmuError::OutOfRange {
                name: v.name,
                value: format!("{x} {}", v.unit.unwrap_or("")).trim_end().into(),
                rule,
            })?;
        }
        match (v.causality, v.variability) {
            (Causality::Output, _) => Err(FmuError::NotSettable {
                name: v.name,
                reason: "it is an output",
            }),
            (Causality::Parameter, Variability::Fixed) if !before_init => {
                Err(FmuError::NotSettable {
                    name: v.name,
                    reason: "fixed parameter, settable only before fmi2ExitInitializationMode",
                })
            }
            _ => Ok(v),
        }
    }

    /// Apply values that [`Instance::set`] has checked.
    fn apply_checked(
        &mut self,
        checked: Vec<(u32, &'static Variable, Value)>,
        before_init: bool,
    ) -> Result<(), FmuError> {
        for (vr, v, value) in checked {
            match (v.role, &value) {
                (Role::Input(i), Value::Real(x)) => self.inputs[slot(v, i)] = *x,
                (Role::Param(Param::ConfigFile), Value::String(file)) => {
                    self.use_config_file(file)?
                }
                (Role::Param(_), _) => {}
                _ => unreachable!("the table gives inputs type Real"),
            }
            if v.is_parameter() {
                self.params[vr as usize] = Some(value);
                self.explicit[vr as usize] = true;
            }
            if before_init {
                self.engine = None;
            }
        }
        self.apply_tunables();
        Ok(())
    }

    /// Load `file` and take its values for every parameter not set explicitly.
    fn use_config_file(&mut self, file: &str) -> Result<(), FmuError> {
        let cfg = load_config(&self.resources, file)?;
        let mut params = self.params.clone();
        for (i, v) in self.vars.iter().enumerate() {
            if let Role::Param(Param::Config(key)) = v.role {
                if !self.explicit[i] {
                    params[i] = config_value(&cfg, key, v.ty);
                    if let Some(Value::Real(x)) = params[i] {
                        v.range.check(x).map_err(|rule| FmuError::OutOfRange {
                            name: v.name,
                            value: format!("{x} (`{key}` in {file})"),
                            rule,
                        })?;
                    }
                }
            }
        }
        self.params = params;
        Ok(())
    }

    fn real_param(&self, which: Param) -> f64 {
        real_param_in(self.vars, &self.params, which)
    }

    /// Push tunable parameters into the running model.
    fn apply_tunables(&mut self) {
        let step = self.real_param(Param::InternalStep);
        let angle = self.real_param(Param::Config("run.divergence_angle"));
        match self.engine.as_mut().map(|e| &mut e.model) {
            Some(Model::Section(sim)) => {
                sim.settings.max_step = step;
                sim.settings.divergence_angle = angle;
            }
            Some(Model::Forces(el)) => {
                el.max_step = step;
                el.divergence_angle = angle;
            }
            Some(Model::Strip(batch)) => {
                batch.settings.max_step = step;
                batch.settings.divergence_angle = angle;
            }
            Some(Model::ForcesStrip(batch)) => {
                batch.max_step = step;
                batch.divergence_angle = angle;
            }
            None => {}
        }
    }

    /// The configuration of the current parameters: the config file with every
    /// config-mapped parameter and the initial mean speed applied as overrides.
    pub fn config(&self) -> Result<Config, FmuError> {
        self.config_of(&self.params, &self.inputs)
    }

    fn config_of(&self, params: &[Option<Value>], inputs: &[f64]) -> Result<Config, FmuError> {
        let file = match param_in(self.vars, params, Param::ConfigFile) {
            Value::String(s) => s.clone(),
            other => unreachable!("config_file is a String, found {other:?}"),
        };
        let mut sets = vec![format!("wind.mean_speed={:?}", inputs[In::V as usize])];
        for (v, value) in self.vars.iter().zip(params) {
            if let (Role::Param(Param::Config(key)), Some(value)) = (v.role, value) {
                sets.push(format!("{key}={}", value.to_toml()));
            }
        }
        Ok(load_config(&self.resources, &file)?.with_overrides(&sets)?)
    }

    /// Gather every section's model inputs from [`Self::inputs`] into [`Self::model_inputs`]
    /// (the winds of a section FMU, the element inputs of a force FMU).
    fn gather_inputs(&mut self) {
        let (x, n) = (&self.inputs, self.fmu.sections());
        let ModelInputs { winds, elements } = &mut self.model_inputs;
        match self.fmu {
            Fmu::Section | Fmu::Strip(_) => {
                winds.clear();
                winds.extend((0..n).map(|s| wind_of(x, s)));
            }
            Fmu::Forces | Fmu::ForcesStrip(_) => {
                elements.clear();
                elements.extend((0..n).map(|s| element_inputs_of(x, s)));
            }
        }
    }

    fn build(&self) -> Result<Engine, FmuError> {
        self.build_from(BuildKey {
            params: self.params.clone(),
            inputs: self.inputs.clone(),
            start_time: self.start_time,
        })
    }

    /// The model of the parameters, inputs and start time in `key`.
    fn build_from(&self, key: BuildKey) -> Result<Engine, FmuError> {
        let cfg = self.config_of(&key.params, &key.inputs)?;
        let model = build_model(&cfg)?;
        let max_step = real_param_in(self.vars, &key.params, Param::InternalStep);
        let settings = StepSettings {
            integrator: IntegratorKind::Rk4,
            max_step,
            ..StepSettings::from_run(&cfg.run)
        };
        let offset = cfg.structure.initial_offset.as_array();
        let model = match self.fmu {
            Fmu::Section => Model::Section(Simulation::new(
                model,
                settings,
                key.start_time,
                &wind_of(&key.inputs, 0),
                cfg.run.start_at_equilibrium,
                offset,
            )),
            Fmu::Strip(_) => {
                let winds = winds_of(&key.inputs, self.fmu.sections());
                Model::Strip(
                    SectionBatch::new(
                        model,
                        settings,
                        key.start_time,
                        &winds,
                        cfg.run.start_at_equilibrium,
                        &vec![offset; winds.len()],
                    )
                    .map_err(FmuError::Batch)?,
                )
            }
            Fmu::ForcesStrip(n) => {
                let inputs: Vec<ElementInputs> = (0..n as usize)
                    .map(|s| element_inputs_of(&key.inputs, s))
                    .collect();
                Model::ForcesStrip(ElementBatch::new(
                    model.aero,
                    max_step,
                    cfg.run.divergence_angle,
                    key.start_time,
                    &inputs,
                ))
            }
            Fmu::Forces => {
                let inputs = element_inputs_of(&key.inputs, 0).aero;
                Model::Forces(ForceElement::new(
                    model.aero,
                    max_step,
                    cfg.run.divergence_angle,
                    key.start_time,
                    &inputs,
                ))
            }
        };
        Ok(Engine { key, model })
    }

    fn ensure_engine(&mut self) -> Result<&mut Engine, FmuError> {
        if self.engine.is_none() {
            self.engine = Some(self.build()?);
            self.changed();
        }
        Ok(self.engine.as_mut().expect("just built"))
    }

    /// Evaluate the outputs now, one per section, into [`Self::outputs`]. With
    /// `right_hand_side` false only the values read from the state are computed (motion,
    /// slow angle, status: the section FMU's usual reads cost no right-hand side); the others
    /// are NaN then, and [`Self::get_each`] never returns them.
    fn evaluate_outputs(&mut self, right_hand_side: bool) -> Result<(), FmuError> {
        self.ensure_engine()?;
        self.gather_inputs();
        let ModelInputs { winds, elements } = &self.model_inputs;
        let cache = &mut self.outputs;
        let engine = self.engine.as_mut().expect("just ensured");
        let unread = [f64::NAN; 3];
        match &mut engine.model {
            Model::Section(sim) => {
                let status = sim.diverged_at().is_some() as i32;
                let (disp, vel, force, alpha, slow_angle) = if right_hand_side {
                    let o = sim.outputs(&winds[0]);
                    (o.disp, o.vel, o.force, o.alpha, o.slow_angle)
                } else {
                    let m = SectionModel::motion(sim.state());
                    (
                        m.disp,
                        m.vel,
                        unread,
                        f64::NAN,
                        sim.state()[StateLayout::SLOW_ANGLE],
                    )
                };
                cache.put(0, Outputs::new(disp, vel, force, alpha, slow_angle, status));
            }
            Model::Forces(el) => {
                let status = el.diverged_at().is_some() as i32;
                let m = elements[0].aero.motion;
                let (force, alpha, slow_angle) = if right_hand_side {
                    let o = el.outputs(&elements[0]);
                    (o.force, o.alpha, o.slow_angle)
                } else {
                    (unread, f64::NAN, el.aux()[AeroModel::SLOW_ANGLE])
                };
                cache.put(
                    0,
                    Outputs::new(m.disp, m.vel, force, alpha, slow_angle, status),
                );
            }
            Model::Strip(batch) => strip_outputs(batch, winds, right_hand_side, cache)?,
            Model::ForcesStrip(batch) => {
                forces_strip_outputs(batch, elements, right_hand_side, cache)?
            }
        }
        cache.current = true;
        cache.right_hand_side = right_hand_side;
        Ok(())
    }

    fn model_time(&self) -> f64 {
        match self.engine.as_ref().map(|e| &e.model) {
            Some(Model::Section(sim)) => sim.time(),
            Some(Model::Forces(el)) => el.time(),
            Some(Model::Strip(batch)) => batch.time(),
            Some(Model::ForcesStrip(batch)) => batch.time(),
            None => self.start_time,
        }
    }

    /// One communication step [t, t + h] with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), FmuError> {
        self.check(Function::DoStep)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(FmuError::Step(format!(
                "communicationStepSize {h} must be finite and > 0"
            )));
        }
        let now = self.model_time();
        // masters accumulate t in floating point: allow 1e-9 relative (≪ any useful step)
        if !t.is_finite() || (t - now).abs() > 1e-9 * now.abs().max(1.0) {
            return Err(FmuError::Step(format!(
                "currentCommunicationPoint {t} s is not the current time {now} s"
            )));
        }
        if let Some(stop) = self.stop_time {
            // the same relative allowance as for the communication point
            if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(FmuError::Step(format!(
                    "the step [{t}, {}] s goes past stopTime {stop} s of fmi2SetupExperiment",
                    t + h
                )));
            }
        }
        let mean_speed = self.inputs[In::V as usize];
        let engine = self
            .engine
            .as_ref()
            .ok_or_else(|| FmuError::Step("the instance has no model (not initialised)".into()))?;
        let internal = match &engine.model {
            Model::Section(sim) => sim.rk4_step(mean_speed),
            Model::Forces(el) => el.max_step,
            Model::Strip(batch) => rk4_step(&batch.model, batch.settings.max_step, mean_speed),
            Model::ForcesStrip(batch) => batch.max_step,
        };
        let count = (h / internal).ceil();
        if count.is_nan() || count > MAX_INTERNAL_STEPS {
            return Err(FmuError::Step(format!(
                "communicationStepSize {h} s needs {count:.3e} internal RK4 steps of {internal:.3e} s, \
                 more than the {MAX_INTERNAL_STEPS:.0e} one fmi2DoStep may take: use shorter \
                 communication steps"
            )));
        }
        self.gather_inputs();
        self.changed();
        let ModelInputs { winds, elements } = &self.model_inputs;
        let engine = self.engine.as_mut().expect("checked above");
        let result = match &mut engine.model {
            Model::Section(sim) => sim.advance_held(h, winds[0]).map_err(step_error),
            Model::Forces(el) => el.advance_extrapolated(h, &elements[0]).map_err(step_error),
            Model::Strip(batch) => batch.advance_held(h, winds).map_err(strip_step_error),
            Model::ForcesStrip(batch) => batch
                .advance_extrapolated(h, elements)
                .map_err(strip_step_error),
        };
        match result {
            Ok(()) => {
                self.last_successful_time = self.model_time();
                Ok(())
            }
            Err(e) => {
                if e.status() == Status::Discard {
                    self.state = State::STEP_FAILED;
                    self.terminated = true;
                }
                Err(e)
            }
        }
    }

    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// fmi2Terminated: the FMU wants the simulation to end (after a divergence).
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    /// fmi2GetFMUstate: refused when the state would not restore (a non-finite value), so a
    /// state this FMU hands out always serialises and deserialises.
    pub fn save(&self) -> Result<SavedState, FmuError> {
        let saved = SavedState {
            format: STATE_FORMAT.into(),
            version: STATE_VERSION,
            guid: self.fmu.guid(),
            state: self.state.name().into(),
            params: self.params.clone(),
            explicit: self.explicit.clone(),
            inputs: self.inputs.clone(),
            start_time: self.start_time,
            last_successful_time: self.last_successful_time,
            terminated: self.terminated,
            engine: self.engine.as_ref().map(|e| {
                let snap = match &e.model {
                    Model::Section(sim) => EngineSnapshot::Section(sim.snapshot()),
                    Model::Forces(el) => EngineSnapshot::Forces(el.snapshot()),
                    Model::Strip(batch) => EngineSnapshot::Strip(batch.snapshot()),
                    Model::ForcesStrip(batch) => EngineSnapshot::Strip(batch.snapshot()),
                };
                (e.key.clone(), snap)
            }),
            stop_time: self.stop_time,
        };
        self.validate(&saved)
            .map_err(|e| FmuError::FmuState(format!("the instance cannot be saved: {e}")))?;
        Ok(saved)
    }

    /// Check every part of `s` against this FMU before any of it is applied: the GUID, the
    /// state name, the count and type of every value, the ranges of the variable table,
    /// finiteness, and that a model exists after initialisation. Returns the state.
    pub fn validate(&self, s: &SavedState) -> Result<State, FmuError> {
        let bad = |m: String| Err(FmuError::FmuState(m));
        if s.guid != self.fmu.guid() {
            return bad(format!(
                "the state belongs to FMU {}, not {}",
                s.guid,
                self.fmu.guid()
            ));
        }
        let state = [
            State::INSTANTIATED,
            State::INITIALIZATION_MODE,
            State::STEP_COMPLETE,
            State::STEP_FAILED,
            State::TERMINATED,
        ]
        .into_iter()
        .find(|st| st.name() == s.state)
        .ok_or_else(|| FmuError::FmuState(format!("unknown state `{}`", s.state)))?;
        let n = self.vars.len();
        if s.explicit.len() != n {
            return bad(format!(
                "the state has {} flags, the FMU {n} variables",
                s.explicit.len()
            ));
        }
        self.validate_values(&s.params, &s.inputs)?;
        for (name, t) in [
            ("startTime", Some(s.start_time)),
            ("lastSuccessfulTime", Some(s.last_successful_time)),
            ("stopTime", s.stop_time),
        ] {
            if t.is_some_and(|t| !t.is_finite()) {
                return bad(format!("{name} is not finite"));
            }
        }
        match &s.engine {
            None if state != State::INSTANTIATED && state != State::INITIALIZATION_MODE => {
                return bad(format!("state {} without a model", s.state))
            }
            None => {}
            Some((key, snap)) => {
                self.validate_values(&key.params, &key.inputs)?;
                let (time, values, kind) = match snap {
                    EngineSnapshot::Section(x) => {
                        let extra = [x.adaptive_step, x.diverged.unwrap_or(0.0)];
                        (x.time, [&x.state[..], &extra].concat(), Fmu::Section)
                    }
                    EngineSnapshot::Forces(x) => (
                        x.time,
                        [&x.aux[..], &[x.diverged.unwrap_or(0.0)]].concat(),
                        Fmu::Forces,
                    ),
                    EngineSnapshot::Strip(x) => {
                        let n = self.fmu.sections();
                        let counts = [x.steps.len(), x.outside_table.len()];
                        if x.states.len() % n != 0 || counts != [n; 2] {
                            return bad(format!(
                                "a strip snapshot of {} state values and {counts:?} counters \
                                 is not one of {n} sections",
                                x.states.len()
                            ));
                        }
                        if !self.fmu.is_strip() {
                            return bad(format!("a strip's snapshot, not {:?}'s", self.fmu));
                        }
                        let extra = [x.diverged.unwrap_or(0.0)];
                        (x.time, [&x.states[..], &extra].concat(), self.fmu)
                    }
                };
                if kind != self.fmu {
                    return bad(format!("a model snapshot of {kind:?}, not {:?}", self.fmu));
                }
                if !key.start_time.is_finite() || !time.is_finite() {
                    return bad("a model time is not finite".into());
                }
                if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                    return bad(format!("model state value {i} is not finite"));
                }
            }
        }
        Ok(state)
    }

    /// Parameters of the type and range of the variable table (`None` exactly for the
    /// variables that are not parameters), and inputs in their ranges.
    fn validate_values(&self, params: &[Option<Value>], inputs: &[f64]) -> Result<(), FmuError> {
        let vars = self.vars;
        if params.len() != vars.len() {
            return Err(FmuError::FmuState(format!(
                "the state has {} variables, the FMU {}",
                params.len(),
                vars.len()
            )));
        }
        for (v, p) in vars.iter().zip(params) {
            let ok = match (p, v.is_parameter()) {
                (None, false) => true,
                (Some(Value::Real(x)), true) => v.ty == Type::Real && v.range.check(*x).is_ok(),
                (Some(Value::Integer(_)), true) => v.ty == Type::Integer,
                (Some(Value::Boolean(_)), true) => v.ty == Type::Boolean,
                (Some(Value::String(_)), true) => v.ty == Type::String,
                _ => false,
            };
            if !ok {
                return Err(FmuError::FmuState(format!(
                    "parameter `{}` is {p:?}, not a {:?} in its range",
                    v.name, v.ty
                )));
            }
        }
        let count = self.fmu.sections() * In::COUNT;
        if inputs.len() != count {
            return Err(FmuError::FmuState(format!(
                "the state has {} input values, the FMU {count}",
                inputs.len()
            )));
        }
        if let Some(i) = inputs.iter().position(|x| !x.is_finite()) {
            return Err(FmuError::FmuState(format!("input {i} is not finite")));
        }
        let mut used = vec![false; count];
        for v in vars {
            if let Role::Input(i) = v.role {
                used[slot(v, i)] = true;
                v.range
                    .check(inputs[slot(v, i)])
                    .map_err(|rule| FmuError::FmuState(format!("input `{}` {rule}", v.name)))?;
            }
        }
        // inputs this FMU does not have stay at their start value 0
        if let Some(i) = (0..count).find(|&i| !used[i] && inputs[i] != 0.0) {
            return Err(FmuError::FmuState(format!(
                "input {i} is not one of this FMU's and must be 0"
            )));
        }
        Ok(())
    }

    /// fmi2SetFMUstate: validates all of `s` first, then rebuilds the model when it was
    /// built from other parameters; a rejected state leaves the instance as it was.
    pub fn restore(&mut self, s: &SavedState) -> Result<(), FmuError> {
        let state = self.validate(s)?;
        let engine = match &s.engine {
            None => None,
            Some((key, snap)) => {
                let mut engine = match self.engine.as_ref().filter(|e| e.key == *key) {
                    Some(e) => e.clone(),
                    None => self.build_from(key.clone())?,
                };
                let restored = match (&mut engine.model, snap) {
                    (Model::Section(sim), EngineSnapshot::Section(x)) => {
                        sim.restore(x).map_err(|e| e.to_string())
                    }
                    (Model::Forces(el), EngineSnapshot::Forces(x)) => {
                        el.restore(x).map_err(|e| e.to_string())
                    }
                    (Model::Strip(batch), EngineSnapshot::Strip(x)) => {
                        batch.restore(x).map_err(|e| e.to_string())
                    }
                    (Model::ForcesStrip(batch), EngineSnapshot::Strip(x)) => {
                        batch.restore(x).map_err(|e| e.to_string())
                    }
                    _ => return Err(FmuError::FmuState("snapshot of another FMU".into())),
                };
                restored.map_err(FmuError::FmuState)?;
                Some(engine)
            }
        };
        self.engine = engine;
        self.changed();
        self.params = s.params.clone();
        self.explicit = s.explicit.clone();
        self.inputs = s.inputs.clone();
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.last_successful_time = s.last_successful_time;
        self.terminated = s.terminated;
        self.state = state;
        self.apply_tunables();
        Ok(())
    }
}

/// Read `file` with the chord made explicit. A relative path is resolved inside
/// `resources` and may not leave it; an absolute path is read as given, on the importer's
/// file system. Only regular files of a bounded size are read ([`crate::textfile`]).
fn load_config(resources: &Path, file: &str) -> Result<Config, FmuError> {
    let path = Path::new(file);
    let path = if path.is_absolute() {
        path.to_path_buf()
    } else {
        let joined = resources.join(path);
        let (inside, root) = (joined.canonicalize(), resources.canonicalize());
        match (inside, root) {
            (Ok(p), Ok(root)) if p.starts_with(&root) => p,
            (Ok(_), Ok(_)) => {
                return Err(FmuError::OutOfRange {
                    name: "config_file",
                    value: file.into(),
                    rule: "a relative path must stay inside the FMU's resources folder".into(),
                })
            }
            // the reader names the path and the reason
            _ => joined,
        }
    };
    resolve_chord(Config::from_file(&path)?)
}

/// The value of parameter `which` of the table `vars` (searched from the end, where a
/// strip's parameters follow its channels).
fn param_in<'a>(vars: &[Variable], params: &'a [Option<Value>], which: Param) -> &'a Value {
    let i = vars
        .iter()
        .rposition(|v| v.role == Role::Param(which))
        .expect("parameter in the table");
    params[i].as_ref().expect("every parameter has a value")
}

fn real_param_in(vars: &[Variable], params: &[Option<Value>], which: Param) -> f64 {
    match param_in(vars, params, which) {
        Value::Real(x) => *x,
        other => unreachable!("{which:?} is Real, found {other:?}"),
    }
}

/// Index of input `which` of variable `v` in an instance's inputs: [`In::COUNT`] values per
/// section, section after section (a variable of the whole instance is section 0's).
fn slot(v: &Variable, which: In) -> usize {
    v.section.unwrap_or(0) as usize * In::COUNT + which as usize
}

/// The wind of section `section`: its gusts and the deck's mean speed (section 0's slot).
fn wind_of(x: &[f64], section: usize) -> WindSample {
    let at = section * In::COUNT;
    WindSample {
        mean_speed: x[In::V as usize],
        u: x[at + In::U as usize],
        w: x[at + In::W as usize],
    }
}

fn winds_of(x: &[f64], sections: usize) -> Vec<WindSample> {
    (0..sections).map(|s| wind_of(x, s)).collect()
}

/// fmi2DoStep's error for a failed single-section advance.
fn step_error(e: SimError) -> FmuError {
    match e {
        SimError::Diverged { .. } => FmuError::Diverged(e),
        e => FmuError::Step(e.to_string()),
    }
}

/// fmi2DoStep's error for a failed strip advance.
fn strip_step_error(e: BatchError) -> FmuError {
    match e {
        BatchError::Diverged { .. } => FmuError::StripDiverged(e),
        e => FmuError::Step(e.to_string()),
    }
}

/// The outputs of every section of a strip into `cache` (see [`Instance::evaluate_outputs`]).
fn strip_outputs(
    batch: &mut SectionBatch,
    winds: &[WindSample],
    right_hand_side: bool,
    cache: &mut OutputCache,
) -> Result<(), FmuError> {
    let status = batch.diverged_at().is_some() as i32;
    if right_hand_side {
        batch
            .outputs(winds, &mut cache.sections)
            .map_err(FmuError::Batch)?;
        for s in 0..batch.len() {
            let o = &cache.sections[s];
            let value = Outputs::new(o.disp, o.vel, o.force, o.alpha, o.slow_angle, status);
            cache.put(s, value);
        }
        return Ok(());
    }
    for s in 0..batch.len() {
        let x = batch.state(s);
        let (disp, vel) = ([x[0], x[1], x[2]], [x[3], x[4], x[5]]);
        let slow_angle = x[StateLayout::SLOW_ANGLE];
        let value = Outputs::new(disp, vel, [f64::NAN; 3], f64::NAN, slow_angle, status);
        cache.put(s, value);
    }
    Ok(())
}

/// The outputs of every element of a force-element strip into `cache` (see
/// [`Instance::evaluate_outputs`]).
fn forces_strip_outputs(
    batch: &mut ElementBatch,
    inputs: &[ElementInputs],
    right_hand_side: bool,
    cache: &mut OutputCache,
) -> Result<(), FmuError> {
    let status = batch.diverged_at().is_some() as i32;
    if right_hand_side {
        batch
            .outputs(inputs, &mut cache.elements)
            .map_err(FmuError::Batch)?;
    }
    for (s, input) in inputs.iter().enumerate() {
        let (m, o) = (input.aero.motion, &cache.elements[s]);
        let (force, alpha, slow_angle) = if right_hand_side {
            (o.force, o.alpha, o.slow_angle)
        } else {
            ([f64::NAN; 3], f64::NAN, batch.aux(s)[AeroModel::SLOW_ANGLE])
        };
        cache.put(
            s,
            Outputs::new(m.disp, m.vel, force, alpha, slow_angle, status),
        );
    }
    Ok(())
}

/// The inputs of element `section` (the mean speed is the deck's, section 0's slot).
fn element_inputs_of(x: &[f64], section: usize) -> ElementInputs {
    let at = |i: In| x[section * In::COUNT + i as usize];
    ElementInputs {
        aero: AeroInputs {
            wind: wind_of(x, section),
            motion: Motion {
                disp: [at(In::Y), at(In::Z), at(In::Theta)],
                vel: [at(In::Ydot), at(In::Zdot), at(In::Thetadot)],
            },
        },
        acc: [at(In::Ydd), at(In::Zdd), at(In::Thetadd)],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_uris() {
        assert_eq!(
            resource_path("file:///tmp/a%20b/res").unwrap(),
            PathBuf::from("/tmp/a b/res")
        );
        assert_eq!(
            resource_path("file:/tmp/x").unwrap(),
            PathBuf::from("/tmp/x")
        );
        assert_eq!(
            resource_path("file://localhost/tmp/x%2Fy").unwrap(),
            PathBuf::from("/tmp/x/y")
        );
        assert!(resource_path("http://example.com/x").is_err());
        assert!(resource_path("file:///tmp/%zz").is_err());
    }
}
