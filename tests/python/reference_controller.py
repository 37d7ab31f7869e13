"""Independent Python reference of the `FuzzySmcController` FMU (test oracle).

Written from the normative model specification (docs/model.md, sections 2 and 3) and the
owner's implementation notes, not from the Rust code. Only the variable *names* were taken from
modelDescription/FuzzySmcController.xml; every default value below is transcribed from the spec.

Signals (spec section 1): x1 body position, x2 wheel position, x3 body velocity, x4 wheel
velocity, x5 load pressure P_p, x6 spool position; d = x1 - x2, dv = x4 - x3.

Outer loop (Takagi-Sugeno fuzzy sliding mode, spec section 3):

    s       = c1 x1 + c2 x2 + c3 x3 + x4
    lambda_i: grid partition over the centres d_1 < ... < d_R (rule 1 is 1 below d_1, rule R is
              1 above d_R, rule i is a triangle 1 at d_i and 0 at d_{i-1}, d_{i+1})
    K_i     = K_l + 3 K_n (linearisation_deflection_i)^2
    G_i     = -K_i d + C_l dv + C_s |dv| [+ C_n sqrt|dv| sgn dv  when cancel_sqrt_damper]
    sigma   = sgn(s)  or  sat(s/phi)
    A v_c   = -sum lambda_i G_i
              - (M_s M_u / (c3 M_u - M_s)) (eta (c1 x3 + c2 x4 - K_t x2 / M_u) + W sigma)
              (eta: equivalent-control weight in [0, 1]; 1 in the paper's law and in the
              `tuned` and `paper` presets, 0 in `comfort`)
    v_c     clipped to +-pressure_command_ratio P_s   (or v_c = command_override.pressure, clipped)

Inner loop (adaptive pressure tracking):

    d v_cf/dt      = omega_f (v_c - v_cf)
    e              = x5 - v_cf
    phi_m          = -beta x5 - alpha A (x3 - x4) + gamma q(x6, x5)
    q(x6, x5)      = x6 sqrt|P_s - sgn(x6) x5| sgn(P_s - sgn(x6) x5)
    w              = (beta x5 + alpha A (x3 - x4) + (d v_cf/dt - eps e) / theta_hat) / gamma
    d theta_hat/dt = e phi_m / rho, projected onto [theta_min, theta_max]
                     (theta_hat constant over a step whose v_c, x6_d or u saturate at its start,
                     when freeze_on_saturation)
    x6_d           = w sgn(P_s - sgn(w) x5) / sqrt(max(|P_s - sgn(w) x5|, 1e3)), clipped +-x6_max
    u              = x6_d / k    or    (x6c + tau k6 (x6_d - x6c)) / k,  x6c = clip(x6, +-x6_max)
    |u| <= u_max   when limit_current

Design check (sliding dynamics on s = 0, derived here, not copied from the spec)
------------------------------------------------------------------------------
On s = 0, x4 = -(c1 x1 + c2 x2 + c3 x3). With D = c3 M_u - M_s (wheel on the road),

    ds/dt = c1 x3 + c2 x4 + (D / (M_s M_u)) (F_p + A x5) - K_t (x2 - r) / M_u.

so with the passive terms cancelled, the law above gives
    ds/dt = (1 - eta) (c1 x3 + c2 x4 - K_t x2 / M_u) + K_t r / M_u - W sigma
(the spec's ds/dt = K_t r / M_u - W sigma at eta = 1). The design poles below are those of the
sliding dynamics of the surface itself (the equivalent control, eta = 1); with eta = 0 the law
is a bounded servo on s instead, whose poles are not these.

The equivalent control keeps ds/dt = 0 (r = 0), i.e.
F_p + A x5 = -(M_s M_u / D)(c1 x3 + c2 x4 - K_t x2 / M_u); with the linear passive terms
cancelled by the rule consequents (the spec's ds/dt = (K_t/M_u) r - W sigma) the body obeys
M_s dx3/dt = F_p + A x5, so with x4 eliminated

    dx1/dt = x3
    dx2/dt = -c1 x1 - c2 x2 - c3 x3
    dx3/dt = (M_u / D) (c1 c2 x1 + (c2^2 + K_t / M_u) x2 + (c2 c3 - c1) x3)

whose 3x3 matrix's eigenvalues (numpy.linalg.eigvals) are the design poles. The test file checks
them against numpy.roots of the spec's characteristic polynomial.

Numerics of advance()
---------------------
Over a step [t, t+h] the inputs, and hence v_c and phi_m, are held at their values at t. The
states (v_cf, theta_hat) are integrated with scipy.integrate.solve_ivp (DOP853, rtol 1e-12, atol
1e-12 times the state scales). The projection is handled as a hybrid system:
  * "free" segments integrate both states, with terminal events when theta_hat reaches a bound
    moving outward, and when e = x5 - v_cf crosses zero (where d theta_hat/dt changes sign, so
    theta_hat is monotone inside each segment and no excursion beyond a bound can hide inside a
    step);
  * "pinned" segments (theta_hat at a bound with e phi_m pointing outward) integrate v_cf only,
    with theta_hat held exactly at the bound, until e crosses zero (terminal event), after which
    a free segment resumes.
No closed-form solution is used.
"""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy.integrate import solve_ivp

__all__ = ["DEFAULTS", "ReferenceController", "INPUT_NAMES", "OUTPUT_NAMES", "DESIGN_NAMES"]

MAX_RULES = 7

# Presets (spec section 3, "Presets"), keyed by the governed name (custom.<name> / design.<name>).
COMFORT = {
    "surface_c1": 34490.0,
    "surface_c2": -40294.0,
    "surface_c3": 221.25,
    "reaching_gain": 1435.0,
    "switching_law": 2,  # boundaryLayer
    "boundary_layer": 4.353,
    "equivalent_control_weight": 0.0,
    "cancel_sqrt_damper": False,
    "compensate_spool_lag": True,
    "spool_lag_gain": 400.0,
    "limit_current": True,
    "current_limit": 20.0,
    "freeze_on_saturation": True,
    "estimate_min": 0.3,
    "estimate_max": 3.0,
}
TUNED = {
    "surface_c1": 291.13,
    "surface_c2": -213.78,
    "surface_c3": 51.19,
    "reaching_gain": 60.0,
    "switching_law": 2,  # boundaryLayer
    "boundary_layer": 0.5,
    "equivalent_control_weight": 1.0,
    "cancel_sqrt_damper": True,
    "compensate_spool_lag": True,
    "spool_lag_gain": 400.0,
    "limit_current": True,
    "current_limit": 20.0,
    "freeze_on_saturation": True,
    "estimate_min": 0.3,
    "estimate_max": 3.0,
}
PAPER = {
    "surface_c1": 1.0,
    "surface_c2": 6.0,
    "surface_c3": 8.0,
    "reaching_gain": 1.0,
    "switching_law": 1,  # sign
    "boundary_layer": 0.5,  # unused with sgn
    "equivalent_control_weight": 1.0,
    "cancel_sqrt_damper": False,
    "compensate_spool_lag": False,
    "spool_lag_gain": 400.0,  # unused
    "limit_current": False,
    "current_limit": 20.0,  # unused
    "freeze_on_saturation": False,
    "estimate_min": 0.1,
    "estimate_max": 10.0,
}
GOVERNED = tuple(COMFORT)
assert set(GOVERNED) == set(TUNED) == set(PAPER)
BOOL_GOVERNED = ("cancel_sqrt_damper", "compensate_spool_lag", "limit_current",
                 "freeze_on_saturation")

PRESET_VALUES = {"tuned": 1, "paper": 2, "custom": 3, "comfort": 4}
PRESETS = {1: TUNED, 2: PAPER, 4: COMFORT}
SWITCHING_VALUES = {"sign": 1, "boundaryLayer": 2}

_RULE_DEFAULTS = (-0.08, 0.0, 0.08, 0.16, 0.24, 0.32, 0.4)

# comfort is the default preset (spec section 3). The spec does not give the custom.* start
# values; as before they start at the default preset's values (now comfort).
DEFAULTS: dict[str, float | int | bool] = {"preset": 4}
DEFAULTS.update({f"custom.{k}": v for k, v in COMFORT.items()})
DEFAULTS.update({
    "adaptation.error_decay_rate": 150.0,
    "adaptation.rho": 1.0e14,
    "adaptation.initial_estimate": 0.5,
    "command_filter.bandwidth": 300.0,
    "pressure_command_ratio": 0.9,
    "reaching.road_bound": 0.0163,
    "command_override.enabled": False,
    "command_override.pressure": 0.0,
    "rules.count": 3,
})
for _i, _d in enumerate(_RULE_DEFAULTS, start=1):
    DEFAULTS[f"rule[{_i}].centre"] = _d
    DEFAULTS[f"rule[{_i}].linearisation_deflection"] = _d
DEFAULTS.update({
    "nominal.sprung_mass": 443.0,
    "nominal.unsprung_mass": 40.0,
    "nominal.spring_linear_stiffness": 14671.0,
    "nominal.spring_cubic_stiffness": 1.0e5,
    "nominal.damper_linear_coefficient": 100.0,
    "nominal.damper_asymmetric_coefficient": 220.0,
    "nominal.damper_sqrt_coefficient": 41400.0,
    "nominal.tyre_stiffness": 124660.0,
    "nominal.piston_area": 3.35e-4,
    "nominal.hydraulic_stiffness": 4.515e13,
    "nominal.leakage_coefficient": 1.0,
    "nominal.flow_gain": 1.545e9,
    "nominal.supply_pressure": 10342500.0,
    "nominal.spool_time_constant": 1.0 / 30.0,
    "nominal.valve_gain": 1.0e-3,
    "nominal.spool_limit": 0.01,
})
del _i, _d

_BOOL_PARAMS = {f"custom.{k}" for k in BOOL_GOVERNED} | {"command_override.enabled"}
_INT_PARAMS = {"preset", "custom.switching_law", "rules.count"}

INPUT_NAMES = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
               "actuator.pressure", "valve.position")
OUTPUT_NAMES = (
    "valve.current", "sliding.surface", "sliding.switching", "force.command",
    "pressure.command", "pressure.command_filtered", "pressure.command_rate",
    "pressure.tracking_error", "adaptation.estimate", "spool.command",
    "saturation.pressure_command", "saturation.spool_command", "saturation.current",
) + tuple(f"rule[{i}].weight" for i in range(1, MAX_RULES + 1))
DESIGN_NAMES = tuple(f"design.{k}" for k in GOVERNED) + tuple(
    f"design.pole[{i}].{part}" for i in range(1, 4) for part in ("real", "imaginary")
) + ("design.required_reaching_gain", "design.reaching_margin", "design.surface_stable")

# Floor of |P_s - sgn(w) x5| under the square root of the flow inversion (spec section 3).
PRESSURE_DROP_FLOOR = 1.0e3


def sgn(x: float) -> float:
    """Sign with sgn(0) = 0."""
    x = float(x)
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def sat(x: float) -> float:
    return min(1.0, max(-1.0, x))


def clip(x: float, limit: float) -> tuple[float, bool]:
    """Clip x to [-limit, limit]; the flag is true when x lies strictly beyond the limit."""
    if x > limit:
        return limit, True
    if x < -limit:
        return -limit, True
    return x, False


def _as_bool(name, value) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value in (0, 1):
        return bool(value)
    raise ValueError(f"{name} must be a Boolean, got {value!r}")


def _as_int(name, value, names=None) -> int:
    if isinstance(value, str) and names is not None and value in names:
        return names[value]
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        return int(value)
    raise ValueError(f"{name} must be an integer, got {value!r}")


def _as_real(name, value) -> float:
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def _pole_order(a: complex, b: complex) -> int:
    """Decreasing real part; equal real parts (to rounding) by decreasing imaginary part."""
    tol = 1e-9 * max(1.0, abs(a), abs(b))
    if abs(a.real - b.real) > tol:
        return -1 if a.real > b.real else 1
    if a.imag != b.imag:
        return -1 if a.imag > b.imag else 1
    return 0


def sliding_matrix(c1, c2, c3, M_s, M_u, K_t) -> np.ndarray:
    """Reduced-order dynamics of (x1, x2, x3) on s = 0 with the equivalent control (r = 0)."""
    D = c3 * M_u - M_s
    if D == 0.0:
        raise ValueError("c3 M_u - M_s = 0: the sliding surface has no equivalent control")
    return np.array([
        [0.0, 0.0, 1.0],
        [-c1, -c2, -c3],
        [c1 * c2 * M_u / D, (c2 * c2 * M_u + K_t) / D, (c2 * c3 - c1) * M_u / D],
    ])


class ReferenceController:
    """Sampled T-S fuzzy sliding-mode controller with adaptive inner loop (spec section 3)."""

    def __init__(self, params: dict | None = None):
        p = dict(DEFAULTS)
        for name, value in (params or {}).items():
            if name not in DEFAULTS:
                raise ValueError(f"unknown parameter {name!r}")
            p[name] = value
        # type normalisation
        for name in list(p):
            if name in _BOOL_PARAMS:
                p[name] = _as_bool(name, p[name])
            elif name == "preset":
                p[name] = _as_int(name, p[name], PRESET_VALUES)
            elif name == "custom.switching_law":
                p[name] = _as_int(name, p[name], SWITCHING_VALUES)
            elif name in _INT_PARAMS:
                p[name] = _as_int(name, p[name])
            else:
                p[name] = _as_real(name, p[name])
        self.params = p

        preset = p["preset"]
        if preset in PRESETS:
            eff = dict(PRESETS[preset])
        elif preset == 3:
            eff = {k: p[f"custom.{k}"] for k in GOVERNED}
        else:
            raise ValueError(f"preset must be 1 (tuned), 2 (paper), 3 (custom) or 4 (comfort), "
                             f"got {preset}")
        if not 0.0 <= float(eff["equivalent_control_weight"]) <= 1.0:
            raise ValueError(f"equivalent_control_weight must be in [0, 1], "
                             f"got {eff['equivalent_control_weight']}")
        if eff["switching_law"] not in (1, 2):
            raise ValueError(f"switching_law must be 1 (sign) or 2 (boundaryLayer), "
                             f"got {eff['switching_law']}")

        # nominal plant copy
        self.M_s = p["nominal.sprung_mass"]
        self.M_u = p["nominal.unsprung_mass"]
        self.K_l = p["nominal.spring_linear_stiffness"]
        self.K_n = p["nominal.spring_cubic_stiffness"]
        self.C_l = p["nominal.damper_linear_coefficient"]
        self.C_s = p["nominal.damper_asymmetric_coefficient"]
        self.C_n = p["nominal.damper_sqrt_coefficient"]
        self.K_t = p["nominal.tyre_stiffness"]
        self.A = p["nominal.piston_area"]
        self.alpha = p["nominal.hydraulic_stiffness"]
        self.beta = p["nominal.leakage_coefficient"]
        self.gamma = p["nominal.flow_gain"]
        self.P_s = p["nominal.supply_pressure"]
        self.tau = p["nominal.spool_time_constant"]
        self.k = p["nominal.valve_gain"]
        self.x6_max = p["nominal.spool_limit"]

        # design in effect
        self.c1 = float(eff["surface_c1"])
        self.c2 = float(eff["surface_c2"])
        self.c3 = float(eff["surface_c3"])
        self.W = float(eff["reaching_gain"])
        self.switching_law = int(eff["switching_law"])
        self.phi = float(eff["boundary_layer"])
        self.eta = float(eff["equivalent_control_weight"])
        self.cancel_sqrt_damper = bool(eff["cancel_sqrt_damper"])
        self.compensate_spool_lag = bool(eff["compensate_spool_lag"])
        self.k6 = float(eff["spool_lag_gain"])
        self.limit_current = bool(eff["limit_current"])
        self.u_max = float(eff["current_limit"])
        self.freeze_on_saturation = bool(eff["freeze_on_saturation"])
        self.theta_min = float(eff["estimate_min"])
        self.theta_max = float(eff["estimate_max"])

        self.eps = p["adaptation.error_decay_rate"]
        self.rho = p["adaptation.rho"]
        self.theta_hat0 = p["adaptation.initial_estimate"]
        self.omega_f = p["command_filter.bandwidth"]
        self.ratio = p["pressure_command_ratio"]
        self.h_road = p["reaching.road_bound"]
        self.override = p["command_override.enabled"]
        self.override_pressure = p["command_override.pressure"]
        self.R = p["rules.count"]

        # validation
        positive = {
            "nominal.sprung_mass": self.M_s, "nominal.unsprung_mass": self.M_u,
            "boundary_layer (phi)": self.phi, "command_filter.bandwidth": self.omega_f,
            "adaptation.rho": self.rho, "nominal.valve_gain": self.k,
            "nominal.piston_area": self.A, "nominal.flow_gain": self.gamma,
            "nominal.supply_pressure": self.P_s,
            # not in the brief's list: theta_min = 0 would allow theta_hat = 0 and a division by
            # zero in w
            "estimate_min (theta_min)": self.theta_min,
        }
        for name, value in positive.items():
            if not value > 0.0:
                raise ValueError(f"{name} must be positive, got {value}")
        if self.theta_min > self.theta_max:
            raise ValueError(f"theta_min {self.theta_min} > theta_max {self.theta_max}")
        if not self.theta_min <= self.theta_hat0 <= self.theta_max:
            raise ValueError(f"adaptation.initial_estimate {self.theta_hat0} outside "
                             f"[{self.theta_min}, {self.theta_max}]")
        if not 1 <= self.R <= MAX_RULES:
            raise ValueError(f"rules.count must be in 1..{MAX_RULES}, got {self.R}")
        self.centres = [p[f"rule[{i}].centre"] for i in range(1, self.R + 1)]
        for a, b in zip(self.centres, self.centres[1:]):
            if not b > a:
                raise ValueError(f"rule centres must increase strictly, got {self.centres}")
        self.K_rule = [self.K_l + 3.0 * self.K_n * p[f"rule[{i}].linearisation_deflection"] ** 2
                       for i in range(1, self.R + 1)]

        self.D = self.c3 * self.M_u - self.M_s
        if self.D == 0.0:
            raise ValueError("c3 M_u - M_s = 0: the sliding surface has no equivalent control")

        self.design = self._design(eff)

        self.v_cf = 0.0
        self.theta_hat = float(self.theta_hat0)

    # ------------------------------------------------------------------ design
    def _design(self, eff) -> dict:
        M = sliding_matrix(self.c1, self.c2, self.c3, self.M_s, self.M_u, self.K_t)
        ev = [complex(z) for z in np.linalg.eigvals(M)]
        ev.sort(key=functools.cmp_to_key(_pole_order))
        self.poles = ev
        design = {}
        for k in GOVERNED:
            v = eff[k]
            if k in BOOL_GOVERNED:
                v = bool(v)
            elif k == "switching_law":
                v = int(v)
            else:
                v = float(v)
            design[f"design.{k}"] = v
        for i, z in enumerate(ev, start=1):
            design[f"design.pole[{i}].real"] = z.real
            design[f"design.pole[{i}].imaginary"] = z.imag
        required = self.K_t * self.h_road / self.M_u
        design["design.required_reaching_gain"] = required
        design["design.reaching_margin"] = self.W - required
        design["design.surface_stable"] = bool(all(z.real < 0.0 for z in ev))
        return design

    # ------------------------------------------------------------------ pieces
    def weights(self, d: float) -> list[float]:
        """Normalised rule weights lambda_1..lambda_7 (0 beyond rules.count)."""
        c = self.centres
        R = self.R
        mu = []
        for i in range(R):
            if R == 1:
                m = 1.0
            elif d <= c[i]:
                if i == 0:
                    m = 1.0
                elif d <= c[i - 1]:
                    m = 0.0
                else:
                    m = (d - c[i - 1]) / (c[i] - c[i - 1])
            else:  # d > c[i]
                if i == R - 1:
                    m = 1.0
                elif d >= c[i + 1]:
                    m = 0.0
                else:
                    m = (c[i + 1] - d) / (c[i + 1] - c[i])
            mu.append(m)
        total = sum(mu)
        lam = [m / total for m in mu]
        return lam + [0.0] * (MAX_RULES - R)

    def q(self, x6: float, x5: float) -> float:
        dp = self.P_s - sgn(x6) * x5
        return x6 * math.sqrt(abs(dp)) * sgn(dp)

    def _evaluate(self, x) -> dict:
        x1, x2, x3, x4, x5, x6 = (float(v) for v in x)
        d = x1 - x2
        dv = x4 - x3

        s = self.c1 * x1 + self.c2 * x2 + self.c3 * x3 + x4
        if self.switching_law == 1:
            sigma = sgn(s)
        else:
            sigma = sat(s / self.phi)

        lam = self.weights(d)
        passive = self.C_l * dv + self.C_s * abs(dv)
        if self.cancel_sqrt_damper:
            passive += self.C_n * math.sqrt(abs(dv)) * sgn(dv)
        sum_lg = sum(lam[i] * (-self.K_rule[i] * d + passive) for i in range(self.R))

        if self.override:
            v_c_raw = self.override_pressure
        else:
            equivalent = self.c1 * x3 + self.c2 * x4 - (self.K_t / self.M_u) * x2
            force = -sum_lg - (self.M_s * self.M_u / self.D) * (
                self.eta * equivalent + self.W * sigma)
            v_c_raw = force / self.A
        v_c, sat_p = clip(v_c_raw, self.ratio * self.P_s)

        v_cf = self.v_cf
        th = self.theta_hat
        rate = self.omega_f * (v_c - v_cf)
        e = x5 - v_cf
        flow = self.alpha * self.A * (x3 - x4)
        phi_m = -self.beta * x5 - flow + self.gamma * self.q(x6, x5)
        w = (self.beta * x5 + flow + (rate - self.eps * e) / th) / self.gamma
        dp = self.P_s - sgn(w) * x5
        x6_d_raw = w * sgn(dp) / math.sqrt(max(abs(dp), PRESSURE_DROP_FLOOR))
        x6_d, sat_x6 = clip(x6_d_raw, self.x6_max)

        if self.compensate_spool_lag:
            x6c, _ = clip(x6, self.x6_max)
            u_raw = (x6c + self.tau * self.k6 * (x6_d - x6c)) / self.k
        else:
            u_raw = x6_d / self.k
        if self.limit_current:
            u, sat_u = clip(u_raw, self.u_max)
        else:
            u, sat_u = u_raw, False

        return {
            "s": s, "sigma": sigma, "lam": lam, "v_c": v_c, "sat_p": sat_p, "rate": rate,
            "e": e, "phi_m": phi_m, "w": w, "x6_d": x6_d, "sat_x6": sat_x6, "u": u,
            "sat_u": sat_u, "x5": x5,
        }

    # ------------------------------------------------------------------ API
    def outputs(self, x) -> dict:
        ev = self._evaluate(x)
        out = {
            "valve.current": ev["u"],
            "sliding.surface": ev["s"],
            "sliding.switching": ev["sigma"],
            "force.command": self.A * ev["v_c"],
            "pressure.command": ev["v_c"],
            "pressure.command_filtered": self.v_cf,
            "pressure.command_rate": ev["rate"],
            "pressure.tracking_error": ev["e"],
            "adaptation.estimate": self.theta_hat,
            "spool.command": ev["x6_d"],
            "saturation.pressure_command": bool(ev["sat_p"]),
            "saturation.spool_command": bool(ev["sat_x6"]),
            "saturation.current": bool(ev["sat_u"]),
        }
        for i, lam in enumerate(ev["lam"], start=1):
            out[f"rule[{i}].weight"] = lam
        return out

    def advance(self, x, h) -> None:
        h = float(h)
        if not (math.isfinite(h) and h >= 0.0):
            raise ValueError(f"step size must be finite and non-negative, got {h}")
        if h == 0.0:
            return
        ev = self._evaluate(x)
        v_c = ev["v_c"]
        phi_m = ev["phi_m"]
        x5 = ev["x5"]
        omega = self.omega_f
        lo, hi = self.theta_min, self.theta_max
        frozen = self.freeze_on_saturation and (ev["sat_p"] or ev["sat_x6"] or ev["sat_u"])

        v_scale = max(abs(self.v_cf), abs(v_c), abs(x5), 1.0)
        e_tol = 1e-9 * v_scale
        atol = [1e-12 * v_scale, 1e-12 * max(hi, 1.0)]
        rtol = 1e-12

        def rhs_free(t, y):
            return [omega * (v_c - y[0]), (x5 - y[0]) * phi_m / self.rho]

        def rhs_pinned(t, y):
            return [omega * (v_c - y[0]), 0.0]

        def e_event(t, y):
            return x5 - y[0]
        e_event.terminal = True

        def hi_event(t, y):
            return y[1] - hi
        hi_event.terminal = True
        hi_event.direction = 1.0

        def lo_event(t, y):
            return y[1] - lo
        lo_event.terminal = True
        lo_event.direction = -1.0

        def solve(rhs, t0, y0, events):
            sol = solve_ivp(rhs, (t0, h), y0, method="DOP853", rtol=rtol, atol=atol,
                            events=events or None)
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed: {sol.message}")
            if sol.status == 1:
                for idx, te in enumerate(sol.t_events):
                    if len(te):
                        return float(te[0]), [float(v) for v in sol.y_events[idx][0]], events[idx]
            return h, [float(v) for v in sol.y[:, -1]], None

        t = 0.0
        v, th = self.v_cf, self.theta_hat

        if frozen or phi_m == 0.0:
            _, (v, _th), _ = solve(rhs_pinned, 0.0, [v, th], [])
            self.v_cf = float(v)
            return

        for _ in range(1000):
            if t >= h:
                break
            e = x5 - v
            # direction of d theta_hat/dt from now on: sign(e phi_m), or, when e is (to
            # rounding) zero, the sign e takes next, given by de/dt = -omega (v_c - v_cf)
            if abs(e) > e_tol:
                direction = sgn(e) * sgn(phi_m)
            else:
                direction = sgn(-omega * (v_c - v)) * sgn(phi_m)
            # an e-crossing can only be detected reliably when e is not already at zero
            events = [e_event] if abs(e) > e_tol else []
            at_hi = th >= hi
            at_lo = th <= lo
            if (at_hi and direction > 0) or (at_lo and direction < 0) or \
                    ((at_hi or at_lo) and direction == 0):
                th = hi if at_hi else lo
                t, (v, _th), which = solve(rhs_pinned, t, [v, th], events)
            else:
                # theta_hat is monotone inside a free segment (it ends where e crosses zero),
                # so a bound it starts on (moving inward) cannot be reached again in it; leaving
                # that bound's event out also keeps scipy from reporting a root at the start
                if th < hi:
                    events.append(hi_event)
                if th > lo:
                    events.append(lo_event)
                t, (v, th), which = solve(rhs_free, t, [v, th], events)
                if which is hi_event:
                    th = hi
                elif which is lo_event:
                    th = lo
            th = min(hi, max(lo, th))
        else:
            raise RuntimeError("advance: too many integration segments")

        self.v_cf = float(v)
        self.theta_hat = float(min(hi, max(lo, th)))
