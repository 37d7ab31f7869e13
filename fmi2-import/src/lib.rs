//! FMI 2.0 Co-Simulation import: unpack an `.fmu`, read its modelDescription, load its
//! binary, and drive instances through a safe API with typed errors.
//!
//! Works with any conforming FMI 2.0 CS FMU, not only ours. What a misbehaving FMU can do to
//! the process is limited to what its own code does; everything it returns or reports is
//! checked here (statuses, NaN outputs, missing symbols) and becomes an [`ImportError`].

mod binding;
mod simulator;
mod slave;
pub mod wiring;

pub use binding::Functions;
pub use slave::{FmuState, LogRecord, Slave};

use fmi2_description::{Causality, ModelDescription, ValueKind};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("{path}: {message}")]
    Archive { path: PathBuf, message: String },
    #[error("{path}: {message}")]
    Description { path: PathBuf, message: String },
    #[error("{path}: cannot load the binary {binary}: {message}")]
    Binary {
        path: PathBuf,
        binary: PathBuf,
        message: String,
    },
    #[error("{model}: no variable named '{name}'")]
    UnknownVariable { model: String, name: String },
    #[error("{instance}: {}", call_detail(function, *status, messages))]
    Call {
        instance: String,
        function: &'static str,
        status: Status,
        messages: Vec<String>,
    },
    #[error("{instance}: {message}")]
    Misbehaved { instance: String, message: String },
}

/// `fmi2DoStep returned Discard: <the FMU's messages>`: a refused call, without the instance.
fn call_detail(function: &str, status: Status, messages: &[String]) -> String {
    if messages.is_empty() {
        format!("{function} returned {status:?}")
    } else {
        format!("{function} returned {status:?}: {}", messages.join(" | "))
    }
}

/// fmi2Status as returned by an imported FMU: the engine's [`cosim::Severity`], one type for
/// the statuses of calls and of logged messages.
pub use cosim::Severity as Status;

/// The status an FMU's return code stands for.
pub fn status_from_code(code: i32) -> Status {
    match code {
        0 => Status::Ok,
        1 => Status::Warning,
        2 => Status::Discard,
        3 => Status::Error,
        4 => Status::Fatal,
        5 => Status::Pending,
        other => Status::Invalid(other),
    }
}

/// Whether a call with this status went through (OK, or a warning).
pub fn is_success(status: Status) -> bool {
    matches!(status, Status::Ok | Status::Warning)
}

/// A loaded FMU: its description, its unpacked files and its binary.
pub struct Fmu {
    pub description: ModelDescription,
    pub model_identifier: String,
    pub path: PathBuf,
    resource_uri: String,
    functions: Arc<Functions>,
    /// The unpacked files, kept as long as the FMU or any of its instances lives (the binary
    /// is loaded from there, and an instance may read its resources at any call).
    unpacked: Option<Arc<tempfile::TempDir>>,
}

impl std::fmt::Debug for Fmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fmu({})", self.path.display())
    }
}

impl Fmu {
    /// Loads an `.fmu` archive, or a directory holding an unpacked FMU.
    pub fn load(path: &Path) -> Result<Self, ImportError> {
        let archive_error = |message: String| ImportError::Archive {
            path: path.to_path_buf(),
            message,
        };
        let (root, unpacked) = if path.is_dir() {
            (path.to_path_buf(), None)
        } else {
            let dir = tempfile::Builder::new()
                .prefix("fmu-")
                .tempdir()
                .map_err(|e| {
                    archive_error(format!("cannot create a directory to unpack into: {e}"))
                })?;
            unpack(path, dir.path()).map_err(archive_error)?;
            (dir.path().to_path_buf(), Some(Arc::new(dir)))
        };
        let md_path = root.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&md_path).map_err(|e| ImportError::Description {
            path: path.to_path_buf(),
            message: format!("no readable modelDescription.xml: {e}"),
        })?;
        let describe = |message: String| ImportError::Description {
            path: path.to_path_buf(),
            message,
        };
        let wrong_version = |version: &str| {
            describe(format!(
                "fmiVersion is '{version}'; this master imports FMI 2.0"
            ))
        };
        let description = match ModelDescription::parse(&xml) {
            Ok(description) => description,
            // A description of another FMI version fails the FMI 2.0 parse first (FMI 3.0 has
            // no guid): name its version rather than the first missing field.
            Err(e) => {
                return Err(match declared_fmi_version(&xml) {
                    Some(version) if version != "2.0" => wrong_version(&version),
                    _ => describe(clip(e.to_string())),
                })
            }
        };
        if description.fmi_version != "2.0" {
            return Err(wrong_version(&description.fmi_version));
        }
        let cs = description.co_simulation.as_ref().ok_or_else(|| {
            describe("the FMU has no CoSimulation element (Model Exchange only); this master runs Co-Simulation FMUs".into())
        })?;
        let model_identifier = cs.model_identifier.clone();
        // Errors name the binary inside the FMU: the unpacked copy is gone by then.
        let relative = Path::new("binaries").join(platform_folder()).join(format!(
            "{model_identifier}{}",
            std::env::consts::DLL_SUFFIX
        ));
        let binary = root.join(&relative);
        if !binary.is_file() {
            return Err(ImportError::Binary {
                path: path.to_path_buf(),
                binary: relative,
                message: format!("the FMU has no binary for {}", platform_folder()),
            });
        }
        let functions = Functions::load(&binary).map_err(|message| ImportError::Binary {
            path: path.to_path_buf(),
            binary: relative,
            message,
        })?;
        let resource_uri = format!("file://{}/resources", root.display());
        Ok(Fmu {
            description,
            model_identifier,
            path: path.to_path_buf(),
            resource_uri,
            functions: Arc::new(functions),
            unpacked,
        })
    }

    pub fn model_name(&self) -> &str {
        &self.description.model_name
    }

    /// The value reference and kind of the variable called `name`.
    pub fn variable(&self, name: &str) -> Result<(u32, ValueKind), ImportError> {
        self.description
            .variable_by_name(name)
            .and_then(|v| v.kind().map(|k| (v.value_reference, k)))
            .ok_or_else(|| ImportError::UnknownVariable {
                model: self.description.model_name.clone(),
                name: name.to_string(),
            })
    }

    pub fn names_with_causality(&self, causality: Causality) -> Vec<String> {
        self.description
            .variables()
            .iter()
            .filter(|v| v.causality == causality)
            .map(|v| v.name.clone())
            .collect()
    }

    pub fn functions(&self) -> &Arc<Functions> {
        &self.functions
    }

    /// The fmuResourceLocation every instance is given: a `file://` URI of the FMU's
    /// `resources` folder (which an FMU without resources does not have).
    pub fn resource_location(&self) -> &str {
        &self.resource_uri
    }

    /// fmi2Instantiate, as Co-Simulation.
    pub fn instantiate(&self, instance_name: &str, logging_on: bool) -> Result<Slave, ImportError> {
        Slave::new(
            self.functions.clone(),
            self.unpacked.clone(),
            instance_name,
            &self.description.guid,
            &self.resource_uri,
            logging_on,
        )
    }
}

pub fn platform_folder() -> &'static str {
    match (std::env::consts::OS, std::env::consts::ARCH) {
        ("linux", "x86_64") => "linux64",
        ("linux", "x86") => "linux32",
        ("windows", "x86_64") => "win64",
        ("windows", "x86") => "win32",
        ("macos", _) => "darwin64",
        _ => "linux64",
    }
}

/// The first 240 characters of a message: a parse error of a file that is not XML at all
/// quotes the whole file.
fn clip(message: String) -> String {
    match message.char_indices().nth(240) {
        Some((end, _)) => format!("{} ...", &message[..end]),
        None => message,
    }
}

/// The `fmiVersion` attribute of the root element, read without the typed model.
fn declared_fmi_version(xml: &str) -> Option<String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    loop {
        match reader.read_event().ok()? {
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e) => {
                let attribute = e.try_get_attribute("fmiVersion").ok()??;
                return Some(attribute.value.into_owned());
            }
            quick_xml::events::Event::Eof => return None,
            _ => {}
        }
    }
}

/// Unpacks a zip archive, refusing entries that would land outside `into`.
fn unpack(archive: &Path, into: &Path) -> Result<(), String> {
    let file = std::fs::File::open(archive).map_err(|e| format!("cannot open: {e}"))?;
    let mut zip =
        zip::ZipArchive::new(file).map_err(|e| format!("not a valid FMU (zip) archive: {e}"))?;
    for i in 0..zip.len() {
        let mut entry = zip
            .by_index(i)
            .map_err(|e| format!("corrupt archive entry {i}: {e}"))?;
        let Some(relative) = entry.enclosed_name() else {
            return Err(format!("archive entry {i} points outside the archive"));
        };
        let target = into.join(&relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(|e| format!("cannot unpack: {e}"))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("cannot unpack: {e}"))?;
        }
        let mut bytes = Vec::new();
        entry
            .read_to_end(&mut bytes)
            .map_err(|e| format!("corrupt archive entry '{}': {e}", relative.display()))?;
        std::fs::write(&target, bytes).map_err(|e| format!("cannot unpack: {e}"))?;
    }
    Ok(())
}
