//! Studies of the controller designs on top of the scenario runner: the preset comparison
//! over every bundled scenario, and the limit-cycle experiment (a 10 um road step on a flat
//! road, which the `tuned` design grows into a force-limit cycle and `comfort` damps out).

use crate::error::Error;
use crate::measures::Measures;
use crate::road::RoadSpec;
use crate::scenario::{self, Algorithm, ParameterValue, Scenario};
use crate::system::run_scenario;
use cosim::Results;

/// The controller's `Preset` enumeration values (modelDescription/FuzzySmcController.xml).
pub const PRESET_TUNED: i64 = 1;
pub const PRESET_PAPER: i64 = 2;
pub const PRESET_COMFORT: i64 = 4;

const LOAD_RATIO: &str = "plant:tyre.dynamic_load_ratio";
const BODY_POSITION: &str = "plant:body.position";
const FORCE: &str = "plant:actuator.force";
const PRESSURE_COMMAND: &str = "controller:pressure.command";

pub fn with_preset(base: &Scenario, preset: i64) -> Scenario {
    let mut s = base.clone();
    s.parameters
        .controller
        .insert("preset".into(), ParameterValue::Integer(preset));
    s
}

pub fn with_tyre_lift_off(base: &Scenario, on: bool) -> Scenario {
    let mut s = base.clone();
    s.parameters
        .plant
        .insert("tyre_lift_off".into(), ParameterValue::Boolean(on));
    s
}

fn run(scenario: &Scenario, active: bool, label: &str) -> Result<Results, Error> {
    run_scenario(scenario, active)
        .map_err(|f| Error::Simulation(format!("{}: {label} run {f}", scenario.name)))
}

fn column(results: &Results, name: &str) -> Result<Vec<f64>, Error> {
    results
        .column(name)
        .ok_or_else(|| Error::Simulation(format!("the run did not record {name}")))
}

fn minimum(values: &[f64]) -> f64 {
    values.iter().copied().fold(f64::INFINITY, f64::min)
}

fn count_events(results: &Results, text: &str) -> usize {
    results
        .log
        .iter()
        .filter(|l| l.message.contains(text))
        .count()
}

/// One bundled scenario under the three runs the comparison needs.
#[derive(Debug, Clone)]
pub struct PresetComparison {
    pub scenario: String,
    pub passive: Measures,
    pub comfort: Measures,
    pub tuned: Measures,
    /// Smallest F_t / ((M_s + M_u) g) over the passive, comfort and tuned runs (lift-off on);
    /// below -1 the tyre would pull the wheel down.
    pub min_load_ratio: f64,
    /// The same for the passive car with the paper's linear tyre.
    pub min_load_ratio_linear_tyre: f64,
    /// Lift-off events logged in the passive, comfort and tuned runs.
    pub lift_offs: [usize; 3],
    /// RMS actuator force of the comfort and tuned runs [N].
    pub rms_force: [f64; 2],
}

fn rms(values: &[f64]) -> f64 {
    (values.iter().map(|v| v * v).sum::<f64>() / values.len().max(1) as f64).sqrt()
}

/// Every bundled scenario that leaves the controller preset to the FMU's default, with
/// passive, comfort and tuned runs (and the passive car once more on the linear tyre).
pub fn compare_presets() -> Result<Vec<PresetComparison>, Error> {
    let mut rows = Vec::new();
    for name in scenario::list() {
        let base = scenario::load_named(name)?;
        if base.parameters.controller.contains_key("preset") {
            continue;
        }
        let passive = run(&base, false, "passive")?;
        let comfort = run(&with_preset(&base, PRESET_COMFORT), true, "comfort")?;
        let tuned = run(&with_preset(&base, PRESET_TUNED), true, "tuned")?;
        let linear = run(
            &with_tyre_lift_off(&base, false),
            false,
            "linear-tyre passive",
        )?;
        let mut min_load_ratio = f64::INFINITY;
        for r in [&passive, &comfort, &tuned] {
            min_load_ratio = min_load_ratio.min(minimum(&column(r, LOAD_RATIO)?));
        }
        rows.push(PresetComparison {
            scenario: base.name.clone(),
            passive: Measures::of(&passive)?,
            comfort: Measures::of(&comfort)?,
            tuned: Measures::of(&tuned)?,
            min_load_ratio,
            min_load_ratio_linear_tyre: minimum(&column(&linear, LOAD_RATIO)?),
            lift_offs: [&passive, &comfort, &tuned].map(|r| count_events(r, "tyre lift-off")),
            rms_force: [rms(&column(&comfort, FORCE)?), rms(&column(&tuned, FORCE)?)],
        });
    }
    Ok(rows)
}

/// The comparison as a Markdown table.
pub fn preset_table(rows: &[PresetComparison]) -> String {
    let mut out = String::from(
        "| scenario | passive RMS [m/s²] | comfort / passive | tuned / passive | comfort / tuned | Wk comfort / tuned | peak deflection comfort / tuned [mm] | RMS force comfort / tuned [N] | min F_t / static load | same, passive on the linear tyre | lift-offs passive / comfort / tuned |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let (p, c, t) = (&r.passive, &r.comfort, &r.tuned);
        out.push_str(&format!(
            "| {} | {:.4} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} / {:.2} | {:.0} / {:.0} | {:.3} | {:.3} | {} / {} / {} |\n",
            r.scenario,
            p.rms_body_acceleration,
            c.rms_body_acceleration / p.rms_body_acceleration,
            t.rms_body_acceleration / p.rms_body_acceleration,
            c.rms_body_acceleration / t.rms_body_acceleration,
            c.wk_rms_body_acceleration / t.wk_rms_body_acceleration,
            1e3 * c.peak_suspension_deflection,
            1e3 * t.peak_suspension_deflection,
            r.rms_force[0],
            r.rms_force[1],
            r.min_load_ratio,
            r.min_load_ratio_linear_tyre,
            r.lift_offs[0],
            r.lift_offs[1],
            r.lift_offs[2],
        ));
    }
    out
}

/// How a design answers a tiny road step on an otherwise flat road.
#[derive(Debug, Clone)]
pub struct LimitCycleRun {
    pub label: &'static str,
    /// Peak |x1| in each one-second window [m].
    pub envelope: Vec<f64>,
    /// Fraction of communication points with v_c at its clip.
    pub command_at_clip: f64,
    /// RMS actuator force over the second half of the run [N].
    pub rms_force_second_half: f64,
}

/// The scenario of the limit-cycle study: a `height` step at 0.5 s, `duration` seconds,
/// 1 ms communication step, the default (sampled-data) algorithm.
pub fn limit_cycle_scenario(height: f64, duration: f64) -> Scenario {
    Scenario {
        name: "limit-cycle".into(),
        description: format!("a {height} m road step at 0.5 s on a flat road"),
        duration,
        step: 1e-3,
        algorithm: Algorithm::default(),
        order: Vec::new(),
        active: true,
        passive_baseline: false,
        road: RoadSpec::Curb { height, start: 0.5 },
        parameters: Default::default(),
        fmus: Default::default(),
        connections: Vec::new(),
        record: Vec::new(),
        input_file: None,
    }
}

/// pressure_command_ratio x nominal.supply_pressure: where the controller clips v_c, from
/// the controller FMU's own start values.
fn pressure_command_limit() -> Result<f64, Error> {
    let (_, controller) = crate::system::default_fmus()?;
    let fmu = fmi2_import::Fmu::load(&controller)?;
    let start = |name: &str| {
        fmu.description
            .variable_by_name(name)
            .and_then(|v| v.real.as_ref())
            .and_then(|r| r.start)
            .ok_or_else(|| {
                Error::Fmu(format!(
                    "{}: no start value for {name}",
                    controller.display()
                ))
            })
    };
    Ok(start("pressure_command_ratio")? * start("nominal.supply_pressure")?)
}

pub fn limit_cycle(height: f64, duration: f64) -> Result<Vec<LimitCycleRun>, Error> {
    let base = limit_cycle_scenario(height, duration);
    base.validate()?;
    let mut runs = Vec::new();
    for (label, preset) in [("tuned", PRESET_TUNED), ("comfort", PRESET_COMFORT)] {
        let results = run(&with_preset(&base, preset), true, label)?;
        let time = column(&results, "time")?;
        let x1 = column(&results, BODY_POSITION)?;
        let force = column(&results, FORCE)?;
        let command = column(&results, PRESSURE_COMMAND)?;
        let windows = duration.ceil() as usize;
        let mut envelope = vec![0.0_f64; windows];
        for (t, x) in time.iter().zip(&x1) {
            let w = ((*t).floor() as usize).min(windows.saturating_sub(1));
            envelope[w] = envelope[w].max(x.abs());
        }
        let clip = pressure_command_limit()?;
        let at_clip = command
            .iter()
            .filter(|v| v.abs() >= clip * (1.0 - 1e-12))
            .count() as f64
            / command.len().max(1) as f64;
        let half: Vec<f64> = time
            .iter()
            .zip(&force)
            .filter(|(t, _)| **t > duration / 2.0)
            .map(|(_, f)| *f)
            .collect();
        runs.push(LimitCycleRun {
            label,
            envelope,
            command_at_clip: at_clip,
            rms_force_second_half: rms(&half),
        });
    }
    Ok(runs)
}

pub fn limit_cycle_table(height: f64, runs: &[LimitCycleRun]) -> String {
    let mut out = format!(
        "Peak |body.position| per one-second window after a {:.0} um road step at 0.5 s:\n\n| window [s] |",
        height * 1e6
    );
    for r in runs {
        out.push_str(&format!(" {} [um] |", r.label));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(runs.len()));
    out.push('\n');
    let windows = runs.first().map_or(0, |r| r.envelope.len());
    for w in 0..windows {
        out.push_str(&format!("| {w}..{} |", w + 1));
        for r in runs {
            out.push_str(&format!(" {:.1} |", 1e6 * r.envelope[w]));
        }
        out.push('\n');
    }
    out.push('\n');
    for r in runs {
        out.push_str(&format!(
            "{}: v_c at its clip {:.1} % of the time; RMS actuator force over the second half {:.1} N\n",
            r.label,
            100.0 * r.command_at_clip,
            r.rms_force_second_half
        ));
    }
    out
}
