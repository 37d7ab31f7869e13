//! fmi2SetReal's fast path (`Instance::set_reals`, a table made once per instance) against
//! the general path every other set takes (`Instance::set_each`, which searches the variable
//! table and walks the rules of FMI 2.0 section 4.2.4 and the variables' min and max): on the
//! variable tables of all three models, in every state, for every Real variable and a set of
//! awkward values, both answer alike (the same status, or the same refusal word for word),
//! and the instance holds the same values afterwards. What the general path answers is
//! itself checked against the standard in tests/bad_arguments.rs and
//! tests/random_sequences.rs.

use fmi2_export::instance::{CallResult, Instance, LogSink, Status, Value};
use fmi2_export::{Experiment, Model, ValueKind};

struct Silent;

impl LogSink for Silent {
    fn log(&self, _: Status, _: &str, _: &str) {}
}

/// How far along the calling sequence an instance is taken, in the order of the sequence.
#[derive(Debug, Clone, Copy)]
enum Stage {
    Instantiated,
    InitializationMode,
    StepComplete,
    Terminated,
}

const STAGES: [Stage; 4] = [
    Stage::Instantiated,
    Stage::InitializationMode,
    Stage::StepComplete,
    Stage::Terminated,
];

fn instance_at<M: Model>(stage: Stage) -> Instance<M> {
    let mut i = Instance::<M>::new("t", M::GUID, false, Box::new(Silent)).expect("instantiates");
    let reached = |s: Stage| s as u8 <= stage as u8;
    if reached(Stage::InitializationMode) {
        expect_ok(i.setup_experiment(Experiment::default()));
        expect_ok(i.enter_initialization_mode());
    }
    if reached(Stage::StepComplete) {
        expect_ok(i.exit_initialization_mode());
    }
    if reached(Stage::Terminated) {
        expect_ok(i.terminate());
    }
    i
}

fn expect_ok(r: CallResult<Status>) {
    assert_eq!(
        outcome(r),
        Ok(Status::Ok),
        "the calling sequence is followed"
    );
}

/// What a caller sees of a set: the status, or the refusal's status and words.
fn outcome(r: CallResult<Status>) -> Result<Status, (Status, String)> {
    r.map_err(|refusal| (refusal.status, refusal.message))
}

/// Every Real the instance holds, read through the general get.
fn reals<M: Model>(i: &mut Instance<M>) -> Vec<Result<f64, String>> {
    M::VARIABLES
        .iter()
        .filter(|v| v.kind == ValueKind::Real)
        .map(|v| {
            i.get(ValueKind::Real, &[v.value_reference], |vars, vr| {
                fmi2_export::VariableStore::get_real(vars, vr)
            })
            .map(|x| x[0])
            .map_err(|r| r.message)
        })
        .collect()
}

/// Values around and outside each variable's bounds, and the non-finite ones.
fn awkward(min: Option<f64>, max: Option<f64>) -> Vec<f64> {
    let mut values = vec![
        0.0,
        1.0,
        -1.0,
        1e300,
        -1e300,
        f64::MAX,
        f64::MIN,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for bound in [min, max].into_iter().flatten() {
        let step = bound.abs().max(1e-300) * 1e-9;
        values.extend([bound, bound - step, bound + step]);
    }
    values
}

/// Both paths on two instances in the same state, one call each; panics on the first
/// disagreement. Returns how many calls were compared.
fn compare<M: Model>(stage: Stage, vrs: &[u32], values: &[f64]) -> usize {
    let mut fast = instance_at::<M>(stage);
    let mut general = instance_at::<M>(stage);
    let by_table = outcome(fast.set_reals(vrs, values));
    let by_rules = outcome(general.set_each(ValueKind::Real, vrs, |k| Ok(Value::Real(values[k]))));
    assert_eq!(
        by_table,
        by_rules,
        "{}: set {vrs:?} to {values:?} in {stage:?}",
        M::MODEL_IDENTIFIER
    );
    assert_eq!(
        reals(&mut fast)
            .iter()
            .map(|r| r.as_ref().map(|x| x.to_bits()))
            .collect::<Vec<_>>(),
        reals(&mut general)
            .iter()
            .map(|r| r.as_ref().map(|x| x.to_bits()))
            .collect::<Vec<_>>(),
        "{}: the values held after setting {vrs:?} to {values:?} in {stage:?}",
        M::MODEL_IDENTIFIER
    );
    1
}

fn both_paths_agree_on<M: Model>() -> usize {
    let reals: Vec<_> = M::VARIABLES
        .iter()
        .filter(|v| v.kind == ValueKind::Real)
        .collect();
    let other_kind = M::VARIABLES
        .iter()
        .find(|v| v.kind != ValueKind::Real)
        .map(|v| v.value_reference);
    let unknown = M::VARIABLES
        .iter()
        .map(|v| v.value_reference)
        .max()
        .unwrap_or(0)
        + 1;
    let mut compared = 0;
    for stage in STAGES {
        for v in &reals {
            for x in awkward(v.min, v.max) {
                compared += compare::<M>(stage, &[v.value_reference], &[x]);
            }
        }
        // several values in one call: a refused one leaves the others unset as well
        for pair in reals.windows(2) {
            let vrs = [pair[0].value_reference, pair[1].value_reference];
            for x in [0.5, f64::NAN, -1e300] {
                compared += compare::<M>(stage, &vrs, &[0.25, x]);
                compared += compare::<M>(stage, &vrs, &[x, 0.25]);
            }
        }
        for vr in [Some(unknown), other_kind, Some(u32::MAX)]
            .into_iter()
            .flatten()
        {
            compared += compare::<M>(stage, &[vr], &[1.0]);
            if let Some(first) = reals.first() {
                compared += compare::<M>(stage, &[first.value_reference, vr], &[1.0, 1.0]);
            }
        }
        compared += compare::<M>(stage, &[], &[]);
    }
    compared
}

#[test]
fn the_plants_real_sets_answer_alike_by_table_and_by_rules() {
    let compared = both_paths_agree_on::<fmu_plant::QuarterCar>();
    assert!(compared > 1000, "{compared} calls compared");
}

#[test]
fn the_controllers_real_sets_answer_alike_by_table_and_by_rules() {
    let compared = both_paths_agree_on::<fmu_controller::FuzzySmc>();
    assert!(compared > 1000, "{compared} calls compared");
}

#[test]
fn the_measures_real_sets_answer_alike_by_table_and_by_rules() {
    let compared = both_paths_agree_on::<fmu_measures::RunningMeasures>();
    assert!(compared > 100, "{compared} calls compared");
}
