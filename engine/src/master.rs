//! The master: fixed communication step, Gauss-Seidel or Jacobi ordering, initialisation to a
//! fixed point, exact landing on the stop time, clean stop on failure with the results so far.

use crate::simulator::{CallError, Kind, Severity, Simulator, Value};
use serde::{Deserialize, Serialize};

/// How inputs are updated at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// Inputs updated receiver by receiver from the latest outputs, in an order where a
    /// component whose outputs feed through gets its inputs first, repeated until no input
    /// changes; then every component steps from t_k.
    #[default]
    GaussSeidel,
    /// Every connected output read first, then every input set; then every component steps.
    Jacobi,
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

/// A Real input driven by a function of time.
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
}

#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub algorithm: Algorithm,
}

/// The recorded results: one row per communication point, start and stop included.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Results {
    /// `time`, the externals' names, then the probes' names.
    pub columns: Vec<String>,
    /// One value per column: time and the externals are Real, each probe of its own type.
    pub rows: Vec<Vec<Value>>,
    /// What the simulators logged, in order.
    pub log: Vec<LogEntry>,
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
        let mut out = self.columns.join(",");
        out.push('\n');
        for row in &self.rows {
            let cells: Vec<String> = row.iter().map(Value::to_string).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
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
    /// Raised by the caller while preparing a run (loading, instantiating, setting parameters).
    #[error("{0}")]
    Preparation(String),
}

/// Why a run stopped early; `results` hold everything up to that point.
#[derive(Debug)]
pub struct Failure {
    pub time: f64,
    /// Boxed: a failure ends a run, and this keeps the `Result`s that carry one small.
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

impl<'a, S: Simulator> Master<'a, S> {
    /// One get call of the given type, every Real checked finite.
    fn get_many(&mut self, c: usize, kind: Kind, vrs: &[u32]) -> Result<Vec<Value>, EngineError> {
        let component = &mut self.components[c];
        let sim = &mut component.simulator;
        let got: Result<Vec<Value>, CallError> = match kind {
            Kind::Real => {
                let mut v = vec![0.0; vrs.len()];
                sim.get_real(vrs, &mut v)
                    .map(|()| v.into_iter().map(Value::Real).collect())
            }
            Kind::Integer => {
                let mut v = vec![0; vrs.len()];
                sim.get_integer(vrs, &mut v)
                    .map(|()| v.into_iter().map(Value::Integer).collect())
            }
            Kind::Boolean => {
                let mut v = vec![false; vrs.len()];
                sim.get_boolean(vrs, &mut v)
                    .map(|()| v.into_iter().map(Value::Boolean).collect())
            }
            Kind::String => sim
                .get_string(vrs)
                .map(|v| v.into_iter().map(Value::String).collect()),
        };
        let values = call(component, got)?;
        if values.len() != vrs.len() {
            return Err(EngineError::Call {
                component: component.name.clone(),
                source: CallError::new(format!(
                    "{} values returned for {} value references",
                    values.len(),
                    vrs.len()
                )),
            });
        }
        for (vr, v) in vrs.iter().zip(&values) {
            if let Value::Real(x) = v {
                if !x.is_finite() {
                    return Err(EngineError::NonFinite {
                        component: component.name.clone(),
                        value_reference: *vr,
                        value: *x,
                    });
                }
            }
        }
        Ok(values)
    }

    /// One set call of the given type; every value must be of it.
    fn set_many(
        &mut self,
        c: usize,
        kind: Kind,
        vrs: &[u32],
        values: &[Value],
    ) -> Result<(), EngineError> {
        let component = &mut self.components[c];
        let sim = &mut component.simulator;
        let mistyped = || CallError::new(format!("a value to set is not {kind:?}"));
        let set = match kind {
            Kind::Real => values
                .iter()
                .map(|v| match v {
                    Value::Real(x) => Ok(*x),
                    _ => Err(mistyped()),
                })
                .collect::<Result<Vec<_>, _>>()
                .and_then(|v| sim.set_real(vrs, &v)),
            Kind::Integer => values
                .iter()
                .map(|v| match v {
                    Value::Integer(i) => Ok(*i),
                    _ => Err(mistyped()),
                })
                .collect::<Result<Vec<_>, _>>()
                .and_then(|v| sim.set_integer(vrs, &v)),
            Kind::Boolean => values
                .iter()
                .map(|v| match v {
                    Value::Boolean(b) => Ok(*b),
                    _ => Err(mistyped()),
                })
                .collect::<Result<Vec<_>, _>>()
                .and_then(|v| sim.set_boolean(vrs, &v)),
            Kind::String => values
                .iter()
                .map(|v| match v {
                    Value::String(s) => Ok(s.clone()),
                    _ => Err(mistyped()),
                })
                .collect::<Result<Vec<_>, _>>()
                .and_then(|v| sim.set_string(vrs, &v)),
        };
        call(component, set)
    }

    fn set_externals(&mut self, t: f64) -> Result<(), EngineError> {
        for i in 0..self.externals.len() {
            let value = (self.externals[i].signal)(t);
            let (c, vr) = self.externals[i].to;
            self.set_many(c, Kind::Real, &[vr], &[Value::Real(value)])?;
        }
        Ok(())
    }

    /// Receivers in an order where a component whose outputs feed through from its inputs
    /// gets its inputs before the components it feeds (a topological order; what remains
    /// of a cycle keeps the components' order). Each entry: receiver and its connections.
    pub fn schedule(&self) -> Vec<(usize, Vec<usize>)> {
        let n = self.components.len();
        let mut before = vec![Vec::new(); n];
        for c in &self.connections {
            if c.feedthrough && c.from.0 != c.to.0 && !before[c.to.0].contains(&c.from.0) {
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
            .into_iter()
            .map(|receiver| {
                let incoming = (0..self.connections.len())
                    .filter(|&i| self.connections[i].to.0 == receiver)
                    .collect();
                (receiver, incoming)
            })
            .filter(|(_, incoming): &(usize, Vec<usize>)| !incoming.is_empty())
            .collect()
    }

    /// The current values of the given connections' sources, one call per source component
    /// and type.
    fn read_sources(&mut self, connections: &[usize]) -> Result<Vec<Value>, EngineError> {
        let mut values = vec![Value::Real(0.0); connections.len()];
        for source in 0..self.components.len() {
            for kind in KINDS {
                let picked: Vec<usize> = (0..connections.len())
                    .filter(|&k| {
                        let c = &self.connections[connections[k]];
                        c.from.0 == source && c.kind == kind
                    })
                    .collect();
                if picked.is_empty() {
                    continue;
                }
                let vrs: Vec<u32> = picked
                    .iter()
                    .map(|&k| self.connections[connections[k]].from.1)
                    .collect();
                for (k, v) in picked.into_iter().zip(self.get_many(source, kind, &vrs)?) {
                    values[k] = v;
                }
            }
        }
        Ok(values)
    }

    /// Sets the connections whose value changed, one call per receiver and type.
    fn write_inputs(
        &mut self,
        receiver: usize,
        connections: &[usize],
        values: &[Value],
        last: &mut [Option<Value>],
    ) -> Result<bool, EngineError> {
        let mut any = false;
        for kind in KINDS {
            let mut vrs = Vec::new();
            let mut changed = Vec::new();
            for (&i, value) in connections.iter().zip(values) {
                if self.connections[i].kind == kind && last[i].as_ref() != Some(value) {
                    vrs.push(self.connections[i].to.1);
                    changed.push(value.clone());
                    last[i] = Some(value.clone());
                }
            }
            if !vrs.is_empty() {
                self.set_many(receiver, kind, &vrs, &changed)?;
                any = true;
            }
        }
        Ok(any)
    }

    /// Gauss-Seidel: inputs updated receiver by receiver (in [`Self::schedule`] order) from
    /// the latest outputs, passes repeated until no input changes. Returns the passes taken.
    fn propagate_to_fixed_point(
        &mut self,
        schedule: &[(usize, Vec<usize>)],
        last: &mut [Option<Value>],
    ) -> Result<usize, EngineError> {
        for pass in 1..=MAX_PROPAGATION_PASSES {
            let mut changed = false;
            for (receiver, incoming) in schedule {
                let values = self.read_sources(incoming)?;
                changed |= self.write_inputs(*receiver, incoming, &values, last)?;
            }
            if !changed {
                return Ok(pass);
            }
        }
        Err(EngineError::AlgebraicLoop {
            passes: MAX_PROPAGATION_PASSES,
        })
    }

    /// Jacobi: every connected output read first, then every input set.
    fn propagate_once(
        &mut self,
        schedule: &[(usize, Vec<usize>)],
        last: &mut [Option<Value>],
    ) -> Result<(), EngineError> {
        let all: Vec<usize> = (0..self.connections.len()).collect();
        let values = self.read_sources(&all)?;
        for (receiver, incoming) in schedule {
            let mine: Vec<Value> = incoming.iter().map(|&i| values[i].clone()).collect();
            self.write_inputs(*receiver, incoming, &mine, last)?;
        }
        Ok(())
    }

    /// Moves what the simulators logged into the results (their buffers stay small).
    fn collect_log(&mut self, t: f64, results: &mut Results) {
        for c in &mut self.components {
            for r in c.simulator.take_log() {
                results.log.push(LogEntry {
                    time: t,
                    component: c.name.clone(),
                    status: r.status,
                    category: r.category,
                    message: r.message,
                });
            }
        }
    }

    fn record(&mut self, t: f64, results: &mut Results) -> Result<(), EngineError> {
        let mut row = Vec::with_capacity(1 + self.externals.len() + self.probes.len());
        row.push(Value::Real(t));
        for e in &self.externals {
            row.push(Value::Real((e.signal)(t)));
        }
        let mut values = vec![Value::Real(0.0); self.probes.len()];
        for c in 0..self.components.len() {
            for kind in KINDS {
                let picked: Vec<usize> = (0..self.probes.len())
                    .filter(|&i| self.probes[i].component == c && self.probes[i].kind == kind)
                    .collect();
                if picked.is_empty() {
                    continue;
                }
                let vrs: Vec<u32> = picked
                    .iter()
                    .map(|&i| self.probes[i].value_reference)
                    .collect();
                for (i, v) in picked.into_iter().zip(self.get_many(c, kind, &vrs)?) {
                    values[i] = v;
                }
            }
        }
        row.extend(values);
        results.rows.push(row);
        Ok(())
    }

    /// Runs from `setup.start` to `setup.stop`. The simulators must be instantiated with their
    /// parameters set; this sets up the experiment, initialises, steps and terminates.
    pub fn run(&mut self, setup: &Setup) -> Result<Results, Failure> {
        let mut results = Results {
            columns: std::iter::once("time".to_string())
                .chain(self.externals.iter().map(|e| e.name.clone()))
                .chain(self.probes.iter().map(|p| p.name.clone()))
                .collect(),
            rows: Vec::new(),
            log: Vec::new(),
        };
        let mut time = setup.start;
        let outcome = self.run_inner(setup, &mut results, &mut time);
        self.collect_log(time, &mut results);
        match outcome {
            Ok(()) => Ok(results),
            Err(error) => Err(Failure {
                time,
                error: Box::new(error),
                results,
            }),
        }
    }

    fn run_inner(
        &mut self,
        setup: &Setup,
        results: &mut Results,
        time: &mut f64,
    ) -> Result<(), EngineError> {
        let Setup {
            start, stop, step, ..
        } = *setup;
        if !(step > 0.0 && stop > start) {
            return Err(EngineError::InvalidSetup { start, stop, step });
        }
        self.collect_log(start, results);
        for c in &mut self.components {
            let r = c.simulator.setup_experiment(start, Some(stop));
            call(c, r)?;
            let r = c.simulator.enter_initialization_mode();
            call(c, r)?;
        }
        let schedule = self.schedule();
        let mut last = vec![None; self.connections.len()];
        self.set_externals(start)?;
        // Initialisation always iterates: that is where algebraic dependencies settle.
        self.propagate_to_fixed_point(&schedule, &mut last)?;
        for c in &mut self.components {
            let r = c.simulator.exit_initialization_mode();
            call(c, r)?;
        }

        // t_k = start + k h, computed from k so that no rounding accumulates; the last step
        // is shortened to land exactly on stop.
        let tolerance = 1e-9 * step;
        let mut k: u64 = 0;
        loop {
            let t = start + k as f64 * step;
            let t = if t > stop - tolerance { stop } else { t };
            *time = t;
            self.set_externals(t)?;
            match setup.algorithm {
                Algorithm::GaussSeidel => {
                    self.propagate_to_fixed_point(&schedule, &mut last)?;
                }
                Algorithm::Jacobi => self.propagate_once(&schedule, &mut last)?,
            }
            self.record(t, results)?;
            if t >= stop {
                break;
            }
            let next = (start + (k + 1) as f64 * step).min(stop);
            let next = if next > stop - tolerance { stop } else { next };
            let h = next - t;
            for c in &mut self.components {
                let r = c.simulator.do_step(t, h);
                call(c, r)?;
            }
            self.collect_log(next, results);
            k += 1;
        }
        for c in &mut self.components {
            let r = c.simulator.terminate();
            call(c, r)?;
        }
        Ok(())
    }
}
