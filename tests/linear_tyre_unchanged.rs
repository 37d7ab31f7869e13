//! With `tyre_lift_off = false` (the paper's linear tyre) and the `tuned` preset, every bundled
//! scenario gives, bit for bit, what it gave before unilateral contact and the comfort preset
//! existed: the fingerprints in tests/fixtures/ were taken from the runs of commit ca676bd.
//! A later change that alters the numerics on purpose regenerates them and says so.

use active_suspension::scenario;
use active_suspension::studies::{with_preset, with_tyre_lift_off, PRESET_TUNED};
use active_suspension::system::run_scenario;
use cosim::Results;

fn fnv1a64(bytes: impl Iterator<Item = u8>) -> u64 {
    bytes.fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn fingerprint(results: &Results, columns: &[String]) -> u64 {
    let index: Vec<usize> = columns
        .iter()
        .map(|c| {
            results
                .columns
                .iter()
                .position(|r| r == c)
                .unwrap_or_else(|| panic!("column {c} is no longer recorded"))
        })
        .collect();
    fnv1a64(
        results
            .rows
            .iter()
            .flat_map(|row| index.iter().map(move |&i| &row[i]))
            .flat_map(|v| v.as_f64().expect("a numeric column").to_le_bytes()),
    )
}

#[test]
fn the_linear_tyre_with_tuned_reproduces_the_earlier_runs_bit_for_bit() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/linear-tyre-tuned-ca676bd.json"
    ))
    .expect("fixture");
    let fixture: serde_json::Value = serde_json::from_str(&text).expect("json");
    let scenarios = fixture["scenarios"].as_object().expect("scenarios");
    assert_eq!(scenarios.len(), 7);
    for (name, runs) in scenarios {
        let base = scenario::load_named(name).expect("bundled");
        let linear = with_tyre_lift_off(&base, false);
        let s = if base.parameters.controller.contains_key("preset") {
            linear
        } else {
            with_preset(&linear, PRESET_TUNED)
        };
        for (kind, active) in [("active", true), ("passive", false)] {
            let expected = &runs[kind];
            let columns: Vec<String> = expected["columns"]
                .as_array()
                .expect("columns")
                .iter()
                .map(|c| c.as_str().expect("name").to_string())
                .collect();
            let results = run_scenario(&s, active).unwrap_or_else(|f| panic!("{name}: {f}"));
            assert_eq!(
                results.rows.len() as u64,
                expected["rows"].as_u64().expect("rows"),
                "{name} {kind}"
            );
            assert_eq!(
                format!("{:016x}", fingerprint(&results, &columns)),
                expected["fnv1a64"].as_str().expect("hash"),
                "{name} {kind}: not bit for bit what ca676bd gave"
            );
        }
    }
}
