//! Scenario files (`scenarios/*.toml`): the road, the run, the parameters of each FMU and
//! what to record.

use crate::error::Error;
use crate::road::RoadSpec;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use cosim::Algorithm;

pub use fmi2_import::wiring::ParameterValue;

/// Paths of the FMUs; by default the ones `suspension package` writes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FmuPaths {
    pub plant: Option<PathBuf>,
    pub controller: Option<PathBuf>,
    /// An SSP 1.0 archive holding the whole system; its active run replaces the plant and
    /// controller FMUs, its component `plant` is the passive baseline.
    pub system: Option<PathBuf>,
}

/// `from` and `to` as `component:variable`, component being `plant` or `controller`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    #[serde(default)]
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// [s]
    pub duration: f64,
    /// communication step [s]
    #[serde(default = "default_step")]
    pub step: f64,
    #[serde(default)]
    pub algorithm: Algorithm,
    /// With `algorithm = "gauss-seidel"`: the components by name in the order they step;
    /// empty: by feedthrough (the plant, then the controller that answers its outputs).
    #[serde(default)]
    pub order: Vec<String>,
    /// false: the passive plant alone
    #[serde(default = "yes")]
    pub active: bool,
    /// also run the passive plant on the same road and report both
    #[serde(default = "yes")]
    pub passive_baseline: bool,
    pub road: RoadSpec,
    #[serde(default)]
    pub parameters: Parameters,
    #[serde(default)]
    pub fmus: FmuPaths,
    /// Connections besides the ones found by matching names.
    #[serde(default, rename = "connection")]
    pub connections: Vec<ConnectionSpec>,
    /// Outputs to record, by name (`component:name` where a name is ambiguous); empty: the
    /// default set.
    #[serde(default)]
    pub record: Vec<String>,
    /// With an SSP system: a CSV (a `time` column, one column per system input connector)
    /// whose columns drive the system inputs of their names, interpolated linearly. Relative
    /// to the scenario file.
    #[serde(default)]
    pub input_file: Option<PathBuf>,
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameters {
    #[serde(default)]
    pub plant: BTreeMap<String, ParameterValue>,
    #[serde(default)]
    pub controller: BTreeMap<String, ParameterValue>,
}

fn default_step() -> f64 {
    1e-3
}
fn yes() -> bool {
    true
}

/// The plant parameter each run sets itself: a scenario may not.
pub const MASTER_SETS: &str = "actuator_enabled";

/// The signals recorded when a scenario names none.
pub const DEFAULT_RECORD: &[&str] = &[
    "plant:body.position",
    "plant:wheel.position",
    "plant:body.velocity",
    "plant:body.acceleration",
    "plant:suspension.deflection",
    "plant:tyre.deflection",
    "plant:tyre.dynamic_load_ratio",
    "plant:actuator.pressure",
    "plant:actuator.force",
    "plant:valve.position",
    "controller:valve.current",
    "controller:sliding.surface",
    "controller:pressure.command",
    "controller:adaptation.estimate",
];

impl Scenario {
    /// Reads and checks a scenario file; every error (a [`Error::Scenario`]) names the file
    /// and the key.
    pub fn load(path: &Path) -> Result<Scenario, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Scenario(format!("{}: cannot read: {e}", path.display())))?;
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        // FMU paths in a scenario are relative to the scenario file, not to where it is run
        let base = path.parent().unwrap_or(Path::new("."));
        Scenario::parse(&text, &name, base).map_err(|e| e.context(path.display()))
    }

    /// A scenario from its TOML text; `name` when the text names none, FMU paths relative to
    /// `base`.
    pub fn parse(text: &str, name: &str, base: &Path) -> Result<Scenario, Error> {
        let mut scenario: Scenario =
            toml::from_str(text).map_err(|e| Error::Scenario(e.to_string()))?;
        for fmu in [
            &mut scenario.fmus.plant,
            &mut scenario.fmus.controller,
            &mut scenario.fmus.system,
            &mut scenario.input_file,
        ]
        .into_iter()
        .flatten()
        {
            if fmu.is_relative() {
                *fmu = base.join(&*fmu);
            }
        }
        if scenario.name.is_empty() {
            scenario.name = name.to_string();
        }
        scenario.validate()?;
        Ok(scenario)
    }

    /// Checks the values against their rules; the error (a [`Error::Scenario`]) names the key.
    pub fn validate(&self) -> Result<(), Error> {
        self.check().map_err(Error::Scenario)?;
        self.road.validate()
    }

    fn check(&self) -> Result<(), String> {
        if !(self.duration > 0.0 && self.duration.is_finite()) {
            return Err(format!(
                "duration = {}: expected a positive number of seconds",
                self.duration
            ));
        }
        if !(self.step > 0.0 && self.step.is_finite()) {
            return Err(format!(
                "step = {}: expected a positive number of seconds",
                self.step
            ));
        }
        if self.step > self.duration {
            return Err(format!(
                "step = {} is longer than duration = {}",
                self.step, self.duration
            ));
        }
        if self.duration / self.step > 1e8 {
            return Err(format!(
                "duration / step = {:.3e} communication steps: expected at most 1e8",
                self.duration / self.step
            ));
        }
        if self.parameters.plant.contains_key(MASTER_SETS) {
            return Err(format!(
                "parameters.plant.{MASTER_SETS}: the master sets it (true in the active run, false in the passive baseline); for the passive car alone write active = false"
            ));
        }
        if !self.order.is_empty() && self.algorithm != Algorithm::GaussSeidel {
            return Err(format!(
                "order = {:?}: only algorithm = \"gauss-seidel\" steps components in an order (algorithm is \"{}\")",
                self.order, self.algorithm
            ));
        }
        for (i, c) in self.connections.iter().enumerate() {
            for (key, value) in [("from", &c.from), ("to", &c.to)] {
                if value.split_once(':').is_none() {
                    return Err(format!(
                        "connection[{i}].{key} = \"{value}\": expected \"component:variable\""
                    ));
                }
            }
        }
        Ok(())
    }
}

mod bundled {
    include!(concat!(env!("OUT_DIR"), "/bundled_scenarios.rs"));
}

/// The names of the scenarios this binary carries (the files of the repository's
/// `scenarios/` when it was built), sorted.
pub fn list() -> Vec<&'static str> {
    bundled::BUNDLED.iter().map(|(name, _)| *name).collect()
}

/// A scenario by path (a file), or by the name of a bundled one. Every error names the file
/// or the name and the key.
pub fn load_named(name_or_path: &str) -> Result<Scenario, Error> {
    let path = Path::new(name_or_path);
    if path.is_file() {
        return Scenario::load(path);
    }
    match bundled::BUNDLED
        .iter()
        .find(|(name, _)| *name == name_or_path)
    {
        Some((name, text)) => Scenario::parse(text, name, Path::new("."))
            .map_err(|e| e.context(format_args!("scenario '{name}'"))),
        None => Err(Error::Scenario(format!(
            "no scenario '{name_or_path}': not a file, and not a bundled scenario ({})",
            list().join(", ")
        ))),
    }
}
