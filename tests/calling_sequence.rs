//! Every exported function of the three FMUs, called through the C ABI in every state an
//! instance can reach, against the table of FMI 2.0 section 4.2.4 (transcribed below from the
//! standard, not taken from the FMU's code). A call the table forbids must answer fmi2Error
//! with a logged message and leave the instance's state exactly as it was.
//!
//! Reachable through the C ABI: Instantiated, InitializationMode, StepComplete, StepFailed
//! (a step the plant's integrator cannot complete, or the measures FMU cannot measure; the
//! controller's step is solved in closed
//! form and never fails, so it has no StepFailed), Terminated. StepInProgress and StepCanceled do not
//! exist for a synchronous FMU; Error and Fatal are reached only by internal faults, which
//! the layer's own tests provoke with a model that panics (fmi2-export/src/tests.rs).
#![allow(clippy::unwrap_used)] // test code: a failed unwrap is a failed test

mod common;

use common::*;
use fmi2_import::{Fmu, Slave};
use fmi2_sys::*;
use std::ffi::CString;

#[derive(Debug, Clone, Copy, PartialEq)]
enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
}

const STATES: [State; 5] = [
    State::Instantiated,
    State::InitializationMode,
    State::StepComplete,
    State::StepFailed,
    State::Terminated,
];

/// What a call must return when the table allows it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Allowed {
    Ok,
    /// Allowed, but a capability this FMU declares absent: fmi2Error naming the capability.
    NotProvided,
    /// Status inquiries about asynchronous steps, which this FMU never has.
    Discard,
}

/// One FMU under test: the variables the drivers use and what it declares.
struct Subject {
    fmu: Fmu,
    /// a Real input
    input: &'static str,
    /// a Boolean parameter that may be set before initialisation; without one the Boolean
    /// calls pass an empty array, which the table governs all the same
    boolean: Option<&'static str>,
    /// a Real output
    output: &'static str,
    /// canInterpolateInputs
    input_derivatives: bool,
    /// how to make a step fail, where one can
    fail_a_step: Option<fn(&Subject, &mut Slave)>,
}

fn subjects() -> Vec<Subject> {
    vec![
        Subject {
            fmu: plant(),
            input: "road.elevation",
            boolean: Some("actuator_enabled"),
            output: "body.position",
            input_derivatives: true,
            fail_a_step: Some(|subject, s| {
                // A road 1e300 m high cannot be integrated: the step is discarded.
                s.set_real(&[vr(&subject.fmu, "road.elevation")], &[1e300])
                    .unwrap();
                let err = s
                    .do_step(1e-3, 1e-3)
                    .expect_err("an absurd road must fail the step");
                assert!(err.to_string().contains("Discard"), "{err}");
            }),
        },
        Subject {
            fmu: Fmu::load(
                &active_suspension::package::fmu_path("FuzzySmcController")
                    .expect("our FMUs are written"),
            )
            .unwrap_or_else(|e| panic!("{e}")),
            input: "body.position",
            boolean: Some("command_override.enabled"),
            output: "valve.current",
            input_derivatives: false,
            fail_a_step: None,
        },
        Subject {
            fmu: Fmu::load(
                &active_suspension::package::fmu_path("SuspensionMeasures")
                    .expect("our FMUs are written"),
            )
            .unwrap_or_else(|e| panic!("{e}")),
            input: "body.acceleration",
            boolean: None,
            output: "rms_body_acceleration",
            input_derivatives: false,
            fail_a_step: Some(|subject, s| {
                // an acceleration whose square overflows cannot be measured: discarded
                s.set_real(&[vr(&subject.fmu, "body.acceleration")], &[1e300])
                    .unwrap();
                let err = s
                    .do_step(1e-3, 1e-3)
                    .expect_err("an unmeasurable input must fail the step");
                assert!(err.to_string().contains("Discard"), "{err}");
            }),
        },
    ]
}

impl Subject {
    fn states(&self) -> Vec<State> {
        STATES
            .into_iter()
            .filter(|s| *s != State::StepFailed || self.fail_a_step.is_some())
            .collect()
    }
}

/// (function, states where FMI 2.0 allows it, result when allowed). Columns of the standard's
/// table: instantiated, initializationMode, stepComplete, stepFailed, terminated.
fn table(subject: &Subject) -> Vec<(&'static str, Vec<State>, Allowed)> {
    use State::*;
    let all = STATES.to_vec();
    let after_init = vec![InitializationMode, StepComplete, StepFailed, Terminated];
    let stepping = vec![StepComplete, StepFailed, Terminated];
    vec![
        ("fmi2SetDebugLogging", all.clone(), Allowed::Ok),
        ("fmi2SetupExperiment", vec![Instantiated], Allowed::Ok),
        (
            "fmi2EnterInitializationMode",
            vec![Instantiated],
            Allowed::Ok,
        ),
        (
            "fmi2ExitInitializationMode",
            vec![InitializationMode],
            Allowed::Ok,
        ),
        ("fmi2Terminate", vec![StepComplete, StepFailed], Allowed::Ok),
        ("fmi2Reset", all.clone(), Allowed::Ok),
        ("fmi2GetReal", after_init.clone(), Allowed::Ok),
        ("fmi2GetInteger", after_init.clone(), Allowed::Ok),
        ("fmi2GetBoolean", after_init.clone(), Allowed::Ok),
        ("fmi2GetString", after_init.clone(), Allowed::Ok),
        (
            "fmi2SetReal",
            vec![Instantiated, InitializationMode, StepComplete],
            Allowed::Ok,
        ),
        (
            "fmi2SetInteger",
            vec![Instantiated, InitializationMode, StepComplete],
            Allowed::Ok,
        ),
        (
            "fmi2SetBoolean",
            // a fixed Boolean parameter is settable only before initialisation ends; an empty
            // array follows the state table alone, like SetInteger's
            if subject.boolean.is_some() {
                vec![Instantiated, InitializationMode]
            } else {
                vec![Instantiated, InitializationMode, StepComplete]
            },
            Allowed::Ok,
        ),
        (
            "fmi2SetString",
            vec![Instantiated, InitializationMode, StepComplete],
            Allowed::Ok,
        ),
        ("fmi2GetFMUstate", all.clone(), Allowed::Ok),
        ("fmi2SetFMUstate", all.clone(), Allowed::Ok),
        ("fmi2FreeFMUstate", all.clone(), Allowed::Ok),
        ("fmi2SerializedFMUstateSize", all.clone(), Allowed::Ok),
        ("fmi2SerializeFMUstate", all.clone(), Allowed::Ok),
        ("fmi2DeSerializeFMUstate", all.clone(), Allowed::Ok),
        (
            "fmi2GetDirectionalDerivative",
            after_init.clone(),
            Allowed::NotProvided,
        ),
        (
            "fmi2SetRealInputDerivatives",
            vec![Instantiated, InitializationMode, StepComplete],
            if subject.input_derivatives {
                Allowed::Ok
            } else {
                Allowed::NotProvided
            },
        ),
        (
            "fmi2GetRealOutputDerivatives",
            stepping.clone(),
            Allowed::NotProvided,
        ),
        ("fmi2DoStep", vec![StepComplete], Allowed::Ok),
        ("fmi2CancelStep", vec![], Allowed::Ok),
        ("fmi2GetStatus", stepping.clone(), Allowed::Discard),
        ("fmi2GetRealStatus", stepping.clone(), Allowed::Ok),
        ("fmi2GetIntegerStatus", stepping.clone(), Allowed::Discard),
        ("fmi2GetBooleanStatus", stepping.clone(), Allowed::Ok),
        ("fmi2GetStringStatus", stepping, Allowed::Discard),
    ]
}

fn drive_to(subject: &Subject, state: State) -> Slave {
    let fmu = &subject.fmu;
    let mut s = fmu.instantiate("table", false).unwrap();
    if state == State::Instantiated {
        return s;
    }
    s.setup_experiment(None, 0.0, None).unwrap();
    s.enter_initialization_mode().unwrap();
    if state == State::InitializationMode {
        return s;
    }
    s.exit_initialization_mode().unwrap();
    s.set_real(&[vr(fmu, subject.input)], &[0.01]).unwrap();
    s.do_step(0.0, 1e-3).unwrap();
    match state {
        State::StepFailed => {
            let fail = subject
                .fail_a_step
                .expect("StepFailed is only asked of FMUs that can fail a step");
            fail(subject, &mut s);
        }
        State::Terminated => {
            s.terminate().unwrap();
        }
        _ => {}
    }
    s
}

/// Calls `function` with valid arguments; returns its status.
fn call(subject: &Subject, s: &mut Slave, function: &str) -> Fmi2Status {
    let fmu = &subject.fmu;
    let road = vr(fmu, subject.input);
    let (enabled, booleans) = match subject.boolean {
        Some(name) => (vr(fmu, name), 1),
        None => (0, 0),
    };
    let output = vr(fmu, subject.output);
    // States for Set/Free/Serialize are taken first, where the table allows it everywhere.
    let mut own_state: Fmi2FmuState = std::ptr::null_mut();
    let mut serialized: Vec<u8> = Vec::new();
    {
        let (c, f) = s.raw();
        // SAFETY: valid component and writable out-pointer.
        unsafe {
            if (f.get_fmu_state)(c, &mut own_state) == FMI2_OK {
                let mut size = 0usize;
                (f.serialized_fmu_state_size)(c, own_state, &mut size);
                serialized = vec![0u8; size];
                (f.serialize_fmu_state)(
                    c,
                    own_state,
                    serialized.as_mut_ptr() as *mut Fmi2Byte,
                    size,
                );
            }
        }
    }
    let (c, f) = s.raw();
    let category = CString::new("logEvents").unwrap();
    let categories = [category.as_ptr()];
    let mut reals = [0.0f64; 1];
    let mut ints = [0i32; 1];
    let mut strings: [Fmi2String; 1] = [std::ptr::null()];
    let mut status_out: Fmi2Status = 0;
    let mut new_state: Fmi2FmuState = std::ptr::null_mut();
    let mut size = 0usize;
    let order = [1i32];
    let value = [0.5f64];
    let enabled_value = [FMI2_TRUE];
    // SAFETY: every pointer is valid for the element counts given.
    let status = unsafe {
        match function {
            "fmi2SetDebugLogging" => (f.set_debug_logging)(c, FMI2_TRUE, 1, categories.as_ptr()),
            "fmi2SetupExperiment" => (f.setup_experiment)(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            "fmi2EnterInitializationMode" => (f.enter_initialization_mode)(c),
            "fmi2ExitInitializationMode" => (f.exit_initialization_mode)(c),
            "fmi2Terminate" => (f.terminate)(c),
            "fmi2Reset" => (f.reset)(c),
            "fmi2GetReal" => (f.get_real)(c, &output, 1, reals.as_mut_ptr()),
            "fmi2GetInteger" => (f.get_integer)(c, &output, 0, ints.as_mut_ptr()),
            "fmi2GetBoolean" => (f.get_boolean)(c, &enabled, booleans, ints.as_mut_ptr()),
            "fmi2GetString" => (f.get_string)(c, &output, 0, strings.as_mut_ptr()),
            "fmi2SetReal" => (f.set_real)(c, &road, 1, value.as_ptr()),
            "fmi2SetInteger" => (f.set_integer)(c, &road, 0, ints.as_ptr()),
            "fmi2SetBoolean" => (f.set_boolean)(c, &enabled, booleans, enabled_value.as_ptr()),
            "fmi2SetString" => (f.set_string)(c, &road, 0, strings.as_ptr()),
            "fmi2GetFMUstate" => (f.get_fmu_state)(c, &mut new_state),
            "fmi2SetFMUstate" => (f.set_fmu_state)(c, own_state),
            "fmi2FreeFMUstate" => (f.free_fmu_state)(c, &mut own_state),
            "fmi2SerializedFMUstateSize" => (f.serialized_fmu_state_size)(c, own_state, &mut size),
            "fmi2SerializeFMUstate" => (f.serialize_fmu_state)(
                c,
                own_state,
                serialized.as_mut_ptr() as *mut Fmi2Byte,
                serialized.len(),
            ),
            "fmi2DeSerializeFMUstate" => (f.deserialize_fmu_state)(
                c,
                serialized.as_ptr() as *const Fmi2Byte,
                serialized.len(),
                &mut new_state,
            ),
            "fmi2GetDirectionalDerivative" => (f.get_directional_derivative)(
                c,
                &road,
                1,
                &output,
                1,
                value.as_ptr(),
                reals.as_mut_ptr(),
            ),
            "fmi2SetRealInputDerivatives" => {
                (f.set_real_input_derivatives)(c, &road, 1, order.as_ptr(), value.as_ptr())
            }
            "fmi2GetRealOutputDerivatives" => {
                (f.get_real_output_derivatives)(c, &output, 1, order.as_ptr(), reals.as_mut_ptr())
            }
            "fmi2DoStep" => {
                let mut t = 0.0;
                (f.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t);
                (f.do_step)(c, t, 1e-3, FMI2_TRUE)
            }
            "fmi2CancelStep" => (f.cancel_step)(c),
            "fmi2GetStatus" => (f.get_status)(c, FMI2_DO_STEP_STATUS, &mut status_out),
            "fmi2GetRealStatus" => {
                (f.get_real_status)(c, FMI2_LAST_SUCCESSFUL_TIME, reals.as_mut_ptr())
            }
            "fmi2GetIntegerStatus" => {
                (f.get_integer_status)(c, FMI2_DO_STEP_STATUS, ints.as_mut_ptr())
            }
            "fmi2GetBooleanStatus" => (f.get_boolean_status)(c, FMI2_TERMINATED, ints.as_mut_ptr()),
            "fmi2GetStringStatus" => {
                (f.get_string_status)(c, FMI2_PENDING_STATUS, strings.as_mut_ptr())
            }
            other => panic!("no driver for {other}"),
        }
    };
    status
}

fn state_changing(function: &str) -> bool {
    matches!(
        function,
        "fmi2SetupExperiment"
            | "fmi2EnterInitializationMode"
            | "fmi2ExitInitializationMode"
            | "fmi2Terminate"
            | "fmi2Reset"
            | "fmi2SetReal"
            | "fmi2SetBoolean"
            | "fmi2DoStep"
            | "fmi2SetRealInputDerivatives"
    )
}

#[test]
fn every_function_in_every_reachable_state_answers_as_the_standard_allows() {
    let mut checked = 0;
    for subject in subjects() {
        for (function, allowed_in, when_allowed) in table(&subject) {
            for state in subject.states() {
                let mut s = drive_to(&subject, state);
                let before = snapshot(&mut s);
                s.take_log();
                let status = call(&subject, &mut s, function);
                let log = s.take_log();
                let allowed = allowed_in.contains(&state);
                let context = format!(
                    "{}: {function} in {state:?}: status {status}, log {log:?}",
                    subject.fmu.model_name()
                );
                if allowed {
                    match when_allowed {
                        Allowed::Ok => {
                            assert!(status == FMI2_OK || status == FMI2_WARNING, "{context}")
                        }
                        Allowed::Discard => assert_eq!(status, FMI2_DISCARD, "{context}"),
                        Allowed::NotProvided => {
                            assert_eq!(status, FMI2_ERROR, "{context}");
                            assert!(
                                log.iter().any(|r| r.message.contains("declares")),
                                "{context}"
                            );
                        }
                    }
                } else {
                    assert_eq!(status, FMI2_ERROR, "{context}");
                    assert!(
                        log.iter()
                            .any(|r| r.message.contains(" in state ")
                                && r.category == "logStatusError"),
                        "{context}"
                    );
                }
                if !allowed || !state_changing(function) {
                    assert_eq!(
                        before,
                        snapshot(&mut s),
                        "{context}: the instance's state changed"
                    );
                }
                checked += 1;
            }
        }
    }
    // plant and measures: 30 functions x 5 states; controller: 30 x 4 (no StepFailed)
    assert_eq!(checked, 30 * 5 + 30 * 4 + 30 * 5);
}

#[test]
fn free_instance_is_accepted_in_every_reachable_state() {
    for subject in subjects() {
        for state in subject.states() {
            let s = drive_to(&subject, state);
            let (c, f) = s.raw();
            // SAFETY: the component is live; it is freed exactly once here and `s` is forgotten
            // so that its Drop does not free it again.
            unsafe { (f.free_instance)(c) };
            let log = s.take_log();
            assert!(
                log.iter().all(|r| r.category != "logStatusError"),
                "{state:?}: {log:?}"
            );
            std::mem::forget(s);
        }
    }
}

#[test]
fn reset_returns_a_used_instance_to_a_fresh_one() {
    for subject in subjects() {
        let fmu = &subject.fmu;
        for state in subject.states() {
            let mut s = drive_to(&subject, state);
            s.reset().unwrap();
            let fresh = {
                let mut f = fmu.instantiate("fresh", false).unwrap();
                snapshot(&mut f)
            };
            assert_eq!(snapshot(&mut s), fresh, "after reset from {state:?}");
            // and it runs again
            s.setup_experiment(None, 0.0, None).unwrap();
            s.enter_initialization_mode().unwrap();
            s.exit_initialization_mode().unwrap();
            s.do_step(0.0, 1e-3).unwrap();
        }
    }
}
