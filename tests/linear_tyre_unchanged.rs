//! With `tyre_lift_off = false` (the paper's linear tyre) and the `tuned` preset, every bundled
//! scenario gives what it gave before unilateral contact and the comfort preset existed,
//! within the integrator's accuracy: body.position within 1e-6 m at every 10th row, and every
//! measure of the report within 1e-4 relative.
//!
//! Until the plant's integrator was sped up (issue 15) this test compared the runs bit for bit
//! with FNV-1a fingerprints taken at commit ca676bd. Faster integration (one LU per step,
//! reused Jacobians) changes the last bits of the trajectory but not the solution, so the
//! fixture now holds values: tests/fixtures/linear-tyre-tuned-66b9d57.json was written by
//! `write_fixture` below at commit 66b9d57, whose runs still matched ca676bd's fingerprints
//! bit for bit. The bounds are those of issue 15: 1e-6 m is the default tolerance's error
//! against an rtol 1e-10 run (docs/integrator.md), 1e-4 relative is ten times below what a
//! report prints.
//!
//! A measure further than 1e-4 from the earlier run passes only if it is closer than the
//! earlier value to the same run at the plant's tightest tolerance (rtol 1e-10): the earlier
//! run, not this one, was the less accurate. The paper preset's chattering current makes
//! two such: its final adaptation estimate (1.8e-4 from the tight run in the fixture, 2.1e-5
//! now) and its peak valve current (7.3e-4 then, 1.1e-4 now).

use active_suspension::measures::Measures;
use active_suspension::scenario::{self, ParameterValue, Scenario};
use active_suspension::studies::{with_preset, with_tyre_lift_off, PRESET_TUNED};
use active_suspension::system::run_scenario;
use cosim::Results;
use serde_json::{json, Map, Value};

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/fixtures/linear-tyre-tuned-66b9d57.json"
);
/// body.position is kept at every EVERY-th row, in units of 1e-9 m.
const EVERY: usize = 10;
const POSITION_UNIT: f64 = 1e-9;
const POSITION_BOUND: f64 = 1e-6;
const MEASURE_BOUND: f64 = 1e-4;

fn scenario_of(name: &str) -> Scenario {
    let base = scenario::load_named(name).expect("bundled");
    let linear = with_tyre_lift_off(&base, false);
    if base.parameters.controller.contains_key("preset") {
        linear
    } else {
        with_preset(&linear, PRESET_TUNED)
    }
}

/// The plant's tightest `integrator_tolerance`.
const REFERENCE_TOLERANCE: f64 = 1e-10;

fn at_reference_tolerance(s: &Scenario) -> Scenario {
    let mut tight = s.clone();
    tight.parameters.plant.insert(
        "integrator_tolerance".into(),
        ParameterValue::Real(REFERENCE_TOLERANCE),
    );
    tight
}

fn body_position(results: &Results) -> Vec<f64> {
    results
        .column("plant:body.position")
        .expect("body.position recorded")
}

fn measures(results: &Results) -> Map<String, Value> {
    match serde_json::to_value(Measures::of(results).expect("measures")).expect("json") {
        Value::Object(m) => m,
        other => panic!("measures are not an object: {other}"),
    }
}

#[test]
fn the_linear_tyre_with_tuned_reproduces_the_earlier_runs() {
    let text = std::fs::read_to_string(FIXTURE).expect("fixture");
    let fixture: Value = serde_json::from_str(&text).expect("json");
    let scenarios = fixture["scenarios"].as_object().expect("scenarios");
    assert_eq!(scenarios.len(), 7);
    let mut worst_position: f64 = 0.0;
    let mut worst_measure: f64 = 0.0;
    let mut worst_label = String::new();
    for (name, runs) in scenarios {
        let s = scenario_of(name);
        for (kind, active) in [("active", true), ("passive", false)] {
            let expected = &runs[kind];
            let results = run_scenario(&s, active).unwrap_or_else(|f| panic!("{name}: {f}"));
            assert_eq!(
                results.rows.len() as u64,
                expected["rows"].as_u64().expect("rows"),
                "{name} {kind}"
            );
            let sampled: Vec<f64> = expected["body_position_nm"]
                .as_array()
                .expect("positions")
                .iter()
                .map(|v| v.as_i64().expect("integer") as f64 * POSITION_UNIT)
                .collect();
            let position = body_position(&results);
            assert_eq!(sampled.len(), position.iter().step_by(EVERY).count());
            for (k, (now, then)) in position.iter().step_by(EVERY).zip(&sampled).enumerate() {
                let error = (now - then).abs();
                worst_position = worst_position.max(error);
                assert!(
                    error <= POSITION_BOUND,
                    "{name} {kind}: body.position at row {} is {now} m, was {then} m",
                    k * EVERY
                );
            }
            let now = measures(&results);
            let then = expected["measures"].as_object().expect("measures");
            assert_eq!(
                now.keys().collect::<Vec<_>>(),
                then.keys().collect::<Vec<_>>()
            );
            for (label, value) in then {
                let (Some(b), Some(a)) = (value.as_f64(), now[label].as_f64()) else {
                    assert_eq!(value, &now[label], "{name} {kind}: {label}");
                    continue;
                };
                let relative = if a == b { 0.0 } else { (a - b).abs() / b.abs() };
                if relative > MEASURE_BOUND {
                    let tight = run_scenario(&at_reference_tolerance(&s), active)
                        .unwrap_or_else(|f| panic!("{name} at rtol {REFERENCE_TOLERANCE:e}: {f}"));
                    let reference = measures(&tight)[label].as_f64().expect("numeric");
                    let (now_off, then_off) = ((a - reference).abs(), (b - reference).abs());
                    assert!(
                        now_off < then_off,
                        "{name} {kind}: {label} is {a}, was {b} ({relative:.1e} relative); at rtol {REFERENCE_TOLERANCE:e} it is {reference}"
                    );
                    println!(
                        "{name} {kind} {label}: {relative:.1e} from the earlier run, which was {:.1e} from the rtol {REFERENCE_TOLERANCE:e} run; now {:.1e}",
                        then_off / reference.abs(),
                        now_off / reference.abs()
                    );
                    continue;
                }
                if relative > worst_measure {
                    worst_measure = relative;
                    worst_label = format!("{name} {kind} {label}");
                }
            }
        }
    }
    println!(
        "largest body.position difference {worst_position:.2e} m, largest measure difference {worst_measure:.2e} relative ({worst_label})"
    );
}

/// Writes the fixture from the current code: `cargo test --test linear_tyre_unchanged --
/// --ignored write_fixture`. Only for a change that alters the solution on purpose, which
/// says so in its commit message.
#[test]
#[ignore]
fn write_fixture() {
    let names = [
        "curb",
        "iso8608-class-c",
        "paper-bump",
        "paper-bump-paper-preset",
        "pothole",
        "sine-sweep",
        "smooth-bump",
    ];
    let mut scenarios = Map::new();
    for name in names {
        let s = scenario_of(name);
        let mut runs = Map::new();
        for (kind, active) in [("active", true), ("passive", false)] {
            let results = run_scenario(&s, active).unwrap_or_else(|f| panic!("{name}: {f}"));
            let sampled: Vec<i64> = body_position(&results)
                .iter()
                .step_by(EVERY)
                .map(|x| (x / POSITION_UNIT).round() as i64)
                .collect();
            runs.insert(
                kind.into(),
                json!({
                    "rows": results.rows.len(),
                    "measures": measures(&results),
                    "body_position_nm": sampled,
                }),
            );
        }
        scenarios.insert(name.into(), Value::Object(runs));
    }
    let fixture = json!({
        "about": "The bundled scenarios with tyre_lift_off = false and preset = tuned, run by commit 66b9d57 (whose runs matched, bit for bit, the fingerprints taken at ca676bd before unilateral tyre contact and the comfort preset): rows, the report's measures, and body.position at every 10th row in units of 1e-9 m. Written by write_fixture in tests/linear_tyre_unchanged.rs.",
        "scenarios": scenarios,
    });
    let mut text = serde_json::to_string(&fixture).expect("json");
    text.push('\n');
    std::fs::write(FIXTURE, text).expect("fixture written");
}
