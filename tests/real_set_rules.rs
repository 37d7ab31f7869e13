//! fmi2SetReal's fast path (`Instance::set_reals`, a table made once per instance) against
//! the general path every other set takes (`Instance::set_each`, which searches the variable
//! table and walks the rules of FMI 2.0 section 4.2.4 and the variables' min and max): on the
//! variable tables of all three models, in every state, for every Real variable and a set of
//! awkward values, both answer alike (the same status, or the same refusal word for word),
//! the instances are the same afterwards (their serialized FMU states, byte for byte), and the
//! table takes exactly the calls the general path allows. What the general path answers is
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

/// Everything the instance holds, as the bytes of its serialized FMU state (allowed in every
/// state a set may leave it in, where a get is not: in Instantiated a get is refused).
fn held<M: Model>(i: &mut Instance<M>) -> Vec<u8> {
    let handle = i.get_fmu_state(None).expect("a state is taken");
    let bytes = i
        .serialize_fmu_state(handle)
        .expect("a state is serialized");
    i.free_fmu_state(handle).expect("the state is freed");
    bytes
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
/// disagreement. Returns whether the table took the call (the general path answered Ok).
fn compare<M: Model>(stage: Stage, vrs: &[u32], values: &[f64]) -> bool {
    let mut fast = instance_at::<M>(stage);
    let mut general = instance_at::<M>(stage);
    let by_table = fast.real_set_admits(vrs, values);
    let fast_answer = outcome(fast.set_reals(vrs, values));
    let general_answer =
        outcome(general.set_each(ValueKind::Real, vrs, |k| Ok(Value::Real(values[k]))));
    let call = format!(
        "{}: set {vrs:?} to {values:?} in {stage:?}",
        M::MODEL_IDENTIFIER
    );
    assert_eq!(fast_answer, general_answer, "{call}");
    // the table takes every call the standard allows and no other
    assert_eq!(
        by_table,
        general_answer.is_ok(),
        "{call}: taken by the table"
    );
    assert!(
        held(&mut fast) == held(&mut general),
        "{call}: the instances differ afterwards"
    );
    by_table
}

/// How many calls were compared, and how many the table took.
#[derive(Default)]
struct Count {
    compared: usize,
    by_table: usize,
}

impl Count {
    fn add(&mut self, by_table: bool) {
        self.compared += 1;
        self.by_table += usize::from(by_table);
    }
}

fn both_paths_agree_on<M: Model>() -> Count {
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
    let mut count = Count::default();
    for stage in STAGES {
        for v in &reals {
            for x in awkward(v.min, v.max) {
                count.add(compare::<M>(stage, &[v.value_reference], &[x]));
            }
        }
        // several values in one call: a refused one leaves the others unset as well
        for pair in reals.windows(2) {
            let vrs = [pair[0].value_reference, pair[1].value_reference];
            for x in [0.5, f64::NAN, -1e300] {
                count.add(compare::<M>(stage, &vrs, &[0.25, x]));
                count.add(compare::<M>(stage, &vrs, &[x, 0.25]));
            }
        }
        for vr in [Some(unknown), other_kind, Some(u32::MAX)]
            .into_iter()
            .flatten()
        {
            count.add(compare::<M>(stage, &[vr], &[1.0]));
            if let Some(first) = reals.first() {
                count.add(compare::<M>(
                    stage,
                    &[first.value_reference, vr],
                    &[1.0, 1.0],
                ));
            }
        }
        count.add(compare::<M>(stage, &[], &[]));
    }
    count
}

/// Both kinds of call were met: some the table took, some it left to the general path.
fn check(count: Count, at_least: usize) {
    assert!(
        count.compared >= at_least,
        "{} calls compared",
        count.compared
    );
    assert!(
        count.by_table > 0 && count.by_table < count.compared,
        "{} of {} calls taken by the table",
        count.by_table,
        count.compared
    );
}

#[test]
fn the_plants_real_sets_answer_alike_by_table_and_by_rules() {
    check(both_paths_agree_on::<fmu_plant::QuarterCar>(), 1000);
}

#[test]
fn the_controllers_real_sets_answer_alike_by_table_and_by_rules() {
    check(both_paths_agree_on::<fmu_controller::FuzzySmc>(), 1000);
}

#[test]
fn the_measures_real_sets_answer_alike_by_table_and_by_rules() {
    check(both_paths_agree_on::<fmu_measures::RunningMeasures>(), 100);
}
