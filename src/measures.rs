//! The performance measures of docs/model.md, from a run's recorded columns.

use cosim::Results;
use fmu_measures::measures::{over_run, Sample};
use serde::Serialize;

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

#[derive(Debug, Clone, PartialEq, Serialize)]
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

fn column(results: &Results, name: &str) -> Result<Vec<f64>, String> {
    results
        .column(name)
        .ok_or_else(|| format!("the run did not record {name}"))
}

impl Measures {
    /// From a run's recorded columns, by the running measures of the SuspensionMeasures FMU
    /// (fmu_measures::measures::over_run): one implementation for the FMU and the reports.
    pub fn of(results: &Results) -> Result<Measures, String> {
        let times = column(results, "time")?;
        let acceleration = column(results, BODY_ACCELERATION)?;
        let deflection = column(results, SUSPENSION_DEFLECTION)?;
        let tyre = column(results, TYRE_DEFLECTION)?;
        let load = column(results, TYRE_LOAD_RATIO)?;
        let travel = column(results, TRAVEL_RATIO)?;
        let force = column(results, ACTUATOR_FORCE)?;
        let position = column(results, BODY_POSITION)?;
        let current = results.column(VALVE_CURRENT);
        let estimate = results.column(ESTIMATE);
        let samples: Vec<Sample> = (0..times.len())
            .map(|k| Sample {
                body_acceleration: acceleration[k],
                body_position: position[k],
                suspension_deflection: deflection[k],
                tyre_deflection: tyre[k],
                actuator_force: force[k],
                valve_current: current.as_ref().map_or(0.0, |c| c[k]),
                estimate: estimate.as_ref().map_or(0.0, |e| e[k]),
                dynamic_tyre_load_ratio: load[k],
                travel_ratio: travel[k],
            })
            .collect();
        let m = over_run(&times, &samples);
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
            final_estimate: estimate.and_then(|e| e.last().copied()),
            body_position_min: m.body_position_min,
            body_position_max: m.body_position_max,
        })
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
