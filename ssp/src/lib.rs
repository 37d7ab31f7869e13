//! SSP 1.0 for flat systems of FMI 2.0 CS FMUs, with no knowledge of what they model:
//! [`describe`] and [`write`] make an archive from FMUs connected by the same-name rule
//! (`SystemStructure.ssd` at the top, each FMU under `resources/`, OMSimulator's annotation of
//! its fixed-step master, system connectors named by [`system_connector_name`]);
//! [`LoadedSystem::load`] reads one (running nothing), and [`LoadedSystem::run`] runs it on the
//! engine with a signal for each system input.

pub mod ssd;

use cosim::{Component, Connection, External, Failure, Kind, Master, Probe, Results, Setup};
use fmi2_description::{Causality, ModelDescription, ValueKind};
use fmi2_import::wiring::{
    feeds_through, instantiate_for_run, kind_of, same_name_links, set_parameters, ParameterValue,
    WiringError,
};
use fmi2_import::{Fmu, ImportError, Slave};
use ssd::{
    Component as SsdComponent, Connection as SsdConnection, Connector, Connectors, Elements, Empty,
    RealType, System, SystemStructureDescription, Unit, Units,
};
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The tolerances written into OMSimulator's annotation (absolute and relative). They do not
/// change the plant's integrator, whose tolerance is its parameter `integrator_tolerance`.
pub const OMS_TOLERANCE: f64 = 1e-6;

/// Whether `name` is a plain identifier, `[A-Za-z][A-Za-z0-9_]*`: what OMSimulator needs of a
/// system connector's name, as it reads any other name as `element.variable`.
pub fn is_plain_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The name of the system connector that stands for the component variable `variable`: every
/// character outside `[A-Za-z0-9_]` becomes `_` (`road.elevation` -> `road_elevation`), and a
/// name that would not start with a letter is prefixed with `v_`. A plain identifier stays as
/// it is (`rms_body_acceleration`). Two variables can map to one name (`a.b` and `a_b`);
/// [`describe`] refuses a system where they do.
pub fn system_connector_name(variable: &str) -> String {
    let mapped: String = variable
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if mapped.starts_with(|c: char| c.is_ascii_alphabetic()) {
        mapped
    } else {
        format!("v_{mapped}")
    }
}

/// Why an SSP archive cannot be read or written, or does not describe a system this master
/// runs. Each message is a whole line for the user and names the file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: {reason}", path.display())]
    File {
        path: PathBuf,
        reason: std::io::Error,
    },
    #[error("{}: not a zip archive: {reason}", path.display())]
    NotZip {
        path: PathBuf,
        reason: zip::result::ZipError,
    },
    #[error("{}: no {entry} in the archive: {reason}", path.display())]
    NoEntry {
        path: PathBuf,
        entry: String,
        reason: zip::result::ZipError,
    },
    #[error("{}: {entry}: {reason}", path.display())]
    Entry {
        path: PathBuf,
        entry: String,
        reason: std::io::Error,
    },
    #[error("{}: {reason}", path.display())]
    ZipWrite {
        path: PathBuf,
        reason: zip::result::ZipError,
    },
    /// `what`: the file, or the document in an archive.
    #[error("{what}: {reason}")]
    NotUtf8 {
        what: String,
        reason: std::string::FromUtf8Error,
    },
    #[error("{}: {reason}", path.display())]
    ModelDescription {
        path: PathBuf,
        reason: Box<fmi2_description::DescriptionError>,
    },
    #[error("{}: {reason}", path.display())]
    Xml {
        path: PathBuf,
        reason: Box<ssd::XmlError>,
    },
    /// A parameter file of a binding (its context names the archive and the binding).
    #[error("{0}")]
    ParameterXml(Box<ssd::XmlError>),
    #[error("SystemStructure.ssd: {0}")]
    XmlWrite(Box<quick_xml::SeError>),
    #[error("no member declares a DefaultExperiment stepSize, which the system's fixed-step master needs")]
    NoStepSize,
    #[error("{}: not a file", .0.display())]
    NotAFile(PathBuf),
    #[error("system connectors for '{first}' and '{second}' would both be named '{name}'")]
    ConnectorNameClash {
        first: String,
        second: String,
        name: String,
    },
    #[error("{}: SSP version '{version}'; this master reads SSP 1.x", path.display())]
    Version { path: PathBuf, version: String },
    /// What a flat system of FMI 2.0 CS FMUs does not have.
    #[error("{}: {what}; this master runs flat systems of FMI 2.0 CS FMUs", path.display())]
    NotFlat { path: PathBuf, what: String },
    #[error("{}: component '{component}': source '{reference}' is outside the archive; only sources inside it are supported", path.display())]
    SourceOutside {
        path: PathBuf,
        component: String,
        reference: String,
    },
    #[error("cannot create a directory to unpack into: {0}")]
    Unpack(std::io::Error),
    #[error("{}: component '{component}' ({entry}): {reason}", path.display())]
    Component {
        path: PathBuf,
        component: String,
        entry: String,
        reason: Box<ImportError>,
    },
    #[error("{context}: parameter mappings are not supported")]
    ParameterMapping { context: String },
    #[error(
        "{context}: parameter '{name}' is Binary or has no value (Binary values are not supported)"
    )]
    ParameterWithoutValue { context: String, name: String },
}

fn file_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |reason| Error::File {
        path: path.to_path_buf(),
        reason,
    }
}

fn utf8(bytes: Vec<u8>, what: impl std::fmt::Display) -> Result<String, Error> {
    String::from_utf8(bytes).map_err(|reason| Error::NotUtf8 {
        what: what.to_string(),
        reason,
    })
}

/// One file of a zip archive.
pub fn read_entry(archive: &Path, name: &str) -> Result<Vec<u8>, Error> {
    let file = std::fs::File::open(archive).map_err(file_error(archive))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|reason| Error::NotZip {
        path: archive.to_path_buf(),
        reason,
    })?;
    let mut entry = zip.by_name(name).map_err(|reason| Error::NoEntry {
        path: archive.to_path_buf(),
        entry: name.to_string(),
        reason,
    })?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .map_err(|reason| Error::Entry {
            path: archive.to_path_buf(),
            entry: name.to_string(),
            reason,
        })?;
    Ok(bytes)
}

fn connector(
    variable: &fmi2_description::ScalarVariable,
    kind: &str,
    units: &[String],
) -> Connector {
    let mut c = Connector {
        name: variable.name.clone(),
        kind: kind.to_string(),
        ..Default::default()
    };
    match variable.kind() {
        Some(ValueKind::Integer) => c.integer = Some(Empty {}),
        Some(ValueKind::Boolean) => c.boolean = Some(Empty {}),
        _ => {
            let unit = variable.real.as_ref().and_then(|r| r.unit.clone());
            c.real = Some(RealType {
                // a unit is named only where the SSD can define it
                unit: unit.filter(|u| units.contains(u)),
            })
        }
    }
    c
}

/// What a system is made of, for [`describe`] and [`write`].
pub struct SystemSpec<'a> {
    pub name: &'a str,
    pub description: &'a str,
    /// (component name, path of its .fmu)
    pub members: &'a [(String, PathBuf)],
    /// The component whose outputs become the system's outputs, if any.
    pub exposed: Option<&'a str>,
    pub stop_time: f64,
}

/// The SSD of a flat system of FMUs, connected by matching names; unconnected inputs become
/// system inputs, the exposed component's outputs system outputs, each named by
/// [`system_connector_name`]. OMSimulator's fixed-step master steps by the members' default
/// experiment step (the smallest `DefaultExperiment stepSize` they declare).
pub fn describe(spec: &SystemSpec) -> Result<SystemStructureDescription, Error> {
    let (members, stop_time) = (spec.members, spec.stop_time);
    let mut descriptions = Vec::new();
    for (name, path) in members {
        let xml = read_entry(path, "modelDescription.xml")?;
        let xml = utf8(xml, path.display())?;
        let md = ModelDescription::parse(&xml).map_err(|reason| Error::ModelDescription {
            path: path.to_path_buf(),
            reason: Box::new(reason),
        })?;
        descriptions.push((name.clone(), path, md));
    }
    // units the SSD can define (with SI exponents), first definition wins
    let mut units: Vec<Unit> = Vec::new();
    for (_, _, md) in &descriptions {
        for u in md.unit_definitions.iter().flat_map(|d| &d.units) {
            if let (Some(base), false) = (&u.base_unit, units.iter().any(|x| x.name == u.name)) {
                units.push(Unit {
                    name: u.name.clone(),
                    base_unit: base.clone(),
                });
            }
        }
    }
    let unit_names: Vec<String> = units.iter().map(|u| u.name.clone()).collect();
    let step_size = descriptions
        .iter()
        .filter_map(|(_, _, md)| md.default_experiment.as_ref().and_then(|d| d.step_size))
        .filter(|h| h.is_finite() && *h > 0.0)
        .reduce(f64::min)
        .ok_or(Error::NoStepSize)?;

    let mds: Vec<&ModelDescription> = descriptions.iter().map(|d| &d.2).collect();
    let links = same_name_links(&mds);
    let mut connections = Vec::new();
    let mut system_inputs: BTreeMap<String, Connector> = BTreeMap::new();
    let mut system_outputs = Vec::new();
    let mut components = Vec::new();
    for (to, (name, path, md)) in descriptions.iter().enumerate() {
        let mut connectors = Vec::new();
        for input in md
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Input)
        {
            let source = links
                .iter()
                .find(|l| l.to == to && l.name == input.name)
                .map(|l| &descriptions[l.from].0);
            connections.push(match source {
                Some(from_name) => SsdConnection {
                    start_element: Some(from_name.clone()),
                    start_connector: input.name.clone(),
                    end_element: Some(name.clone()),
                    end_connector: input.name.clone(),
                    ..Default::default()
                },
                None => {
                    let system_input =
                        system_inputs.entry(input.name.clone()).or_insert_with(|| {
                            let mut c = connector(input, "input", &unit_names);
                            c.name = system_connector_name(&input.name);
                            c
                        });
                    SsdConnection {
                        start_element: None,
                        start_connector: system_input.name.clone(),
                        end_element: Some(name.clone()),
                        end_connector: input.name.clone(),
                        ..Default::default()
                    }
                }
            });
            connectors.push(connector(input, "input", &unit_names));
        }
        for output in md
            .variables()
            .iter()
            .filter(|v| v.causality == Causality::Output)
        {
            connectors.push(connector(output, "output", &unit_names));
            if Some(name.as_str()) == spec.exposed {
                let mut c = connector(output, "output", &unit_names);
                c.name = system_connector_name(&output.name);
                c.description = output.description.clone();
                connections.push(SsdConnection {
                    start_element: Some(name.clone()),
                    start_connector: output.name.clone(),
                    end_element: None,
                    end_connector: c.name.clone(),
                    ..Default::default()
                });
                system_outputs.push((output.name.clone(), c));
            }
        }
        let file = path
            .file_name()
            .ok_or_else(|| Error::NotAFile(path.to_path_buf()))?
            .to_string_lossy();
        components.push(SsdComponent {
            name: name.clone(),
            mime_type: Some(ssd::FMU_TYPE.to_string()),
            source: format!("resources/{file}"),
            implementation: Some("CoSimulation".into()),
            connectors: Some(Connectors { connectors }),
            parameter_bindings: None,
        });
    }
    // the naming rule must not join two variables into one connector
    let mut named: BTreeMap<String, String> = BTreeMap::new();
    let variables = system_inputs
        .iter()
        .chain(system_outputs.iter().map(|(v, c)| (v, c)));
    for (variable, c) in variables {
        if let Some(other) = named.insert(c.name.clone(), variable.clone()) {
            return Err(Error::ConnectorNameClash {
                first: other,
                second: variable.clone(),
                name: c.name.clone(),
            });
        }
    }
    let mut system_connectors: Vec<Connector> = system_inputs.into_values().collect();
    system_connectors.extend(system_outputs.into_iter().map(|(_, c)| c));
    Ok(SystemStructureDescription {
        xmlns_ssd: ssd::NS_SSD.into(),
        xmlns_ssc: ssd::NS_SSC.into(),
        xmlns_oms: Some(ssd::NS_OMS.into()),
        version: "1.0".into(),
        name: spec.name.into(),
        system: System {
            name: spec.name.into(),
            description: Some(spec.description.into()),
            connectors: Some(Connectors {
                connectors: system_connectors,
            }),
            parameter_bindings: None,
            elements: Some(Elements {
                components,
                ..Default::default()
            }),
            connections: Some(ssd::Connections { connections }),
            signal_dictionaries: None,
            // OMSimulator takes the system's type from this annotation alone
            annotations: Some(ssd::Annotations {
                annotations: vec![ssd::Annotation::oms_fixed_step(step_size, OMS_TOLERANCE)],
            }),
        },
        units: (!units.is_empty()).then_some(Units { units }),
        default_experiment: Some(ssd::DefaultExperiment {
            start_time: Some(0.0),
            stop_time: Some(stop_time),
        }),
    })
}

/// Writes an `.ssp`: the SSD and each member's `.fmu` under `resources/`.
pub fn write(out: &Path, spec: &SystemSpec) -> Result<(), Error> {
    let members = spec.members;
    let description = describe(spec)?;
    let mut entries = vec![(
        "SystemStructure.ssd".to_string(),
        description
            .to_xml()
            .map_err(|e| Error::XmlWrite(Box::new(e)))?
            .into_bytes(),
    )];
    for (component, (_, path)) in description
        .system
        .elements
        .iter()
        .flat_map(|e| &e.components)
        .zip(members)
    {
        let bytes = std::fs::read(path).map_err(file_error(path))?;
        entries.push((component.source.clone(), bytes));
    }
    write_zip(out, &entries)
}

/// Writes a zip archive of (name, bytes), deflated.
pub fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), Error> {
    let file = std::fs::File::create(path).map_err(file_error(path))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let zip_error = |reason| Error::ZipWrite {
        path: path.to_path_buf(),
        reason,
    };
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options).map_err(zip_error)?;
        zip.write_all(bytes).map_err(file_error(path))?;
    }
    zip.finish().map_err(zip_error)?;
    Ok(())
}

/// Why a system could not be assembled for a run.
#[derive(Debug, thiserror::Error)]
pub enum AssembleError {
    /// A parameter value the run sets that its variable refuses (unknown, of another type,
    /// out of range).
    #[error("{0}")]
    Parameter(WiringError),
    /// A component that does not instantiate.
    #[error("{0}")]
    Instantiation(#[from] ImportError),
    /// A connection of the system that cannot be made.
    #[error("connection {label}: {reason}")]
    Connection {
        label: String,
        reason: ConnectionError,
    },
}

/// What is wrong with one connection of a system.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConnectionError {
    #[error("transformations on connections are not supported")]
    Transformed,
    #[error("connection names component '{0}', which the system does not have")]
    NoComponent(String),
    #[error("component '{component}' ({model}) has no {causality:?} '{variable}'")]
    NoVariable {
        component: String,
        model: String,
        causality: Causality,
        variable: String,
    },
    #[error("{component}.{variable} has no type the master knows")]
    Untyped { component: String, variable: String },
    #[error("joins a {output:?} output to a {input:?} input")]
    KindMismatch { output: Kind, input: Kind },
    #[error("the system has no input connector '{0}'")]
    NoInputConnector(String),
    #[error("system input '{connector}' has no signal (this run drives {driven:?})")]
    Undriven {
        connector: String,
        driven: Vec<String>,
    },
    #[error("a system input drives Real inputs only; '{connector}' is {kind:?}")]
    NotReal { connector: String, kind: Kind },
    #[error("joins two connectors of the system itself")]
    SystemToSystem,
}

/// A signal driving one system input connector during [`LoadedSystem::run`].
pub struct SystemInput {
    /// The system input connector's name.
    pub connector: String,
    /// The column it is recorded as.
    pub column: String,
    pub signal: Arc<dyn Fn(f64) -> f64 + Send + Sync>,
}

/// How [`LoadedSystem::run`] runs a system.
pub struct SystemRun {
    /// Parameter values by component, set after (over) the SSD's own bindings.
    pub parameters: BTreeMap<String, BTreeMap<String, ParameterValue>>,
    /// A signal for system input connectors.
    pub inputs: Vec<SystemInput>,
    /// Whether a connected system input without a signal leaves its component inputs at
    /// their start values (as `simulate` does, like fmpy) instead of being refused.
    pub leave_undriven_inputs: bool,
    pub setup: Setup,
}

/// An `.ssp` read and unpacked: its description and its FMUs, loaded.
pub struct LoadedSystem {
    pub description: SystemStructureDescription,
    pub components: Vec<(String, Fmu)>,
    /// (component, variable, value) from the SSD's parameter bindings, system level last
    pub bindings: Vec<(String, String, ParameterValue)>,
    _unpacked: tempfile::TempDir,
}

fn refuse(path: &Path, what: impl Into<String>) -> Error {
    Error::NotFlat {
        path: path.to_path_buf(),
        what: what.into(),
    }
}

fn parameter_value(p: &ssd::Parameter, context: &str) -> Result<ParameterValue, Error> {
    if let Some(r) = &p.real {
        Ok(ParameterValue::Real(r.value))
    } else if let Some(i) = &p.integer {
        Ok(ParameterValue::Integer(i.value))
    } else if let Some(b) = &p.boolean {
        Ok(ParameterValue::Boolean(b.value))
    } else if let Some(text) = p.string.as_ref().or(p.enumeration.as_ref()) {
        // an Enumeration's value in SSP is its item's name
        Ok(ParameterValue::String(text.value.clone()))
    } else {
        Err(Error::ParameterWithoutValue {
            context: context.to_string(),
            name: p.name.clone(),
        })
    }
}

impl LoadedSystem {
    pub fn load(path: &Path) -> Result<LoadedSystem, Error> {
        let xml = read_entry(path, "SystemStructure.ssd")?;
        let xml = utf8(xml, path.display())?;
        let description = SystemStructureDescription::parse(&xml).map_err(|reason| Error::Xml {
            path: path.to_path_buf(),
            reason: Box::new(reason),
        })?;
        if !description.version.starts_with("1.") {
            return Err(Error::Version {
                path: path.to_path_buf(),
                version: description.version.clone(),
            });
        }
        let system = &description.system;
        if system.signal_dictionaries.is_some() {
            return Err(refuse(path, "the system has signal dictionaries"));
        }
        let elements = system.elements.clone().unwrap_or_default();
        if !elements.systems.is_empty() {
            return Err(refuse(path, "the system has nested systems"));
        }
        if !elements.signal_dictionary_references.is_empty() {
            return Err(refuse(path, "the system has signal dictionary references"));
        }
        let unpacked = tempfile::Builder::new()
            .prefix("ssp-")
            .tempdir()
            .map_err(Error::Unpack)?;
        let mut components = Vec::new();
        for (i, c) in elements.components.iter().enumerate() {
            let mime = c.mime_type.as_deref().unwrap_or(ssd::FMU_TYPE);
            if mime != ssd::FMU_TYPE {
                return Err(refuse(
                    path,
                    format!("component '{}' is of type '{mime}', not an FMU", c.name),
                ));
            }
            if c.implementation.as_deref() == Some("ModelExchange") {
                return Err(refuse(
                    path,
                    format!("component '{}' asks for Model Exchange", c.name),
                ));
            }
            let source = c.source.trim_start_matches("./");
            if source.contains("://") || source.starts_with('/') {
                return Err(Error::SourceOutside {
                    path: path.to_path_buf(),
                    component: c.name.clone(),
                    reference: c.source.clone(),
                });
            }
            let bytes = read_entry(path, source)?;
            let file = unpacked.path().join(format!("{i}.fmu"));
            std::fs::write(&file, bytes).map_err(file_error(&file))?;
            let fmu = Fmu::load(&file).map_err(|reason| Error::Component {
                path: path.to_path_buf(),
                component: c.name.clone(),
                entry: source.to_string(),
                reason: Box::new(reason),
            })?;
            components.push((c.name.clone(), fmu));
        }

        // component-level bindings first, system-level ones after (they take precedence)
        let mut bindings = Vec::new();
        let mut collect = |owner: Option<&str>, list: &Option<ssd::ParameterBindings>| {
            for b in list.iter().flat_map(|l| &l.bindings) {
                let context = format!(
                    "{}: parameter binding of {}",
                    path.display(),
                    owner.unwrap_or("the system")
                );
                if b.mapping.is_some() {
                    return Err(Error::ParameterMapping { context });
                }
                let mut sets = Vec::new();
                if let Some(source) = &b.source {
                    let xml = read_entry(path, source.trim_start_matches("./"))?;
                    let xml = utf8(xml, &context)?;
                    sets.push(
                        ssd::ParameterSet::parse(&xml, &context)
                            .map_err(|e| Error::ParameterXml(Box::new(e)))?,
                    );
                }
                if let Some(v) = &b.values {
                    sets.push(v.set.clone());
                }
                let prefix = b.prefix.clone().unwrap_or_default();
                for p in sets.iter().flat_map(|s| &s.parameters.parameters) {
                    let value = parameter_value(p, &context)?;
                    let name = format!("{prefix}{}", p.name);
                    let target = match owner {
                        Some(component) => Some((component.to_string(), name.clone())),
                        // hierarchical: component.variable
                        None => components.iter().find_map(|(c, _)| {
                            name.strip_prefix(&format!("{c}."))
                                .map(|v| (c.clone(), v.to_string()))
                        }),
                    };
                    // the standard: names matching no variable are ignored
                    if let Some((component, variable)) = target {
                        bindings.push((component, variable, value));
                    } else {
                        eprintln!("{context}: '{name}' names no component's variable; ignored");
                    }
                }
            }
            Ok(())
        };
        for c in &elements.components {
            collect(Some(&c.name), &c.parameter_bindings)?;
        }
        collect(None, &system.parameter_bindings)?;
        Ok(LoadedSystem {
            description,
            components,
            bindings,
            _unpacked: unpacked,
        })
    }

    fn index(&self, component: &str) -> Option<usize> {
        self.components.iter().position(|(n, _)| n == component)
    }

    /// The component's FMU, when it exists.
    pub fn fmu(&self, component: &str) -> Option<&Fmu> {
        self.index(component).map(|i| &self.components[i].1)
    }

    /// Runs the system. Parameters: the SSD's bindings, then `run.parameters`. Recorded: the
    /// system inputs, every component output declared as a connector (as `component:name`)
    /// and every system output (by its name).
    pub fn run(&self, run: &SystemRun) -> Result<Results, Failure> {
        let mut master = self.assemble(run).map_err(|e| Failure {
            time: run.setup.start,
            error: Box::new(cosim::EngineError::Preparation(e.to_string())),
            results: Results::default(),
        })?;
        master.run(&run.setup)
    }

    /// The system's components instantiated and parameterised, its connections, inputs and
    /// probes, ready to run: every error of the SSD, the parameters or the inputs is found
    /// here, before a run starts.
    pub fn assemble(&self, run: &SystemRun) -> Result<Master<'static, Slave>, AssembleError> {
        self.assemble_inner(run)
    }

    fn assemble_inner(&self, run: &SystemRun) -> Result<Master<'static, Slave>, AssembleError> {
        use ConnectionError as Fault;
        let system = &self.description.system;
        let mut components = Vec::new();
        for (name, fmu) in &self.components {
            let mut slave = instantiate_for_run(fmu, name)?;
            let mut values: BTreeMap<String, ParameterValue> = BTreeMap::new();
            for (_, variable, value) in self.bindings.iter().filter(|(c, _, _)| c == name) {
                values.insert(variable.clone(), value.clone());
            }
            values.extend(
                run.parameters
                    .get(name)
                    .into_iter()
                    .flatten()
                    .map(|(k, v)| (k.clone(), v.clone())),
            );
            set_parameters(fmu, &mut slave, name, &values).map_err(AssembleError::Parameter)?;
            components.push(Component {
                name: name.clone(),
                simulator: slave,
            });
        }

        let variable = |component: &str,
                        name: &str,
                        causality: Causality|
         -> Result<(usize, u32, Kind), ConnectionError> {
            let i = self
                .index(component)
                .ok_or_else(|| Fault::NoComponent(component.to_string()))?;
            let fmu = &self.components[i].1;
            let v = fmu
                .description
                .variable_by_name(name)
                .filter(|v| v.causality == causality)
                .ok_or_else(|| Fault::NoVariable {
                    component: component.to_string(),
                    model: fmu.model_name().to_string(),
                    causality,
                    variable: name.to_string(),
                })?;
            let kind = kind_of(v.kind()).ok_or_else(|| Fault::Untyped {
                component: component.to_string(),
                variable: name.to_string(),
            })?;
            Ok((i, v.value_reference, kind))
        };
        let mut connections = Vec::new();
        let mut externals = Vec::new();
        let mut probes = Vec::new();
        let declared_inputs = system.input_connectors();
        for c in system.connections.iter().flat_map(|c| &c.connections) {
            let label = format!(
                "{}.{} -> {}.{}",
                c.start_element.as_deref().unwrap_or(&system.name),
                c.start_connector,
                c.end_element.as_deref().unwrap_or(&system.name),
                c.end_connector
            );
            let at = |reason: ConnectionError| AssembleError::Connection {
                label: label.clone(),
                reason,
            };
            let transformed = c
                .linear_transformation
                .as_ref()
                .is_some_and(|t| t.factor.unwrap_or(1.0) != 1.0 || t.offset.unwrap_or(0.0) != 0.0);
            if transformed
                || c.boolean_mapping.is_some()
                || c.integer_mapping.is_some()
                || c.enumeration_mapping.is_some()
            {
                return Err(at(Fault::Transformed));
            }
            match (&c.start_element, &c.end_element) {
                (Some(from), Some(to)) => {
                    let source = variable(from, &c.start_connector, Causality::Output);
                    let target = variable(to, &c.end_connector, Causality::Input);
                    let (source, target) = (source.map_err(at)?, target.map_err(at)?);
                    if source.2 != target.2 {
                        return Err(at(Fault::KindMismatch {
                            output: source.2,
                            input: target.2,
                        }));
                    }
                    connections.push(Connection {
                        from: (source.0, source.1),
                        to: (target.0, target.1),
                        kind: source.2,
                        feedthrough: feeds_through(
                            &self.components[source.0].1,
                            &c.start_connector,
                        ),
                        label,
                    });
                }
                (None, Some(to)) => {
                    if !declared_inputs.contains(&c.start_connector.as_str()) {
                        return Err(at(Fault::NoInputConnector(c.start_connector.clone())));
                    }
                    let found = run.inputs.iter().find(|i| i.connector == c.start_connector);
                    if found.is_none() && run.leave_undriven_inputs {
                        continue;
                    }
                    let Some(input) = found else {
                        return Err(at(Fault::Undriven {
                            connector: c.start_connector.clone(),
                            driven: run.inputs.iter().map(|i| i.connector.clone()).collect(),
                        }));
                    };
                    let target = variable(to, &c.end_connector, Causality::Input).map_err(at)?;
                    if target.2 != Kind::Real {
                        return Err(at(Fault::NotReal {
                            connector: c.end_connector.clone(),
                            kind: target.2,
                        }));
                    }
                    let target = (target.0, target.1);
                    let signal = input.signal.clone();
                    // a system input feeding several components is recorded once
                    let name = if externals.iter().any(|e: &External| e.name == input.column) {
                        format!("{to}:{}", c.end_connector)
                    } else {
                        input.column.clone()
                    };
                    externals.push(External {
                        to: target,
                        signal: Box::new(move |t| signal(t)),
                        name,
                    });
                }
                (Some(from), None) => {
                    let source =
                        variable(from, &c.start_connector, Causality::Output).map_err(at)?;
                    probes.push(Probe {
                        component: source.0,
                        value_reference: source.1,
                        kind: source.2,
                        name: c.end_connector.clone(),
                        feedthrough: feeds_through(
                            &self.components[source.0].1,
                            &c.start_connector,
                        ),
                    });
                }
                (None, None) => return Err(at(Fault::SystemToSystem)),
            }
        }
        // every Real output connector of every component, as component:name, before the
        // system outputs
        let mut component_probes = Vec::new();
        for element in system.elements.iter().flat_map(|e| &e.components) {
            for c in element.connectors.iter().flat_map(|c| &c.connectors) {
                if c.kind != "output" {
                    continue;
                }
                if let Ok((component, value_reference, kind)) =
                    variable(&element.name, &c.name, Causality::Output)
                {
                    component_probes.push(Probe {
                        component,
                        value_reference,
                        kind,
                        name: format!("{}:{}", element.name, c.name),
                        feedthrough: feeds_through(&self.components[component].1, &c.name),
                    });
                }
            }
        }
        component_probes.extend(probes);
        Ok(Master {
            components,
            connections,
            externals,
            probes: component_probes,
        })
    }
}
