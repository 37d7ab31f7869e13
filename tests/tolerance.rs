//! What the plant does with the tolerance of fmi2SetupExperiment against its own
//! `integrator_tolerance` parameter: the tighter of the two is used (a master's default, such
//! as OMSimulator's 1e-4, never makes the plant coarser than what the user set on the FMU),
//! and never one below the parameter's floor of 1e-10. Checked by the results: a run given a
//! tolerance must equal, bit for bit, the run that sets the same tolerance as the parameter.

mod common;

use common::{paper_bump, vr};
use fmi2_import::{Fmu, LogRecord};

/// 3 s of the active plant on the paper-bump road with a constant 2 mA current.
fn run(
    fmu: &Fmu,
    experiment: Option<f64>,
    parameter: Option<f64>,
) -> (Vec<Vec<f64>>, Vec<LogRecord>) {
    let mut s = fmu.instantiate("tolerance", true).expect("instantiates");
    s.setup_experiment(experiment, 0.0, None).expect("setup");
    if let Some(p) = parameter {
        s.set_real(&[vr(fmu, "integrator_tolerance")], &[p])
            .expect("parameter");
    }
    s.set_real(&[vr(fmu, "valve.current")], &[2.0]).expect("u");
    s.enter_initialization_mode().expect("enter");
    s.exit_initialization_mode().expect("exit");
    let rows = common::run(
        fmu,
        &mut s,
        0.0,
        1e-3,
        3000,
        paper_bump,
        &["body.position", "wheel.position", "actuator.pressure"],
    );
    (rows, s.take_log())
}

fn said(log: &[LogRecord], text: &str) -> bool {
    log.iter().any(|r| r.message.contains(text))
}

#[test]
fn a_looser_master_tolerance_is_not_used() {
    let fmu = common::plant();
    let (own, _) = run(&fmu, None, None);
    // OMSimulator's default
    let (given, log) = run(&fmu, Some(1e-4), None);
    assert_eq!(
        given, own,
        "1e-4 from the master changed a run at the default 1e-6"
    );
    assert!(
        said(
            &log,
            "relative tolerance 1e-6 (integrator_tolerance; the looser 1e-4"
        ),
        "{log:?}"
    );
}

#[test]
fn a_tighter_master_tolerance_is_used() {
    let fmu = common::plant();
    let (given, log) = run(&fmu, Some(1e-9), None);
    let (as_parameter, _) = run(&fmu, None, Some(1e-9));
    assert_eq!(given, as_parameter);
    assert!(
        said(&log, "relative tolerance 1e-9 (from fmi2SetupExperiment"),
        "{log:?}"
    );
    // and it is a different run from the default one: the tolerance is really in effect
    let (default, _) = run(&fmu, None, None);
    assert_ne!(given, default);
    // a coarse parameter is tightened by the master, too
    let (tightened, _) = run(&fmu, Some(1e-5), Some(1e-3));
    let (five, _) = run(&fmu, None, Some(1e-5));
    assert_eq!(tightened, five);
}

#[test]
fn a_master_tolerance_below_the_floor_is_raised_to_it() {
    let fmu = common::plant();
    let (given, log) = run(&fmu, Some(1e-14), None);
    let (floor, _) = run(&fmu, None, Some(1e-10));
    assert_eq!(given, floor);
    assert!(said(&log, "below the integrator's floor 1e-10"), "{log:?}");
}
