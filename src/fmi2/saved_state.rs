//! A saved FMU state (fmi2GetFMUstate, fmi2SerializeFMUstate): what it holds and its bytes.

use super::engine::{BuildKey, EngineSnapshot};
use super::error::FmuError;
use super::state_machine::State;
use super::variables::{input_slot, Fmu, In, Role, Type, Value};
use serde::{Deserialize, Serialize};

/// A saved FMU state (fmi2GetFMUstate); self-contained, so its JSON bytes
/// (fmi2SerializeFMUstate) restore in another process with the same FMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SavedState {
    pub(super) format: String,
    pub(super) version: u32,
    pub(super) guid: String,
    pub(super) state: String,
    pub(super) params: Vec<Option<Value>>,
    pub(super) explicit: Vec<bool>,
    pub(super) inputs: Vec<f64>,
    pub(super) start_time: f64,
    pub(super) last_successful_time: f64,
    pub(super) terminated: bool,
    pub(super) engine: Option<(BuildKey, EngineSnapshot)>,
    #[serde(default)]
    pub(super) stop_time: Option<f64>,
}

pub(super) const STATE_FORMAT: &str = "aerodeck-fmu-state";
pub(super) const STATE_VERSION: u32 = 1;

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

    /// Check every part of the state against `fmu` before any of it is applied: the GUID,
    /// the state name, the count and type of every value, the ranges of the variable table,
    /// finiteness, and that a model exists after initialisation. Returns the state.
    pub fn validate_for(&self, fmu: Fmu) -> Result<State, FmuError> {
        let s = self;
        let bad = |m: String| Err(FmuError::FmuState(m));
        if s.guid != fmu.guid() {
            return bad(format!(
                "the state belongs to FMU {}, not {}",
                s.guid,
                fmu.guid()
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
        let n = fmu.variables().len();
        if s.explicit.len() != n {
            return bad(format!(
                "the state has {} flags, the FMU {n} variables",
                s.explicit.len()
            ));
        }
        Self::validate_values(fmu, &s.params, &s.inputs)?;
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
                Self::validate_values(fmu, &key.params, &key.inputs)?;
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
                        let n = fmu.sections();
                        let counts = [x.steps.len(), x.outside_table.len()];
                        if x.states.len() % n != 0 || counts != [n; 2] {
                            return bad(format!(
                                "a strip snapshot of {} state values and {counts:?} counters \
                                 is not one of {n} sections",
                                x.states.len()
                            ));
                        }
                        if !fmu.is_strip() {
                            return bad(format!("a strip's snapshot, not {:?}'s", fmu));
                        }
                        let extra = [x.diverged.unwrap_or(0.0)];
                        (x.time, [&x.states[..], &extra].concat(), fmu)
                    }
                };
                if kind != fmu {
                    return bad(format!("a model snapshot of {kind:?}, not {:?}", fmu));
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
    fn validate_values(fmu: Fmu, params: &[Option<Value>], inputs: &[f64]) -> Result<(), FmuError> {
        let vars = fmu.variables();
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
                (Some(Value::Integer(i)), true) => {
                    v.ty == Type::Integer && v.range.check(*i as f64).is_ok()
                }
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
        let count = fmu.sections() * In::COUNT;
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
                used[input_slot(v, i)] = true;
                v.range
                    .check(inputs[input_slot(v, i)])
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
}
