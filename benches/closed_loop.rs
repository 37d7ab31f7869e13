//! paper-bump closed loop (10 s, 1 ms, the default comfort controller or the preset BENCH_PRESET
//! names), three ways in one process:
//! - direct: the two models called in-process through their `Model` trait, no FMI boundary;
//! - the calls by hand: the six FMI calls of a step made on the packaged FMUs with no engine in
//!   between (what any master making them spends);
//! - master: the Rust master on the packaged FMUs (dlopen, C ABI, logging shim).
//!
//! `scripts/bench` runs this and the fmpy loop side by side and prints the ratios.
//! Run alone: cargo bench --bench closed_loop; `-- direct` times the direct path only, and
//! `-- master`, `-- raw` and `-- direct-once` run one path once (for a profiler).
//!
//! The direct path's accuracy is printed beside its time: body.position against the same
//! loop at the plant's tightest tolerance (rtol 1e-10), and the measures of the run
//! (fmu_measures::measures::over_run) in the BENCH_JSON line, for comparing two builds.

use active_suspension::road::RoadSpec;
use active_suspension::scenario::{ParameterValue, Scenario};
use fmi2_export::{Experiment, InputDerivatives, Model, ModelLog, Step};
use fmu_measures::measures::{over_run, Sample};
use fmu_plant::integrator::Statistics;
use std::time::Instant;

const REPEATS: usize = 15;
/// The plant's tightest `integrator_tolerance`: the reference of the accuracy check.
const REFERENCE_TOLERANCE: f64 = 1e-10;

fn direct(scenario: &Scenario) -> (f64, f64) {
    let (seconds, rms, _) = direct_run(scenario, None, None);
    (seconds, rms)
}

/// The controller preset `scenario` sets, if it sets one.
fn preset_of(scenario: &Scenario) -> Option<i32> {
    match scenario.parameters.controller.get("preset") {
        Some(ParameterValue::Integer(p)) => Some(i32::try_from(*p).expect("a preset fits an i32")),
        Some(other) => panic!("preset = {other:?} is not a whole number"),
        None => None,
    }
}

/// The direct loop of `scenario` (its duration, step and controller preset; the road is the
/// paper's) at the plant's `integrator_tolerance` (its default when `None`), pushing each
/// communication point's time and signals to `record` when given.
fn direct_run(
    scenario: &Scenario,
    tolerance: Option<f64>,
    mut record: Option<&mut Vec<(f64, Sample)>>,
) -> (f64, f64, Statistics) {
    let (stop, h) = (scenario.duration, scenario.step);
    let road = RoadSpec::PaperBump { a0: 0.02, b0: 0.3 }.build();
    let experiment = Experiment {
        start_time: 0.0,
        stop_time: Some(stop),
        tolerance: None,
    };
    let mut log = ModelLog::default();
    let mut pv = fmu_plant::Variables::default();
    if let Some(tolerance) = tolerance {
        pv.parameters.integrator_tolerance = tolerance;
    }
    let mut plant = fmu_plant::QuarterCar::new();
    plant
        .initialize(&mut pv, &experiment, &mut log)
        .expect("plant initialises");
    let mut cv = fmu_controller::Variables::default();
    if let Some(preset) = preset_of(scenario) {
        cv.parameters.preset = preset;
    }
    let mut controller = fmu_controller::FuzzySmc::new();
    controller
        .initialize(&mut cv, &experiment, &mut log)
        .expect("controller initialises");
    let derivatives = InputDerivatives::default();
    let n = (stop / h).round() as usize;
    let mut sum_sq = 0.0;
    let started = Instant::now();
    for k in 0..=n {
        let t = k as f64 * h;
        pv.inputs.road_elevation = road.elevation(t);
        plant.update_outputs(&mut pv);
        let y = &pv.outputs;
        let i = &mut cv.inputs;
        (
            i.body_position,
            i.wheel_position,
            i.body_velocity,
            i.wheel_velocity,
            i.actuator_pressure,
            i.valve_position,
        ) = (
            y.body_position,
            y.wheel_position,
            y.body_velocity,
            y.wheel_velocity,
            y.actuator_pressure,
            y.valve_position,
        );
        controller.update_outputs(&mut cv);
        pv.inputs.valve_current = cv.outputs.valve_current;
        if k > 0 {
            sum_sq += pv.outputs.body_acceleration.powi(2);
        }
        if let Some(record) = record.as_deref_mut() {
            let y = &pv.outputs;
            record.push((
                t,
                Sample {
                    body_acceleration: y.body_acceleration,
                    body_position: y.body_position,
                    suspension_deflection: y.suspension_deflection,
                    tyre_deflection: y.tyre_deflection,
                    actuator_force: y.actuator_force,
                    valve_current: cv.outputs.valve_current,
                    estimate: cv.outputs.adaptation_estimate,
                    dynamic_tyre_load_ratio: y.tyre_dynamic_load_ratio,
                    travel_ratio: y.suspension_travel_ratio,
                },
            ));
        }
        if k == n {
            break;
        }
        let step = Step {
            time: t,
            size: h,
            input_derivatives: &derivatives,
        };
        controller
            .do_step(&mut cv, &step, &mut log)
            .expect("controller steps");
        plant
            .do_step(&mut pv, &step, &mut log)
            .expect("plant steps");
        log.drain().for_each(drop);
    }
    (
        started.elapsed().as_secs_f64(),
        (sum_sq / n as f64).sqrt(),
        plant.statistics(),
    )
}

/// The RMS of one column, taken row by row: the master's loop with an observer that
/// allocates nothing, as a streamed run's.
struct Rms {
    column: usize,
    name: &'static str,
    sum_sq: f64,
    rows: u64,
}

impl cosim::Observer for Rms {
    fn columns(&mut self, names: &[String]) -> Result<(), cosim::ObserverError> {
        self.column = names
            .iter()
            .position(|n| n == self.name)
            .ok_or_else(|| cosim::ObserverError::new(format!("{} not recorded", self.name)))?;
        Ok(())
    }
    fn row(&mut self, values: &[cosim::Value]) -> Result<(), cosim::ObserverError> {
        // the start adds nothing, as in the measures
        if self.rows > 0 {
            self.sum_sq += values[self.column].as_f64().unwrap_or(f64::NAN).powi(2);
        }
        self.rows += 1;
        Ok(())
    }
    fn log(&mut self, _: cosim::LogEntry) {}
}

/// (loading and instantiating [s], the run's loop [s], RMS body acceleration). Recording
/// only body.acceleration, as the direct path, unless `every_column` (the run's recording:
/// the measures' inputs besides).
fn master(scenario: &Scenario, every_column: bool) -> (f64, f64, f64) {
    let started = Instant::now();
    let (mut master, setup) =
        active_suspension::system::assemble(scenario, true).expect("the master assembles");
    if !every_column {
        master
            .probes
            .retain(|p| p.name == "plant:body.acceleration");
    }
    let assembled = started.elapsed().as_secs_f64();
    let mut rms = Rms {
        column: 0,
        name: "plant:body.acceleration",
        sum_sq: 0.0,
        rows: 0,
    };
    let started = Instant::now();
    master.stream(&setup, &mut rms).expect("the master runs");
    let looped = started.elapsed().as_secs_f64();
    (
        assembled,
        looped,
        (rms.sum_sq / (rms.rows - 1) as f64).sqrt(),
    )
}

/// The six FMI calls of a communication step made by hand on the same instances as the
/// master's, with no engine in between: what any master that makes these calls must spend.
/// Written for this pair only: every connection between plant and controller Real, the road
/// the one external. (loop [s], RMS body acceleration)
fn raw_calls(scenario: &Scenario) -> (f64, f64) {
    let (master, setup) =
        active_suspension::system::assemble(scenario, true).expect("the master assembles");
    let index = |name: &str| {
        master
            .components
            .iter()
            .position(|c| c.name == name)
            .expect("component")
    };
    let (p, c) = (index("plant"), index("controller"));
    let between = |from: usize, to: usize| -> (Vec<u32>, Vec<u32>) {
        master
            .connections
            .iter()
            .filter(|k| k.from.0 == from && k.to.0 == to)
            .map(|k| (k.from.1, k.to.1))
            .unzip()
    };
    let (mut plant_out, controller_in) = between(p, c);
    let (controller_out, plant_in) = between(c, p);
    assert_eq!(master.externals.len(), 1, "one external, the road");
    let road = &master.externals[0];
    let acceleration = master
        .probes
        .iter()
        .find(|q| q.name == "plant:body.acceleration")
        .expect("probe")
        .value_reference;
    plant_out.push(acceleration);
    let mut plant_set = vec![road.to.1];
    plant_set.extend(&plant_in);
    let mut components = master.components;
    let (first, second) = components.split_at_mut(p.max(c));
    let (plant, controller) = if p < c {
        (&mut first[p].simulator, &mut second[0].simulator)
    } else {
        (&mut second[0].simulator, &mut first[c].simulator)
    };
    let (start, stop, h) = (setup.start, setup.stop, setup.step);
    let mut outputs = vec![0.0; plant_out.len()];
    let mut command = vec![0.0; controller_out.len()];
    let mut plant_values = vec![0.0; plant_set.len()];
    let n = ((stop - start) / h).round() as u64;
    let mut exchange =
        |plant: &mut fmi2_import::Slave, controller: &mut fmi2_import::Slave, t: f64| {
            plant.get_real(&plant_out, &mut outputs).expect("get");
            controller
                .set_real(&controller_in, &outputs[..controller_in.len()])
                .expect("set");
            controller
                .get_real(&controller_out, &mut command)
                .expect("get");
            plant_values[0] = (road.signal)(t);
            plant_values[1..].copy_from_slice(&command);
            plant.set_real(&plant_set, &plant_values).expect("set");
            outputs[controller_in.len()]
        };
    for s in [&mut *plant, &mut *controller] {
        s.setup_experiment(None, start, Some(stop)).expect("setup");
        s.enter_initialization_mode().expect("init");
    }
    exchange(plant, controller, start);
    for s in [&mut *plant, &mut *controller] {
        s.exit_initialization_mode().expect("exit");
    }
    let mut sum_sq = 0.0;
    let started = Instant::now();
    for k in 0..=n {
        let t = start + k as f64 * h;
        let acceleration = exchange(plant, controller, t);
        if k > 0 {
            sum_sq += acceleration * acceleration;
        }
        if k == n {
            break;
        }
        controller.do_step(t, h).expect("step");
        plant.do_step(t, h).expect("step");
    }
    let looped = started.elapsed().as_secs_f64();
    (looped, (sum_sq / n as f64).sqrt())
}

/// max |body.position - reference| over the run, the run's measures and the integrator's
/// counters as JSON.
fn direct_accuracy(scenario: &Scenario) -> (f64, String) {
    let mut run = Vec::new();
    let mut reference = Vec::new();
    let (_, _, statistics) = direct_run(scenario, None, Some(&mut run));
    direct_run(scenario, Some(REFERENCE_TOLERANCE), Some(&mut reference));
    let error = run
        .iter()
        .zip(&reference)
        .map(|((_, a), (_, b))| (a.body_position - b.body_position).abs())
        .fold(0.0, f64::max);
    let (times, samples): (Vec<f64>, Vec<Sample>) = run.into_iter().unzip();
    let measures = serde_json::json!({
        "measures": over_run(&times, &samples),
        "statistics": statistics,
    });
    (error, measures.to_string())
}

fn best(runs: impl Iterator<Item = (f64, f64)>) -> (f64, f64) {
    runs.fold((f64::INFINITY, 0.0), |(s, _), (t, r)| (s.min(t), r))
}

fn main() {
    let mut scenario =
        active_suspension::scenario::load_named("paper-bump").expect("scenario loads");
    scenario.record = vec!["plant:body.acceleration".into()];
    // BENCH_PRESET: a controller preset other than the scenario's default (comfort)
    if let Ok(text) = std::env::var("BENCH_PRESET") {
        let Ok(preset) = text.parse::<i64>() else {
            eprintln!(
                "error: BENCH_PRESET must be a whole number (a controller preset), got '{text}'"
            );
            std::process::exit(1);
        };
        scenario = active_suspension::studies::with_preset(&scenario, preset);
    }
    let preset = preset_of(&scenario).map_or("the default".to_string(), |p| p.to_string());
    let (stop, h) = (scenario.duration, scenario.step);
    let steps = (stop / h).round();
    let direct_only = std::env::args().any(|a| a == "direct");
    if std::env::args().any(|a| a == "direct-once") {
        // one direct run alone, for a profiler
        let (seconds, rms) = direct(&scenario);
        println!(
            "direct: {:.2} us / step, RMS acc {rms:.5}",
            seconds / steps * 1e6
        );
        return;
    }
    if std::env::args().any(|a| a == "master") {
        // one master run alone, for a profiler (valgrind --tool=callgrind)
        let every_column = std::env::args().any(|a| a == "every-column");
        let (assemble_s, master_s, master_rms) = master(&scenario, every_column);
        println!(
            "Rust master: {:.2} us / step, loading {:.2} ms, RMS acc {master_rms:.5}",
            master_s / steps * 1e6,
            assemble_s * 1e3
        );
        return;
    }
    if std::env::args().any(|a| a == "raw") {
        // the calls by hand once, for a profiler
        let (seconds, rms) = raw_calls(&scenario);
        println!(
            "the six FMI calls by hand: {:.2} us / step, RMS acc {rms:.5}",
            seconds / steps * 1e6
        );
        return;
    }
    if direct_only {
        let (direct_s, direct_rms) = best((0..REPEATS).map(|_| direct(&scenario)));
        let (error, measures) = direct_accuracy(&scenario);
        println!(
            "direct in-process (no FMI): {:.2} us / step, {:.2} ms per run (best of {REPEATS}), RMS acc {direct_rms:.5}, max |x1 - x1(rtol 1e-10)| {error:.2e} m",
            direct_s / steps * 1e6,
            direct_s * 1e3
        );
        println!("BENCH_JSON {{\"direct_s\": {direct_s}, \"steps\": {steps}, \"direct_rms\": {direct_rms}, \"x1_error\": {error}, \"accuracy\": {measures}}}");
        return;
    }
    // interleaved repeats, best of each: the two share the machine's noise
    let mut d = Vec::new();
    let mut raw = Vec::new();
    let mut m = Vec::new();
    let mut all = Vec::new();
    for _ in 0..REPEATS {
        d.push(direct(&scenario));
        raw.push(raw_calls(&scenario));
        m.push(master(&scenario, false));
        all.push(master(&scenario, true));
    }
    let (direct_s, direct_rms) = best(d.into_iter());
    let (raw_s, raw_rms) = best(raw.into_iter());
    let assemble_s = m.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
    let (master_s, master_rms) = best(m.iter().map(|r| (r.1, r.2)));
    let (recording_s, recording_rms) = best(all.iter().map(|r| (r.1, r.2)));
    println!("paper-bump closed loop, {stop} s at {h} s ({steps} communication steps), controller preset {preset}, best of {REPEATS}");
    println!(
        "{:<34} {:>10} {:>12} {:>14} {:>10}",
        "path", "wall [s]", "us / step", "real-time x", "RMS acc"
    );
    for (label, s, rms) in [
        ("direct in-process (no FMI)", direct_s, direct_rms),
        ("the six FMI calls by hand", raw_s, raw_rms),
        ("Rust master (FMUs via C ABI)", master_s, master_rms),
        ("  recording what a run records", recording_s, recording_rms),
    ] {
        println!(
            "{label:<34} {s:>10.4} {:>12.2} {:>14.1} {rms:>10.5}",
            s / steps * 1e6,
            stop / s
        );
    }
    println!(
        "master: loading and instantiating both FMUs {:.2} ms, apart from its loop above",
        assemble_s * 1e3
    );
    println!(
        "master / direct = {:.3} ({:.3} recording a run's columns); the calls by hand / direct = {:.3}",
        master_s / direct_s,
        recording_s / direct_s,
        raw_s / direct_s
    );
    let (error, measures) = direct_accuracy(&scenario);
    println!("direct path: max |x1 - x1(rtol 1e-10)| = {error:.2e} m");
    println!("BENCH_JSON {{\"direct_s\": {direct_s}, \"master_s\": {master_s}, \"recording_s\": {recording_s}, \"raw_s\": {raw_s}, \"assemble_s\": {assemble_s}, \"steps\": {steps}, \"direct_rms\": {direct_rms}, \"master_rms\": {master_rms}, \"raw_rms\": {raw_rms}, \"x1_error\": {error}, \"preset\": \"{preset}\", \"accuracy\": {measures}}}");
}
