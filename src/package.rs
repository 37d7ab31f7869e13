//! Builds the FMU crates and zips each into `target/fmu/<modelIdentifier>.fmu` with its
//! modelDescription.xml, its binary and a documentation page.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One FMU of this workspace.
pub struct FmuCrate {
    pub model_identifier: &'static str,
    pub package: &'static str,
    pub library: &'static str,
}

pub const FMUS: &[FmuCrate] = &[
    FmuCrate {
        model_identifier: "QuarterCarPlant",
        package: "fmu-plant",
        library: "fmu_plant",
    },
    FmuCrate {
        model_identifier: "FuzzySmcController",
        package: "fmu-controller",
        library: "fmu_controller",
    },
    FmuCrate {
        model_identifier: "SuspensionMeasures",
        package: "fmu-measures",
        library: "fmu_measures",
    },
];

pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// Where `package` puts the FMU called `model_identifier`.
pub fn fmu_path(model_identifier: &str) -> PathBuf {
    target_dir()
        .join("fmu")
        .join(format!("{model_identifier}.fmu"))
}

fn newest_modification(dir: &Path) -> Option<std::time::SystemTime> {
    let mut newest = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let path = entry.path();
        let time = if path.is_dir() {
            newest_modification(&path)
        } else {
            entry.metadata().and_then(|m| m.modified()).ok()
        };
        newest = newest.max(time);
    }
    newest
}

/// True when an `.fmu` is missing or older than any source it is built from (the FMU crates,
/// the FMI layer, the modelDescriptions). Outside the source tree it is never stale.
pub fn needs_packaging() -> bool {
    let root = workspace_root();
    let sources = [
        "fmu-plant",
        "fmu-controller",
        "fmu-measures",
        "fmi2-export",
        "fmi2-description",
        "modelDescription",
    ];
    let newest_source = sources
        .iter()
        .filter_map(|d| newest_modification(&root.join(d)))
        .max();
    let outputs = FMUS
        .iter()
        .map(|fmu| fmu_path(fmu.model_identifier))
        .chain([crate::ssp::ssp_path()]);
    outputs.into_iter().any(|path| {
        let built = std::fs::metadata(path).and_then(|m| m.modified());
        match (built, newest_source) {
            (Err(_), _) => true,
            (Ok(built), Some(source)) => source > built,
            (Ok(_), None) => false,
        }
    })
}

/// Builds the shared libraries in release mode and writes every `.fmu` and the system's
/// `.ssp` beside them; returns their paths.
pub fn package_all() -> Result<Vec<PathBuf>, String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut build = Command::new(cargo);
    build
        .current_dir(workspace_root())
        .args(["build", "--release", "--locked"]);
    for fmu in FMUS {
        build.args(["-p", fmu.package]);
    }
    let status = build
        .status()
        .map_err(|e| format!("cannot run cargo to build the FMU libraries: {e}"))?;
    if !status.success() {
        return Err(format!("building the FMU libraries failed ({status})"));
    }
    let mut written = FMUS
        .iter()
        .map(package_one)
        .collect::<Result<Vec<_>, _>>()?;
    written.push(crate::ssp::write_ours()?);
    Ok(written)
}

fn package_one(fmu: &FmuCrate) -> Result<PathBuf, String> {
    let root = workspace_root();
    let xml_path = root
        .join("modelDescription")
        .join(format!("{}.xml", fmu.model_identifier));
    let xml =
        std::fs::read_to_string(&xml_path).map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let description = fmi2_description::ModelDescription::parse(&xml)
        .map_err(|e| format!("{}: {e}", xml_path.display()))?;
    let library = target_dir().join("release").join(format!(
        "{}{}{}",
        std::env::consts::DLL_PREFIX,
        fmu.library,
        std::env::consts::DLL_SUFFIX
    ));
    let binary = std::fs::read(&library).map_err(|e| format!("{}: {e}", library.display()))?;
    let out = fmu_path(fmu.model_identifier);
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_zip(
        &out,
        &[
            ("modelDescription.xml".to_string(), xml.into_bytes()),
            (
                format!(
                    "binaries/{}/{}{}",
                    crate::import::platform_folder(),
                    fmu.model_identifier,
                    std::env::consts::DLL_SUFFIX
                ),
                binary,
            ),
            (
                "documentation/index.html".to_string(),
                documentation(&description).into_bytes(),
            ),
        ],
    )?;
    Ok(out)
}

pub(crate) fn write_zip(path: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    zip.finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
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
