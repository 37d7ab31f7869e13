//! The performance measures of docs/model.md, from a run's recorded columns.

use crate::error::Error;
use cosim::{Results, Value};
use fmu_measures::measures::{Running, Sample};
use serde::{Deserialize, Serialize};

const BODY_ACCELERATION: &str = "plant:body.acceleration";
const SUSPENSION_DEFLECTION: &str = "plant:suspension.deflection";
const TYRE_DEFLECTION: &str = "plant:tyre.deflection";
const TYRE_LOAD_RATIO: &str = "plant:tyre.dynamic_load_ratio";
const ACTUATOR_FORCE: &str = "plant:actuator.force";
const BODY_POSITION: &str = "plant:body.position";
const TRAVEL_RATIO: &str = "plant:suspension.travel_ratio";
const VALVE_CURRENT: &str = "controller:valve.current";
const ESTIMATE: &str = "controller:adaptation.estimate";

/// The recorded columns the measures are computed from (the controller's only in an active
/// run); every scenario run records them.
pub const INPUTS: &[&str] = &[
    BODY_ACCELERATION,
    SUSPENSION_DEFLECTION,
    TYRE_DEFLECTION,
    TYRE_LOAD_RATIO,
    ACTUATOR_FORCE,
    BODY_POSITION,
    TRAVEL_RATIO,
    VALVE_CURRENT,
    ESTIMATE,
];

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measures {
    /// [m/s^2]
    pub rms_body_acceleration: f64,
    pub peak_body_acceleration: f64,
    /// ISO 2631-1 Wk-weighted RMS [m/s^2]
    pub wk_rms_body_acceleration: f64,
    /// peak |x1 - x2| [m]
    pub peak_suspension_deflection: f64,
    /// peak |d| / x_b
    pub working_space_used: f64,
    /// [m]
    pub rms_tyre_deflection: f64,
    /// K_t |x2 - r| / ((M_s + M_u) g)
    pub peak_dynamic_tyre_load_ratio: f64,
    pub rms_dynamic_tyre_load_ratio: f64,
    /// peak A |x5| [N]
    pub peak_actuator_force: f64,
    /// [mA]
    pub peak_valve_current: f64,
    /// theta_hat at the end, when a controller ran
    pub final_estimate: Option<f64>,
    pub body_position_min: f64,
    pub body_position_max: f64,
}

/// The measures taken row by row as a run makes them ([`cosim::Observer::row`]'s rows), so
/// that a streamed run keeps no column in memory; [`Measures::of`] feeds a kept run through it.
pub struct RunningMeasures {
    /// Column of time and of each required input; the controller's two, when recorded.
    required: Option<[usize; 8]>,
    optional: [Option<usize>; 2],
    missing: Option<String>,
    running: Running,
    final_estimate: Option<f64>,
}

impl RunningMeasures {
    /// For rows of these columns; a required input missing is reported by [`Self::measures`].
    pub fn new(columns: &[String]) -> RunningMeasures {
        let find = |name: &str| columns.iter().position(|c| c == name);
        let names = [
            "time",
            BODY_ACCELERATION,
            SUSPENSION_DEFLECTION,
            TYRE_DEFLECTION,
            TYRE_LOAD_RATIO,
            TRAVEL_RATIO,
            ACTUATOR_FORCE,
            BODY_POSITION,
        ];
        let mut required = [0; 8];
        let mut missing = None;
        for (slot, name) in required.iter_mut().zip(names) {
            match find(name) {
                Some(i) => *slot = i,
                None => {
                    missing.get_or_insert_with(|| format!("the run did not record {name}"));
                }
            }
        }
        RunningMeasures {
            required: missing.is_none().then_some(required),
            optional: [find(VALVE_CURRENT), find(ESTIMATE)],
            missing,
            running: Running::new(),
            final_estimate: None,
        }
    }

    /// One row, a value per column.
    pub fn push(&mut self, row: &[Value]) {
        let Some(ix) = self.required else { return };
        let at = |i: usize| row.get(i).and_then(Value::as_f64).unwrap_or(f64::NAN);
        let optional = |i: Option<usize>| i.map(at);
        let estimate = optional(self.optional[1]);
        let sample = Sample {
            body_acceleration: at(ix[1]),
            suspension_deflection: at(ix[2]),
            tyre_deflection: at(ix[3]),
            dynamic_tyre_load_ratio: at(ix[4]),
            travel_ratio: at(ix[5]),
            actuator_force: at(ix[6]),
            body_position: at(ix[7]),
            valve_current: optional(self.optional[0]).unwrap_or(0.0),
            estimate: estimate.unwrap_or(0.0),
        };
        self.running.push(at(ix[0]), &sample);
        self.final_estimate = estimate;
    }

    pub fn measures(&self) -> Result<Measures, Error> {
        if let Some(missing) = &self.missing {
            return Err(Error::Simulation(missing.clone()));
        }
        let m = &self.running.accumulated;
        Ok(Measures {
            rms_body_acceleration: m.rms_body_acceleration(),
            peak_body_acceleration: m.peak_body_acceleration,
            wk_rms_body_acceleration: m.wk_rms_body_acceleration(),
            peak_suspension_deflection: m.peak_suspension_deflection,
            working_space_used: m.peak_travel_ratio,
            rms_tyre_deflection: m.rms_tyre_deflection(),
            peak_dynamic_tyre_load_ratio: m.peak_tyre_load_ratio,
            rms_dynamic_tyre_load_ratio: m.rms_tyre_load_ratio(),
            peak_actuator_force: m.peak_actuator_force,
            peak_valve_current: m.peak_valve_current,
            final_estimate: self.final_estimate,
            body_position_min: m.body_position_min,
            body_position_max: m.body_position_max,
        })
    }
}

/// As an observer the measures take a streamed run's rows themselves; nothing is kept.
impl cosim::Observer for RunningMeasures {
    fn columns(&mut self, names: &[String]) -> Result<(), cosim::ObserverError> {
        *self = RunningMeasures::new(names);
        Ok(())
    }

    fn row(&mut self, values: &[Value]) -> Result<(), cosim::ObserverError> {
        self.push(values);
        Ok(())
    }

    fn log(&mut self, _: cosim::LogEntry) {}
}

impl Measures {
    /// From a run's recorded rows, by the running measures of the SuspensionMeasures FMU
    /// (fmu_measures::measures::Running): one implementation for the FMU and the reports.
    pub fn of(results: &Results) -> Result<Measures, Error> {
        let mut running = RunningMeasures::new(&results.columns);
        for row in &results.rows {
            running.push(row);
        }
        running.measures()
    }

    /// (label, unit, value) rows for the report table.
    pub fn rows(&self) -> Vec<(&'static str, &'static str, Option<f64>)> {
        vec![
            (
                "RMS body acceleration",
                "m/s2",
                Some(self.rms_body_acceleration),
            ),
            (
                "Wk-weighted RMS body acceleration",
                "m/s2",
                Some(self.wk_rms_body_acceleration),
            ),
            (
                "peak body acceleration",
                "m/s2",
                Some(self.peak_body_acceleration),
            ),
            ("body displacement min", "m", Some(self.body_position_min)),
            ("body displacement max", "m", Some(self.body_position_max)),
            (
                "peak suspension deflection",
                "m",
                Some(self.peak_suspension_deflection),
            ),
            (
                "working space used (peak |d| / x_b)",
                "-",
                Some(self.working_space_used),
            ),
            ("RMS tyre deflection", "m", Some(self.rms_tyre_deflection)),
            (
                "peak dynamic tyre load ratio",
                "-",
                Some(self.peak_dynamic_tyre_load_ratio),
            ),
            (
                "RMS dynamic tyre load ratio",
                "-",
                Some(self.rms_dynamic_tyre_load_ratio),
            ),
            ("peak actuator force", "N", Some(self.peak_actuator_force)),
            ("peak valve current", "mA", Some(self.peak_valve_current)),
            ("final theta_hat", "-", self.final_estimate),
        ]
    }
}
