//! Random call sequences through the C ABI of both FMUs (proptest, fixed seed): calls in any
//! order with random arguments (valid and unknown value references, NaN, infinities, huge and
//! tiny values and steps, wrong communication points, NULL pointers, parameters set in the
//! wrong state). After every call:
//! - the status is Ok, Warning, Discard or Error, never Fatal or outside the enumeration;
//! - a call answered with fmi2Error changed nothing: the serialized FMU state taken before
//!   and after is byte-identical;
//! - after a successful step every Real output is finite.

mod common;

use common::snapshot;
use fmi2_description::{Causality, ValueKind};
use fmi2_import::{Fmu, Slave, Status};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, RngSeed, TestRunner};

#[derive(Debug, Clone)]
enum Op {
    SetupExperiment {
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    },
    EnterInitialization,
    ExitInitialization,
    Terminate,
    Reset,
    SetReal {
        slot: usize,
        value: f64,
    },
    SetRealMany {
        slots: Vec<usize>,
        value: f64,
    },
    GetReal {
        slot: usize,
    },
    SetInteger {
        slot: usize,
        value: i32,
    },
    SetBoolean {
        slot: usize,
        value: bool,
    },
    DoStep {
        on_time: bool,
        time: f64,
        h: f64,
    },
    InputDerivative {
        slot: usize,
        order: i32,
        value: f64,
    },
    SaveState,
    RestoreState,
    NullGet,
    NullSet,
    LastSuccessfulTime,
}

fn nasty_real() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -0.1f64..0.1,
        2 => -1e7f64..1e7,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(1e-300),
        1 => Just(0.0),
        1 => any::<f64>(),
    ]
}

fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => Just(1e-3),
        3 => 1e-6f64..0.05,
        1 => Just(0.0),
        1 => Just(-1e-3),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e300),
        1 => Just(1e-300),
    ]
}

/// Slots index a pool of value references: the FMU's own, then unknown ones.
const SLOTS: usize = 64;

fn op() -> impl Strategy<Value = Op> {
    let slot = 0..SLOTS;
    prop_oneof![
        1 => (proptest::option::of(prop_oneof![Just(1e-6), Just(0.0), Just(f64::NAN)]),
              prop_oneof![Just(0.0), Just(1.0), Just(f64::NAN)],
              proptest::option::of(prop_oneof![Just(10.0), Just(-1.0), Just(f64::INFINITY)]))
            .prop_map(|(tolerance, start, stop)| Op::SetupExperiment { tolerance, start, stop }),
        2 => Just(Op::EnterInitialization),
        2 => Just(Op::ExitInitialization),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        6 => (slot.clone(), nasty_real()).prop_map(|(slot, value)| Op::SetReal { slot, value }),
        1 => (proptest::collection::vec(0..SLOTS, 0..5), nasty_real())
            .prop_map(|(slots, value)| Op::SetRealMany { slots, value }),
        3 => slot.clone().prop_map(|slot| Op::GetReal { slot }),
        1 => (slot.clone(), any::<i32>()).prop_map(|(slot, value)| Op::SetInteger { slot, value }),
        1 => (slot.clone(), any::<bool>()).prop_map(|(slot, value)| Op::SetBoolean { slot, value }),
        8 => (prop::bool::weighted(0.85), -1.0f64..20.0, step_size())
            .prop_map(|(on_time, time, h)| Op::DoStep { on_time, time, h }),
        1 => (slot.clone(), -1i32..4, nasty_real())
            .prop_map(|(slot, order, value)| Op::InputDerivative { slot, order, value }),
        1 => Just(Op::SaveState),
        1 => Just(Op::RestoreState),
        1 => Just(Op::NullGet),
        1 => Just(Op::NullSet),
        1 => Just(Op::LastSuccessfulTime),
    ]
}

struct Pools {
    reals: Vec<u32>,
    integers: Vec<u32>,
    booleans: Vec<u32>,
    real_outputs: Vec<u32>,
}

fn pools(fmu: &Fmu) -> Pools {
    let of = |kind: ValueKind| -> Vec<u32> {
        let mut v: Vec<u32> = fmu
            .description
            .variables()
            .iter()
            .filter(|v| v.kind() == Some(kind))
            .map(|v| v.value_reference)
            .collect();
        // unknown references in the pool too
        v.extend([9_999, u32::MAX, 7_777]);
        v
    };
    Pools {
        reals: of(ValueKind::Real),
        integers: of(ValueKind::Integer),
        booleans: of(ValueKind::Boolean),
        real_outputs: fmu
            .description
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Output && v.kind() == Some(ValueKind::Real))
            .map(|v| v.value_reference)
            .collect(),
    }
}

fn status_of<T>(r: &Result<T, fmi2_import::ImportError>) -> Status {
    match r {
        Ok(_) => Status::Ok,
        Err(fmi2_import::ImportError::Call { status, .. }) => *status,
        Err(_) => Status::Error,
    }
}

#[derive(Default)]
struct Tally {
    sequences: u64,
    calls: u64,
    refused: u64,
    discarded: u64,
    steps: u64,
}

/// Runs one sequence on a fresh instance; Err describes the first violation.
fn run_sequence(
    fmu: &Fmu,
    pools: &Pools,
    initialised: bool,
    ops: &[Op],
    tally: &mut Tally,
) -> Result<(), String> {
    let mut s: Slave = fmu
        .instantiate("random", true)
        .map_err(|e| format!("instantiate: {e}"))?;
    let mut time = 0.0f64;
    if initialised {
        // most sequences start from a running instance, so that stepping gets exercised
        s.setup_experiment(None, 0.0, None)
            .and_then(|_| s.enter_initialization_mode())
            .and_then(|_| s.exit_initialization_mode())
            .map_err(|e| format!("initialisation: {e}"))?;
    }
    let mut saved = None;
    for (i, op) in ops.iter().enumerate() {
        let before = snapshot_if_possible(&mut s);
        s.take_log();
        if std::env::var_os("TRACE").is_some() {
            eprintln!("call {i}: {op:?} at t = {time}");
        }
        let started = std::time::Instant::now();
        let status = apply(&mut s, pools, op, &mut time, &mut saved);
        let elapsed = started.elapsed().as_secs_f64();
        if elapsed > 0.5 {
            eprintln!("slow call ({elapsed:.2} s): {op:?} -> {status:?}");
        }
        tally.calls += 1;
        match status {
            Status::Ok | Status::Warning => {}
            Status::Discard => tally.discarded += 1,
            Status::Error => {
                tally.refused += 1;
                if let Some(before) = before {
                    let after = snapshot_if_possible(&mut s);
                    if after.as_ref() != Some(&before) {
                        return Err(format!(
                            "call {i} {op:?} answered Error but changed the state"
                        ));
                    }
                }
            }
            other => return Err(format!("call {i} {op:?} answered {other:?}")),
        }
        if matches!(op, Op::DoStep { .. }) && matches!(status, Status::Ok | Status::Warning) {
            tally.steps += 1;
            let mut values = vec![0.0; pools.real_outputs.len()];
            s.get_real(&pools.real_outputs, &mut values)
                .map_err(|e| format!("call {i}: outputs unreadable after a step: {e}"))?;
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "call {i} {op:?}: output vr {} is {} after a successful step",
                    pools.real_outputs[k], values[k]
                ));
            }
        }
    }
    if let Some(state) = saved.take() {
        let _ = s.free_state(state);
    }
    tally.sequences += 1;
    Ok(())
}

fn snapshot_if_possible(s: &mut Slave) -> Option<Vec<u8>> {
    let state = s.get_state().ok()?;
    let bytes = s.serialize_state(&state).ok();
    let _ = s.free_state(state);
    bytes
}

fn pick(pool: &[u32], slot: usize) -> u32 {
    pool[slot % pool.len()]
}

fn apply(
    s: &mut Slave,
    pools: &Pools,
    op: &Op,
    time: &mut f64,
    saved: &mut Option<fmi2_import::FmuState>,
) -> Status {
    match op {
        Op::SetupExperiment {
            tolerance,
            start,
            stop,
        } => {
            let r = s.setup_experiment(*tolerance, *start, *stop);
            if r.is_ok() {
                *time = *start;
            }
            status_of(&r)
        }
        Op::EnterInitialization => status_of(&s.enter_initialization_mode()),
        Op::ExitInitialization => status_of(&s.exit_initialization_mode()),
        Op::Terminate => status_of(&s.terminate()),
        Op::Reset => {
            let r = s.reset();
            if r.is_ok() {
                *time = 0.0;
            }
            status_of(&r)
        }
        Op::SetReal { slot, value } => {
            status_of(&s.set_real(&[pick(&pools.reals, *slot)], &[*value]))
        }
        Op::SetRealMany { slots, value } => {
            let vrs: Vec<u32> = slots.iter().map(|k| pick(&pools.reals, *k)).collect();
            let values = vec![*value; vrs.len()];
            status_of(&s.set_real(&vrs, &values))
        }
        Op::GetReal { slot } => {
            let mut v = [0.0];
            status_of(&s.get_real(&[pick(&pools.reals, *slot)], &mut v))
        }
        Op::SetInteger { slot, value } => {
            status_of(&s.set_integer(&[pick(&pools.integers, *slot)], &[*value]))
        }
        Op::SetBoolean { slot, value } => {
            status_of(&s.set_boolean(&[pick(&pools.booleans, *slot)], &[*value]))
        }
        Op::DoStep {
            on_time,
            time: t,
            h,
        } => {
            let at = if *on_time { *time } else { *t };
            let r = s.do_step(at, *h);
            if r.is_ok() {
                *time = at + h;
            }
            status_of(&r)
        }
        Op::InputDerivative { slot, order, value } => status_of(&s.set_real_input_derivatives(
            &[pick(&pools.reals, *slot)],
            &[*order],
            &[*value],
        )),
        Op::SaveState => {
            let r = s.get_state();
            let status = status_of(&r);
            if let Ok(state) = r {
                if let Some(old) = saved.replace(state) {
                    let _ = s.free_state(old);
                }
            }
            status
        }
        Op::RestoreState => match saved.as_ref() {
            Some(state) => status_of(&s.set_state(state)),
            None => Status::Ok,
        },
        Op::NullGet => {
            let (c, f) = s.raw();
            let vr = pools.reals[0];
            // SAFETY: a NULL output array with n = 1: the FMU must refuse before writing.
            fmi2_import::status_from_code(unsafe { (f.get_real)(c, &vr, 1, std::ptr::null_mut()) })
        }
        Op::NullSet => {
            let (c, f) = s.raw();
            let one = [1.0f64];
            // SAFETY: a NULL value-reference array with n = 1: the FMU must refuse before reading.
            fmi2_import::status_from_code(unsafe {
                (f.set_real)(c, std::ptr::null(), 1, one.as_ptr())
            })
        }
        Op::LastSuccessfulTime => {
            let r = s.last_successful_time();
            status_of(&r)
        }
    }
}

fn check_fmu(model_identifier: &str, cases: u32, seed: u64) {
    let fmu = Fmu::load(
        &active_suspension::package::fmu_path(model_identifier).expect("our FMUs are written"),
    )
    .unwrap_or_else(|e| panic!("{e} (run `cargo run --release -- package` first)"));
    let pools = pools(&fmu);
    let config = Config {
        cases,
        failure_persistence: None,
        rng_algorithm: RngAlgorithm::ChaCha,
        rng_seed: RngSeed::Fixed(seed),
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let tally = std::cell::RefCell::new(Tally::default());
    let sequences = (
        prop::bool::weighted(0.7),
        proptest::collection::vec(op(), 1..40),
    );
    let result = runner.run(&sequences, |(initialised, ops)| {
        run_sequence(&fmu, &pools, initialised, &ops, &mut tally.borrow_mut())
            .map_err(TestCaseError::fail)
    });
    let t = tally.borrow();
    println!(
        "{model_identifier}: {} sequences, {} calls ({} refused with fmi2Error and unchanged, {} discarded), {} successful steps with finite outputs",
        t.sequences, t.calls, t.refused, t.discarded, t.steps
    );
    if let Err(e) = result {
        panic!("{model_identifier}: {e}");
    }
}

#[test]
fn random_sequences_plant() {
    check_fmu(
        "QuarterCarPlant",
        std::env::var("CASES")
            .ok()
            .and_then(|c| c.parse().ok())
            .unwrap_or(1500),
        0x5eed_0001,
    );
}

#[test]
fn random_sequences_controller() {
    check_fmu(
        "FuzzySmcController",
        std::env::var("CASES")
            .ok()
            .and_then(|c| c.parse().ok())
            .unwrap_or(1500),
        0x5eed_0002,
    );
}

#[test]
fn random_sequences_measures() {
    check_fmu(
        "SuspensionMeasures",
        std::env::var("CASES")
            .ok()
            .and_then(|c| c.parse().ok())
            .unwrap_or(500),
        0x5eed_0003,
    );
}

#[test]
fn snapshot_helper_is_deterministic() {
    // the comparison above relies on equal state giving equal bytes
    let fmu = common::plant();
    let mut s = common::initialized(&fmu, "snap", &[], &[]);
    assert_eq!(snapshot(&mut s), snapshot(&mut s));
}

/// Found by the sequences above: fmi2DoStep with h = 1e300 kept the caller busy for minutes
/// (10^7 internal steps of a bouncing car). It must answer Discard with advice instead, and
/// the instance must stay at the step's start.
#[test]
fn an_impossibly_long_step_is_discarded_with_advice() {
    let fmu = common::plant();
    let mut s = fmu.instantiate("long", true).expect("instantiates");
    s.setup_experiment(None, 0.0, None).expect("setup");
    s.set_real(&[common::vr(&fmu, "initial_body_position")], &[0.01])
        .expect("parameter");
    s.enter_initialization_mode().expect("enter");
    s.exit_initialization_mode().expect("exit");
    let before = snapshot(&mut s);
    s.take_log();
    let result = s.do_step(0.0, 1e300);
    let Err(fmi2_import::ImportError::Call { status, .. }) = &result else {
        panic!("expected Discard, got {result:?}");
    };
    assert_eq!(*status, Status::Discard);
    let log = s.take_log();
    assert!(
        log.iter()
            .any(|r| r.message.contains("shorter communication steps")),
        "{log:?}"
    );
    assert_eq!(s.last_successful_time().ok(), Some(0.0));
    // the state is that of the step's start; only the state machine moved to StepFailed
    let restored = s.deserialize_state(&before).expect("own state");
    s.set_state(&restored).expect("restores from StepFailed");
    s.free_state(restored).expect("frees");
    s.do_step(0.0, 1e-3).expect("steps normally again");
}

/// Serialized FMU states of both FMUs, damaged at random (bit flips, overwritten bytes,
/// truncation, extension, random buffers): each is refused with fmi2Error, never read out of
/// bounds, and the instance is unchanged and still restores its genuine state.
#[test]
fn damaged_serialized_states_are_refused() {
    for (id, seed) in [
        ("QuarterCarPlant", 11u64),
        ("FuzzySmcController", 12),
        ("SuspensionMeasures", 13),
    ] {
        let fmu =
            Fmu::load(&active_suspension::package::fmu_path(id).expect("our FMUs are written"))
                .unwrap_or_else(|e| panic!("{e}"));
        let mut slave = fmu.instantiate("fuzz", true).expect("instantiates");
        slave.setup_experiment(None, 0.0, None).expect("setup");
        slave.enter_initialization_mode().expect("enter");
        slave.exit_initialization_mode().expect("exit");
        slave.do_step(0.0, 1e-3).expect("steps");
        let genuine = snapshot(&mut slave);
        let cell = std::cell::RefCell::new(slave);
        let config = Config {
            cases: 2000,
            failure_persistence: None,
            rng_algorithm: RngAlgorithm::ChaCha,
            rng_seed: RngSeed::Fixed(seed),
            ..Config::default()
        };
        let damage = prop_oneof![
            (0..genuine.len() * 8).prop_map(Damage::FlipBit),
            (0..genuine.len(), any::<u8>()).prop_map(|(i, b)| Damage::Overwrite(i, b)),
            (0..genuine.len()).prop_map(Damage::Truncate),
            proptest::collection::vec(any::<u8>(), 1..64).prop_map(Damage::Extend),
            proptest::collection::vec(any::<u8>(), 0..512).prop_map(Damage::Random),
        ];
        let refused = std::cell::Cell::new(0u32);
        let mut runner = TestRunner::new(config);
        let result = runner.run(&damage, |d| {
            let bytes = d.apply(&genuine);
            if bytes == genuine {
                return Ok(());
            }
            let mut s = cell.borrow_mut();
            match s.deserialize_state(&bytes) {
                Ok(state) => {
                    let _ = s.free_state(state);
                    Err(TestCaseError::fail(format!("{d:?} was accepted")))
                }
                Err(_) => {
                    refused.set(refused.get() + 1);
                    prop_assert_eq!(&snapshot(&mut s), &genuine);
                    Ok(())
                }
            }
        });
        if let Err(e) = result {
            panic!("{id}: {e}");
        }
        let mut s = cell.into_inner();
        let restored = s.deserialize_state(&genuine).expect("the genuine state");
        s.set_state(&restored).expect("restores");
        s.free_state(restored).expect("frees");
        println!("{id}: {} damaged serialized states refused", refused.get());
    }
}

#[derive(Debug, Clone)]
enum Damage {
    FlipBit(usize),
    Overwrite(usize, u8),
    Truncate(usize),
    Extend(Vec<u8>),
    Random(Vec<u8>),
}

impl Damage {
    fn apply(&self, genuine: &[u8]) -> Vec<u8> {
        let mut b = genuine.to_vec();
        match self {
            Damage::FlipBit(i) => b[i / 8] ^= 1 << (i % 8),
            Damage::Overwrite(i, v) => b[*i] = *v,
            Damage::Truncate(n) => b.truncate(*n),
            Damage::Extend(extra) => b.extend_from_slice(extra),
            Damage::Random(r) => b = r.clone(),
        }
        b
    }
}
