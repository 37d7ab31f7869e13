//! The performance measures of docs/model.md, from a run's recorded columns.

use cosim::Results;
use rustfft::{num_complex::Complex, FftPlanner};
use serde::Serialize;
use std::f64::consts::PI;

pub const GRAVITY: f64 = 9.80665;

const BODY_ACCELERATION: &str = "plant:body.acceleration";
const SUSPENSION_DEFLECTION: &str = "plant:suspension.deflection";
const TYRE_DEFLECTION: &str = "plant:tyre.deflection";
const TYRE_LOAD_RATIO: &str = "plant:tyre.dynamic_load_ratio";
const ACTUATOR_FORCE: &str = "plant:actuator.force";
const BODY_POSITION: &str = "plant:body.position";
const VALVE_CURRENT: &str = "controller:valve.current";
const ESTIMATE: &str = "controller:adaptation.estimate";

/// The recorded columns the measures are computed from (the controller's only in an active
/// run); every scenario run records them.
pub const INPUTS: &[&str] = &[
    BODY_ACCELERATION,
    SUSPENSION_DEFLECTION,
    TYRE_DEFLECTION,
    TYRE_LOAD_RATIO,
    ACTUATOR_FORCE,
    BODY_POSITION,
    VALVE_CURRENT,
    ESTIMATE,
];

/// The plant constants the measures need.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlantConstants {
    pub sprung_mass: f64,
    pub unsprung_mass: f64,
    pub tyre_stiffness: f64,
    pub travel_limit: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measures {
    /// [m/s^2]
    pub rms_body_acceleration: f64,
    pub peak_body_acceleration: f64,
    /// ISO 2631-1 Wk-weighted RMS [m/s^2]
    pub wk_rms_body_acceleration: f64,
    /// peak |x1 - x2| [m]
    pub peak_suspension_deflection: f64,
    /// peak |d| / x_b
    pub working_space_used: f64,
    /// [m]
    pub rms_tyre_deflection: f64,
    /// K_t |x2 - r| / ((M_s + M_u) g)
    pub peak_dynamic_tyre_load_ratio: f64,
    pub rms_dynamic_tyre_load_ratio: f64,
    /// peak A |x5| [N]
    pub peak_actuator_force: f64,
    /// [mA]
    pub peak_valve_current: f64,
    /// theta_hat at the end, when a controller ran
    pub final_estimate: Option<f64>,
    pub body_position_min: f64,
    pub body_position_max: f64,
}

/// The rows a measure is taken over: the communication points after t = 0, so that every
/// sample stands for one step of equal length (the start adds nothing when it is at rest).
fn samples(results: &Results, name: &str) -> Option<Vec<f64>> {
    let column = results.column(name)?;
    Some(column.into_iter().skip(1).collect())
}

fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn peak(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// |Wk(f)|: ISO 2631-1 frequency weighting for vertical whole-body vibration (band limits
/// 0.4 and 100 Hz, Q = 1/sqrt 2; acceleration-velocity transition f3 = f4 = 12.5 Hz, Q4 = 0.63;
/// upward step f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91).
pub fn wk_magnitude(f: f64) -> f64 {
    let s = Complex::new(0.0, 2.0 * PI * f);
    let w = |hz: f64| 2.0 * PI * hz;
    let q1 = std::f64::consts::FRAC_1_SQRT_2;
    let (w1, w2) = (w(0.4), w(100.0));
    let high_pass = s * s / (s * s + s * w1 / q1 + w1 * w1);
    let low_pass = w2 * w2 / (s * s + s * w2 / q1 + w2 * w2);
    let (w3, w4, q4) = (w(12.5), w(12.5), 0.63);
    let transition = (s / w3 + 1.0) / (s * s / (w4 * w4) + s / (q4 * w4) + 1.0);
    let (w5, q5, w6, q6) = (w(2.37), 0.91, w(3.35), 0.91);
    // rises from (f5 / f6)^2 at low frequency to 1 at high frequency
    let upward_step = (s * s + s * w5 / q5 + w5 * w5) / (s * s + s * w6 / q6 + w6 * w6);
    (high_pass * low_pass * transition * upward_step).norm()
}

/// Wk-weighted RMS of a signal sampled every `dt`, weighted exactly in the frequency domain
/// (Parseval), so no digital filter's warping enters.
pub fn wk_weighted_rms(x: &[f64], dt: f64) -> f64 {
    let n = x.len();
    if n < 2 {
        return 0.0;
    }
    let mut buffer: Vec<Complex<f64>> = x.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    let power: f64 = buffer
        .iter()
        .enumerate()
        .map(|(k, c)| {
            // bin k and bin n - k are the same frequency
            let bin = k.min(n - k) as f64;
            c.norm_sqr() * wk_magnitude(bin / (n as f64 * dt)).powi(2)
        })
        .sum();
    (power / (n as f64 * n as f64)).sqrt()
}

impl Measures {
    /// From a run's results; `prefix` is the plant's component name.
    pub fn of(results: &Results, plant: &PlantConstants) -> Result<Measures, String> {
        let need = |name: &str| {
            samples(results, name).ok_or_else(|| format!("the run did not record {name}"))
        };
        let acc = need(BODY_ACCELERATION)?;
        let deflection = need(SUSPENSION_DEFLECTION)?;
        let tyre = need(TYRE_DEFLECTION)?;
        // The plant's own ratio F_t / ((M_s + M_u) g): with lift-off the tyre force is not
        // K_t times the deflection.
        let tyre_load: Vec<f64> = need(TYRE_LOAD_RATIO)?.iter().map(|x| x.abs()).collect();
        let force = need(ACTUATOR_FORCE)?;
        let position = need(BODY_POSITION)?;
        let time = results.column("time").unwrap_or_default();
        let dt = if time.len() > 1 {
            (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64
        } else {
            0.0
        };
        let current = samples(results, VALVE_CURRENT).unwrap_or_default();
        let estimate = samples(results, ESTIMATE);
        Ok(Measures {
            rms_body_acceleration: rms(&acc),
            peak_body_acceleration: peak(&acc),
            wk_rms_body_acceleration: wk_weighted_rms(&acc, dt),
            peak_suspension_deflection: peak(&deflection),
            working_space_used: peak(&deflection) / plant.travel_limit,
            rms_tyre_deflection: rms(&tyre),
            peak_dynamic_tyre_load_ratio: peak(&tyre_load),
            rms_dynamic_tyre_load_ratio: rms(&tyre_load),
            peak_actuator_force: peak(&force),
            peak_valve_current: peak(&current),
            final_estimate: estimate.and_then(|e| e.last().copied()),
            body_position_min: position.iter().copied().fold(f64::INFINITY, f64::min),
            body_position_max: position.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }

    /// (label, unit, value) rows for the report table.
    pub fn rows(&self) -> Vec<(&'static str, &'static str, Option<f64>)> {
        vec![
            (
                "RMS body acceleration",
                "m/s2",
                Some(self.rms_body_acceleration),
            ),
            (
                "Wk-weighted RMS body acceleration",
                "m/s2",
                Some(self.wk_rms_body_acceleration),
            ),
            (
                "peak body acceleration",
                "m/s2",
                Some(self.peak_body_acceleration),
            ),
            ("body displacement min", "m", Some(self.body_position_min)),
            ("body displacement max", "m", Some(self.body_position_max)),
            (
                "peak suspension deflection",
                "m",
                Some(self.peak_suspension_deflection),
            ),
            (
                "working space used (peak |d| / x_b)",
                "-",
                Some(self.working_space_used),
            ),
            ("RMS tyre deflection", "m", Some(self.rms_tyre_deflection)),
            (
                "peak dynamic tyre load ratio",
                "-",
                Some(self.peak_dynamic_tyre_load_ratio),
            ),
            (
                "RMS dynamic tyre load ratio",
                "-",
                Some(self.rms_dynamic_tyre_load_ratio),
            ),
            ("peak actuator force", "N", Some(self.peak_actuator_force)),
            ("peak valve current", "mA", Some(self.peak_valve_current)),
            ("final theta_hat", "-", self.final_estimate),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pure sine's weighted RMS is its amplitude / sqrt 2 times |Wk| at its frequency.
    #[test]
    fn weighted_rms_of_a_sine() {
        let dt = 1e-3;
        for f in [0.5f64, 1.0, 2.0, 5.0, 10.0, 40.0] {
            // twenty whole periods, so the sine sits in one FFT bin
            let n = (20.0 / f / dt).round() as usize;
            let x: Vec<f64> = (0..n)
                .map(|k| (2.0 * PI * f * k as f64 * dt).sin())
                .collect();
            let expected = wk_magnitude(f) / 2f64.sqrt();
            let got = wk_weighted_rms(&x, dt);
            assert!(
                (got / expected - 1.0).abs() < 1e-9,
                "{f} Hz: {got} vs {expected}"
            );
        }
    }

    /// Against the Wk factors that ISO 2631-1 tabulates at one-third-octave centres (Table 3,
    /// x 1000: 0.5 Hz 418, 1 Hz 482, 2 Hz 531, 4 Hz 967, 8 Hz 1036, 16 Hz 768, 31.5 Hz 405,
    /// 63 Hz 186); the table is rounded and quoted at nominal frequencies, hence 2 %.
    #[test]
    fn wk_matches_the_standard_table() {
        for (f, factor) in [
            (0.5, 0.418),
            (1.0, 0.482),
            (2.0, 0.531),
            (4.0, 0.967),
            (8.0, 1.036),
            (16.0, 0.768),
            (31.5, 0.405),
            (63.0, 0.186),
        ] {
            let g = wk_magnitude(f);
            assert!((g / factor - 1.0).abs() < 0.02, "{f} Hz: {g} vs {factor}");
        }
    }

    /// The weighting's shape: zero at DC, unity gain in the 4-8 Hz band within the
    /// standard's tolerance, and the band limits at 0.4 and 100 Hz pulling it down.
    #[test]
    fn wk_shape() {
        assert_eq!(wk_magnitude(0.0), 0.0);
        for f in [4.0, 5.0, 6.3, 8.0] {
            let g = wk_magnitude(f);
            assert!((0.9..1.12).contains(&g), "{f} Hz: {g}");
        }
        assert!(wk_magnitude(0.1) < 0.1);
        assert!(wk_magnitude(400.0) < 0.02);
    }
}
