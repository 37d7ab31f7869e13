//! `SuspensionMeasures`: the FMU. The measures and the Wk filter are in [`measures`]; this
//! file maps the FMU's variables (generated from `modelDescription/SuspensionMeasures.xml`)
//! onto them.
//!
//! Sampling: a doStep from t_k takes the inputs held at t_k as the sample of t_k (none at the
//! start). The outputs feed through: they add the inputs in effect now as the sample of the
//! current time, so a master that sets the inputs at t_N before reading gets the measures
//! over t_1 .. t_N exactly.

pub mod measures;

mod generated {
    // Generated code is regular rather than idiomatic (empty structs, one-arm matches).
    #![allow(clippy::derivable_impls, clippy::match_single_binding)]
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}
pub use generated::*;

use fmi2_export::{Experiment, Model, ModelLog, Step, StepFailure};
use measures::{Accumulated, HeldStep, Sample, WkFilter, WK_ORDER};
use serde::{Deserialize, Serialize};

#[derive(Clone, Serialize, Deserialize)]
pub struct RunningMeasures {
    accumulated: Accumulated,
    /// Wk filter state at the current time.
    wk_state: [f64; WK_ORDER],
    /// No sample is taken at the start time.
    at_start: bool,
    /// The discretised filter for the latest step length; rebuilt after a restore.
    #[serde(skip)]
    held_step: Option<HeldStep>,
}

fn sample(inputs: &Inputs) -> Sample {
    Sample {
        body_acceleration: inputs.body_acceleration,
        body_position: inputs.body_position,
        suspension_deflection: inputs.suspension_deflection,
        tyre_deflection: inputs.tyre_deflection,
        actuator_force: inputs.actuator_force,
        valve_current: inputs.valve_current,
        estimate: inputs.adaptation_estimate,
        dynamic_tyre_load_ratio: inputs.tyre_dynamic_load_ratio,
        travel_ratio: inputs.suspension_travel_ratio,
    }
}

impl RunningMeasures {
    /// The measures including the inputs now in effect as the current sample (unless they
    /// cannot be measured, which the next step refuses).
    fn current(&self, vars: &Variables) -> Accumulated {
        if self.at_start || sample(&vars.inputs).unmeasurable().is_some() {
            return self.accumulated;
        }
        let weighted = WkFilter::new().output(&self.wk_state);
        self.accumulated.with(&sample(&vars.inputs), weighted)
    }
}

impl Model for RunningMeasures {
    generated::model_description_items!();

    fn new() -> Self {
        RunningMeasures {
            accumulated: Accumulated::default(),
            wk_state: [0.0; WK_ORDER],
            at_start: true,
            held_step: None,
        }
    }

    fn initialize(
        &mut self,
        vars: &mut Variables,
        _experiment: &Experiment,
        _log: &mut ModelLog,
    ) -> Result<(), String> {
        *self = Self::new();
        self.update_outputs(vars);
        Ok(())
    }

    fn update_outputs(&mut self, vars: &mut Variables) {
        let m = self.current(vars);
        let o = &mut vars.outputs;
        o.rms_body_acceleration = m.rms_body_acceleration();
        o.peak_body_acceleration = m.peak_body_acceleration;
        o.wk_rms_body_acceleration = m.wk_rms_body_acceleration();
        o.peak_suspension_deflection = m.peak_suspension_deflection;
        o.working_space_used = m.peak_travel_ratio;
        o.rms_tyre_deflection = m.rms_tyre_deflection();
        o.peak_dynamic_tyre_load_ratio = m.peak_tyre_load_ratio;
        o.rms_dynamic_tyre_load_ratio = m.rms_tyre_load_ratio();
        o.peak_actuator_force = m.peak_actuator_force;
        o.peak_valve_current = m.peak_valve_current;
        o.final_estimate = vars.inputs.adaptation_estimate;
        // no sample yet: the inputs now
        o.body_position_min = if m.samples == 0 {
            vars.inputs.body_position
        } else {
            m.body_position_min
        };
        o.body_position_max = if m.samples == 0 {
            vars.inputs.body_position
        } else {
            m.body_position_max
        };
        o.samples = i32::try_from(m.samples).unwrap_or(i32::MAX);
    }

    fn do_step(
        &mut self,
        vars: &mut Variables,
        step: &Step,
        _log: &mut ModelLog,
    ) -> Result<(), StepFailure> {
        if let Some((name, value)) = sample(&vars.inputs).unmeasurable() {
            return Err(StepFailure {
                message: format!(
                    "input {name} = {value:e} cannot be measured (beyond {:e}); the step is discarded",
                    measures::MEASURABLE
                ),
            });
        }
        let filter = WkFilter::new();
        let accumulated = self.current(vars);
        let held = match self.held_step.take() {
            Some(held) if held.h == step.size => held,
            _ => filter.discretise(step.size),
        };
        let next = held.advance(&self.wk_state, vars.inputs.body_acceleration);
        if next.iter().any(|x| !x.is_finite()) {
            self.held_step = Some(held);
            return Err(StepFailure {
                message: format!(
                    "the Wk filter state is not finite after a step of {} s (body acceleration {})",
                    step.size, vars.inputs.body_acceleration
                ),
            });
        }
        self.accumulated = accumulated;
        self.at_start = false;
        self.wk_state = next;
        self.held_step = Some(held);
        Ok(())
    }
}

#[cfg(feature = "fmi-exports")]
fmi2_export::export_fmi2_cosimulation!(RunningMeasures);
