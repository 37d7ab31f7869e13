//! `suspension`: the command line of the active-suspension co-simulation.

use active_suspension::measures::Measures;
use active_suspension::report::{plot, write_text, Report};
use active_suspension::scenario::{self, Algorithm};
use active_suspension::system::run_scenario;
use clap::{Parser, Subcommand};
use cosim::{Component, External, Master, Probe, Results, Setup};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "suspension",
    version,
    about = "FMI 2.0 co-simulation of a hydraulic active quarter-car suspension"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario (a name in scenarios/ or a path) or an SSP 1.0 system (a path ending in
    /// .ssp): the active system and the passive plant on the same road; writes CSV, JSON and a
    /// PNG under <out>/<scenario>/ and prints the measures
    Run {
        scenario: String,
        /// With an .ssp: the scenario whose road, duration, step, algorithm and parameters
        /// the system runs with
        #[arg(long, default_value = "paper-bump")]
        with: String,
        /// Output folder
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Communication step [s], replacing the scenario's
        #[arg(long)]
        step: Option<f64>,
        /// gauss-seidel or jacobi, replacing the scenario's
        #[arg(long)]
        algorithm: Option<String>,
        /// Skip the figure
        #[arg(long)]
        no_plot: bool,
    },
    /// The paper's scenario: the same as `run paper-bump`
    PaperBump {
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Communication-step study: the measures of a scenario's active run at each step, and
    /// their change against the finest; writes <out>/<scenario>/step-study.csv
    StepStudy {
        scenario: String,
        /// Communication steps [s]
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "5e-3,2e-3,1e-3,5e-4,2e-4,1e-4,5e-5"
        )]
        steps: Vec<f64>,
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// The paper reproduction: paper-bump with the passive plant, the paper's controller
    /// design and the tuned one; writes <out>/figure.png and <out>/measures.md
    PaperReport {
        #[arg(long, default_value = "docs/paper-report")]
        out: PathBuf,
    },
    /// A grid of ISO 8608 roads x speeds x true hydraulic scales theta, run on all cores with
    /// a progress bar; writes <out>/sweep.csv (one row per run, active beside passive) and
    /// reports the speed-up over one core
    Sweep {
        /// base scenario (its duration, step, algorithm and parameters are kept)
        #[arg(long, default_value = "iso8608-class-c")]
        scenario: String,
        #[arg(long, value_delimiter = ',', default_value = "A,B,C,D,E")]
        classes: Vec<char>,
        /// [m/s]
        #[arg(long, value_delimiter = ',', default_value = "10,20,30")]
        speeds: Vec<f64>,
        #[arg(long, value_delimiter = ',', default_value = "0.5,1,2")]
        thetas: Vec<f64>,
        /// seconds per run, replacing the scenario's
        #[arg(long)]
        duration: Option<f64>,
        /// threads (0: all cores)
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// also run the grid on one thread and report the measured speed-up
        #[arg(long)]
        measure_speedup: bool,
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
    /// The controller presets side by side: every bundled scenario (that leaves the preset to
    /// the FMU) with the passive car, comfort and tuned, and the tyre's smallest load with
    /// lift-off and with the paper's linear tyre; writes <out>/presets.md
    Presets {
        #[arg(long, default_value = "out/presets")]
        out: PathBuf,
    },
    /// The limit-cycle experiment: a tiny road step on a flat road, tuned against comfort;
    /// prints the peak body displacement per second and writes <out>/limit-cycle.md
    LimitCycle {
        /// step height [m]
        #[arg(long, default_value_t = 1e-5)]
        height: f64,
        /// [s]
        #[arg(long, default_value_t = 10.0)]
        duration: f64,
        #[arg(long, default_value = "out/limit-cycle")]
        out: PathBuf,
    },
    /// List the scenarios in scenarios/
    List,
    /// Write the FMUs this binary carries, and the SSP of the coupled system, into a folder
    Package {
        #[arg(long, default_value = "target/fmu")]
        out: PathBuf,
    },
    /// Simulate one FMI 2.0 CS FMU alone, inputs from a CSV file (a `time` column and
    /// columns named like the FMU's inputs, interpolated linearly); writes every output
    Simulate {
        fmu: PathBuf,
        /// CSV of inputs
        #[arg(long)]
        input: Option<PathBuf>,
        #[arg(long, default_value_t = 1.0)]
        stop: f64,
        #[arg(long, default_value_t = 1e-3)]
        step: f64,
        /// Parameter settings, name=value (Real)
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Output CSV
        #[arg(long, default_value = "out/simulate.csv")]
        output: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run {
            scenario,
            with,
            out,
            step,
            algorithm,
            no_plot,
        } => run(&scenario, &with, &out, step, algorithm.as_deref(), !no_plot),
        Command::PaperBump { out } => run("paper-bump", "", &out, None, None, true),
        Command::StepStudy {
            scenario,
            steps,
            out,
        } => step_study(&scenario, &steps, &out),
        Command::PaperReport { out } => paper_report(&out),
        Command::Sweep {
            scenario,
            classes,
            speeds,
            thetas,
            duration,
            jobs,
            measure_speedup,
            out,
        } => sweep(
            &scenario,
            active_suspension::sweep::Grid {
                classes,
                speeds,
                thetas,
            },
            duration,
            jobs,
            measure_speedup,
            &out,
        ),
        Command::Presets { out } => presets(&out),
        Command::LimitCycle {
            height,
            duration,
            out,
        } => limit_cycle(height, duration, &out),
        Command::List => list(),
        Command::Package { out } => active_suspension::package::write_fmus(&out).map(|paths| {
            for p in paths {
                println!("{}", p.display());
            }
        }),
        Command::Simulate {
            fmu,
            input,
            stop,
            step,
            set,
            output,
        } => simulate(&fmu, input.as_deref(), stop, step, &set, &output),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn presets(out: &Path) -> Result<(), String> {
    use active_suspension::studies;
    let rows = studies::compare_presets()?;
    let table = format!(
        "{}\nGenerated by `suspension presets` (each scenario's duration and step, lift-off on unless stated).\n",
        studies::preset_table(&rows)
    );
    print!("{table}");
    let file = out.join("presets.md");
    write_text(&file, &table)?;
    println!("  written: {}", file.display());
    Ok(())
}

fn limit_cycle(height: f64, duration: f64, out: &Path) -> Result<(), String> {
    use active_suspension::studies;
    if !(height.is_finite() && height != 0.0) {
        return Err(format!(
            "--height {height}: expected a finite, non-zero step [m]"
        ));
    }
    if !(duration >= 1.0 && duration.is_finite()) {
        return Err(format!("--duration {duration}: expected at least 1 s"));
    }
    let runs = studies::limit_cycle(height, duration)?;
    let table = format!(
        "{}\nGenerated by `suspension limit-cycle --height {height} --duration {duration}`.\n",
        studies::limit_cycle_table(height, &runs)
    );
    print!("{table}");
    let file = out.join("limit-cycle.md");
    write_text(&file, &table)?;
    println!("  written: {}", file.display());
    Ok(())
}

fn list() -> Result<(), String> {
    for name in scenario::list() {
        match scenario::load_named(name) {
            Ok(s) => println!("{:<24} {}", s.name, s.description),
            Err(e) => println!("{name:<24} (invalid: {e})"),
        }
    }
    Ok(())
}

fn run(
    name: &str,
    ssp_scenario: &str,
    out: &Path,
    step: Option<f64>,
    algorithm: Option<&str>,
    with_plot: bool,
) -> Result<(), String> {
    let is_system = Path::new(name).extension().is_some_and(|e| e == "ssp");
    let path = PathBuf::from(name);
    let mut scenario = if is_system {
        let mut s = scenario::load_named(ssp_scenario)?;
        s.name = path
            .file_stem()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        s.fmus = scenario::FmuPaths {
            system: Some(path.clone()),
            ..Default::default()
        };
        s.connections.clear();
        s.record.clear();
        s
    } else {
        scenario::load_named(name)?
    };
    if let Some(step) = step {
        scenario.step = step;
    }
    if let Some(a) = algorithm {
        scenario.algorithm = match a {
            "gauss-seidel" => Algorithm::GaussSeidel,
            "jacobi" => Algorithm::Jacobi,
            other => {
                return Err(format!(
                    "--algorithm {other}: expected gauss-seidel or jacobi"
                ))
            }
        };
    }
    scenario.validate()?;
    active_suspension::system::check_fmus(&scenario)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let dir = out.join(&scenario.name);

    let mut failures = Vec::new();
    let mut finish = |label: &str, result: Result<Results, cosim::Failure>| {
        let results = match result {
            Ok(r) => r,
            Err(f) => {
                failures.push(format!("{}: {label} run {f}", path.display()));
                f.results
            }
        };
        if results.rows.is_empty() {
            return None;
        }
        let file = dir.join(format!("{label}.csv"));
        if let Err(e) = write_text(&file, &results.to_csv()) {
            failures.push(e);
        }
        let warnings = results
            .log
            .iter()
            .filter(|l| l.contains("[Warning"))
            .count();
        let log = dir.join(format!("{label}.log"));
        if let Err(e) = write_text(&log, &(results.log.join("\n") + "\n")) {
            failures.push(e);
        }
        if warnings > 0 {
            println!(
                "  {label}: {warnings} warnings from the FMUs, see {}",
                log.display()
            );
        }
        Some(results)
    };
    let active = if scenario.active {
        finish("active", run_scenario(&scenario, true))
    } else {
        None
    };
    let passive = if scenario.passive_baseline || !scenario.active {
        finish("passive", run_scenario(&scenario, false))
    } else {
        None
    };
    let measures = |r: &Option<Results>| -> Result<Option<Measures>, String> {
        // a run that stopped before its first step has nothing to measure
        r.as_ref()
            .filter(|r| r.rows.len() > 1)
            .map(Measures::of)
            .transpose()
    };
    let report = Report::new(&scenario, measures(&active)?, measures(&passive)?);
    print!("{}", report.table());
    if let Some(outputs) = active.as_ref().and_then(system_outputs) {
        print!("{outputs}");
    }
    let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
    write_text(&dir.join("measures.json"), &json)?;
    if with_plot && (active.is_some() || passive.is_some()) {
        let figure = dir.join("figure.png");
        plot(
            &figure,
            &format!("{}: passive and active", scenario.name),
            active.as_ref(),
            passive.as_ref(),
        )?;
        println!("  figure:  {}", figure.display());
    }
    println!("  results: {}", dir.display());
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("\n"))
    }
}

/// The final values of a run's system-level outputs (columns not named component:variable),
/// as an SSP system's measures component reports them.
fn system_outputs(results: &Results) -> Option<String> {
    let last = results.rows.last()?;
    let rows: Vec<String> = results
        .columns
        .iter()
        .zip(last)
        .filter(|(c, _)| *c != "time" && !c.contains(':'))
        .map(|(c, v)| format!("  {c:<32} {v:>14.6e}\n"))
        .collect();
    if rows.is_empty() {
        return None;
    }
    Some(format!(
        "system outputs at t = {} s:\n{}",
        last[0],
        rows.concat()
    ))
}

fn sweep(
    name: &str,
    grid: active_suspension::sweep::Grid,
    duration: Option<f64>,
    jobs: usize,
    measure_speedup: bool,
    out: &Path,
) -> Result<(), String> {
    use active_suspension::sweep;
    let mut base = scenario::load_named(name)?;
    if let Some(d) = duration {
        base.duration = d;
    }
    base.passive_baseline = false;
    base.record = vec![];
    for c in &grid.classes {
        active_suspension::road::RoadSpec::Iso8608 {
            class: *c,
            speed: 10.0,
            seed: 0,
            harmonics: 1,
            fade_in: 0.0,
        }
        .validate()?;
    }
    base.validate()?;
    // package once up front, not from every thread
    active_suspension::system::default_fmus()?;
    let runs = grid.classes.len() * grid.speeds.len() * (grid.thetas.len() + 1);
    let bar = indicatif::ProgressBar::new(runs as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} runs, {elapsed_precise} elapsed, eta {eta}",
        )
        .map_err(|e| e.to_string())?
        .progress_chars("=> "),
    );
    bar.set_message(format!("sweep of {}", base.name));
    let tick = || bar.inc(1);
    let outcome = sweep::run(&base, &grid, jobs, &tick)?;
    bar.finish();
    let file = out.join("sweep.csv");
    write_text(&file, &sweep::csv(&outcome.rows))?;
    let busy: f64 = outcome.rows.iter().map(|r| r.seconds).sum();
    let failed = outcome
        .rows
        .iter()
        .filter(|r| r.active.is_err() || r.passive.is_err())
        .count();
    println!(
        "{} points ({runs} runs of {} s) on {} threads: {:.2} s wall, {:.2} s of runs, parallel speed-up {:.2} (runs' time / wall); {failed} failed",
        outcome.rows.len(),
        base.duration,
        outcome.threads,
        outcome.wall_seconds,
        busy,
        busy / outcome.wall_seconds
    );
    println!(
        "{:>5} {:>8} {:>6} {:>10} {:>10} {:>7}",
        "class", "speed", "theta", "RMS act", "RMS pas", "ratio"
    );
    for r in &outcome.rows {
        if let (Ok(a), Ok(p)) = (&r.active, &r.passive) {
            println!(
                "{:>5} {:>8.1} {:>6.2} {:>10.4} {:>10.4} {:>7.3}",
                r.class,
                r.speed,
                r.theta,
                a.rms_body_acceleration,
                p.rms_body_acceleration,
                a.rms_body_acceleration / p.rms_body_acceleration
            );
        }
    }
    if measure_speedup {
        let serial = sweep::run(&base, &grid, 1, &|| {})?;
        println!(
            "one thread: {:.2} s wall; {} threads: {:.2} s wall; measured speed-up {:.2}",
            serial.wall_seconds,
            outcome.threads,
            outcome.wall_seconds,
            serial.wall_seconds / outcome.wall_seconds
        );
    }
    println!("  written: {}", file.display());
    Ok(())
}

fn paper_report(out: &Path) -> Result<(), String> {
    use active_suspension::report::{
        plot_series, Series, ACTIVE_COLOUR, PASSIVE_COLOUR, SECOND_COLOUR, THIRD_COLOUR,
    };
    use active_suspension::studies::{with_preset, PRESET_COMFORT, PRESET_PAPER, PRESET_TUNED};
    let base = scenario::load_named("paper-bump")?;
    let failed = |label: &str| {
        let label = label.to_string();
        move |f: cosim::Failure| format!("{label} run {f}")
    };
    let passive_run = run_scenario(&base, false).map_err(failed("passive"))?;
    let paper_run =
        run_scenario(&with_preset(&base, PRESET_PAPER), true).map_err(failed("paper"))?;
    let tuned_run =
        run_scenario(&with_preset(&base, PRESET_TUNED), true).map_err(failed("tuned"))?;
    let comfort_run =
        run_scenario(&with_preset(&base, PRESET_COMFORT), true).map_err(failed("comfort"))?;
    let m = [
        Measures::of(&passive_run)?,
        Measures::of(&paper_run)?,
        Measures::of(&tuned_run)?,
        Measures::of(&comfort_run)?,
    ];
    let rows: Vec<_> = m.iter().map(|m| m.rows()).collect();
    // four significant digits, whatever the magnitude
    let number = |v: Option<f64>| match v {
        Some(x) if x != 0.0 && (x.abs() < 0.01 || x.abs() >= 1e4) => format!("{x:.3e}"),
        Some(x) => format!("{x:.4}"),
        None => "-".into(),
    };
    let ratio = |a: Option<f64>, p: Option<f64>| match (a, p) {
        (Some(a), Some(p)) if p != 0.0 => format!("{:.3}", a / p),
        _ => "-".into(),
    };
    let mut table = String::from(
        "| measure | unit | passive | paper design | tuned design | comfort design (default) | paper / passive | tuned / passive | comfort / passive |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for (i, (label, unit, _)) in rows[0].iter().enumerate() {
        let (p, a, t, c) = (rows[0][i].2, rows[1][i].2, rows[2][i].2, rows[3][i].2);
        table.push_str(&format!(
            "| {} | {unit} | {} | {} | {} | {} | {} | {} | {} |\n",
            label.replace('|', "\\|"),
            number(p),
            number(a),
            number(t),
            number(c),
            ratio(a, p),
            ratio(t, p),
            ratio(c, p)
        ));
    }
    let cm = |m: &Measures| {
        format!(
            "{:+.2} to {:+.2} cm",
            100.0 * m.body_position_min,
            100.0 * m.body_position_max
        )
    };
    table.push_str(&format!(
        "\nBody displacement: the paper reports -2 to +7 cm; the printed model gives {} (passive), {} (the paper's design), {} (tuned), {} (comfort).\n",
        cm(&m[0]),
        cm(&m[1]),
        cm(&m[2]),
        cm(&m[3])
    ));
    table.push_str(&format!(
        "\nGenerated by `suspension paper-report` (paper-bump, {} s, communication step {} s, {:?}).\n",
        base.duration, base.step, base.algorithm
    ));
    write_text(&out.join("measures.md"), &table)?;
    plot_series(
        &out.join("figure.png"),
        "paper-bump: passive and the paper, tuned and comfort designs",
        &[
            Series {
                label: "passive",
                results: &passive_run,
                colour: PASSIVE_COLOUR,
            },
            Series {
                label: "paper design",
                results: &paper_run,
                colour: SECOND_COLOUR,
            },
            Series {
                label: "tuned design",
                results: &tuned_run,
                colour: THIRD_COLOUR,
            },
            Series {
                label: "comfort design",
                results: &comfort_run,
                colour: ACTIVE_COLOUR,
            },
        ],
    )?;
    print!("{table}");
    println!(
        "  written: {}, {}",
        out.join("measures.md").display(),
        out.join("figure.png").display()
    );
    Ok(())
}

fn step_study(name: &str, steps: &[f64], out: &Path) -> Result<(), String> {
    let base = scenario::load_named(name)?;
    let mut steps = steps.to_vec();
    steps.sort_by(|a, b| b.total_cmp(a));
    let mut rows: Vec<(f64, Measures, f64)> = Vec::new();
    for &step in &steps {
        let mut scenario = base.clone();
        scenario.step = step;
        scenario.validate()?;
        let started = std::time::Instant::now();
        let results = run_scenario(&scenario, scenario.active)
            .map_err(|f| format!("{name}: step {step} s: {f}"))?;
        let seconds = started.elapsed().as_secs_f64();
        rows.push((step, Measures::of(&results)?, seconds));
    }
    let Some((_, finest, _)) = rows.last().cloned() else {
        return Err("no steps given".into());
    };
    type Measure = fn(&Measures) -> f64;
    let keys: [(&str, Measure); 5] = [
        ("rms_acc", |m| m.rms_body_acceleration),
        ("wk_rms_acc", |m| m.wk_rms_body_acceleration),
        ("peak_acc", |m| m.peak_body_acceleration),
        ("peak_deflection", |m| m.peak_suspension_deflection),
        ("rms_tyre_deflection", |m| m.rms_tyre_deflection),
    ];
    let mut table = format!(
        "{} step study ({} s)\n  {:>9}",
        base.name, base.duration, "step [s]"
    );
    let mut csv = String::from("step");
    for (k, _) in &keys {
        table.push_str(&format!(" {k:>20}"));
        csv.push_str(&format!(",{k},{k}_change"));
    }
    table.push_str(&format!(" {:>8}\n", "wall [s]"));
    csv.push_str(",wall_seconds\n");
    for (step, m, seconds) in &rows {
        table.push_str(&format!("  {step:>9.1e}"));
        csv.push_str(&format!("{step:e}"));
        for (_, f) in &keys {
            let change = f(m) / f(&finest) - 1.0;
            table.push_str(&format!(" {:>10.5} ({:>+7.2}%)", f(m), 100.0 * change));
            csv.push_str(&format!(",{:?},{change:?}", f(m)));
        }
        table.push_str(&format!(" {seconds:>8.2}\n"));
        csv.push_str(&format!(",{seconds:.3}\n"));
    }
    print!("{table}");
    let file = out.join(&base.name).join("step-study.csv");
    write_text(&file, &csv)?;
    println!("  written: {}", file.display());
    Ok(())
}

/// Linear interpolation in a CSV of inputs, held constant beyond its ends.
fn interpolator(times: Vec<f64>, values: Vec<f64>) -> impl Fn(f64) -> f64 {
    move |t| {
        let i = times.partition_point(|&x| x <= t);
        if i == 0 {
            return values[0];
        }
        if i >= times.len() {
            return values[values.len() - 1];
        }
        let (t0, t1) = (times[i - 1], times[i]);
        let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
        values[i - 1] + w * (values[i] - values[i - 1])
    }
}

fn simulate(
    path: &Path,
    input: Option<&Path>,
    stop: f64,
    step: f64,
    set: &[String],
    output: &Path,
) -> Result<(), String> {
    use fmi2_description::{Causality, ValueKind};
    use fmi2_import::Fmu;
    let fmu = Fmu::load(path).map_err(|e| e.to_string())?;
    let mut slave = fmu.instantiate("fmu", true).map_err(|e| e.to_string())?;
    for assignment in set {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| format!("--set {assignment}: expected NAME=VALUE"))?;
        let value: f64 = value
            .parse()
            .map_err(|_| format!("--set {assignment}: '{value}' is not a number"))?;
        let (vr, _) = fmu.variable(name).map_err(|e| e.to_string())?;
        slave
            .set_real(&[vr], &[value])
            .map_err(|e| format!("--set {assignment}: {e}"))?;
    }
    let mut externals = Vec::new();
    if let Some(input) = input {
        let text =
            std::fs::read_to_string(input).map_err(|e| format!("{}: {e}", input.display()))?;
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let header: Vec<String> = lines
            .next()
            .ok_or_else(|| format!("{}: empty", input.display()))?
            .split(',')
            .map(|s| s.trim().trim_matches('"').to_string())
            .collect();
        if header.first().map(String::as_str) != Some("time") {
            return Err(format!(
                "{}: the first column must be 'time'",
                input.display()
            ));
        }
        let mut columns = vec![Vec::new(); header.len()];
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(format!(
                    "{}: line {} has {} cells, the header {}",
                    input.display(),
                    n + 2,
                    cells.len(),
                    header.len()
                ));
            }
            for (c, cell) in cells.iter().enumerate() {
                columns[c].push(cell.trim().parse::<f64>().map_err(|_| {
                    format!(
                        "{}: line {}: '{cell}' is not a number",
                        input.display(),
                        n + 2
                    )
                })?);
            }
        }
        if columns[0].is_empty() {
            return Err(format!("{}: no rows", input.display()));
        }
        for (c, name) in header.iter().enumerate().skip(1) {
            let v = fmu
                .description
                .variable_by_name(name)
                .filter(|v| v.causality == Causality::Input && v.kind() == Some(ValueKind::Real))
                .ok_or_else(|| {
                    format!(
                        "{}: column '{name}' is not a Real input of {}",
                        input.display(),
                        fmu.model_name()
                    )
                })?;
            externals.push(External {
                to: (0, v.value_reference),
                signal: Box::new(interpolator(columns[0].clone(), columns[c].clone())),
                name: name.clone(),
            });
        }
    }
    let probes = fmu
        .description
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output && v.kind() == Some(ValueKind::Real))
        .map(|v| Probe {
            component: 0,
            value_reference: v.value_reference,
            name: v.name.clone(),
        })
        .collect();
    let mut master = Master {
        components: vec![Component {
            name: fmu.model_name().to_string(),
            simulator: slave,
        }],
        connections: Vec::new(),
        externals,
        probes,
    };
    let result = master.run(&Setup {
        start: 0.0,
        stop,
        step,
        algorithm: Algorithm::GaussSeidel,
    });
    let (results, failure) = match result {
        Ok(r) => (r, None),
        Err(f) => (f.results.clone(), Some(f.to_string())),
    };
    write_text(output, &results.to_csv())?;
    println!(
        "{} rows written to {}",
        results.rows.len(),
        output.display()
    );
    match failure {
        Some(f) => Err(f),
        None => Ok(()),
    }
}
