//! Work-precision of the plant's integrator on the two 10 s runs of the accuracy tests
//! (passive paper-bump; active open loop with u = 5 sin(2 pi 1.5 t) mA), 1 ms communication
//! steps, called in-process. Error is measured against the same model at relative tolerance
//! 1e-10; the independent check against a scipy reference is in tests/python.
//!
//! Run: cargo bench -p fmu-plant

use fmi2_export::{Experiment, InputDerivatives, Model, ModelLog, Step};
use fmu_plant::{QuarterCar, Variables};
use std::time::Instant;

fn paper_bump(t: f64) -> f64 {
    if (t > 0.2 && t < 0.75) || (t > 1.5 && t < 2.1) {
        0.02 * (1.0 - (0.3 * std::f64::consts::PI * t).sin())
    } else {
        0.0
    }
}

struct Run {
    body_position: Vec<f64>,
    body_acceleration: Vec<f64>,
    seconds: f64,
    steps: u64,
}

fn simulate(active: bool, tolerance: f64) -> Run {
    let mut vars = Variables::default();
    vars.parameters.actuator_enabled = active;
    vars.parameters.integrator_tolerance = tolerance;
    let mut model = QuarterCar::new();
    let mut log = ModelLog::default();
    model
        .initialize(&mut vars, &Experiment::default(), &mut log)
        .expect("defaults initialise");
    let h = 1e-3;
    let derivatives = InputDerivatives::default();
    let mut body_position = Vec::with_capacity(10_000);
    let mut body_acceleration = Vec::with_capacity(10_000);
    let start = Instant::now();
    for k in 0..10_000 {
        let t = k as f64 * h;
        if active {
            vars.inputs.valve_current = 5.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin();
        } else {
            vars.inputs.road_elevation = paper_bump(t);
        }
        let step = Step {
            time: t,
            size: h,
            input_derivatives: &derivatives,
        };
        model
            .do_step(&mut vars, &step, &mut log)
            .expect("the run completes");
        body_position.push(vars.outputs.body_position);
        body_acceleration.push(vars.outputs.body_acceleration);
    }
    let seconds = start.elapsed().as_secs_f64();
    let stats = model.statistics();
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
    println!("| case | rel. tolerance | wall ms (best of 3) | internal steps | max abs x1 error [m] | RMS accel. rel. error |");
    println!("|---|---|---|---|---|---|");
    for (name, active) in [("passive paper-bump", false), ("active open loop", true)] {
        let reference = simulate(active, 1e-10);
        for tolerance in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] {
            let runs: Vec<Run> = (0..3).map(|_| simulate(active, tolerance)).collect();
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
            println!(
                "| {name} | {tolerance:e} | {:.1} | {} | {max_error:.2e} | {acc_error:.2e} |",
                best * 1e3,
                run.steps
            );
        }
        println!(
            "| {name} | 1e-10 (reference) | {:.1} | {} | - | - |",
            reference.seconds * 1e3,
            reference.steps
        );
    }
}
