//! The active suspension as the master runs it: the plant and the controller FMUs loaded,
//! parameterised and connected from a scenario, the road on the plant's input.

use crate::error::Error;
use crate::package::fmu_path;
use crate::road::Road;
use crate::scenario::{Scenario, DEFAULT_RECORD};
use cosim::{Component, Connection, External, Master, Probe, Results, Setup};
use fmi2_description::{Causality, ModelDescription};
use fmi2_import::wiring::{
    feeds_through, instantiate_for_run, kind_of, same_name_links, set_parameters, variable_ref,
    ParameterValue,
};
use fmi2_import::Fmu;
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::sync::Arc;

pub use crate::package::{CONTROLLER, PLANT};
pub const ROAD_INPUT: &str = "road.elevation";

/// The plant and controller FMUs this binary carries ([`crate::package::default_fmu_dir`]);
/// their folder not written is an [`Error::Output`].
pub fn default_fmus() -> Result<(PathBuf, PathBuf), Error> {
    Ok((
        fmu_path("QuarterCarPlant")?,
        fmu_path("FuzzySmcController")?,
    ))
}

/// The road rule for a system's inputs: the system input connectors connected to a component
/// input named [`ROAD_INPUT`] (the plant's), whatever their own names (`road_elevation` in the
/// files `package` writes, `road.elevation` in older ones).
pub fn road_connectors(system: &ssp::ssd::System) -> BTreeSet<&str> {
    system
        .connections
        .iter()
        .flat_map(|c| &c.connections)
        .filter(|c| c.start_element.is_none() && c.end_element.is_some())
        .filter(|c| c.end_connector == ROAD_INPUT)
        .map(|c| c.start_connector.as_str())
        .collect()
}

/// A scenario as a run of a loaded system: its road on the road inputs (recorded as
/// `road.elevation`, as a scenario run records it), the columns of its `input_file` on the
/// system inputs of their names, its plant and controller parameters on the components of
/// those names, its duration, step and algorithm. Every error is the scenario's
/// ([`Error::Scenario`]: its input file, its order).
pub fn system_run(
    system: &ssp::LoadedSystem,
    scenario: &Scenario,
) -> Result<ssp::SystemRun, Error> {
    let road = scenario.road.build();
    let signal: Arc<dyn Fn(f64) -> f64 + Send + Sync> = Arc::new(move |t| road.elevation(t));
    let road_inputs = road_connectors(&system.description.system);
    let mut inputs: Vec<ssp::SystemInput> = road_inputs
        .iter()
        .map(|connector| ssp::SystemInput {
            connector: connector.to_string(),
            column: ROAD_INPUT.to_string(),
            signal: signal.clone(),
        })
        .collect();
    if let Some(file) = &scenario.input_file {
        let table = crate::input_file::InputFile::read(file)?;
        let declared = system.description.system.input_connectors();
        for (name, values) in &table.columns {
            if road_inputs.contains(name.as_str()) {
                return Err(Error::Scenario(format!(
                    "{}: column '{name}' is the system input the scenario's road drives",
                    file.display()
                )));
            }
            if !declared.contains(&name.as_str()) {
                return Err(Error::Scenario(format!(
                    "{}: column '{name}' is not a system input (the system has {declared:?})",
                    file.display()
                )));
            }
            let column = crate::input_file::InputFile {
                times: table.times.clone(),
                columns: vec![(name.clone(), values.clone())],
            };
            let signal: Arc<dyn Fn(f64) -> f64 + Send + Sync> = match column.signals().next() {
                Some((_, f)) => Arc::new(f),
                None => continue,
            };
            inputs.push(ssp::SystemInput {
                connector: name.clone(),
                column: name.clone(),
                signal,
            });
        }
    }
    let parameters = [
        (PLANT, &scenario.parameters.plant),
        (CONTROLLER, &scenario.parameters.controller),
    ]
    .into_iter()
    .map(|(name, values)| (name.to_string(), values.clone()))
    .collect();
    Ok(ssp::SystemRun {
        parameters,
        inputs,
        leave_undriven_inputs: false,
        setup: setup(
            scenario,
            &system
                .components
                .iter()
                .map(|(n, _)| n.as_str())
                .collect::<Vec<_>>(),
        )?,
    })
}

/// The engine's setup of a scenario's run over components of the given names.
fn setup(scenario: &Scenario, components: &[&str]) -> Result<Setup, Error> {
    let mut order = Vec::new();
    for name in &scenario.order {
        match components.iter().position(|c| c == name) {
            // a passive run has no controller to order
            None if name == CONTROLLER && !components.contains(&CONTROLLER) => {}
            None => {
                return Err(Error::Scenario(format!(
                    "order: no component '{name}' (the run has {components:?})"
                )))
            }
            Some(i) => order.push(i),
        }
    }
    let mut setup = Setup::new(0.0, scenario.duration, scenario.step, scenario.algorithm);
    setup.order = order;
    Ok(setup)
}

/// Assembles every run the scenario makes (the active system and the passive baseline) and
/// drops them: an FMU that does not load, a parameter of the wrong type, an unknown recorded
/// name or connection is then one error, said once, before any output is written.
pub fn check_runs(scenario: &Scenario) -> Result<(), AssembleError> {
    if scenario.active {
        assemble(scenario, true)?;
    }
    if scenario.passive_baseline || !scenario.active {
        assemble(scenario, false)?;
    }
    Ok(())
}

/// Why a run could not be assembled: the scenario's fault or an FMU's.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AssembleError {
    /// The scenario asks for what the FMUs do not have or allow: a parameter (unknown, of
    /// another type, out of range), a recorded name, a connection, an order, an input column.
    #[error("{0}")]
    Scenario(String),
    /// An FMU or SSP system that cannot be loaded or instantiated, or lacks what a scenario
    /// run needs of it (the road input, the outputs the measures read).
    #[error("{0}")]
    Fmu(String),
}

impl AssembleError {
    /// The scenario's fault, in the words of `e`.
    pub fn scenario(e: impl std::fmt::Display) -> AssembleError {
        AssembleError::Scenario(e.to_string())
    }

    /// An FMU's fault, in the words of `e`.
    pub fn fmu(e: impl std::fmt::Display) -> AssembleError {
        AssembleError::Fmu(e.to_string())
    }
}

/// An SSP system's run that cannot be assembled: a parameter the run sets is the scenario's
/// (or the argument's) fault, the system itself its FMUs'.
impl From<ssp::AssembleError> for AssembleError {
    fn from(e: ssp::AssembleError) -> AssembleError {
        match e {
            ssp::AssembleError::Parameter(_) => AssembleError::scenario(e),
            ssp::AssembleError::Instantiation(_) | ssp::AssembleError::Connection { .. } => {
                AssembleError::fmu(e)
            }
        }
    }
}

/// The same faults, through [`AssembleError`].
impl From<ssp::AssembleError> for Error {
    fn from(e: ssp::AssembleError) -> Error {
        AssembleError::from(e).into()
    }
}

/// The scenario's fault stays the scenario's, an FMU's the FMU's.
impl From<AssembleError> for Error {
    fn from(e: AssembleError) -> Error {
        match e {
            AssembleError::Scenario(m) => Error::Scenario(m),
            AssembleError::Fmu(m) => Error::Fmu(m),
        }
    }
}

/// An assembled run: its master and its setup.
pub type Assembled = (Master<'static, fmi2_import::Slave>, Setup);

/// Loads, instantiates, parameterises and connects the FMUs of a scenario and runs it, active
/// (`active`) or passive.
pub fn run_scenario(scenario: &Scenario, active: bool) -> Result<Results, cosim::Failure> {
    let (mut master, setup) = assemble(scenario, active).map_err(|e| cosim::Failure {
        time: 0.0,
        error: Box::new(cosim::EngineError::Preparation(e.to_string())),
        results: Results::default(),
    })?;
    master.run(&setup)
}

/// Whether a recorded `component:variable` may depend directly on its component's inputs.
fn probe_feeds_through(fmus: &[&Fmu], component: usize, qualified: &str) -> bool {
    let name = qualified.split_once(':').map_or(qualified, |(_, v)| v);
    feeds_through(fmus[component], name)
}

/// Loads, instantiates, parameterises and connects the FMUs of a scenario's active or passive
/// run.
pub fn assemble(scenario: &Scenario, active: bool) -> Result<Assembled, AssembleError> {
    use AssembleError::Fmu as FmuFault;
    if let Some(ssp) = &scenario.fmus.system {
        let system = ssp::LoadedSystem::load(ssp).map_err(AssembleError::fmu)?;
        if active {
            // system_run's errors are the scenario's
            let run = system_run(&system, scenario).map_err(AssembleError::scenario)?;
            let master = system.assemble(&run)?;
            return Ok((master, run.setup));
        }
        // the passive baseline: the system's plant alone
        let plant = system.fmu(PLANT).ok_or_else(|| {
            FmuFault(format!(
                "{}: no component '{PLANT}' to run as the passive baseline",
                ssp.display()
            ))
        })?;
        let mut passive = scenario.clone();
        passive.fmus.system = None;
        passive.fmus.plant = Some(plant.path.clone());
        return assemble(&passive, false);
    }
    let loaded = ScenarioFmus::load(scenario, active)?;
    assemble_with(scenario, active, &loaded)
}

/// The plant and controller FMUs of a scenario without a system file, loaded (unzipped, their
/// binaries opened) once so that many runs instantiate them: a sweep's runs share one load
/// instead of unzipping and opening both FMUs again for each run.
pub struct ScenarioFmus {
    plant: Fmu,
    controller: Option<Fmu>,
}

impl ScenarioFmus {
    /// The scenario's plant, and its controller when `with_controller` (our FMUs where the
    /// scenario names none).
    pub fn load(scenario: &Scenario, with_controller: bool) -> Result<Self, AssembleError> {
        let needs_defaults = scenario.fmus.plant.is_none()
            || (with_controller && scenario.fmus.controller.is_none());
        let defaults = if needs_defaults {
            // our FMUs not written: the run lacks its FMUs
            Some(default_fmus().map_err(AssembleError::fmu)?)
        } else {
            None
        };
        let (our_plant, our_controller) = defaults.unzip();
        let plant_path = scenario
            .fmus
            .plant
            .clone()
            .or(our_plant)
            .unwrap_or_default();
        let controller_path = (scenario.fmus.controller.clone())
            .or(our_controller)
            .unwrap_or_default();
        let plant = Fmu::load(&plant_path).map_err(AssembleError::fmu)?;
        let controller = if with_controller {
            Some(Fmu::load(&controller_path).map_err(AssembleError::fmu)?)
        } else {
            None
        };
        Ok(ScenarioFmus { plant, controller })
    }

    /// Our plant and controller, loaded once for the runs of a sweep on several threads: a
    /// scenario that names no FMU files of its own. `None` for one that does, or has a system
    /// file: each of its runs loads its own copies, as a lone run does, because a third-party
    /// FMU may keep state per loaded binary (a sweep used to give every run its own); and
    /// `None` where loading fails, so that each run reports the failure in its row. Ours keep
    /// none: every instance owns its state (docs/design.md).
    pub fn shared(scenario: &Scenario) -> Option<Self> {
        let fmus = &scenario.fmus;
        if fmus.system.is_some() || fmus.plant.is_some() || fmus.controller.is_some() {
            return None;
        }
        Self::load(scenario, true).ok()
    }
}

/// [`assemble`] for a scenario without a system file, on FMUs loaded already.
pub fn assemble_with(
    scenario: &Scenario,
    active: bool,
    loaded: &ScenarioFmus,
) -> Result<Assembled, AssembleError> {
    use AssembleError::{Fmu as FmuFault, Scenario as ScenarioFault};
    let plant = &loaded.plant;
    let controller = if active {
        Some(
            loaded
                .controller
                .as_ref()
                .ok_or_else(|| FmuFault("an active run needs its controller FMU loaded".into()))?,
        )
    } else {
        None
    };
    let mut fmus: Vec<&Fmu> = vec![plant];
    let mut names = vec![PLANT];
    if let Some(c) = controller {
        fmus.push(c);
        names.push(CONTROLLER);
    }

    let mut components = Vec::new();
    for (fmu, name) in fmus.iter().zip(&names) {
        let mut slave = instantiate_for_run(fmu, name).map_err(AssembleError::fmu)?;
        let mut params = if *name == PLANT {
            scenario.parameters.plant.clone()
        } else {
            scenario.parameters.controller.clone()
        };
        if *name == PLANT
            && fmu
                .description
                .variable_by_name(crate::scenario::MASTER_SETS)
                .is_some()
        {
            params.insert(
                crate::scenario::MASTER_SETS.into(),
                ParameterValue::Boolean(active),
            );
        }
        set_parameters(fmu, &mut slave, name, &params).map_err(AssembleError::scenario)?;
        components.push(Component {
            name: name.to_string(),
            simulator: slave,
        });
    }

    // Connections by matching names: each input of one component fed by the output of the
    // same name of another; then the scenario's explicit ones (which replace a match).
    let descriptions: Vec<&ModelDescription> = fmus.iter().map(|f| &f.description).collect();
    let mut connections: Vec<Connection> = Vec::new();
    for link in same_name_links(&descriptions) {
        let (Some(source), Some(target)) = (
            fmus[link.from].description.variable_by_name(&link.name),
            fmus[link.to].description.variable_by_name(&link.name),
        ) else {
            continue;
        };
        // the same-name rule matched the types already
        let Some(kind) = kind_of(source.kind()) else {
            continue;
        };
        connections.push(Connection {
            from: (link.from, source.value_reference),
            to: (link.to, target.value_reference),
            kind,
            feedthrough: feeds_through(fmus[link.from], &link.name),
            label: format!(
                "{}:{} -> {}:{}",
                names[link.from], link.name, names[link.to], link.name
            ),
        });
    }
    for (i, c) in scenario.connections.iter().enumerate() {
        let ctx = format!("connection[{i}]");
        let from = variable_ref(
            &fmus,
            &names,
            &c.from,
            Causality::Output,
            &format!("{ctx}.from"),
        );
        let to = variable_ref(&fmus, &names, &c.to, Causality::Input, &format!("{ctx}.to"));
        let (from, to) = match (from, to) {
            (Ok(from), Ok(to)) => (from, to),
            // a connection to the controller in a passive run is skipped, not an error
            _ if !active && (c.from.starts_with(CONTROLLER) || c.to.starts_with(CONTROLLER)) => {
                continue;
            }
            (Err(e), _) | (_, Err(e)) => return Err(AssembleError::scenario(e)),
        };
        if from.2 != to.2 {
            return Err(ScenarioFault(format!(
                "{ctx}: {} is {:?} and {} is {:?}; a connection joins variables of one type",
                c.from, from.2, c.to, to.2
            )));
        }
        let (from, to, kind) = ((from.0, from.1), (to.0, to.1), from.2);
        connections.retain(|existing| existing.to != to);
        let output = c.from.split_once(':').map(|p| p.1).unwrap_or_default();
        connections.push(Connection {
            from,
            to,
            kind,
            feedthrough: feeds_through(fmus[from.0], output),
            label: format!("{} -> {}", c.from, c.to),
        });
    }

    let road: Road = scenario.road.build();
    let road_vr = plant
        .variable(ROAD_INPUT)
        .map_err(|e| FmuFault(e.to_string()))?
        .0;
    let externals = vec![External {
        to: (0, road_vr),
        signal: Box::new(move |t| road.elevation(t)),
        name: ROAD_INPUT.to_string(),
    }];

    let record: Vec<String> = if scenario.record.is_empty() {
        DEFAULT_RECORD.iter().map(|s| s.to_string()).collect()
    } else {
        scenario.record.clone()
    };
    let mut probes = Vec::new();
    for (i, qualified) in record.iter().enumerate() {
        let ctx = format!("record[{i}]");
        let qualified = if qualified.contains(':') {
            qualified.clone()
        } else {
            // an unqualified name: the one component with such an output
            let owners: Vec<&str> = fmus
                .iter()
                .zip(&names)
                .filter(|(f, _)| {
                    f.description
                        .variable_by_name(qualified)
                        .is_some_and(|v| v.causality == Causality::Output)
                })
                .map(|(_, n)| *n)
                .collect();
            match owners.as_slice() {
                [one] => format!("{one}:{qualified}"),
                [] if !active => continue,
                [] => {
                    return Err(ScenarioFault(format!(
                        "{ctx} = \"{qualified}\": no component has this output"
                    )))
                }
                _ => {
                    return Err(ScenarioFault(format!(
                    "{ctx} = \"{qualified}\": ambiguous, write component:{qualified} ({owners:?})"
                )))
                }
            }
        };
        if !active && qualified.starts_with(CONTROLLER) {
            continue;
        }
        if probes.iter().any(|p: &Probe| p.name == qualified) {
            continue;
        }
        let (component, value_reference, kind) =
            variable_ref(&fmus, &names, &qualified, Causality::Output, &ctx)
                .map_err(AssembleError::scenario)?;
        probes.push(Probe {
            component,
            value_reference,
            kind,
            feedthrough: probe_feeds_through(&fmus, component, &qualified),
            name: qualified,
        });
    }
    // The measures are computed from the recording: what they read is recorded whatever the
    // scenario's list says.
    for (i, qualified) in crate::measures::INPUTS.iter().enumerate() {
        if (!active && qualified.starts_with(CONTROLLER))
            || probes.iter().any(|p| p.name == *qualified)
        {
            continue;
        }
        let ctx = format!("measure input {i}");
        let (component, value_reference, kind) =
            variable_ref(&fmus, &names, qualified, Causality::Output, &ctx)
                .map_err(AssembleError::fmu)?;
        probes.push(Probe {
            component,
            value_reference,
            kind,
            feedthrough: probe_feeds_through(&fmus, component, qualified),
            name: qualified.to_string(),
        });
    }

    let setup = setup(scenario, &names).map_err(|e| ScenarioFault(e.to_string()))?;
    let master = Master {
        components,
        connections,
        externals,
        probes,
    };
    Ok((master, setup))
}
