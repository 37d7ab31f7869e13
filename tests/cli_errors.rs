//! Bad input on the command line: every case is refused with exit code 1 and exactly one
//! `error: ...` line on stderr naming the thing and the rule, before any output is written
//! (the output folder or file never appears). The table in docs/testing.md lists these cases.

use active_suspension::package::fmu_path;
use std::path::{Path, PathBuf};
use std::process::Command;

fn packaged(model: &str) -> String {
    let path = fmu_path(model).expect("our FMUs are written");
    assert!(path.is_file(), "{} is missing", path.display());
    path.display().to_string()
}

/// Runs the command in `dir`; asserts exit 1, no panic, one error line containing every part,
/// and that `dir/out` (where every case would write) was not made. Returns the line.
fn refused(dir: &Path, args: &[&str], parts: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("runs the suspension binary");
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let what = args.join(" ");
    assert_eq!(
        output.status.code(),
        Some(1),
        "{what}: exit code; stderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{what}: expected one line, got:\n{stderr}");
    let line = lines[0];
    assert!(line.starts_with("error: "), "{what}: {line}");
    for part in parts {
        assert!(line.contains(part), "{what}: expected '{part}' in: {line}");
    }
    assert!(
        !dir.join("out").exists(),
        "{what}: wrote {} before refusing",
        dir.join("out").display()
    );
    assert!(
        output.stdout.is_empty(),
        "{what}: printed before refusing: {}",
        String::from_utf8_lossy(&output.stdout)
    );
    line.to_string()
}

fn scenario_file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("writes the scenario");
    path
}

#[test]
fn run_refuses_bad_arguments_before_any_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let out = ["--out", "out"];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["run", "curb", "--set", "plant:sprung_mass=heavy"],
            vec![
                "--set plant:sprung_mass=heavy",
                "'sprung_mass' is a Real",
                "'heavy' is not one",
            ],
        ),
        (
            vec!["run", "curb", "--set", "controller:preset=sporty"],
            vec!["'preset' is an Enumeration of", "'sporty' is none of them"],
        ),
        (
            vec!["run", "curb", "--set", "plant:tyre_lift_off=1.5"],
            vec!["'tyre_lift_off' is a Boolean"],
        ),
        (
            vec!["run", "curb", "--set", "plant:nope=1"],
            vec!["--set plant:nope=1", "has no variable 'nope'"],
        ),
        (
            vec!["run", "curb", "--set", "sprung_mass=400"],
            vec!["--set sprung_mass=400", "expected component:name=value"],
        ),
        (
            vec!["run", "curb", "--set", "wheel:mass=1"],
            vec!["no component 'wheel'"],
        ),
        (
            vec!["run", "curb", "--set", "plant:body.position=0.1"],
            vec!["'body.position' is Output", "cannot be given a value"],
        ),
        (
            vec!["run", "curb", "--set", "plant:actuator_enabled=false"],
            vec!["actuator_enabled: the master sets it", "active = false"],
        ),
        (
            vec!["run", "curb", "--set", "plant:sprung_mass=-400"],
            vec!["parameters.plant.sprung_mass", "fmi2SetReal returned Error"],
        ),
        (
            vec!["run", "curb", "--duration", "0"],
            vec!["duration = 0: expected a positive number of seconds"],
        ),
        (
            vec!["run", "curb", "--duration", "-1"],
            vec!["duration = -1"],
        ),
        (vec!["run", "curb", "--step", "0"], vec!["step = 0"]),
        (
            vec!["run", "curb", "--step", "2", "--duration", "1"],
            vec!["step = 2 is longer than duration = 1"],
        ),
        (
            vec!["run", "curb", "--algorithm", "newton"],
            vec![
                "invalid value 'newton' for '--algorithm",
                "sampled, jacobi, gauss-seidel",
            ],
        ),
        (
            vec!["run", "curb", "--order", "plant,controller"],
            vec!["only algorithm = \"gauss-seidel\" steps components in an order"],
        ),
        (
            vec![
                "run",
                "curb",
                "--algorithm",
                "gauss-seidel",
                "--order",
                "plant,wheel",
            ],
            vec!["order: no component 'wheel'"],
        ),
        (
            vec!["run", "curb", "--output-interval", "0.0015"],
            vec![
                "--output-interval 0.0015",
                "a whole multiple of the step (0.001 s)",
            ],
        ),
        (
            vec!["run", "no-such-scenario"],
            vec!["no scenario 'no-such-scenario'", "paper-bump"],
        ),
        (
            vec!["run"],
            vec!["required arguments were not provided", "<SCENARIO>"],
        ),
        (
            vec!["run", "curb", "--no-such-flag"],
            vec!["unexpected argument '--no-such-flag'"],
        ),
    ];
    for (args, parts) in &cases {
        let mut args = args.clone();
        args.extend(out);
        let line = refused(d, &args, parts);
        println!("{}: {line}", args.join(" "));
    }

    // parameters and recording checked when the runs are assembled, before any output
    let record = scenario_file(
        d,
        "record",
        "duration = 1.0\nrecord = [\"plant:nope\"]\n[road]\nkind = \"curb\"\nheight = 0.05\n",
    );
    let bad_parameter = scenario_file(
        d,
        "parameter",
        "duration = 1.0\n[road]\nkind = \"curb\"\nheight = 0.05\n[parameters.controller]\npreset = 2.5\n",
    );
    let string_parameter = scenario_file(
        d,
        "string",
        "duration = 1.0\n[road]\nkind = \"curb\"\nheight = 0.05\n[parameters.plant]\nsprung_mass = \"heavy\"\n",
    );
    for (path, parts) in [
        (
            &record,
            vec!["record[0] = \"plant:nope\"", "has no Output 'nope'"],
        ),
        (
            &bad_parameter,
            vec![
                "parameters.controller.preset = 2.5",
                "'preset' is an Enumeration",
            ],
        ),
        (
            &string_parameter,
            vec!["parameters.plant.sprung_mass = \"heavy\"", "is a Real"],
        ),
    ] {
        let file = path.display().to_string();
        let mut expected = vec![file.as_str()];
        expected.extend(parts);
        let line = refused(d, &["run", &file, "--out", "out"], &expected);
        println!("{file}: {line}");
    }

    // an output folder that is a file, found before the run
    std::fs::write(d.join("taken"), "a file").expect("writes");
    refused(
        d,
        &["run", "curb", "--out", "taken"],
        &["--out taken: is a file; expected a folder"],
    );
}

#[test]
fn simulate_refuses_bad_arguments_before_any_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let plant = packaged("QuarterCarPlant");
    let controller = packaged("FuzzySmcController");
    std::fs::create_dir(d.join("folder")).expect("mkdir");
    std::fs::write(d.join("wind.csv"), "time,wind\n0,1\n1,1\n").expect("writes");
    let csv = ["--output-file", "out/x.csv"];
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["simulate", &plant, "--start-values", "body.position", "0.1"],
            vec![
                "--start-values body.position 0.1",
                "is Output",
                "cannot be given a value",
            ],
        ),
        (
            vec![
                "simulate",
                &controller,
                "--start-values",
                "preset",
                "sporty",
            ],
            vec!["'preset' is an Enumeration of", "comfort (4)"],
        ),
        (
            vec!["simulate", &controller, "--start-values", "preset", "2.5"],
            vec!["--start-values preset 2.5", "'2.5' is none of them"],
        ),
        (
            vec![
                "simulate",
                &plant,
                "--start-values",
                "tyre_lift_off",
                "maybe",
            ],
            vec!["'tyre_lift_off' is a Boolean (true, false, 1 or 0)"],
        ),
        (
            vec!["simulate", &plant, "--start-values", "sprung_mass"],
            vec!["2 values required by '--start-values <NAME> <VALUE>...'"],
        ),
        (
            vec!["simulate", &plant, "--set", "sprung_mass"],
            vec!["--set sprung_mass: expected NAME=VALUE"],
        ),
        (
            vec!["simulate", &plant, "--stop-time", "0"],
            vec!["--stop-time 0: expected a time after the start (0 s)"],
        ),
        (
            vec!["simulate", &plant, "--step-size", "0"],
            vec!["--step-size 0: expected a positive number of seconds"],
        ),
        (
            vec![
                "simulate",
                &plant,
                "--step-size",
                "1e-3",
                "--output-interval",
                "0.0025",
            ],
            vec!["--output-interval 0.0025: expected a whole multiple of the step"],
        ),
        (
            vec!["simulate", &plant, "--output-variables", "body.positon"],
            vec![
                "--output-variables body.positon: not an output",
                "body.position",
            ],
        ),
        (
            vec!["simulate", &plant, "--input-file", "wind.csv"],
            vec![
                "wind.csv: column 'wind' is not a Real input of QuarterCarPlant",
                "road.elevation",
            ],
        ),
        (
            vec!["simulate", &plant, "--algorithm", "jacobi"],
            vec!["a single FMU has nothing to order"],
        ),
        (
            vec!["simulate", &plant, "--algorithm", "newton"],
            vec!["invalid value 'newton' for '--algorithm"],
        ),
        (vec!["simulate", "missing.fmu"], vec!["missing.fmu"]),
    ];
    for (args, parts) in &cases {
        let mut args = args.clone();
        args.extend(csv);
        let line = refused(d, &args, parts);
        println!("{}: {line}", args[2..].join(" "));
    }
    // the output file is a folder: refused before the run
    refused(
        d,
        &["simulate", &plant, "--output-file", "folder"],
        &["--output-file folder: is a folder; expected a file name"],
    );
}

#[test]
fn sweep_refuses_bad_grids_before_any_output() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    for (args, parts) in [
        (
            vec!["sweep", "--speeds", "0", "--out", "out"],
            vec!["--classes A --speeds 0", "road.speed = 0"],
        ),
        (
            vec!["sweep", "--speeds", "-10", "--out", "out"],
            vec!["--speeds -10"],
        ),
        (
            vec!["sweep", "--classes", "Z", "--out", "out"],
            vec!["road.class = 'Z'"],
        ),
        (
            vec!["sweep", "--thetas", "-1", "--out", "out"],
            vec!["--thetas -1", "hydraulic_scale"],
        ),
        (
            vec!["sweep", "--duration", "0", "--out", "out"],
            vec!["duration = 0"],
        ),
    ] {
        let line = refused(d, &args, &parts);
        println!("{}: {line}", args.join(" "));
    }
}

/// The library's assembly says whose fault a refusal is (the Python package's ScenarioError
/// and FmuError rest on it).
#[test]
fn assembly_errors_say_whose_fault_they_are() {
    use active_suspension::scenario::{load_named, ParameterValue};
    use active_suspension::system::{assemble, AssembleError};
    let mut scenario = load_named("curb").expect("bundled");
    scenario
        .parameters
        .plant
        .insert("sprung_mass".into(), ParameterValue::String("heavy".into()));
    match assemble(&scenario, true) {
        Err(AssembleError::Scenario(m)) => {
            assert!(m.contains("parameters.plant.sprung_mass"), "{m}")
        }
        Err(other) => panic!("a bad parameter is the scenario's fault: {other:?}"),
        Ok(_) => panic!("assembled"),
    }
    let mut scenario = load_named("curb").expect("bundled");
    scenario.record = vec!["plant:nope".into()];
    assert!(matches!(
        assemble(&scenario, false),
        Err(AssembleError::Scenario(_))
    ));
    let mut scenario = load_named("curb").expect("bundled");
    scenario.fmus.plant = Some("missing.fmu".into());
    match assemble(&scenario, false) {
        Err(AssembleError::Fmu(m)) => assert!(m.contains("missing.fmu"), "{m}"),
        Err(other) => panic!("a missing FMU is the FMU's fault: {other:?}"),
        Ok(_) => panic!("assembled"),
    }
}
