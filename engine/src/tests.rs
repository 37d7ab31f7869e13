//! The engine against an in-memory simulator whose answers are computed by hand.

use crate::*;
use std::cell::RefCell;
use std::rc::Rc;

type Journal = Rc<RefCell<Vec<String>>>;

/// Input value reference 0; outputs 100 (the state, no feedthrough) and 101 (`output(u0,
/// state)`, feedthrough). `do_step` integrates d state/dt = u0 exactly over the step.
struct Mock {
    name: &'static str,
    input: f64,
    /// A second Real input (value reference [`W`]), added to the state's rate.
    input_w: f64,
    state: f64,
    steps: i32,
    count_in: i32,
    flag_in: bool,
    text_in: String,
    output: fn(f64, f64) -> f64,
    journal: Journal,
    fail_from: Option<f64>,
    /// A step that would pass this time ends the run there instead.
    end_at: Option<f64>,
    log: Vec<LogLine>,
}

const U: u32 = 0;
const W: u32 = 1;
const STATE: u32 = 100;
const FEEDTHROUGH: u32 = 101;
/// Integer: steps taken (output) and an Integer input; Boolean: input u > 0 (output, feeds
/// through) and a Boolean input; String: "name:steps" (output) and a String input.
const STEPS: u32 = 200;
const COUNT_IN: u32 = 201;
const POSITIVE: u32 = 300;
const FLAG_IN: u32 = 301;
const LABEL: u32 = 400;
const TEXT_IN: u32 = 401;

impl Mock {
    fn new(name: &'static str, output: fn(f64, f64) -> f64, journal: &Journal) -> Self {
        Mock {
            name,
            input: 0.0,
            input_w: 0.0,
            state: 0.0,
            steps: 0,
            count_in: 0,
            flag_in: false,
            text_in: String::new(),
            output,
            journal: journal.clone(),
            fail_from: None,
            end_at: None,
            log: Vec::new(),
        }
    }

    fn note(&self, what: String) {
        self.journal
            .borrow_mut()
            .push(format!("{} {what}", self.name));
    }
}

impl Simulator for Mock {
    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.note(format!("setup {start} {stop:?}"));
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        self.note("enter".into());
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        self.note("exit".into());
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = match *vr {
                STATE => self.state,
                FEEDTHROUGH => (self.output)(self.input, self.state),
                U => self.input,
                W => self.input_w,
                other => return Err(CallError::new(format!("no value reference {other}"))),
            };
        }
        self.note(format!("get {vrs:?}"));
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            match *vr {
                U => self.input = *v,
                W => self.input_w = *v,
                other => return Err(CallError::new(format!("{other} is not an input"))),
            }
        }
        self.note(format!("set {values:?}"));
        Ok(())
    }
    fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome, CallError> {
        self.note(format!("step {time} {step}"));
        if self.fail_from.is_some_and(|t| time >= t) {
            return Err(CallError::new(format!("cannot step at {time}")));
        }
        if let Some(end) = self.end_at.filter(|&end| time + step > end) {
            self.state += (self.input + self.input_w) * (end - time);
            self.log.push(LogLine {
                status: Severity::Ok,
                category: "logEvents".into(),
                message: format!("end_at reached at {end}"),
            });
            return Ok(StepOutcome::Terminated { time: end });
        }
        self.state += (self.input + self.input_w) * step;
        self.steps += 1;
        self.log.push(LogLine {
            status: Severity::Ok,
            category: "logEvents".into(),
            message: format!("stepped to {}", time + step),
        });
        Ok(StepOutcome::Completed)
    }
    fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = match *vr {
                STEPS => self.steps,
                COUNT_IN => self.count_in,
                other => return Err(CallError::new(format!("no Integer {other}"))),
            };
        }
        Ok(())
    }
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            match *vr {
                COUNT_IN => self.count_in = *v,
                other => return Err(CallError::new(format!("{other} is not an Integer input"))),
            }
        }
        self.note(format!("set integer {values:?}"));
        Ok(())
    }
    fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values.iter_mut()) {
            *v = match *vr {
                POSITIVE => self.input > 0.0,
                FLAG_IN => self.flag_in,
                other => return Err(CallError::new(format!("no Boolean {other}"))),
            };
        }
        Ok(())
    }
    fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            match *vr {
                FLAG_IN => self.flag_in = *v,
                other => return Err(CallError::new(format!("{other} is not a Boolean input"))),
            }
        }
        Ok(())
    }
    fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, CallError> {
        vrs.iter()
            .map(|vr| match *vr {
                LABEL => Ok(format!("{}:{}", self.name, self.steps)),
                TEXT_IN => Ok(self.text_in.clone()),
                other => Err(CallError::new(format!("no String {other}"))),
            })
            .collect()
    }
    fn set_string(&mut self, vrs: &[u32], values: &[String]) -> Result<(), CallError> {
        for (vr, v) in vrs.iter().zip(values) {
            match *vr {
                TEXT_IN => self.text_in = v.clone(),
                other => return Err(CallError::new(format!("{other} is not a String input"))),
            }
        }
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), CallError> {
        self.note("terminate".into());
        Ok(())
    }
    fn take_log(&mut self) -> Vec<LogLine> {
        std::mem::take(&mut self.log)
    }
}

fn link(from: (usize, u32), to: (usize, u32), feedthrough: bool) -> Connection {
    typed_link(from, to, feedthrough, Kind::Real)
}

fn typed_link(from: (usize, u32), to: (usize, u32), feedthrough: bool, kind: Kind) -> Connection {
    Connection {
        from,
        to,
        kind,
        feedthrough,
        label: format!("{from:?} -> {to:?}"),
    }
}

fn probe(component: usize, value_reference: u32, name: &str) -> Probe {
    typed_probe(component, value_reference, Kind::Real, name)
}

fn typed_probe(component: usize, value_reference: u32, kind: Kind, name: &str) -> Probe {
    Probe {
        component,
        value_reference,
        kind,
        name: name.into(),
        // the mock's state depends on no input; everything else is taken to
        feedthrough: value_reference != STATE,
    }
}

fn setup(stop: f64, step: f64, algorithm: Algorithm) -> Setup {
    Setup::new(0.0, stop, step, algorithm)
}

fn master<'a>(components: Vec<Mock>, connections: Vec<Connection>) -> Master<'a, Mock> {
    Master {
        components: components
            .into_iter()
            .map(|m| Component {
                name: m.name.to_string(),
                simulator: m,
            })
            .collect(),
        connections,
        externals: Vec::new(),
        probes: Vec::new(),
    }
}

fn position(journal: &Journal, entry: &str) -> usize {
    journal
        .borrow()
        .iter()
        .position(|e| e == entry)
        .unwrap_or_else(|| panic!("no '{entry}' in {:?}", journal.borrow()))
}

#[test]
fn a_feedthrough_source_gets_its_inputs_before_it_is_read() {
    // z.state -> y.u; y's feedthrough output y.101 = 2 u -> x.u. Listed as x, y, z: the
    // schedule must update y before x, whatever the listing order.
    let j = Journal::default();
    let double = |u: f64, _| 2.0 * u;
    let mut z = Mock::new("z", |_, s| s, &j);
    z.state = 1.5;
    let mut m = master(
        vec![Mock::new("x", |u, _| u, &j), Mock::new("y", double, &j), z],
        vec![
            link((1, FEEDTHROUGH), (0, U), true),
            link((2, STATE), (1, U), false),
        ],
    );
    assert_eq!(m.schedule(), vec![1, 0, 2]);
    m.probes = vec![probe(0, U, "x.u"), probe(1, U, "y.u")];
    let results = m.run(&setup(0.1, 0.1, Algorithm::Sampled)).expect("runs");
    // at t = 0: y.u = z.state = 1.5 and x.u = 2 * 1.5, in one pass
    assert_eq!(results.column("x.u"), Some(vec![3.0, 3.0]));
    assert_eq!(results.column("y.u"), Some(vec![1.5, 1.5]));
    assert!(position(&j, "y set [1.5]") < position(&j, "x set [3.0]"));
}

/// p: state' = u + w, w = 1 + t external; c.u <- p.state (no feedthrough); p.u <- c.101 =
/// -2 c.u (feedthrough).
fn one_pass_pair<'a>(j: &Journal) -> Master<'a, Mock> {
    let mut m = master(
        vec![
            Mock::new("p", |_, s| s, j),
            Mock::new("c", |u, _| -2.0 * u, j),
        ],
        vec![
            link((0, STATE), (1, U), false),
            link((1, FEEDTHROUGH), (0, U), true),
        ],
    );
    m.externals = vec![External {
        to: (0, W),
        signal: Box::new(|t| 1.0 + t),
        name: "w".into(),
    }];
    m
}

#[test]
fn without_a_feedthrough_loop_the_sampled_scheme_takes_one_pass_and_one_set_per_receiver() {
    // by hand: s_(k+1) = s_k + h (-2 s_k + 1 + t_k)
    let j = Journal::default();
    let mut m = one_pass_pair(&j);
    m.probes = vec![probe(0, STATE, "p.state"), probe(0, U, "p.u")];
    let h = 0.1;
    let results = m.run(&setup(1.0, h, Algorithm::Sampled)).expect("runs");
    let mut s = 0.0;
    let mut expected = vec![(s, -2.0 * s)];
    for k in 0..10 {
        s += h * (-2.0 * s + 1.0 + k as f64 * h);
        expected.push((s, -2.0 * s));
    }
    let states = results.column("p.state").expect("recorded");
    let inputs = results.column("p.u").expect("recorded");
    for (k, (&(s, u), (got_s, got_u))) in
        expected.iter().zip(states.iter().zip(&inputs)).enumerate()
    {
        assert!(
            (s - got_s).abs() < 1e-15 && (u - got_u).abs() < 1e-15,
            "t_{k}: ({got_s}, {got_u}) against ({s}, {u})"
        );
    }
    // between two steps of p: p's state read once (for c and for the probe, which does not
    // feed through), c set once, c read once, p's external and connected input set in one
    // call; then the steps
    let journal = j.borrow();
    let steps: Vec<usize> = (0..journal.len())
        .filter(|&i| journal[i].starts_with("p step"))
        .collect();
    for pair in steps.windows(2) {
        let calls: Vec<&str> = journal[pair[0] + 1..pair[1]]
            .iter()
            .map(|e| e.as_str())
            .filter(|e| !e.starts_with("c step"))
            .collect();
        let shapes: Vec<String> = calls
            .iter()
            .map(|e| e.split('[').next().unwrap_or("").trim().to_string())
            .collect();
        assert_eq!(shapes, ["p get", "c set", "c get", "p set"], "{calls:?}");
        assert_eq!(calls[0], format!("p get [{STATE}, {STATE}]"));
        let set_p = calls[3];
        assert_eq!(
            set_p.matches(',').count(),
            1,
            "w and u in one call: {set_p}"
        );
    }
}

#[test]
fn initialisation_iterates_to_the_fixed_point_of_a_loop() {
    // a.u <- b.101 = b.u, b.u <- a.101 = min(a.u + 0.25, 1): from 0 the loop settles at 1 after
    // a few passes, all within initialisation mode.
    let j = Journal::default();
    let mut m = master(
        vec![
            Mock::new("a", |u, _| (u + 0.25).min(1.0), &j),
            Mock::new("b", |u, _| u, &j),
        ],
        vec![
            link((0, FEEDTHROUGH), (1, U), true),
            link((1, FEEDTHROUGH), (0, U), true),
        ],
    );
    m.probes = vec![probe(0, U, "a.u"), probe(1, U, "b.u")];
    let results = m
        .run(&setup(0.2, 0.1, Algorithm::Sampled))
        .expect("a settling loop runs");
    assert_eq!(results.column("a.u").map(|c| c[0]), Some(1.0));
    assert_eq!(results.column("b.u").map(|c| c[0]), Some(1.0));
    let sets_before_exit = j.borrow()[..position(&j, "a exit")]
        .iter()
        .filter(|e| e.starts_with("b set ["))
        .count();
    // b.u takes 0.25, 0.5, 0.75, 1.0
    assert_eq!(sets_before_exit, 4, "{:?}", j.borrow());
}

#[test]
fn a_loop_without_a_fixed_point_is_reported_as_algebraic() {
    let j = Journal::default();
    let mut m = master(
        vec![
            Mock::new("a", |u, _| u + 1.0, &j),
            Mock::new("b", |u, _| u, &j),
        ],
        vec![
            link((0, FEEDTHROUGH), (1, U), true),
            link((1, FEEDTHROUGH), (0, U), true),
        ],
    );
    let failure = m
        .run(&setup(1.0, 0.1, Algorithm::Sampled))
        .expect_err("diverges");
    assert_eq!(
        *failure.error,
        EngineError::AlgebraicLoop {
            passes: MAX_PROPAGATION_PASSES
        }
    );
    assert_eq!(failure.time, 0.0);
    assert!(failure.results.rows.is_empty());
    assert!(failure.to_string().contains("algebraic loop"), "{failure}");
}

#[test]
fn the_last_step_lands_exactly_on_the_stop_time() {
    let j = Journal::default();
    let mut m = master(vec![Mock::new("a", |_, s| s, &j)], Vec::new());
    let results = m.run(&setup(1.0, 0.3, Algorithm::Sampled)).expect("runs");
    let times = results.column("time").expect("time");
    assert_eq!(times, vec![0.0, 0.3, 0.6, 0.8999999999999999, 1.0]);
    let steps: Vec<String> = j
        .borrow()
        .iter()
        .filter(|e| e.starts_with("a step"))
        .cloned()
        .collect();
    // every t_k from k, not from adding steps; the last step is what is left to 1.0
    assert_eq!(steps.len(), 4);
    assert_eq!(
        steps[3],
        format!("a step {} {}", 0.8999999999999999, 1.0 - 0.8999999999999999)
    );
    assert_eq!(j.borrow().last().map(String::as_str), Some("a terminate"));

    // 0.1 s steps over 1 s: 11 points, t_k = k 0.1 exactly as computed from k
    let mut m = master(vec![Mock::new("a", |_, s| s, &j)], Vec::new());
    let results = m.run(&setup(1.0, 0.1, Algorithm::Jacobi)).expect("runs");
    let times = results.column("time").expect("time");
    assert_eq!(times.len(), 11);
    for (k, t) in times.iter().enumerate().take(10) {
        assert_eq!(*t, k as f64 * 0.1);
    }
    assert_eq!(times[10], 1.0);
}

#[test]
fn a_failed_step_stops_the_run_and_keeps_what_was_recorded() {
    let j = Journal::default();
    let mut a = Mock::new("a", |_, s| s, &j);
    a.fail_from = Some(0.5);
    let mut m = master(vec![a], Vec::new());
    m.probes = vec![probe(0, STATE, "a.state")];
    m.externals = vec![External {
        to: (0, U),
        signal: Box::new(|_| 2.0),
        name: "drive".into(),
    }];
    let failure = m
        .run(&setup(1.0, 0.1, Algorithm::Sampled))
        .expect_err("fails at 0.5");
    assert_eq!(failure.time, 0.5);
    assert_eq!(
        *failure.error,
        EngineError::Call {
            component: "a".into(),
            source: CallError::new("cannot step at 0.5"),
        }
    );
    assert_eq!(
        failure.to_string(),
        "stopped at t = 0.5 s: a: cannot step at 0.5"
    );
    // points 0 .. 0.5 were recorded, the state integrating the drive of 2
    let times = failure.results.column("time").expect("time");
    let state = failure.results.column("a.state").expect("state");
    assert_eq!(times.len(), 6);
    assert_eq!(times[5], 0.5);
    assert!((state[5] - 1.0).abs() < 1e-12, "{state:?}");
    // the log of the steps that succeeded is kept
    assert_eq!(failure.results.log.len(), 5);
    assert!(!j.borrow().iter().any(|e| e == "a terminate"));
}

#[test]
fn every_column_is_recorded_as_it_was_at_its_time_point() {
    let j = Journal::default();
    let mut m = master(
        vec![
            Mock::new("a", |u, s| u + s, &j),
            Mock::new("b", |u, _| u, &j),
        ],
        vec![link((0, STATE), (1, U), false)],
    );
    m.externals = vec![External {
        to: (0, U),
        signal: Box::new(|t| 10.0 * t),
        name: "ramp".into(),
    }];
    m.probes = vec![
        probe(1, U, "b.u"),
        probe(0, STATE, "a.state"),
        probe(0, FEEDTHROUGH, "a.out"),
    ];
    let results = m.run(&setup(0.3, 0.1, Algorithm::Sampled)).expect("runs");
    assert_eq!(
        results.columns,
        vec!["time", "ramp", "b.u", "a.state", "a.out"]
    );
    // a.state(t_k) = sum of 10 t_i 0.1 over i < k: 0, 0, 0.1, 0.3
    let expected_state = [0.0, 0.0, 0.1, 0.30000000000000004];
    let rows: Vec<Vec<f64>> = results
        .rows
        .iter()
        .map(|r| r.iter().map(|v| v.as_f64().expect("numeric")).collect())
        .collect();
    for (k, row) in rows.iter().enumerate() {
        // t_k = k h, and the last point is the stop time itself
        let t = if k == 3 { 0.3 } else { k as f64 * 0.1 };
        assert_eq!(row[0], t);
        assert_eq!(row[1], 10.0 * t, "the external as set at t_k");
        assert!((row[3] - expected_state[k]).abs() < 1e-15, "{row:?}");
        assert_eq!(row[2], row[3], "b.u is a.state at t_k");
        assert_eq!(
            row[4],
            row[1] + row[3],
            "a.out from its input and state at t_k"
        );
    }
    // what the simulators logged, with the time and the component
    assert_eq!(
        results.log[0].to_string(),
        "t = 0.1 s a [Ok/logEvents]: stepped to 0.1"
    );
    assert_eq!(results.log[0].status, Severity::Ok);
}

#[test]
fn jacobi_reads_every_output_before_setting_any_input() {
    // c integrates a constant 1 (c.state = t); c.state -> a.u; a.101 = u + 1 -> b.u.
    // Gauss-Seidel updates a before reading it for b: b.u(t_k) = t_k + 1. Jacobi reads a's
    // output before a gets its new input: b.u(t_k) = t_(k-1) + 1.
    let run = |algorithm| {
        let j = Journal::default();
        let mut m = master(
            vec![
                Mock::new("a", |u, _| u + 1.0, &j),
                Mock::new("b", |u, _| u, &j),
                Mock::new("c", |_, s| s, &j),
            ],
            vec![
                link((2, STATE), (0, U), false),
                link((0, FEEDTHROUGH), (1, U), true),
            ],
        );
        m.externals = vec![External {
            to: (2, U),
            signal: Box::new(|_| 1.0),
            name: "one".into(),
        }];
        m.probes = vec![probe(1, U, "b.u")];
        m.run(&setup(0.2, 0.1, algorithm)).expect("runs")
    };
    let b = |r: &Results| r.column("b.u").expect("recorded");
    assert_eq!(b(&run(Algorithm::Sampled)), vec![1.0, 1.1, 1.2]);
    assert_eq!(b(&run(Algorithm::Jacobi)), vec![1.0, 1.0, 1.1]);
}

#[test]
fn non_finite_outputs_and_bad_setups_are_refused() {
    let j = Journal::default();
    let mut m = master(vec![Mock::new("a", |_, _| f64::NAN, &j)], Vec::new());
    m.probes = vec![probe(0, FEEDTHROUGH, "a.out")];
    let failure = m
        .run(&setup(1.0, 0.5, Algorithm::Sampled))
        .expect_err("NaN");
    assert!(matches!(
        *failure.error,
        EngineError::NonFinite {
            value_reference: FEEDTHROUGH,
            ..
        }
    ));
    let mut m = master(vec![Mock::new("a", |_, s| s, &j)], Vec::new());
    let failure = m
        .run(&setup(1.0, 0.0, Algorithm::Sampled))
        .expect_err("no step");
    assert!(matches!(*failure.error, EngineError::InvalidSetup { .. }));
}

/// a's Integer step count, Boolean "u > 0" (feeds through) and String label feed b's inputs of
/// the same types, which are recorded; a's u is -1 up to 0.15, then 1.
fn every_type_pair<'a>(a: Mock, b: Mock) -> Master<'a, Mock> {
    let mut m = master(
        vec![a, b],
        vec![
            typed_link((0, STEPS), (1, COUNT_IN), false, Kind::Integer),
            typed_link((0, POSITIVE), (1, FLAG_IN), true, Kind::Boolean),
            typed_link((0, LABEL), (1, TEXT_IN), false, Kind::String),
        ],
    );
    m.externals = vec![External {
        to: (0, U),
        signal: Box::new(|t| if t < 0.15 { -1.0 } else { 1.0 }),
        name: "u".into(),
    }];
    m.probes = vec![
        typed_probe(1, COUNT_IN, Kind::Integer, "b.count"),
        typed_probe(1, FLAG_IN, Kind::Boolean, "b.flag"),
        typed_probe(1, TEXT_IN, Kind::String, "b.text"),
    ];
    m
}

#[test]
fn connections_and_recording_of_every_type() {
    // a's Integer step count, Boolean "u > 0" (feeds through) and String label feed b's
    // inputs of the same types; both are recorded of their own type.
    let j = Journal::default();
    let mut m = every_type_pair(Mock::new("a", |u, _| u, &j), Mock::new("b", |u, _| u, &j));
    m.probes
        .push(typed_probe(0, STEPS, Kind::Integer, "a.steps"));
    let results = m.run(&setup(0.3, 0.1, Algorithm::Sampled)).expect("runs");
    assert_eq!(
        results.values("b.count"),
        Some((0..4).map(Value::Integer).collect())
    );
    assert_eq!(
        results.values("b.flag"),
        Some([false, false, true, true].map(Value::Boolean).to_vec())
    );
    assert_eq!(
        results.values("b.text"),
        Some((0..4).map(|k| Value::String(format!("a:{k}"))).collect())
    );
    // numeric views and the CSV keep every type
    assert_eq!(results.column("b.flag"), Some(vec![0.0, 0.0, 1.0, 1.0]));
    assert_eq!(results.column("b.text"), None);
    let csv = results.to_csv();
    assert_eq!(
        csv.lines().next(),
        Some("time,u,b.count,b.flag,b.text,a.steps")
    );
    assert_eq!(csv.lines().nth(1), Some("0.0,-1.0,0,0,\"a:0\",0"), "{csv}");
    assert_eq!(csv.lines().nth(4), Some("0.3,1.0,3,1,\"a:3\",3"), "{csv}");
    // one set call per type and receiver: initialisation sets the Integer input once (its
    // second pass finds it unchanged), and the one-pass step sets every input at each of the
    // four points
    let integer_sets = j
        .borrow()
        .iter()
        .filter(|e| e.starts_with("b set integer"))
        .count();
    assert_eq!(integer_sets, 1 + 4);
}

/// The coupled pair of the scheme tests: a.state = x integrates a.u = y_b; b.state = z
/// integrates b.u = x, and b's feedthrough output is y_b = -(z + d b.u), d = 0.5.
fn scheme_pair(algorithm: Algorithm, order: Vec<usize>) -> Results {
    let j = Journal::default();
    let mut a = Mock::new("a", |_, s| s, &j);
    a.state = 1.0;
    let b = Mock::new("b", |u, s| -(s + 0.5 * u), &j);
    let mut m = master(
        vec![a, b],
        vec![
            link((0, STATE), (1, U), false),
            link((1, FEEDTHROUGH), (0, U), true),
        ],
    );
    m.probes = vec![
        probe(0, STATE, "x"),
        probe(1, STATE, "z"),
        probe(0, U, "a.u"),
        probe(1, U, "b.u"),
        probe(1, FEEDTHROUGH, "y_b"),
    ];
    let mut s = setup(0.5, 0.1, algorithm);
    s.order = order;
    m.run(&s).expect("runs")
}

/// x_k, z_k and the inputs held over step k, by the recurrence of each scheme written out
/// (h = 0.1, d = 0.5, x_0 = 1, z_0 = 0, initial inputs at their fixed point).
fn scheme_by_hand(algorithm: Algorithm) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (h, d) = (0.1, 0.5);
    let (mut x, mut z) = (vec![1.0], vec![0.0]);
    let (mut au, mut bu) = (Vec::new(), Vec::new());
    for k in 0..5 {
        let (xk, zk) = (x[k], z[k]);
        let x_prev = if k == 0 { xk } else { x[k - 1] };
        let (u_a, x_next) = match algorithm {
            Algorithm::Sampled | Algorithm::GaussSeidel => {
                let u = -(zk + d * xk);
                (u, xk + h * u)
            }
            Algorithm::Jacobi => {
                let u = -(zk + d * x_prev);
                (u, xk + h * u)
            }
        };
        let u_b = if algorithm == Algorithm::GaussSeidel {
            x_next
        } else {
            xk
        };
        au.push(u_a);
        bu.push(u_b);
        x.push(x_next);
        z.push(zk + h * u_b);
    }
    // at the stop no step follows: Jacobi's last update reads b's output before b's input
    // changes; the other two set the inputs to the outputs' fixed point there
    bu.push(x[5]);
    let x_for_b = if algorithm == Algorithm::Jacobi {
        x[4]
    } else {
        x[5]
    };
    au.push(-(z[5] + d * x_for_b));
    (x, z, au, bu)
}

#[test]
fn the_three_schemes_follow_their_recurrences() {
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).abs() <= 1e-15)
    };
    let mut finals = Vec::new();
    for algorithm in Algorithm::ALL {
        let r = scheme_pair(algorithm, Vec::new());
        let (x, z, au, bu) = scheme_by_hand(algorithm);
        let got = |n| r.column(n).expect("recorded");
        assert!(
            close(&got("x"), &x),
            "{algorithm}: x {:?} vs {x:?}",
            got("x")
        );
        assert!(
            close(&got("z"), &z),
            "{algorithm}: z {:?} vs {z:?}",
            got("z")
        );
        // a recorded input is the value held over the step that starts at its row
        assert!(
            close(&got("a.u"), &au),
            "{algorithm}: a.u {:?} vs {au:?}",
            got("a.u")
        );
        assert!(
            close(&got("b.u"), &bu),
            "{algorithm}: b.u {:?} vs {bu:?}",
            got("b.u")
        );
        finals.push(x[5]);
    }
    // the pair was chosen so that the schemes differ
    assert!(finals[0] != finals[1] && finals[1] != finals[2] && finals[0] != finals[2]);
}

#[test]
fn jacobi_records_the_output_that_was_passed_on() {
    // y_b feeds through; Jacobi reads it before b's new input is set, and that read value is
    // what a received: the recorded output must be it, not a re-read after the set.
    let r = scheme_pair(Algorithm::Jacobi, Vec::new());
    let y = r.column("y_b").expect("recorded");
    let u = r.column("a.u").expect("recorded");
    assert_eq!(y[..5], u[..5]);
}

#[test]
fn gauss_seidel_steps_in_the_given_order() {
    // feedthrough order: b (whose output feeds through) after a; the reverse order feeds a
    // b's output at t_(k+1) instead, which is Sampled's x with z one step ahead.
    assert_eq!(
        scheme_pair(Algorithm::GaussSeidel, vec![0, 1]),
        scheme_pair(Algorithm::GaussSeidel, Vec::new())
    );
    let reversed = scheme_pair(Algorithm::GaussSeidel, vec![1, 0]);
    let (h, d) = (0.1f64, 0.5);
    let (mut x, mut z) = (1.0f64, 0.0f64);
    for _ in 0..5 {
        z += h * x;
        x += h * -(z + d * x);
    }
    let last = |n| *reversed.column(n).expect("recorded").last().expect("rows");
    assert!((last("x") - x).abs() < 1e-15 && (last("z") - z).abs() < 1e-15);

    let j = Journal::default();
    let mut m = master(vec![Mock::new("a", |u, _| u, &j)], Vec::new());
    let mut s = setup(1.0, 0.5, Algorithm::GaussSeidel);
    s.order = vec![0, 0];
    let failure = m.run(&s).expect_err("a repeated component");
    assert!(matches!(*failure.error, EngineError::InvalidOrder { .. }));
}

#[test]
fn a_requested_end_records_the_point_reached_and_terminates() {
    for algorithm in Algorithm::ALL {
        let j = Journal::default();
        let mut a = Mock::new("a", |_, s| s, &j);
        a.end_at = Some(0.25);
        let b = Mock::new("b", |_, s| s, &j);
        let mut m = master(vec![a, b], vec![link((0, STATE), (1, U), false)]);
        m.externals = vec![External {
            to: (0, U),
            signal: Box::new(|_| 2.0),
            name: "two".into(),
        }];
        m.probes = vec![probe(0, STATE, "a.x"), probe(1, U, "b.u")];
        let r = m
            .run(&setup(1.0, 0.1, algorithm))
            .expect("an end is not a failure");
        assert_eq!(
            r.column("time"),
            Some(vec![0.0, 0.1, 0.2, 0.25]),
            "{algorithm}"
        );
        let x = r.column("a.x").expect("recorded");
        assert!((x[3] - 0.5).abs() < 1e-15, "{algorithm}: {x:?}");
        // b's input at the end is the value set before the last step: a.x at 0.2
        let u = r.column("b.u").expect("recorded");
        assert!((u[3] - 0.4).abs() < 1e-15, "{algorithm}: {u:?}");
        let end = r.termination.expect("the end is reported");
        assert_eq!(
            (end.component.as_str(), end.time, end.reason.as_deref()),
            ("a", 0.25, Some("end_at reached at 0.25"))
        );
        assert_eq!(
            end.to_string(),
            "a ended the run at t = 0.25 s: end_at reached at 0.25"
        );
        assert!(
            j.borrow().iter().any(|e| e == "b terminate"),
            "{:?}",
            j.borrow()
        );
    }
}

#[test]
fn an_output_interval_records_every_nth_point_and_the_last() {
    let j = Journal::default();
    let mut m = master(vec![Mock::new("a", |_, s| s, &j)], Vec::new());
    m.probes = vec![probe(0, STATE, "a.x")];
    let mut s = setup(1.0, 0.1, Algorithm::Sampled);
    s.output_every = 3;
    let r = m.run(&s).expect("runs");
    let t = r.column("time").expect("recorded");
    let expected = [0.0, 0.3, 0.6, 0.9, 1.0];
    assert!(
        t.len() == 5 && t.iter().zip(expected).all(|(a, b)| (a - b).abs() < 1e-12),
        "{t:?}"
    );
    s.output_every = 0;
    let failure = m.run(&s).expect_err("no interval");
    assert!(matches!(
        *failure.error,
        EngineError::InvalidOutputInterval(0)
    ));
}

#[test]
fn an_output_interval_is_a_whole_number_of_steps() {
    assert_eq!(steps_per_row(0.2, 0.1), Some(2));
    assert_eq!(steps_per_row(1e-3, 1e-3), Some(1));
    assert_eq!(steps_per_row(1.0, 5e-5), Some(20_000));
    assert_eq!(steps_per_row(0.0025, 1e-3), None);
    assert_eq!(steps_per_row(5e-4, 1e-3), None);
    assert_eq!(steps_per_row(f64::NAN, 1e-3), None);
    assert_eq!("gauss-seidel".parse(), Ok(Algorithm::GaussSeidel));
    assert_eq!(
        "newton".parse::<Algorithm>(),
        Err("expected one of sampled, jacobi, gauss-seidel".to_string())
    );
}

#[test]
fn a_one_pass_run_recording_every_third_point_keeps_the_dynamics_and_those_rows() {
    // the pair of the one-pass test, with a probe read first (p.state), one of an output that
    // feeds through (c's), a connected input (p.u) and the external: a step that records no
    // row reads only the connections' sources, and must leave the run as it was
    let run = |every: u64| {
        let j = Journal::default();
        let mut m = one_pass_pair(&j);
        m.probes = vec![
            probe(0, STATE, "p.state"),
            probe(1, FEEDTHROUGH, "c.y"),
            probe(0, U, "p.u"),
        ];
        let mut s = setup(1.0, 0.1, Algorithm::Sampled);
        s.output_every = every;
        let results = m.run(&s).expect("runs");
        let gets = j.borrow().iter().filter(|e| e.contains(" get ")).count();
        (results, gets)
    };
    let (all, gets_all) = run(1);
    let (thirds, gets_thirds) = run(3);
    // by hand: s_(k+1) = s_k + h (-2 s_k + 1 + t_k), c.y = p.u = -2 s_k
    let mut s = 0.0;
    let mut states = vec![s];
    for k in 0..10 {
        s += 0.1 * (-2.0 * s + 1.0 + k as f64 * 0.1);
        states.push(s);
    }
    let kept = [0, 3, 6, 9, 10];
    for (i, &k) in kept.iter().enumerate() {
        assert_eq!(thirds.rows[i], all.rows[k], "row {i} is the point t_{k}");
    }
    for (name, scale) in [("p.state", 1.0), ("c.y", -2.0), ("p.u", -2.0)] {
        let column = all.column(name).expect("recorded");
        for (k, (got, x)) in column.iter().zip(&states).enumerate() {
            assert!((got - scale * x).abs() < 1e-15, "{name} at t_{k}: {got}");
        }
    }
    assert_eq!(thirds.rows.len(), kept.len());
    // the probe of c's output comes with the read of it that feeds p: recording adds no call
    assert_eq!(gets_all, gets_thirds);
}

#[test]
fn a_one_pass_run_that_ends_early_records_the_inputs_of_every_type_it_last_set() {
    // a ends the run at 0.25; b's inputs of each type are fed by a, b.u by a's state (u = -1
    // up to 0.15, then 1, so a.x = -0.2 at 0.2): the row at the end holds what was set at 0.2
    let j = Journal::default();
    let mut a = Mock::new("a", |u, _| u, &j);
    a.end_at = Some(0.25);
    let mut m = every_type_pair(a, Mock::new("b", |u, _| u, &j));
    m.connections.push(link((0, STATE), (1, U), false));
    m.probes.push(probe(1, U, "b.u"));
    let r = m
        .run(&setup(1.0, 0.1, Algorithm::Sampled))
        .expect("an end is not a failure");
    assert_eq!(r.column("time"), Some(vec![0.0, 0.1, 0.2, 0.25]));
    let last = |name: &str| r.values(name).and_then(|v| v.last().cloned());
    assert_eq!(last("b.count"), Some(Value::Integer(2)));
    assert_eq!(last("b.flag"), Some(Value::Boolean(true)));
    assert_eq!(last("b.text"), Some(Value::String("a:2".into())));
    assert_eq!(last("b.u"), Some(Value::Real(-0.2)));
}

#[test]
fn two_externals_go_in_one_call_with_no_connected_real_input_and_unrecorded_points_skip_probes() {
    // b: state' = u + w with u = 1 and w = 2 t, both external, and an Integer input from a;
    // a's state (Real, feeds through nothing) is recorded, in a call of its own type beside
    // a's Integer source: a point that records no row makes no Real call on a
    let j = Journal::default();
    let mut m = master(
        vec![Mock::new("a", |u, _| u, &j), Mock::new("b", |u, _| u, &j)],
        vec![typed_link((0, STEPS), (1, COUNT_IN), false, Kind::Integer)],
    );
    m.externals = vec![
        External {
            to: (1, U),
            signal: Box::new(|_| 1.0),
            name: "u".into(),
        },
        External {
            to: (1, W),
            signal: Box::new(|t| 2.0 * t),
            name: "w".into(),
        },
    ];
    m.probes = vec![probe(1, STATE, "b.x"), probe(0, STATE, "a.x")];
    let mut s = setup(1.0, 0.1, Algorithm::Sampled);
    s.output_every = 3;
    let r = m.run(&s).expect("runs");
    // by hand: x_(k+1) = x_k + h (1 + 2 t_k); rows at t_0, t_3, t_6, t_9, t_10
    let mut x = vec![0.0];
    for k in 0..10 {
        let t = k as f64 * 0.1;
        x.push(x[k] + 0.1 * (1.0 + 2.0 * t));
    }
    let got = r.column("b.x").expect("recorded");
    for (&g, k) in got.iter().zip([0, 3, 6, 9, 10]) {
        assert!(
            (g - x[k]).abs() < 1e-14,
            "b.x at t_{k}: {g} against {}",
            x[k]
        );
    }
    let journal = j.borrow();
    let stepping = journal.iter().skip_while(|e| *e != "b exit");
    let a_real_gets = stepping.clone().filter(|e| *e == "a get [100]").count();
    let b_sets: Vec<&String> = stepping.filter(|e| e.starts_with("b set [")).collect();
    // a.x read at the five recorded points only
    assert_eq!(a_real_gets, 5, "{journal:?}");
    // u and w together in one call at each of the 11 points
    assert_eq!(b_sets.len(), 11, "{b_sets:?}");
    assert!(
        b_sets.iter().all(|e| e.matches(',').count() == 1),
        "{b_sets:?}"
    );
}

#[test]
fn a_set_whose_values_lie_apart_in_the_registers_gathers_them_in_order() {
    // a: state' = v with v = 1 external, so a.state = t; b: state' = u + w with u <- a.state
    // (read first) and w = 2 t external (its register taken in b's turn, after a's): b's set
    // takes w then u from registers that are not consecutive. By hand: x_(k+1) = x_k + 3 h t_k
    let j = Journal::default();
    let mut m = master(
        vec![Mock::new("a", |u, _| u, &j), Mock::new("b", |u, _| u, &j)],
        vec![link((0, STATE), (1, U), false)],
    );
    m.externals = vec![
        External {
            to: (0, W),
            signal: Box::new(|_| 1.0),
            name: "v".into(),
        },
        External {
            to: (1, W),
            signal: Box::new(|t| 2.0 * t),
            name: "w".into(),
        },
    ];
    m.probes = vec![probe(1, STATE, "b.x"), probe(1, U, "b.u")];
    let r = m.run(&setup(1.0, 0.1, Algorithm::Sampled)).expect("runs");
    let mut x = vec![0.0];
    for k in 0..10 {
        let t = k as f64 * 0.1;
        x.push(x[k] + 0.3 * t);
    }
    let got = r.column("b.x").expect("recorded");
    assert_eq!(got.len(), 11);
    for (k, (&g, &want)) in got.iter().zip(&x).enumerate() {
        assert!((g - want).abs() < 1e-14, "b.x at t_{k}: {g} against {want}");
    }
    let u = r.column("b.u").expect("recorded");
    for (k, &g) in u.iter().enumerate() {
        assert!((g - k as f64 * 0.1).abs() < 1e-14, "b.u at t_{k}: {g}");
    }
    // each of b's sets: w, then u
    let journal = j.borrow();
    let b_sets: Vec<&String> = journal
        .iter()
        .skip_while(|e| *e != "b exit")
        .filter(|e| e.starts_with("b set ["))
        .collect();
    assert_eq!(b_sets.len(), 11, "{b_sets:?}");
    let last = b_sets[10]
        .trim_start_matches("b set [")
        .trim_end_matches(']');
    let values: Vec<f64> = last
        .split(", ")
        .map(|v| v.parse().expect("a number"))
        .collect();
    assert_eq!(values.len(), 2);
    assert!(
        (values[0] - 2.0).abs() < 1e-14 && (values[1] - 1.0).abs() < 1e-14,
        "{values:?}"
    );
}
