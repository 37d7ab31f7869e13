//! Work-precision of the plant's integrator over every tolerance the FMU offers
//! (`integrator_tolerance`, 1e-2 .. 1e-10), on three 10 s runs at 1 ms communication steps,
//! the model called in-process (no FMI boundary, so the time is the integrator's):
//! - passive paper-bump;
//! - active open loop, u = 5 sin(2 pi 1.5 t) mA (the accuracy tests' case);
//! - closed loop on paper-bump with the default (comfort) controller (the README's run).
//!
//! Error: against the same model at rtol 1e-12, below the offered range (the independent
//! scipy comparison of the method is in tests/python/test_plant_fmpy.py). Wall time: best of
//! three. Prints a table and writes docs/integrator/work-precision.png.
//!
//! Run: cargo bench --bench work_precision

use active_suspension::report::{plot_work_precision, WorkPrecision};
use active_suspension::road::RoadSpec;
use fmi2_export::{Experiment, InputDerivatives, Model, ModelLog, Step};
use plotters::style::RGBColor;
use std::time::Instant;

const TOLERANCES: [f64; 9] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
const REFERENCE_TOLERANCE: f64 = 1e-12;
const DEFAULT_TOLERANCE: f64 = 1e-6;
const STEP: f64 = 1e-3;
const STEPS: usize = 10_000;

#[derive(Clone, Copy, PartialEq)]
enum Case {
    PassiveBump,
    OpenLoop,
    ClosedLoop,
}

impl Case {
    fn label(self) -> &'static str {
        match self {
            Case::PassiveBump => "passive paper-bump",
            Case::OpenLoop => "active open loop, 5 sin(2 pi 1.5 t) mA",
            Case::ClosedLoop => "closed loop paper-bump, comfort controller",
        }
    }
}

struct Run {
    body_position: Vec<f64>,
    body_acceleration: Vec<f64>,
    seconds: f64,
    steps: u64,
}

fn simulate(case: Case, tolerance: f64) -> Run {
    let road = RoadSpec::PaperBump { a0: 0.02, b0: 0.3 }.build();
    let mut log = ModelLog::default();
    let experiment = Experiment::default();
    let mut pv = fmu_plant::Variables::default();
    pv.parameters.actuator_enabled = case != Case::PassiveBump;
    pv.parameters.integrator_tolerance = tolerance;
    let mut plant = fmu_plant::QuarterCar::new();
    plant
        .initialize(&mut pv, &experiment, &mut log)
        .expect("plant initialises");
    let mut cv = fmu_controller::Variables::default();
    let mut controller = fmu_controller::FuzzySmc::new();
    controller
        .initialize(&mut cv, &experiment, &mut log)
        .expect("controller initialises");
    let derivatives = InputDerivatives::default();
    let mut body_position = Vec::with_capacity(STEPS);
    let mut body_acceleration = Vec::with_capacity(STEPS);
    let started = Instant::now();
    for k in 0..STEPS {
        let t = k as f64 * STEP;
        let step = Step {
            time: t,
            size: STEP,
            input_derivatives: &derivatives,
        };
        match case {
            Case::PassiveBump => pv.inputs.road_elevation = road.elevation(t),
            Case::OpenLoop => {
                pv.inputs.valve_current = 5.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin()
            }
            Case::ClosedLoop => {
                pv.inputs.road_elevation = road.elevation(t);
                plant.update_outputs(&mut pv);
                let (y, i) = (&pv.outputs, &mut cv.inputs);
                i.body_position = y.body_position;
                i.wheel_position = y.wheel_position;
                i.body_velocity = y.body_velocity;
                i.wheel_velocity = y.wheel_velocity;
                i.actuator_pressure = y.actuator_pressure;
                i.valve_position = y.valve_position;
                controller.update_outputs(&mut cv);
                pv.inputs.valve_current = cv.outputs.valve_current;
                controller
                    .do_step(&mut cv, &step, &mut log)
                    .expect("controller steps");
            }
        }
        plant
            .do_step(&mut pv, &step, &mut log)
            .expect("the run completes");
        log.drain().for_each(drop);
        // a step leaves the outputs to be refreshed before they are read (Model::do_step)
        plant.update_outputs(&mut pv);
        body_position.push(pv.outputs.body_position);
        body_acceleration.push(pv.outputs.body_acceleration);
    }
    let seconds = started.elapsed().as_secs_f64();
    let stats = plant.statistics();
    Run {
        body_position,
        body_acceleration,
        seconds,
        steps: stats.accepted + stats.rejected,
    }
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

fn main() {
    println!("| case | rtol | wall ms (best of 3) | real-time factor | internal steps | max abs x1 error [m] | RMS accel. rel. error |");
    println!("|---|---|---|---|---|---|---|");
    let colours = [
        RGBColor(120, 120, 120),
        RGBColor(30, 80, 200),
        RGBColor(200, 30, 30),
    ];
    let mut cases = Vec::new();
    for (case, colour) in [Case::PassiveBump, Case::OpenLoop, Case::ClosedLoop]
        .into_iter()
        .zip(colours)
    {
        let reference = simulate(case, REFERENCE_TOLERANCE);
        let mut points = Vec::new();
        for tolerance in TOLERANCES {
            let runs: Vec<Run> = (0..3).map(|_| simulate(case, tolerance)).collect();
            let best = runs.iter().map(|r| r.seconds).fold(f64::INFINITY, f64::min);
            let run = &runs[0];
            let max_error = run
                .body_position
                .iter()
                .zip(&reference.body_position)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            let acc_error =
                (rms(&run.body_acceleration) / rms(&reference.body_acceleration) - 1.0).abs();
            let marked = if tolerance == DEFAULT_TOLERANCE {
                format!("**{tolerance:e}**")
            } else {
                format!("{tolerance:e}")
            };
            println!(
                "| {} | {marked} | {:.1} | {:.0} | {} | {max_error:.2e} | {acc_error:.2e} |",
                case.label(),
                best * 1e3,
                STEPS as f64 * STEP / best,
                run.steps
            );
            points.push((tolerance, best, max_error));
        }
        println!(
            "| {} | {REFERENCE_TOLERANCE:e} (reference) | {:.1} | {:.0} | {} | - | - |",
            case.label(),
            reference.seconds * 1e3,
            STEPS as f64 * STEP / reference.seconds,
            reference.steps
        );
        cases.push(WorkPrecision {
            label: case.label().to_string(),
            colour,
            points,
        });
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/integrator");
    std::fs::create_dir_all(&out).expect("docs/integrator");
    let figure = out.join("work-precision.png");
    plot_work_precision(
        &figure,
        "QuarterCarPlant integrator (SDIRK3): error against wall time, 10 s at 1 ms steps",
        "max |body position error| [m] vs rtol 1e-12",
        &cases,
        DEFAULT_TOLERANCE,
    )
    .expect("figure written");
    println!("figure: {}", figure.display());
}
