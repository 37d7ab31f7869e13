//! `suspension`: the command line of the active-suspension co-simulation.

use clap::{Parser, Subcommand};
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
    /// Build the FMU libraries (release) and write target/fmu/<model>.fmu
    Package,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Package => match active_suspension::package::package_all() {
            Ok(paths) => {
                for p in paths {
                    println!("{}", p.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
    }
}
