//! The FMUs at their physical limits: the bump stops, the spool's hard stop, currents far
//! beyond the valve's rating, the load pressure at the supply pressure, controller inputs far
//! beyond any plausible range. Each stays finite, reports what happened through the logger in
//! the warning category, and the limits hold in the outputs.

mod common;

use active_suspension::import::{Fmu, LogRecord, Slave};
use common::vr;

fn instance(fmu: &Fmu, reals: &[(&str, f64)]) -> Slave {
    let mut s = fmu.instantiate("limits", true).expect("instantiates");
    s.setup_experiment(None, 0.0, None).expect("setup");
    for (name, value) in reals {
        s.set_real(&[vr(fmu, name)], &[*value])
            .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    s.enter_initialization_mode().expect("enter");
    s.exit_initialization_mode().expect("exit");
    s
}

/// Steps with the inputs given as functions of time; returns the named outputs at every point
/// and everything logged.
fn drive(
    fmu: &Fmu,
    s: &mut Slave,
    seconds: f64,
    inputs: &[(&str, &dyn Fn(f64) -> f64)],
    outputs: &[&str],
) -> (Vec<Vec<f64>>, Vec<LogRecord>) {
    let h = 1e-3;
    let in_vrs: Vec<u32> = inputs.iter().map(|(n, _)| vr(fmu, n)).collect();
    let out_vrs: Vec<u32> = outputs.iter().map(|n| vr(fmu, n)).collect();
    let mut rows = Vec::new();
    let mut log = Vec::new();
    for k in 0..(seconds / h).round() as usize {
        let t = k as f64 * h;
        let values: Vec<f64> = inputs.iter().map(|(_, f)| f(t)).collect();
        s.set_real(&in_vrs, &values).expect("inputs");
        s.do_step(t, h).unwrap_or_else(|e| panic!("t = {t}: {e}"));
        let mut y = vec![0.0; out_vrs.len()];
        s.get_real(&out_vrs, &mut y).expect("outputs");
        assert!(y.iter().all(|v| v.is_finite()), "t = {t}: {y:?}");
        rows.push(y);
        log.extend(s.take_log());
    }
    (rows, log)
}

fn warnings(log: &[LogRecord]) -> Vec<&str> {
    log.iter()
        .filter(|r| r.category == "logStatusWarning")
        .map(|r| r.message.as_str())
        .collect()
}

fn warned(log: &[LogRecord], needle: &str) -> bool {
    log.iter()
        .any(|r| r.category == "logStatusWarning" && r.message.contains(needle))
}

fn peak(rows: &[Vec<f64>], column: usize) -> f64 {
    rows.iter().fold(0.0, |m, r| m.max(r[column].abs()))
}

#[test]
fn bump_stop_engages_with_a_warning_and_holds_the_travel() {
    let fmu = common::plant();
    // The passive car (a closed valve would lock the suspension hydraulically) without its
    // sqrt damper, climbing a 30 cm curb: the wheel is thrown up past the travel limit.
    let run = |stop_stiffness: f64| {
        let mut s = fmu.instantiate("limits", true).expect("instantiates");
        s.setup_experiment(None, 0.0, None).expect("setup");
        s.set_boolean(&[vr(&fmu, "actuator_enabled")], &[false])
            .expect("passive");
        s.set_real(
            &[
                vr(&fmu, "damper_sqrt_coefficient"),
                vr(&fmu, "bump_stop_stiffness"),
            ],
            &[0.0, stop_stiffness],
        )
        .expect("parameters");
        s.enter_initialization_mode().expect("enter");
        s.exit_initialization_mode().expect("exit");
        let curb = |t: f64| if t > 0.1 { 0.3 } else { 0.0 };
        let (rows, log) = drive(
            &fmu,
            &mut s,
            1.0,
            &[("road.elevation", &curb)],
            &["suspension.deflection"],
        );
        (peak(&rows, 0), log)
    };
    let (with_stop, log) = run(1e6);
    let (without_stop, _) = run(0.0);
    assert!(with_stop > 0.08, "the stop must be reached: {with_stop}");
    assert!(warned(&log, "bump stop"), "{:?}", warnings(&log));
    assert!(log.iter().any(|r| r.message.contains("bump stop released")));
    // the stop takes up travel: less deflection than the same car without it
    assert!(
        with_stop < without_stop - 0.01,
        "with the stop {with_stop} m, without {without_stop} m"
    );
}

#[test]
fn currents_far_beyond_the_rating_hold_the_spool_at_its_stop_and_the_pressure_at_supply() {
    let fmu = common::plant();
    let mut s = instance(&fmu, &[]);
    let current = |t: f64| if t < 1.0 { 1000.0 } else { -1000.0 };
    let (rows, log) = drive(
        &fmu,
        &mut s,
        2.0,
        &[("valve.current", &current)],
        &["valve.position", "actuator.pressure"],
    );
    let spool_limit = 0.01;
    let supply = 10342500.0;
    assert!(peak(&rows, 0) <= spool_limit, "spool {}", peak(&rows, 0));
    assert!(rows.iter().filter(|r| r[0].abs() == spool_limit).count() > 1000);
    assert!(warned(&log, "hard stop"), "{:?}", warnings(&log));
    assert!(
        peak(&rows, 1) <= supply * (1.0 + 1e-6),
        "pressure {}",
        peak(&rows, 1)
    );
    assert!(
        peak(&rows, 1) > 0.99 * supply,
        "pressure {}",
        peak(&rows, 1)
    );
    assert!(warned(&log, "supply pressure"), "{:?}", warnings(&log));
}

#[test]
fn controller_inputs_beyond_any_plausible_range_are_clamped_with_a_warning() {
    let fmu = Fmu::load(&active_suspension::package::fmu_path("FuzzySmcController"))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut s = instance(&fmu, &[]);
    let huge = |t: f64| if t < 0.5 { 1e300 } else { 0.01 };
    let (rows, log) = drive(
        &fmu,
        &mut s,
        1.0,
        &[("body.position", &huge), ("actuator.pressure", &huge)],
        &["valve.current", "adaptation.estimate"],
    );
    assert!(peak(&rows, 0) <= 20.0, "u {}", peak(&rows, 0));
    assert!(rows.iter().all(|r| (0.3..=3.0).contains(&r[1])));
    assert!(warned(&log, "plausible range"), "{:?}", warnings(&log));
    assert!(log
        .iter()
        .any(|r| r.message.contains("back in the plausible range")));
}
