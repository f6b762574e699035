//! The FMI 2.0 Co-Simulation state machine (FMI 2.0.4, section 4.2.4): the states and ONE table
//! of the states in which each function may be called, checked in one place
//! ([`check`]).
//!
//! Our calls are synchronous, so `StepInProgress` and `StepCanceled` are never entered; they are
//! kept so the table reads like the standard's.

use crate::status::{error, FmiError, FmiResult, Status};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepInProgress = 1 << 3,
    StepFailed = 1 << 4,
    StepCanceled = 1 << 5,
    Terminated = 1 << 6,
    Error = 1 << 7,
    Fatal = 1 << 8,
}

impl State {
    pub const ALL: [State; 9] = [
        State::Instantiated,
        State::InitializationMode,
        State::StepComplete,
        State::StepInProgress,
        State::StepFailed,
        State::StepCanceled,
        State::Terminated,
        State::Error,
        State::Fatal,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "Instantiated",
            State::InitializationMode => "InitializationMode",
            State::StepComplete => "StepComplete",
            State::StepInProgress => "StepInProgress",
            State::StepFailed => "StepFailed",
            State::StepCanceled => "StepCanceled",
            State::Terminated => "Terminated",
            State::Error => "Error",
            State::Fatal => "Fatal",
        }
    }

    pub fn from_code(c: u32) -> Option<State> {
        State::ALL.into_iter().find(|s| *s as u32 == c)
    }
}

/// Declares [`Call`] and [`Call::ALL`] from one list.
macro_rules! calls {
    ($($name:ident),* $(,)?) => {
        /// Every exported function that takes an instance.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Call {
            $($name,)*
        }

        impl Call {
            /// Every call, in declaration order.
            pub const ALL: &'static [Call] = &[$(Call::$name,)*];
        }
    };
}

calls! {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetReal,
    GetInteger,
    GetBoolean,
    GetString,
    SetReal,
    SetInteger,
    SetBoolean,
    SetString,
    GetFmuState,
    SetFmuState,
    FreeFmuState,
    SerializedFmuStateSize,
    SerializeFmuState,
    DeSerializeFmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    GetRealStatus,
    GetIntegerStatus,
    GetBooleanStatus,
    GetStringStatus,
}

const I: u32 = State::Instantiated as u32;
const IM: u32 = State::InitializationMode as u32;
const SC: u32 = State::StepComplete as u32;
const SP: u32 = State::StepInProgress as u32;
const SF: u32 = State::StepFailed as u32;
const SX: u32 = State::StepCanceled as u32;
const T: u32 = State::Terminated as u32;
const E: u32 = State::Error as u32;

/// Free, reset and FMU-state functions: every state but Fatal (and StepInProgress).
const ANY_SETTLED: u32 = I | IM | SC | SF | SX | T | E;
/// Getters: once initialization has started.
const READABLE: u32 = IM | SC | SF | SX | T | E;
/// Setters: before and during initialization, and between steps.
const WRITABLE: u32 = I | IM | SC;
const STATUS: u32 = SC | SP | SF | T;

/// The table: (call, C name, allowed states).
pub const TABLE: &[(Call, &str, u32)] = &[
    (
        Call::SetDebugLogging,
        "fmi2SetDebugLogging",
        ANY_SETTLED | SP,
    ),
    (Call::FreeInstance, "fmi2FreeInstance", ANY_SETTLED),
    (Call::SetupExperiment, "fmi2SetupExperiment", I),
    (
        Call::EnterInitializationMode,
        "fmi2EnterInitializationMode",
        I,
    ),
    (
        Call::ExitInitializationMode,
        "fmi2ExitInitializationMode",
        IM,
    ),
    (Call::Terminate, "fmi2Terminate", SC | SF),
    (Call::Reset, "fmi2Reset", ANY_SETTLED),
    (Call::GetReal, "fmi2GetReal", READABLE),
    (Call::GetInteger, "fmi2GetInteger", READABLE),
    (Call::GetBoolean, "fmi2GetBoolean", READABLE),
    (Call::GetString, "fmi2GetString", READABLE),
    (Call::SetReal, "fmi2SetReal", WRITABLE),
    (Call::SetInteger, "fmi2SetInteger", WRITABLE),
    (Call::SetBoolean, "fmi2SetBoolean", WRITABLE),
    (Call::SetString, "fmi2SetString", WRITABLE),
    (Call::GetFmuState, "fmi2GetFMUstate", ANY_SETTLED),
    (Call::SetFmuState, "fmi2SetFMUstate", ANY_SETTLED),
    (Call::FreeFmuState, "fmi2FreeFMUstate", ANY_SETTLED),
    (
        Call::SerializedFmuStateSize,
        "fmi2SerializedFMUstateSize",
        ANY_SETTLED,
    ),
    (
        Call::SerializeFmuState,
        "fmi2SerializeFMUstate",
        ANY_SETTLED,
    ),
    (
        Call::DeSerializeFmuState,
        "fmi2DeSerializeFMUstate",
        ANY_SETTLED,
    ),
    (
        Call::GetDirectionalDerivative,
        "fmi2GetDirectionalDerivative",
        READABLE,
    ),
    (
        Call::SetRealInputDerivatives,
        "fmi2SetRealInputDerivatives",
        WRITABLE,
    ),
    (
        Call::GetRealOutputDerivatives,
        "fmi2GetRealOutputDerivatives",
        SC | SF | SX | T | E,
    ),
    (Call::DoStep, "fmi2DoStep", SC),
    (Call::CancelStep, "fmi2CancelStep", SP),
    (Call::GetStatus, "fmi2GetStatus", STATUS),
    (Call::GetRealStatus, "fmi2GetRealStatus", STATUS),
    (Call::GetIntegerStatus, "fmi2GetIntegerStatus", STATUS),
    (Call::GetBooleanStatus, "fmi2GetBooleanStatus", STATUS),
    (Call::GetStringStatus, "fmi2GetStringStatus", STATUS),
];

impl Call {
    fn entry(self) -> &'static (Call, &'static str, u32) {
        // The table holds every Call (checked by a test); the fallback is unreachable.
        TABLE.iter().find(|e| e.0 == self).unwrap_or(&TABLE[0])
    }

    pub fn name(self) -> &'static str {
        self.entry().1
    }

    pub fn allowed_in(self, s: State) -> bool {
        self.entry().2 & s as u32 != 0
    }

    /// "StepComplete, StepFailed": for error messages.
    pub fn allowed_states(self) -> String {
        let mask = self.entry().2;
        let v: Vec<&str> = State::ALL
            .iter()
            .filter(|s| mask & **s as u32 != 0)
            .map(|s| s.name())
            .collect();
        v.join(", ")
    }
}

/// The state-machine check of a call in a state, in one place. In the Fatal state only
/// fmi2FreeInstance is possible (and returns fmi2Fatal otherwise).
pub fn check(state: State, call: Call) -> FmiResult<()> {
    if state == State::Fatal {
        if call == Call::FreeInstance {
            return Ok(());
        }
        return Err(FmiError {
            status: Status::Fatal,
            message: "the instance is in the Fatal state after an internal error; only fmi2FreeInstance is possible".into(),
        });
    }
    if call.allowed_in(state) {
        Ok(())
    } else {
        Err(error(format!(
            "not allowed in state {} (allowed in: {})",
            state.name(),
            call.allowed_states()
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_complete_and_unique() {
        for (i, a) in TABLE.iter().enumerate() {
            for b in &TABLE[i + 1..] {
                assert_ne!(a.0, b.0);
                assert_ne!(a.1, b.1);
            }
        }
        assert_eq!(TABLE.len(), 31);
        assert!(Call::DoStep.allowed_in(State::StepComplete));
        assert!(!Call::DoStep.allowed_in(State::StepFailed));
        assert!(!Call::SetReal.allowed_in(State::Terminated));
        assert!(!Call::GetReal.allowed_in(State::Instantiated));
        assert_eq!(Call::Terminate.allowed_states(), "StepComplete, StepFailed");
    }

    #[test]
    fn every_call_is_in_the_table() {
        let all = Call::ALL.iter().copied();
        for c in all {
            assert!(TABLE.iter().any(|e| e.0 == c), "{c:?}");
        }
        for s in State::ALL {
            assert_eq!(State::from_code(s as u32), Some(s));
        }
    }

    #[test]
    fn check_follows_the_table_and_fatal_allows_only_free() {
        assert!(check(State::StepComplete, Call::DoStep).is_ok());
        let e = check(State::Instantiated, Call::DoStep).unwrap_err();
        assert_eq!(e.status, Status::Error);
        assert!(
            e.message.contains("allowed in: StepComplete"),
            "{}",
            e.message
        );
        assert_eq!(
            check(State::Fatal, Call::GetReal).unwrap_err().status,
            Status::Fatal
        );
        assert!(check(State::Fatal, Call::FreeInstance).is_ok());
        assert!(check(State::Terminated, Call::FreeInstance).is_ok());
    }
}
