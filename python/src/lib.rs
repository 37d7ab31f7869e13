//! `active_suspension._native`: the root crate's runs and sweeps for Python. Each function
//! takes plain data (text, numbers, lists), releases the GIL while the engine runs and gives
//! back plain data (text, bytes, lists, tuples); `active_suspension/__init__.py` builds the
//! DataFrames, checks the arguments and submits to Dask.
//!
//! The code paths are the CLI's: a run is `system::check_runs` then `system::assemble` and
//! the engine's run for the active and the passive car, measured by `measures::Measures` and
//! reported by `report::Report` (measures.json); a sweep is `sweep::prepare` then
//! `sweep::run` on threads, or its `passive_run`/`active_run` per task and `sweep::rows` +
//! `sweep::csv` for the table.

use active_suspension::measures::Measures;
use active_suspension::report::Report;
use active_suspension::scenario::{self, Algorithm, Scenario};
use active_suspension::sweep::{self, ActiveRun, Grid, PassiveRun};
use active_suspension::system::{self, AssembleError, ScenarioFmus};
use active_suspension::Error as AppError;
use cosim::{Results, Value};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::borrow::Cow;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

create_exception!(
    _native,
    ActiveSuspensionError,
    PyException,
    "Base class of the errors of active_suspension."
);
create_exception!(
    _native,
    ScenarioError,
    ActiveSuspensionError,
    "A scenario or an argument that cannot run: not found, not parsed, or a value against its rule (the CLI's message)."
);
create_exception!(
    _native,
    FmuError,
    ActiveSuspensionError,
    "An FMU that does not load or instantiate, or our FMUs that cannot be written to their cache folder (the CLI's message)."
);
create_exception!(
    _native,
    SimulationError,
    ActiveSuspensionError,
    "A run that stopped before its end, or whose measures could not be taken (the CLI's message)."
);

/// Which of the Python exceptions an error becomes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Scenario,
    Fmu,
    Simulation,
}

#[derive(Debug)]
struct Error {
    kind: Kind,
    message: String,
}

impl Error {
    fn scenario(message: String) -> Error {
        Error {
            kind: Kind::Scenario,
            message,
        }
    }
}

/// The application's error as the exception of its variant. The only files the Python API
/// writes are the FMUs, into their cache folder on first use (`fmu_dir`): not written, they
/// cannot be loaded, which is an FmuError, from `fmu_dir` and from a run alike.
impl From<AppError> for Error {
    fn from(e: AppError) -> Error {
        let kind = match &e {
            AppError::Scenario(_) => Kind::Scenario,
            AppError::Fmu(_) | AppError::Output(_) => Kind::Fmu,
            AppError::Simulation(_) => Kind::Simulation,
        };
        Error {
            kind,
            message: e.to_string(),
        }
    }
}

impl From<Error> for PyErr {
    fn from(e: Error) -> PyErr {
        match e.kind {
            Kind::Scenario => ScenarioError::new_err(e.message),
            Kind::Fmu => FmuError::new_err(e.message),
            Kind::Simulation => SimulationError::new_err(e.message),
        }
    }
}

/// An assembly error (`system::check_runs`, `system::assemble`, `sweep::check_thetas`) as a
/// scenario or an FMU error, its message after `prefix` as the CLI prints it.
fn assembly_error(prefix: &str, e: AssembleError) -> Error {
    let (kind, message) = match e {
        AssembleError::Scenario(m) => (Kind::Scenario, m),
        AssembleError::Fmu(m) => (Kind::Fmu, m),
    };
    Error {
        kind,
        message: format!("{prefix}{message}"),
    }
}

/// A scenario from what Python gave: `"named"` (a bundled name or a file's path, as the CLI
/// takes it), `"json"` (a dict's JSON text, read as the same keys as a scenario file) or
/// `"toml"` (a scenario file's text, as a sweep's tasks carry it).
fn load(source: &str, format: &str, name: &str) -> Result<Scenario, Error> {
    match format {
        "named" => Ok(scenario::load_named(source)?),
        "json" => {
            let value: toml::Value = serde_json::from_str(source)
                .map_err(|e| Error::scenario(format!("scenario '{name}': {e}")))?;
            let text = toml::to_string(&value)
                .map_err(|e| Error::scenario(format!("scenario '{name}': {e}")))?;
            Scenario::parse(&text, name, Path::new("."))
                .map_err(|e| e.context(format_args!("scenario '{name}'")).into())
        }
        "toml" => Scenario::parse(source, name, Path::new("."))
            .map_err(|e| e.context(format_args!("scenario '{name}'")).into()),
        other => Err(Error::scenario(format!(
            "scenario format '{other}': expected named, json or toml"
        ))),
    }
}

/// One recorded column for Python: its type and its values (numbers as little-endian bytes,
/// for numpy.frombuffer; strings as a list).
type Column<'a> = (&'static str, Option<Cow<'a, [u8]>>, Option<Vec<String>>);

fn columns(results: &Results) -> Vec<Column<'static>> {
    (0..results.columns.len())
        .map(|i| {
            let cells = results.rows.iter().map(move |r| r.get(i));
            match results.rows.first().and_then(|r| r.get(i)) {
                Some(Value::Integer(_)) => {
                    let bytes: Vec<u8> = cells
                        .flat_map(|v| match v {
                            Some(Value::Integer(n)) => n.to_le_bytes(),
                            _ => 0i32.to_le_bytes(),
                        })
                        .collect();
                    ("i4", Some(Cow::Owned(bytes)), None)
                }
                Some(Value::Boolean(_)) => {
                    let bytes: Vec<u8> = cells
                        .map(|v| u8::from(matches!(v, Some(Value::Boolean(true)))))
                        .collect();
                    ("?", Some(Cow::Owned(bytes)), None)
                }
                Some(Value::String(_)) => {
                    let strings = cells
                        .map(|v| match v {
                            Some(Value::String(s)) => s.clone(),
                            Some(other) => other.to_string(),
                            None => String::new(),
                        })
                        .collect();
                    ("str", None, Some(strings))
                }
                _ => {
                    let bytes: Vec<u8> = cells
                        .flat_map(|v| v.and_then(Value::as_f64).unwrap_or(f64::NAN).to_le_bytes())
                        .collect();
                    ("f8", Some(Cow::Owned(bytes)), None)
                }
            }
        })
        .collect()
}

/// One run's data for Python: (label, column names, columns, log lines as in `<label>.log`,
/// termination message or None).
type RunData = (
    String,
    Vec<String>,
    Vec<Column<'static>>,
    Vec<String>,
    Option<String>,
);

/// What `run` gives back: (measures.json's text, the runs, the failures as (kind, message)).
type RunPayload = (String, Vec<RunData>, Vec<(String, String)>);

struct Overrides {
    set: Vec<String>,
    duration: Option<f64>,
    step: Option<f64>,
    algorithm: Option<String>,
}

/// `suspension run` without its files: the same preparation as `commands::run` (the
/// overrides, validation, `--set`, every run assembled before the first one starts), the same
/// runs, measures and report. `path` is how the CLI names the scenario in its messages.
fn run_scenario(s: Scenario, path: &str, o: &Overrides) -> Result<RunPayload, Error> {
    let algorithm = match &o.algorithm {
        None => None,
        Some(name) => Some(
            name.parse::<Algorithm>()
                .map_err(|e| Error::scenario(format!("--algorithm {name}: {e}")))?,
        ),
    };
    let overrides = active_suspension::commands::RunOverrides {
        duration: o.duration,
        step: o.step,
        algorithm,
        set: o.set.clone(),
        ..Default::default()
    };
    let (s, suspension) = active_suspension::commands::prepare_run(s, path, false, &overrides)?;

    let mut failures: Vec<(String, String)> = Vec::new();
    let mut runs = Vec::new();
    let mut measures: [Option<Measures>; 2] = [None, None];
    let labels = [
        ("active", true, s.active),
        ("passive", false, s.passive_baseline || !s.active),
    ];
    for (slot, (label, active, wanted)) in labels.into_iter().enumerate() {
        if !wanted {
            continue;
        }
        let (mut master, setup) = match system::assemble(&s, active) {
            Ok(assembled) => assembled,
            Err(e) => {
                let e = assembly_error(&format!("{path}: {label} run: "), e);
                failures.push((kind_name(e.kind).into(), e.message));
                continue;
            }
        };
        let results = match master.run(&setup) {
            Ok(results) => results,
            Err(failure) => {
                failures.push((
                    kind_name(Kind::Simulation).into(),
                    format!(
                        "{path}: {label} run {}",
                        cosim::Interrupted {
                            time: failure.time,
                            error: failure.error.clone(),
                        }
                    ),
                ));
                failure.results
            }
        };
        if results.rows.is_empty() {
            continue;
        }
        // a run that stopped before its first step has nothing to measure
        if suspension {
            match Measures::of(&results) {
                Ok(m) if results.rows.len() > 1 => measures[slot] = Some(m),
                Ok(_) => {}
                Err(e) => {
                    let e = Error::from(e.context(format_args!("{path}: {label} run")));
                    failures.push((kind_name(e.kind).into(), e.message));
                }
            }
        }
        let termination = results.termination.as_ref().map(|end| end.to_string());
        let log = results.log.iter().map(|e| e.to_string()).collect();
        runs.push((
            label.to_string(),
            results.columns.clone(),
            columns(&results),
            log,
            termination,
        ));
    }
    let [active, passive] = measures;
    let report = Report::new(&s, active, passive);
    let json = serde_json::to_string_pretty(&report).map_err(|e| Error {
        kind: Kind::Simulation,
        message: e.to_string(),
    })?;
    Ok((json, runs, failures))
}

fn kind_name(kind: Kind) -> &'static str {
    match kind {
        Kind::Scenario => "scenario",
        Kind::Fmu => "fmu",
        Kind::Simulation => "simulation",
    }
}

/// Runs a scenario as `suspension run` does, active and passive, without writing files.
#[pyfunction]
#[pyo3(signature = (source, format, name, set, duration=None, step=None, algorithm=None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    source: String,
    format: String,
    name: String,
    set: Vec<String>,
    duration: Option<f64>,
    step: Option<f64>,
    algorithm: Option<String>,
) -> PyResult<RunPayload> {
    let overrides = Overrides {
        set,
        duration,
        step,
        algorithm,
    };
    let outcome = py.detach(|| {
        let s = load(&source, &format, &name)?;
        let path = if format == "named" {
            source.as_str()
        } else {
            name.as_str()
        };
        run_scenario(s, path, &overrides)
    });
    Ok(outcome?)
}

fn grid(classes: Vec<char>, speeds: Vec<f64>, thetas: Vec<f64>) -> Grid {
    Grid {
        classes,
        speeds,
        thetas,
    }
}

/// The base scenario of a sweep, checked as `suspension sweep` checks it (its thetas too when
/// `strict`), as TOML text for the tasks to carry.
#[pyfunction]
#[pyo3(signature = (source, format, name, classes, speeds, thetas, duration=None, strict=false))]
#[allow(clippy::too_many_arguments)]
fn sweep_base(
    py: Python<'_>,
    source: String,
    format: String,
    name: String,
    classes: Vec<char>,
    speeds: Vec<f64>,
    thetas: Vec<f64>,
    duration: Option<f64>,
    strict: bool,
) -> PyResult<String> {
    let g = grid(classes, speeds, thetas);
    let outcome = py.detach(|| {
        let base = load(&source, &format, &name)?;
        // the grid's rules and the base's; an FMU that does not load is reported by the
        // first run's assembly (check_thetas, or each row)
        let base = sweep::prepare(base, &g, duration).map_err(|e| assembly_error("", e))?;
        if strict {
            sweep::check_thetas(&base, &g).map_err(|e| assembly_error("", e))?;
        }
        let text = toml::to_string(&base)
            .map_err(|e| Error::scenario(format!("scenario '{}': {e}", base.name)))?;
        // what the tasks carry reads back as the scenario itself
        match Scenario::parse(&text, &base.name, Path::new(".")) {
            Ok(back) if back == base => Ok(text),
            Ok(_) => Err(Error::scenario(format!(
                "scenario '{}': does not read back the same from TOML",
                base.name
            ))),
            Err(e) => Err(e.context(format_args!("scenario '{}'", base.name)).into()),
        }
    });
    Ok(outcome?)
}

/// The whole grid on `threads` threads (0: all cores), as `suspension sweep --jobs` runs it:
/// (sweep.csv's text, wall seconds, threads). `progress` (a callable) is called after each
/// run.
#[pyfunction]
#[pyo3(signature = (base, classes, speeds, thetas, threads, progress=None))]
fn sweep_threads(
    py: Python<'_>,
    base: String,
    classes: Vec<char>,
    speeds: Vec<f64>,
    thetas: Vec<f64>,
    threads: usize,
    progress: Option<Py<PyAny>>,
) -> PyResult<(String, f64, usize)> {
    let g = grid(classes, speeds, thetas);
    let tick = || {
        if let Some(callback) = &progress {
            Python::attach(|py| {
                if let Err(e) = callback.call0(py) {
                    e.print(py);
                }
            });
        }
    };
    let outcome = py.detach(|| {
        let base = load(&base, "toml", "sweep")?;
        sweep::run(&base, &g, threads, &tick).map_err(Error::from)
    })?;
    Ok((
        sweep::csv(&outcome.rows),
        outcome.wall_seconds,
        outcome.threads,
    ))
}

/// A run's measures and seconds as the bytes a task gives back (postcard).
type Measured = (Result<Measures, String>, f64);

fn encode(measured: &Measured) -> PyResult<Vec<u8>> {
    postcard::to_stdvec(measured).map_err(|e| SimulationError::new_err(e.to_string()))
}

fn decode(bytes: &[u8]) -> Measured {
    postcard::from_bytes(bytes)
        .unwrap_or_else(|e| (Err(format!("unreadable task result: {e}")), 0.0))
}

/// One run of a sweep, as a task runs it on a worker: the passive run of the road (class,
/// speed) when `theta` is None, else the active run of that point, on the FMUs `loaded`
/// already or on its own. Gives bytes for [`sweep_table`]; a failed run is its error in them,
/// not an exception.
fn sweep_run<'py>(
    py: Python<'py>,
    base: &str,
    class: char,
    speed: f64,
    theta: Option<f64>,
    loaded: Option<&ScenarioFmus>,
) -> PyResult<Bound<'py, PyBytes>> {
    let measured: Measured = py.detach(|| match load(base, "toml", "sweep") {
        Err(e) => (Err(e.message), 0.0),
        Ok(base) => match theta {
            None => {
                let (_, _, m, seconds) = sweep::passive_run(&base, class, speed, loaded);
                (m, seconds)
            }
            Some(theta) => {
                let (_, _, _, m, seconds) = sweep::active_run(&base, class, speed, theta, loaded);
                (m, seconds)
            }
        },
    });
    Ok(PyBytes::new(py, &encode(&measured)?))
}

/// [`sweep_run`] on FMUs of its own: what a task runs where no [`SweepFmus`] serves it.
#[pyfunction]
#[pyo3(signature = (base, class, speed, theta=None))]
fn sweep_point<'py>(
    py: Python<'py>,
    base: String,
    class: char,
    speed: f64,
    theta: Option<f64>,
) -> PyResult<Bound<'py, PyBytes>> {
    sweep_run(py, &base, class, speed, theta, None)
}

/// Our plant and controller, loaded once for the runs of one sweep that a Dask worker takes
/// (its plugin holds one): each run instantiates them instead of unzipping and opening both
/// FMUs again, as the threads of `sweep_threads` share one load.
///
/// Nothing is loaded for a base that names FMU files of its own or a system file, or where
/// loading fails ([`ScenarioFmus::shared`]): each run then loads its own, as
/// [`sweep_point`] does, and a failure is in its row.
#[pyclass(frozen, module = "active_suspension._native")]
struct SweepFmus {
    loaded: Option<ScenarioFmus>,
    /// Runs served on the loaded FMUs, for the test that the tasks used them.
    runs: AtomicU64,
}

#[pymethods]
impl SweepFmus {
    #[new]
    fn new(py: Python<'_>, base: String) -> SweepFmus {
        let loaded = py.detach(|| {
            load(&base, "toml", "sweep")
                .ok()
                .and_then(|b| ScenarioFmus::shared(&b))
        });
        SweepFmus {
            loaded,
            runs: AtomicU64::new(0),
        }
    }

    /// Whether the FMUs were loaded (False: each run loads its own).
    #[getter]
    fn loaded(&self) -> bool {
        self.loaded.is_some()
    }

    /// The runs that ran on the loaded FMUs so far.
    #[getter]
    fn runs(&self) -> u64 {
        self.runs.load(Ordering::Relaxed)
    }

    /// [`sweep_point`] on the loaded FMUs (on its own where none are loaded).
    #[pyo3(signature = (base, class, speed, theta=None))]
    fn point<'py>(
        &self,
        py: Python<'py>,
        base: String,
        class: char,
        speed: f64,
        theta: Option<f64>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = sweep_run(py, &base, class, speed, theta, self.loaded.as_ref())?;
        if self.loaded.is_some() {
            self.runs.fetch_add(1, Ordering::Relaxed);
        }
        Ok(bytes)
    }
}

/// The bytes of a run that gave nothing (a task that raised, a worker lost for good).
#[pyfunction]
fn sweep_failed<'py>(py: Python<'py>, message: String) -> PyResult<Bound<'py, PyBytes>> {
    Ok(PyBytes::new(py, &encode(&(Err(message), 0.0))?))
}

/// sweep.csv's text from the runs' bytes: `passive` in the order of the grid's roads (class x
/// speed), `active` in the order of its points (class x speed x theta).
#[pyfunction]
fn sweep_table(
    classes: Vec<char>,
    speeds: Vec<f64>,
    thetas: Vec<f64>,
    passive: Vec<Vec<u8>>,
    active: Vec<Vec<u8>>,
) -> PyResult<String> {
    let g = grid(classes, speeds, thetas);
    let roads = sweep::roads(&g);
    let points = sweep::points(&g);
    if roads.len() != passive.len() || points.len() != active.len() {
        return Err(SimulationError::new_err(format!(
            "{} passive and {} active results for {} roads and {} points",
            passive.len(),
            active.len(),
            roads.len(),
            points.len()
        )));
    }
    let passive: Vec<PassiveRun> = roads
        .iter()
        .zip(&passive)
        .map(|(&(class, speed), bytes)| {
            let (m, seconds) = decode(bytes);
            (class, speed, m, seconds)
        })
        .collect();
    let active: Vec<ActiveRun> = points
        .iter()
        .zip(&active)
        .map(|(&(class, speed, theta), bytes)| {
            let (m, seconds) = decode(bytes);
            (class, speed, theta, m, seconds)
        })
        .collect();
    Ok(sweep::csv(&sweep::rows(&g, &passive, active)))
}

/// The bundled scenarios' names.
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    scenario::list()
}

/// Where the runs find the FMUs this module carries, written there on first use (a folder of
/// the user's cache, or `$SUSPENSION_FMU_DIR`).
#[pyfunction]
fn fmu_dir(py: Python<'_>) -> PyResult<String> {
    let dir = py.detach(active_suspension::package::default_fmu_dir);
    // the FMUs not written is an FmuError, as the runs that lack them say (`From<AppError>`)
    Ok(dir.map_err(Error::from)?.display().to_string())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add(
        "ActiveSuspensionError",
        py.get_type::<ActiveSuspensionError>(),
    )?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("FmuError", py.get_type::<FmuError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_base, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_threads, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_point, m)?)?;
    m.add_class::<SweepFmus>()?;
    m.add_function(wrap_pyfunction!(sweep_failed, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_table, m)?)?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(fmu_dir, m)?)?;
    Ok(())
}
