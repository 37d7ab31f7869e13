"""Independent Python reference of the `QuarterCarPlant` FMU.

Written from the normative model specification (docs/model.md, section 2 "Plant" and
section 4 "paper-bump" road), not from the Rust implementation.

States (spec section 1), displacements upward from static equilibrium, gravity left out:

    x1 body position, x2 wheel position, x3 body velocity, x4 wheel velocity,
    x5 load pressure P_p, x6 spool position;  d = x1 - x2,  dv = x4 - x3.

Plant (spec section 2):

    F_p    = -K_l d - K_n d^3 + C_l dv + C_s |dv| + C_n sqrt(|dv|) sgn(dv) + F_stop(d)
    F_stop = -k_bs (d - x_b) if d > x_b;  -k_bs (d + x_b) if d < -x_b;  0 otherwise
    M_s x3' =  F_p + A x5
    M_u x4' = -F_p + F_t - A x5
    F_t     = max(K_t (r - x2), -(M_s + M_u) g)   tyre_lift_off = True (default), g = 9.80665
    F_t     = K_t (r - x2)                        tyre_lift_off = False (the paper's linear tyre)
    x5'     = theta (-beta x5 - alpha A (x3 - x4) + gamma q)
    q       = x6 sqrt(|P_s - sgn(x6) x5|) sgn(P_s - sgn(x6) x5)
    x6'     = (-x6 + k u) / tau,  |x6| <= x6_max (hard stop)
    actuator_enabled = False:  F = A x5 = 0 and x5 = x6 = 0.

Inputs are held constant over each communication step [t_k, t_k+1) (zero-order hold), exactly
as the FMU sees them, and the integration is restarted at every point where an input changes.

Numerical treatment
-------------------
* Tyre contact (unilateral, spec section 2): F_t has a kink where K_t (r - x2) = -(M_s + M_u) g
  (the wheel leaves the road / touches down). It is integrated as a hybrid system with a mode,
  "on the road" (F_t = K_t (r - x2)) or "airborne" (F_t = -(M_s + M_u) g), each smooth, and the
  switching function g_t = K_t (r - x2) + (M_s + M_u) g:
    - LSODA (primary): after each integration piece the sign of g_t over the piece is checked
      with the cubic Hermite interpolant through g_t and dg_t/dt = -K_t x4 at its two ends
      (sampled at 33 points); if it comes within 1e-3 (M_s + M_u) g (about 0.04 mm of tyre
      deflection) of the switch, the piece is redone with solve_ivp(method="LSODA") and a
      terminal event g_t = 0 in the direction that leaves the mode; at the event the mode
      switches and LSODA restarts from the event state. A mode is chosen at every restart from
      the sign of g_t (or, at g_t = 0, from the sign of dg_t/dt).
    - Radau (check): the same event as a terminal solve_ivp event in its event loop.
* Spool: with u constant over a step, x6' = (k u - x6)/tau is linear and monotone towards k u,
  so the hard-stopped spool is known in closed form,
      x6(t) = clip(k u + (x6(t0) - k u) exp(-(t - t0)/tau), -x6_max, x6_max),
  (once the free trajectory reaches the stop it would keep pushing outward, so it is held there).
  The primary method ("lsoda") uses this closed form and integrates only x1..x5; the time at
  which the spool reaches the stop is computed and the integrator restarted there (kink).
  The check method ("radau") integrates x6 as an ODE state with the hard stop as a terminal
  event plus a clamped derivative, so the closed form is cross-checked too.
* sqrt damper: its local eigenvalue C_n (1/M_s + 1/M_u) / (2 sqrt|dv|) ~ 564/sqrt|dv| 1/s is
  unbounded near dv = 0, so only implicit/stiff methods with an analytic Jacobian are used.
  The right-hand side is exact; only the Jacobian entry 1/(2 sqrt|dv|) is bounded (|dv| is
  floored at 1e-12 m/s there), which affects Newton convergence, not the solution.
  The pressure orifice law has the same sqrt behaviour near x5 = +-P_s and is treated alike.
* Primary method: scipy.integrate.ode("lsoda") (ODEPACK, Fortran) with the analytic Jacobian,
  rtol 1e-10, absolute tolerances 1e-13 m, 1e-11 m/s, 1e-4 Pa. The velocity atol matters: at
  1e-13 m/s LSODA (and VODE) chatter around dv = 0 while the forces are tiny (start from rest,
  pressure reversals), where dv is ~1e-14 m/s and the Jacobian of sqrt|dv| sends Newton from dv
  to about -dv; at 1e-11 m/s that noise stays below the tolerance and the cost is normal.
  Check method: scipy solve_ivp "Radau" (pure Python implicit Runge-Kutta, order 5) with the
  analytic Jacobian; far too slow for the test suite (7 min for the passive 10 s run).

Self-agreement measured (numpy 2.4.6, scipy 1.17.1, 1 ms communication step), against the FMU
test bounds of 1e-5 m (body position), 0.5 % (RMS body acceleration), 0.5 % (pressure / peak):
    passive paper-bump, 10 s:   LSODA 1e-10 vs Radau 1e-10: max|dx1| 8.5e-10 m, RMS acc 3.8e-8
                                LSODA 1e-10 vs LSODA 1e-12: max|dx1| 6.5e-10 m (0-2.5 s), 1.3e-8
    active open loop 5 sin(2 pi 1.5 t) mA, 10 s:
                                LSODA 1e-10 vs Radau 1e-10: max|dx1| 1.1e-10 m, RMS acc 6.9e-8,
                                                            pressure 2.0e-9 of peak
                                LSODA 1e-10 vs LSODA 1e-12: 6.2e-11 m, 1.9e-8, 1.6e-9
                                LSODA 1e-10 vs atol x0.1:   9.8e-11 m, 5.8e-8, 1.1e-9
    saturating spool 15 sin(2 pi 1.5 t) mA, 3 s (closed-form spool vs integrated spool with
    hard-stop events):          LSODA vs Radau: max|dx1| 8.0e-11 m, RMS acc 6.5e-8,
                                pressure 1.4e-9 of peak, max|dx6| 1.7e-16 m
  (test_reference_self_agreement re-checks short pieces of this on every run.)
    wheel lift-off, passive, road dropping 9 cm along a 4 ms ramp at 0.5 s, 1 ms steps
    (tests/python/test_tyre_lift_off.py):
                                LSODA 1e-10 vs Radau 1e-10 (both with contact events), 1.2 s:
                                max|dx1|, |dx2| 1.6e-10 m, the 4 switch times within 1e-8 s
                                LSODA 1e-10 vs LSODA 1e-12 / atol x0.1, 2 s (8 switches):
                                9.4e-10 m
                                free fall while airborne: d(M_s x3 + M_u x4)/dt = -(M_s+M_u) g
                                to 9e-13 relative
  Runtime of the primary method on 2 cores: passive 10 s / 1 ms ~1-2.5 s, active 10 s / 1 ms
  ~7-15 s (one restart per step, since the current changes every step).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, asdict

import numpy as np
from scipy.integrate import ode, solve_ivp

G = 9.80665  # standard gravity [m/s^2], spec section 2 (tyre contact)

OUTPUT_NAMES = (
    "body.position",
    "body.velocity",
    "body.acceleration",
    "wheel.position",
    "wheel.velocity",
    "actuator.pressure",
    "actuator.force",
    "valve.position",
    "suspension.deflection",
    "tyre.deflection",
)


@dataclass
class PlantParams:
    """Plant parameters, named like the FMU's parameters, defaults from spec section 2."""

    sprung_mass: float = 443.0  # M_s [kg]
    unsprung_mass: float = 40.0  # M_u [kg]
    spring_linear_stiffness: float = 14671.0  # K_l [N/m]
    spring_cubic_stiffness: float = 100000.0  # K_n [N/m^3]
    damper_linear_coefficient: float = 100.0  # C_l [N s/m]
    damper_asymmetric_coefficient: float = 220.0  # C_s [N s/m]
    damper_sqrt_coefficient: float = 41400.0  # C_n [N (s/m)^0.5]
    tyre_stiffness: float = 124660.0  # K_t [N/m]
    travel_limit: float = 0.08  # x_b [m]
    bump_stop_stiffness: float = 1.0e6  # k_bs [N/m]
    piston_area: float = 3.35e-4  # A [m^2]
    hydraulic_stiffness: float = 4.515e13  # alpha [N/m^5]
    leakage_coefficient: float = 1.0  # beta [1/s]
    flow_gain: float = 1.545e9  # gamma [N/(m^2.5 kg^0.5)]
    supply_pressure: float = 10342500.0  # P_s [Pa]
    spool_time_constant: float = 1.0 / 30.0  # tau [s]
    valve_gain: float = 1.0e-3  # k [m/mA]
    spool_limit: float = 0.01  # x6_max [m]
    hydraulic_scale: float = 1.0  # theta [-]
    actuator_enabled: bool = True
    tyre_lift_off: bool = True  # unilateral tyre (spec section 2); False: linear tyre
    initial_body_position: float = 0.0
    initial_wheel_position: float = 0.0
    initial_body_velocity: float = 0.0
    initial_wheel_velocity: float = 0.0
    initial_pressure: float = 0.0
    initial_spool_position: float = 0.0

    def replace(self, **kw) -> "PlantParams":
        d = asdict(self)
        for key in kw:
            if key not in d:
                raise KeyError(f"unknown plant parameter {key!r}")
        d.update(kw)
        return PlantParams(**d)

    @staticmethod
    def names():
        """The Real parameters and `actuator_enabled` (the names the fmpy interface tests take
        as Real parameters after removing actuator_enabled); `tyre_lift_off`, a later Boolean,
        is in boolean_names() and all_names() only."""
        return [f.name for f in fields(PlantParams) if f.name != "tyre_lift_off"]

    @staticmethod
    def boolean_names():
        return ["actuator_enabled", "tyre_lift_off"]

    @staticmethod
    def all_names():
        return [f.name for f in fields(PlantParams)]

    @property
    def static_tyre_load(self) -> float:
        """(M_s + M_u) g [N]: the weight the tyre carries at equilibrium."""
        return (self.sprung_mass + self.unsprung_mass) * G


# --------------------------------------------------------------------------------------------
# Road (spec section 4)
# --------------------------------------------------------------------------------------------
PAPER_BUMP_A0 = 0.02
PAPER_BUMP_B0 = 0.3
PAPER_BUMP_WINDOWS = ((0.2, 0.75), (1.5, 2.1))


def paper_bump(t):
    """paper-bump road: r = a0 (1 - sin(b0 pi t)) for 0.2 < t < 0.75 or 1.5 < t < 2.1, else 0.

    Open windows: r is 0 exactly at the window edges (the value right at a discontinuity is the
    value outside the window)."""
    t = np.asarray(t, dtype=float)
    inside = np.zeros(t.shape, dtype=bool)
    for lo, hi in PAPER_BUMP_WINDOWS:
        inside |= (t > lo) & (t < hi)
    r = np.where(inside, PAPER_BUMP_A0 * (1.0 - np.sin(PAPER_BUMP_B0 * np.pi * t)), 0.0)
    return r if r.ndim else float(r)


def paper_bump_limits():
    """(time, value just before, value just after) for every discontinuity of paper-bump."""
    out = []
    for lo, hi in PAPER_BUMP_WINDOWS:
        out.append((lo, 0.0, PAPER_BUMP_A0 * (1.0 - math.sin(PAPER_BUMP_B0 * math.pi * lo))))
        out.append((hi, PAPER_BUMP_A0 * (1.0 - math.sin(PAPER_BUMP_B0 * math.pi * hi)), 0.0))
    return out


# --------------------------------------------------------------------------------------------
# Model equations
# --------------------------------------------------------------------------------------------
_DV_FLOOR = 1e-12  # floor of |dv| in the Jacobian only [m/s]
_W_FLOOR = 1e-3  # floor of |P_s - sgn(x6) x5| in the Jacobian only [Pa]


def _sgn(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


class _Model:
    """Right-hand side, Jacobian and outputs for one parameter set (plain floats for speed)."""

    def __init__(self, p: PlantParams):
        self.p = p
        self.Ms = float(p.sprung_mass)
        self.Mu = float(p.unsprung_mass)
        self.Kl = float(p.spring_linear_stiffness)
        self.Kn = float(p.spring_cubic_stiffness)
        self.Cl = float(p.damper_linear_coefficient)
        self.Cs = float(p.damper_asymmetric_coefficient)
        self.Cn = float(p.damper_sqrt_coefficient)
        self.Kt = float(p.tyre_stiffness)
        self.xb = float(p.travel_limit)
        self.kbs = float(p.bump_stop_stiffness)
        self.A = float(p.piston_area)
        self.alpha = float(p.hydraulic_stiffness)
        self.beta = float(p.leakage_coefficient)
        self.gamma = float(p.flow_gain)
        self.Ps = float(p.supply_pressure)
        self.tau = float(p.spool_time_constant)
        self.kv = float(p.valve_gain)
        self.x6max = float(p.spool_limit)
        self.theta = float(p.hydraulic_scale)
        self.active = bool(p.actuator_enabled)
        self.lift_off = bool(p.tyre_lift_off)
        self.W = (self.Ms + self.Mu) * G  # static tyre load [N]

    def tyre_force(self, x2, r):
        """F_t on the wheel (continuous in x2; kink at the lift-off point when lift-off)."""
        f = self.Kt * (r - x2)
        if self.lift_off and f < -self.W:
            return -self.W
        return f

    def tyre_switch(self, x2, r):
        """g_t = K_t (r - x2) + (M_s + M_u) g: > 0 on the road, < 0 airborne."""
        return self.Kt * (r - x2) + self.W

    def mode_at(self, x2, x4, r):
        """True (on the road) or False (airborne) for a restart at this state."""
        if not self.lift_off:
            return True
        g = self.tyre_switch(x2, r)
        if g != 0.0:
            return bool(g > 0.0)
        return bool(-self.Kt * x4 >= 0.0)

    # passive suspension force on the body and its partial derivatives
    def fp(self, d, dv):
        f = -self.Kl * d - self.Kn * d * d * d + self.Cl * dv + self.Cs * abs(dv)
        if dv != 0.0:
            f += self.Cn * math.sqrt(abs(dv)) * (1.0 if dv > 0.0 else -1.0)
        if d > self.xb:
            f -= self.kbs * (d - self.xb)
        elif d < -self.xb:
            f -= self.kbs * (d + self.xb)
        return f

    def fp_jac(self, d, dv):
        dfdd = -self.Kl - 3.0 * self.Kn * d * d
        if d > self.xb or d < -self.xb:
            dfdd -= self.kbs
        adv = abs(dv)
        dfdv = self.Cl + self.Cs * _sgn(dv) + self.Cn / (2.0 * math.sqrt(max(adv, _DV_FLOOR)))
        return dfdd, dfdv

    def flow(self, x5, x6):
        if x6 == 0.0:
            return 0.0
        w = self.Ps - (1.0 if x6 > 0.0 else -1.0) * x5
        return x6 * math.sqrt(abs(w)) * _sgn(w)

    def flow_jac(self, x5, x6):
        """(dq/dx5, dq/dx6)."""
        if x6 == 0.0:
            w = self.Ps
            return 0.0, math.sqrt(abs(w))
        w = self.Ps - (1.0 if x6 > 0.0 else -1.0) * x5
        dq5 = -abs(x6) / (2.0 * math.sqrt(max(abs(w), _W_FLOOR)))
        dq6 = math.sqrt(abs(w)) * _sgn(w)
        return dq5, dq6

    def spool(self, t, seg):
        """closed-form hard-stopped spool position in a segment (t0, x60, ku)."""
        t0, x60, ku = seg
        x6 = ku + (x60 - ku) * math.exp(-(t - t0) / self.tau)
        m = self.x6max
        return m if x6 > m else (-m if x6 < -m else x6)

    def spool_hit_time(self, seg):
        """time at which the free spool trajectory of a segment reaches the stop (or None)."""
        t0, x60, ku = seg
        m = self.x6max
        if ku > m and x60 < m:
            return t0 + self.tau * math.log((x60 - ku) / (m - ku))
        if ku < -m and x60 > -m:
            return t0 + self.tau * math.log((x60 - ku) / (-m - ku))
        return None

    def acc_body(self, y):
        x1, x2, x3, x4 = y[0], y[1], y[2], y[3]
        x5 = y[4] if (self.active and len(y) > 4) else 0.0
        return (self.fp(x1 - x2, x4 - x3) + self.A * x5) / self.Ms

    def energy(self, x1, x2, x3, x4, r=0.0):
        """mechanical energy: kinetic + springs (linear, cubic) + tyre + bump stop.

        The tyre's potential is that of its force: 0.5 K_t (x2 - r)^2 on the road; with
        lift-off, beyond the lift-off point delta0 = (M_s + M_u) g / K_t it grows linearly,
        0.5 K_t delta0^2 + (M_s + M_u) g (x2 - r - delta0)."""
        d = np.asarray(x1) - np.asarray(x2)
        over = np.maximum(np.abs(d) - self.xb, 0.0)
        td = np.asarray(x2, dtype=float) - r
        tyre = 0.5 * self.Kt * td**2
        if self.lift_off:
            d0 = self.W / self.Kt
            tyre = np.where(td > d0, 0.5 * self.Kt * d0**2 + self.W * (td - d0), tyre)
        return (
            0.5 * self.Ms * np.asarray(x3) ** 2
            + 0.5 * self.Mu * np.asarray(x4) ** 2
            + 0.5 * self.Kl * d**2
            + 0.25 * self.Kn * d**4
            + tyre
            + 0.5 * self.kbs * over**2
        )


def energy_from_outputs(params: PlantParams, out: dict, r=0.0):
    """Mechanical energy at every communication point from the FMU-style output dict."""
    m = _Model(params)
    return m.energy(out["body.position"], out["wheel.position"], out["body.velocity"],
                    out["wheel.velocity"], r)


# --------------------------------------------------------------------------------------------
# Integrators
# --------------------------------------------------------------------------------------------
def _initial_state(p: PlantParams):
    y = [p.initial_body_position, p.initial_wheel_position, p.initial_body_velocity,
         p.initial_wheel_velocity]
    if p.actuator_enabled:
        x6 = min(max(p.initial_spool_position, -p.spool_limit), p.spool_limit)
        y += [p.initial_pressure, x6]
    else:
        y += [0.0, 0.0]
    return [float(v) for v in y]


# absolute tolerances at atol_scale = 1: positions [m], velocities [m/s], pressure [Pa], spool [m]
_ATOL = (1e-13, 1e-13, 1e-11, 1e-11, 1e-4, 1e-15)


def _atol(n, scale=1.0):
    return scale * np.array(_ATOL[:n])


# cubic Hermite basis on [0, 1] at 33 points, for the sign check of the tyre switching function
_S = np.linspace(0.0, 1.0, 33)
_H00 = 2 * _S**3 - 3 * _S**2 + 1
_H10 = _S**3 - 2 * _S**2 + _S
_H01 = -2 * _S**3 + 3 * _S**2
_H11 = _S**3 - _S**2
# a piece whose interpolated g_t comes within this fraction of (M_s + M_u) g of the switch is
# redone with event location
_CONTACT_MARGIN = 1e-3


class _LsodaIntegrator:
    """ODEPACK LSODA with analytic Jacobian; spool in closed form; x1..x4(+x5) integrated;
    the tyre contact as a hybrid mode with located switches (module docstring)."""

    def __init__(self, m: _Model, rtol: float, atol_scale: float):
        self.m = m
        self.rtol = rtol
        self.atol = _atol(5 if m.active else 4, atol_scale)
        self.n = 5 if m.active else 4
        self.seg = (0.0, 0.0, 0.0)
        self.r = 0.0
        self.solver = None
        self.contact = True  # on the road (F_t = K_t (r - x2)); False: airborne (F_t = -W)
        self.switches = []  # (time, True for touch-down / False for lift-off)
        self.redone = 0  # pieces redone with event location

    def _ft(self, x2):
        return self.m.Kt * (self.r - x2) if self.contact else -self.m.W

    def _f(self, t, y):
        m = self.m
        x1, x2, x3, x4 = y[0], y[1], y[2], y[3]
        f = m.fp(x1 - x2, x4 - x3)
        ft = self._ft(x2)
        if self.n == 5:
            x5 = y[4]
            x6 = m.spool(t, self.seg)
            fa = m.A * x5
            return [x3, x4, (f + fa) / m.Ms, (-f + ft - fa) / m.Mu,
                    m.theta * (-m.beta * x5 - m.alpha * m.A * (x3 - x4) + m.gamma * m.flow(x5, x6))]
        return [x3, x4, f / m.Ms, (-f + ft) / m.Mu]

    def _j(self, t, y):
        m = self.m
        x1, x2, x3, x4 = y[0], y[1], y[2], y[3]
        dd, dv = m.fp_jac(x1 - x2, x4 - x3)
        kt = m.Kt if self.contact else 0.0
        n = self.n
        J = np.zeros((n, n))
        J[0, 2] = 1.0
        J[1, 3] = 1.0
        # dF/dx1 = dd, dF/dx2 = -dd, dF/dx3 = -dv, dF/dx4 = dv
        J[2, 0], J[2, 1], J[2, 2], J[2, 3] = dd / m.Ms, -dd / m.Ms, -dv / m.Ms, dv / m.Ms
        J[3, 0], J[3, 1], J[3, 2], J[3, 3] = (-dd / m.Mu, (dd - kt) / m.Mu, dv / m.Mu,
                                              -dv / m.Mu)
        if n == 5:
            x6 = m.spool(t, self.seg)
            dq5, _ = m.flow_jac(y[4], x6)
            J[2, 4] = m.A / m.Ms
            J[3, 4] = -m.A / m.Mu
            J[4, 2] = -m.theta * m.alpha * m.A
            J[4, 3] = m.theta * m.alpha * m.A
            J[4, 4] = m.theta * (-m.beta + m.gamma * dq5)
        return J

    def restart(self, t, y, contact=None):
        """Restart at (t, y); the contact mode from the state unless given."""
        if contact is None:
            contact = self.m.mode_at(y[1], y[3], self.r)
            if bool(contact) != self.contact:  # switched by an input change at a point
                self.switches.append((t, bool(contact)))
        self.contact = bool(contact)
        s = ode(self._f, self._j)
        s.set_integrator("lsoda", rtol=self.rtol, atol=self.atol, nsteps=10**6,
                         max_order_ns=12, max_order_s=5)
        s.set_initial_value(list(y[: self.n]), t)
        self.solver = s

    def _piece_ok(self, t0, y0, t1, y1):
        """True when the cubic Hermite interpolant of g_t over [t0, t1] stays on the mode's
        side of the switch with margin (or when the tyre is linear)."""
        m = self.m
        if not m.lift_off:
            return True
        h = t1 - t0
        g0, g1 = m.tyre_switch(y0[1], self.r), m.tyre_switch(y1[1], self.r)
        d0, d1 = -m.Kt * y0[3] * h, -m.Kt * y1[3] * h
        p = g0 * _H00 + d0 * _H10 + g1 * _H01 + d1 * _H11
        margin = _CONTACT_MARGIN * m.W
        return bool(p.min() > margin) if self.contact else bool(p.max() < -margin)

    def _locate(self, t0, y0, t1):
        """[t0, t1] again with solve_ivp LSODA and a terminal event where g_t leaves the
        mode's side: (t, y, switched)."""
        m = self.m

        def leave(t, y):
            return m.Kt * (self.r - y[1]) + m.W
        leave.terminal = True
        leave.direction = -1.0 if self.contact else 1.0
        sol = solve_ivp(self._f, (t0, t1), np.asarray(y0, dtype=float), method="LSODA",
                        jac=self._j, rtol=self.rtol, atol=self.atol, events=[leave])
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp LSODA failed at t={sol.t[-1]}: {sol.message}")
        if sol.status == 1:
            return float(sol.t_events[0][0]), [float(v) for v in sol.y_events[0][0]], True
        return t1, [float(v) for v in sol.y[:, -1]], False

    def advance(self, t1):
        s = self.solver
        switches = 0
        while s.t < t1:
            t0, y0 = s.t, list(s.y)
            hit = self.m.spool_hit_time(self.seg) if self.n == 5 else None
            tend = hit if (hit is not None and t0 < hit < t1) else t1
            s.integrate(tend)
            if not s.successful():
                raise RuntimeError(f"lsoda failed at t={s.t}")
            if not self._piece_ok(t0, y0, tend, s.y):
                self.redone += 1
                te, ye, switched = self._locate(t0, y0, tend)
                if switched:
                    switches += 1
                    if switches > 1000:
                        raise RuntimeError(f"tyre contact chatters near t={te}")
                    self.switches.append((te, not self.contact))
                    self.restart(te, ye, contact=not self.contact)
                    s = self.solver
                    continue
            if tend < t1:  # the spool reached its stop: kink, restart there
                self.restart(tend, s.y, contact=self.contact)
                s = self.solver
        y = list(s.y)
        if self.n == 5:
            y.append(self.m.spool(t1, self.seg))
        else:
            y += [0.0, 0.0]
        return y


class _RadauIntegrator:
    """solve_ivp Radau with analytic Jacobian; x6 integrated as a state with a hard stop; the
    tyre contact switches as terminal events."""

    def __init__(self, m: _Model, rtol: float, atol_scale: float):
        self.m = m
        self.rtol = rtol
        self.atol = _atol(6 if m.active else 4, atol_scale)
        self.n = 6 if m.active else 4
        self.r = 0.0
        self.u = 0.0
        self.t = 0.0
        self.y = None
        self.stopped = 0  # +1 / -1 while held at the stop, 0 otherwise
        self.contact = True
        self.switches = []

    def _f(self, t, y):
        m = self.m
        x1, x2, x3, x4 = y[0], y[1], y[2], y[3]
        f = m.fp(x1 - x2, x4 - x3)
        ft = m.Kt * (self.r - x2) if self.contact else -m.W
        if self.n == 6:
            x5, x6 = y[4], y[5]
            if self.stopped:
                x6 = self.stopped * m.x6max
            fa = m.A * x5
            dx6 = 0.0 if self.stopped else (m.kv * self.u - x6) / m.tau
            return np.array([x3, x4, (f + fa) / m.Ms, (-f + ft - fa) / m.Mu,
                             m.theta * (-m.beta * x5 - m.alpha * m.A * (x3 - x4)
                                        + m.gamma * m.flow(x5, x6)), dx6])
        return np.array([x3, x4, f / m.Ms, (-f + ft) / m.Mu])

    def _j(self, t, y):
        m = self.m
        x1, x2, x3, x4 = y[0], y[1], y[2], y[3]
        dd, dv = m.fp_jac(x1 - x2, x4 - x3)
        kt = m.Kt if self.contact else 0.0
        n = self.n
        J = np.zeros((n, n))
        J[0, 2] = 1.0
        J[1, 3] = 1.0
        J[2, 0], J[2, 1], J[2, 2], J[2, 3] = dd / m.Ms, -dd / m.Ms, -dv / m.Ms, dv / m.Ms
        J[3, 0], J[3, 1], J[3, 2], J[3, 3] = (-dd / m.Mu, (dd - kt) / m.Mu, dv / m.Mu,
                                              -dv / m.Mu)
        if n == 6:
            x6 = self.stopped * m.x6max if self.stopped else y[5]
            dq5, dq6 = m.flow_jac(y[4], x6)
            J[2, 4] = m.A / m.Ms
            J[3, 4] = -m.A / m.Mu
            J[4, 2] = -m.theta * m.alpha * m.A
            J[4, 3] = m.theta * m.alpha * m.A
            J[4, 4] = m.theta * (-m.beta + m.gamma * dq5)
            if not self.stopped:
                J[4, 5] = m.theta * m.gamma * dq6
                J[5, 5] = -1.0 / m.tau
        return J

    def restart(self, t, y):
        self.t = t
        self.y = np.array(y[: self.n], dtype=float)
        contact = self.m.mode_at(self.y[1], self.y[3], self.r)
        if contact != self.contact:  # switched by an input change at a point
            self.switches.append((t, contact))
        self.contact = contact
        self._update_stop()

    def _update_stop(self):
        if self.n != 6:
            return
        m = self.m
        x6 = self.y[5]
        push = m.kv * self.u - x6
        if x6 >= m.x6max and push > 0.0:
            self.stopped = 1
        elif x6 <= -m.x6max and push < 0.0:
            self.stopped = -1
        else:
            self.stopped = 0
        if self.stopped:
            self.y[5] = self.stopped * m.x6max

    def advance(self, t1):
        m = self.m
        switches = 0
        while self.t < t1:
            events = []
            if self.n == 6 and not self.stopped:
                def hit_hi(t, y):
                    return y[5] - m.x6max
                hit_hi.terminal, hit_hi.direction = True, 1

                def hit_lo(t, y):
                    return y[5] + m.x6max
                hit_lo.terminal, hit_lo.direction = True, -1
                events += [hit_hi, hit_lo]
            if m.lift_off:
                def leave(t, y):
                    return m.Kt * (self.r - y[1]) + m.W
                leave.terminal = True
                leave.direction = -1.0 if self.contact else 1.0
                events.append(leave)
            sol = solve_ivp(self._f, (self.t, t1), self.y, method="Radau", jac=self._j,
                            rtol=self.rtol, atol=self.atol, events=events or None)
            if sol.status < 0:
                raise RuntimeError(sol.message)
            self.t = float(sol.t[-1])
            self.y = sol.y[:, -1].copy()
            if sol.status == 1:
                fired = [ev for ev, te in zip(events, sol.t_events) if len(te)]
                if fired and fired[0].__name__ == "leave":
                    switches += 1
                    if switches > 1000:
                        raise RuntimeError(f"tyre contact chatters near t={self.t}")
                    self.contact = not self.contact
                    self.switches.append((self.t, self.contact))
                else:  # spool reached the stop
                    if self.y[5] > 0:
                        self.y[5] = m.x6max
                    else:
                        self.y[5] = -m.x6max
                    self._update_stop()
            if sol.status == 0:
                self.t = t1
        y = list(self.y)
        if self.n == 4:
            y += [0.0, 0.0]
        return y


def simulate(t, r, u=None, params: PlantParams | None = None, method: str = "lsoda",
             rtol: float = 1e-10, atol_scale: float = 1.0):
    """Integrate the plant over communication points t[0..N] with inputs held over each step.

    r[k], u[k] (k = 0..N-1, extra trailing entries ignored) are the road elevation [m] and valve
    current [mA] set at t[k] and held over [t[k], t[k+1]). Returns a dict with "time" and the FMU's
    output names, each sampled at t[0..N], evaluated like the FMU's outputs read right after
    doStep (i.e. before the next inputs are set: tyre.deflection at t[k+1] uses r[k]).
    """
    p = params or PlantParams()
    m = _Model(p)
    t = np.asarray(t, dtype=float)
    N = len(t) - 1
    r = np.asarray(r, dtype=float)
    u = np.zeros(N + 1) if u is None else np.asarray(u, dtype=float)
    if len(r) < N or len(u) < N:
        raise ValueError("need one input sample per communication step")

    if method == "lsoda":
        integ = _LsodaIntegrator(m, rtol, atol_scale)
    elif method == "radau":
        integ = _RadauIntegrator(m, rtol, atol_scale)
    else:
        raise ValueError(method)

    Y = np.empty((N + 1, 6))
    R = np.empty(N + 1)
    y = _initial_state(p)
    Y[0] = y
    R[0] = r[0] if N > 0 else (r[0] if len(r) else 0.0)
    last = None
    for k in range(N):
        rk = float(r[k])
        uk = float(u[k]) if m.active else 0.0
        if last is None or (rk, uk) != last:
            # input changed: restart the integrator at t_k with the new held inputs
            integ.r = rk
            if isinstance(integ, _LsodaIntegrator):
                integ.seg = (float(t[k]), y[5], m.kv * uk)
            else:
                integ.u = uk
            integ.restart(float(t[k]), y)
            last = (rk, uk)
        y = integ.advance(float(t[k + 1]))
        Y[k + 1] = y
        R[k + 1] = rk
    out = outputs_from_states(m, t, Y, R)
    # located tyre contact switches: (time, True at touch-down / False at lift-off)
    out["tyre_switches"] = list(integ.switches)
    return out


def outputs_from_states(m: _Model, t, Y, R):
    acc = np.array([m.acc_body(row) for row in Y])
    x5 = Y[:, 4] if m.active else np.zeros(len(t))
    x6 = Y[:, 5] if m.active else np.zeros(len(t))
    ft = m.Kt * (np.asarray(R, dtype=float) - Y[:, 1])
    if m.lift_off:
        ft = np.maximum(ft, -m.W)
    return {
        "time": np.asarray(t, dtype=float),
        "body.position": Y[:, 0].copy(),
        "body.velocity": Y[:, 2].copy(),
        "body.acceleration": acc,
        "wheel.position": Y[:, 1].copy(),
        "wheel.velocity": Y[:, 3].copy(),
        "actuator.pressure": x5.copy(),
        "actuator.force": m.A * x5,
        "valve.position": x6.copy(),
        "suspension.deflection": Y[:, 0] - Y[:, 1],
        "tyre.deflection": Y[:, 1] - R,
        "tyre.force": ft,
        "tyre.dynamic_load_ratio": ft / m.W,
    }


# --------------------------------------------------------------------------------------------
# Scenarios used by the tests
# --------------------------------------------------------------------------------------------
def time_grid(stop_time: float, step: float):
    n = int(round(stop_time / step))
    return np.arange(n + 1) * step


def passive_paper_bump_inputs(stop_time=10.0, step=1e-3):
    t = time_grid(stop_time, step)
    return t, paper_bump(t), np.zeros(len(t))


def active_open_loop_inputs(stop_time=10.0, step=1e-3, amplitude=5.0, freq=1.5):
    t = time_grid(stop_time, step)
    return t, np.zeros(len(t)), amplitude * np.sin(2.0 * np.pi * freq * t)


def linear_state_matrix(p: PlantParams):
    """4x4 state matrix of the linear passive part (K_n = C_s = C_n = 0, no bump stop),
    state (x1, x2, x3, x4); also returns the mass, damping and stiffness matrices."""
    Ms, Mu = p.sprung_mass, p.unsprung_mass
    Kl, Kt, Cl = p.spring_linear_stiffness, p.tyre_stiffness, p.damper_linear_coefficient
    M = np.diag([Ms, Mu])
    K = np.array([[Kl, -Kl], [-Kl, Kl + Kt]])
    C = Cl * np.array([[1.0, -1.0], [-1.0, 1.0]])
    Minv = np.linalg.inv(M)
    Amat = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])
    return Amat, M, C, K


def compare(a: dict, b: dict):
    """figures used by the tests: max |body.position| error, RMS acc ratio, pressure error."""
    e_x1 = float(np.max(np.abs(a["body.position"] - b["body.position"])))
    rms_a = float(np.sqrt(np.mean(a["body.acceleration"] ** 2)))
    rms_b = float(np.sqrt(np.mean(b["body.acceleration"] ** 2)))
    peak_p = float(np.max(np.abs(b["actuator.pressure"])))
    e_p = float(np.max(np.abs(a["actuator.pressure"] - b["actuator.pressure"])))
    return {
        "max_abs_body_position_error": e_x1,
        "rms_acc_a": rms_a,
        "rms_acc_b": rms_b,
        "rms_acc_rel_diff": abs(rms_a - rms_b) / rms_b if rms_b > 0 else abs(rms_a),
        "max_abs_pressure_error": e_p,
        "pressure_peak": peak_p,
        "pressure_error_rel_peak": e_p / peak_p if peak_p > 0 else e_p,
        "max_abs_wheel_position_error": float(np.max(np.abs(a["wheel.position"]
                                                            - b["wheel.position"]))),
    }


def validate_reference(stop_time=10.0, step=1e-3):
    """Run the primary and check methods on the test scenarios and return their agreement
    (slow: the pure-Python Radau check takes several minutes for 10 s)."""
    import time as _time
    res = {}
    for name, (t, r, u), p in (
        ("passive paper-bump", passive_paper_bump_inputs(stop_time, step),
         PlantParams(actuator_enabled=False)),
        ("active open loop", active_open_loop_inputs(stop_time, step), PlantParams()),
    ):
        t0 = _time.perf_counter()
        a = simulate(t, r, u, p, method="lsoda", rtol=1e-10)
        t1 = _time.perf_counter()
        b = simulate(t, r, u, p, method="radau", rtol=1e-10)
        t2 = _time.perf_counter()
        c = simulate(t, r, u, p, method="lsoda", rtol=1e-12)
        t3 = _time.perf_counter()
        res[name] = {"lsoda1e-10_vs_radau1e-10": compare(a, b),
                     "lsoda1e-10_vs_lsoda1e-12": compare(a, c),
                     "runtime_s": (t1 - t0, t2 - t1, t3 - t2)}
    return res


if __name__ == "__main__":
    import pprint
    pprint.pprint(validate_reference())
