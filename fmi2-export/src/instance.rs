//! One FMU instance in safe Rust: the calling-sequence state machine, argument checks, the
//! per-variable set rules, logging and FMU states. The C entry points in [`crate::entry`]
//! only translate pointers to slices and statuses to integers.
//!
//! A refused call (illegal in the current state, or bad arguments) answers fmi2Error with a
//! message and changes nothing, so a master can correct itself; the standard lets a master
//! only reset or free after fmi2Error, and we stay usable beyond that. A failed step leaves
//! the state of its start, which the model promises ([`Model::do_step`]): the layer keeps no
//! copy. A panic inside the model moves the instance to the Error state, with whatever the
//! model had changed before it panicked; fmi2Reset starts afresh.
//!
//! Outputs are refreshed lazily: a set or a step marks them stale, and the next read (or FMU
//! state) recomputes them once, so a master that sets several inputs one call at a time, or
//! sets and steps without reading, pays for one refresh at most.

use crate::fmu_state::{self, Snapshot};
use crate::state_machine::{allowed, allowed_states, Call, FmiState};
use crate::{
    Causality, Experiment, InputDerivatives, Model, ModelLog, Severity, Step, ValueKind,
    Variability, VariableInfo, VariableStore,
};
use std::collections::HashMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// A refused or failed call: its status (Error or Discard) and the message for the logger.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    pub status: Status,
    pub message: String,
}

impl Refusal {
    pub fn error(message: impl Into<String>) -> Self {
        Refusal {
            status: Status::Error,
            message: message.into(),
        }
    }
}

pub type CallResult<T> = Result<T, Refusal>;

/// Where an instance's messages go (the FMI logger callback, or a test's collector).
pub trait LogSink: Send {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// The value of one variable, typed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value<'a> {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'a str),
}

/// Handles the master holds for FMU states: the address of the boxed snapshot, which is unique
/// in the process while the state lives. The layer only ever looks handles up in the
/// instance's own table, so a pointer it did not hand out is refused, never dereferenced.
pub type StateHandle = usize;

pub struct Instance<M: Model> {
    name: String,
    sink: Box<dyn LogSink>,
    category_enabled: Vec<bool>,
    pub(crate) core: Core<M>,
    /// Inputs were set or the state advanced since the outputs were last computed.
    outputs_stale: bool,
    states: HashMap<StateHandle, Box<Snapshot<M>>>,
    real_rules: RealSetRules,
}

/// What a set of a Real checks, by value reference, made once per instance from the model's
/// variable table with the rules of [`settable_in`] and [`value_fits`]: fmi2SetReal, the
/// set of every communication step, then costs a look-up and three comparisons per value
/// instead of a search of the table and a walk of the rules.
struct RealSetRules {
    /// Indexed by value reference, up to the largest of a Real; empty when that is beyond
    /// [`RealSetRules::MOST`], and every set takes the general path.
    by_vr: Vec<RealSetRule>,
}

#[derive(Clone, Copy)]
struct RealSetRule {
    /// Bit [`state_bit`] of each state in which the variable may be set; 0 for a value
    /// reference that is no Real.
    states: u8,
    /// The variable's min and max, each finite: a value inside both is finite and fits.
    lowest: f64,
    highest: f64,
}

impl RealSetRules {
    /// The largest value reference the table covers (a table of at most 1.5 MiB).
    const MOST: u32 = 1 << 16;

    fn of(variables: &[VariableInfo]) -> RealSetRules {
        let reals = || variables.iter().filter(|v| v.kind == ValueKind::Real);
        let Some(largest) = reals().map(|v| v.value_reference).max() else {
            return RealSetRules { by_vr: Vec::new() };
        };
        if largest > Self::MOST {
            return RealSetRules { by_vr: Vec::new() };
        }
        let none = RealSetRule {
            states: 0,
            lowest: 0.0,
            highest: 0.0,
        };
        let mut by_vr = vec![none; largest as usize + 1];
        // last to first, so that the first of a value reference stays, as the general path's
        // search finds it
        for v in reals().rev() {
            let states = SETTABLE_STATES
                .iter()
                .filter(|&&s| settable_in(v, s))
                .fold(0, |bits, &s| bits | state_bit(s));
            by_vr[v.value_reference as usize] = RealSetRule {
                states,
                lowest: v.min.unwrap_or(f64::MIN).max(f64::MIN),
                highest: v.max.unwrap_or(f64::MAX).min(f64::MAX),
            };
        }
        RealSetRules { by_vr }
    }

    /// Whether `x` may be set to `vr` in `state` (a state outside [`SETTABLE_STATES`] has
    /// bit 0 and admits nothing).
    #[inline]
    fn admits(&self, vr: u32, x: f64, state: u8) -> bool {
        self.by_vr
            .get(vr as usize)
            .is_some_and(|r| r.states & state != 0 && x >= r.lowest && x <= r.highest)
    }
}

/// The states in which [`settable_in`] may allow a set.
const SETTABLE_STATES: [FmiState; 3] = [
    FmiState::Instantiated,
    FmiState::InitializationMode,
    FmiState::StepComplete,
];

/// The bit of a state in [`RealSetRule::states`]; 0 for the states that allow no set.
fn state_bit(state: FmiState) -> u8 {
    match state {
        FmiState::Instantiated => 1,
        FmiState::InitializationMode => 2,
        FmiState::StepComplete => 4,
        _ => 0,
    }
}

/// Everything that an FMU state captures.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
pub(crate) struct Core<M: Model> {
    pub fsm: FmiState,
    pub time: f64,
    pub experiment: Experiment,
    pub model: M,
    pub vars: M::Variables,
    pub input_derivatives: InputDerivatives,
    pub last_successful_time: f64,
}

impl<M: Model> Core<M> {
    fn fresh() -> Self {
        Core {
            fsm: FmiState::Instantiated,
            time: 0.0,
            experiment: Experiment::default(),
            model: M::new(),
            vars: M::Variables::default(),
            input_derivatives: InputDerivatives::default(),
            last_successful_time: 0.0,
        }
    }
}

pub const CATEGORY_EVENTS: &str = "logEvents";
pub const CATEGORY_WARNING: &str = "logStatusWarning";
pub const CATEGORY_DISCARD: &str = "logStatusDiscard";
pub const CATEGORY_ERROR: &str = "logStatusError";
pub const CATEGORY_FATAL: &str = "logStatusFatal";
pub const CATEGORY_CALLS: &str = "logCalls";

impl<M: Model> Instance<M> {
    /// `fmi2Instantiate` after its C arguments were read. `Err` carries the message that
    /// explains why no instance was created.
    pub fn new(
        name: &str,
        guid: &str,
        logging_on: bool,
        sink: Box<dyn LogSink>,
    ) -> Result<Self, String> {
        if guid != M::GUID {
            return Err(format!(
                "fmi2Instantiate: GUID '{guid}' does not match this FMU's '{}' (the modelDescription.xml and the binary are from different builds)",
                M::GUID
            ));
        }
        if name.is_empty() {
            return Err("fmi2Instantiate: instanceName must not be empty".into());
        }
        check_tables::<M>()?;
        Ok(Instance {
            name: name.to_string(),
            sink,
            category_enabled: vec![logging_on; M::LOG_CATEGORIES.len()],
            core: Core::fresh(),
            outputs_stale: false,
            states: HashMap::new(),
            real_rules: RealSetRules::of(M::VARIABLES),
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn state(&self) -> FmiState {
        self.core.fsm
    }

    pub fn time(&self) -> f64 {
        self.core.time
    }

    /// Delivers a message: errors and fatal faults always (a refused call must be explained),
    /// everything else only when its category is enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let always = matches!(status, Status::Error | Status::Fatal);
        let enabled = M::LOG_CATEGORIES
            .iter()
            .position(|c| *c == category)
            .map(|i| self.category_enabled[i])
            .unwrap_or(false);
        if always || enabled {
            self.sink.log(status, category, message);
        }
    }

    /// Logs the call in logCalls when that category is on. Every entry point runs this: the
    /// test is inlined, the formatting and the logging stay out of line.
    #[inline]
    pub fn log_call(&self, text: impl FnOnce() -> String) {
        // the category's place is a constant
        let calls = const { category_index(M::LOG_CATEGORIES, CATEGORY_CALLS) };
        if calls.is_some_and(|i| self.category_enabled.get(i) == Some(&true)) {
            self.log_call_text(text);
        }
    }

    #[cold]
    #[inline(never)]
    fn log_call_text(&self, text: impl FnOnce() -> String) {
        self.sink.log(Status::Ok, CATEGORY_CALLS, &text());
    }

    /// Logs a refusal in the category of its status and passes it on.
    pub fn report(&self, refusal: &Refusal) {
        let category = match refusal.status {
            Status::Discard => CATEGORY_DISCARD,
            Status::Fatal => CATEGORY_FATAL,
            Status::Warning => CATEGORY_WARNING,
            _ => CATEGORY_ERROR,
        };
        self.log(refusal.status, category, &refusal.message);
    }

    #[inline]
    fn require(&self, call: Call) -> CallResult<()> {
        if allowed(call, self.core.fsm) {
            return Ok(());
        }
        Err(not_allowed(call, self.core.fsm))
    }

    #[inline]
    fn deliver(&self, log: &mut ModelLog) -> Status {
        if log.is_empty() {
            // most steps log nothing: this test stays in the caller
            return Status::Ok;
        }
        self.deliver_messages(log)
    }

    #[inline(never)]
    fn deliver_messages(&self, log: &mut ModelLog) -> Status {
        let mut status = Status::Ok;
        for (severity, message) in log.drain() {
            match severity {
                Severity::Event => self.log(Status::Ok, CATEGORY_EVENTS, &message),
                Severity::Warning => {
                    status = Status::Warning;
                    self.log(Status::Warning, CATEGORY_WARNING, &message);
                }
            }
        }
        status
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult<Status> {
        self.require(Call::SetDebugLogging)?;
        let mut indices = Vec::with_capacity(categories.len());
        for c in categories {
            match M::LOG_CATEGORIES.iter().position(|k| k == c) {
                Some(i) => indices.push(i),
                None => {
                    return Err(Refusal::error(format!(
                        "fmi2SetDebugLogging: unknown log category '{c}'; this FMU declares {:?}",
                        M::LOG_CATEGORIES
                    )))
                }
            }
        }
        if indices.is_empty() {
            self.category_enabled.iter_mut().for_each(|e| *e = on);
        } else {
            indices.iter().for_each(|i| self.category_enabled[*i] = on);
        }
        Ok(Status::Ok)
    }

    pub fn setup_experiment(&mut self, experiment: Experiment) -> CallResult<Status> {
        self.require(Call::SetupExperiment)?;
        if !experiment.start_time.is_finite() {
            return Err(Refusal::error(
                "fmi2SetupExperiment: startTime must be finite",
            ));
        }
        if let Some(stop) = experiment.stop_time {
            if !(stop.is_finite() && stop >= experiment.start_time) {
                return Err(Refusal::error(format!(
                    "fmi2SetupExperiment: stopTime {stop} must be finite and not before startTime {}",
                    experiment.start_time
                )));
            }
        }
        if let Some(tol) = experiment.tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(Refusal::error(format!(
                    "fmi2SetupExperiment: tolerance {tol} must be positive and finite"
                )));
            }
        }
        self.core.experiment = experiment;
        self.core.time = experiment.start_time;
        self.core.last_successful_time = experiment.start_time;
        Ok(Status::Ok)
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult<Status> {
        self.require(Call::EnterInitializationMode)?;
        self.core.fsm = FmiState::InitializationMode;
        Ok(Status::Ok)
    }

    /// Runs the model's initialisation on a copy; the instance changes only if it succeeds,
    /// so a master can fix a parameter and call again.
    /// `deliver_log` is false for the previews that reads in initialisation mode take, so
    /// that only fmi2ExitInitializationMode reports the model's messages.
    fn initialized_copy(&self, deliver_log: bool) -> CallResult<(Core<M>, Status)> {
        let mut core = self.core.clone();
        let mut log = ModelLog::default();
        let result = core
            .model
            .initialize(&mut core.vars, &core.experiment, &mut log);
        let status = if deliver_log {
            self.deliver(&mut log)
        } else {
            Status::Ok
        };
        match result {
            Ok(()) => Ok((core, status)),
            Err(message) => Err(Refusal::error(format!("initialisation failed: {message}"))),
        }
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult<Status> {
        self.require(Call::ExitInitializationMode)?;
        let (mut core, status) = self.initialized_copy(true)?;
        core.fsm = FmiState::StepComplete;
        self.core = core;
        self.outputs_stale = false;
        Ok(status)
    }

    pub fn terminate(&mut self) -> CallResult<Status> {
        self.require(Call::Terminate)?;
        self.core.fsm = FmiState::Terminated;
        Ok(Status::Ok)
    }

    pub fn reset(&mut self) -> CallResult<Status> {
        self.require(Call::Reset)?;
        self.core = Core::fresh();
        self.outputs_stale = false;
        Ok(Status::Ok)
    }

    /// Moves to the Error state after an internal fault (a panic in the model).
    pub fn fail(&mut self, message: &str) {
        self.core.fsm = FmiState::Error;
        self.log(Status::Error, CATEGORY_ERROR, message);
    }

    fn info(vr: u32, kind: ValueKind) -> Option<&'static VariableInfo> {
        M::VARIABLES
            .iter()
            .find(|v| v.value_reference == vr && v.kind == kind)
    }

    /// Recomputes the outputs if a set or a step made them stale.
    fn refresh_outputs(&mut self) {
        if self.outputs_stale {
            self.core.model.update_outputs(&mut self.core.vars);
            self.outputs_stale = false;
        }
    }

    /// The variables a get reads: in initialisation mode those of a copy of the instance,
    /// initialised (out of line). `f` is called from one place, so that a read's loop and its
    /// value look-up inline into the call (called from two, the look-up stayed a call per
    /// value).
    #[inline]
    fn readable<R>(&mut self, f: impl FnOnce(&M::Variables) -> CallResult<R>) -> CallResult<R> {
        self.require(Call::GetValues)?;
        let initial;
        let vars = if self.core.fsm == FmiState::InitializationMode {
            initial = self.initial_state()?;
            &initial.vars
        } else {
            self.refresh_outputs();
            &self.core.vars
        };
        f(vars)
    }

    /// A copy of the instance, initialised: what a read in initialisation mode sees.
    #[cold]
    #[inline(never)]
    fn initial_state(&self) -> CallResult<Core<M>> {
        Ok(self.initialized_copy(false)?.0)
    }

    /// Reads values straight into `out` (one per value reference). In initialisation mode the
    /// outputs are those of the initial state. On a refusal `out` may be partly written, which
    /// FMI 2.0 allows for a call that returns fmi2Error; the instance is unchanged.
    pub fn get_into<T>(
        &mut self,
        kind: ValueKind,
        vrs: &[u32],
        out: &mut [T],
        read: impl FnMut(&M::Variables, u32) -> Option<T>,
    ) -> CallResult<()> {
        self.readable(|vars| read_into(vars, kind, vrs, out, read))
    }

    /// Reads values. In initialisation mode the outputs are those of the initial state.
    pub fn get<T>(
        &mut self,
        kind: ValueKind,
        vrs: &[u32],
        mut read: impl FnMut(&M::Variables, u32) -> Option<T>,
    ) -> CallResult<Vec<T>> {
        self.readable(|vars| {
            vrs.iter()
                .map(|vr| read(vars, *vr).ok_or_else(|| unknown(kind, *vr)))
                .collect()
        })
    }

    /// Checks every value first and then applies all of them, so a refused call changes nothing.
    pub fn set(&mut self, kind: ValueKind, vrs: &[u32], values: &[Value]) -> CallResult<Status> {
        self.same_number(vrs, values)?;
        self.set_each(kind, vrs, |i| Ok(values[i]))
    }

    /// A set's value references and values pair up, one each.
    fn same_number<T>(&self, vrs: &[u32], values: &[T]) -> CallResult<()> {
        if vrs.len() != values.len() {
            self.require(Call::SetValues)?;
            return Err(Refusal::error(
                "value references and values differ in number",
            ));
        }
        Ok(())
    }

    /// [`Instance::set`] with `value(i)` the value for `vrs[i]`, asked for twice (to check,
    /// then to apply), so that a caller converts its values in place instead of into a
    /// buffer.
    pub fn set_each<'v>(
        &mut self,
        kind: ValueKind,
        vrs: &[u32],
        value: impl Fn(usize) -> CallResult<Value<'v>>,
    ) -> CallResult<Status> {
        self.require(Call::SetValues)?;
        let state = self.core.fsm;
        for (i, vr) in vrs.iter().enumerate() {
            let Some(info) = Self::info(*vr, kind) else {
                return Err(unknown(kind, *vr));
            };
            // the checks are plain tests and the messages are built out of line: this loop
            // runs for every value of every set
            if !settable_in(info, state) {
                return Err(not_settable(info, state));
            }
            let value = value(i)?;
            if !value_fits(info, &value) {
                return Err(does_not_fit(info, &value));
            }
        }
        // Every declared variable is stored and every settable one takes a value (checked at
        // instantiation, `check_tables`): once checked, the values go in place, and a refusal
        // has changed nothing.
        let vars = &mut self.core.vars;
        for (i, vr) in vrs.iter().enumerate() {
            let value = value(i)?;
            let applied = match value {
                Value::Real(x) => vars.set_real(*vr, x),
                Value::Integer(x) => vars.set_integer(*vr, x),
                Value::Boolean(x) => vars.set_boolean(*vr, x),
                Value::String(x) => vars.set_string(*vr, x),
            };
            if !applied {
                return Err(tables_disagree(*vr));
            }
        }
        // recomputed at the next read; before initialisation ends, reads compute a preview
        self.outputs_stale |= self.core.fsm == FmiState::StepComplete;
        Ok(Status::Ok)
    }

    /// [`Instance::set_each`] for Reals: the same checks and the same outcome, by table
    /// ([`RealSetRules`]). A call the table does not admit goes the general way, which words
    /// the refusal.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> CallResult<Status> {
        self.same_number(vrs, values)?;
        if !self.real_set_admits(vrs, values) {
            return self.set_each(ValueKind::Real, vrs, |i| Ok(Value::Real(values[i])));
        }
        let state = self.core.fsm;
        let vars = &mut self.core.vars;
        for (&vr, &x) in vrs.iter().zip(values) {
            if !vars.set_real(vr, x) {
                return Err(tables_disagree(vr));
            }
        }
        self.outputs_stale |= state == FmiState::StepComplete;
        Ok(Status::Ok)
    }

    /// Whether [`Instance::set_reals`] sets these values by its table, without the general
    /// path: in a state that allows sets, every value reference one of a Real that may be set
    /// now, every value finite and inside its bounds. Public for the test that holds the table
    /// to the general path's answers (`tests/real_set_rules.rs`).
    #[doc(hidden)]
    #[inline]
    pub fn real_set_admits(&self, vrs: &[u32], values: &[f64]) -> bool {
        let state = self.core.fsm;
        let bit = state_bit(state);
        vrs.len() == values.len()
            && allowed(Call::SetValues, state)
            && vrs
                .iter()
                .zip(values)
                .all(|(&vr, &x)| self.real_rules.admits(vr, x, bit))
    }

    pub fn set_real_input_derivatives(
        &mut self,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult<Status> {
        self.require(Call::SetRealInputDerivatives)?;
        if !M::CAN_INTERPOLATE_INPUTS {
            return Err(Refusal::error(
                "fmi2SetRealInputDerivatives: this FMU declares canInterpolateInputs=\"false\"",
            ));
        }
        let mut status = Status::Ok;
        let mut derivatives = self.core.input_derivatives.clone();
        for ((vr, order), value) in vrs.iter().zip(orders).zip(values) {
            let info = Self::info(*vr, ValueKind::Real)
                .filter(|i| i.causality == Causality::Input)
                .ok_or_else(|| {
                    Refusal::error(format!("value reference {vr} is not a real input"))
                })?;
            if !value.is_finite() {
                return Err(Refusal::error(format!(
                    "derivative of '{}' must be finite, got {value}",
                    info.name
                )));
            }
            match order {
                1 => derivatives.set(*vr, *value),
                o if *o >= 2 => {
                    status = Status::Warning;
                    self.log(
                        Status::Warning,
                        CATEGORY_WARNING,
                        &format!("derivative of order {o} of '{}' ignored: inputs are extrapolated linearly", info.name),
                    );
                }
                o => {
                    return Err(Refusal::error(format!(
                        "derivative order {o} of '{}' must be at least 1",
                        info.name
                    )))
                }
            }
        }
        self.core.input_derivatives = derivatives;
        Ok(status)
    }

    pub fn get_real_output_derivatives(&self, vrs: &[u32], orders: &[i32]) -> CallResult<Vec<f64>> {
        self.require(Call::GetRealOutputDerivatives)?;
        let _ = (vrs, orders);
        Err(Refusal::error(
            "fmi2GetRealOutputDerivatives: this FMU declares maxOutputDerivativeOrder=\"0\"",
        ))
    }

    pub fn get_directional_derivative(&self) -> CallResult<Status> {
        self.require(Call::GetDirectionalDerivative)?;
        Err(Refusal::error(
            "fmi2GetDirectionalDerivative: this FMU declares providesDirectionalDerivative=\"false\"",
        ))
    }

    pub fn do_step(&mut self, time: f64, size: f64) -> CallResult<Status> {
        self.require(Call::DoStep)?;
        if !time.is_finite() || !size.is_finite() {
            return Err(Refusal::error(format!(
                "fmi2DoStep: currentCommunicationPoint {time} and communicationStepSize {size} must be finite"
            )));
        }
        if size <= 0.0 {
            return Err(Refusal::error(format!(
                "fmi2DoStep: communicationStepSize must be positive, got {size}"
            )));
        }
        let slack = 1e-9 * self.core.time.abs().max(1.0);
        if (time - self.core.time).abs() > slack {
            return Err(Refusal::error(format!(
                "fmi2DoStep: currentCommunicationPoint {time} does not continue from the last communication point {}",
                self.core.time
            )));
        }
        if let Some(stop) = self.core.experiment.stop_time {
            if time + size > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(Refusal::error(format!(
                    "fmi2DoStep: step to {} goes past the stopTime {stop} given in fmi2SetupExperiment",
                    time + size
                )));
            }
        }
        // No copy of the state: a model's failed step changes nothing (Model::do_step).
        let mut log = ModelLog::default();
        let derivatives = std::mem::take(&mut self.core.input_derivatives);
        let step = Step {
            time,
            size,
            input_derivatives: &derivatives,
        };
        let result = self
            .core
            .model
            .do_step(&mut self.core.vars, &step, &mut log);
        let status = self.deliver(&mut log);
        match result {
            Ok(()) => {
                self.core.time = time + size;
                self.core.last_successful_time = self.core.time;
                self.outputs_stale = true;
                Ok(status)
            }
            Err(failure) => {
                // the derivatives were set for this step, which a master may retry
                self.core.input_derivatives = derivatives;
                self.core.fsm = FmiState::StepFailed;
                self.core.last_successful_time = time;
                Err(Refusal {
                    status: Status::Discard,
                    message: format!(
                        "fmi2DoStep from t = {time} with step {size} could not be completed, the state is that of t = {time}: {}",
                        failure.message
                    ),
                })
            }
        }
    }

    pub fn cancel_step(&mut self) -> CallResult<Status> {
        self.require(Call::CancelStep)?;
        Ok(Status::Ok)
    }

    pub fn last_successful_time(&self) -> CallResult<f64> {
        self.require(Call::GetStatus)?;
        Ok(self.core.last_successful_time)
    }

    pub fn terminated_status(&self) -> CallResult<bool> {
        self.require(Call::GetStatus)?;
        Ok(self.core.fsm == FmiState::Terminated)
    }

    /// fmi2GetStatus / IntegerStatus / StringStatus: only meaningful for asynchronous steps.
    pub fn no_such_status(&self, what: &str) -> CallResult<Status> {
        self.require(Call::GetStatus)?;
        Err(Refusal {
            status: Status::Discard,
            message: format!("{what}: this FMU runs its steps synchronously, so there is no pending step to report on"),
        })
    }

    // ---- FMU states -----------------------------------------------------------------------

    /// fmi2GetFMUstate: a new handle, or the given one updated.
    pub fn get_fmu_state(&mut self, existing: Option<StateHandle>) -> CallResult<StateHandle> {
        self.require(Call::GetFmuState)?;
        // a state holds fresh outputs, so that restoring one needs no refresh
        self.refresh_outputs();
        let snapshot = Snapshot::of(&self.core);
        self.place(existing, snapshot, "fmi2GetFMUstate")
    }

    /// Stores a snapshot in a new slot, or overwrites the master's existing one.
    fn place(
        &mut self,
        existing: Option<StateHandle>,
        snapshot: Snapshot<M>,
        call: &str,
    ) -> CallResult<StateHandle> {
        match existing {
            Some(h) => match self.states.get_mut(&h) {
                Some(slot) => {
                    **slot = snapshot;
                    Ok(h)
                }
                None => Err(Refusal::error(format!(
                    "{call}: *FMUstate is neither NULL nor a state of this instance"
                ))),
            },
            None => Ok(self.store(snapshot)),
        }
    }

    fn store(&mut self, snapshot: Snapshot<M>) -> StateHandle {
        let boxed = Box::new(snapshot);
        let handle = &*boxed as *const Snapshot<M> as usize;
        self.states.insert(handle, boxed);
        handle
    }

    pub fn set_fmu_state(&mut self, handle: StateHandle) -> CallResult<Status> {
        self.require(Call::SetFmuState)?;
        let snapshot = self.known(handle)?;
        self.core = snapshot.core.clone();
        self.outputs_stale = false;
        Ok(Status::Ok)
    }

    pub fn free_fmu_state(&mut self, handle: StateHandle) -> CallResult<Status> {
        self.require(Call::FreeFmuState)?;
        self.states
            .remove(&handle)
            .map(|_| Status::Ok)
            .ok_or_else(|| Refusal::error("fmi2FreeFMUstate: not a state of this instance"))
    }

    fn known(&self, handle: StateHandle) -> CallResult<&Snapshot<M>> {
        self.states.get(&handle).map(|b| &**b).ok_or_else(|| {
            Refusal::error("FMUstate is not a state of this instance (freed, or from elsewhere)")
        })
    }

    pub fn serialize_fmu_state(&self, handle: StateHandle) -> CallResult<Vec<u8>> {
        self.require(Call::SerializeFmuState)?;
        fmu_state::serialize::<M>(self.known(handle)?).map_err(Refusal::error)
    }

    pub fn serialized_size(&self, handle: StateHandle) -> CallResult<usize> {
        self.require(Call::SerializedFmuStateSize)?;
        fmu_state::serialize::<M>(self.known(handle)?)
            .map(|b| b.len())
            .map_err(Refusal::error)
    }

    pub fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        existing: Option<StateHandle>,
    ) -> CallResult<StateHandle> {
        self.require(Call::DeSerializeFmuState)?;
        let snapshot = fmu_state::deserialize::<M>(bytes)
            .map_err(|e| Refusal::error(format!("fmi2DeSerializeFMUstate: {e}")))?;
        self.place(existing, snapshot, "fmi2DeSerializeFMUstate")
    }

    pub fn free_instance(&self) -> CallResult<()> {
        self.require(Call::FreeInstance)
    }
}

/// A numeric value is finite and inside the variable's declared range.
#[inline]
fn value_fits(info: &VariableInfo, value: &Value) -> bool {
    let x = match value {
        Value::Real(x) => *x,
        Value::Integer(x) => f64::from(*x),
        _ => return true,
    };
    x.is_finite() && !info.min.is_some_and(|lo| x < lo) && !info.max.is_some_and(|hi| x > hi)
}

/// A set the tables admitted that the store did not take (check_tables rules it out).
#[cold]
#[inline(never)]
fn tables_disagree(vr: u32) -> Refusal {
    Refusal::error(format!(
        "value reference {vr} is readable but not settable; the generated tables disagree"
    ))
}

/// Why [`value_fits`] refused `value`.
#[cold]
#[inline(never)]
fn does_not_fit(info: &VariableInfo, value: &Value) -> Refusal {
    let x = match value {
        Value::Real(x) => *x,
        Value::Integer(x) => f64::from(*x),
        _ => f64::NAN,
    };
    if !x.is_finite() {
        return Refusal::error(format!("'{}' must be finite, got {x}", info.name));
    }
    Refusal::error(format!(
        "'{}' = {x} is outside its range [{}, {}]",
        info.name,
        info.min.map_or("-inf".into(), |v| v.to_string()),
        info.max.map_or("inf".into(), |v| v.to_string()),
    ))
}

/// Why [`settable_in`] refused the variable in `state`.
#[cold]
#[inline(never)]
fn not_settable(info: &VariableInfo, state: FmiState) -> Refusal {
    Refusal::error(format!(
        "'{}' ({:?} {:?}) cannot be set in state {:?}",
        info.name, info.causality, info.variability, state
    ))
}

/// Why [`allowed`] refused `call` in `state`.
#[cold]
#[inline(never)]
fn not_allowed(call: Call, state: FmiState) -> Refusal {
    Refusal::error(format!(
        "{} is not allowed in state {:?}; it is allowed in {:?}",
        call.c_name(),
        state,
        allowed_states(call)
    ))
}

/// The place of `category` in `categories`, at compile time.
const fn category_index(categories: &[&str], category: &str) -> Option<usize> {
    let mut i = 0;
    while i < categories.len() {
        let (a, b) = (categories[i].as_bytes(), category.as_bytes());
        if a.len() == b.len() {
            let mut j = 0;
            while j < a.len() && a[j] == b[j] {
                j += 1;
            }
            if j == a.len() {
                return Some(i);
            }
        }
        i += 1;
    }
    None
}

/// Footnotes 1-3 of the FMI 2.0 Co-Simulation state table: whether a master may set the
/// variable in `state`.
fn settable_in(info: &VariableInfo, state: FmiState) -> bool {
    use crate::Initial as I;
    let input = info.causality == Causality::Input;
    info.variability != Variability::Constant
        && match state {
            FmiState::Instantiated => input || matches!(info.initial, Some(I::Exact | I::Approx)),
            FmiState::InitializationMode => input || info.initial == Some(I::Exact),
            FmiState::StepComplete => {
                input
                    || (info.causality == Causality::Parameter
                        && info.variability == Variability::Tunable)
            }
            _ => false,
        }
}

/// That the generated tables agree, once at instantiation: every declared variable is
/// stored, and every one a master may set takes a value. [`Instance::set_each`] relies on it
/// to apply values without a further check.
fn check_tables<M: Model>() -> Result<(), String> {
    let mut vars = M::Variables::default();
    for info in M::VARIABLES {
        let vr = info.value_reference;
        let settable = [
            FmiState::Instantiated,
            FmiState::InitializationMode,
            FmiState::StepComplete,
        ]
        .into_iter()
        .any(|state| settable_in(info, state));
        let ok = match info.kind {
            ValueKind::Real => vars
                .get_real(vr)
                .is_some_and(|x| !settable || vars.set_real(vr, x)),
            ValueKind::Integer => vars
                .get_integer(vr)
                .is_some_and(|x| !settable || vars.set_integer(vr, x)),
            ValueKind::Boolean => vars
                .get_boolean(vr)
                .is_some_and(|x| !settable || vars.set_boolean(vr, x)),
            ValueKind::String => match vars.get_string(vr).map(str::to_owned) {
                Some(x) => !settable || vars.set_string(vr, &x),
                None => false,
            },
        };
        if !ok {
            return Err(format!(
                "fmi2Instantiate: '{}' (value reference {vr}) is declared but not stored{}; the generated tables disagree",
                info.name,
                if settable { " or not settable" } else { "" }
            ));
        }
    }
    Ok(())
}

/// Reads `vrs` into `out`, one value each.
#[inline(always)]
fn read_into<V, T>(
    vars: &V,
    kind: ValueKind,
    vrs: &[u32],
    out: &mut [T],
    mut read: impl FnMut(&V, u32) -> Option<T>,
) -> CallResult<()> {
    for (slot, vr) in out.iter_mut().zip(vrs) {
        *slot = read(vars, *vr).ok_or_else(|| unknown(kind, *vr))?;
    }
    Ok(())
}

/// The refusal of a value reference that names no variable of the type asked for.
#[cold]
#[inline(never)]
fn unknown(kind: ValueKind, vr: u32) -> Refusal {
    Refusal::error(format!("no {kind:?} variable has value reference {vr}"))
}
