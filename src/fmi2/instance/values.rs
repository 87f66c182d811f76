//! Get and set of an instance's variables: every value reference is resolved once to an
//! [`Access`] (its type and where its value lives), so a whole channel moves by copying.

use super::Instance;
use crate::fmi2::error::FmuError;
use crate::fmi2::resources::load_config;
use crate::fmi2::state_machine::{Function, State};
use crate::fmi2::variables::{
    config_value, input_slot as slot, Causality, Out, Param, Role, Type, Value, Variability,
    Variable,
};

/// Where the value of one variable lives.
#[derive(Debug, Clone, Copy)]
pub(super) enum Slot {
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
pub(super) struct Access {
    ty: Type,
    slot: Slot,
}

impl Access {
    /// The access of `v` in an FMU of `sections` sections.
    pub(super) fn of(v: &Variable, sections: usize) -> Self {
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

impl Instance {
    pub(super) fn variable(&self, vr: u32) -> Result<&'static Variable, FmuError> {
        self.vars
            .get(vr as usize)
            .ok_or(FmuError::UnknownValueReference(vr))
    }

    pub(super) fn typed(&self, vr: u32, requested: Type) -> Result<&'static Variable, FmuError> {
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
    pub(super) fn changed(&mut self) {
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
    pub(super) fn prepare_get(&mut self, vrs: &[u32], ty: Type) -> Result<(), FmuError> {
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
    pub(super) fn access_error(&self, vr: u32, ty: Type) -> FmuError {
        match self.typed(vr, ty) {
            Err(e) => e,
            Ok(v) => unreachable!("`{}` is a variable of type {ty:?}", v.name),
        }
    }

    /// The value of `vr` at `slot` after [`Self::prepare_get`].
    pub(super) fn value_at(&self, vr: u32, slot: Slot) -> Value {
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
    pub(super) fn finite(&self, vr: u32, x: f64) -> Result<f64, FmuError> {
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
    pub(super) fn settable(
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
        if let (Value::Integer(i), Causality::Parameter) = (value, v.causality) {
            v.range
                .check(*i as f64)
                .map_err(|rule| FmuError::OutOfRange {
                    name: v.name,
                    value: i.to_string(),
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
    pub(super) fn apply_checked(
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
    pub(super) fn use_config_file(&mut self, file: &str) -> Result<(), FmuError> {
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
}
