//! Sweeps: one scenario run over a grid (ISO 8608 class x speed x true hydraulic scale theta)
//! on all cores, one row of measures per run.

use crate::error::Error;
use crate::measures::Measures;
use crate::road::RoadSpec;
use crate::scenario::{ParameterValue, Scenario};
use crate::system::{AssembleError, ScenarioFmus};
use rayon::prelude::*;
use std::time::Instant;

#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub classes: Vec<char>,
    pub speeds: Vec<f64>,
    pub thetas: Vec<f64>,
}

/// One grid point and what it gave. A run's error is kept as its message (data, not a fault
/// of the sweep): it is a cell of sweep.csv, and the Python package's tasks carry it between
/// processes as postcard bytes (`python/src/lib.rs`, `Measured`).
#[derive(Debug, Clone)]
pub struct Row {
    pub class: char,
    pub speed: f64,
    pub theta: f64,
    pub active: Result<Measures, String>,
    pub passive: Result<Measures, String>,
    /// wall time of this point's runs [s]
    pub seconds: f64,
}

pub struct Outcome {
    pub rows: Vec<Row>,
    pub wall_seconds: f64,
    pub threads: usize,
}

/// (class, speed, theta, measures, seconds) of one active run.
pub type ActiveRun = (char, f64, f64, Result<Measures, String>, f64);
/// (class, speed, measures, seconds) of one passive run.
pub type PassiveRun = (char, f64, Result<Measures, String>, f64);

fn with_road(base: &Scenario, class: char, speed: f64) -> Scenario {
    let mut s = base.clone();
    let (seed, harmonics, fade_in) = match &base.road {
        RoadSpec::Iso8608 {
            seed,
            harmonics,
            fade_in,
            ..
        } => (*seed, *harmonics, *fade_in),
        _ => (1, 1000, 1.0),
    };
    s.road = RoadSpec::Iso8608 {
        class,
        speed,
        seed,
        harmonics,
        fade_in,
    };
    s
}

/// The measures of one run of a scenario, active or passive, on FMUs `loaded` already (the
/// scenario's own are loaded for this run where `None`).
///
/// The run is streamed into the measures: no row is kept, so the threads of a sweep do not
/// share the allocator once per row.
pub fn measured(
    scenario: &Scenario,
    active: bool,
    loaded: Option<&ScenarioFmus>,
) -> Result<Measures, Error> {
    let assembled = match loaded {
        Some(fmus) => crate::system::assemble_with(scenario, active, fmus),
        None => crate::system::assemble(scenario, active),
    };
    // the messages are those of a run kept in memory (`cosim::Failure`), as sweep.csv has
    // always written them
    let (mut master, setup) =
        assembled.map_err(|e| Error::Simulation(format!("stopped at t = 0 s: {e}")))?;
    let mut measures = crate::measures::RunningMeasures::new(&[]);
    master.stream(&setup, &mut measures)?;
    measures.measures()
}

/// The base scenario of a sweep as `suspension sweep` runs it, checked before the first run:
/// `duration` replacing the base's, no passive baseline and no extra recording in a run (the
/// sweep runs the passive plant once per road), every road of the grid valid. The FMUs are
/// written to their folder once, here, not from every thread. See also [`check_thetas`].
pub fn prepare(
    mut base: Scenario,
    grid: &Grid,
    duration: Option<f64>,
) -> Result<Scenario, AssembleError> {
    use AssembleError::Scenario as ScenarioFault;
    if let Some(d) = duration {
        base.duration = d;
    }
    base.passive_baseline = false;
    base.record = vec![];
    for c in &grid.classes {
        for &speed in &grid.speeds {
            RoadSpec::Iso8608 {
                class: *c,
                speed,
                seed: 0,
                harmonics: 1,
                fade_in: 0.0,
            }
            .validate()
            .map_err(|e| ScenarioFault(format!("--classes {c} --speeds {speed}: {e}")))?;
        }
    }
    if grid.classes.is_empty() || grid.speeds.is_empty() || grid.thetas.is_empty() {
        return Err(ScenarioFault(
            "--classes, --speeds and --thetas: each needs at least one value".into(),
        ));
    }
    base.validate().map_err(|e| ScenarioFault(e.to_string()))?;
    // our FMUs not written: the runs lack their FMUs
    crate::system::default_fmus().map_err(|e| AssembleError::Fmu(e.to_string()))?;
    Ok(base)
}

/// Every theta of the grid against the plant's declared range, before the first run (the
/// CLI refuses such a sweep; without this check each such point is a row with its error).
pub fn check_thetas(base: &Scenario, grid: &Grid) -> Result<(), AssembleError> {
    for &theta in &grid.thetas {
        let mut probe = base.clone();
        probe
            .parameters
            .plant
            .insert("hydraulic_scale".into(), ParameterValue::Real(theta));
        crate::system::check_runs(&probe).map_err(|e| match e {
            AssembleError::Scenario(m) => AssembleError::Scenario(format!("--thetas {theta}: {m}")),
            AssembleError::Fmu(m) => AssembleError::Fmu(format!("--thetas {theta}: {m}")),
        })?;
    }
    Ok(())
}

/// The roads of the grid (class x speed), in the order of the CSV's rows.
pub fn roads(grid: &Grid) -> Vec<(char, f64)> {
    grid.classes
        .iter()
        .flat_map(|c| grid.speeds.iter().map(move |v| (*c, *v)))
        .collect()
}

/// The points of the grid (class x speed x theta), in the order of the CSV's rows.
pub fn points(grid: &Grid) -> Vec<(char, f64, f64)> {
    roads(grid)
        .iter()
        .flat_map(|&(c, v)| grid.thetas.iter().map(move |th| (c, v, *th)))
        .collect()
}

/// The passive run of one road of the grid, timed (on the sweep's `loaded` FMUs, or its
/// own). The passive plant does not see theta: one passive run per road.
pub fn passive_run(
    base: &Scenario,
    class: char,
    speed: f64,
    loaded: Option<&ScenarioFmus>,
) -> PassiveRun {
    let t0 = Instant::now();
    let m = measured(&with_road(base, class, speed), false, loaded).map_err(|e| e.to_string());
    (class, speed, m, t0.elapsed().as_secs_f64())
}

/// The active run of one point of the grid, timed (on the sweep's `loaded` FMUs, or its own).
pub fn active_run(
    base: &Scenario,
    class: char,
    speed: f64,
    theta: f64,
    loaded: Option<&ScenarioFmus>,
) -> ActiveRun {
    let mut s = with_road(base, class, speed);
    s.parameters
        .plant
        .insert("hydraulic_scale".into(), ParameterValue::Real(theta));
    let t0 = Instant::now();
    let m = measured(&s, true, loaded).map_err(|e| e.to_string());
    (class, speed, theta, m, t0.elapsed().as_secs_f64())
}

/// The rows of the grid from its runs: each active run beside its road's passive one.
pub fn rows(grid: &Grid, passive: &[PassiveRun], active: Vec<ActiveRun>) -> Vec<Row> {
    active
        .into_iter()
        .map(|(class, speed, theta, active, seconds)| {
            let (passive, passive_seconds) = passive
                .iter()
                .find(|p| p.0 == class && p.1 == speed)
                .map(|p| (p.2.clone(), p.3))
                .unwrap_or_else(|| (Err("no passive run".into()), 0.0));
            Row {
                class,
                speed,
                theta,
                active,
                passive,
                // the shared passive run counted once per road, at its first theta
                seconds: seconds
                    + if grid.thetas.first() == Some(&theta) {
                        passive_seconds
                    } else {
                        0.0
                    },
            }
        })
        .collect()
}

/// One run of a sweep: an active run of a point of the grid or the passive run of a road.
enum Job {
    Active(char, f64, f64),
    Passive(char, f64),
}

/// A [`Job`] done.
enum Done {
    Active(ActiveRun),
    Passive(PassiveRun),
}

/// Runs the grid on `threads` threads (0: all cores); `progress` is called after each run.
/// The FMUs are loaded once for all runs ([`ScenarioFmus::shared`]): each run instantiates
/// them, where it used to unzip and open both again (7 to 8 ms of a 90 ms run).
pub fn run(
    base: &Scenario,
    grid: &Grid,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Outcome, Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Simulation(e.to_string()))?;
    let started = Instant::now();
    let shared = ScenarioFmus::shared(base);
    let loaded = shared.as_ref();
    // One parallel pass over every run, the active ones (the longer) first and each run a
    // task of its own, so that a thread idles at most for the last short run. A pass of the
    // passive runs and then one of the active runs left a thread idle at the end of each;
    // one pass with rayon's own splitting left it a tail of several runs.
    let jobs: Vec<Job> = points(grid)
        .into_iter()
        .map(|(class, speed, theta)| Job::Active(class, speed, theta))
        .chain(
            roads(grid)
                .into_iter()
                .map(|(class, speed)| Job::Passive(class, speed)),
        )
        .collect();
    let done: Vec<Done> = pool.install(|| {
        jobs.par_iter()
            .with_max_len(1)
            .map(|job| {
                let done = match *job {
                    Job::Active(class, speed, theta) => {
                        Done::Active(active_run(base, class, speed, theta, loaded))
                    }
                    Job::Passive(class, speed) => {
                        Done::Passive(passive_run(base, class, speed, loaded))
                    }
                };
                progress();
                done
            })
            .collect()
    });
    let mut passive = Vec::new();
    let mut active = Vec::new();
    for d in done {
        match d {
            Done::Active(run) => active.push(run),
            Done::Passive(run) => passive.push(run),
        }
    }
    Ok(Outcome {
        rows: rows(grid, &passive, active),
        wall_seconds: started.elapsed().as_secs_f64(),
        threads: pool.current_num_threads(),
    })
}

/// The table as CSV: one row per run.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "class,speed_m_s,theta,rms_acc_active,rms_acc_passive,rms_acc_ratio,wk_rms_active,wk_rms_passive,peak_deflection_active,rms_tyre_load_active,rms_tyre_load_passive,peak_current_active,final_theta_hat,seconds,error\n",
    );
    for r in rows {
        match (&r.active, &r.passive) {
            (Ok(a), Ok(p)) => out.push_str(&format!(
                "{},{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{},{:.3},\n",
                r.class,
                r.speed,
                r.theta,
                a.rms_body_acceleration,
                p.rms_body_acceleration,
                a.rms_body_acceleration / p.rms_body_acceleration,
                a.wk_rms_body_acceleration,
                p.wk_rms_body_acceleration,
                a.peak_suspension_deflection,
                a.rms_dynamic_tyre_load_ratio,
                p.rms_dynamic_tyre_load_ratio,
                a.peak_valve_current,
                a.final_estimate
                    .map(|e| format!("{e:?}"))
                    .unwrap_or_default(),
                r.seconds
            )),
            (a, p) => {
                let error = a
                    .as_ref()
                    .err()
                    .or(p.as_ref().err())
                    .cloned()
                    .unwrap_or_default()
                    .replace([',', '\n'], ";");
                out.push_str(&format!(
                    "{},{},{},,,,,,,,,,,{:.3},{error}\n",
                    r.class, r.speed, r.theta, r.seconds
                ));
            }
        }
    }
    out
}
