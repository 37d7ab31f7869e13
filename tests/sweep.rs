//! The sweep: a grid runs on several threads to exactly the measures of a one-thread run,
//! the passive run is shared by the points of a road, and theta reaches the plant.

mod common;

use active_suspension::sweep::{active_run, passive_run, run, Grid};
use active_suspension::system::ScenarioFmus;

#[test]
fn parallel_sweep_equals_serial_and_theta_matters() {
    let mut base = active_suspension::scenario::load_named("iso8608-class-c").expect("loads");
    base.duration = 1.5;
    let grid = Grid {
        classes: vec!['B', 'D'],
        speeds: vec![15.0],
        thetas: vec![0.5, 2.0],
    };
    let parallel = run(&base, &grid, 2, &|| {}).expect("runs");
    let serial = run(&base, &grid, 1, &|| {}).expect("runs");
    assert_eq!(parallel.rows.len(), 4);
    for (p, s) in parallel.rows.iter().zip(&serial.rows) {
        assert_eq!((p.class, p.speed, p.theta), (s.class, s.speed, s.theta));
        let (pa, sa) = (
            p.active.as_ref().expect("active"),
            s.active.as_ref().expect("active"),
        );
        assert_eq!(
            pa,
            sa,
            "threads changed the result at {:?}",
            (p.class, p.theta)
        );
        assert_eq!(
            p.passive.as_ref().expect("passive"),
            s.passive.as_ref().expect("passive")
        );
    }
    // the two thetas of one road share the passive run, and differ in the active one
    let (a, b) = (&parallel.rows[0], &parallel.rows[1]);
    assert_eq!(a.passive.as_ref().ok(), b.passive.as_ref().ok());
    assert_ne!(
        a.active.as_ref().map(|m| m.rms_body_acceleration).ok(),
        b.active.as_ref().map(|m| m.rms_body_acceleration).ok()
    );
}

/// The rows of `run` against each point run on its own, loading its own FMUs as a lone run
/// does (the measures of every column; the wall times aside).
fn assert_rows_are_those_of_lone_runs(base: &active_suspension::scenario::Scenario, grid: &Grid) {
    let swept = run(base, grid, 2, &|| {}).expect("runs");
    assert_eq!(
        swept.rows.len(),
        grid.classes.len() * grid.speeds.len() * grid.thetas.len()
    );
    for row in &swept.rows {
        let (_, _, _, active, _) = active_run(base, row.class, row.speed, row.theta, None);
        let (_, _, passive, _) = passive_run(base, row.class, row.speed, None);
        let point = (row.class, row.speed, row.theta);
        assert_eq!(
            row.active.as_ref().expect("active"),
            active.as_ref().expect("lone active run"),
            "{point:?}"
        );
        assert_eq!(
            row.passive.as_ref().expect("passive"),
            passive.as_ref().expect("lone passive run"),
            "{point:?}"
        );
    }
}

/// A sweep loads its FMUs once and its runs instantiate them; each run's measures are those of
/// the same run loading its own copies.
#[test]
fn runs_on_the_sweeps_loaded_fmus_equal_runs_that_load_their_own() {
    let mut base = active_suspension::scenario::load_named("iso8608-class-c").expect("loads");
    base.duration = 1.0;
    assert!(
        ScenarioFmus::shared(&base).is_some(),
        "our FMUs allow several instances per process: the sweep shares one load"
    );
    let grid = Grid {
        classes: vec!['A', 'D'],
        speeds: vec![20.0],
        thetas: vec![0.5, 1.5],
    };
    assert_rows_are_those_of_lone_runs(&base, &grid);
}

/// A scenario that names its own FMU files is not shared between the runs of a sweep: each run
/// loads its own copy, as a lone run does, and the sweep gives the lone runs' measures.
#[test]
fn a_scenarios_own_fmus_are_loaded_by_each_run() {
    let dir = tempfile::tempdir().expect("temp dir");
    let own = common::plant_with_description(dir.path(), "own.fmu", |xml| xml.to_string());
    let mut base = active_suspension::scenario::load_named("iso8608-class-c").expect("loads");
    base.duration = 0.5;
    base.fmus.plant = Some(own);
    assert!(
        ScenarioFmus::shared(&base).is_none(),
        "a plant the scenario names must not be shared"
    );
    let grid = Grid {
        classes: vec!['C'],
        speeds: vec![10.0],
        thetas: vec![1.0, 2.0],
    };
    assert_rows_are_those_of_lone_runs(&base, &grid);
}
