//! What a run leaves behind: CSV, the measures as a table and as JSON, and a figure in the
//! spirit of the paper's Fig. 3.

use crate::error::Error;
use crate::measures::Measures;
use cosim::Results;
use plotters::prelude::*;
use serde::Serialize;
use std::path::Path;

#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub scenario: String,
    pub description: String,
    pub duration: f64,
    pub step: f64,
    pub algorithm: String,
    pub active: Option<Measures>,
    pub passive: Option<Measures>,
    /// active / passive for each measure, where both exist and passive is not 0
    pub ratio: Option<serde_json::Map<String, serde_json::Value>>,
}

impl Report {
    pub fn new(
        scenario: &crate::scenario::Scenario,
        active: Option<Measures>,
        passive: Option<Measures>,
    ) -> Report {
        let ratio = match (&active, &passive) {
            (Some(a), Some(p)) => {
                let (a, p) = (serde_json::to_value(a).ok(), serde_json::to_value(p).ok());
                match (a, p) {
                    (Some(serde_json::Value::Object(a)), Some(serde_json::Value::Object(p))) => {
                        let mut out = serde_json::Map::new();
                        for (key, av) in &a {
                            if let (Some(x), Some(y)) =
                                (av.as_f64(), p.get(key).and_then(|v| v.as_f64()))
                            {
                                if y != 0.0 {
                                    out.insert(key.clone(), serde_json::json!(x / y));
                                }
                            }
                        }
                        Some(out)
                    }
                    _ => None,
                }
            }
            _ => None,
        };
        Report {
            scenario: scenario.name.clone(),
            description: scenario.description.clone(),
            duration: scenario.duration,
            step: scenario.step,
            algorithm: scenario.algorithm.to_string(),
            active,
            passive,
            ratio,
        }
    }

    /// The measures as a text table: active, passive, ratio.
    pub fn table(&self) -> String {
        let mut out = format!(
            "{} ({} s, communication step {} s, {})\n",
            self.scenario, self.duration, self.step, self.algorithm
        );
        out.push_str(&format!(
            "  {:<38} {:>6} {:>12} {:>12} {:>8}\n",
            "measure", "unit", "active", "passive", "ratio"
        ));
        let active = self.active.as_ref().map(|m| m.rows());
        let passive = self.passive.as_ref().map(|m| m.rows());
        let template = active.clone().or(passive.clone()).unwrap_or_default();
        let cell = |v: Option<f64>| match v {
            Some(x) => format!("{x:>12.5}"),
            None => format!("{:>12}", "-"),
        };
        for (i, (label, unit, _)) in template.iter().enumerate() {
            let a = active.as_ref().and_then(|r| r[i].2);
            let p = passive.as_ref().and_then(|r| r[i].2);
            let ratio = match (a, p) {
                (Some(a), Some(p)) if p != 0.0 => format!("{:>8.3}", a / p),
                _ => format!("{:>8}", "-"),
            };
            out.push_str(&format!(
                "  {label:<38} {unit:>6} {} {} {ratio}\n",
                cell(a),
                cell(p)
            ));
        }
        out
    }
}

pub fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::Output(format!("{}: {e}", dir.display())))?;
    }
    std::fs::write(path, text).map_err(|e| Error::Output(format!("{}: {e}", path.display())))
}

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// One panel of the figure: a recorded column, scaled for display.
struct Panel {
    column: &'static str,
    title: &'static str,
    scale: f64,
}

const PANELS: &[Panel] = &[
    Panel {
        column: "plant:body.position",
        title: "body displacement x1 [cm]",
        scale: 100.0,
    },
    Panel {
        column: "plant:suspension.deflection",
        title: "suspension deflection x1 - x2 [mm]",
        scale: 1000.0,
    },
    Panel {
        column: "plant:body.acceleration",
        title: "body acceleration [m/s²]",
        scale: 1.0,
    },
    Panel {
        column: "plant:tyre.deflection",
        title: "tyre deflection x2 - r [mm]",
        scale: 1000.0,
    },
    Panel {
        column: "plant:actuator.force",
        title: "actuator force A x5 [kN]",
        scale: 1e-3,
    },
    Panel {
        column: "controller:adaptation.estimate",
        title: "theta_hat [-]",
        scale: 1.0,
    },
];

/// A line in the figure: its legend label, the run, and its colour.
pub struct Series<'a> {
    pub label: &'a str,
    pub results: &'a Results,
    pub colour: RGBColor,
}

pub const PASSIVE_COLOUR: RGBColor = RGBColor(120, 120, 120);
pub const ACTIVE_COLOUR: RGBColor = RGBColor(200, 30, 30);
pub const SECOND_COLOUR: RGBColor = RGBColor(30, 80, 200);
pub const THIRD_COLOUR: RGBColor = RGBColor(30, 150, 60);

/// A 3 x 2 figure of the six panels, passive and active overlaid.
pub fn plot(
    path: &Path,
    title: &str,
    active: Option<&Results>,
    passive: Option<&Results>,
) -> Result<(), Error> {
    let mut series = Vec::new();
    if let Some(results) = passive {
        series.push(Series {
            label: "passive",
            results,
            colour: PASSIVE_COLOUR,
        });
    }
    if let Some(results) = active {
        series.push(Series {
            label: "active",
            results,
            colour: ACTIVE_COLOUR,
        });
    }
    plot_series(path, title, &series)
}

/// The six panels with any number of runs overlaid, in the order given.
pub fn plot_series(path: &Path, title: &str, runs: &[Series]) -> Result<(), Error> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| Error::Output("cannot load the embedded font".to_string()))?;
    let root = BitMapBackend::new(path, (1400, 1200)).into_drawing_area();
    let fail = |e: &dyn std::fmt::Display| Error::Output(format!("{}: {e}", path.display()));
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root
        .titled(title, ("sans-serif", 26))
        .map_err(|e| fail(&e))?;
    let areas = root.split_evenly((3, 2));
    let series = |r: &Results, panel: &Panel| -> Option<Vec<(f64, f64)>> {
        let t = r.column("time")?;
        let y = r.column(panel.column)?;
        Some(
            t.into_iter()
                .zip(y)
                .map(|(t, y)| (t, y * panel.scale))
                .collect(),
        )
    };
    for (area, panel) in areas.iter().zip(PANELS) {
        let lines: Vec<(&Series, Vec<(f64, f64)>)> = runs
            .iter()
            .filter_map(|run| series(run.results, panel).map(|points| (run, points)))
            .collect();
        let all: Vec<(f64, f64)> = lines.iter().flat_map(|(_, p)| p.iter().copied()).collect();
        if all.is_empty() {
            continue;
        }
        let t_max = all.iter().map(|v| v.0).fold(0.0, f64::max);
        let (mut lo, mut hi) = all
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v.1), h.max(v.1))
            });
        if hi - lo < 1e-12 {
            lo -= 1.0;
            hi += 1.0;
        }
        let margin = 0.05 * (hi - lo);
        let mut chart = ChartBuilder::on(area)
            .caption(panel.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..t_max, (lo - margin)..(hi + margin))
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("t [s]")
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| fail(&e))?;
        for (run, points) in lines {
            let colour = run.colour;
            chart
                .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                .map_err(|e| fail(&e))?
                .label(run.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}

/// One case of a work-precision diagram: (tolerance, wall time [s], error) per point.
pub struct WorkPrecision {
    pub label: String,
    pub colour: RGBColor,
    pub points: Vec<(f64, f64, f64)>,
}

/// Error against wall time on log-log axes, each point labelled with its tolerance; the
/// tolerance `highlight` (the default) is drawn larger.
pub fn plot_work_precision(
    path: &Path,
    title: &str,
    error_label: &str,
    cases: &[WorkPrecision],
    highlight: f64,
) -> Result<(), Error> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| Error::Output("cannot load the embedded font".to_string()))?;
    let fail = |e: &dyn std::fmt::Display| Error::Output(format!("{}: {e}", path.display()));
    let all: Vec<(f64, f64)> = cases
        .iter()
        .flat_map(|c| c.points.iter().map(|p| (p.1, p.2)))
        .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        .collect();
    if all.is_empty() {
        return Err(Error::Output(format!(
            "{}: nothing to plot",
            path.display()
        )));
    }
    let range = |values: Vec<f64>| {
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        (lo / 1.5)..(hi * 1.5)
    };
    let x_range = range(all.iter().map(|p| p.0).collect());
    let y_range = range(all.iter().map(|p| p.1).collect());
    let root = BitMapBackend::new(path, (1100, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x_range.log_scale(), y_range.log_scale())
        .map_err(|e| fail(&e))?;
    chart
        .configure_mesh()
        .x_desc("wall time per simulated 10 s [s]")
        .y_desc(error_label)
        .x_label_formatter(&|v| format!("{v:.3}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 15))
        .draw()
        .map_err(|e| fail(&e))?;
    for case in cases {
        let colour = case.colour;
        let points: Vec<(f64, f64)> = case
            .points
            .iter()
            .filter(|p| p.1 > 0.0 && p.2 > 0.0)
            .map(|p| (p.1, p.2))
            .collect();
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))
            .map_err(|e| fail(&e))?
            .label(case.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        for &(tolerance, seconds, error) in &case.points {
            if seconds <= 0.0 || error <= 0.0 {
                continue;
            }
            let default = (tolerance / highlight - 1.0).abs() < 1e-9;
            let size = if default { 8 } else { 4 };
            chart
                .draw_series(std::iter::once(Circle::new(
                    (seconds, error),
                    size,
                    colour.filled(),
                )))
                .map_err(|e| fail(&e))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{tolerance:.0e}{}", if default { " (default)" } else { "" }),
                    (seconds * 1.04, error),
                    ("sans-serif", 13).into_font().color(&colour),
                )))
                .map_err(|e| fail(&e))?;
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()
        .map_err(|e| fail(&e))?;
    root.present().map_err(|e| fail(&e))?;
    Ok(())
}
