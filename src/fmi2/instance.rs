//! One FMU instance in safe Rust: parameters, inputs, the model (an [`FmuModel`] behind
//! [`Engine`]), time, status, logging and FMU state snapshots. The `ffi` layer only converts
//! C arguments and calls these methods.

use super::engine::{element_inputs_of, wind_of, BuildKey, Engine, ModelInputs, OutputCache};
use super::error::{FmuError, LogFn, Status, LOG_CATEGORIES};
use super::resources::load_config;
use super::saved_state::{SavedState, STATE_FORMAT, STATE_VERSION};
use super::state_machine::{check, Function, State};
use super::variables::{
    config_value, input_slot as slot, Causality, Fmu, In, Out, Param, Role, Type, Value,
    Variability, Variable,
};
use crate::config::Config;
use std::path::PathBuf;

/// Most internal RK4 steps one fmi2DoStep takes (about 0.1 s of work at the section's
/// 0.6 µs per step, README Speed): a communication step needing more is refused with
/// fmi2Error, so every call returns in bounded time.
pub const MAX_INTERNAL_STEPS: f64 = 1e5;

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
        Engine::build(self.fmu, key, &cfg, max_step)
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

fn real_param_in(vars: &[Variable], params: &[Option<Value>], which: Param) -> f64 {
    match param_in(vars, params, which) {
        Value::Real(x) => *x,
        other => unreachable!("{which:?} is Real, found {other:?}"),
    }
}
