//! `suspension`: the command line of the active-suspension co-simulation.

use active_suspension::commands::{
    limit_cycle, list, paper_report, presets, run, simulate, step_study, sweep,
};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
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
        /// With an .ssp: a CSV (`time` and one column per system input) driving the system
        /// inputs of its columns' names, replacing the scenario's input_file
        #[arg(long)]
        input_file: Option<PathBuf>,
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
    /// design, the tuned one and comfort (the default); writes <out>/figure.png and <out>/measures.md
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
        /// Start values, NAME=VALUE, of any type: a Real, an Integer, an Enumeration's value or
        /// item name (preset=paper), a Boolean (true/false), a String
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
            input_file,
        } => run(
            &scenario,
            &with,
            &out,
            step,
            algorithm.as_deref(),
            !no_plot,
            input_file.as_deref(),
        ),
        Command::PaperBump { out } => run("paper-bump", "", &out, None, None, true, None),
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
                use std::io::Write as _;
                // a closed pipe ends the listing, not the command
                let _ = writeln!(std::io::stdout(), "{}", p.display());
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
