//! The control law of docs/model.md, in the spec's symbols: the Takagi-Sugeno fuzzy
//! sliding-mode pressure command (outer loop) and the adaptive pressure tracking that turns it
//! into the servo-valve current (inner loop).
//!
//! The controller is sampled: [`Controller::evaluate`] computes everything from the inputs
//! read at a communication point, and [`Controller::advance`] integrates the two internal
//! states (the command filter v_cf and the estimate theta_hat) over the step with those
//! inputs held. Both internal equations are linear in time once the inputs are held, so the
//! step is solved in closed form, projection included.

use serde::{Deserialize, Serialize};

pub const MAX_RULES: usize = 7;

/// Below this pressure drop (Pa) the valve inversion divides by sqrt(1e3) instead of
/// sqrt(|drop|), as in the spec, so a vanishing drop cannot ask for an infinite spool stroke.
const MIN_VALVE_DROP: f64 = 1e3;

/// The controller's copy of the plant parameters (spec section 2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Nominal {
    pub m_s: f64,
    pub m_u: f64,
    pub k_l: f64,
    pub k_n: f64,
    pub c_l: f64,
    pub c_s: f64,
    pub c_n: f64,
    pub k_t: f64,
    pub area: f64,
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
    pub p_s: f64,
    pub tau: f64,
    pub valve_gain: f64,
    pub x6_max: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Switching {
    /// sigma = sgn(s), as in the paper.
    Sign,
    /// sigma = sat(s / phi).
    BoundaryLayer,
}

/// The values the presets choose between (spec section 3, "Presets").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Design {
    pub c1: f64,
    pub c2: f64,
    pub c3: f64,
    /// W, an acceleration.
    pub reaching_gain: f64,
    pub switching: Switching,
    /// phi, used by the boundary layer only.
    pub boundary_layer: f64,
    /// eta in [0, 1]: weight of the equivalent-control term c1 x3 + c2 x4 - (K_t/M_u) x2;
    /// 1 is the paper's law.
    pub equivalent_control_weight: f64,
    pub cancel_sqrt_damper: bool,
    pub compensate_spool_lag: bool,
    /// k6, used by the compensation only.
    pub spool_lag_gain: f64,
    pub limit_current: bool,
    /// u_max in mA, used by the limit only.
    pub current_limit: f64,
    pub freeze_on_saturation: bool,
    pub theta_min: f64,
    pub theta_max: f64,
}

impl Design {
    /// The default. Without the equivalent control and without cancelling the square-root
    /// damper (whose infinite slope at dv = 0 makes rest unstable under the paper's law), the
    /// boundary layer turns the law into a force-bounded servo on the suspension stroke that
    /// damps the body-on-tyre bounce; (M_s M_u / (c3 M_u - M_s)) W = 3025 N stays inside the
    /// actuator's 3118 N.
    pub const COMFORT: Design = Design {
        c1: 34490.0,
        c2: -40294.0,
        c3: 221.25,
        reaching_gain: 1435.0,
        switching: Switching::BoundaryLayer,
        boundary_layer: 4.353,
        equivalent_control_weight: 0.0,
        cancel_sqrt_damper: false,
        compensate_spool_lag: true,
        spool_lag_gain: 400.0,
        limit_current: true,
        current_limit: 20.0,
        freeze_on_saturation: true,
        theta_min: 0.3,
        theta_max: 3.0,
    };

    pub const TUNED: Design = Design {
        c1: 291.13,
        c2: -213.78,
        c3: 51.19,
        reaching_gain: 60.0,
        switching: Switching::BoundaryLayer,
        boundary_layer: 0.5,
        equivalent_control_weight: 1.0,
        cancel_sqrt_damper: true,
        compensate_spool_lag: true,
        spool_lag_gain: 400.0,
        limit_current: true,
        current_limit: 20.0,
        freeze_on_saturation: true,
        theta_min: 0.3,
        theta_max: 3.0,
    };

    pub const PAPER: Design = Design {
        c1: 1.0,
        c2: 6.0,
        c3: 8.0,
        reaching_gain: 1.0,
        switching: Switching::Sign,
        // the paper's design does not use these three; they keep the tuned values
        boundary_layer: 0.5,
        equivalent_control_weight: 1.0,
        cancel_sqrt_damper: false,
        compensate_spool_lag: false,
        spool_lag_gain: 400.0,
        limit_current: false,
        current_limit: 20.0,
        freeze_on_saturation: false,
        theta_min: 0.1,
        theta_max: 10.0,
    };
}

/// The fuzzy rules on the deflection: a grid partition over increasing centres, each rule
/// with its own linearised spring slope K_i.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleBase {
    centres: Vec<f64>,
    slopes: Vec<f64>,
}

impl RuleBase {
    /// `linearisation_points[i]` is the deflection d_i at which rule i takes the spring's
    /// slope K_i = K_l + 3 K_n d_i^2.
    pub fn new(
        centres: &[f64],
        linearisation_points: &[f64],
        nominal: &Nominal,
    ) -> Result<Self, String> {
        if centres.is_empty() || centres.len() > MAX_RULES {
            return Err(format!(
                "rules.count = {} is outside 1..{MAX_RULES}",
                centres.len()
            ));
        }
        if centres.len() != linearisation_points.len() {
            return Err("one linearisation point per rule".into());
        }
        if let Some(i) = centres.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "rule centres must increase: rule[{}].centre = {} is not above rule[{}].centre = {}",
                i + 2,
                centres[i + 1],
                i + 1,
                centres[i]
            ));
        }
        Ok(RuleBase {
            centres: centres.to_vec(),
            slopes: linearisation_points
                .iter()
                .map(|d| nominal.k_l + 3.0 * nominal.k_n * d * d)
                .collect(),
        })
    }

    pub fn len(&self) -> usize {
        self.centres.len()
    }

    pub fn is_empty(&self) -> bool {
        self.centres.is_empty()
    }

    /// mu_i(d): 1 at the rule's centre, falling linearly to 0 at the neighbouring centres;
    /// the outer rules stay at 1 beyond their centres.
    fn membership(&self, i: usize, d: f64) -> f64 {
        let c = &self.centres;
        let centre = c[i];
        if d <= centre {
            match i.checked_sub(1).map(|j| c[j]) {
                None => 1.0,
                Some(left) => ((d - left) / (centre - left)).max(0.0),
            }
        } else {
            match c.get(i + 1) {
                None => 1.0,
                Some(&right) => ((right - d) / (right - centre)).max(0.0),
            }
        }
    }

    /// lambda_i(d) = mu_i / sum_j mu_j; rules beyond the base's length weigh 0.
    pub fn weights(&self, d: f64) -> [f64; MAX_RULES] {
        let mut lambda = [0.0; MAX_RULES];
        for (i, l) in lambda.iter_mut().enumerate().take(self.len()) {
            *l = self.membership(i, d);
        }
        let total: f64 = lambda.iter().sum();
        // In a grid partition some membership is positive everywhere; the guard only keeps a
        // NaN deflection (impossible through the FMI layer) from spreading.
        if total > 0.0 {
            lambda.iter_mut().for_each(|l| *l /= total);
        }
        lambda
    }

    /// sum_i lambda_i K_i: the blended spring slope at deflection d.
    pub fn blended_slope(&self, weights: &[f64; MAX_RULES]) -> f64 {
        self.slopes.iter().zip(weights).map(|(k, l)| k * l).sum()
    }
}

/// Settings that both presets share.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tracking {
    /// eps: the pressure error decays at this rate.
    pub error_decay_rate: f64,
    /// rho: divisor of the adaptation law.
    pub rho: f64,
    /// omega_f: command-filter bandwidth.
    pub filter_bandwidth: f64,
    /// v_c is clipped to +- this fraction of P_s.
    pub pressure_command_ratio: f64,
    /// A fixed pressure command that replaces the outer loop (inner-loop commissioning).
    pub pressure_override: Option<f64>,
}

/// The full-state measurement read at a communication point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurement {
    pub body_position: f64,
    pub wheel_position: f64,
    pub body_velocity: f64,
    pub wheel_velocity: f64,
    pub pressure: f64,
    pub spool_position: f64,
}

impl Measurement {
    /// x1..x6 in order.
    pub fn values(&self) -> [f64; 6] {
        [
            self.body_position,
            self.wheel_position,
            self.body_velocity,
            self.wheel_velocity,
            self.pressure,
            self.spool_position,
        ]
    }
}

/// The controller's own states.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Internal {
    /// v_cf
    pub filtered_command: f64,
    /// theta_hat
    pub estimate: f64,
}

/// Everything the controller computes at a communication point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    pub surface: f64,
    pub switching: f64,
    pub weights: [f64; MAX_RULES],
    /// v_c after its clip.
    pub pressure_command: f64,
    pub pressure_command_saturated: bool,
    /// dv_cf/dt
    pub command_rate: f64,
    /// e = x5 - v_cf
    pub tracking_error: f64,
    /// phi_m, the flow term the plant's pressure equation multiplies by theta.
    pub measured_flow_term: f64,
    /// x6_d after its clip.
    pub spool_command: f64,
    pub spool_command_saturated: bool,
    /// u in mA after its limit.
    pub current: f64,
    pub current_saturated: bool,
}

impl Command {
    pub fn saturated(&self) -> bool {
        self.pressure_command_saturated || self.spool_command_saturated || self.current_saturated
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    pub nominal: Nominal,
    pub design: Design,
    pub rules: RuleBase,
    pub tracking: Tracking,
}

fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// (clamped value, whether the clamp acted). A NaN, which only overflowing parameters can
/// produce, becomes 0 and counts as saturated, so the output stays finite.
fn clip(value: f64, limit: f64) -> (f64, bool) {
    if value.is_nan() {
        (0.0, true)
    } else {
        (value.clamp(-limit, limit), value.abs() > limit)
    }
}

/// q(x6, x5): the valve's load flow.
pub fn valve_flow(nominal: &Nominal, x5: f64, x6: f64) -> f64 {
    let drop = nominal.p_s - sgn(x6) * x5;
    x6 * drop.abs().sqrt() * sgn(drop)
}

impl Controller {
    /// c3 M_u - M_s, the denominator of the equivalent control; zero makes the surface
    /// uncontrollable.
    pub fn surface_denominator(&self) -> f64 {
        self.design.c3 * self.nominal.m_u - self.nominal.m_s
    }

    /// s = c1 x1 + c2 x2 + c3 x3 + x4
    pub fn surface(&self, x: &Measurement) -> f64 {
        let c = &self.design;
        c.c1 * x.body_position + c.c2 * x.wheel_position + c.c3 * x.body_velocity + x.wheel_velocity
    }

    pub fn switching(&self, s: f64) -> f64 {
        match self.design.switching {
            Switching::Sign => sgn(s),
            Switching::BoundaryLayer => (s / self.design.boundary_layer).clamp(-1.0, 1.0),
        }
    }

    /// The outer loop: (s, sigma, lambda, v_c before its clip).
    fn outer_loop(&self, x: &Measurement) -> (f64, f64, [f64; MAX_RULES], f64) {
        let n = &self.nominal;
        let c = &self.design;
        let d = x.body_position - x.wheel_position;
        let dv = x.wheel_velocity - x.body_velocity;
        let weights = self.rules.weights(d);
        // sum_i lambda_i G_i; the damper terms are common to every rule.
        let mut blended_g = -self.rules.blended_slope(&weights) * d + n.c_l * dv + n.c_s * dv.abs();
        if c.cancel_sqrt_damper {
            blended_g += n.c_n * dv.abs().sqrt() * sgn(dv);
        }
        let s = self.surface(x);
        let sigma = self.switching(s);
        let equivalent =
            c.c1 * x.body_velocity + c.c2 * x.wheel_velocity - n.k_t / n.m_u * x.wheel_position;
        // eta = 1 multiplies exactly, so the paper's law keeps its bits.
        let force = -blended_g
            - n.m_s * n.m_u / self.surface_denominator()
                * (c.equivalent_control_weight * equivalent + c.reaching_gain * sigma);
        (s, sigma, weights, force / n.area)
    }

    /// Everything at a communication point, from the measurement and the internal states.
    pub fn evaluate(&self, x: &Measurement, internal: &Internal) -> Command {
        let n = &self.nominal;
        let c = &self.design;
        let t = &self.tracking;
        let (surface, switching, weights, raw_command) = self.outer_loop(x);
        let (pressure_command, pressure_command_saturated) = clip(
            t.pressure_override.unwrap_or(raw_command),
            t.pressure_command_ratio * n.p_s,
        );

        let command_rate = t.filter_bandwidth * (pressure_command - internal.filtered_command);
        let tracking_error = x.pressure - internal.filtered_command;
        let piston_flow = n.alpha * n.area * (x.body_velocity - x.wheel_velocity);
        let measured_flow_term = -n.beta * x.pressure - piston_flow
            + n.gamma * valve_flow(n, x.pressure, x.spool_position);
        // w: the flow that makes the pressure error decay at eps, were theta_hat right.
        let w = (n.beta * x.pressure
            + piston_flow
            + (command_rate - t.error_decay_rate * tracking_error) / internal.estimate)
            / n.gamma;
        let drop = n.p_s - sgn(w) * x.pressure;
        let (spool_command, spool_command_saturated) = clip(
            w * sgn(drop) / drop.abs().max(MIN_VALVE_DROP).sqrt(),
            n.x6_max,
        );

        let raw_current = if c.compensate_spool_lag {
            // A spool reading beyond its stop is taken as at the stop.
            let x6 = x.spool_position.clamp(-n.x6_max, n.x6_max);
            (x6 + n.tau * c.spool_lag_gain * (spool_command - x6)) / n.valve_gain
        } else {
            spool_command / n.valve_gain
        };
        let limit = if c.limit_current {
            c.current_limit
        } else {
            f64::INFINITY
        };
        let (current, current_saturated) = clip(raw_current, limit);
        Command {
            surface,
            switching,
            weights,
            pressure_command,
            pressure_command_saturated,
            command_rate,
            tracking_error,
            measured_flow_term,
            spool_command,
            spool_command_saturated,
            current,
            current_saturated,
        }
    }

    /// The internal states after a step of length h with the inputs held:
    ///   v_cf(t)           = v_c + (v_cf0 - v_c) exp(-omega_f t)
    ///   d theta_hat / dt  = (x5 - v_cf(t)) phi_m / rho = a - b exp(-omega_f t),
    /// projected onto [theta_min, theta_max]. The rate changes sign at most once, so the
    /// projected solution is the clamped integral on each side of that instant.
    pub fn advance(
        &self,
        x: &Measurement,
        internal: &Internal,
        command: &Command,
        h: f64,
    ) -> Internal {
        let omega = self.tracking.filter_bandwidth;
        let v_c = command.pressure_command;
        let v0 = internal.filtered_command;
        let filtered_command = v_c + (v0 - v_c) * (-omega * h).exp();

        let frozen = self.design.freeze_on_saturation && command.saturated();
        if frozen {
            return Internal {
                filtered_command,
                estimate: internal.estimate,
            };
        }
        let scale = command.measured_flow_term / self.tracking.rho;
        let a = (x.pressure - v_c) * scale;
        let b = (v0 - v_c) * scale;
        // integral of the rate from 0 to t; -expm1(-omega t) keeps small steps accurate
        let integral = |t: f64| a * t + b * (-omega * t).exp_m1() / omega;
        let (lo, hi) = (self.design.theta_min, self.design.theta_max);
        let mut estimate = internal.estimate;
        let ratio = a / b;
        let sign_change = (ratio > 0.0 && ratio < 1.0).then(|| -ratio.ln() / omega);
        match sign_change {
            Some(t_star) if t_star < h => {
                estimate = (estimate + integral(t_star)).clamp(lo, hi);
                estimate = (estimate + integral(h) - integral(t_star)).clamp(lo, hi);
            }
            _ => estimate = (estimate + integral(h)).clamp(lo, hi),
        }
        Internal {
            filtered_command,
            estimate,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal() -> Nominal {
        Nominal {
            m_s: 443.0,
            m_u: 40.0,
            k_l: 14671.0,
            k_n: 1e5,
            c_l: 100.0,
            c_s: 220.0,
            c_n: 41400.0,
            k_t: 124660.0,
            area: 3.35e-4,
            alpha: 4.515e13,
            beta: 1.0,
            gamma: 1.545e9,
            p_s: 10342500.0,
            tau: 1.0 / 30.0,
            valve_gain: 1e-3,
            x6_max: 0.01,
        }
    }

    fn controller(rho: f64) -> Controller {
        let n = nominal();
        Controller {
            rules: RuleBase::new(&[-0.08, 0.0, 0.08], &[-0.08, 0.0, 0.08], &n).expect("rules"),
            nominal: n,
            design: Design {
                freeze_on_saturation: false,
                ..Design::TUNED
            },
            tracking: Tracking {
                error_decay_rate: 150.0,
                rho,
                filter_bandwidth: 300.0,
                pressure_command_ratio: 0.9,
                pressure_override: None,
            },
        }
    }

    /// The closed-form step against many small explicit steps of the projected ODEs.
    #[test]
    fn advance_matches_fine_projected_integration() {
        let (mut at_bound, mut interior) = (0, 0);
        for (rho, x5, v0, theta0, h) in [
            (1e11, 2e6, -1e6, 0.5, 1e-3),
            (1e11, -3e6, 4e6, 2.9, 5e-3),
            (1e12, -1e6, -4e6, 0.3, 1e-2),
            (1e14, 5e5, 5e5, 0.31, 2e-2),
            (1e14, 1e6, 3e6, 1.0, 1e-2),
            (1e15, -2e6, 1e6, 1.5, 2e-2),
            (1e14, 3e6, -1e6, 2.0, 1e-2),
        ] {
            let c = controller(rho);
            let x = Measurement {
                body_velocity: 0.01,
                wheel_velocity: -0.005,
                pressure: x5,
                spool_position: 0.0002,
                ..Measurement::default()
            };
            let start = Internal {
                filtered_command: v0,
                estimate: theta0,
            };
            let command = c.evaluate(&x, &start);
            let exact = c.advance(&x, &start, &command, h);

            let n = 200_000;
            let dt = h / n as f64;
            let (mut v, mut theta) = (v0, theta0);
            for _ in 0..n {
                let rate = (x5 - v) * command.measured_flow_term / c.tracking.rho;
                theta = (theta + rate * dt).clamp(c.design.theta_min, c.design.theta_max);
                v += c.tracking.filter_bandwidth * (command.pressure_command - v) * dt;
            }
            if theta == c.design.theta_min || theta == c.design.theta_max {
                at_bound += 1;
            } else if (theta - theta0).abs() > 1e-3 {
                interior += 1;
            }
            assert!(
                (exact.filtered_command - v).abs() < 1e-4 * v0.abs().max(1e6),
                "{exact:?} vs {v}"
            );
            assert!(
                (exact.estimate - theta).abs() < 1e-4,
                "{exact:?} vs {theta}"
            );
        }
        assert!(at_bound >= 2, "the projection must be exercised");
        assert!(interior >= 2, "the free adaptation must be exercised");
    }

    #[test]
    fn frozen_estimate_while_saturated() {
        let mut c = controller(1e11);
        c.design.freeze_on_saturation = true;
        let x = Measurement {
            body_position: 0.07,
            body_velocity: 1.0,
            pressure: 1e6,
            ..Measurement::default()
        };
        let start = Internal {
            filtered_command: 0.0,
            estimate: 1.0,
        };
        let command = c.evaluate(&x, &start);
        assert!(command.saturated());
        assert_eq!(c.advance(&x, &start, &command, 1e-3).estimate, 1.0);
    }

    #[test]
    fn rule_centres_must_increase() {
        let n = nominal();
        assert!(RuleBase::new(&[0.0, 0.0], &[0.0, 0.0], &n).is_err());
        assert!(RuleBase::new(&[], &[], &n).is_err());
        assert!(RuleBase::new(&[0.1, -0.1], &[0.0, 0.0], &n).is_err());
    }
}
