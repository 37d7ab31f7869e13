//! What the engine needs of a simulator.

/// A simulator's refusal or failure of one call, in its own words; the engine adds which
/// component it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{detail}")]
pub struct CallError {
    pub detail: String,
}

impl CallError {
    pub fn new(detail: impl Into<String>) -> Self {
        CallError {
            detail: detail.into(),
        }
    }
}

/// The status a message was logged with (FMI 2.0's fmi2Status).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A value outside the standard's enumeration.
    Other(i32),
}

/// One message a simulator logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    pub status: Severity,
    pub category: String,
    pub message: String,
}

/// One co-simulation slave, in the calling sequence of FMI 2.0 co-simulation: set up, enter and
/// exit initialisation, then read outputs, set inputs and step, and terminate.
pub trait Simulator {
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError>;
    fn enter_initialization_mode(&mut self) -> Result<(), CallError>;
    fn exit_initialization_mode(&mut self) -> Result<(), CallError>;
    fn get_real(&mut self, value_references: &[u32], values: &mut [f64]) -> Result<(), CallError>;
    fn set_real(&mut self, value_references: &[u32], values: &[f64]) -> Result<(), CallError>;
    /// Advances from `time` by `step`.
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), CallError>;
    fn terminate(&mut self) -> Result<(), CallError>;
    /// What the simulator logged since the last call.
    fn take_log(&mut self) -> Vec<LogLine>;
}
