//! The measures of docs/model.md, kept running over the communication points of a
//! co-simulation. A measure at t_k is taken over the samples at t_1 .. t_k (the start adds
//! nothing when the car starts at rest), the same samples the master's own measures use.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// Number of states of the Wk filter: four second-order sections.
pub const WK_ORDER: usize = 8;

/// One communication point's signals.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub body_acceleration: f64,
    pub body_position: f64,
    pub suspension_deflection: f64,
    pub tyre_deflection: f64,
    pub actuator_force: f64,
    pub valve_current: f64,
    pub estimate: f64,
    /// K_t (r - x2) / ((M_s + M_u) g), from the plant, which holds the vehicle's parameters
    pub dynamic_tyre_load_ratio: f64,
    /// d / x_b
    pub travel_ratio: f64,
}

/// Beyond this magnitude a signal's square would overflow a running sum: such a sample is
/// refused rather than measured as infinity.
pub const MEASURABLE: f64 = 1e100;

impl Sample {
    /// The first signal that cannot be measured (not finite, or beyond [`MEASURABLE`]).
    pub fn unmeasurable(&self) -> Option<(&'static str, f64)> {
        [
            ("body.acceleration", self.body_acceleration),
            ("body.position", self.body_position),
            ("suspension.deflection", self.suspension_deflection),
            ("tyre.deflection", self.tyre_deflection),
            ("actuator.force", self.actuator_force),
            ("valve.current", self.valve_current),
            ("adaptation.estimate", self.estimate),
            ("tyre.dynamic_load_ratio", self.dynamic_tyre_load_ratio),
            ("suspension.travel_ratio", self.travel_ratio),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite() || v.abs() > MEASURABLE)
    }
}

/// Sums and extremes over the samples taken so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Accumulated {
    pub samples: u64,
    pub sum_sq_body_acceleration: f64,
    pub peak_body_acceleration: f64,
    pub sum_sq_weighted_acceleration: f64,
    pub peak_suspension_deflection: f64,
    pub peak_travel_ratio: f64,
    pub sum_sq_tyre_deflection: f64,
    pub sum_sq_tyre_load_ratio: f64,
    pub peak_tyre_load_ratio: f64,
    pub peak_actuator_force: f64,
    pub peak_valve_current: f64,
    pub body_position_min: f64,
    pub body_position_max: f64,
}

impl Default for Accumulated {
    fn default() -> Self {
        Accumulated {
            samples: 0,
            sum_sq_body_acceleration: 0.0,
            peak_body_acceleration: 0.0,
            sum_sq_weighted_acceleration: 0.0,
            peak_suspension_deflection: 0.0,
            peak_travel_ratio: 0.0,
            sum_sq_tyre_deflection: 0.0,
            sum_sq_tyre_load_ratio: 0.0,
            peak_tyre_load_ratio: 0.0,
            peak_actuator_force: 0.0,
            peak_valve_current: 0.0,
            body_position_min: f64::INFINITY,
            body_position_max: f64::NEG_INFINITY,
        }
    }
}

impl Accumulated {
    /// These sums with one more sample, whose Wk-weighted acceleration is `weighted`.
    pub fn with(&self, s: &Sample, weighted: f64) -> Accumulated {
        let load = s.dynamic_tyre_load_ratio.abs();
        Accumulated {
            samples: self.samples + 1,
            sum_sq_body_acceleration: self.sum_sq_body_acceleration + s.body_acceleration.powi(2),
            peak_body_acceleration: self.peak_body_acceleration.max(s.body_acceleration.abs()),
            sum_sq_weighted_acceleration: self.sum_sq_weighted_acceleration + weighted.powi(2),
            peak_suspension_deflection: self
                .peak_suspension_deflection
                .max(s.suspension_deflection.abs()),
            peak_travel_ratio: self.peak_travel_ratio.max(s.travel_ratio.abs()),
            sum_sq_tyre_deflection: self.sum_sq_tyre_deflection + s.tyre_deflection.powi(2),
            sum_sq_tyre_load_ratio: self.sum_sq_tyre_load_ratio + load.powi(2),
            peak_tyre_load_ratio: self.peak_tyre_load_ratio.max(load),
            peak_actuator_force: self.peak_actuator_force.max(s.actuator_force.abs()),
            peak_valve_current: self.peak_valve_current.max(s.valve_current.abs()),
            body_position_min: self.body_position_min.min(s.body_position),
            body_position_max: self.body_position_max.max(s.body_position),
        }
    }

    fn rms(&self, sum_sq: f64) -> f64 {
        if self.samples == 0 {
            0.0
        } else {
            (sum_sq / self.samples as f64).sqrt()
        }
    }

    pub fn rms_body_acceleration(&self) -> f64 {
        self.rms(self.sum_sq_body_acceleration)
    }
    pub fn wk_rms_body_acceleration(&self) -> f64 {
        self.rms(self.sum_sq_weighted_acceleration)
    }
    pub fn rms_tyre_deflection(&self) -> f64 {
        self.rms(self.sum_sq_tyre_deflection)
    }
    pub fn rms_tyre_load_ratio(&self) -> f64 {
        self.rms(self.sum_sq_tyre_load_ratio)
    }
}

/// A second-order section (b2 s^2 + b1 s + b0) / (s^2 + a1 s + a0).
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

/// ISO 2631-1 Wk for vertical whole-body vibration as four sections (band limits 0.4 and
/// 100 Hz, Q = 1/sqrt 2; acceleration-velocity transition f3 = f4 = 12.5 Hz, Q4 = 0.63; upward
/// step f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91).
fn wk_sections() -> [Section; 4] {
    let w = |hz: f64| 2.0 * PI * hz;
    let q = FRAC_1_SQRT_2;
    let (w1, w2) = (w(0.4), w(100.0));
    let (w3, w4, q4) = (w(12.5), w(12.5), 0.63);
    let (w5, q5, w6, q6) = (w(2.37), 0.91, w(3.35), 0.91);
    [
        // high pass s^2 / (s^2 + s w1/q + w1^2)
        Section {
            b: [1.0, 0.0, 0.0],
            a: [w1 / q, w1 * w1],
        },
        // low pass w2^2 / (s^2 + s w2/q + w2^2)
        Section {
            b: [0.0, 0.0, w2 * w2],
            a: [w2 / q, w2 * w2],
        },
        // transition (s/w3 + 1) / (s^2/w4^2 + s/(q4 w4) + 1)
        Section {
            b: [0.0, w4 * w4 / w3, w4 * w4],
            a: [w4 / q4, w4 * w4],
        },
        // upward step (s^2 + s w5/q5 + w5^2) / (s^2 + s w6/q6 + w6^2)
        Section {
            b: [1.0, w5 / q5, w5 * w5],
            a: [w6 / q6, w6 * w6],
        },
    ]
}

/// The measures of a recorded run: `samples[k]` at `times[k]`, the first point being the start
/// (it adds nothing, as in the FMU). The recursion the FMU keeps step by step: the sample at
/// t_k is taken with the Wk filter's output at t_k, the filter having been advanced over each
/// step with the acceleration held from the step's start. The master's reports use this, so
/// the FMU and the reports cannot disagree.
pub fn over_run(times: &[f64], samples: &[Sample]) -> Accumulated {
    let mut running = Running::new();
    for (&t, s) in times.iter().zip(samples) {
        running.push(t, s);
    }
    running.accumulated
}

/// [`over_run`] one point at a time, for a run whose points are not kept.
pub struct Running {
    filter: WkFilter,
    state: [f64; WK_ORDER],
    held: Option<HeldStep>,
    last: Option<(f64, f64)>,
    pub accumulated: Accumulated,
}

impl Running {
    pub fn new() -> Running {
        Running {
            filter: WkFilter::new(),
            state: [0.0; WK_ORDER],
            held: None,
            last: None,
            accumulated: Accumulated::default(),
        }
    }

    /// The sample at time `t`; the first point pushed is the start, which adds nothing.
    pub fn push(&mut self, t: f64, sample: &Sample) {
        if let Some((t_prev, acceleration_prev)) = self.last {
            let h = t - t_prev;
            let step = match self.held.take() {
                Some(step) if step.h == h => step,
                _ => self.filter.discretise(h),
            };
            self.state = step.advance(&self.state, acceleration_prev);
            self.held = Some(step);
            self.accumulated = self
                .accumulated
                .with(sample, self.filter.output(&self.state));
        }
        self.last = Some((t, sample.body_acceleration));
    }
}

impl Default for Running {
    fn default() -> Self {
        Running::new()
    }
}

type WkMatrix = SMatrix<f64, WK_ORDER, WK_ORDER>;
type WkVector = SVector<f64, WK_ORDER>;

/// The Wk filter in state space, x' = A x + B a, y = C x (Wk has no direct term: it falls
/// off above 100 Hz).
pub struct WkFilter {
    a: WkMatrix,
    b: WkVector,
    c: SMatrix<f64, 1, WK_ORDER>,
}

impl WkFilter {
    /// The sections in cascade, each in controllable canonical form.
    pub fn new() -> WkFilter {
        let mut a = WkMatrix::zeros();
        let mut b = WkVector::zeros();
        let mut c = SMatrix::<f64, 1, WK_ORDER>::zeros();
        let mut d = 1.0;
        for (i, s) in wk_sections().iter().enumerate() {
            let (q, dq) = (2 * i, 2 * i + 1);
            let [b2, b1, b0] = s.b;
            let [a1, a0] = s.a;
            // section input = previous output = c x + d a
            a[(q, dq)] = 1.0;
            a[(dq, q)] = -a0;
            a[(dq, dq)] = -a1;
            for j in 0..q {
                a[(dq, j)] += c[j];
            }
            b[dq] = d;
            // section output = (b0 - b2 a0) q + (b1 - b2 a1) q' + b2 input
            let mut next = c * b2;
            next[q] = b0 - b2 * a0;
            next[dq] = b1 - b2 * a1;
            c = next;
            d *= b2;
        }
        WkFilter { a, b, c }
    }

    /// The exact update over a step of `h` with the input held: x+ = Ad x + Bd a, from the
    /// exponential of the augmented matrix [[A, B], [0, 0]] h.
    pub fn discretise(&self, h: f64) -> HeldStep {
        let mut augmented = SMatrix::<f64, { WK_ORDER + 1 }, { WK_ORDER + 1 }>::zeros();
        augmented
            .fixed_view_mut::<WK_ORDER, WK_ORDER>(0, 0)
            .copy_from(&(self.a * h));
        augmented
            .fixed_view_mut::<WK_ORDER, 1>(0, WK_ORDER)
            .copy_from(&(self.b * h));
        let e = augmented.exp();
        HeldStep {
            h,
            ad: e.fixed_view::<WK_ORDER, WK_ORDER>(0, 0).into_owned(),
            bd: e.fixed_view::<WK_ORDER, 1>(0, WK_ORDER).into_owned(),
        }
    }

    pub fn output(&self, x: &[f64; WK_ORDER]) -> f64 {
        (self.c * WkVector::from(*x))[0]
    }
}

impl Default for WkFilter {
    fn default() -> Self {
        WkFilter::new()
    }
}

/// The filter's update for one step length.
#[derive(Debug, Clone)]
pub struct HeldStep {
    pub h: f64,
    ad: WkMatrix,
    bd: WkVector,
}

impl HeldStep {
    pub fn advance(&self, x: &[f64; WK_ORDER], input: f64) -> [f64; WK_ORDER] {
        let next = self.ad * WkVector::from(*x) + self.bd * input;
        next.into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// |Wk(f)| straight from the product of the sections' transfer functions.
    fn section_product_magnitude(f: f64) -> f64 {
        let s = nalgebra::Complex::new(0.0, 2.0 * PI * f);
        wk_sections()
            .iter()
            .map(|sec| {
                let [b2, b1, b0] = sec.b;
                let [a1, a0] = sec.a;
                ((s * s * b2 + s * b1 + b0) / (s * s + s * a1 + a0)).norm()
            })
            .product()
    }

    /// The state space reproduces the sections' frequency response: C (jw I - A)^-1 B.
    #[test]
    fn state_space_matches_the_transfer_function() {
        let filter = WkFilter::new();
        for f in [0.1, 0.4, 1.0, 2.37, 5.0, 12.5, 50.0, 100.0, 300.0] {
            let jw = nalgebra::Complex::new(0.0, 2.0 * PI * f);
            let m: SMatrix<nalgebra::Complex<f64>, WK_ORDER, WK_ORDER> =
                WkMatrix::identity().map(|v| jw * v) - filter.a.map(nalgebra::Complex::from);
            let x = m
                .lu()
                .solve(&filter.b.map(nalgebra::Complex::from))
                .expect("jw is not a pole");
            let response = (filter.c.map(nalgebra::Complex::from) * x)[0].norm();
            let expected = section_product_magnitude(f);
            assert!(
                (response - expected).abs() <= 1e-10 * expected,
                "{f} Hz: {response} vs {expected}"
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
            let g = section_product_magnitude(f);
            assert!((g / factor - 1.0).abs() < 0.02, "{f} Hz: {g} vs {factor}");
        }
    }

    /// A sine through the held-input filter at 1 ms: once settled, the weighted RMS over whole
    /// periods is the amplitude / sqrt 2 times |Wk| at its frequency (within the hold's
    /// half-step delay, which costs at most (pi f h)^2 / 2 in amplitude).
    #[test]
    fn a_sine_is_weighted_by_wk() {
        let h = 1e-3;
        for f in [2.0f64, 5.0, 10.0] {
            // whole periods past the 0.4 Hz band limit's transient (time constant 0.56 s)
            let settle = (8.0 * f).ceil() / f;
            let n = ((settle + 10.0 / f) / h).round() as usize;
            let times: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
            let samples: Vec<Sample> = times
                .iter()
                .map(|t| Sample {
                    body_acceleration: (2.0 * PI * f * t).sin(),
                    ..Sample::default()
                })
                .collect();
            let skip = (settle / h).round() as usize;
            let whole = over_run(&times, &samples);
            let before = over_run(&times[..=skip], &samples[..=skip]);
            let late = ((whole.sum_sq_weighted_acceleration - before.sum_sq_weighted_acceleration)
                / (whole.samples - before.samples) as f64)
                .sqrt();
            let expected = section_product_magnitude(f) / 2f64.sqrt();
            let hold = (PI * f * h).powi(2) / 2.0 + 1e-4;
            assert!(
                (late / expected - 1.0).abs() < hold,
                "{f} Hz: {late} vs {expected}"
            );
        }
    }

    /// A held constant input: the filter's response after many small steps equals one big step
    /// (exactness of the held-input update), and the steady state is Wk(0) = 0.
    #[test]
    fn held_step_composes_and_blocks_dc() {
        let filter = WkFilter::new();
        let small = filter.discretise(1e-3);
        let big = filter.discretise(0.5);
        let mut x = [0.0; WK_ORDER];
        for _ in 0..500 {
            x = small.advance(&x, 1.0);
        }
        let y = big.advance(&[0.0; WK_ORDER], 1.0);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-6), "{a} vs {b}");
        }
        let settled = filter.discretise(200.0).advance(&[0.0; WK_ORDER], 1.0);
        assert!(filter.output(&settled).abs() < 1e-9);
    }
}
