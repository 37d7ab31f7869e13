//! The FMUs this binary carries. build.rs builds their libraries; they are embedded here with
//! their modelDescriptions, and [`write_fmus`] zips each into `<dir>/<modelIdentifier>.fmu`
//! with a documentation page, and writes the SSP beside them. Nothing here needs the source
//! tree or cargo.

use crate::error::Error;
use std::path::{Path, PathBuf};

/// One FMU carried by this binary.
pub struct EmbeddedFmu {
    pub model_identifier: &'static str,
    pub model_description: &'static str,
    pub library: &'static [u8],
}

pub const FMUS: &[EmbeddedFmu] = &[
    EmbeddedFmu {
        model_identifier: "QuarterCarPlant",
        model_description: include_str!("../modelDescription/QuarterCarPlant.xml"),
        library: include_bytes!(env!("FMU_LIBRARY_QuarterCarPlant")),
    },
    EmbeddedFmu {
        model_identifier: "FuzzySmcController",
        model_description: include_str!("../modelDescription/FuzzySmcController.xml"),
        library: include_bytes!(env!("FMU_LIBRARY_FuzzySmcController")),
    },
    EmbeddedFmu {
        model_identifier: "SuspensionMeasures",
        model_description: include_str!("../modelDescription/SuspensionMeasures.xml"),
        library: include_bytes!(env!("FMU_LIBRARY_SuspensionMeasures")),
    },
];

/// `<dir>/<model_identifier>.fmu`
pub fn fmu_file(dir: &Path, model_identifier: &str) -> PathBuf {
    dir.join(format!("{model_identifier}.fmu"))
}

/// Writes the three FMUs and the SSP of the coupled system into `dir`; what cannot be written
/// is an [`Error::Output`].
pub fn write_fmus(dir: &Path) -> Result<Vec<PathBuf>, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Output(format!("{}: {e}", dir.display())))?;
    let mut written = FMUS
        .iter()
        .map(|fmu| package_one(fmu, dir))
        .collect::<Result<Vec<_>, _>>()?;
    written.push(write_system(dir)?);
    Ok(written)
}

/// The coupled system's name, and its file beside the FMUs.
pub const SYSTEM_NAME: &str = "ActiveSuspension";

/// The component names of our FMUs in every run and in the system.
pub const PLANT: &str = "plant";
pub const CONTROLLER: &str = "controller";

/// The members of our system: (component name, model identifier).
pub const MEMBERS: &[(&str, &str)] = &[
    (PLANT, "QuarterCarPlant"),
    (CONTROLLER, "FuzzySmcController"),
    ("measures", "SuspensionMeasures"),
];

/// The component whose outputs are the system's outputs.
pub const MEASURES: &str = "measures";

/// `<dir>/ActiveSuspension.ssp`
pub fn ssp_file(dir: &Path) -> PathBuf {
    dir.join(format!("{SYSTEM_NAME}.ssp"))
}

/// The system beside the default FMUs ([`default_fmu_dir`]).
pub fn ssp_path() -> Result<PathBuf, Error> {
    Ok(ssp_file(&default_fmu_dir()?))
}

/// Writes our system into `dir` from the FMUs there: plant, controller and measures connected
/// by matching names, the road elevation the system input, the measures its outputs.
pub fn write_system(dir: &Path) -> Result<PathBuf, Error> {
    let members: Vec<(String, PathBuf)> = MEMBERS
        .iter()
        .map(|(name, id)| (name.to_string(), fmu_file(dir, id)))
        .collect();
    let out = ssp_file(dir);
    ssp::write(
        &out,
        &ssp::SystemSpec {
            name: SYSTEM_NAME,
            description: "Hydraulic active quarter-car suspension: plant, fuzzy sliding-mode controller and running measures (docs/model.md); the road elevation is the system input",
            members: &members,
            exposed: Some(MEASURES),
            stop_time: 10.0,
        },
    )
    .map_err(Error::output)?;
    Ok(out)
}

/// FNV-1a 64 of everything embedded, in hex, computed by build.rs: names the cache folder of
/// this build's FMUs.
const FINGERPRINT: &str = env!("FMU_FINGERPRINT");

/// Where a run finds our FMUs when its scenario names none: `$SUSPENSION_FMU_DIR` when set,
/// else a folder of the user's cache (`$XDG_CACHE_HOME` or `~/.cache`, else the temporary
/// folder) named after this build, written once.
pub fn default_fmu_dir() -> Result<PathBuf, Error> {
    if let Some(dir) = std::env::var_os("SUSPENSION_FMU_DIR") {
        let dir = PathBuf::from(dir);
        if FMUS
            .iter()
            .any(|f| !fmu_file(&dir, f.model_identifier).is_file())
        {
            write_fmus(&dir)?;
        }
        return Ok(dir);
    }
    let cache = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir);
    let dir = cache
        .join("active-suspension")
        .join(format!("{}-{FINGERPRINT}", env!("CARGO_PKG_VERSION")));
    if dir.join(".complete").is_file() {
        return Ok(dir);
    }
    // Written beside and renamed into place, so that processes starting together (parallel
    // tests, sweeps) never see half an FMU.
    let parent = dir.parent().unwrap_or(&cache).to_path_buf();
    let unwritable =
        |dir: &Path, e: std::io::Error| Error::Output(format!("{}: {e}", dir.display()));
    std::fs::create_dir_all(&parent).map_err(|e| unwritable(&parent, e))?;
    let staging = tempfile::Builder::new()
        .prefix(".writing-")
        .tempdir_in(&parent)
        .map_err(|e| unwritable(&parent, e))?;
    write_fmus(staging.path())?;
    std::fs::write(staging.path().join(".complete"), b"")
        .map_err(|e| unwritable(staging.path(), e))?;
    let staged = staging.keep();
    if std::fs::rename(&staged, &dir).is_err() {
        // another process got there first; its copy is the same
        let _ = std::fs::remove_dir_all(&staged);
        if !dir.join(".complete").is_file() {
            return Err(Error::Output(format!(
                "{}: could not write the FMUs there",
                dir.display()
            )));
        }
    }
    Ok(dir)
}

/// The path of one of our FMUs in [`default_fmu_dir`].
pub fn fmu_path(model_identifier: &str) -> Result<PathBuf, Error> {
    Ok(fmu_file(&default_fmu_dir()?, model_identifier))
}

fn package_one(fmu: &EmbeddedFmu, dir: &Path) -> Result<PathBuf, Error> {
    let description = fmi2_description::ModelDescription::parse(fmu.model_description)
        .map_err(|e| Error::Fmu(format!("{}: {e}", fmu.model_identifier)))?;
    let out = fmu_file(dir, fmu.model_identifier);
    ssp::write_zip(
        &out,
        &[
            (
                "modelDescription.xml".to_string(),
                fmu.model_description.as_bytes().to_vec(),
            ),
            (
                format!(
                    "binaries/{}/{}{}",
                    fmi2_import::platform_folder(),
                    fmu.model_identifier,
                    std::env::consts::DLL_SUFFIX
                ),
                fmu.library.to_vec(),
            ),
            (
                "documentation/index.html".to_string(),
                documentation(&description).into_bytes(),
            ),
        ],
    )
    .map_err(Error::output)?;
    Ok(out)
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The FMU's documentation/index.html: what it is, how its statuses are meant, its
/// enumerations (the controller's presets with their numbers), its log categories and every
/// variable, all from the description.
fn documentation(md: &fmi2_description::ModelDescription) -> String {
    let mut rows = String::new();
    for v in md.variables() {
        let unit = v
            .real
            .as_ref()
            .and_then(|r| r.unit.clone())
            .unwrap_or_default();
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{:?}</td><td>{:?}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(&v.name),
            v.causality,
            v.variability,
            escape(&v.start_as_text().unwrap_or_default()),
            escape(&unit),
            escape(v.description.as_deref().unwrap_or(""))
        ));
    }
    let mut enumerations = String::new();
    for t in md
        .type_definitions
        .iter()
        .flat_map(|d| &d.simple_types)
        .filter(|t| t.enumeration.is_some())
    {
        enumerations.push_str(&format!(
            "<h3><code>{}</code></h3>\n<p>{}</p>\n<table><tr><th>value</th><th>name</th><th>meaning</th></tr>\n",
            escape(&t.name),
            escape(t.description.as_deref().unwrap_or(""))
        ));
        for item in t.enumeration.iter().flat_map(|e| &e.items) {
            enumerations.push_str(&format!(
                "<tr><td>{}</td><td><code>{}</code></td><td>{}</td></tr>\n",
                item.value,
                escape(&item.name),
                escape(item.description.as_deref().unwrap_or(""))
            ));
        }
        enumerations.push_str("</table>\n");
    }
    if !enumerations.is_empty() {
        enumerations = format!("<h2>Enumerations</h2>\n{enumerations}");
    }
    let categories: String = md
        .log_categories
        .iter()
        .flat_map(|c| &c.categories)
        .map(|c| {
            format!(
                "<tr><td><code>{}</code></td><td>{}</td></tr>\n",
                escape(&c.name),
                escape(c.description.as_deref().unwrap_or(""))
            )
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{name}</title>\
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}td,th{{border-bottom:1px solid #ccc;padding:2px 8px;text-align:left}}</style></head><body>\n\
<h1>{name}</h1>\n<p>{description}</p>\n<p>FMI 2.0 Co-Simulation, GUID <code>{guid}</code>. The equations, parameters and their sources are in \
<code>docs/model.md</code> of the active-suspension project; its README and docs/ describe the integrator, the tests and the measured accuracy.</p>\n\
<h2>Statuses</h2>\n<p>In normal operation every function returns <code>fmi2OK</code>. Reaching an operating limit (the events listed under \
<code>logEvents</code> below) is normal operation: it is logged once on entry and once on release with status OK, and the step \
returns <code>fmi2OK</code>, so masters that stop at any other status (OMSimulator, fmusim) run on. <code>fmi2Warning</code> \
is kept for results to distrust (listed under <code>logStatusWarning</code>). <code>fmi2Discard</code> from <code>fmi2DoStep</code> \
means the step could not be completed and the state is that before the step; <code>fmi2Error</code> means a call was refused \
(a bad argument or a call out of sequence), with a message through the logger, and nothing changed.</p>\n\
{enumerations}<h2>Log categories</h2>\n<table><tr><th>category</th><th>what it carries</th></tr>\n{categories}</table>\n\
<h2>Variables</h2>\n<table><tr><th>name</th><th>causality</th><th>variability</th><th>start</th><th>unit</th><th>description</th></tr>\n{rows}</table>\n</body></html>\n",
        name = escape(&md.model_name),
        description = escape(md.description.as_deref().unwrap_or("")),
        guid = escape(&md.guid),
    )
}
