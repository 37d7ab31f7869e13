//! The imported FMI 2.0 slave as the engine's [`cosim::Simulator`].

use super::{ImportError, Slave, Status};
use cosim::{CallError, LogLine, Simulator, StepOutcome};

/// A step the FMU did not complete: its own end of the run, or a failure (out of line, where
/// steps complete).
#[cold]
#[inline(never)]
fn step_refused(slave: &mut Slave, e: ImportError) -> Result<StepOutcome, CallError> {
    match e {
        ImportError::Call {
            status: Status::Discard,
            ..
        } if slave.terminated().unwrap_or(false) => {
            let reached = slave.last_successful_time().map_err(detail)?;
            Ok(StepOutcome::Terminated { time: reached })
        }
        e => Err(detail(e)),
    }
}

/// What the engine reports is prefixed with the component's name, which is the instance's
/// name in every run the application assembles: the instance's own prefix is left out.
fn detail(e: ImportError) -> CallError {
    match e {
        ImportError::Call {
            function,
            status,
            messages,
            ..
        } => CallError::new(super::call_detail(function, status, &messages)),
        ImportError::Misbehaved { message, .. } => CallError::new(message),
        other => CallError::new(other.to_string()),
    }
}

impl Simulator for Slave {
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        Slave::setup_experiment(self, None, start, stop)
            .map(drop)
            .map_err(detail)
    }

    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        Slave::enter_initialization_mode(self)
            .map(drop)
            .map_err(detail)
    }

    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        Slave::exit_initialization_mode(self)
            .map(drop)
            .map_err(detail)
    }

    #[inline]
    fn get_real(&mut self, value_references: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        Slave::get_real(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    #[inline]
    fn set_real(&mut self, value_references: &[u32], values: &[f64]) -> Result<(), CallError> {
        Slave::set_real(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    fn get_integer(
        &mut self,
        value_references: &[u32],
        values: &mut [i32],
    ) -> Result<(), CallError> {
        Slave::get_integer(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    fn set_integer(&mut self, value_references: &[u32], values: &[i32]) -> Result<(), CallError> {
        Slave::set_integer(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    fn get_boolean(
        &mut self,
        value_references: &[u32],
        values: &mut [bool],
    ) -> Result<(), CallError> {
        Slave::get_boolean(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    fn set_boolean(&mut self, value_references: &[u32], values: &[bool]) -> Result<(), CallError> {
        Slave::set_boolean(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    fn get_string(&mut self, value_references: &[u32]) -> Result<Vec<String>, CallError> {
        Slave::get_string(self, value_references).map_err(detail)
    }

    fn set_string(&mut self, value_references: &[u32], values: &[String]) -> Result<(), CallError> {
        Slave::set_string(self, value_references, values)
            .map(drop)
            .map_err(detail)
    }

    /// fmi2Discard with fmi2Terminated set is the FMU ending the run at its last successful
    /// time (FMI 2.0, 4.2.3); any other Discard is a failed step.
    #[inline]
    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, CallError> {
        match Slave::do_step(self, time, step) {
            Ok(_) => Ok(StepOutcome::Completed),
            Err(e) => step_refused(self, e),
        }
    }

    fn terminate(&mut self) -> Result<(), CallError> {
        Slave::terminate(self).map(drop).map_err(detail)
    }

    #[inline]
    fn take_log(&mut self) -> Vec<LogLine> {
        let records = Slave::take_log(self);
        if records.is_empty() {
            // the usual case at a communication point: nothing to convert
            return Vec::new();
        }
        records
            .into_iter()
            .map(|r| LogLine {
                status: r.status,
                category: r.category,
                message: r.message,
            })
            .collect()
    }

    #[inline]
    fn has_log(&self) -> bool {
        Slave::has_log(self)
    }
}
