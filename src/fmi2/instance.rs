//! One FMU instance in safe Rust: parameters, inputs, the model (an [`FmuModel`](super::engine::FmuModel) behind
//! [`Engine`]), time, status, logging and FMU state snapshots. The `ffi` layer only converts
//! C arguments and calls these methods.

use super::engine::{element_inputs_of, wind_of, BuildKey, Engine, ModelInputs, OutputCache};
use super::error::{FmuError, LogFn, Status, LOG_CATEGORIES};
use super::resources::load_config;
use super::saved_state::{SavedState, STATE_FORMAT, STATE_VERSION};
use super::state_machine::{check, Function, State};
use super::variables::{input_slot as slot, Fmu, In, Param, Role, Value, Variable};
use crate::batch::LaneKernel;
use crate::config::Config;
use values::Access;

mod values;
use std::path::PathBuf;

/// Most internal RK4 steps one fmi2DoStep takes (about 0.1 s of work at the section's
/// 0.6 µs per step, README Speed): a communication step needing more is refused with
/// fmi2Error, so every call returns in bounded time.
pub const MAX_INTERNAL_STEPS: f64 = 1e5;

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
    /// The lane kernel a strip's batch advances with.
    lane_kernel: LaneKernel,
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
            lane_kernel: LaneKernel::Baseline,
        })
    }

    /// Check that `function` may be called now.
    pub fn check(&self, function: Function) -> Result<(), FmuError> {
        check(function, self.state)
    }

    /// Log an error (always, as the Reference FMUs do) and take the state it leaves (FMI 2.0
    /// §2.1.3, as the Reference FMUs): after fmi2Fatal only fmi2FreeInstance is allowed; a
    /// failed computation has already ended the instance ([`State::TERMINATED`]); an
    /// argument or calling-sequence error changed nothing.
    pub fn on_error(&mut self, e: &FmuError) {
        (self.log)(e.status(), e.category(), &e.to_string());
        if e.status() == Status::Fatal {
            self.state = State::FATAL;
        }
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
    /// A model that cannot be built ends the instance (Terminated: fmi2Reset, or free it).
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        if let Err(e) = self.ensure_engine() {
            self.state = State::TERMINATED;
            return Err(e);
        }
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

    fn real_param(&self, which: Param) -> f64 {
        real_param_in(self.vars, &self.params, which)
    }

    /// Push tunable parameters into the running model.
    fn apply_tunables(&mut self) {
        let step = self.real_param(Param::InternalStep);
        let angle = self.real_param(Param::Config("run.divergence_angle"));
        if let Some(e) = self.engine.as_mut() {
            e.model.set_tunables(step, angle);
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
        let max_step = real_param_in(self.vars, &key.params, Param::InternalStep);
        let threads = threads_in(self.vars, &key.params);
        Engine::build(self.fmu, key, &cfg, max_step, threads, self.lane_kernel)
    }

    /// The lane kernel a strip's batch advances its QSTC-only sections with, from the next
    /// time the model is built ([`LaneKernel::Baseline`] until set; the exported
    /// fmi2Instantiate sets `aerodeck::fmi2::lane_kernel()`). The outputs do not depend on
    /// it, bit for bit.
    pub fn set_lane_kernel(&mut self, kernel: LaneKernel) {
        self.lane_kernel = kernel;
    }

    /// Threads the model advances on (a strip's `threads` as the batch applies it:
    /// fewer with under [`crate::batch::MIN_SECTIONS_PER_THREAD`] sections per thread);
    /// `None` before the model is built.
    pub fn threads(&self) -> Option<usize> {
        self.engine.as_ref().map(|e| e.model.threads())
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
        let cache = &mut self.outputs;
        let engine = self.engine.as_mut().expect("just ensured");
        engine
            .model
            .outputs_into(&self.model_inputs, right_hand_side, cache)?;
        cache.current = true;
        cache.right_hand_side = right_hand_side;
        Ok(())
    }

    fn model_time(&self) -> f64 {
        self.engine
            .as_ref()
            .map_or(self.start_time, |e| e.model.model_time())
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
        let internal = engine.model.internal_step(mean_speed);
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
        let engine = self.engine.as_mut().expect("checked above");
        let result = engine.model.advance(h, &self.model_inputs);
        match result {
            Ok(()) => {
                self.last_successful_time = self.model_time();
                Ok(())
            }
            Err(e) => {
                // a divergence is a Discard (the state kept at the last successful time);
                // any other failure of the step ends the instance
                self.state = if e.status() == Status::Discard {
                    State::STEP_FAILED
                } else {
                    State::TERMINATED
                };
                self.terminated = true;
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
            engine: self
                .engine
                .as_ref()
                .map(|e| (e.key.clone(), e.model.snapshot_of())),
            stop_time: self.stop_time,
        };
        self.validate(&saved)
            .map_err(|e| FmuError::FmuState(format!("the instance cannot be saved: {e}")))?;
        Ok(saved)
    }

    /// [`SavedState::validate_for`] this FMU: the state `s` would restore, or why not.
    pub fn validate(&self, s: &SavedState) -> Result<State, FmuError> {
        s.validate_for(self.fmu)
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
                engine.model.restore_from(snap)?;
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

/// The value of parameter `which` of the table `vars` (searched from the end, where a
/// strip's parameters follow its channels).
fn param_in<'a>(vars: &[Variable], params: &'a [Option<Value>], which: Param) -> &'a Value {
    let i = vars
        .iter()
        .rposition(|v| v.role == Role::Param(which))
        .expect("parameter in the table");
    params[i].as_ref().expect("every parameter has a value")
}

/// The `threads` parameter of the table `vars` (a strip's), 1 for a table without it.
fn threads_in(vars: &[Variable], params: &[Option<Value>]) -> usize {
    let Some(i) = vars
        .iter()
        .rposition(|v| v.role == Role::Param(Param::Threads))
    else {
        return 1;
    };
    match params[i] {
        Some(Value::Integer(n)) => n.max(1) as usize,
        ref other => unreachable!("threads is an Integer, found {other:?}"),
    }
}

fn real_param_in(vars: &[Variable], params: &[Option<Value>], which: Param) -> f64 {
    match param_in(vars, params, which) {
        Value::Real(x) => *x,
        other => unreachable!("{which:?} is Real, found {other:?}"),
    }
}
