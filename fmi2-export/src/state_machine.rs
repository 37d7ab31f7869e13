//! The Co-Simulation calling sequence of FMI 2.0 (section 4.2.4, the table of which function
//! may be called in which state).
//!
//! `Instantiate` and the "start/end" column are handled where instances are created: a call
//! on an existing instance is never in that state. `StepInProgress` and `StepCanceled` are
//! listed for completeness: our DoStep is synchronous (canRunAsynchronuously="false"), so an
//! instance never rests in them.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
}

impl FmiState {
    pub const ALL: [FmiState; 9] = [
        FmiState::Instantiated,
        FmiState::InitializationMode,
        FmiState::StepComplete,
        FmiState::StepInProgress,
        FmiState::StepFailed,
        FmiState::StepCanceled,
        FmiState::Terminated,
        FmiState::Error,
        FmiState::Fatal,
    ];
}

/// Every function of the FMI 2.0 common and Co-Simulation interfaces that acts on an instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Call {
    SetDebugLogging,
    FreeInstance,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValues,
    SetValues,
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
}

impl Call {
    pub fn c_name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::FreeInstance => "fmi2FreeInstance",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetValues => "fmi2GetReal/Integer/Boolean/String",
            Call::SetValues => "fmi2SetReal/Integer/Boolean/String",
            Call::GetFmuState => "fmi2GetFMUstate",
            Call::SetFmuState => "fmi2SetFMUstate",
            Call::FreeFmuState => "fmi2FreeFMUstate",
            Call::SerializedFmuStateSize => "fmi2SerializedFMUstateSize",
            Call::SerializeFmuState => "fmi2SerializeFMUstate",
            Call::DeSerializeFmuState => "fmi2DeSerializeFMUstate",
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus/RealStatus/IntegerStatus/BooleanStatus/StringStatus",
        }
    }
}

/// Whether `call` is allowed in `state`. Setting values is further restricted per variable
/// (footnotes 1-3 of the table), see `crate::instance`.
pub fn allowed(call: Call, state: FmiState) -> bool {
    use FmiState as S;
    let after_init = matches!(
        state,
        S::InitializationMode
            | S::StepComplete
            | S::StepFailed
            | S::StepCanceled
            | S::Terminated
            | S::Error
    );
    let living = matches!(
        state,
        S::Instantiated
            | S::InitializationMode
            | S::StepComplete
            | S::StepFailed
            | S::StepCanceled
            | S::Terminated
            | S::Error
    );
    match call {
        Call::SetDebugLogging => living || state == S::StepInProgress,
        Call::FreeInstance | Call::Reset => living,
        Call::SetupExperiment | Call::EnterInitializationMode => state == S::Instantiated,
        Call::ExitInitializationMode => state == S::InitializationMode,
        Call::Terminate => matches!(state, S::StepComplete | S::StepFailed | S::StepCanceled),
        Call::GetValues | Call::GetDirectionalDerivative => after_init,
        Call::SetValues | Call::SetRealInputDerivatives => {
            matches!(
                state,
                S::Instantiated | S::InitializationMode | S::StepComplete
            )
        }
        Call::GetFmuState
        | Call::SetFmuState
        | Call::FreeFmuState
        | Call::SerializedFmuStateSize
        | Call::SerializeFmuState
        | Call::DeSerializeFmuState => living,
        Call::GetRealOutputDerivatives => {
            matches!(
                state,
                S::StepComplete | S::StepFailed | S::StepCanceled | S::Terminated | S::Error
            )
        }
        Call::DoStep => state == S::StepComplete,
        Call::CancelStep => state == S::StepInProgress,
        Call::GetStatus => matches!(
            state,
            S::StepComplete | S::StepInProgress | S::StepFailed | S::Terminated
        ),
    }
}

pub fn allowed_states(call: Call) -> Vec<FmiState> {
    FmiState::ALL
        .iter()
        .copied()
        .filter(|s| allowed(call, *s))
        .collect()
}
