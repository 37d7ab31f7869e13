//! The quarter car with its electro-hydraulic actuator, as in docs/model.md.
//!
//! Displacements are upward from static equilibrium (gravity left out). The state integrated
//! implicitly is x = (x1, x2, x3, x4, x5); the spool position x6 is first order in the
//! current alone and has a closed-form solution, see [`Physics::spool_position`].

use crate::Parameters;
use nalgebra::{SMatrix, SVector};

pub type State = SVector<f64, 5>;
pub type Jacobian = SMatrix<f64, 5, 5>;

pub const BODY_POSITION: usize = 0;
pub const WHEEL_POSITION: usize = 1;
pub const BODY_VELOCITY: usize = 2;
pub const WHEEL_VELOCITY: usize = 3;
pub const PRESSURE: usize = 4;

/// [m/s^2], for the static tyre load only: the model is written about static equilibrium.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The parameters in the spec's symbols.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Physics {
    pub m_s: f64,
    pub m_u: f64,
    pub k_l: f64,
    pub k_n: f64,
    pub c_l: f64,
    pub c_s: f64,
    pub c_n: f64,
    pub k_t: f64,
    pub x_b: f64,
    pub k_bs: f64,
    pub area: f64,
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
    pub p_s: f64,
    pub tau: f64,
    pub valve_gain: f64,
    pub x6_max: f64,
    pub theta: f64,
    pub actuator_enabled: bool,
    /// Unilateral tyre contact: the tyre pushes but cannot pull.
    pub tyre_lift_off: bool,
    /// 1 / M_s and 1 / M_u: the right-hand side multiplies (a division's latency sits on
    /// the Newton iteration's critical path, eleven times a communication step).
    inverse_m_s: f64,
    inverse_m_u: f64,
}

/// Inputs during a step: r(t) and u(t), each a value at the step's start plus a slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    pub t0: f64,
    pub road: f64,
    pub road_rate: f64,
    pub current: f64,
    pub current_rate: f64,
}

impl Drive {
    pub fn road_at(&self, t: f64) -> f64 {
        self.road + self.road_rate * (t - self.t0)
    }
}

#[inline]
fn sgn(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Physics {
    pub fn new(p: &Parameters) -> Self {
        Physics {
            m_s: p.sprung_mass,
            m_u: p.unsprung_mass,
            k_l: p.spring_linear_stiffness,
            k_n: p.spring_cubic_stiffness,
            c_l: p.damper_linear_coefficient,
            c_s: p.damper_asymmetric_coefficient,
            c_n: p.damper_sqrt_coefficient,
            k_t: p.tyre_stiffness,
            x_b: p.travel_limit,
            k_bs: p.bump_stop_stiffness,
            area: p.piston_area,
            alpha: p.hydraulic_stiffness,
            beta: p.leakage_coefficient,
            gamma: p.flow_gain,
            p_s: p.supply_pressure,
            tau: p.spool_time_constant,
            valve_gain: p.valve_gain,
            x6_max: p.spool_limit,
            theta: p.hydraulic_scale,
            actuator_enabled: p.actuator_enabled,
            tyre_lift_off: p.tyre_lift_off,
            inverse_m_s: 1.0 / p.sprung_mass,
            inverse_m_u: 1.0 / p.unsprung_mass,
        }
    }

    /// (M_s + M_u) g: what the tyre carries at static equilibrium, and so the most its force
    /// can fall below the static load before the wheel leaves the road.
    #[inline]
    pub fn static_tyre_load(&self) -> f64 {
        (self.m_s + self.m_u) * STANDARD_GRAVITY
    }

    /// Whether the wheel is off the road: the linear tyre force K_t (r - x2) would pull the
    /// wheel down harder than the static load pushes it up.
    #[inline]
    pub fn wheel_airborne(&self, x2: f64, road: f64) -> bool {
        self.tyre_lift_off && self.k_t * (road - x2) < -self.static_tyre_load()
    }

    /// F_t: the tyre force on the wheel, about static equilibrium. With lift-off it stops at
    /// -(M_s + M_u) g, where the real tyre's contact force reaches zero.
    #[inline]
    pub fn tyre_force(&self, x2: f64, road: f64) -> f64 {
        let linear = self.k_t * (road - x2);
        if self.tyre_lift_off {
            linear.max(-self.static_tyre_load())
        } else {
            linear
        }
    }

    /// F_stop(d): zero within the travel limit, a stiff spring beyond it.
    #[inline]
    pub fn bump_stop_force(&self, d: f64) -> f64 {
        if d > self.x_b {
            -self.k_bs * (d - self.x_b)
        } else if d < -self.x_b {
            -self.k_bs * (d + self.x_b)
        } else {
            0.0
        }
    }

    /// F_p without its square-root damper term, which the integrator treats apart.
    #[inline]
    pub fn passive_force_smooth(&self, d: f64, dv: f64) -> f64 {
        -self.k_l * d - self.k_n * d.powi(3)
            + self.c_l * dv
            + self.c_s * dv.abs()
            + self.bump_stop_force(d)
    }

    /// F_p: the passive suspension force on the body (equal and opposite on the wheel).
    #[inline]
    pub fn passive_force(&self, d: f64, dv: f64) -> f64 {
        self.passive_force_smooth(d, dv) + self.c_n * dv.abs().sqrt() * sgn(dv)
    }

    /// q: the valve's load flow for spool position x6 at load pressure x5.
    #[inline]
    pub fn valve_flow(&self, x5: f64, x6: f64) -> f64 {
        let drop = self.p_s - sgn(x6) * x5;
        x6 * drop.abs().sqrt() * sgn(drop)
    }

    /// F = A x5, zero for the passive car.
    #[inline]
    pub fn actuator_force(&self, x5: f64) -> f64 {
        if self.actuator_enabled {
            self.area * x5
        } else {
            0.0
        }
    }

    /// dx/dt for the state x at time t, with the spool at x6.
    #[inline]
    pub fn derivatives(&self, x: &State, x6: f64, road: f64) -> State {
        let d = x[BODY_POSITION] - x[WHEEL_POSITION];
        let dv = x[WHEEL_VELOCITY] - x[BODY_VELOCITY];
        let f_p = self.passive_force(d, dv);
        let force = self.actuator_force(x[PRESSURE]);
        let pressure_rate = if self.actuator_enabled {
            self.theta
                * (-self.beta * x[PRESSURE]
                    - self.alpha * self.area * (x[BODY_VELOCITY] - x[WHEEL_VELOCITY])
                    + self.gamma * self.valve_flow(x[PRESSURE], x6))
        } else {
            0.0
        };
        State::new(
            x[BODY_VELOCITY],
            x[WHEEL_VELOCITY],
            (f_p + force) * self.inverse_m_s,
            (-f_p + self.tyre_force(x[WHEEL_POSITION], road) - force) * self.inverse_m_u,
            pressure_rate,
        )
    }

    /// F_t / ((M_s + M_u) g): the dynamic tyre load over the static one (standard gravity),
    /// -1 while the wheel is off the road.
    pub fn dynamic_tyre_load_ratio(&self, x2: f64, road: f64) -> f64 {
        self.tyre_force(x2, road) / self.static_tyre_load()
    }

    /// Body acceleration dx3/dt (it does not depend on the road directly).
    pub fn body_acceleration(&self, x: &State) -> f64 {
        let d = x[BODY_POSITION] - x[WHEEL_POSITION];
        let dv = x[WHEEL_VELOCITY] - x[BODY_VELOCITY];
        (self.passive_force(d, dv) + self.actuator_force(x[PRESSURE])) / self.m_s
    }

    /// d(dx/dt)/dx except for the square-root damper, whose slope C_n / (2 sqrt|dv|) has no
    /// bound at dv = 0; [`Physics::sqrt_damper_direction`] carries it instead.
    #[inline]
    pub fn jacobian_smooth(&self, x: &State, x6: f64, road: f64) -> Jacobian {
        let d = x[BODY_POSITION] - x[WHEEL_POSITION];
        let dv = x[WHEEL_VELOCITY] - x[BODY_VELOCITY];
        let stop_slope = if d.abs() > self.x_b { self.k_bs } else { 0.0 };
        let f_d = -self.k_l - 3.0 * self.k_n * d * d - stop_slope;
        let f_dv = self.c_l + self.c_s * sgn(dv);
        let (a_s, a_u) = if self.actuator_enabled {
            (self.area / self.m_s, -self.area / self.m_u)
        } else {
            (0.0, 0.0)
        };
        let mut j = Jacobian::zeros();
        j[(0, BODY_VELOCITY)] = 1.0;
        j[(1, WHEEL_VELOCITY)] = 1.0;
        j[(2, BODY_POSITION)] = f_d / self.m_s;
        j[(2, WHEEL_POSITION)] = -f_d / self.m_s;
        j[(2, BODY_VELOCITY)] = -f_dv / self.m_s;
        j[(2, WHEEL_VELOCITY)] = f_dv / self.m_s;
        j[(2, PRESSURE)] = a_s;
        j[(3, BODY_POSITION)] = -f_d / self.m_u;
        // Off the road the tyre force is constant: it no longer depends on x2.
        let tyre_slope = if self.wheel_airborne(x[WHEEL_POSITION], road) {
            0.0
        } else {
            self.k_t
        };
        j[(3, WHEEL_POSITION)] = (f_d - tyre_slope) / self.m_u;
        j[(3, BODY_VELOCITY)] = f_dv / self.m_u;
        j[(3, WHEEL_VELOCITY)] = -f_dv / self.m_u;
        j[(3, PRESSURE)] = a_u;
        if self.actuator_enabled {
            let drop = (self.p_s - sgn(x6) * x[PRESSURE]).abs().max(1.0);
            let flow_slope = -x6.abs() / (2.0 * drop.sqrt());
            j[(4, BODY_VELOCITY)] = -self.theta * self.alpha * self.area;
            j[(4, WHEEL_VELOCITY)] = self.theta * self.alpha * self.area;
            j[(4, PRESSURE)] = self.theta * (-self.beta + self.gamma * flow_slope);
        }
        j
    }

    /// How dx/dt changes with z = sqrt(|dv|) sgn(dv): the damper force C_n z pushes the body
    /// up and the wheel down.
    #[inline]
    pub fn sqrt_damper_direction(&self) -> State {
        State::new(0.0, 0.0, self.c_n / self.m_s, -self.c_n / self.m_u, 0.0)
    }

    /// Spool position after `elapsed` seconds from x6(0) = `start`, with the current
    /// u(s) = u0 + u1 s. Exact for a constant current, clamped to the hard stop (once at the
    /// stop, the spool stays there while the current pushes it outward).
    #[inline]
    pub fn spool_position(&self, start: f64, u0: f64, u1: f64, elapsed: f64) -> f64 {
        if !self.actuator_enabled {
            return 0.0;
        }
        let k = self.valve_gain;
        let tau = self.tau;
        let decay = (-elapsed / tau).exp();
        let free = k * (u0 + u1 * (elapsed - tau)) + (start - k * (u0 - u1 * tau)) * decay;
        free.clamp(-self.x6_max, self.x6_max)
    }

    /// The mechanical energy stored in the suspension, the tyre and the moving masses, about
    /// static equilibrium. Off the road the tyre's potential grows linearly: the constant
    /// force -(M_s + M_u) g is the weight the wheel now lifts.
    pub fn mechanical_energy(&self, x: &State, road: f64) -> f64 {
        let d = x[BODY_POSITION] - x[WHEEL_POSITION];
        let stop = (d.abs() - self.x_b).max(0.0);
        let tyre = x[WHEEL_POSITION] - road;
        let lift_off_deflection = self.static_tyre_load() / self.k_t;
        let tyre_energy = if self.tyre_lift_off && tyre > lift_off_deflection {
            0.5 * self.k_t * lift_off_deflection * lift_off_deflection
                + self.static_tyre_load() * (tyre - lift_off_deflection)
        } else {
            0.5 * self.k_t * tyre * tyre
        };
        0.5 * self.m_s * x[BODY_VELOCITY].powi(2)
            + 0.5 * self.m_u * x[WHEEL_VELOCITY].powi(2)
            + 0.5 * self.k_l * d * d
            + 0.25 * self.k_n * d.powi(4)
            + 0.5 * self.k_bs * stop * stop
            + tyre_energy
    }
}
