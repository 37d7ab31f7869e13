//! The FMUs at their physical limits: the bump stops, the spool's hard stop, currents far
//! beyond the valve's rating, the load pressure at the supply pressure, controller inputs far
//! beyond any plausible range, the wheel leaving the road. Each stays finite and the limits
//! hold in the outputs. Reaching an operating limit is normal operation: it is logged as an
//! event (category logEvents, status OK) on entry and on release, and every fmi2DoStep returns
//! fmi2OK, because stock masters (OMSimulator, fmusim) stop at any other status. Only inputs
//! beyond any plausible range, whose result the user should distrust, give a warning.

mod common;

use common::vr;
use fmi2_import::{Fmu, LogRecord, Slave, Status};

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
    drive_expecting(fmu, s, seconds, inputs, outputs, Some(Status::Ok))
}

/// As [`drive`]; `status`, when given, is what every fmi2DoStep must return.
fn drive_expecting(
    fmu: &Fmu,
    s: &mut Slave,
    seconds: f64,
    inputs: &[(&str, &dyn Fn(f64) -> f64)],
    outputs: &[&str],
    status: Option<Status>,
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
        let returned = s.do_step(t, h).unwrap_or_else(|e| panic!("t = {t}: {e}"));
        if let Some(expected) = status {
            assert_eq!(returned, expected, "fmi2DoStep at t = {t}");
        }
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

/// An operating event: logged under logEvents with status OK.
fn event(log: &[LogRecord], needle: &str) -> bool {
    log.iter()
        .any(|r| r.category == "logEvents" && r.status == Status::Ok && r.message.contains(needle))
}

fn peak(rows: &[Vec<f64>], column: usize) -> f64 {
    rows.iter().fold(0.0, |m, r| m.max(r[column].abs()))
}

#[test]
fn bump_stop_engages_as_an_event_and_holds_the_travel() {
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
    assert!(event(&log, "the bump stop is engaged"), "{log:?}");
    assert!(event(&log, "bump stop released"), "{log:?}");
    assert!(warnings(&log).is_empty(), "{:?}", warnings(&log));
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
    // (the spool crosses from one stop to the other within one step, so it never "leaves")
    assert!(event(&log, "spool at its hard stop"), "{log:?}");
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
    assert!(event(&log, "within 1 % of the supply pressure"), "{log:?}");
    assert!(event(&log, "back below 98 %"), "{log:?}");
    assert!(warnings(&log).is_empty(), "{:?}", warnings(&log));
}

#[test]
fn controller_inputs_beyond_any_plausible_range_are_clamped_with_a_warning() {
    let fmu = Fmu::load(
        &active_suspension::package::fmu_path("FuzzySmcController").expect("our FMUs are written"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut s = instance(&fmu, &[]);
    let huge = |t: f64| if t < 0.5 { 1e300 } else { 0.01 };
    let (rows, log) = drive_expecting(
        &fmu,
        &mut s,
        1.0,
        &[("body.position", &huge), ("actuator.pressure", &huge)],
        &["valve.current", "adaptation.estimate"],
        None,
    );
    assert!(peak(&rows, 0) <= 20.0, "u {}", peak(&rows, 0));
    assert!(rows.iter().all(|r| (0.3..=3.0).contains(&r[1])));
    assert!(warned(&log, "plausible range"), "{:?}", warnings(&log));
    assert!(log
        .iter()
        .any(|r| r.message.contains("back in the plausible range")));
}

/// The passive car over a sharp 9 cm drop (within 5 ms): the road falls away faster than the
/// wheel can follow, so the tyre unloads and the wheel flies.
fn over_a_drop(fmu: &Fmu, lift_off: bool, tolerance: f64) -> (Vec<Vec<f64>>, Vec<LogRecord>) {
    let mut s = fmu.instantiate("drop", true).expect("instantiates");
    s.setup_experiment(None, 0.0, None).expect("setup");
    s.set_boolean(
        &[vr(fmu, "actuator_enabled"), vr(fmu, "tyre_lift_off")],
        &[false, lift_off],
    )
    .expect("passive");
    s.set_real(&[vr(fmu, "integrator_tolerance")], &[tolerance])
        .expect("tolerance");
    s.enter_initialization_mode().expect("enter");
    s.exit_initialization_mode().expect("exit");
    let drop = |t: f64| -0.09 * ((t - 0.2) / 0.005).clamp(0.0, 1.0);
    drive(
        fmu,
        &mut s,
        1.5,
        &[("road.elevation", &drop)],
        &[
            "body.position",
            "wheel.position",
            "tyre.dynamic_load_ratio",
            "tyre.deflection",
        ],
    )
}

#[test]
fn the_wheel_leaves_the_road_and_lands_again_as_events() {
    let fmu = common::plant();
    let (rows, log) = over_a_drop(&fmu, true, 1e-6);
    assert!(event(&log, "tyre lift-off"), "{log:?}");
    assert!(event(&log, "tyre touch-down"), "{log:?}");
    assert!(warnings(&log).is_empty(), "{:?}", warnings(&log));
    let airborne = rows.iter().filter(|r| r[2] == -1.0).count();
    assert!(airborne > 20, "{airborne} points off the road");
    assert!(rows.iter().all(|r| r[2] >= -1.0));
    // Off the road the tyre is stretched beyond its static compression K_t / ((M_s + M_u) g).
    let lift_off_deflection = (443.0 + 40.0) * 9.80665 / 124660.0;
    for r in &rows {
        if r[2] == -1.0 {
            assert!(r[3] >= lift_off_deflection, "{r:?}");
        }
    }
    // The paper's linear tyre pulls the wheel down instead: far below -1.
    let (linear, _) = over_a_drop(&fmu, false, 1e-6);
    let pull = linear.iter().map(|r| r[2]).fold(f64::INFINITY, f64::min);
    assert!(pull < -1.5, "linear tyre ratio {pull}");
}

/// The kink in the tyre force at lift-off and touch-down is left to error control, which
/// shortens the steps around it; a run at 1e-6 must agree with one at 1e-10 to the order of
/// the tolerance, on positions of centimetres.
#[test]
fn error_control_keeps_the_accuracy_across_lift_off_and_touch_down() {
    let fmu = common::plant();
    let (coarse, _) = over_a_drop(&fmu, true, 1e-6);
    let (fine, _) = over_a_drop(&fmu, true, 1e-10);
    let worst = coarse
        .iter()
        .zip(&fine)
        .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "largest position difference {worst} m");
}
