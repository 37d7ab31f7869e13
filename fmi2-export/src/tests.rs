//! The states that our FMUs reach only through faults (StepFailed, Error), provoked with a
//! small model that fails or panics on request.

use crate::instance::{Instance, LogSink, Status, Value};
use crate::state_machine::FmiState;
use crate::*;
use serde::{Deserialize, Serialize};
use std::sync::{Arc, Mutex};

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Vars {
    input: f64,
    output: f64,
    /// 0: integrate, 1: fail the step, 2: panic in the step.
    mode: i32,
    /// How many times `initialize` ran on these variables.
    initialisations: f64,
}

impl VariableStore for Vars {
    fn get_real(&self, vr: u32) -> Option<f64> {
        match vr {
            0 => Some(self.input),
            1 => Some(self.output),
            3 => Some(self.initialisations),
            // a look-up that panics, as a hand-written store may
            4 => panic!("a read that panics"),
            _ => None,
        }
    }
    fn set_real(&mut self, vr: u32, value: f64) -> bool {
        match vr {
            0 => {
                self.input = value;
                true
            }
            _ => false,
        }
    }
    fn get_integer(&self, vr: u32) -> Option<i32> {
        (vr == 2).then_some(self.mode)
    }
    fn set_integer(&mut self, vr: u32, value: i32) -> bool {
        if vr == 2 {
            self.mode = value;
        }
        vr == 2
    }
    fn get_boolean(&self, _: u32) -> Option<bool> {
        None
    }
    fn set_boolean(&mut self, _: u32, _: bool) -> bool {
        false
    }
    fn get_string(&self, _: u32) -> Option<&str> {
        None
    }
    fn set_string(&mut self, _: u32, _: &str) -> bool {
        false
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct Integrator {
    x: f64,
}

static VARS: &[VariableInfo] = &[
    VariableInfo {
        name: "u",
        value_reference: 0,
        kind: ValueKind::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: None,
        min: None,
        max: None,
    },
    VariableInfo {
        name: "y",
        value_reference: 1,
        kind: ValueKind::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Some(Initial::Calculated),
        min: None,
        max: None,
    },
    VariableInfo {
        name: "initialisations",
        value_reference: 3,
        kind: ValueKind::Real,
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Some(Initial::Calculated),
        min: None,
        max: None,
    },
    VariableInfo {
        name: "mode",
        value_reference: 2,
        kind: ValueKind::Integer,
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: Some(Initial::Exact),
        min: Some(0.0),
        max: Some(2.0),
    },
];

impl Model for Integrator {
    type Variables = Vars;
    const MODEL_IDENTIFIER: &'static str = "Integrator";
    const GUID: &'static str = "{test}";
    const VARIABLES: &'static [VariableInfo] = VARS;
    const LOG_CATEGORIES: &'static [&'static str] = &[
        "logEvents",
        "logStatusWarning",
        "logStatusDiscard",
        "logStatusError",
        "logStatusFatal",
        "logCalls",
    ];
    const CAN_INTERPOLATE_INPUTS: bool = true;

    fn new() -> Self {
        Integrator { x: 0.0 }
    }
    fn initialize(
        &mut self,
        vars: &mut Vars,
        _: &Experiment,
        _: &mut ModelLog,
    ) -> Result<(), String> {
        self.x = 0.0;
        vars.initialisations += 1.0;
        self.update_outputs(vars);
        Ok(())
    }
    fn update_outputs(&mut self, vars: &mut Vars) {
        vars.output = self.x;
    }
    fn do_step(
        &mut self,
        vars: &mut Vars,
        step: &Step,
        _: &mut ModelLog,
    ) -> Result<(), StepFailure> {
        // x' = u(t) with u(t) = u + u' (t - t0): exact for a linear input.
        let slope = step.input_derivatives.get(0);
        let x = self.x + vars.input * step.size + 0.5 * slope * step.size * step.size;
        match vars.mode {
            1 => Err(StepFailure {
                message: "asked to fail".into(),
            }),
            2 => panic!("asked to panic"),
            _ => {
                self.x = x;
                Ok(())
            }
        }
    }
}

#[derive(Clone, Default)]
struct Collect(Arc<Mutex<Vec<(Status, String, String)>>>);

impl LogSink for Collect {
    fn log(&self, status: Status, category: &str, message: &str) {
        self.0
            .lock()
            .unwrap()
            .push((status, category.into(), message.into()));
    }
}

fn stepping() -> (Instance<Integrator>, Collect) {
    let log = Collect::default();
    let mut i = Instance::<Integrator>::new("t", "{test}", false, Box::new(log.clone())).unwrap();
    i.setup_experiment(Experiment::default()).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    (i, log)
}

fn output(i: &mut Instance<Integrator>) -> f64 {
    i.get(ValueKind::Real, &[1], |v, r| v.get_real(r)).unwrap()[0]
}

#[test]
fn a_read_in_initialisation_mode_sees_the_initial_state_and_leaves_the_instance_as_it_was() {
    let log = Collect::default();
    let mut i = Instance::<Integrator>::new("t", "{test}", false, Box::new(log)).unwrap();
    i.setup_experiment(Experiment::default()).unwrap();
    i.enter_initialization_mode().unwrap();
    let read = |i: &mut Instance<Integrator>| {
        let mut out = [f64::NAN; 3];
        i.get_into(ValueKind::Real, &[0, 1, 3], &mut out, |v, r| v.get_real(r))
            .unwrap();
        out
    };
    i.set(ValueKind::Real, &[0], &[Value::Real(3.0)]).unwrap();
    // each read initialises a copy of the instance as it is: once, whatever came before
    assert_eq!(read(&mut i), [3.0, 0.0, 1.0]);
    assert_eq!(read(&mut i), [3.0, 0.0, 1.0]);
    assert_eq!(i.state(), FmiState::InitializationMode);
    i.set(ValueKind::Real, &[0], &[Value::Real(4.0)]).unwrap();
    assert_eq!(read(&mut i), [4.0, 0.0, 1.0]);
    let unknown = i
        .get_into(ValueKind::Real, &[0, 9], &mut [0.0; 2], |v, r| {
            v.get_real(r)
        })
        .unwrap_err();
    assert!(unknown.message.contains("9"), "{}", unknown.message);
    assert_eq!(
        read(&mut i),
        [4.0, 0.0, 1.0],
        "a refused read changes nothing"
    );
    i.exit_initialization_mode().unwrap();
    assert_eq!(read(&mut i), [4.0, 0.0, 1.0]);
}

#[test]
fn a_failed_step_is_discarded_keeps_the_state_and_allows_what_the_standard_allows() {
    let (mut i, log) = stepping();
    i.set(ValueKind::Real, &[0], &[Value::Real(2.0)]).unwrap();
    i.do_step(0.0, 0.5).unwrap();
    assert_eq!(output(&mut i), 1.0);
    i.set(ValueKind::Integer, &[2], &[Value::Integer(1)])
        .unwrap();
    let refusal = i.do_step(0.5, 0.5).unwrap_err();
    assert_eq!(refusal.status, Status::Discard);
    assert_eq!(i.state(), FmiState::StepFailed);
    assert_eq!(i.last_successful_time().unwrap(), 0.5);
    assert_eq!(
        output(&mut i),
        1.0,
        "the failed step must not leave partial results"
    );
    let again = i.do_step(0.5, 0.5).unwrap_err();
    assert!(
        again.message.contains("not allowed in state StepFailed"),
        "{}",
        again.message
    );
    assert!(
        log.0.lock().unwrap().is_empty(),
        "refusals are logged by the C entry, not here"
    );
    // Restoring an earlier state is allowed and continues the run.
    let (mut j, _) = stepping();
    let h = j.get_fmu_state(None).unwrap();
    j.set(ValueKind::Integer, &[2], &[Value::Integer(1)])
        .unwrap();
    assert!(j.do_step(0.0, 1.0).is_err());
    j.set_fmu_state(h).unwrap();
    assert_eq!(j.state(), FmiState::StepComplete);
    j.do_step(0.0, 1.0).unwrap();
    assert!(i.terminate().is_ok(), "Terminate is allowed in StepFailed");
}

#[test]
fn a_panic_in_the_model_becomes_the_error_state() {
    let (mut i, log) = stepping();
    i.set(ValueKind::Real, &[0], &[Value::Real(1.0)]).unwrap();
    i.do_step(0.0, 1.0).unwrap();
    i.set(ValueKind::Integer, &[2], &[Value::Integer(2)])
        .unwrap();
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| i.do_step(1.0, 1.0)));
    assert!(
        result.is_err(),
        "the instance itself does not catch; the C entry does"
    );
    // What the C entry does on a panic:
    i.fail("internal fault");
    assert_eq!(i.state(), FmiState::Error);
    assert_eq!(
        i.time(),
        1.0,
        "the step that panicked did not advance the time"
    );
    assert_eq!(
        output(&mut i),
        1.0,
        "values are still readable in the Error state"
    );
    assert!(i.do_step(1.0, 1.0).is_err());
    assert!(i.set(ValueKind::Real, &[0], &[Value::Real(0.0)]).is_err());
    assert!(
        i.get_fmu_state(None).is_ok(),
        "FMU states are allowed in Error"
    );
    i.reset().unwrap();
    assert_eq!(i.state(), FmiState::Instantiated);
    assert!(log
        .0
        .lock()
        .unwrap()
        .iter()
        .any(|(s, _, _)| *s == Status::Error));
}

#[test]
fn linear_input_derivatives_are_used_for_one_step() {
    let (mut i, _) = stepping();
    i.set(ValueKind::Real, &[0], &[Value::Real(1.0)]).unwrap();
    i.set_real_input_derivatives(&[0], &[1], &[2.0]).unwrap();
    i.do_step(0.0, 1.0).unwrap();
    // integral of 1 + 2 t over [0, 1] = 2
    assert_eq!(output(&mut i), 2.0);
    i.do_step(1.0, 1.0).unwrap();
    assert_eq!(
        output(&mut i),
        3.0,
        "the derivative applies to the step it was set for"
    );
}

#[test]
fn debug_logging_follows_the_categories() {
    let (mut i, log) = stepping();
    i.set_debug_logging(true, &["logCalls"]).unwrap();
    i.log_call(|| "call".into());
    i.log(Status::Ok, "logEvents", "event");
    i.log(Status::Error, "logStatusError", "always");
    let got: Vec<String> = log.0.lock().unwrap().iter().map(|e| e.2.clone()).collect();
    assert_eq!(got, vec!["call", "always"]);
    assert!(i.set_debug_logging(true, &["nope"]).is_err());
}

/// The test model with tables that disagree: `y` declared an input, which its store cannot set.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Disagreeing(Integrator);

static DISAGREEING_VARS: &[VariableInfo] = &[VariableInfo {
    name: "y",
    value_reference: 1,
    kind: ValueKind::Real,
    causality: Causality::Input,
    variability: Variability::Continuous,
    initial: None,
    min: None,
    max: None,
}];

impl Model for Disagreeing {
    type Variables = Vars;
    const MODEL_IDENTIFIER: &'static str = "Disagreeing";
    const GUID: &'static str = "{disagreeing}";
    const VARIABLES: &'static [VariableInfo] = DISAGREEING_VARS;
    const LOG_CATEGORIES: &'static [&'static str] = Integrator::LOG_CATEGORIES;
    const CAN_INTERPOLATE_INPUTS: bool = false;

    fn new() -> Self {
        Disagreeing(Integrator::new())
    }
    fn initialize(
        &mut self,
        vars: &mut Vars,
        experiment: &Experiment,
        log: &mut ModelLog,
    ) -> Result<(), String> {
        self.0.initialize(vars, experiment, log)
    }
    fn update_outputs(&mut self, vars: &mut Vars) {
        self.0.update_outputs(vars)
    }
    fn do_step(
        &mut self,
        vars: &mut Vars,
        step: &Step,
        log: &mut ModelLog,
    ) -> Result<(), StepFailure> {
        self.0.do_step(vars, step, log)
    }
}

#[test]
fn tables_that_disagree_are_refused_at_instantiation() {
    // a set then applies values without checking each is stored: that rests on this check
    let refused =
        Instance::<Disagreeing>::new("t", "{disagreeing}", false, Box::new(Collect::default()))
            .err()
            .expect("refused");
    assert!(
        refused.contains("'y' (value reference 1) is declared but not stored or not settable"),
        "{refused}"
    );
}

#[test]
fn a_read_after_sets_and_a_step_gives_the_outputs_of_the_state_reached() {
    let (mut i, _) = stepping();
    for u in [1.0, 2.0, 3.0] {
        i.set(ValueKind::Real, &[0], &[Value::Real(u)]).unwrap();
    }
    i.do_step(0.0, 1.0).unwrap();
    // y = x = 3 after one step at u = 3: the step used the last input, the read refreshed
    assert_eq!(output(&mut i), 3.0);
    i.set(ValueKind::Real, &[0], &[Value::Real(-1.0)]).unwrap();
    assert_eq!(
        output(&mut i),
        3.0,
        "the output is the state's, whatever the input"
    );
}

/// A call that arrives while another runs on the same instance (from the master's logger
/// callback, or from a second thread against the standard) is refused; the running call and
/// the instance go on unharmed.
#[test]
fn a_call_made_while_another_runs_on_the_instance_is_refused_and_changes_nothing() {
    use crate::entry;
    use crate::ffi::*;
    let functions = Fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    // SAFETY: valid C strings and a callback struct that outlives the instance.
    let c = unsafe {
        entry::instantiate::<Integrator>(
            c"claim".as_ptr(),
            FMI2_CO_SIMULATION,
            c"{test}".as_ptr(),
            std::ptr::null(),
            &functions,
            FMI2_FALSE,
            FMI2_FALSE,
        )
    };
    assert!(!c.is_null());
    let set = |value: f64| {
        // SAFETY: `c` is live; one value reference and one value.
        unsafe { entry::set::<Integrator, entry::Real>(c, [0u32].as_ptr(), 1, [value].as_ptr()) }
    };
    let get = || {
        let mut y = [f64::NAN];
        // SAFETY: `c` is live; one value reference and room for one value.
        let status =
            unsafe { entry::get::<Integrator, entry::Real>(c, [1u32].as_ptr(), 1, y.as_mut_ptr()) };
        (status, y[0])
    };
    // SAFETY: `c` is live for every call below.
    unsafe {
        assert_eq!(
            entry::setup_experiment::<Integrator>(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            FMI2_OK
        );
        assert_eq!(
            entry::without_arguments::<Integrator>(
                c,
                "fmi2EnterInitializationMode",
                Instance::enter_initialization_mode
            ),
            FMI2_OK
        );
        assert_eq!(
            entry::without_arguments::<Integrator>(
                c,
                "fmi2ExitInitializationMode",
                Instance::exit_initialization_mode
            ),
            FMI2_OK
        );
    }
    assert_eq!(set(2.0), FMI2_OK);
    let mut nested = None;
    // SAFETY: `c` is live.
    let outer = unsafe {
        entry::call::<Integrator>(c, |slot| {
            nested = Some((set(100.0), get().0));
            slot.instance.do_step(0.0, 0.5)
        })
    };
    assert_eq!(outer, FMI2_OK, "the running call completes");
    assert_eq!(
        nested,
        Some((FMI2_ERROR, FMI2_ERROR)),
        "calls during it are refused"
    );
    // x = 2 * 0.5: the refused set of u = 100 changed nothing, and the claim was released
    assert_eq!(get(), (FMI2_OK, 1.0));
    assert_eq!(set(1.0), FMI2_OK);
    // a panic releases the claim too: the instance answers, and fmi2Reset recovers it
    // SAFETY: `c` is live; one value reference and one value.
    unsafe {
        assert_eq!(
            entry::set::<Integrator, entry::Integer>(c, [2u32].as_ptr(), 1, [2].as_ptr()),
            FMI2_OK
        );
        assert_eq!(
            entry::do_step::<Integrator>(c, 0.5, 0.5, FMI2_TRUE),
            FMI2_ERROR
        );
        assert_eq!(
            entry::without_arguments::<Integrator>(c, "fmi2Reset", Instance::reset),
            FMI2_OK
        );
    }
    // SAFETY: `c` is live and not used after this.
    unsafe { entry::free_instance::<Integrator>(c) };
}

#[test]
fn a_panic_in_a_read_in_initialisation_mode_leaves_the_instance_as_it_was() {
    let log = Collect::default();
    let mut i = Instance::<Integrator>::new("t", "{test}", false, Box::new(log)).unwrap();
    i.setup_experiment(Experiment::default()).unwrap();
    i.enter_initialization_mode().unwrap();
    i.set(ValueKind::Real, &[0], &[Value::Real(3.0)]).unwrap();
    let before = i.core.vars.clone();
    assert_eq!(before.initialisations, 0.0);
    for path in ["get", "get_into"] {
        let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match path {
            "get" => i
                .get(ValueKind::Real, &[3, 4], |v, r| v.get_real(r))
                .map(drop),
            _ => i.get_into(ValueKind::Real, &[3, 4], &mut [0.0; 2], |v, r| {
                v.get_real(r)
            }),
        }));
        assert!(read.is_err(), "{path}: the look-up panics");
        assert_eq!(i.core.vars, before, "{path}: the instance is as it was");
    }
}
