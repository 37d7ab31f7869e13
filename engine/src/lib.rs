//! A co-simulation engine for fixed communication steps.
//!
//! [`Simulator`] is what the engine drives: an FMI 2.0 co-simulation slave behind an importer,
//! or an in-memory model in a test. [`Master`] connects simulators' outputs to inputs of the
//! same type (Real, Integer, Boolean, String), drives Real inputs from functions of time
//! ([`External`]), records probes at communication points and hands each row to an
//! [`Observer`] (in memory: [`Results`]), and runs one of the three [`Algorithm`]s from a start
//! to a stop time, landing exactly on the stop or ending where a simulator asks to. It knows
//! nothing of FMI binaries or of what the simulators model.

#![forbid(unsafe_code)]

mod master;
pub mod simulator;

pub use master::{
    csv_line, steps_per_row, Algorithm, Component, Connection, EngineError, External, Failure,
    Interrupted, LogEntry, Master, Observer, ObserverError, Outcome, Probe, Results, Setup,
    Termination, MAX_PROPAGATION_PASSES,
};
pub use simulator::{CallError, Kind, LogLine, Severity, Simulator, StepOutcome, Value};

#[cfg(test)]
mod tests;
