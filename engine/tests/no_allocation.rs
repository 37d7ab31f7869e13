//! The master allocates nothing per communication step: a run of 2000 steps makes exactly as
//! many heap allocations as a run of 1000, under each scheme, with Real, Integer and Boolean
//! connections, an external signal and probes of each. Counted by a wrapping global allocator,
//! per thread: the test harness's own thread allocates while the test runs (a shared count
//! once gave 113 against 109 on a fresh machine).

use cosim::{
    Algorithm, CallError, Component, Connection, External, Kind, LogEntry, LogLine, Master,
    Observer, ObserverError, Probe, Setup, Simulator, StepOutcome, Value,
};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // const-initialised and without a destructor: reading it never allocates
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|n| n.set(n.get() + 1));
}

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter is the
// calling thread's own.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: the caller's layout contract is passed on as it is.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: as for `alloc` and `dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Real input 0 integrated into output 10, Real output 11 = 2 * input (feeds through);
/// Integer output 20 = steps taken, Integer input 21; Boolean output 30 = state > 0, input 31.
#[derive(Default)]
struct Toy {
    input: f64,
    state: f64,
    steps: i32,
    count_in: i32,
    flag_in: bool,
}

impl Simulator for Toy {
    fn setup_experiment(&mut self, _: f64, _: Option<f64>) -> Result<(), CallError> {
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            *v = match vr {
                0 => self.input,
                10 => self.state,
                _ => 2.0 * self.input,
            };
        }
        Ok(())
    }
    fn set_real(&mut self, _: &[u32], values: &[f64]) -> Result<(), CallError> {
        self.input = values[0];
        Ok(())
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            *v = if *vr == 20 { self.steps } else { self.count_in };
        }
        Ok(())
    }
    fn set_integer(&mut self, _: &[u32], values: &[i32]) -> Result<(), CallError> {
        self.count_in = values[0];
        Ok(())
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            *v = if *vr == 30 {
                self.state > 0.0
            } else {
                self.flag_in
            };
        }
        Ok(())
    }
    fn set_boolean(&mut self, _: &[u32], values: &[bool]) -> Result<(), CallError> {
        self.flag_in = values[0];
        Ok(())
    }
    fn do_step(&mut self, _: f64, step: f64) -> Result<StepOutcome, CallError> {
        self.state += self.input * step;
        self.steps += 1;
        Ok(StepOutcome::Completed)
    }
    fn terminate(&mut self) -> Result<(), CallError> {
        Ok(())
    }
    fn take_log(&mut self) -> Vec<LogLine> {
        Vec::new()
    }
}

/// Keeps a running sum of the first probe: no allocation per row.
#[derive(Default)]
struct Sum {
    total: f64,
    rows: u64,
}

impl Observer for Sum {
    fn columns(&mut self, _: &[String]) -> Result<(), ObserverError> {
        Ok(())
    }
    fn row(&mut self, values: &[Value]) -> Result<(), ObserverError> {
        self.total += values.get(2).and_then(Value::as_f64).unwrap_or(0.0);
        self.rows += 1;
        Ok(())
    }
    fn log(&mut self, _: LogEntry) {}
}

fn allocations_of_a_run(steps: u64, algorithm: Algorithm) -> (u64, u64) {
    let link = |from: (usize, u32), to: (usize, u32), kind: Kind, feedthrough: bool| Connection {
        from,
        to,
        kind,
        feedthrough,
        label: String::new(),
    };
    let probe = |component: usize, value_reference: u32, kind: Kind| Probe {
        component,
        value_reference,
        kind,
        name: format!("{component}.{value_reference}"),
        // outputs 10 (the state) and 20 (steps) depend on no input: read with the sources
        feedthrough: !matches!(value_reference, 10 | 20),
    };
    let mut master = Master {
        components: (0..2)
            .map(|i| Component {
                name: format!("toy{i}"),
                simulator: Toy::default(),
            })
            .collect(),
        connections: vec![
            link((0, 11), (1, 0), Kind::Real, true),
            link((0, 20), (1, 21), Kind::Integer, false),
            link((1, 30), (0, 31), Kind::Boolean, false),
        ],
        externals: vec![External {
            to: (0, 0),
            signal: Box::new(|t: f64| t.sin()),
            name: "u".into(),
        }],
        probes: vec![
            probe(1, 10, Kind::Real),
            probe(0, 20, Kind::Integer),
            probe(1, 0, Kind::Real),
            probe(1, 21, Kind::Integer),
            probe(0, 31, Kind::Boolean),
        ],
    };
    let setup = Setup::new(0.0, steps as f64 * 1e-3, 1e-3, algorithm);
    let mut sum = Sum::default();
    let before = allocations();
    master.stream(&setup, &mut sum).expect("runs");
    let after = allocations();
    assert_eq!(sum.rows, steps + 1);
    (after - before, sum.rows)
}

#[test]
fn a_step_allocates_nothing() {
    // what the process allocates once, on first use, is not the step's
    allocations_of_a_run(10, Algorithm::Sampled);
    for algorithm in Algorithm::ALL {
        let (short, _) = allocations_of_a_run(1000, algorithm);
        let (long, _) = allocations_of_a_run(2000, algorithm);
        println!("{algorithm}: {short} allocations for 1000 steps, {long} for 2000");
        assert_eq!(short, long, "{algorithm}: allocations grow with the steps");
    }
}
