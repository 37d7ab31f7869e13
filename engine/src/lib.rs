//! A co-simulation engine for fixed communication steps.
//!
//! [`Simulator`] is what the engine drives: an FMI 2.0 co-simulation slave behind an importer,
//! or an in-memory model in a test. [`Master`] connects simulators' Real outputs to Real
//! inputs, drives inputs from functions of time ([`External`]), records probes at every
//! communication point ([`Results`]), and runs one of the [`Algorithm`]s from a start to a stop
//! time, landing exactly on the stop. It knows nothing of FMI binaries or of what the
//! simulators model.

#![forbid(unsafe_code)]

mod master;
pub mod simulator;

pub use master::{
    Algorithm, Component, Connection, EngineError, External, Failure, LogEntry, Master, Probe,
    Results, Setup, MAX_PROPAGATION_PASSES,
};
pub use simulator::{CallError, Kind, LogLine, Severity, Simulator, Value};

#[cfg(test)]
mod tests;
