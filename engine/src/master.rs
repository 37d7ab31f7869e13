//! The master: fixed communication step, three co-simulation schemes, initialisation to a
//! fixed point, exact landing on the stop time, a simulator's request to end the run honoured,
//! and results handed row by row to an [`Observer`] as they are made.

use crate::simulator::{CallError, Kind, Severity, Simulator, StepOutcome, Value};
use serde::{Deserialize, Serialize};

/// How the simulators' inputs are updated around their steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Sampled data: at every communication point t_k the inputs are updated receiver by
    /// receiver from the latest outputs (a component whose outputs feed through gets its
    /// inputs first), repeated until no input changes; then every component steps from t_k
    /// with its inputs held. Right for a sampled controller whose output answers its input at
    /// once; the default.
    #[default]
    Sampled,
    /// Jacobi: every connected output read at t_k first, then every input set, then every
    /// component steps from t_k. An output that feeds through is read before its own
    /// component's new inputs are set, so it answers the inputs of t_(k-1).
    Jacobi,
    /// Sequential Gauss-Seidel: components step one after another in an order
    /// ([`Setup::order`]; by default a component whose outputs feed through comes after its
    /// sources), each fed the outputs its predecessors have at t_(k+1) and its successors'
    /// outputs at t_k.
    GaussSeidel,
}

impl Algorithm {
    pub const ALL: [Algorithm; 3] = [
        Algorithm::Sampled,
        Algorithm::Jacobi,
        Algorithm::GaussSeidel,
    ];

    /// The name in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Sampled => "sampled",
            Algorithm::Jacobi => "jacobi",
            Algorithm::GaussSeidel => "gauss-seidel",
        }
    }

    /// The algorithm of the given name.
    pub fn from_name(name: &str) -> Option<Algorithm> {
        Algorithm::ALL.into_iter().find(|a| a.name() == name)
    }
}

impl std::fmt::Display for Algorithm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Algorithm {
    /// `expected one of sampled, jacobi, gauss-seidel`
    type Err = String;

    fn from_str(name: &str) -> Result<Algorithm, String> {
        Algorithm::from_name(name).ok_or_else(|| {
            let names: Vec<&str> = Algorithm::ALL.iter().map(|a| a.name()).collect();
            format!("expected one of {}", names.join(", "))
        })
    }
}

pub struct Component<S> {
    pub name: String,
    pub simulator: S,
}

/// An output of one component feeding an input of the same type of another.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub from: (usize, u32),
    pub to: (usize, u32),
    pub kind: Kind,
    /// Whether the output depends directly on its component's inputs; such a source's inputs
    /// are updated before it is read.
    pub feedthrough: bool,
    /// `component:variable -> component:variable`, for messages
    pub label: String,
}

/// A Real input driven by a function of time, sampled at each communication point and held
/// over the step.
pub struct External<'a> {
    pub to: (usize, u32),
    pub signal: Box<dyn Fn(f64) -> f64 + 'a>,
    pub name: String,
}

/// A recorded column.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    pub component: usize,
    pub value_reference: u32,
    pub kind: Kind,
    pub name: String,
    /// Whether the variable may depend directly on its component's inputs (true when
    /// unknown); one that does not is read together with the connections' sources.
    pub feedthrough: bool,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub algorithm: Algorithm,
    /// For [`Algorithm::GaussSeidel`]: the components' indices in the order they step, each
    /// once. Empty: by feedthrough (see [`Master::schedule`]).
    pub order: Vec<usize>,
    /// A row every this many communication steps (at least 1); the start and the last point
    /// are always recorded.
    pub output_every: u64,
}

impl Setup {
    /// Every communication point recorded; Gauss-Seidel in its default order.
    pub fn new(start: f64, stop: f64, step: f64, algorithm: Algorithm) -> Setup {
        Setup {
            start,
            stop,
            step,
            algorithm,
            order: Vec::new(),
            output_every: 1,
        }
    }
}

/// A simulator that ended the run before the stop time.
#[derive(Debug, Clone, PartialEq)]
pub struct Termination {
    pub component: String,
    /// The time it reached; the last row is recorded there.
    pub time: f64,
    /// The last message it logged in that step, if it logged one.
    pub reason: Option<String>,
}

impl std::fmt::Display for Termination {
    /// `plant ended the run at t = 0.5 s: <its last message>`
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} ended the run at t = {} s", self.component, self.time)?;
        match &self.reason {
            Some(reason) => write!(f, ": {reason}"),
            None => Ok(()),
        }
    }
}

/// The communication steps between two recorded rows for an output interval: the interval
/// must be a whole multiple of the step (within 1e-9 of it), at least one step.
pub fn steps_per_row(interval: f64, step: f64) -> Option<u64> {
    let every = (interval / step).round();
    (interval.is_finite() && every >= 1.0 && (every * step - interval).abs() <= 1e-9 * interval)
        .then_some(every as u64)
}

/// How a run ended when it did not fail.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The time of the last row.
    pub end: f64,
    /// Set when a simulator ended the run.
    pub termination: Option<Termination>,
}

/// The recorded results kept in memory: one row per recorded communication point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Results {
    /// `time`, the externals' names, then the probes' names.
    pub columns: Vec<String>,
    /// One value per column: time and the externals are Real, each probe of its own type.
    pub rows: Vec<Vec<Value>>,
    /// What the simulators logged, in order.
    pub log: Vec<LogEntry>,
    /// Set when a simulator ended the run (boxed: it is rare, and a `Failure` carrying these
    /// results stays small).
    pub termination: Option<Box<Termination>>,
}

/// One message a component logged, with the communication point it was collected at.
#[derive(Debug, Clone, PartialEq)]
pub struct LogEntry {
    pub time: f64,
    pub component: String,
    pub status: Severity,
    pub category: String,
    pub message: String,
}

impl std::fmt::Display for LogEntry {
    /// `t = 0.5 s plant [Ok/logEvents]: message`
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "t = {} s {} [{:?}/{}]: {}",
            self.time, self.component, self.status, self.category, self.message
        )
    }
}

/// Why an observer could not take a row (a full disk, a closed file).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{detail}")]
pub struct ObserverError {
    pub detail: String,
}

impl ObserverError {
    pub fn new(detail: impl Into<String>) -> Self {
        ObserverError {
            detail: detail.into(),
        }
    }
}

/// Where a run's rows and log go, as they are made: memory ([`Results`]), a file, a progress
/// display.
pub trait Observer {
    /// The column names, once, before the first row.
    fn columns(&mut self, names: &[String]) -> Result<(), ObserverError>;
    /// One recorded communication point, a value per column.
    fn row(&mut self, values: &[Value]) -> Result<(), ObserverError>;
    /// One message a simulator logged.
    fn log(&mut self, entry: LogEntry);
    /// The run has reached `time` (called at every communication point, recorded or not).
    fn advanced(&mut self, _time: f64) {}
}

impl Observer for Results {
    fn columns(&mut self, names: &[String]) -> Result<(), ObserverError> {
        self.columns = names.to_vec();
        Ok(())
    }

    fn row(&mut self, values: &[Value]) -> Result<(), ObserverError> {
        self.rows.push(values.to_vec());
        Ok(())
    }

    fn log(&mut self, entry: LogEntry) {
        self.log.push(entry);
    }
}

impl Results {
    /// A numeric column (Real, Integer, or Boolean as 1 and 0); none for a String column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        self.rows.iter().map(|r| r[i].as_f64()).collect()
    }

    /// Every value of a column, of its own type.
    pub fn values(&self, name: &str) -> Option<Vec<Value>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[i].clone()).collect())
    }

    pub fn to_csv(&self) -> String {
        let mut out = csv_line(&self.columns);
        for row in &self.rows {
            out.push_str(&csv_line(row));
        }
        out
    }
}

/// One CSV line (with its newline) of cells as [`Value`]'s or a name's Display writes them.
pub fn csv_line<T: std::fmt::Display>(cells: &[T]) -> String {
    let mut line = String::new();
    for (i, cell) in cells.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        line.push_str(&cell.to_string());
    }
    line.push('\n');
    line
}

/// Why a run could not go on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EngineError {
    #[error("{component}: {source}")]
    Call {
        component: String,
        source: CallError,
    },
    #[error("{component}: fmi2GetReal returned {value} for value reference {value_reference}")]
    NonFinite {
        component: String,
        value_reference: u32,
        value: f64,
    },
    #[error(
        "the connected inputs did not reach a fixed point in {passes} passes (an algebraic loop?)"
    )]
    AlgebraicLoop { passes: usize },
    #[error("a run needs step > 0 and stop > start (step {step}, start {start}, stop {stop})")]
    InvalidSetup { start: f64, stop: f64, step: f64 },
    #[error("the output interval must be a whole number of steps, at least 1 (got {0})")]
    InvalidOutputInterval(u64),
    #[error("the Gauss-Seidel order must name every one of the {components} components once (got {order:?})")]
    InvalidOrder {
        components: usize,
        order: Vec<usize>,
    },
    #[error("{component}: reported reaching t = {reached} s in a step from {from} s to {to} s")]
    TerminatedOutsideStep {
        component: String,
        reached: f64,
        from: f64,
        to: f64,
    },
    #[error("recording: {0}")]
    Observer(#[from] ObserverError),
    /// Raised by the caller while preparing a run (loading, instantiating, setting parameters).
    #[error("{0}")]
    Preparation(String),
}

/// Why a streamed run stopped early; its observer has every row up to that point.
#[derive(Debug, Clone, PartialEq)]
pub struct Interrupted {
    pub time: f64,
    /// Boxed: an interruption ends a run, and this keeps the `Result`s that carry one small.
    pub error: Box<EngineError>,
}

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "stopped at t = {} s: {}", self.time, self.error)
    }
}

impl std::error::Error for Interrupted {}

/// Why a run kept in memory stopped early; `results` hold everything up to that point.
#[derive(Debug)]
pub struct Failure {
    pub time: f64,
    pub error: Box<EngineError>,
    pub results: Results,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "stopped at t = {} s: {}", self.time, self.error)
    }
}

impl std::error::Error for Failure {}

/// The order in which a component's variables of each type are read and set.
const KINDS: [Kind; 4] = [Kind::Real, Kind::Integer, Kind::Boolean, Kind::String];

/// Most passes a fixed point may take before the loop counts as algebraic.
pub const MAX_PROPAGATION_PASSES: usize = 50;

pub struct Master<'a, S> {
    pub components: Vec<Component<S>>,
    pub connections: Vec<Connection>,
    pub externals: Vec<External<'a>>,
    pub probes: Vec<Probe>,
}

fn call<T>(
    component: &Component<impl Simulator>,
    r: Result<T, CallError>,
) -> Result<T, EngineError> {
    r.map_err(|source| EngineError::Call {
        component: component.name.clone(),
        source,
    })
}

/// Variables of one component and one type read or set in one call; `slots[i]` is where the
/// value of `value_references[i]` comes from or goes (a connection or a row cell).
#[derive(Debug, Clone)]
struct Group {
    component: usize,
    kind: Kind,
    value_references: Vec<u32>,
    slots: Vec<usize>,
}

/// Groups `items` (slot, component, value reference, kind) by component and type, in
/// component then [`KINDS`] order.
fn groups(items: impl Iterator<Item = (usize, usize, u32, Kind)>, components: usize) -> Vec<Group> {
    let items: Vec<_> = items.collect();
    let mut out = Vec::new();
    for component in 0..components {
        for kind in KINDS {
            let mine: Vec<_> = items
                .iter()
                .filter(|i| i.1 == component && i.3 == kind)
                .collect();
            if !mine.is_empty() {
                out.push(Group {
                    component,
                    kind,
                    value_references: mine.iter().map(|i| i.2).collect(),
                    slots: mine.iter().map(|i| i.0).collect(),
                });
            }
        }
    }
    out
}

/// Reusable buffers for the typed get and set calls, so that a step allocates nothing once
/// they have grown to the largest group.
#[derive(Default)]
struct Buffers {
    values: Store,
    value_references: Vec<u32>,
}

/// One value per connection, in the array of the connection's type (indexed by connection;
/// the other arrays' entries for it go unused): the values in flight stay unboxed.
#[derive(Default)]
struct Store {
    reals: Vec<f64>,
    integers: Vec<i32>,
    booleans: Vec<bool>,
    strings: Vec<String>,
}

impl Store {
    fn new(connections: usize) -> Store {
        Store {
            reals: vec![0.0; connections],
            integers: vec![0; connections],
            booleans: vec![false; connections],
            strings: vec![String::new(); connections],
        }
    }

    fn value(&self, kind: Kind, k: usize) -> Value {
        match kind {
            Kind::Real => Value::Real(self.reals[k]),
            Kind::Integer => Value::Integer(self.integers[k]),
            Kind::Boolean => Value::Boolean(self.booleans[k]),
            Kind::String => Value::String(self.strings[k].clone()),
        }
    }
}

/// What a run works with besides the simulators: the call plan and the values in flight.
struct Plan {
    /// Per receiver: the sources of its connections, by source component and type.
    sources_of: Vec<Vec<Group>>,
    /// Per receiver: the sources of its connections that feed through, by source component
    /// and type (read in the receiver's turn of a one-pass update).
    feedthrough_sources_of: Vec<Vec<Group>>,
    /// Every connection's source, by source component and type (for Jacobi).
    all_sources: Vec<Group>,
    /// Per receiver: its connected inputs, by type (`component` is the receiver); a
    /// receiver driven by externals has a Real group, maybe without connections.
    inputs_of: Vec<Vec<Group>>,
    /// Per receiver: the externals that drive it.
    externals_of: Vec<Vec<usize>>,
    /// Per receiver: the set calls of its connected inputs (values from [`Plan::read`]).
    input_sets: Vec<Vec<SetCall>>,
    /// The one-pass step compiled (empty unless [`Plan::one_pass`]).
    program: OnePass,
    /// Receivers with connected inputs, in [`Master::schedule`] order.
    schedule: Vec<usize>,
    /// Receivers with connected or external inputs, in [`Master::schedule`] order.
    turns: Vec<usize>,
    /// The run is sampled and its feedthrough connections form no loop: the inputs reach
    /// their fixed point in one pass over [`Plan::turns`] (see [`Master::update_in_one_pass`]).
    one_pass: bool,
    /// The Gauss-Seidel stepping order.
    order: Vec<usize>,
    /// Probes read from their simulator, slots counted from the first probe column.
    probe_reads: Vec<Group>,
    /// For a one-pass update: the connections' sources that do not feed through, together
    /// with the probes of their components that do not either, one call per component and
    /// type (a slot below the number of connections is a connection, above it a probe
    /// counted from there) ...
    direct_sources_and_probes: Vec<Group>,
    /// ... and the other probes, read after their component's inputs are set, slots as in
    /// `probe_reads` (a one-pass step reads them with a later turn's read of that component
    /// and type when there is one). (A component whose outputs nobody reads before its
    /// inputs are set is read once, after: an FMU that refreshes its outputs lazily computes
    /// them once per step.)
    late_probe_reads: Vec<Group>,
    /// Probes of connected inputs, recorded as the value set: (probe, connection).
    probe_inputs: Vec<(usize, usize)>,
    /// Each connection's source value as last read.
    read: Store,
    /// Each connection's value as last set on its receiver...
    set: Store,
    /// ... once it has been set.
    primed: Vec<bool>,
    /// Each external's value as last computed.
    external_values: Vec<f64>,
    row: Vec<Value>,
    buffers: Buffers,
}

impl<'a, S: Simulator> Master<'a, S> {
    /// Receivers in an order where a component whose outputs feed through from its inputs
    /// gets its inputs after the components that feed it (a topological order; what remains
    /// of a cycle keeps the components' order).
    pub fn schedule(&self) -> Vec<usize> {
        self.ordered(|c| c.feedthrough)
    }

    /// The default Gauss-Seidel order: a component whose outputs feed through from an input
    /// steps after the components feeding that input, so that it answers their outputs at
    /// t_(k+1); otherwise the components' order.
    pub fn feedthrough_order(&self) -> Vec<usize> {
        self.ordered(|c| {
            self.connections
                .iter()
                .any(|d| d.from.0 == c.to.0 && d.feedthrough)
        })
    }

    /// The components in a topological order of "a connection's receiver after its source"
    /// over the connections for which `after` holds (what remains of a cycle keeps the
    /// components' order).
    fn ordered(&self, after: impl Fn(&Connection) -> bool) -> Vec<usize> {
        let n = self.components.len();
        let mut before = vec![Vec::new(); n];
        for c in &self.connections {
            if after(c) && c.from.0 != c.to.0 && !before[c.to.0].contains(&c.from.0) {
                before[c.to.0].push(c.from.0);
            }
        }
        let mut order = Vec::with_capacity(n);
        let mut placed = vec![false; n];
        while order.len() < n {
            let next = (0..n)
                .find(|&i| !placed[i] && before[i].iter().all(|&j| placed[j]))
                .or_else(|| (0..n).find(|&i| !placed[i]));
            let Some(i) = next else { break };
            placed[i] = true;
            order.push(i);
        }
        order
    }

    fn plan(&self, setup: &Setup) -> Result<Plan, EngineError> {
        let n = self.components.len();
        let order = if setup.order.is_empty() {
            self.feedthrough_order()
        } else {
            let mut seen = vec![false; n];
            let valid = setup.order.len() == n
                && setup
                    .order
                    .iter()
                    .all(|&i| i < n && !std::mem::replace(&mut seen[i], true));
            if !valid {
                return Err(EngineError::InvalidOrder {
                    components: n,
                    order: setup.order.clone(),
                });
            }
            setup.order.clone()
        };
        let source = |k: usize| {
            let c = &self.connections[k];
            (k, c.from.0, c.from.1, c.kind)
        };
        let connections = self.connections.len();
        let sources_of_where = |keep: &dyn Fn(&Connection) -> bool| -> Vec<Vec<Group>> {
            (0..n)
                .map(|r| {
                    groups(
                        (0..connections)
                            .filter(|&k| {
                                self.connections[k].to.0 == r && keep(&self.connections[k])
                            })
                            .map(source),
                        n,
                    )
                })
                .collect()
        };
        let sources_of = sources_of_where(&|_| true);
        let feedthrough_sources_of = sources_of_where(&|c| c.feedthrough);
        let all_sources = groups((0..connections).map(source), n);
        let externals_of: Vec<Vec<usize>> = (0..n)
            .map(|r| {
                (0..self.externals.len())
                    .filter(|&e| self.externals[e].to.0 == r)
                    .collect()
            })
            .collect();
        let mut inputs_of = (0..n)
            .map(|r| {
                groups(
                    (0..connections)
                        .filter(|&k| self.connections[k].to.0 == r)
                        .map(|k| {
                            let c = &self.connections[k];
                            (k, c.to.0, c.to.1, c.kind)
                        }),
                    n,
                )
            })
            .collect::<Vec<_>>();
        for (r, groups) in inputs_of.iter_mut().enumerate() {
            if !externals_of[r].is_empty() && groups.iter().all(|g| g.kind != Kind::Real) {
                groups.insert(
                    0,
                    Group {
                        component: r,
                        kind: Kind::Real,
                        value_references: Vec::new(),
                        slots: Vec::new(),
                    },
                );
            }
        }
        let ordered = self.schedule();
        let schedule: Vec<usize> = ordered
            .iter()
            .copied()
            .filter(|&r| self.connections.iter().any(|c| c.to.0 == r))
            .collect();
        let turns: Vec<usize> = ordered
            .iter()
            .copied()
            .filter(|&r| !inputs_of[r].is_empty())
            .collect();
        let mut position = vec![0; n];
        for (i, &c) in ordered.iter().enumerate() {
            position[c] = i;
        }
        let one_pass = setup.algorithm == Algorithm::Sampled
            && self
                .connections
                .iter()
                .all(|c| !c.feedthrough || position[c.from.0] < position[c.to.0]);
        let connection_into = |p: &Probe| {
            self.connections
                .iter()
                .position(|c| c.to == (p.component, p.value_reference) && c.kind == p.kind)
        };
        let probe_inputs = (0..self.probes.len())
            .filter_map(|i| connection_into(&self.probes[i]).map(|k| (i, k)))
            .collect::<Vec<_>>();
        let read_probe = |i: &usize| !probe_inputs.iter().any(|(p, _)| p == i);
        let probe_item = |i: usize| {
            let p = &self.probes[i];
            (i, p.component, p.value_reference, p.kind)
        };
        let probe_reads = groups((0..self.probes.len()).filter(read_probe).map(probe_item), n);
        let read_first = |i: &usize| {
            let p = &self.probes[*i];
            !p.feedthrough
                && self
                    .connections
                    .iter()
                    .any(|c| !c.feedthrough && c.from.0 == p.component)
        };
        let late_probe_reads = groups(
            (0..self.probes.len())
                .filter(read_probe)
                .filter(|i| !read_first(i))
                .map(probe_item),
            n,
        );
        let direct_sources_and_probes = groups(
            (0..connections)
                .filter(|&k| !self.connections[k].feedthrough)
                .map(source)
                .chain(
                    (0..self.probes.len())
                        .filter(read_probe)
                        .filter(read_first)
                        .map(|i| {
                            let (slot, c, vr, kind) = probe_item(i);
                            (connections + slot, c, vr, kind)
                        }),
                ),
            n,
        );
        let width = 1 + self.externals.len() + self.probes.len();
        let input_sets = inputs_of
            .iter()
            .map(|groups| set_calls(groups, &[], |k| k))
            .collect();
        let mut plan = Plan {
            sources_of,
            feedthrough_sources_of,
            all_sources,
            inputs_of,
            externals_of,
            input_sets,
            program: OnePass::default(),
            schedule,
            turns,
            one_pass,
            order,
            probe_reads,
            direct_sources_and_probes,
            late_probe_reads,
            probe_inputs,
            read: Store::new(connections),
            set: Store::new(connections),
            primed: vec![false; connections],
            external_values: vec![0.0; self.externals.len()],
            row: vec![Value::Real(0.0); width],
            buffers: Buffers::default(),
        };
        if plan.one_pass {
            plan.program = OnePass::compile(self, &plan);
        }
        Ok(plan)
    }

    /// Runs from `setup.start` to `setup.stop`, keeping every row in memory. The simulators
    /// must be instantiated with their parameters set; this sets up the experiment,
    /// initialises, steps and terminates.
    pub fn run(&mut self, setup: &Setup) -> Result<Results, Failure> {
        let mut results = Results::default();
        match self.stream(setup, &mut results) {
            Ok(outcome) => {
                results.termination = outcome.termination.map(Box::new);
                Ok(results)
            }
            Err(Interrupted { time, error }) => Err(Failure {
                time,
                error,
                results,
            }),
        }
    }

    /// Runs from `setup.start` to `setup.stop`, handing each row and log message to
    /// `observer` as it is made: memory stays flat in the length of the run.
    pub fn stream(
        &mut self,
        setup: &Setup,
        observer: &mut dyn Observer,
    ) -> Result<Outcome, Interrupted> {
        let mut time = setup.start;
        let outcome = self.stream_inner(setup, observer, &mut time);
        self.collect_log(time, observer);
        outcome.map_err(|error| Interrupted {
            time,
            error: Box::new(error),
        })
    }

    fn stream_inner(
        &mut self,
        setup: &Setup,
        observer: &mut dyn Observer,
        time: &mut f64,
    ) -> Result<Outcome, EngineError> {
        let (start, stop, step) = (setup.start, setup.stop, setup.step);
        if !(step > 0.0 && stop > start && start.is_finite() && stop.is_finite()) {
            return Err(EngineError::InvalidSetup { start, stop, step });
        }
        if setup.output_every == 0 {
            return Err(EngineError::InvalidOutputInterval(0));
        }
        let mut plan = self.plan(setup)?;
        let names: Vec<String> = std::iter::once("time".to_string())
            .chain(self.externals.iter().map(|e| e.name.clone()))
            .chain(self.probes.iter().map(|p| p.name.clone()))
            .collect();
        observer.columns(&names)?;
        self.collect_log(start, observer);
        for c in &mut self.components {
            let r = c.simulator.setup_experiment(start, Some(stop));
            call(c, r)?;
            let r = c.simulator.enter_initialization_mode();
            call(c, r)?;
        }
        self.set_externals(start, &mut plan)?;
        // Initialisation always iterates: that is where algebraic dependencies settle.
        self.propagate_to_fixed_point(&mut plan)?;
        for c in &mut self.components {
            let r = c.simulator.exit_initialization_mode();
            call(c, r)?;
        }
        self.collect_log(start, observer);

        // t_k = start + k h, computed from k so that no rounding accumulates; the last step
        // is shortened to land exactly on stop.
        let tolerance = 1e-9 * step;
        let point = |k: u64| {
            let t = start + k as f64 * step;
            if t > stop - tolerance {
                stop
            } else {
                t
            }
        };
        let mut k: u64 = 0;
        let mut t = point(0);
        // points until the next row (a countdown: no division a step)
        let mut until_row: u64 = 0;
        let one_pass = plan.one_pass;
        loop {
            *time = t;
            observer.advanced(t);
            let last = t >= stop;
            let record = last || until_row == 0;
            until_row = if until_row == 0 {
                setup.output_every - 1
            } else {
                until_row - 1
            };
            if one_pass {
                self.compute_externals(t, &mut plan);
            } else {
                self.set_externals(t, &mut plan)?;
            }
            let next = point(k + 1);
            let h = next - t;
            let algorithm = if last && setup.algorithm == Algorithm::GaussSeidel {
                // no step follows: the inputs at stop are the outputs' fixed point
                Algorithm::Sampled
            } else {
                setup.algorithm
            };
            let ended = match algorithm {
                Algorithm::Sampled => {
                    if one_pass {
                        self.update_in_one_pass(t, &mut plan, record)?;
                        if record {
                            observer.row(&plan.row)?;
                        }
                    } else {
                        self.propagate_to_fixed_point(&mut plan)?;
                        if record {
                            self.record(t, &mut plan, observer)?;
                        }
                    }
                    if last {
                        None
                    } else {
                        self.step_all(t, h, observer)?
                    }
                }
                Algorithm::Jacobi => {
                    self.read_groups(&mut plan, Reads::AllSources)?;
                    if record {
                        self.read_probes(t, &mut plan)?;
                    }
                    for r in 0..self.components.len() {
                        self.write_inputs(r, &mut plan)?;
                    }
                    if record {
                        self.emit_row(&mut plan, observer)?;
                    }
                    if last {
                        None
                    } else {
                        self.step_all(t, h, observer)?
                    }
                }
                Algorithm::GaussSeidel => {
                    if record {
                        self.read_probes(t, &mut plan)?;
                    }
                    let mut ended = None;
                    for i in 0..plan.order.len() {
                        let c = plan.order[i];
                        self.read_groups(&mut plan, Reads::SourcesOf(c))?;
                        self.write_inputs(c, &mut plan)?;
                        if let Some(end) = self.step_one(c, t, h, observer)? {
                            ended = Some(end);
                            break;
                        }
                    }
                    if record {
                        self.emit_row(&mut plan, observer)?;
                    }
                    ended
                }
            };
            if let Some(termination) = ended {
                *time = termination.time;
                if one_pass {
                    let Plan { program, set, .. } = &mut plan;
                    program.values_set(set);
                }
                self.record(termination.time, &mut plan, observer)?;
                self.terminate_all()?;
                return Ok(Outcome {
                    end: termination.time,
                    termination: Some(termination),
                });
            }
            if last {
                break;
            }
            self.collect_log(t + h, observer);
            k += 1;
            t = next;
        }
        self.terminate_all()?;
        Ok(Outcome {
            end: stop,
            termination: None,
        })
    }

    fn terminate_all(&mut self) -> Result<(), EngineError> {
        for c in &mut self.components {
            let r = c.simulator.terminate();
            call(c, r)?;
        }
        Ok(())
    }

    /// Steps every component from `t` by `h`. When one ends the run the others still take
    /// their step (they do not depend on each other within it); the earliest end is kept.
    /// Inline up to the first step that does not complete, so that a step of the loop where
    /// all complete returns nothing through memory.
    #[inline(always)]
    fn step_all(
        &mut self,
        t: f64,
        h: f64,
        observer: &mut dyn Observer,
    ) -> Result<Option<Termination>, EngineError> {
        for c in 0..self.components.len() {
            let outcome = self.components[c].simulator.do_step(t, h);
            if !matches!(outcome, Ok(StepOutcome::Completed)) {
                return self.step_rest(c, t, h, outcome, observer);
            }
        }
        Ok(None)
    }

    /// [`Self::step_all`] from component `first`, whose step did not complete, on.
    #[cold]
    #[inline(never)]
    fn step_rest(
        &mut self,
        first: usize,
        t: f64,
        h: f64,
        outcome: Result<StepOutcome, CallError>,
        observer: &mut dyn Observer,
    ) -> Result<Option<Termination>, EngineError> {
        let mut ended = self.step_ended(first, t, h, outcome, observer)?;
        for c in first + 1..self.components.len() {
            if let Some(end) = self.step_one(c, t, h, observer)? {
                if ended.as_ref().is_none_or(|e| end.time < e.time) {
                    ended = Some(end);
                }
            }
        }
        Ok(ended)
    }

    fn step_one(
        &mut self,
        c: usize,
        t: f64,
        h: f64,
        observer: &mut dyn Observer,
    ) -> Result<Option<Termination>, EngineError> {
        match self.components[c].simulator.do_step(t, h) {
            Ok(StepOutcome::Completed) => Ok(None),
            outcome => self.step_ended(c, t, h, outcome, observer),
        }
    }

    /// A step that failed or ended the run (out of line: steps complete).
    #[cold]
    #[inline(never)]
    fn step_ended(
        &mut self,
        c: usize,
        t: f64,
        h: f64,
        outcome: Result<StepOutcome, CallError>,
        observer: &mut dyn Observer,
    ) -> Result<Option<Termination>, EngineError> {
        let component = &mut self.components[c];
        match call(component, outcome)? {
            StepOutcome::Completed => Ok(None),
            StepOutcome::Terminated { time: reached } => {
                if !(reached >= t && reached <= t + h) {
                    return Err(EngineError::TerminatedOutsideStep {
                        component: component.name.clone(),
                        reached,
                        from: t,
                        to: t + h,
                    });
                }
                let lines = component.simulator.take_log();
                let reason = lines.last().map(|l| l.message.clone());
                for line in lines {
                    observer.log(LogEntry {
                        time: reached,
                        component: component.name.clone(),
                        status: line.status,
                        category: line.category,
                        message: line.message,
                    });
                }
                Ok(Some(Termination {
                    component: component.name.clone(),
                    time: reached,
                    reason,
                }))
            }
        }
    }

    fn compute_externals(&mut self, t: f64, plan: &mut Plan) {
        for (value, external) in plan.external_values.iter_mut().zip(&self.externals) {
            *value = (external.signal)(t);
        }
    }

    /// Computes the externals at `t` and sets each with its own call.
    fn set_externals(&mut self, t: f64, plan: &mut Plan) -> Result<(), EngineError> {
        self.compute_externals(t, plan);
        for (external, &value) in self.externals.iter().zip(&plan.external_values) {
            let (c, vr) = external.to;
            let component = &mut self.components[c];
            let r = component.simulator.set_real(&[vr], &[value]);
            call(component, r)?;
        }
        Ok(())
    }

    /// Reads connection sources into `plan.read`.
    fn read_groups(&mut self, plan: &mut Plan, which: Reads) -> Result<(), EngineError> {
        let groups = match which {
            Reads::AllSources => &plan.all_sources,
            Reads::SourcesOf(r) => &plan.sources_of[r],
        };
        for g in groups {
            get_group(&mut self.components, g, &mut plan.buffers)?;
            scatter(g, &mut plan.buffers, &mut plan.read, |_| None, &mut []);
        }
        Ok(())
    }

    /// Sets the receiver's connected inputs whose value changed, one call per type.
    fn write_inputs(&mut self, receiver: usize, plan: &mut Plan) -> Result<bool, EngineError> {
        let mut any = false;
        for s in &plan.input_sets[receiver] {
            any |= set_changed(
                &mut self.components,
                s,
                &plan.read,
                &mut plan.set,
                &mut plan.primed,
                &mut plan.buffers,
            )?;
        }
        Ok(any)
    }

    /// Sampled data: inputs updated receiver by receiver (in [`Self::schedule`] order) from
    /// the latest outputs, passes repeated until no input changes. Returns the passes taken.
    fn propagate_to_fixed_point(&mut self, plan: &mut Plan) -> Result<usize, EngineError> {
        for pass in 1..=MAX_PROPAGATION_PASSES {
            let mut changed = false;
            for i in 0..plan.schedule.len() {
                let receiver = plan.schedule[i];
                self.read_groups(plan, Reads::SourcesOf(receiver))?;
                changed |= self.write_inputs(receiver, plan)?;
            }
            if !changed {
                return Ok(pass);
            }
        }
        Err(EngineError::AlgebraicLoop {
            passes: MAX_PROPAGATION_PASSES,
        })
    }

    /// Sampled data when the feedthrough connections form no loop: the same inputs as
    /// [`Self::propagate_to_fixed_point`] in one pass and fewer calls, by the run's
    /// [`OnePass`]. Outputs that do not feed through depend on no input, so they are read
    /// first, all of a component's in one call. Then each receiver in [`Self::schedule`] order
    /// reads the outputs feeding it through, which come from receivers earlier in the order
    /// whose inputs are final, and gets its connected and external inputs in one call per
    /// type. A second pass would change nothing.
    ///
    /// With `record` the row is filled in: the probes that do not feed through, of components
    /// read first, come with those first calls, the others after their component's inputs
    /// are set: with a later turn's read of that component and type, or in a call of their
    /// own after the sets.
    /// (A component whose outputs nobody reads before its inputs are set is read once, after:
    /// an FMU that refreshes its outputs lazily computes them once per step.)
    fn update_in_one_pass(
        &mut self,
        t: f64,
        plan: &mut Plan,
        record: bool,
    ) -> Result<(), EngineError> {
        if record {
            self.fill_row_head(t, plan);
        }
        let components = &mut self.components;
        let program = &mut plan.program;
        let registers = &mut program.registers;
        for &(e, r) in &program.externals {
            registers.reals[r] = plan.external_values[e];
        }
        for call in &program.calls {
            match call {
                OnePassCall::Get(g) => {
                    let n = if record {
                        g.value_references.len()
                    } else {
                        g.unrecorded
                    };
                    if n > 0 {
                        let vrs = &g.value_references[..n];
                        get_call(components, (g.component, g.kind), vrs, registers, g.start)?;
                    }
                }
                OnePassCall::Set(s) => set_every(components, s, registers, &mut plan.buffers)?,
            }
        }
        if !record {
            return Ok(());
        }
        for &(cell, kind, r) in &program.cells {
            write_cell(&mut plan.row[cell], registers, kind, r);
        }
        Ok(())
    }

    /// Moves what the simulators logged to the observer (their buffers stay small).
    #[inline]
    fn collect_log(&mut self, t: f64, observer: &mut dyn Observer) {
        // one load per simulator at almost every point, where nothing was logged
        if self.components.iter().any(|c| c.simulator.has_log()) {
            self.deliver_log(t, observer);
        }
    }

    #[inline(never)]
    fn deliver_log(&mut self, t: f64, observer: &mut dyn Observer) {
        for c in &mut self.components {
            if !c.simulator.has_log() {
                continue;
            }
            for r in c.simulator.take_log() {
                observer.log(LogEntry {
                    time: t,
                    component: c.name.clone(),
                    status: r.status,
                    category: r.category,
                    message: r.message,
                });
            }
        }
    }

    /// The row's time and externals.
    #[inline]
    fn fill_row_head(&self, t: f64, plan: &mut Plan) {
        let (time, externals) = plan.row.split_at_mut(1);
        set_real_cell(&mut time[0], t);
        for (cell, &value) in externals.iter_mut().zip(&plan.external_values) {
            set_real_cell(cell, value);
        }
    }

    /// Fills the row's time, externals and the probes read from their simulators.
    fn read_probes(&mut self, t: f64, plan: &mut Plan) -> Result<(), EngineError> {
        self.fill_row_head(t, plan);
        let first = 1 + self.externals.len();
        for g in &plan.probe_reads {
            get_group(&mut self.components, g, &mut plan.buffers)?;
            scatter(
                g,
                &mut plan.buffers,
                &mut plan.read,
                |probe| Some(first + probe),
                &mut plan.row,
            );
        }
        Ok(())
    }

    /// Fills the probes of connected inputs with the values set and hands the row over.
    fn emit_row(
        &mut self,
        plan: &mut Plan,
        observer: &mut dyn Observer,
    ) -> Result<(), EngineError> {
        let first = 1 + self.externals.len();
        for &(probe, connection) in &plan.probe_inputs {
            if plan.primed[connection] {
                let kind = self.connections[connection].kind;
                write_cell(&mut plan.row[first + probe], &plan.set, kind, connection);
            }
        }
        observer.row(&plan.row)?;
        Ok(())
    }

    fn record(
        &mut self,
        t: f64,
        plan: &mut Plan,
        observer: &mut dyn Observer,
    ) -> Result<(), EngineError> {
        self.read_probes(t, plan)?;
        self.emit_row(plan, observer)
    }
}

#[derive(Clone, Copy)]
enum Reads {
    AllSources,
    SourcesOf(usize),
}

/// Writes to the front of `vrs` and `out` the inputs (value reference, value, connection)
/// whose value differs from the one last set in `set` (or that were never set), records them
/// as set and returns their number. `vrs` and `out` hold at least one place per input.
fn changed_values<'v, T: Clone + PartialEq + 'v>(
    inputs: impl Iterator<Item = (u32, &'v T, usize)>,
    set: &mut [T],
    primed: &mut [bool],
    vrs: &mut [u32],
    out: &mut [T],
) -> usize {
    let mut n = 0;
    for (vr, x, k) in inputs {
        if std::mem::replace(&mut primed[k], true) && set[k] == *x {
            continue;
        }
        set[k].clone_from(x);
        vrs[n] = vr;
        out[n].clone_from(x);
        n += 1;
    }
    n
}

/// `buffer` with at least `n` elements, grown (once, to the largest call) if need be.
fn sized<T: Default + Clone>(buffer: &mut Vec<T>, n: usize) -> &mut [T] {
    if buffer.len() < n {
        buffer.resize(n, T::default());
    }
    &mut buffer[..n]
}

/// A get call of a one-pass step: its values land in the registers of its type from `start`
/// on, in the order of `value_references`.
struct GetCall {
    component: usize,
    kind: Kind,
    value_references: Vec<u32>,
    start: usize,
    /// How many of the values a step that records no row reads: the connections' sources,
    /// which come before the probes (none for a call that reads only probes).
    unrecorded: usize,
}

/// One call of a one-pass step.
enum OnePassCall {
    Get(GetCall),
    Set(SetCall),
}

/// A set call of a receiver's inputs of one type: in a one-pass step the externals that
/// drive it come first in its Real call.
struct SetCall {
    component: usize,
    kind: Kind,
    /// The externals' value references, then the connected inputs'.
    value_references: Vec<u32>,
    /// Per external: the Real register holding its value (a one-pass step's only).
    externals: Vec<usize>,
    /// Per connected input: the register holding its source's value, and its connection.
    sources: Vec<(usize, usize)>,
    /// In a one-pass step, when the registers of the values (the externals', then the
    /// sources') are consecutive: the first, and the call passes them as they lie.
    contiguous: Option<usize>,
}

/// The sampled step when the feedthrough connections form no loop (see
/// [`Master::update_in_one_pass`]), compiled once per run from the plan's groups: each get
/// call reads straight into registers of its own, as do the externals, each set call passes
/// its values from them (as they lie where they are consecutive, else gathered), and each
/// recorded cell knows its register. The calls are the plan's, in its order, except that a
/// probe the plan reads after the sets joins a read of its component and type in a later
/// turn when there is one.
#[derive(Default)]
struct OnePass {
    registers: Store,
    /// In order: the outputs that feed through nothing (with the probes read with them when
    /// recording); per receiver in [`Plan::turns`] order, the outputs feeding it through,
    /// then its sets; the probes read after the inputs are set.
    calls: Vec<OnePassCall>,
    /// (row cell, type, register) of every probe.
    cells: Vec<(usize, Kind, usize)>,
    /// (external, its Real register).
    externals: Vec<(usize, usize)>,
}

impl OnePass {
    fn compile<S: Simulator>(master: &Master<'_, S>, plan: &Plan) -> OnePass {
        let connections = master.connections.len();
        let first_probe = 1 + master.externals.len();
        let mut counts = [0usize; 4];
        let mut source_of = vec![usize::MAX; connections];
        let mut cells = Vec::new();
        // a slot below the number of connections is a connection, above it a probe counted
        // from there
        let split = |s: usize| s.checked_sub(connections).map_or(Ok(s), Err);
        let mut get = |g: &Group, counts: &mut [usize; 4]| {
            let count = &mut counts[g.kind as usize];
            let start = *count;
            *count += g.slots.len();
            for (i, &s) in g.slots.iter().enumerate() {
                match split(s) {
                    Ok(k) => source_of[k] = start + i,
                    Err(p) => cells.push((first_probe + p, g.kind, start + i)),
                }
            }
            // up to the last connection: the probes come after the connections in a group
            let unrecorded = g
                .slots
                .iter()
                .rposition(|&s| split(s).is_ok())
                .map_or(0, |i| i + 1);
            GetCall {
                component: g.component,
                kind: g.kind,
                value_references: g.value_references.clone(),
                start,
                unrecorded,
            }
        };
        let first: Vec<GetCall> = plan
            .direct_sources_and_probes
            .iter()
            .map(|g| get(g, &mut counts))
            .collect();
        let mut late: Vec<Group> = plan
            .late_probe_reads
            .iter()
            .map(|g| Group {
                slots: g.slots.iter().map(|p| connections + p).collect(),
                ..g.clone()
            })
            .collect();
        // Per turn, the registers of the receiver's externals and then the reads of the
        // outputs feeding it through: its Real set takes the externals first, so that where
        // one read feeds it, its values lie in consecutive registers.
        // A late probe joins the first read of its component and type in a turn: the turns
        // come after that component's own, so its inputs are final there, as after the sets.
        let mut external_registers = Vec::new();
        // per turn: (the externals' (register, value reference), the reads)
        type Turn = (Vec<(usize, u32)>, Vec<GetCall>);
        let feeding: Vec<Turn> = plan
            .turns
            .iter()
            .map(|&r| {
                let externals = plan.externals_of[r]
                    .iter()
                    .map(|&e| {
                        let register = counts[Kind::Real as usize];
                        counts[Kind::Real as usize] += 1;
                        external_registers.push((e, register));
                        (register, master.externals[e].to.1)
                    })
                    .collect();
                let gets = plan.feedthrough_sources_of[r]
                    .iter()
                    .map(|g| {
                        let mut g = g.clone();
                        let same = |l: &Group| l.component == g.component && l.kind == g.kind;
                        if let Some(i) = late.iter().position(same) {
                            let probes = late.remove(i);
                            g.value_references.extend(probes.value_references);
                            g.slots.extend(probes.slots);
                        }
                        get(&g, &mut counts)
                    })
                    .collect();
                (externals, gets)
            })
            .collect();
        let late: Vec<GetCall> = late.iter().map(|g| get(g, &mut counts)).collect();
        let mut calls: Vec<OnePassCall> = first.into_iter().map(OnePassCall::Get).collect();
        for (&r, (externals, gets)) in plan.turns.iter().zip(feeding) {
            calls.extend(gets.into_iter().map(OnePassCall::Get));
            let mut sets = set_calls(&plan.inputs_of[r], &externals, |k| source_of[k]);
            for s in sets.iter_mut().filter(|s| s.kind == Kind::Real) {
                let registers = s.externals.iter().chain(s.sources.iter().map(|(r, _)| r));
                s.contiguous = consecutive(registers.copied());
            }
            calls.extend(sets.into_iter().map(OnePassCall::Set));
        }
        calls.extend(late.into_iter().map(OnePassCall::Get));
        // every connection's receiver takes a turn, so each source is read by some call
        debug_assert!(source_of.iter().all(|&r| r != usize::MAX));
        for &(probe, connection) in &plan.probe_inputs {
            let kind = master.connections[connection].kind;
            cells.push((first_probe + probe, kind, source_of[connection]));
        }
        let [reals, integers, booleans, strings] = counts;
        OnePass {
            registers: Store {
                reals: vec![0.0; reals],
                integers: vec![0; integers],
                booleans: vec![false; booleans],
                strings: vec![String::new(); strings],
            },
            calls,
            cells,
            externals: external_registers,
        }
    }

    /// Writes into `set` the value each connected input was last set to (a one-pass step
    /// does not keep it), for a row made the general way after the step.
    fn values_set(&self, set: &mut Store) {
        let registers = &self.registers;
        for call in &self.calls {
            let OnePassCall::Set(s) = call else { continue };
            for &(r, k) in &s.sources {
                match s.kind {
                    Kind::Real => set.reals[k] = registers.reals[r],
                    Kind::Integer => set.integers[k] = registers.integers[r],
                    Kind::Boolean => set.booleans[k] = registers.booleans[r],
                    Kind::String => set.strings[k].clone_from(&registers.strings[r]),
                }
            }
        }
    }
}

/// The inputs a set call gathers: (value reference, the value in `read`, connection).
fn gathered<'v, T>(s: &'v SetCall, read: &'v [T]) -> impl Iterator<Item = (u32, &'v T, usize)> {
    s.sources
        .iter()
        .zip(&s.value_references[s.externals.len()..])
        .map(|(&(r, k), &vr)| (vr, &read[r], k))
}

/// Makes `s` with the connected inputs whose value in `read` changed (or that were never
/// set), and no call when there is none. Whether it set any.
fn set_changed<S: Simulator>(
    components: &mut [Component<S>],
    s: &SetCall,
    read: &Store,
    set: &mut Store,
    primed: &mut [bool],
    b: &mut Buffers,
) -> Result<bool, EngineError> {
    // the buffers grow to the largest call once and are written in place after
    let most = s.value_references.len();
    let vrs = sized(&mut b.value_references, most);
    let values = &mut b.values;
    let n = match s.kind {
        Kind::Real => changed_of(
            s,
            &read.reals,
            &mut set.reals,
            primed,
            vrs,
            &mut values.reals,
        ),
        Kind::Integer => {
            let out = &mut values.integers;
            changed_of(s, &read.integers, &mut set.integers, primed, vrs, out)
        }
        Kind::Boolean => {
            let out = &mut values.booleans;
            changed_of(s, &read.booleans, &mut set.booleans, primed, vrs, out)
        }
        Kind::String => {
            let out = &mut values.strings;
            changed_of(s, &read.strings, &mut set.strings, primed, vrs, out)
        }
    };
    if n == 0 {
        return Ok(false);
    }
    let vrs = &b.value_references[..n];
    set_values(&mut components[s.component], s.kind, vrs, values)?;
    Ok(true)
}

/// [`changed_values`] of one type, `out` grown to the call's size.
fn changed_of<T: Clone + PartialEq + Default>(
    s: &SetCall,
    read: &[T],
    set: &mut [T],
    primed: &mut [bool],
    vrs: &mut [u32],
    out: &mut Vec<T>,
) -> usize {
    let out = sized(out, s.value_references.len());
    changed_values(gathered(s, read), set, primed, vrs, out)
}

/// Makes `s` with every value: its externals', then each connected input's, from the
/// registers `read`; as they lie when they are consecutive ([`SetCall::contiguous`]).
fn set_every<S: Simulator>(
    components: &mut [Component<S>],
    s: &SetCall,
    read: &Store,
    b: &mut Buffers,
) -> Result<(), EngineError> {
    fn copy<T: Clone>(s: &SetCall, read: &[T], out: &mut [T]) {
        for (x, &(r, _)) in out.iter_mut().zip(&s.sources) {
            x.clone_from(&read[r]);
        }
    }
    let n = s.value_references.len();
    let values = &mut b.values;
    match s.kind {
        Kind::Real => {
            let reals: &[f64] = match s.contiguous {
                Some(first) => &read.reals[first..first + n],
                None => {
                    let out = sized(&mut values.reals, n);
                    let (externals, connected) = out.split_at_mut(s.externals.len());
                    for (x, &r) in externals.iter_mut().zip(&s.externals) {
                        *x = read.reals[r];
                    }
                    copy(s, &read.reals, connected);
                    out
                }
            };
            let component = &mut components[s.component];
            let r = component.simulator.set_real(&s.value_references, reals);
            return call(component, r);
        }
        Kind::Integer => copy(s, &read.integers, sized(&mut values.integers, n)),
        Kind::Boolean => copy(s, &read.booleans, sized(&mut values.booleans, n)),
        Kind::String => copy(s, &read.strings, sized(&mut values.strings, n)),
    }
    set_values(
        &mut components[s.component],
        s.kind,
        &s.value_references,
        values,
    )
}

/// One set call of `kind`, the values the first of that type in `values`.
#[inline(always)]
fn set_values<S: Simulator>(
    component: &mut Component<S>,
    kind: Kind,
    vrs: &[u32],
    values: &Store,
) -> Result<(), EngineError> {
    if kind != Kind::Real {
        let r = set_other(&mut component.simulator, kind, vrs, values);
        return call(component, r);
    }
    let r = component
        .simulator
        .set_real(vrs, &values.reals[..vrs.len()]);
    call(component, r)
}

/// [`set_values`] of the types other than Real, out of line.
#[inline(never)]
fn set_other<S: Simulator>(
    sim: &mut S,
    kind: Kind,
    vrs: &[u32],
    values: &Store,
) -> Result<(), CallError> {
    let n = vrs.len();
    match kind {
        Kind::Real => sim.set_real(vrs, &values.reals[..n]),
        Kind::Integer => sim.set_integer(vrs, &values.integers[..n]),
        Kind::Boolean => sim.set_boolean(vrs, &values.booleans[..n]),
        Kind::String => sim.set_string(vrs, &values.strings[..n]),
    }
}

/// The first of `registers` when they are consecutive (and there is one at least).
fn consecutive(mut registers: impl Iterator<Item = usize>) -> Option<usize> {
    let first = registers.next()?;
    let mut next = first + 1;
    registers
        .all(|r| {
            let follows = r == next;
            next += 1;
            follows
        })
        .then_some(first)
}

/// The set calls of a receiver's groups of connected inputs, the `externals` (register, value
/// reference) going first into its Real call; `register` says where a connection's source
/// value is read from.
fn set_calls(
    groups: &[Group],
    externals: &[(usize, u32)],
    register: impl Fn(usize) -> usize,
) -> Vec<SetCall> {
    groups
        .iter()
        .map(|g| {
            let externals = if g.kind == Kind::Real { externals } else { &[] };
            SetCall {
                component: g.component,
                kind: g.kind,
                value_references: externals
                    .iter()
                    .map(|&(_, vr)| vr)
                    .chain(g.value_references.iter().copied())
                    .collect(),
                externals: externals.iter().map(|&(r, _)| r).collect(),
                sources: g.slots.iter().map(|&k| (register(k), k)).collect(),
                contiguous: None,
            }
        })
        .collect()
}

/// One get call of `kind` on `component`, its values written to `into` from `start` on (the
/// array grown if need be), every Real checked finite.
#[inline(always)]
fn get_call<S: Simulator>(
    components: &mut [Component<S>],
    (component, kind): (usize, Kind),
    vrs: &[u32],
    into: &mut Store,
    start: usize,
) -> Result<(), EngineError> {
    let component = &mut components[component];
    if kind != Kind::Real {
        return get_other(component, kind, vrs, into, start);
    }
    get_reals(
        component,
        vrs,
        &mut sized(&mut into.reals, start + vrs.len())[start..],
    )
}

/// A Real get into `values`, every value checked finite.
#[inline(always)]
fn get_reals<S: Simulator>(
    component: &mut Component<S>,
    vrs: &[u32],
    values: &mut [f64],
) -> Result<(), EngineError> {
    let r = component.simulator.get_real(vrs, values);
    call(component, r)?;
    if values.iter().any(|x| !x.is_finite()) {
        return Err(non_finite(component, vrs, values));
    }
    Ok(())
}

#[cold]
fn non_finite<S>(component: &Component<S>, vrs: &[u32], values: &[f64]) -> EngineError {
    let (value, value_reference) = values
        .iter()
        .zip(vrs)
        .find(|(x, _)| !x.is_finite())
        .map_or((f64::NAN, 0), |(&x, &vr)| (x, vr));
    EngineError::NonFinite {
        component: component.name.clone(),
        value_reference,
        value,
    }
}

/// [`get_call`] of the types other than Real, out of line.
#[inline(never)]
fn get_other<S: Simulator>(
    component: &mut Component<S>,
    kind: Kind,
    vrs: &[u32],
    into: &mut Store,
    start: usize,
) -> Result<(), EngineError> {
    let sim = &mut component.simulator;
    let n = vrs.len();
    let end = start + n;
    match kind {
        Kind::Real => get_reals(component, vrs, &mut sized(&mut into.reals, end)[start..])?,
        Kind::Integer => {
            let r = sim.get_integer(vrs, &mut sized(&mut into.integers, end)[start..]);
            call(component, r)?;
        }
        Kind::Boolean => {
            let r = sim.get_boolean(vrs, &mut sized(&mut into.booleans, end)[start..]);
            call(component, r)?;
        }
        Kind::String => {
            let r = sim.get_string(vrs);
            let got = call(component, r)?;
            if got.len() != n {
                return Err(EngineError::Call {
                    component: component.name.clone(),
                    source: CallError::new(format!(
                        "{} values returned for {n} value references",
                        got.len()
                    )),
                });
            }
            for (cell, x) in sized(&mut into.strings, end)[start..].iter_mut().zip(got) {
                *cell = x;
            }
        }
    }
    Ok(())
}

/// [`get_call`] of a group into the start of the buffers.
fn get_group<S: Simulator>(
    components: &mut [Component<S>],
    g: &Group,
    b: &mut Buffers,
) -> Result<(), EngineError> {
    get_call(
        components,
        (g.component, g.kind),
        &g.value_references,
        &mut b.values,
        0,
    )
}

/// Puts the values of a get call where its group's slots say: a slot `to_row` maps is a row
/// cell, any other a connection of `read`.
fn scatter(
    g: &Group,
    b: &mut Buffers,
    read: &mut Store,
    to_row: impl Fn(usize) -> Option<usize>,
    row: &mut [Value],
) {
    let slots = &g.slots;
    match g.kind {
        Kind::Real => {
            let values = b.values.reals.iter().copied();
            scatter_values(slots, values, &mut read.reals, &to_row, row, Value::Real)
        }
        Kind::Integer => {
            let values = b.values.integers.iter().copied();
            scatter_values(
                slots,
                values,
                &mut read.integers,
                &to_row,
                row,
                Value::Integer,
            )
        }
        Kind::Boolean => {
            let values = b.values.booleans.iter().copied();
            scatter_values(
                slots,
                values,
                &mut read.booleans,
                &to_row,
                row,
                Value::Boolean,
            )
        }
        Kind::String => {
            let values = b.values.strings.iter_mut().map(std::mem::take);
            scatter_values(
                slots,
                values,
                &mut read.strings,
                &to_row,
                row,
                Value::String,
            )
        }
    }
}

/// Writes a Real into a row cell; the cell holds a Real from the first row on, which this
/// overwrites in place (assigning a whole [`Value`] would drop the old one first).
#[inline]
fn set_real_cell(cell: &mut Value, x: f64) {
    match cell {
        Value::Real(old) => *old = x,
        other => *other = Value::Real(x),
    }
}

/// Writes value `k` of `kind` in `from` into a row cell, in place where the cell holds that
/// type already (a Real or a String from the first row on).
#[inline]
fn write_cell(cell: &mut Value, from: &Store, kind: Kind, k: usize) {
    match (cell, kind) {
        (Value::Real(x), Kind::Real) => *x = from.reals[k],
        (Value::String(text), Kind::String) => text.clone_from(&from.strings[k]),
        (cell, kind) => *cell = from.value(kind, k),
    }
}

/// [`scatter`] for the values of one type, `wrap` making a row cell of one.
fn scatter_values<T>(
    slots: &[usize],
    values: impl Iterator<Item = T>,
    store: &mut [T],
    to_row: &impl Fn(usize) -> Option<usize>,
    row: &mut [Value],
    wrap: fn(T) -> Value,
) {
    for (&slot, x) in slots.iter().zip(values) {
        match to_row(slot) {
            Some(cell) => row[cell] = wrap(x),
            None => store[slot] = x,
        }
    }
}
