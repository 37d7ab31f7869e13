//! `QuarterCarPlant`: the FMU. The equations are in [`plant`], the integrator in
//! [`integrator`]; this file maps the FMU's variables (generated from
//! `modelDescription/QuarterCarPlant.xml`) onto them.

pub mod integrator;
pub mod plant;

mod generated {
    // Generated code is regular rather than idiomatic (empty structs, one-arm matches).
    #![allow(clippy::derivable_impls, clippy::match_single_binding)]
    include!(concat!(env!("OUT_DIR"), "/model_description.rs"));
}
pub use generated::*;

use fmi2_export::{Experiment, Model, ModelLog, Step, StepFailure};
use integrator::{Sdirk3, SqrtDampedSystem, Tolerances};
use plant::{Drive, Jacobian, Physics, State, PRESSURE};
use serde::{Deserialize, Serialize};

/// Scales of the five integrated states (m, m, m/s, m/s, Pa): absolute tolerance is the
/// relative tolerance times these.
const NOMINAL: [f64; 5] = [0.01, 0.01, 0.1, 0.1, 1.0e6];

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct QuarterCar {
    state: State,
    spool: f64,
    integrator: Sdirk3,
    tolerances: Tolerances,
    in_bump_stop: bool,
    spool_at_stop: bool,
    pressure_at_supply: bool,
    wheel_airborne: bool,
}

/// The plant during one communication step, as the integrator sees it.
struct StepSystem {
    physics: Physics,
    drive: Drive,
    spool_start: f64,
}

impl StepSystem {
    fn spool_at(&self, t: f64) -> f64 {
        self.physics.spool_position(
            self.spool_start,
            self.drive.current,
            self.drive.current_rate,
            t - self.drive.t0,
        )
    }
}

/// The inputs at one time of a step: the spool position and the road elevation.
#[derive(Clone, Copy)]
struct InputsAt {
    spool: f64,
    road: f64,
}

impl SqrtDampedSystem for StepSystem {
    type AtTime = InputsAt;

    fn at(&self, t: f64) -> InputsAt {
        InputsAt {
            spool: self.spool_at(t),
            road: self.drive.road_at(t),
        }
    }

    fn rhs(&self, at: &InputsAt, x: &State) -> State {
        self.physics.derivatives(x, at.spool, at.road)
    }

    fn jacobian_smooth(&self, at: &InputsAt, x: &State) -> Jacobian {
        self.physics.jacobian_smooth(x, at.spool, at.road)
    }

    fn sqrt_direction(&self) -> State {
        self.physics.sqrt_damper_direction()
    }
}

impl QuarterCar {
    pub fn state(&self) -> (State, f64) {
        (self.state, self.spool)
    }

    pub fn statistics(&self) -> integrator::Statistics {
        self.integrator.statistics
    }

    /// Operating limits reached and left are events (status OK), logged once on entry and
    /// once on release: a stock master stops at any other status from fmi2DoStep, and none
    /// of these makes the result less trustworthy.
    fn report_limits(&mut self, physics: &Physics, time: f64, road: f64, log: &mut ModelLog) {
        let deflection = self.state[plant::BODY_POSITION] - self.state[plant::WHEEL_POSITION];
        let in_stop = deflection.abs() > physics.x_b;
        if in_stop != self.in_bump_stop {
            if in_stop {
                log.event(format!(
                    "t = {time:.6} s: suspension deflection {deflection:.4} m beyond the travel limit {} m, the bump stop is engaged",
                    physics.x_b
                ));
            } else {
                log.event(format!("t = {time:.6} s: bump stop released"));
            }
            self.in_bump_stop = in_stop;
        }
        let at_stop = physics.actuator_enabled && self.spool.abs() >= physics.x6_max;
        if at_stop != self.spool_at_stop {
            if at_stop {
                log.event(format!(
                    "t = {time:.6} s: spool at its hard stop {} m (the current asks for more than the valve can open)",
                    physics.x6_max
                ));
            } else {
                log.event(format!("t = {time:.6} s: spool left its hard stop"));
            }
            self.spool_at_stop = at_stop;
        }
        // The load pressure only approaches P_s (the valve's flow vanishes there), so "at the
        // supply" means within 1 %; leaving needs 2 %, so that the message does not chatter.
        let ratio = self.state[PRESSURE].abs() / physics.p_s;
        let at_supply = physics.actuator_enabled
            && if self.pressure_at_supply {
                ratio >= 0.98
            } else {
                ratio >= 0.99
            };
        if at_supply != self.pressure_at_supply {
            if at_supply {
                log.event(format!(
                    "t = {time:.6} s: load pressure {:.4e} Pa is within 1 % of the supply pressure {:.4e} Pa: the actuator force is at its limit",
                    self.state[PRESSURE], physics.p_s
                ));
            } else {
                log.event(format!(
                    "t = {time:.6} s: load pressure back below 98 % of the supply pressure"
                ));
            }
            self.pressure_at_supply = at_supply;
        }
        let airborne = physics.wheel_airborne(self.state[plant::WHEEL_POSITION], road);
        if airborne != self.wheel_airborne {
            if airborne {
                log.event(format!(
                    "t = {time:.6} s: tyre lift-off: the wheel is {:.4} m above the lift-off point, the tyre carries no load",
                    self.state[plant::WHEEL_POSITION] - road - physics.static_tyre_load() / physics.k_t
                ));
            } else {
                log.event(format!(
                    "t = {time:.6} s: tyre touch-down: the wheel is back on the road"
                ));
            }
            self.wheel_airborne = airborne;
        }
    }
}

/// The relative tolerance the integrator uses, and where it came from. A master's tolerance
/// from fmi2SetupExperiment is taken when it is tighter than `integrator_tolerance`: stock
/// masters always pass one (OMSimulator 1e-4 by default), and a master's default must not make
/// the plant coarser than what the user set on the FMU. Below the parameter's own lower bound
/// the integrator cannot meet it, so it is raised to that bound.
pub fn effective_tolerance(parameter: f64, experiment: Option<f64>) -> (f64, String) {
    let floor = QuarterCar::VARIABLES
        .iter()
        .find(|v| v.value_reference == vr::INTEGRATOR_TOLERANCE)
        .and_then(|v| v.min)
        .unwrap_or(parameter);
    match experiment {
        Some(t) if t < parameter && t < floor => (
            floor,
            format!("fmi2SetupExperiment asked for {t:e}, below the integrator's floor {floor:e}"),
        ),
        Some(t) if t < parameter => (
            t,
            format!("from fmi2SetupExperiment, tighter than integrator_tolerance = {parameter:e}"),
        ),
        Some(t) => (
            parameter,
            format!("integrator_tolerance; the looser {t:e} from fmi2SetupExperiment is not used"),
        ),
        None => (parameter, "integrator_tolerance".into()),
    }
}

impl Model for QuarterCar {
    generated::model_description_items!();

    fn new() -> Self {
        QuarterCar {
            state: State::zeros(),
            spool: 0.0,
            integrator: Sdirk3::new(1e-4),
            tolerances: Tolerances {
                relative: 1e-6,
                absolute: State::from(NOMINAL) * 1e-6,
            },
            in_bump_stop: false,
            spool_at_stop: false,
            pressure_at_supply: false,
            wheel_airborne: false,
        }
    }

    fn initialize(
        &mut self,
        vars: &mut Variables,
        experiment: &Experiment,
        log: &mut ModelLog,
    ) -> Result<(), String> {
        let p = &vars.parameters;
        if p.initial_spool_position.abs() > p.spool_limit {
            return Err(format!(
                "initial_spool_position {} m is beyond spool_limit {} m",
                p.initial_spool_position, p.spool_limit
            ));
        }
        let (pressure, spool) = if p.actuator_enabled {
            (p.initial_pressure, p.initial_spool_position)
        } else {
            (0.0, 0.0)
        };
        self.state = State::new(
            p.initial_body_position,
            p.initial_wheel_position,
            p.initial_body_velocity,
            p.initial_wheel_velocity,
            pressure,
        );
        self.spool = spool;
        let (relative, source) = effective_tolerance(p.integrator_tolerance, experiment.tolerance);
        self.tolerances = Tolerances {
            relative,
            absolute: State::from(NOMINAL) * relative,
        };
        self.integrator = Sdirk3::new(1e-4);
        log.event(format!(
            "integrator: SDIRK3 (L-stable, order 3) with error control, relative tolerance {relative:e} ({source})"
        ));
        let physics = Physics::new(&vars.parameters);
        self.in_bump_stop = false;
        self.spool_at_stop = false;
        self.pressure_at_supply = false;
        self.wheel_airborne = false;
        self.report_limits(
            &physics,
            experiment.start_time,
            vars.inputs.road_elevation,
            log,
        );
        self.update_outputs(vars);
        Ok(())
    }

    fn update_outputs(&mut self, vars: &mut Variables) {
        let physics = Physics::new(&vars.parameters);
        let x = &self.state;
        let o = &mut vars.outputs;
        o.body_position = x[plant::BODY_POSITION];
        o.wheel_position = x[plant::WHEEL_POSITION];
        o.body_velocity = x[plant::BODY_VELOCITY];
        o.wheel_velocity = x[plant::WHEEL_VELOCITY];
        o.body_acceleration = physics.body_acceleration(x);
        o.actuator_pressure = x[PRESSURE];
        o.actuator_force = physics.actuator_force(x[PRESSURE]);
        o.valve_position = self.spool;
        o.suspension_deflection = x[plant::BODY_POSITION] - x[plant::WHEEL_POSITION];
        o.tyre_deflection = x[plant::WHEEL_POSITION] - vars.inputs.road_elevation;
        o.tyre_dynamic_load_ratio =
            physics.dynamic_tyre_load_ratio(x[plant::WHEEL_POSITION], vars.inputs.road_elevation);
        o.suspension_travel_ratio = o.suspension_deflection / physics.x_b;
    }

    fn do_step(
        &mut self,
        vars: &mut Variables,
        step: &Step,
        log: &mut ModelLog,
    ) -> Result<(), StepFailure> {
        let physics = Physics::new(&vars.parameters);
        let system = StepSystem {
            physics,
            drive: Drive {
                t0: step.time,
                road: vars.inputs.road_elevation,
                road_rate: step.input_derivatives.get(vr::ROAD_ELEVATION),
                current: vars.inputs.valve_current,
                current_rate: step.input_derivatives.get(vr::VALVE_CURRENT),
            },
            spool_start: self.spool,
        };
        let end = step.time + step.size;
        // on a copy of the integrator (its step size and Newton matrix), so that a failed
        // step changes nothing
        let mut integrator = self.integrator.clone();
        self.state = integrator
            .integrate(&system, step.time, &self.state, end, &self.tolerances)
            .map_err(|message| StepFailure { message })?;
        self.integrator = integrator;
        self.spool = system.spool_at(end);
        self.report_limits(&physics, end, system.drive.road_at(end), log);
        Ok(())
    }
}

#[cfg(feature = "fmi-exports")]
fmi2_export::export_fmi2_cosimulation!(QuarterCar);
