//! The co-simulation algorithm: fixed communication step, Gauss-Seidel or Jacobi ordering,
//! initialisation to a fixed point, exact landing on the stop time, clean stop on failure.
//!
//! It knows nothing of suspensions: components are any FMI 2.0 CS slaves, connections join
//! Real outputs to Real inputs, and external signals (the road) drive inputs as functions of
//! time.

use crate::import::{ImportError, Slave};
use crate::scenario::Algorithm;

pub struct Component {
    pub name: String,
    pub slave: Slave,
}

/// A Real output of one component feeding a Real input of another.
#[derive(Debug, Clone, PartialEq)]
pub struct Connection {
    pub from: (usize, u32),
    pub to: (usize, u32),
    /// `component:variable -> component:variable`, for messages
    pub label: String,
}

/// An input driven by a function of time.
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
    pub rows: Vec<Vec<f64>>,
}

impl Results {
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }

    pub fn to_csv(&self) -> String {
        let mut out = self.columns.join(",");
        out.push('\n');
        for row in &self.rows {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}

/// Why a run stopped early; `results` hold everything up to that point.
#[derive(Debug)]
pub struct Failure {
    pub time: f64,
    pub message: String,
    pub results: Results,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "stopped at t = {} s: {}", self.time, self.message)
    }
}

/// Most passes the initial fixed point may take before the loop counts as algebraic.
const MAX_PROPAGATION_PASSES: usize = 50;

pub struct Master<'a> {
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub externals: Vec<External<'a>>,
    pub probes: Vec<Probe>,
}

fn call_error(component: &str, e: ImportError) -> String {
    format!("{component}: {e}")
}

impl<'a> Master<'a> {
    fn get(&mut self, (c, vr): (usize, u32)) -> Result<f64, String> {
        let mut v = [0.0];
        let component = &mut self.components[c];
        component
            .slave
            .get_real(&[vr], &mut v)
            .map_err(|e| call_error(&component.name, e))?;
        if !v[0].is_finite() {
            return Err(format!(
                "{}: fmi2GetReal returned {} for value reference {vr}",
                component.name, v[0]
            ));
        }
        Ok(v[0])
    }

    fn set(&mut self, (c, vr): (usize, u32), value: f64) -> Result<(), String> {
        let component = &mut self.components[c];
        component
            .slave
            .set_real(&[vr], &[value])
            .map_err(|e| call_error(&component.name, e))?;
        Ok(())
    }

    fn set_externals(&mut self, t: f64) -> Result<(), String> {
        for i in 0..self.externals.len() {
            let value = (self.externals[i].signal)(t);
            self.set(self.externals[i].to, value)?;
        }
        Ok(())
    }

    /// Connections grouped by the component that receives them, in component order.
    fn by_receiver(&self) -> Vec<Vec<usize>> {
        let mut groups = vec![Vec::new(); self.components.len()];
        for (i, c) in self.connections.iter().enumerate() {
            groups[c.to.0].push(i);
        }
        groups
    }

    /// Gauss-Seidel: inputs updated component by component from the latest outputs, passes
    /// repeated until no input changes. Returns the number of passes.
    fn propagate_to_fixed_point(&mut self, last: &mut [Option<f64>]) -> Result<usize, String> {
        let groups = self.by_receiver();
        for pass in 1..=MAX_PROPAGATION_PASSES {
            let mut changed = false;
            for group in &groups {
                for &i in group {
                    let value = self.get(self.connections[i].from)?;
                    if last[i] != Some(value) {
                        self.set(self.connections[i].to, value)?;
                        last[i] = Some(value);
                        changed = true;
                    }
                }
            }
            if !changed {
                return Ok(pass);
            }
        }
        Err(format!(
            "the connected inputs did not reach a fixed point in {MAX_PROPAGATION_PASSES} passes (an algebraic loop?)"
        ))
    }

    /// Jacobi: every connected output read first, then every input set.
    fn propagate_once(&mut self, last: &mut [Option<f64>]) -> Result<(), String> {
        let values: Vec<f64> = (0..self.connections.len())
            .map(|i| self.get(self.connections[i].from))
            .collect::<Result<_, _>>()?;
        for (i, value) in values.into_iter().enumerate() {
            self.set(self.connections[i].to, value)?;
            last[i] = Some(value);
        }
        Ok(())
    }

    fn record(&mut self, t: f64, results: &mut Results) -> Result<(), String> {
        let mut row = Vec::with_capacity(1 + self.externals.len() + self.probes.len());
        row.push(t);
        for e in &self.externals {
            row.push((e.signal)(t));
        }
        for i in 0..self.probes.len() {
            let p = &self.probes[i];
            row.push(self.get((p.component, p.value_reference))?);
        }
        results.rows.push(row);
        Ok(())
    }

    /// Runs from `setup.start` to `setup.stop`. The FMUs must be instantiated with their
    /// parameters set; this sets up the experiment, initialises, steps and terminates.
    pub fn run(&mut self, setup: &Setup) -> Result<Results, Failure> {
        let mut results = Results {
            columns: std::iter::once("time".to_string())
                .chain(self.externals.iter().map(|e| e.name.clone()))
                .chain(self.probes.iter().map(|p| p.name.clone()))
                .collect(),
            rows: Vec::new(),
        };
        let mut time = setup.start;
        match self.run_inner(setup, &mut results, &mut time) {
            Ok(()) => Ok(results),
            Err(message) => Err(Failure {
                time,
                message,
                results,
            }),
        }
    }

    fn run_inner(
        &mut self,
        setup: &Setup,
        results: &mut Results,
        time: &mut f64,
    ) -> Result<(), String> {
        let Setup {
            start, stop, step, ..
        } = *setup;
        if !(step > 0.0 && stop > start) {
            return Err(format!(
                "a run needs step > 0 and stop > start (step {step}, start {start}, stop {stop})"
            ));
        }
        for c in &mut self.components {
            c.slave
                .setup_experiment(None, start, Some(stop))
                .map_err(|e| call_error(&c.name, e))?;
            c.slave
                .enter_initialization_mode()
                .map_err(|e| call_error(&c.name, e))?;
        }
        let mut last = vec![None; self.connections.len()];
        self.set_externals(start)?;
        // Initialisation always iterates: that is where algebraic dependencies settle.
        self.propagate_to_fixed_point(&mut last)?;
        for c in &mut self.components {
            c.slave
                .exit_initialization_mode()
                .map_err(|e| call_error(&c.name, e))?;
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
                    self.propagate_to_fixed_point(&mut last)?;
                }
                Algorithm::Jacobi => self.propagate_once(&mut last)?,
            }
            self.record(t, results)?;
            if t >= stop {
                break;
            }
            let next = (start + (k + 1) as f64 * step).min(stop);
            let next = if next > stop - tolerance { stop } else { next };
            let h = next - t;
            for c in &mut self.components {
                c.slave.do_step(t, h).map_err(|e| call_error(&c.name, e))?;
            }
            k += 1;
        }
        for c in &mut self.components {
            c.slave.terminate().map_err(|e| call_error(&c.name, e))?;
        }
        Ok(())
    }
}
