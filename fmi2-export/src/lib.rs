//! The FMI 2.0 Co-Simulation slave layer, written once for all our FMUs.
//!
//! A model implements [`Model`]: it owns its states and equations and sees only plain Rust
//! types (its generated `Variables` struct, [`Experiment`], [`Step`], [`ModelLog`]). This
//! crate alone speaks the C ABI ([`entry`], instantiated per FMU by [`export_fmi2_cosimulation!`]),
//! enforces the calling sequence ([`state_machine`]), checks every argument, maps failures to
//! statuses and messages, catches panics, and keeps FMU states ([`fmu_state`]).
//!
//! No global mutable state: everything an instance needs lives in its own heap allocation, so
//! any number of instances can run side by side on any threads.
//!
//! Written by hand because the FMI 2.0 export side has no maintained crate: `fmi-export`
//! (rust-fmi) targets FMI 3.0 only.

pub mod entry;
/// The C types, from fmi2-sys (re-exported for the export macro).
pub use fmi2_sys as ffi;
pub mod fmu_state;
pub mod instance;
pub mod state_machine;

pub use fmi2_description::{Causality, Initial, ValueKind, Variability};
use serde::{de::DeserializeOwned, Serialize};

/// One row of the variable table generated from the modelDescription.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariableInfo {
    pub name: &'static str,
    pub value_reference: u32,
    pub kind: ValueKind,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// Get/set by value reference; generated from the modelDescription for each FMU.
/// `set_*` returns false for a value reference it does not know.
pub trait VariableStore {
    fn get_real(&self, vr: u32) -> Option<f64>;
    fn set_real(&mut self, vr: u32, value: f64) -> bool;
    fn get_integer(&self, vr: u32) -> Option<i32>;
    fn set_integer(&mut self, vr: u32, value: i32) -> bool;
    fn get_boolean(&self, vr: u32) -> Option<bool>;
    fn set_boolean(&mut self, vr: u32, value: bool) -> bool;
    fn get_string(&self, vr: u32) -> Option<&str>;
    fn set_string(&mut self, vr: u32, value: &str) -> bool;
}

/// What `fmi2SetupExperiment` said.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, serde::Deserialize)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
}

/// One communication step as the model sees it.
#[derive(Debug, Clone, Copy)]
pub struct Step<'a> {
    pub time: f64,
    pub size: f64,
    /// First time derivatives of inputs set by `fmi2SetRealInputDerivatives` for this step.
    pub input_derivatives: &'a InputDerivatives,
}

/// First derivatives of real inputs, by value reference; absent means zero.
#[derive(Debug, Clone, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct InputDerivatives {
    entries: Vec<(u32, f64)>,
}

impl InputDerivatives {
    #[inline]
    pub fn get(&self, vr: u32) -> f64 {
        self.entries
            .iter()
            .find(|(r, _)| *r == vr)
            .map(|(_, d)| *d)
            .unwrap_or(0.0)
    }

    pub fn set(&mut self, vr: u32, value: f64) {
        match self.entries.iter_mut().find(|(r, _)| *r == vr) {
            Some(entry) => entry.1 = value,
            None => self.entries.push((vr, value)),
        }
    }

    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

/// How serious a model message is. Errors are not logged by the model: it returns them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Severity {
    /// A physical event worth knowing (category `logEvents`).
    Event,
    /// The run goes on but the result deserves attention (category `logStatusWarning`);
    /// the FMI call then returns fmi2Warning.
    Warning,
}

/// Messages a model produces during a call; the FMI layer delivers them to the logger.
#[derive(Debug, Default)]
pub struct ModelLog {
    messages: Vec<(Severity, String)>,
}

impl ModelLog {
    pub fn event(&mut self, message: impl Into<String>) {
        self.messages.push((Severity::Event, message.into()));
    }

    pub fn warning(&mut self, message: impl Into<String>) {
        self.messages.push((Severity::Warning, message.into()));
    }

    pub fn is_empty(&self) -> bool {
        self.messages.is_empty()
    }

    pub fn has_warnings(&self) -> bool {
        self.messages.iter().any(|(s, _)| *s == Severity::Warning)
    }

    pub fn drain(&mut self) -> impl Iterator<Item = (Severity, String)> + '_ {
        self.messages.drain(..)
    }
}

/// A step the model could not complete (leaving its state as it was before the step); the
/// layer answers fmi2Discard.
#[derive(Debug, Clone, PartialEq)]
pub struct StepFailure {
    pub message: String,
}

/// What an FMU's physics provides. Nothing here is an FMI type.
pub trait Model: Clone + Send + Serialize + DeserializeOwned + 'static {
    /// The generated struct holding every variable of the modelDescription.
    type Variables: VariableStore + Clone + Default + Send + Serialize + DeserializeOwned + 'static;

    const MODEL_IDENTIFIER: &'static str;
    const GUID: &'static str;
    const VARIABLES: &'static [VariableInfo];
    const LOG_CATEGORIES: &'static [&'static str];
    const CAN_INTERPOLATE_INPUTS: bool;

    /// The model before initialisation.
    fn new() -> Self;

    /// Sets the initial state from the parameters and computes the outputs. Called for every
    /// read during initialisation mode and at fmi2ExitInitializationMode; an `Err` names the
    /// parameter (or combination) that cannot be simulated.
    fn initialize(
        &mut self,
        vars: &mut Self::Variables,
        experiment: &Experiment,
        log: &mut ModelLog,
    ) -> Result<(), String>;

    /// Recomputes the outputs from the current state and inputs. The layer calls it before
    /// outputs are read after inputs were set or the state advanced, once however many sets
    /// came before; `&mut self` lets a model keep what it computed for its next step.
    fn update_outputs(&mut self, vars: &mut Self::Variables);

    /// Advances from `step.time` to `step.time + step.size`. The outputs need not be
    /// updated: the layer calls [`Model::update_outputs`] before they are next read, and
    /// `do_step` reads only inputs and parameters.
    ///
    /// On `Err` the model and `vars` must be as they were before the call: the layer answers
    /// fmi2Discard and promises the state of the step's start, and keeps no copy of its own
    /// (a copy per step cost the master a tenth of its time).
    fn do_step(
        &mut self,
        vars: &mut Self::Variables,
        step: &Step,
        log: &mut ModelLog,
    ) -> Result<(), StepFailure>;
}

#[cfg(test)]
mod tests;
