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
    /// Run the paper-bump road (model-spec.md section 4) through the plant FMU, passive;
    /// writes <out>/paper-bump.csv and prints the measures
    PaperBump {
        /// Output folder
        #[arg(long, default_value = "out")]
        out: std::path::PathBuf,
        /// Communication step [s]
        #[arg(long, default_value_t = 1e-3)]
        step: f64,
    },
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
        Command::PaperBump { out, step } => match paper_bump(&out, step) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
    }
}

fn paper_bump_road(t: f64) -> f64 {
    if (t > 0.2 && t < 0.75) || (t > 1.5 && t < 2.1) {
        0.02 * (1.0 - (0.3 * std::f64::consts::PI * t).sin())
    } else {
        0.0
    }
}

/// The passive plant on the paper's road; the closed loop comes with the controller FMU.
fn paper_bump(out: &std::path::Path, step: f64) -> Result<(), String> {
    use active_suspension::import::Fmu;
    use active_suspension::package::{fmu_path, package_all};
    let path = fmu_path("QuarterCarPlant");
    if !path.is_file() {
        package_all()?;
    }
    let fmu = Fmu::load(&path).map_err(|e| e.to_string())?;
    let names = [
        "body.position",
        "suspension.deflection",
        "body.acceleration",
        "tyre.deflection",
        "wheel.position",
    ];
    let vr = |n: &str| fmu.variable(n).map(|v| v.0).map_err(|e| e.to_string());
    let outputs: Vec<u32> = names.iter().map(|n| vr(n)).collect::<Result<_, _>>()?;
    let road = vr("road.elevation")?;
    let mut s = fmu.instantiate("plant", false).map_err(|e| e.to_string())?;
    s.setup_experiment(None, 0.0, Some(10.0))
        .map_err(|e| e.to_string())?;
    s.set_boolean(&[vr("actuator_enabled")?], &[false])
        .map_err(|e| e.to_string())?;
    s.enter_initialization_mode().map_err(|e| e.to_string())?;
    s.exit_initialization_mode().map_err(|e| e.to_string())?;
    let steps = (10.0 / step).round() as usize;
    let mut csv = format!("time,road.elevation,{}\n", names.join(","));
    let mut rows = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * step;
        s.set_real(&[road], &[paper_bump_road(t)])
            .map_err(|e| e.to_string())?;
        s.do_step(t, step).map_err(|e| e.to_string())?;
        let mut v = vec![0.0; outputs.len()];
        s.get_real(&outputs, &mut v).map_err(|e| e.to_string())?;
        let t_end = (k + 1) as f64 * step;
        csv.push_str(&format!("{t_end},{}", paper_bump_road(t_end)));
        for x in &v {
            csv.push_str(&format!(",{x:e}"));
        }
        csv.push('\n');
        rows.push(v);
    }
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let file = out.join("paper-bump.csv");
    std::fs::write(&file, csv).map_err(|e| format!("{}: {e}", file.display()))?;
    let column = |i: usize| rows.iter().map(move |r| r[i]);
    let rms = |i: usize| (column(i).map(|x| x * x).sum::<f64>() / rows.len() as f64).sqrt();
    let peak = |i: usize| column(i).fold(0.0f64, |m, x| m.max(x.abs()));
    println!("paper-bump, passive plant, 10 s, communication step {step} s");
    println!(
        "  body displacement      min {:+.4} m, max {:+.4} m",
        column(0).fold(f64::INFINITY, f64::min),
        column(0).fold(f64::NEG_INFINITY, f64::max)
    );
    println!(
        "  body acceleration      RMS {:.4} m/s2, peak {:.4} m/s2",
        rms(2),
        peak(2)
    );
    println!(
        "  suspension deflection  peak {:.4} m (travel limit 0.08 m)",
        peak(1)
    );
    println!("  tyre deflection        RMS {:.3e} m", rms(3));
    println!("  results: {}", file.display());
    Ok(())
}
