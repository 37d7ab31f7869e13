//! Loads QuarterCarPlant.fmu and FuzzySmcController.fmu with the crates.io `fmi` crate
//! (rust-fmi, an importer independent of ours), runs the active quarter car on the paper-bump
//! road for 1 s with a Gauss-Seidel loop at h = 1e-3, and compares every recorded signal with
//! what the project's own master (`suspension run`) writes for the same system: for each
//! column, max |difference| / max |master value| must be at most 1e-9.
//!
//! Paths: FMUs from QUARTER_CAR_FMU / FUZZY_SMC_FMU or <workspace>/target/fmu/; the master
//! from SUSPENSION_BIN or <workspace>/target/release/suspension. When a default is missing
//! it is built with `cargo run --release --locked -- package` in the workspace.
//!
//! Two tests, differing only in the step size handed to fmi2DoStep:
//! - `fixed_step`: h = 1e-3 at every step;
//! - `grid_step`: h_k = t_{k+1} - t_k with t_k = k h, the rule the project's master uses so that
//!   the communication points land exactly on k h. h_k differs from 1e-3 by an ulp at some k,
//!   which is all that separates the two runs (the grid one currently agrees bit for bit).

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::traits::{FmiImport, FmiInstance};

const STOP: f64 = 1.0;
const STEP: f64 = 1e-3;
const STEPS: u64 = 1000;
const TOLERANCE: f64 = 1e-9;

/// The plant outputs the controller reads, as inputs of the same names.
const MEASURED: [&str; 6] = [
    "body.position",
    "wheel.position",
    "body.velocity",
    "wheel.velocity",
    "actuator.pressure",
    "valve.position",
];

/// Recorded columns after `time` and `road.elevation`, as the master names them.
/// - the first five: the signals this check is about;
/// - then the three that `suspension run` computes its measures from (it exits non-zero when
///   they are not recorded);
/// - then the rest of the plant -> controller coupling signals.
const PROBES: [&str; 12] = [
    "plant:body.position",
    "plant:body.acceleration",
    "plant:actuator.pressure",
    "controller:valve.current",
    "controller:adaptation.estimate",
    "plant:suspension.deflection",
    "plant:tyre.deflection",
    "plant:actuator.force",
    "plant:wheel.position",
    "plant:body.velocity",
    "plant:wheel.velocity",
    "plant:valve.position",
];

#[derive(Clone, Copy, Debug)]
enum StepRule {
    /// fmi2DoStep(t_k, h)
    Fixed,
    /// fmi2DoStep(t_k, t_{k+1} - t_k)
    Grid,
}

/// Paper eq. 6 road, a0 = 0.02 m, b0 = 0.3.
fn road(t: f64) -> f64 {
    if (t > 0.2 && t < 0.75) || (t > 1.5 && t < 2.1) {
        0.02 * (1.0 - (0.3 * PI * t).sin())
    } else {
        0.0
    }
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Serialises the packaging of missing defaults between the tests of this file.
static PACKAGING: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The path in `var` if set, else `default`, built when missing.
fn artefact(var: &str, default: PathBuf) -> PathBuf {
    if let Some(p) = std::env::var_os(var) {
        let p = PathBuf::from(p);
        assert!(p.is_file(), "{var} = {}: no such file", p.display());
        return p;
    }
    let _guard = PACKAGING.lock().unwrap_or_else(|e| e.into_inner());
    if !default.is_file() {
        let root = workspace_root();
        eprintln!(
            "{} is missing: running `cargo run --release --locked -- package` in {}",
            default.display(),
            root.display()
        );
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let status = Command::new(cargo)
            .current_dir(&root)
            .args(["run", "--release", "--locked", "--", "package"])
            .status()
            .expect("cannot run cargo");
        assert!(status.success(), "packaging the FMUs failed: {status}");
        assert!(
            default.is_file(),
            "{} still missing after packaging",
            default.display()
        );
    }
    std::path::absolute(&default).unwrap()
}

/// Value reference of the Real variable `name` with `causality`, looked up in the FMU's
/// modelDescription as the `fmi` crate parsed it.
fn real_vr(import: &Fmi2Import, name: &str, causality: Causality) -> u32 {
    let md = import.model_description();
    let v = md
        .model_variable_by_name(name)
        .unwrap_or_else(|e| panic!("{}: {e}", md.model_name));
    assert!(
        matches!(v.elem, ScalarVariableElement::Real(_)),
        "{}: {name} is not a Real",
        md.model_name
    );
    assert_eq!(
        v.causality, causality,
        "{}: causality of {name}",
        md.model_name
    );
    v.value_reference
}

fn get(inst: &mut InstanceCS, vrs: &[u32]) -> Vec<f64> {
    let mut values = vec![0.0; vrs.len()];
    Common::get_real(inst, vrs, &mut values)
        .unwrap_or_else(|e| panic!("{}: fmi2GetReal({vrs:?}): {e}", inst.name()));
    values
}

fn set(inst: &mut InstanceCS, vrs: &[u32], values: &[f64]) {
    Common::set_real(inst, vrs, values)
        .unwrap_or_else(|e| panic!("{}: fmi2SetReal({vrs:?}): {e}", inst.name()));
}

fn initialise(inst: &mut InstanceCS) {
    let name = inst.name().to_owned();
    Common::setup_experiment(inst, None, 0.0, Some(STOP))
        .unwrap_or_else(|e| panic!("{name}: fmi2SetupExperiment: {e}"));
    Common::enter_initialization_mode(inst)
        .unwrap_or_else(|e| panic!("{name}: fmi2EnterInitializationMode: {e}"));
    Common::exit_initialization_mode(inst)
        .unwrap_or_else(|e| panic!("{name}: fmi2ExitInitializationMode: {e}"));
}

/// The co-simulation through the `fmi` crate; rows in the column order
/// time, road.elevation, PROBES.
fn run_with_fmi_crate(plant_fmu: &Path, controller_fmu: &Path, rule: StepRule) -> Vec<Vec<f64>> {
    let plant_import: Fmi2Import = fmi::import::from_path(plant_fmu)
        .unwrap_or_else(|e| panic!("{}: {e}", plant_fmu.display()));
    let controller_import: Fmi2Import = fmi::import::from_path(controller_fmu)
        .unwrap_or_else(|e| panic!("{}: {e}", controller_fmu.display()));
    for (import, path) in [
        (&plant_import, plant_fmu),
        (&controller_import, controller_fmu),
    ] {
        let md = import.model_description();
        assert_eq!(md.fmi_version, "2.0", "{}", path.display());
        assert!(
            md.co_simulation.is_some(),
            "{}: no CoSimulation",
            path.display()
        );
    }

    let p_road = real_vr(&plant_import, "road.elevation", Causality::Input);
    let p_current = real_vr(&plant_import, "valve.current", Causality::Input);
    let p_measured: Vec<u32> = MEASURED
        .iter()
        .map(|n| real_vr(&plant_import, n, Causality::Output))
        .collect();
    let c_measured: Vec<u32> = MEASURED
        .iter()
        .map(|n| real_vr(&controller_import, n, Causality::Input))
        .collect();
    let c_current = real_vr(&controller_import, "valve.current", Causality::Output);
    // (is it the plant's, value reference) of each probe, in PROBES order
    let probes: Vec<(bool, u32)> = PROBES
        .iter()
        .map(|probe| match probe.split_once(':').unwrap() {
            ("plant", n) => (true, real_vr(&plant_import, n, Causality::Output)),
            ("controller", n) => (false, real_vr(&controller_import, n, Causality::Output)),
            (c, _) => panic!("{probe}: unknown component {c}"),
        })
        .collect();

    // visible = false, loggingOn = true (the project's master also instantiates with logging on)
    let mut plant = plant_import
        .instantiate_cs("plant", false, true)
        .expect("plant: fmi2Instantiate");
    let mut controller = controller_import
        .instantiate_cs("controller", false, true)
        .expect("controller: fmi2Instantiate");
    initialise(&mut plant);
    initialise(&mut controller);

    let mut rows = Vec::with_capacity(STEPS as usize + 1);
    for k in 0..=STEPS {
        let t = k as f64 * STEP;
        let r = road(t);
        set(&mut plant, &[p_road], &[r]);
        let measured = get(&mut plant, &p_measured);
        set(&mut controller, &c_measured, &measured);
        let u = get(&mut controller, &[c_current]);
        set(&mut plant, &[p_current], &u);

        let mut row = vec![t, r];
        for &(of_plant, vr) in &probes {
            let inst = if of_plant {
                &mut plant
            } else {
                &mut controller
            };
            row.push(get(inst, &[vr])[0]);
        }
        rows.push(row);

        if k < STEPS {
            let h = match rule {
                StepRule::Fixed => STEP,
                StepRule::Grid => (k + 1) as f64 * STEP - t,
            };
            controller
                .do_step(t, h, true)
                .unwrap_or_else(|e| panic!("controller: fmi2DoStep({t}, {h}): {e}"));
            plant
                .do_step(t, h, true)
                .unwrap_or_else(|e| panic!("plant: fmi2DoStep({t}, {h}): {e}"));
        }
    }
    Common::terminate(&mut controller).expect("controller: fmi2Terminate");
    Common::terminate(&mut plant).expect("plant: fmi2Terminate");
    rows
}

/// `suspension run` on the same system; returns (header, rows) of active.csv.
fn run_master(bin: &Path, plant_fmu: &Path, controller_fmu: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let dir = tempfile::Builder::new()
        .prefix("fmi-crate-check")
        .tempdir()
        .expect("temporary directory");
    let scenario = dir.path().join("fmi-crate-check.toml");
    let record: Vec<String> = PROBES.iter().map(|p| format!("{p:?}")).collect();
    // [fmus] points the master at the very files the fmi crate loads (and keeps it from
    // repackaging the workspace's FMUs when their sources are newer).
    let toml = format!(
        "duration = {STOP:?}\nstep = {STEP:?}\nalgorithm = \"sampled\"\n\
         passive_baseline = false\nrecord = [{}]\n\n[road]\nkind = \"paper-bump\"\n\n\
         [fmus]\nplant = {:?}\ncontroller = {:?}\n",
        record.join(", "),
        plant_fmu.display().to_string(),
        controller_fmu.display().to_string(),
    );
    std::fs::write(&scenario, &toml).expect("write scenario");
    let out = dir.path().join("out");
    let output = Command::new(bin)
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .arg("--no-plot")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", bin.display()));
    assert!(
        output.status.success(),
        "{} run failed ({}), scenario:\n{toml}\nstdout:\n{}\nstderr:\n{}",
        bin.display(),
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    let csv_path = out.join("fmi-crate-check").join("active.csv");
    let text = std::fs::read_to_string(&csv_path)
        .unwrap_or_else(|e| panic!("{}: {e}", csv_path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("empty active.csv")
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .filter(|l| !l.is_empty())
        .map(|l| {
            l.split(',')
                .map(|c| {
                    c.parse::<f64>()
                        .unwrap_or_else(|e| panic!("active.csv: {c:?}: {e}"))
                })
                .collect()
        })
        .collect();
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(
            row.len(),
            header.len(),
            "active.csv row {i}: cells vs header"
        );
    }
    (header, rows)
}

fn check(rule: StepRule) {
    let root = workspace_root();
    let plant_fmu = artefact(
        "QUARTER_CAR_FMU",
        root.join("target/fmu/QuarterCarPlant.fmu"),
    );
    let controller_fmu = artefact(
        "FUZZY_SMC_FMU",
        root.join("target/fmu/FuzzySmcController.fmu"),
    );
    let bin = artefact("SUSPENSION_BIN", root.join("target/release/suspension"));

    let started = Instant::now();
    let ours = run_with_fmi_crate(&plant_fmu, &controller_fmu, rule);
    let fmi_time = started.elapsed();
    let started = Instant::now();
    let (header, master) = run_master(&bin, &plant_fmu, &controller_fmu);
    let master_time = started.elapsed();

    let mut report = format!(
        "step rule {rule:?}\nplant FMU:      {}\ncontroller FMU: {}\nmaster:         {}\n\
         fmi crate run {:.3} s, master run {:.3} s\n",
        plant_fmu.display(),
        controller_fmu.display(),
        bin.display(),
        fmi_time.as_secs_f64(),
        master_time.as_secs_f64()
    );
    let expected: Vec<&str> = ["time", "road.elevation"]
        .into_iter()
        .chain(PROBES)
        .collect();
    let columns: BTreeMap<&str, usize> = header
        .iter()
        .enumerate()
        .map(|(i, h)| (h.as_str(), i))
        .collect();
    for name in &expected {
        assert!(
            columns.contains_key(name),
            "active.csv has no column {name}: {header:?}"
        );
    }
    assert_eq!(
        master.len(),
        ours.len(),
        "rows: master {}, fmi crate {}",
        master.len(),
        ours.len()
    );
    report += &format!("rows: {} (t = 0 .. {STOP} s)\n", ours.len());
    report += &format!(
        "{:<32} {:>13} {:>13} {:>13} {:>10}\n",
        "column", "max |master|", "max |diff|", "relative", "1st diff"
    );

    let mut failures = Vec::new();
    for (j, name) in expected.iter().enumerate() {
        let m = columns[name];
        let mut scale = 0.0f64;
        let mut worst = 0.0f64;
        let mut worst_row = 0;
        let mut first_diff = None;
        for (i, (a, b)) in master.iter().zip(&ours).enumerate() {
            let (a, b) = (a[m], b[j]);
            assert!(b.is_finite(), "{name} row {i}: the fmi crate run gave {b}");
            scale = scale.max(a.abs());
            if a != b && first_diff.is_none() {
                first_diff = Some(i);
            }
            let d = (a - b).abs();
            if d > worst || (d.is_nan() && !worst.is_nan()) {
                worst = d;
                worst_row = i;
            }
        }
        let relative = if scale > 0.0 { worst / scale } else { worst };
        let first = first_diff.map_or("-".to_string(), |i| format!("row {i}"));
        report +=
            &format!("{name:<32} {scale:>13.6e} {worst:>13.6e} {relative:>13.6e} {first:>10}\n");
        if relative.is_nan() || relative > TOLERANCE {
            failures.push(format!(
                "{name}: max |diff| / max |value| = {relative:e} > {TOLERANCE:e} \
                 (worst at row {worst_row}, t = {}: master {:?}, fmi crate {:?})",
                ours[worst_row][0], master[worst_row][m], ours[worst_row][j]
            ));
        }
    }
    // one print, so that the two tests' tables do not interleave
    println!("{report}");
    assert!(
        failures.is_empty(),
        "the fmi crate run and the master differ:\n{}",
        failures.join("\n")
    );
}

/// fmi2DoStep(t_k, 1e-3) at every step.
#[test]
fn fixed_step_matches_the_projects_master() {
    check(StepRule::Fixed);
}

/// fmi2DoStep(t_k, t_{k+1} - t_k), the master's own step rule.
#[test]
fn grid_step_matches_the_projects_master() {
    check(StepRule::Grid);
}
