//! `suspension`: the command line of the active-suspension co-simulation.

use active_suspension::commands::{
    limit_cycle, list, paper_report, presets, run, simulate, step_study, sweep,
};
use active_suspension::commands::{RunArgs, SimulateArgs};
use active_suspension::scenario::Algorithm;
use active_suspension::Error;
use clap::{CommandFactory, Parser, Subcommand};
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
        /// A bundled scenario's name (`suspension list`), a scenario file (.toml) or an SSP
        /// system (.ssp)
        scenario: String,
        /// With an .ssp: the scenario whose road, duration, step, algorithm and parameters
        /// the system runs with
        #[arg(long, default_value = "paper-bump")]
        with: String,
        /// Output folder: results go to <out>/<scenario>/
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Seconds to run, replacing the scenario's duration
        #[arg(long)]
        #[arg(allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Communication step [s], replacing the scenario's
        #[arg(long)]
        #[arg(allow_negative_numbers = true)]
        step: Option<f64>,
        /// Co-simulation scheme, replacing the scenario's
        #[arg(long, value_parser = parse_algorithm)]
        algorithm: Option<Algorithm>,
        /// With --algorithm gauss-seidel: the components in the order they step
        #[arg(long, value_delimiter = ',', value_name = "COMPONENT,...")]
        order: Vec<String>,
        /// A parameter, replacing the scenario's: plant:sprung_mass=400, controller:preset=paper
        /// (repeatable; the value is parsed by the variable's declared type)
        #[arg(long = "set", value_name = "COMPONENT:NAME=VALUE")]
        set: Vec<String>,
        /// Seconds between the rows of the CSV files, a whole multiple of the step (the
        /// measures still use every step); default: the step
        #[arg(long)]
        #[arg(allow_negative_numbers = true)]
        output_interval: Option<f64>,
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
        /// Output folder: results go to <out>/paper-bump/
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Communication-step study: the measures of a scenario's active run at each step, and
    /// their change against the finest; writes <out>/<scenario>/step-study.csv
    StepStudy {
        /// A bundled scenario's name or a scenario file (.toml)
        scenario: String,
        /// Communication steps [s]
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "5e-3,2e-3,1e-3,5e-4,2e-4,1e-4,5e-5"
        )]
        #[arg(allow_negative_numbers = true)]
        steps: Vec<f64>,
        /// Output folder: the CSV goes to <out>/<scenario>/step-study.csv
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// The paper reproduction: paper-bump with the passive plant, the paper's controller
    /// design, the tuned one and comfort (the default); writes <out>/figure.png and <out>/measures.md
    PaperReport {
        /// Output folder for figure.png and measures.md (docs/paper-report regenerates the docs)
        #[arg(long, default_value = "out/paper-report")]
        out: PathBuf,
    },
    /// A grid of ISO 8608 roads x speeds x true hydraulic scales theta, run on all cores with
    /// a progress bar; writes <out>/sweep.csv (one row per run, active beside passive) and
    /// reports the speed-up over one core
    Sweep {
        /// base scenario (its duration, step, algorithm and parameters are kept)
        #[arg(long, default_value = "iso8608-class-c")]
        scenario: String,
        /// ISO 8608 road classes, A (smoothest) to H
        #[arg(long, value_delimiter = ',', default_value = "A,B,C,D,E")]
        classes: Vec<char>,
        /// Vehicle speeds [m/s]
        #[arg(long, value_delimiter = ',', default_value = "10,20,30")]
        #[arg(allow_negative_numbers = true)]
        speeds: Vec<f64>,
        /// True hydraulic scales theta of the plant (the controller's estimate starts at 1)
        #[arg(long, value_delimiter = ',', default_value = "0.5,1,2")]
        #[arg(allow_negative_numbers = true)]
        thetas: Vec<f64>,
        /// seconds per run, replacing the scenario's
        #[arg(long)]
        #[arg(allow_negative_numbers = true)]
        duration: Option<f64>,
        /// threads (0: all cores)
        #[arg(long, default_value_t = 0)]
        jobs: usize,
        /// also run the grid on one thread and report the measured speed-up
        #[arg(long)]
        measure_speedup: bool,
        /// Output folder for sweep.csv
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
    /// The controller presets side by side: every bundled scenario (that leaves the preset to
    /// the FMU) with the passive car, comfort and tuned, and the tyre's smallest load with
    /// lift-off and with the paper's linear tyre; writes <out>/presets.md
    Presets {
        /// Output folder for presets.md
        #[arg(long, default_value = "out/presets")]
        out: PathBuf,
    },
    /// The limit-cycle experiment: a tiny road step on a flat road, tuned against comfort;
    /// prints the peak body displacement per second and writes <out>/limit-cycle.md
    LimitCycle {
        /// step height [m]
        #[arg(long, default_value_t = 1e-5)]
        #[arg(allow_negative_numbers = true)]
        height: f64,
        /// Run length [s]
        #[arg(long, default_value_t = 10.0)]
        #[arg(allow_negative_numbers = true)]
        duration: f64,
        /// Output folder for limit-cycle.md
        #[arg(long, default_value = "out/limit-cycle")]
        out: PathBuf,
    },
    /// List the scenarios in scenarios/
    List,
    /// Write the FMUs this binary carries, and the SSP of the coupled system, into a folder
    Package {
        /// Folder for the three .fmu files and ActiveSuspension.ssp
        #[arg(long, default_value = "target/fmu")]
        out: PathBuf,
    },
    /// Simulate one FMI 2.0 CS FMU, or an SSP 1.0 system of them, the way `python -m fmpy
    /// simulate` does: inputs from a CSV, start values of any type, outputs streamed to a CSV
    Simulate {
        /// The .fmu, or an .ssp system
        fmu: PathBuf,
        /// [s]; default: the DefaultExperiment's, else 0
        #[arg(long)]
        #[arg(allow_negative_numbers = true)]
        start_time: Option<f64>,
        /// [s]; default: the DefaultExperiment's, else 1
        #[arg(long, visible_alias = "stop")]
        #[arg(allow_negative_numbers = true)]
        stop_time: Option<f64>,
        /// Communication step [s]; default: the DefaultExperiment's, else 1e-3 (for an .ssp
        /// the finest of its FMUs')
        #[arg(long, visible_alias = "step")]
        #[arg(allow_negative_numbers = true)]
        step_size: Option<f64>,
        /// Seconds between rows of the output, a whole multiple of the step; default: the step
        #[arg(long)]
        #[arg(allow_negative_numbers = true)]
        output_interval: Option<f64>,
        /// Start values as pairs NAME VALUE (for an .ssp COMPONENT:NAME VALUE), of any type:
        /// a Real, an Integer, an Enumeration's value or item name, a Boolean (true/false), a
        /// String
        #[arg(long, num_args = 2.., value_names = ["NAME", "VALUE"])]
        start_values: Vec<String>,
        /// Start values as NAME=VALUE (repeatable), the same as --start-values
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// CSV of inputs: a `time` column and columns named like the FMU's Real inputs (the
        /// system's inputs for an .ssp), interpolated linearly
        #[arg(long, visible_alias = "input")]
        input_file: Option<PathBuf>,
        /// Output CSV: `time` and one column per recorded variable
        #[arg(long, visible_alias = "output", default_value = "out/simulate.csv")]
        output_file: PathBuf,
        /// The outputs to record, in this order; default: every output
        #[arg(long, num_args = 1.., value_name = "NAME")]
        output_variables: Vec<String>,
        /// Every log category on, and each message the FMUs log printed to stderr
        #[arg(long)]
        fmi_logging: bool,
        /// For an .ssp: sampled (default), jacobi or gauss-seidel (docs/master.md)
        #[arg(long, value_parser = parse_algorithm, default_value = "sampled")]
        algorithm: Algorithm,
        /// For an .ssp with --algorithm gauss-seidel: every component once, in the order they
        /// step; default: by feedthrough
        #[arg(long, value_delimiter = ',', value_name = "COMPONENT,...")]
        order: Vec<String>,
    },
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) to stdout
    Completions {
        /// The shell to write the script for
        shell: clap_complete::Shell,
    },
}

fn parse_algorithm(name: &str) -> Result<Algorithm, Error> {
    name.parse().map_err(Error::Scenario)
}

/// `--start-values a 1 b 2` and `--set a=1` as (name, value) pairs, in the order given.
fn start_value_pairs(pairs: &[String], set: &[String]) -> Result<Vec<(String, String)>, Error> {
    if !pairs.len().is_multiple_of(2) {
        return Err(Error::Scenario(format!(
            "--start-values {}: expected pairs NAME VALUE",
            pairs.join(" ")
        )));
    }
    let mut out: Vec<(String, String)> = pairs
        .chunks(2)
        .map(|p| (p[0].clone(), p[1].clone()))
        .collect();
    for assignment in set {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| Error::Scenario(format!("--set {assignment}: expected NAME=VALUE")))?;
        out.push((name.to_string(), value.to_string()));
    }
    Ok(out)
}

/// `--start-values a -1e-1 b x` as `--set a=-1e-1 --set b=x`: clap takes `-1e-1` for a flag
/// (it recognises only plain negative numbers), and a pair's value may be anything; a name
/// never starts with `-`. A name without a value is left for the parser to refuse.
fn start_values_as_sets(args: Vec<std::ffi::OsString>) -> Vec<std::ffi::OsString> {
    let mut out = Vec::with_capacity(args.len());
    let mut rest = args.into_iter().peekable();
    while let Some(arg) = rest.next() {
        if arg != "--start-values" {
            out.push(arg);
            continue;
        }
        let mut pairs = 0;
        let mut dangling = None;
        while let Some(name) = rest.next_if(|a| !a.to_string_lossy().starts_with('-')) {
            let Some(value) = rest.next() else {
                dangling = Some(name);
                break;
            };
            let mut set = name;
            set.push("=");
            set.push(value);
            out.push("--set".into());
            out.push(set);
            pairs += 1;
        }
        if pairs == 0 || dangling.is_some() {
            out.push(arg);
            out.extend(dangling);
        }
    }
    out
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse_from(start_values_as_sets(std::env::args_os().collect())) {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                // help and version go to stdout; a closed pipe is no error
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // one line on stderr, exit code 1, like every other error of the command
            let text = e.render().to_string();
            let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
            let mut message = lines.next().unwrap_or("error: bad arguments").to_string();
            if message.ends_with(':') {
                // "the following required arguments were not provided:" and their names
                if let Some(next) = lines.next().filter(|l| !l.starts_with("Usage")) {
                    message = format!("{message} {next}");
                }
            }
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                message = "error: no command given".into();
            }
            eprintln!("{message} (see --help)");
            return ExitCode::FAILURE;
        }
    };
    let result = match cli.command {
        Command::Run {
            scenario,
            with,
            out,
            duration,
            step,
            algorithm,
            order,
            set,
            output_interval,
            no_plot,
            input_file,
        } => run(&RunArgs {
            scenario,
            with,
            out,
            duration,
            step,
            algorithm,
            order,
            set,
            plot: !no_plot,
            input_file,
            output_interval,
        }),
        Command::PaperBump { out } => run(&RunArgs {
            scenario: "paper-bump".into(),
            out,
            plot: true,
            ..RunArgs::default()
        }),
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
            start_time,
            stop_time,
            step_size,
            output_interval,
            start_values,
            set,
            input_file,
            output_file,
            output_variables,
            fmi_logging,
            algorithm,
            order,
        } => start_value_pairs(&start_values, &set).and_then(|start_values| {
            simulate(&SimulateArgs {
                path: fmu,
                start_time,
                stop_time,
                step_size,
                output_interval,
                start_values,
                input_file,
                output_file,
                output_variables,
                fmi_logging,
                algorithm,
                order,
            })
        }),
        Command::Completions { shell } => {
            let mut command = Cli::command();
            clap_complete::generate(shell, &mut command, "suspension", &mut std::io::stdout());
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_command_and_argument_has_help() {
        let cli = Cli::command();
        cli.clone().debug_assert();
        for command in cli.get_subcommands() {
            let name = command.get_name();
            assert!(command.get_about().is_some(), "{name} has no help");
            for arg in command.get_arguments() {
                let id = arg.get_id().as_str();
                if id == "help" || id == "version" {
                    continue;
                }
                assert!(arg.get_help().is_some(), "{name} {id} has no help");
            }
        }
    }

    #[test]
    fn start_values_become_sets_and_leave_other_flags_alone() {
        let args = |s: &str| {
            s.split(' ')
                .map(std::ffi::OsString::from)
                .collect::<Vec<_>>()
        };
        assert_eq!(
            start_values_as_sets(args(
                "s simulate x.fmu --start-values a -1e-1 b x --stop-time 2"
            )),
            args("s simulate x.fmu --set a=-1e-1 --set b=x --stop-time 2")
        );
        // a name without its value is left for the parser to refuse
        assert_eq!(
            start_values_as_sets(args("s simulate x.fmu --start-values a")),
            args("s simulate x.fmu --start-values a")
        );
    }
}
