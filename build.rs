//! Gives the `suspension` binary what it carries: the three FMU libraries and the bundled
//! scenario files. The libraries are built here, in release, by a cargo of their own in a
//! target directory of their own (so it never waits on this build's lock); their paths reach
//! src/package.rs, which embeds them with `include_bytes!`. An installed binary therefore
//! needs neither the source tree nor cargo to write or run its FMUs.

use std::path::{Path, PathBuf};
use std::process::Command;

/// (package, library file stem, model identifier)
const FMUS: [(&str, &str, &str); 3] = [
    ("fmu-plant", "fmu_plant", "QuarterCarPlant"),
    ("fmu-controller", "fmu_controller", "FuzzySmcController"),
    ("fmu-measures", "fmu_measures", "SuspensionMeasures"),
];

/// Everything the FMU libraries are built from.
const SOURCES: [&str; 8] = [
    "fmu-plant",
    "fmu-controller",
    "fmu-measures",
    "fmi2-export",
    "fmi2-description",
    "fmi2-sys",
    "modelDescription",
    "Cargo.lock",
];

fn fail(message: String) -> ! {
    eprintln!("error: {message}");
    std::process::exit(1);
}

fn env_path(name: &str) -> PathBuf {
    std::env::var_os(name)
        .map(PathBuf::from)
        .unwrap_or_else(|| fail(format!("cargo did not set {name}")))
}

/// `<target>/fmu-libraries`, beside the profiles, so that the debug and release builds of this
/// crate share one build of the libraries.
fn library_target_dir(out_dir: &Path) -> PathBuf {
    // OUT_DIR is <target>/<profile>/build/<package>-<hash>/out
    out_dir
        .ancestors()
        .nth(4)
        .map(|target| target.join("fmu-libraries"))
        .unwrap_or_else(|| out_dir.join("fmu-libraries"))
}

fn build_libraries(root: &Path, target_dir: &Path) {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut build = Command::new(cargo);
    build
        .current_dir(root)
        .args(["build", "--release", "--locked", "--manifest-path"])
        .arg(root.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(target_dir);
    for (package, _, _) in FMUS {
        build.args(["-p", package]);
    }
    // A clippy run of this crate must not lint (or wrap) the libraries' build.
    for var in [
        "RUSTC_WORKSPACE_WRAPPER",
        "CLIPPY_ARGS",
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET_DIR",
    ] {
        build.env_remove(var);
    }
    let status = build
        .status()
        .unwrap_or_else(|e| fail(format!("cannot run cargo to build the FMU libraries: {e}")));
    if !status.success() {
        fail(format!("building the FMU libraries failed ({status})"));
    }
}

fn bundled_scenarios(root: &Path, out_dir: &Path) {
    let dir = root.join("scenarios");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut names: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| fail(format!("{}: {e}", dir.display())))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter_map(|p| {
            let name = p.file_stem()?.to_string_lossy().into_owned();
            Some((name, p))
        })
        .collect();
    names.sort();
    let mut code = String::from(
        "/// The scenario files of scenarios/, by name.\npub const BUNDLED: &[(&str, &str)] = &[\n",
    );
    for (name, path) in &names {
        println!("cargo:rerun-if-changed={}", path.display());
        code.push_str(&format!(
            "    ({name:?}, include_str!({:?})),\n",
            path.display().to_string()
        ));
    }
    code.push_str("];\n");
    let file = out_dir.join("bundled_scenarios.rs");
    std::fs::write(&file, code).unwrap_or_else(|e| fail(format!("{}: {e}", file.display())));
}

fn main() {
    let root = env_path("CARGO_MANIFEST_DIR");
    let out_dir = env_path("OUT_DIR");
    for source in SOURCES {
        println!("cargo:rerun-if-changed={}", root.join(source).display());
    }
    let target_dir = library_target_dir(&out_dir);
    build_libraries(&root, &target_dir);
    // FNV-1a 64 of every FMU's modelDescription.xml and library, in order: it names the cache
    // folder of this build's FMUs, and hashing the embedded bytes at every run's start cost
    // 5 ms, half of loading and instantiating
    let mut fingerprint: u64 = 0xcbf2_9ce4_8422_2325;
    for (_, library, model_identifier) in FMUS {
        let path = target_dir.join("release").join(format!(
            "{}{library}{}",
            std::env::consts::DLL_PREFIX,
            std::env::consts::DLL_SUFFIX
        ));
        if !path.is_file() {
            fail(format!("{} was not built", path.display()));
        }
        let description = root
            .join("modelDescription")
            .join(format!("{model_identifier}.xml"));
        for file in [&description, &path] {
            let bytes =
                std::fs::read(file).unwrap_or_else(|e| fail(format!("{}: {e}", file.display())));
            fingerprint = bytes.iter().fold(fingerprint, |h, b| {
                (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3)
            });
        }
        println!(
            "cargo:rustc-env=FMU_LIBRARY_{model_identifier}={}",
            path.display()
        );
    }
    println!("cargo:rustc-env=FMU_FINGERPRINT={fingerprint:016x}");
    bundled_scenarios(&root, &out_dir);
}
