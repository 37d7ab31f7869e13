//! The studies of docs/controller.md as tests: the tyre never pulls on any bundled scenario
//! once it may lift off (while the paper's linear tyre does pull on the rough ones), and the
//! limit cycle that a 10 um road step starts under the tuned design, which comfort damps.

use active_suspension::studies;

#[test]
fn with_lift_off_the_tyre_never_pulls_on_any_bundled_scenario() {
    let rows = studies::compare_presets().unwrap_or_else(|e| panic!("{e}"));
    assert!(rows.len() >= 6, "{} scenarios", rows.len());
    let mut pulled = 0;
    for r in &rows {
        // F_t / ((M_s + M_u) g) >= -1: the contact force F_t + (M_s + M_u) g is never negative
        assert!(
            r.min_load_ratio >= -1.0,
            "{}: {}",
            r.scenario,
            r.min_load_ratio
        );
        if r.min_load_ratio_linear_tyre < -1.0 {
            pulled += 1;
            assert!(
                r.lift_offs[0] > 0,
                "{}: the passive wheel never left the road",
                r.scenario
            );
            assert_eq!(r.min_load_ratio, -1.0, "{}", r.scenario);
        }
    }
    // curb, ISO 8608 class C, pothole, sine sweep and smooth bump
    assert_eq!(pulled, 5, "scenarios where the linear tyre pulls");
}

#[test]
fn a_tiny_step_grows_into_a_limit_cycle_under_tuned_and_dies_out_under_comfort() {
    let runs = studies::limit_cycle(1e-5, 10.0).unwrap_or_else(|e| panic!("{e}"));
    let [tuned, comfort] = [&runs[0], &runs[1]];
    assert_eq!((tuned.label, comfort.label), ("tuned", "comfort"));
    let last = |r: &studies::LimitCycleRun| *r.envelope.last().expect("windows");
    // tuned: from a 10 um input to millimetres, still growing in the last seconds
    assert!(last(tuned) > 1e-3, "tuned {:?}", tuned.envelope);
    assert!(tuned.command_at_clip > 0.5, "{}", tuned.command_at_clip);
    // comfort: the body follows the step and stays within a few times its height
    assert!(
        comfort.envelope.iter().all(|x| *x < 5e-5),
        "comfort {:?}",
        comfort.envelope
    );
    assert_eq!(comfort.command_at_clip, 0.0);
    assert!(comfort.rms_force_second_half < 100.0);
}
