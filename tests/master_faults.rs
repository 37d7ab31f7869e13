//! Faults the master must survive: missing and corrupt `.fmu` files, descriptions that are not
//! FMI 2.0 Co-Simulation, a GUID mismatch, missing or broken binaries, an FMU that fails
//! mid-run, and bad scenario files. Each must give one clear error that names the file and the
//! reason, a non-zero exit code where the CLI is used, no panic, and, where a run had started,
//! the results up to the fault.
//!
//! The broken archives are built in temporary directories from `target/fmu/*.fmu`
//! (`cargo run --release -- package` writes them).

mod common;

use active_suspension::scenario::Scenario;
use active_suspension::system::run_scenario;
use common::{packaged, plant_variant, plant_with_description};
use fmi2_import::{Fmu, ImportError};
use rand::{RngCore, SeedableRng};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const PLANT: &str = "QuarterCarPlant";
const CONTROLLER: &str = "FuzzySmcController";

/// `Fmu::load` must fail; returns the error, after checking its message names the file and is
/// one non-empty line.
fn load_error(path: &Path) -> ImportError {
    let error = match Fmu::load(path) {
        Ok(fmu) => panic!("{} loaded, but it is broken: {fmu:?}", path.display()),
        Err(e) => e,
    };
    let message = error.to_string();
    assert!(
        message.contains(&path.display().to_string()),
        "the message does not name {}: {message}",
        path.display()
    );
    assert!(
        !message.contains('\n') && message.len() > path.display().to_string().len() + 10,
        "not one clear line: {message:?}"
    );
    error
}

fn tempdir() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("master-faults-")
        .tempdir()
        .expect("temp dir")
}

fn suspension(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(args)
        .current_dir(cwd)
        .env_remove("SUSPENSION_ECHO_FMU_LOG")
        .output()
        .expect("run the suspension binary")
}

/// Exit code 1 (a code at all: not killed by a signal), no panic, and stderr exactly one
/// `error: ...` line, which is returned.
fn one_error(out: &Output) -> String {
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(
        out.status.code(),
        Some(1),
        "expected exit code 1; stderr:\n{stderr}"
    );
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "panic:\n{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one error line, got:\n{stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    lines[0].to_string()
}

fn assert_contains(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "expected '{part}' in the message: {message}"
        );
    }
}

/// A 1 s curb scenario; `extra` goes at the top level, `fmus` is the `[fmus]` table body.
fn write_scenario(dir: &Path, name: &str, extra: &str, road: &str, fmus: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    let text = format!("duration = 1.0\n{extra}\n[road]\n{road}\n[fmus]\n{fmus}\n");
    std::fs::write(&path, text).expect("write scenario");
    path
}

fn fmus_table(plant: &Path) -> String {
    format!(
        "plant = {:?}\ncontroller = {:?}\n",
        plant.display().to_string(),
        packaged(CONTROLLER).display().to_string()
    )
}

// ---------------------------------------------------------------------------------------------
// 1. a missing .fmu
// ---------------------------------------------------------------------------------------------

#[test]
fn missing_fmu_through_the_cli() {
    let dir = tempdir();
    let controller = packaged(CONTROLLER).display().to_string();
    let scenario = write_scenario(
        dir.path(),
        "missing",
        "",
        "kind = \"curb\"\nheight = 0.05",
        &format!("plant = \"missing.fmu\"\ncontroller = {controller:?}"),
    );
    let out = suspension(
        &["run", &scenario.display().to_string(), "--out", "out"],
        dir.path(),
    );
    let error = one_error(&out);
    assert_contains(&error, &["missing.fmu", "cannot open", "No such file"]);
    assert!(
        !dir.path().join("out/missing/active.csv").exists(),
        "no run started, yet results were written"
    );
    println!("missing .fmu (CLI): {error}");
}

#[test]
fn missing_fmu_through_the_library() {
    let dir = tempdir();
    let path = dir.path().join("missing.fmu");
    let error = load_error(&path);
    assert!(matches!(error, ImportError::Archive { .. }), "{error:?}");
    assert_contains(&error.to_string(), &["cannot open", "No such file"]);
    println!("missing .fmu (library): {error}");
}

// ---------------------------------------------------------------------------------------------
// 2. corrupt archives
// ---------------------------------------------------------------------------------------------

#[test]
fn corrupt_archives_are_refused_with_the_reason() {
    let dir = tempdir();
    let original = std::fs::read(packaged(PLANT)).expect("read the plant FMU");

    let mut random = vec![0u8; 64 * 1024];
    rand_chacha::ChaCha8Rng::seed_from_u64(7).fill_bytes(&mut random);
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("random.fmu", random, "not a valid FMU (zip) archive"),
        ("empty.fmu", Vec::new(), "not a valid FMU (zip) archive"),
        (
            "truncated.fmu",
            original[..original.len() / 2].to_vec(),
            "not a valid FMU (zip) archive",
        ),
    ];
    for (name, bytes, reason) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).expect("write");
        let error = load_error(&path);
        assert!(matches!(error, ImportError::Archive { .. }), "{error:?}");
        assert_contains(&error.to_string(), &[reason]);
        println!("{name}: {error}");
    }

    // a zip whose central directory is intact but whose binary's data is damaged
    let damaged = dir.path().join("damaged-entry.fmu");
    let mut bytes = original.clone();
    {
        let mut zip =
            zip::ZipArchive::new(std::io::Cursor::new(&original)).expect("the FMU is a zip");
        let binary = zip
            .by_name(&format!("binaries/linux64/{PLANT}.so"))
            .expect("the plant's binary");
        let middle =
            (binary.data_start().expect("data start") + binary.compressed_size() / 2) as usize;
        for b in &mut bytes[middle..middle + 64] {
            *b ^= 0x5a;
        }
    }
    std::fs::write(&damaged, bytes).expect("write");
    let error = load_error(&damaged);
    assert!(matches!(error, ImportError::Archive { .. }), "{error:?}");
    assert_contains(
        &error.to_string(),
        &[
            "corrupt archive entry",
            &format!("binaries/linux64/{PLANT}.so"),
        ],
    );
    println!("damaged-entry.fmu: {error}");
}

#[test]
fn a_zip_without_a_model_description_is_refused() {
    let dir = tempdir();
    let path = plant_variant(dir.path(), "no-description.fmu", |e| {
        e.retain(|(n, _)| n != "modelDescription.xml")
    });
    let error = load_error(&path);
    assert!(
        matches!(error, ImportError::Description { .. }),
        "{error:?}"
    );
    assert_contains(&error.to_string(), &["modelDescription.xml"]);
    println!("no modelDescription.xml: {error}");
}

#[test]
fn a_model_description_that_is_not_xml_is_refused() {
    let dir = tempdir();
    for (name, text) in [
        ("not-xml.fmu", "this is { not XML at all"),
        ("empty-xml.fmu", ""),
        (
            "cut-xml.fmu",
            "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"X\"",
        ),
    ] {
        let path = plant_with_description(dir.path(), name, |_| text.to_string());
        let error = load_error(&path);
        assert!(
            matches!(error, ImportError::Description { .. }),
            "{error:?}"
        );
        assert_contains(&error.to_string(), &["modelDescription.xml"]);
        println!("{name}: {error}");
    }
    // A large file that is not XML: the parse error quotes the text, so the message is clipped
    // (it was the whole 11 kB file on one line).
    let json: Vec<String> = (0..200)
        .map(|i| format!("\"k{i}\": \"{}\"", "v".repeat(50)))
        .collect();
    let json = format!("{{{}}}", json.join(", "));
    let path = plant_with_description(dir.path(), "json.fmu", |_| json.clone());
    let error = load_error(&path);
    let message = error.to_string();
    assert_contains(&message, &["modelDescription.xml is not valid FMI 2.0 XML"]);
    assert!(
        message.len() < 400,
        "{} characters: {message}",
        message.len()
    );
    println!("json.fmu ({} bytes): {error}", json.len());
}

// ---------------------------------------------------------------------------------------------
// 3. not FMI 2.0 Co-Simulation
// ---------------------------------------------------------------------------------------------

#[test]
fn fmi_3_is_refused_by_its_version() {
    let dir = tempdir();
    // our description with the version attribute changed
    let path = plant_with_description(dir.path(), "fmi3-attribute.fmu", |xml| {
        assert!(xml.contains("fmiVersion=\"2.0\""));
        xml.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"", 1)
    });
    let error = load_error(&path);
    assert!(
        matches!(error, ImportError::Description { .. }),
        "{error:?}"
    );
    assert_contains(&error.to_string(), &["fmiVersion is '3.0'", "FMI 2.0"]);
    println!("fmiVersion=\"3.0\": {error}");

    // a real FMI 3.0 description: no guid, Float64 variables
    let fmi3 = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BouncingBall"
    instantiationToken="{1AE5E10D-9521-4DE3-80B9-D0EAAA7D5AF1}">
  <CoSimulation modelIdentifier="QuarterCarPlant" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Float64 name="h" valueReference="1" causality="output" variability="continuous" start="1"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="1"/>
  </ModelStructure>
</fmiModelDescription>
"#;
    let path = plant_with_description(dir.path(), "fmi3.fmu", |_| fmi3.to_string());
    let error = load_error(&path);
    assert!(
        matches!(error, ImportError::Description { .. }),
        "{error:?}"
    );
    assert_contains(&error.to_string(), &["fmiVersion is '3.0'", "FMI 2.0"]);
    println!("FMI 3.0 description: {error}");
}

#[test]
fn model_exchange_only_is_refused() {
    let dir = tempdir();
    let path = plant_with_description(dir.path(), "model-exchange.fmu", |xml| {
        let start = xml.find("<CoSimulation").expect("a CoSimulation element");
        let end = start + xml[start..].find("/>").expect("an empty element") + 2;
        format!(
            "{}<ModelExchange modelIdentifier=\"{PLANT}\"/>{}",
            &xml[..start],
            &xml[end..]
        )
    });
    let error = load_error(&path);
    assert!(
        matches!(error, ImportError::Description { .. }),
        "{error:?}"
    );
    assert_contains(
        &error.to_string(),
        &["no CoSimulation element", "Model Exchange"],
    );
    println!("Model Exchange only: {error}");
}

// ---------------------------------------------------------------------------------------------
// 4. GUID mismatch
// ---------------------------------------------------------------------------------------------

const WRONG_GUID: &str = "{00000000-0000-4000-8000-000000000000}";

fn plant_with_wrong_guid(dir: &Path) -> PathBuf {
    plant_with_description(dir, "wrong-guid.fmu", |xml| {
        let start = xml.find("guid=\"").expect("a guid attribute") + "guid=\"".len();
        let end = start + xml[start..].find('"').expect("end of the guid");
        assert_ne!(&xml[start..end], WRONG_GUID);
        format!("{}{WRONG_GUID}{}", &xml[..start], &xml[end..])
    })
}

#[test]
fn guid_mismatch_fails_instantiation_with_the_fmus_message() {
    let dir = tempdir();
    let path = plant_with_wrong_guid(dir.path());
    // the archive itself is fine
    let fmu = Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"));
    for logging_on in [false, true] {
        let error = match fmu.instantiate("plant", logging_on) {
            Ok(_) => panic!("a wrong GUID was accepted"),
            Err(e) => e,
        };
        match &error {
            ImportError::Call {
                function, messages, ..
            } => {
                assert_eq!(*function, "fmi2Instantiate");
                assert!(
                    messages.iter().any(|m| m.contains(WRONG_GUID)),
                    "the FMU's message is not carried: {messages:?}"
                );
            }
            other => panic!("expected a Call error, got {other:?}"),
        }
        assert_contains(
            &error.to_string(),
            &[
                "plant",
                "fmi2Instantiate",
                "GUID",
                WRONG_GUID,
                "does not match",
            ],
        );
        println!("GUID mismatch (loggingOn {logging_on}): {error}");
    }
}

#[test]
fn guid_mismatch_through_the_cli() {
    let dir = tempdir();
    let plant = plant_with_wrong_guid(dir.path());
    let scenario = write_scenario(
        dir.path(),
        "guid",
        "passive_baseline = false",
        "kind = \"curb\"\nheight = 0.05",
        &fmus_table(&plant),
    );
    let out = suspension(
        &[
            "run",
            &scenario.display().to_string(),
            "--out",
            "out",
            "--no-plot",
        ],
        dir.path(),
    );
    let error = one_error(&out);
    assert_contains(
        &error,
        &[
            &scenario.display().to_string(),
            "fmi2Instantiate returned Error",
            WRONG_GUID,
            "does not match",
        ],
    );
    println!("GUID mismatch (CLI): {error}");
}

// ---------------------------------------------------------------------------------------------
// 5. binaries
// ---------------------------------------------------------------------------------------------

#[test]
fn an_fmu_without_a_binary_for_this_platform_is_refused() {
    let dir = tempdir();
    let path = plant_variant(dir.path(), "no-binary.fmu", |e| {
        e.retain(|(n, _)| !n.starts_with("binaries/"))
    });
    let error = load_error(&path);
    assert!(matches!(error, ImportError::Binary { .. }), "{error:?}");
    assert_contains(
        &error.to_string(),
        &[&format!(
            "cannot load the binary binaries/linux64/{PLANT}.so: the FMU has no binary for linux64"
        )],
    );
    println!("no binary: {error}");

    // a binary under another platform's folder only
    let path = plant_variant(dir.path(), "win64-only.fmu", |e| {
        for (n, _) in e.iter_mut() {
            if n.starts_with("binaries/") {
                *n = format!("binaries/win64/{PLANT}.dll");
            }
        }
    });
    let error = load_error(&path);
    assert_contains(&error.to_string(), &["the FMU has no binary for linux64"]);
    println!("win64 binary only: {error}");
}

#[test]
fn a_binary_that_is_not_a_shared_library_is_refused() {
    let dir = tempdir();
    let path = plant_variant(dir.path(), "garbage-binary.fmu", |e| {
        for (n, bytes) in e.iter_mut() {
            if n.starts_with("binaries/") {
                *bytes = b"#!/bin/sh\necho this is not a shared library\n".to_vec();
            }
        }
    });
    let error = load_error(&path);
    assert!(matches!(error, ImportError::Binary { .. }), "{error:?}");
    // the system's reason, not only libloading's "dlopen failed"; the binary named as it is
    // in the archive (the unpacked copy is gone)
    assert_contains(
        &error.to_string(),
        &[
            &format!("cannot load the binary binaries/linux64/{PLANT}.so: dlopen failed: "),
            "file too short",
        ],
    );
    println!("garbage binary: {error}");
}

/// Every function the importer resolves, as the FMI 2.0 headers name them.
const FMI2_FUNCTIONS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[test]
fn a_binary_missing_an_fmi2_function_is_refused_by_name() {
    let dir = tempdir();
    // A shared library with every entry point but fmi2DoStep, as stubs: they are resolved,
    // never called.
    let source = dir.path().join("stub.c");
    let mut c = String::from("/* FMI 2.0 entry points as stubs, fmi2DoStep left out */\n");
    for name in FMI2_FUNCTIONS.iter().filter(|n| **n != "fmi2DoStep") {
        c.push_str(&format!("int {name}(void) {{ return 3; }}\n"));
    }
    std::fs::write(&source, c).expect("write stub.c");
    let library = dir.path().join(format!("{PLANT}.so"));
    let compiler = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let built = Command::new(&compiler)
        .args(["-shared", "-fPIC", "-o"])
        .arg(&library)
        .arg(&source)
        .output();
    match built {
        Ok(out) if out.status.success() => {}
        Ok(out) => panic!(
            "{compiler} could not build the stub library:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => {
            println!("skipped: no C compiler ({compiler}: {e})");
            return;
        }
    }
    let stub = std::fs::read(&library).expect("read the stub library");
    let path = plant_variant(dir.path(), "missing-symbol.fmu", |e| {
        for (n, bytes) in e.iter_mut() {
            if n.starts_with("binaries/") {
                *bytes = stub.clone();
            }
        }
    });
    let error = load_error(&path);
    assert!(matches!(error, ImportError::Binary { .. }), "{error:?}");
    assert_contains(
        &error.to_string(),
        &[
            "cannot load the binary",
            "missing FMI function fmi2DoStep: dlsym failed: ",
            "undefined symbol: fmi2DoStep",
        ],
    );
    println!("missing fmi2DoStep: {error}");
}

// ---------------------------------------------------------------------------------------------
// 6. an FMU failing mid-run
// ---------------------------------------------------------------------------------------------

/// A road no car can take: a curb of 1e300 m at t = 0.5 s. The tyre force overflows, the
/// plant's integrator cannot advance past t = 0.5 s, and fmi2DoStep answers Discard.
const WALL: &str = "kind = \"curb\"\nheight = 1e300\nstart = 0.5";

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    (header, rows)
}

#[test]
fn an_fmu_failing_mid_run_stops_the_run_and_keeps_the_results() {
    let dir = tempdir();
    let scenario = write_scenario(
        dir.path(),
        "wall",
        "passive_baseline = false",
        WALL,
        &fmus_table(&packaged(PLANT)),
    );
    let out = suspension(
        &["run", &scenario.display().to_string(), "--out", "out"],
        dir.path(),
    );
    let error = one_error(&out);
    assert_contains(
        &error,
        &[
            &scenario.display().to_string(),
            "active run stopped at t = 0.5 s",
            "plant: fmi2DoStep returned Discard: ",
        ],
    );
    assert!(!error.contains("plant: plant:"), "{error}");
    let results = dir.path().join("out/wall");
    // the FMU's own message, as its log has it, is carried in the error
    let log = std::fs::read_to_string(results.join("active.log")).expect("active.log");
    let discard = "t = 0.5 s plant [Discard/logStatusDiscard]: ";
    let fmu_message = log
        .lines()
        .find_map(|l| l.strip_prefix(discard))
        .unwrap_or_else(|| panic!("no Discard message in the log:\n{log}"));
    assert!(fmu_message.len() > 20, "{fmu_message}");
    assert!(error.ends_with(fmu_message), "{error}");
    let (header, rows) = read_csv(&results.join("active.csv"));
    assert_eq!(header[0], "time");
    assert_eq!(rows.len(), 501, "rows t = 0 .. 0.5 s at 1 ms");
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[500][0], 0.5);
    assert!(
        rows[499][1] == 0.0 && rows[500][1] == 1e300,
        "the road column"
    );
    for name in ["measures.json", "figure.png"] {
        assert!(results.join(name).is_file(), "{name} not written");
    }
    assert!(!results.join("passive.csv").exists());
    println!("mid-run Discard (CLI): {error}");
    println!("  kept {} rows, t = 0 .. {} s", rows.len(), rows[500][0]);
}

#[test]
fn an_fmu_failing_mid_run_through_the_library() {
    let dir = tempdir();
    for (active, jacobi) in [(true, false), (true, true), (false, false)] {
        let scenario_path = write_scenario(
            dir.path(),
            "wall",
            if jacobi { "algorithm = \"jacobi\"" } else { "" },
            WALL,
            &fmus_table(&packaged(PLANT)),
        );
        let scenario = Scenario::load(&scenario_path).unwrap_or_else(|e| panic!("{e}"));
        let failure = match run_scenario(&scenario, active) {
            Ok(r) => panic!("the run went through: {} rows", r.rows.len()),
            Err(f) => f,
        };
        assert_eq!(failure.time, 0.5);
        // a typed error: the component and the refused call, with the FMU's own message
        match &*failure.error {
            cosim::EngineError::Call { component, source } => {
                assert_eq!(component, "plant");
                assert!(
                    source.detail.starts_with("fmi2DoStep returned Discard: "),
                    "{source}"
                );
            }
            other => panic!("not a refused call: {other:?}"),
        }
        assert!(
            failure
                .error
                .to_string()
                .starts_with("plant: fmi2DoStep returned Discard: "),
            "{}",
            failure.error
        );
        assert_eq!(failure.results.rows.len(), 501);
        assert_eq!(
            failure
                .results
                .column("time")
                .and_then(|t| t.last().copied()),
            Some(0.5)
        );
        let body = failure
            .results
            .column("plant:body.position")
            .expect("body position recorded");
        assert!(body.iter().all(|x| x.is_finite()));
        assert!(failure
            .results
            .log
            .iter()
            .any(|l| l.status == cosim::Severity::Discard));
        println!("mid-run Discard (active {active}, jacobi {jacobi}): {failure}");
    }
}

// ---------------------------------------------------------------------------------------------
// 7. scenario files
// ---------------------------------------------------------------------------------------------

const CURB: &str = "[road]\nkind = \"curb\"\nheight = 0.05\n";

#[test]
fn bad_scenario_files_name_the_file_and_the_key() {
    let dir = tempdir();
    let curb = |top: &str| format!("duration = 1.0\n{top}\n{CURB}");
    let cases: Vec<(&str, String, &[&str])> = vec![
        // unknown keys
        (
            "top-level-key",
            curb("durration = 2.0"),
            &["unknown field `durration`"],
        ),
        (
            "road-key",
            "duration = 1.0\n[road]\nkind = \"curb\"\nhieght = 0.05\n".into(),
            &["unknown field `hieght`, expected `height` or `start`"],
        ),
        (
            "fmus-key",
            format!("{}[fmus]\nplnt = \"x.fmu\"\n", curb("")),
            &["unknown field `plnt`"],
        ),
        (
            "parameters-table",
            format!("{}[parameters.plnt]\nsprung_mass = 400.0\n", curb("")),
            &["unknown field `plnt`"],
        ),
        (
            "connection-key",
            format!(
                "{}[[connection]]\nfrom = \"controller:valve.current\"\ntoo = \"plant:valve.current\"\n",
                curb("")
            ),
            &["unknown field `too`, expected `from` or `to`"],
        ),
        (
            "missing-duration",
            CURB.into(),
            &["missing field `duration`"],
        ),
        ("wrong-type", curb("step = \"fast\""), &["step = \"fast\"", "invalid type: string \"fast\", expected f64"]),
        (
            "road-kind",
            "duration = 1.0\n[road]\nkind = \"speed-bump\"\n".into(),
            &["unknown variant `speed-bump`, expected one of `paper-bump`"],
        ),
        ("algorithm", curb("algorithm = \"newton\""), &["unknown variant `newton`, expected one of `sampled`, `jacobi`, `gauss-seidel`"]),
        // values out of range
        (
            "negative-duration",
            format!("duration = -1.0\n{CURB}"),
            &["duration = -1: expected a positive number of seconds"],
        ),
        (
            "nan-duration",
            format!("duration = nan\n{CURB}"),
            &["duration = NaN"],
        ),
        ("zero-step", curb("step = 0.0"), &["step = 0: expected a positive"]),
        (
            "step-longer-than-duration",
            curb("step = 2.0"),
            &["step = 2 is longer than duration = 1"],
        ),
        (
            "too-many-steps",
            format!("duration = 1e9\nstep = 1e-3\n{CURB}"),
            &["duration / step", "at most 1e8"],
        ),
        (
            "iso-class",
            "duration = 1.0\n[road]\nkind = \"iso8608\"\nclass = \"Z\"\nspeed = 10.0\n".into(),
            &["road.class = 'Z'", "A, B, C, D, E, F, G, H"],
        ),
        (
            "iso-harmonics",
            "duration = 1.0\n[road]\nkind = \"iso8608\"\nclass = \"C\"\nspeed = 10.0\nharmonics = 0\n"
                .into(),
            &["road.harmonics = 0"],
        ),
        (
            "negative-speed",
            "duration = 1.0\n[road]\nkind = \"smooth-bump\"\nheight = 0.05\nlength = 1.0\nspeed = -5.0\n"
                .into(),
            &["road.speed = -5: expected a positive number"],
        ),
        (
            "zero-length",
            "duration = 1.0\n[road]\nkind = \"pothole\"\ndepth = 0.05\nlength = 0.0\nspeed = 5.0\n"
                .into(),
            &["road.length = 0"],
        ),
        (
            "sweep-frequency",
            "duration = 1.0\n[road]\nkind = \"sine-sweep\"\namplitude = 0.01\nf_start = 0.5\nf_end = -2.0\nduration = 5.0\n"
                .into(),
            &["road.f_end = -2"],
        ),
        (
            "connection-form",
            format!(
                "{}[[connection]]\nfrom = \"valve.current\"\nto = \"plant:valve.current\"\n",
                curb("")
            ),
            &["connection[0].from = \"valve.current\"", "component:variable"],
        ),
        (
            // the master would overwrite it in the active run (and 1.5 is no Boolean)
            "actuator-enabled",
            format!("{}[parameters.plant]\nactuator_enabled = false\n", curb("")),
            &["parameters.plant.actuator_enabled: the master sets it", "active = false"],
        ),
        (
            "actuator-enabled-real",
            format!("{}[parameters.plant]\nactuator_enabled = 1.5\n", curb("")),
            &["parameters.plant.actuator_enabled: the master sets it"],
        ),
    ];
    let count = cases.len();
    for (name, text, expected) in cases {
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, &text).expect("write scenario");
        let message = match Scenario::load(&path) {
            Ok(s) => panic!("{name}: accepted: {s:?}"),
            Err(active_suspension::Error::Scenario(m)) => m,
            Err(other) => panic!("{name}: not the scenario's fault: {other:?}"),
        };
        let mut parts = vec![path.display().to_string()];
        parts.extend(expected.iter().map(|s| s.to_string()));
        for part in &parts {
            assert!(
                message.contains(part.as_str()),
                "{name}: expected '{part}' in: {message}"
            );
        }
        println!("{name}: {}", message.lines().next().unwrap_or_default());
    }
    println!("{count} bad scenario files refused");

    let missing = dir.path().join("no-such-scenario.toml");
    let error = Scenario::load(&missing).expect_err("a missing file loaded");
    assert!(
        matches!(error, active_suspension::Error::Scenario(_)),
        "{error:?}"
    );
    let message = error.to_string();
    assert_contains(
        &message,
        &[
            &missing.display().to_string(),
            "cannot read",
            "No such file",
        ],
    );
    println!("missing scenario: {message}");
}

#[test]
fn bad_parameters_name_the_key_when_the_run_is_set_up() {
    let dir = tempdir();
    let fmus = fmus_table(&packaged(PLANT));
    let cases: [(&str, &str, &[&str]); 7] = [
        (
            "[parameters.plant]\nsprung_mas = 400.0",
            "sprung_mas",
            &[
                "parameters.plant.sprung_mas",
                "has no variable 'sprung_mas'",
            ],
        ),
        (
            "[parameters.plant]\nintegrator_tolerance = 1.0",
            "tolerance",
            &[
                "parameters.plant.integrator_tolerance",
                "fmi2SetReal returned Error",
            ],
        ),
        (
            "[parameters.plant]\nsprung_mass = -443.0",
            "negative-mass",
            &["parameters.plant.sprung_mass", "fmi2SetReal returned Error"],
        ),
        (
            "[parameters.controller]\npreset = 7",
            "preset",
            &[
                "parameters.controller.preset",
                "fmi2SetInteger returned Error",
            ],
        ),
        (
            "[parameters.controller]\npreset = \"sporty\"",
            "preset-item",
            &[
                "parameters.controller.preset = \"sporty\"",
                "is an Enumeration of",
                "'sporty' is none of them",
            ],
        ),
        (
            "[parameters.plant]\ntyre_lift_off = 1",
            "boolean-type",
            &[
                "parameters.plant.tyre_lift_off = 1",
                "'tyre_lift_off' is a Boolean (true or false)",
            ],
        ),
        (
            "[parameters.controller]\npreset = 1.5",
            "preset-type",
            &[
                "parameters.controller.preset = 1.5",
                "'preset' is an Enumeration (an item's value or name)",
            ],
        ),
    ];
    for (table, name, expected) in cases {
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(
            &path,
            format!("duration = 1.0\n{CURB}\n[fmus]\n{fmus}\n{table}\n"),
        )
        .expect("write scenario");
        let scenario = Scenario::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let failure = match run_scenario(&scenario, true) {
            Ok(_) => panic!("{name}: the run went through"),
            Err(f) => f,
        };
        assert!(failure.results.rows.is_empty(), "{name}: rows recorded");
        let message = failure.error.to_string();
        assert_contains(&message, expected);
        assert!(!message.contains('\n'), "{message}");
        println!("{name}: {message}");
    }
}

/// `suspension run curb | head -1`: the reader goes away before the table is printed. The
/// command must neither panic nor lose its files: it writes them all and exits 0.
#[test]
fn a_closed_stdout_pipe_ends_the_printing_not_the_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut child = Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(["run", "curb", "--out", "out"])
        .current_dir(dir.path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawns");
    // close the read end at once: every write to stdout meets a broken pipe
    drop(child.stdout.take());
    let output = child.wait_with_output().expect("waits");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for file in ["active.csv", "passive.csv", "measures.json", "figure.png"] {
        assert!(
            dir.path().join("out").join("curb").join(file).is_file(),
            "{file} was not written"
        );
    }
}
