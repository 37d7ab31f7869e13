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

/// The four FMI 2.0 value types (an Enumeration travels as an Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
    String,
}

/// One value of one of the four types.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn kind(&self) -> Kind {
        match self {
            Value::Real(_) => Kind::Real,
            Value::Integer(_) => Kind::Integer,
            Value::Boolean(_) => Kind::Boolean,
            Value::String(_) => Kind::String,
        }
    }

    /// The value as a number: Integers exactly, Booleans as 1 and 0; a String is none.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Real(x) => Some(*x),
            Value::Integer(i) => Some(f64::from(*i)),
            Value::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
            Value::String(_) => None,
        }
    }
}

impl std::fmt::Display for Value {
    /// As a CSV cell: Reals in their shortest exact form, Booleans as 1 and 0, Strings quoted.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{}", u8::from(*b)),
            Value::String(s) => write!(f, "\"{}\"", s.replace('"', "\"\"")),
        }
    }
}

fn unsupported(kind: &str) -> CallError {
    CallError::new(format!("this simulator has no {kind} variables"))
}

/// How a step ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The whole step was taken.
    Completed,
    /// The simulator ended the run (FMI 2.0: fmi2DoStep answered fmi2Discard and
    /// fmi2GetBooleanStatus(fmi2Terminated) is true) after reaching `time`.
    Terminated { time: f64 },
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
    Invalid(i32),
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
    fn get_integer(
        &mut self,
        _value_references: &[u32],
        _values: &mut [i32],
    ) -> Result<(), CallError> {
        Err(unsupported("Integer"))
    }
    fn set_integer(&mut self, _value_references: &[u32], _values: &[i32]) -> Result<(), CallError> {
        Err(unsupported("Integer"))
    }
    fn get_boolean(
        &mut self,
        _value_references: &[u32],
        _values: &mut [bool],
    ) -> Result<(), CallError> {
        Err(unsupported("Boolean"))
    }
    fn set_boolean(
        &mut self,
        _value_references: &[u32],
        _values: &[bool],
    ) -> Result<(), CallError> {
        Err(unsupported("Boolean"))
    }
    fn get_string(&mut self, _value_references: &[u32]) -> Result<Vec<String>, CallError> {
        Err(unsupported("String"))
    }
    fn set_string(
        &mut self,
        _value_references: &[u32],
        _values: &[String],
    ) -> Result<(), CallError> {
        Err(unsupported("String"))
    }
    /// Advances from `time` by `step`, or ends the run early at its own request.
    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, CallError>;
    fn terminate(&mut self) -> Result<(), CallError>;
    /// What the simulator logged since the last call.
    fn take_log(&mut self) -> Vec<LogLine>;
    /// Whether [`Simulator::take_log`] may have something to return. A master asks at every
    /// communication point, where there is almost never anything: an implementation that can
    /// tell cheaply answers without taking the log.
    fn has_log(&self) -> bool {
        true
    }
}
