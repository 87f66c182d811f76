//! The FMI 2.0 co-simulation state machine as data: each function has a bit mask of the
//! states it may be called in, as the `MASK_fmi2…` defines of the Reference FMUs'
//! `fmi2Functions.c`; [`check`] is called by every entry point.

/// A state of the FMI 2.0 CS state machine (one bit each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct State(u16);

impl State {
    pub const START_AND_END: State = State(1 << 0);
    pub const INSTANTIATED: State = State(1 << 1);
    pub const INITIALIZATION_MODE: State = State(1 << 2);
    pub const STEP_COMPLETE: State = State(1 << 3);
    /// Only with an asynchronous fmi2DoStep (not offered: canRunAsynchronuously = false).
    pub const STEP_IN_PROGRESS: State = State(1 << 4);
    /// After fmi2DoStep returned fmi2Discard (the response diverged).
    pub const STEP_FAILED: State = State(1 << 5);
    /// Only after fmi2CancelStep of an asynchronous step (never reached here).
    pub const STEP_CANCELED: State = State(1 << 6);
    pub const TERMINATED: State = State(1 << 7);
    /// After a call returned fmi2Fatal (a panic inside the FMU): the instance may be
    /// inconsistent, so only fmi2FreeInstance is allowed.
    pub const FATAL: State = State(1 << 8);

    pub fn name(self) -> &'static str {
        match self {
            State::START_AND_END => "startAndEnd",
            State::INSTANTIATED => "instantiated",
            State::INITIALIZATION_MODE => "initializationMode",
            State::STEP_COMPLETE => "stepComplete",
            State::STEP_IN_PROGRESS => "stepInProgress",
            State::STEP_FAILED => "stepFailed",
            State::STEP_CANCELED => "stepCanceled",
            State::TERMINATED => "terminated",
            State::FATAL => "fatal",
            _ => "invalid",
        }
    }
}

/// The FMI functions that take an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValue,
    SetValue,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

const ANY: u16 = State::INSTANTIATED.0
    | State::INITIALIZATION_MODE.0
    | State::STEP_COMPLETE.0
    | State::STEP_IN_PROGRESS.0
    | State::STEP_FAILED.0
    | State::STEP_CANCELED.0
    | State::TERMINATED.0;
const FREE: u16 = ANY & !State::STEP_IN_PROGRESS.0;
const FREE_OR_FATAL: u16 = FREE | State::FATAL.0;
const AFTER_INIT: u16 = State::INITIALIZATION_MODE.0
    | State::STEP_COMPLETE.0
    | State::STEP_FAILED.0
    | State::STEP_CANCELED.0
    | State::TERMINATED.0;

impl Function {
    /// The states this function may be called in (FMI 2.0.4 §4.2.4 and the Reference FMUs).
    /// A match without a wildcard: a new function does not compile without its mask.
    const fn allowed_states(self) -> u16 {
        match self {
            Function::SetDebugLogging => ANY,
            Function::FreeInstance => FREE_OR_FATAL,
            Function::SetupExperiment => State::INSTANTIATED.0,
            Function::EnterInitializationMode => State::INSTANTIATED.0,
            Function::ExitInitializationMode => State::INITIALIZATION_MODE.0,
            Function::Terminate => State::STEP_COMPLETE.0 | State::STEP_FAILED.0,
            Function::Reset => FREE,
            Function::GetValue => AFTER_INIT,
            Function::SetValue => {
                State::INSTANTIATED.0 | State::INITIALIZATION_MODE.0 | State::STEP_COMPLETE.0
            }
            Function::FmuState => FREE,
            Function::GetDirectionalDerivative => AFTER_INIT,
            Function::SetRealInputDerivatives => {
                State::INSTANTIATED.0 | State::INITIALIZATION_MODE.0 | State::STEP_COMPLETE.0
            }
            Function::GetRealOutputDerivatives => {
                State::STEP_COMPLETE.0
                    | State::STEP_FAILED.0
                    | State::STEP_CANCELED.0
                    | State::TERMINATED.0
            }
            Function::DoStep => State::STEP_COMPLETE.0,
            Function::CancelStep => State::STEP_IN_PROGRESS.0,
            Function::GetStatus => {
                State::STEP_COMPLETE.0
                    | State::STEP_IN_PROGRESS.0
                    | State::STEP_FAILED.0
                    | State::TERMINATED.0
            }
        }
    }
}

/// Whether `function` may be called in `state`.
pub fn check(function: Function, state: State) -> Result<(), super::FmuError> {
    if function.allowed_states() & state.0 != 0 {
        Ok(())
    } else {
        Err(super::FmuError::IllegalCall {
            function,
            state: state.name(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lifecycle_order() {
        assert!(check(Function::DoStep, State::INSTANTIATED).is_err());
        assert!(check(Function::DoStep, State::STEP_COMPLETE).is_ok());
        assert!(check(Function::DoStep, State::STEP_FAILED).is_err());
        assert!(check(Function::GetValue, State::INSTANTIATED).is_err());
        assert!(check(Function::ExitInitializationMode, State::INSTANTIATED).is_err());
        assert!(check(Function::Terminate, State::STEP_FAILED).is_ok());
        assert!(check(Function::SetValue, State::TERMINATED).is_err());
        assert!(check(Function::CancelStep, State::STEP_COMPLETE).is_err());
        assert!(check(Function::FreeInstance, State::FATAL).is_ok());
        assert!(check(Function::Reset, State::FATAL).is_err());
        assert!(check(Function::GetValue, State::FATAL).is_err());
    }
}
