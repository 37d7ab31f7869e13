"""fmpy-driven tests of the FMI 2.0 Co-Simulation FMU `FuzzySmcController`, alone and in a
closed loop with `QuarterCarPlant`.

The FMUs are looked for in <repo>/target/fmu/ (or where FUZZY_SMC_FMU and QUARTER_CAR_FMU
point). Missing FMUs skip these tests unless REQUIRE_FMU is set.

Every expectation is independent of the Rust code: the spec's identities (partition of unity,
ds/dt = K_t r / M_u - W sigma through the plant equations written here, the characteristic
polynomial solved by numpy), an inner loop closed around hydraulics integrated here by scipy,
and reference_controller.py, a separate implementation of spec section 3 whose internal states
are integrated numerically rather than in closed form.
"""

from __future__ import annotations

import math
import os
import re
import sys
import zlib

import numpy as np
import pytest
from scipy.integrate import solve_ivp

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
import reference_controller as rc  # noqa: E402
import reference_plant as rp  # noqa: E402

INPUTS = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
          "actuator.pressure", "valve.position")
RULE_WEIGHTS = tuple(f"rule[{i}].weight" for i in range(1, 8))
TUNED, PAPER, CUSTOM, COMFORT = 1, 2, 3, 4
NOMINAL = rp.PlantParams()  # the spec's plant parameters, which the controller copies
P_S = NOMINAL.supply_pressure
X_B = NOMINAL.travel_limit


def report(msg: str):
    print(f"\n[FuzzySmcController] {msg}", flush=True)


@pytest.fixture(scope="session")
def ctrl_env(tmp_path_factory):
    path = fs.existing_fmu("FuzzySmcController", "FUZZY_SMC_FMU")
    return fs.extracted(path, str(tmp_path_factory.mktemp("controller")))


@pytest.fixture(scope="session")
def plant_env(tmp_path_factory):
    path = fs.existing_fmu("QuarterCarPlant", "QUARTER_CAR_FMU")
    return fs.extracted(path, str(tmp_path_factory.mktemp("plant")))


def output_names(env):
    return [v.name for v in env["md"].modelVariables if v.causality == "output"]


def controller(env, params=None, name="controller") -> fs.Session:
    s = fs.Session(env, name)
    try:
        s.initialize(params)
    except Exception as e:
        log = s.log_text()
        s.close()
        raise AssertionError(f"initialisation with {params} failed: {e}\n{log}") from e
    return s


def evaluate(session: fs.Session, x) -> dict:
    session.fmu.setReal(session.vr(INPUTS), [float(v) for v in x])
    return session.get(output_names(session.env))


# --------------------------------------------------------------------------------------------
# structure
# --------------------------------------------------------------------------------------------
def test_validate_fmu(ctrl_env):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(ctrl_env["file"])
    assert problems == [], problems


def test_interface_matches_the_plant(ctrl_env, plant_env):
    """Inputs carry the plant's output names and units, so a master can connect by name; u
    is the plant's input valve.current; every variable has a description, every dimensional
    Real a unit."""
    cv, pv = ctrl_env["vars"], plant_env["vars"]
    for name in INPUTS:
        assert cv[name].causality == "input"
        assert pv[name].causality == "output"
        assert cv[name].unit == pv[name].unit, name
    assert cv["valve.current"].causality == "output"
    assert pv["valve.current"].causality == "input"
    assert cv["valve.current"].unit == pv["valve.current"].unit == "mA"
    dimensionless = {"sliding.switching", "adaptation.estimate", "custom.surface_c3",
                     "design.surface_c3", "custom.estimate_min", "custom.estimate_max",
                     "design.estimate_min", "design.estimate_max", "adaptation.initial_estimate",
                     "pressure_command_ratio", "custom.equivalent_control_weight",
                         "design.equivalent_control_weight", *RULE_WEIGHTS}
    for v in ctrl_env["md"].modelVariables:
        assert v.description, f"{v.name} has no description"
        if v.type == "Real" and v.name not in dimensionless:
            assert v.unit, f"{v.name} has no unit"
    md = ctrl_env["md"]
    assert md.coSimulation.canInterpolateInputs is False  # sampled: inputs held over the step


def test_parameter_defaults_match_the_spec(ctrl_env):
    """Start values in the modelDescription against the defaults transcribed independently
    from docs/model.md into reference_controller.DEFAULTS."""
    params = {v.name: v for v in ctrl_env["md"].modelVariables if v.causality == "parameter"}
    assert set(params) == set(rc.DEFAULTS)
    for name, v in params.items():
        expected = rc.DEFAULTS[name]
        if v.type == "Boolean":
            assert (v.start in ("true", True)) == bool(expected), name
        elif v.type in ("Integer", "Enumeration"):
            assert int(v.start) == int(expected), name
        else:
            assert float(v.start) == pytest.approx(float(expected), rel=1e-12, abs=0), name


def test_presets_publish_the_spec_table(ctrl_env):
    """design.* in effect for each preset, against the spec's preset table."""
    table = {
        COMFORT: {"design.surface_c1": 34490.0, "design.surface_c2": -40294.0,
                  "design.surface_c3": 221.25, "design.reaching_gain": 1435.0,
                  "design.switching_law": 2, "design.boundary_layer": 4.353,
                  "design.equivalent_control_weight": 0.0,
                  "design.cancel_sqrt_damper": False, "design.compensate_spool_lag": True,
                  "design.spool_lag_gain": 400.0, "design.limit_current": True,
                  "design.current_limit": 20.0, "design.freeze_on_saturation": True,
                  "design.estimate_min": 0.3, "design.estimate_max": 3.0},
        TUNED: {"design.surface_c1": 291.13, "design.surface_c2": -213.78,
                "design.surface_c3": 51.19, "design.reaching_gain": 60.0,
                "design.switching_law": 2, "design.boundary_layer": 0.5,
                "design.equivalent_control_weight": 1.0, "design.cancel_sqrt_damper": True, "design.compensate_spool_lag": True,
                "design.spool_lag_gain": 400.0, "design.limit_current": True,
                "design.current_limit": 20.0, "design.freeze_on_saturation": True,
                "design.estimate_min": 0.3, "design.estimate_max": 3.0},
        PAPER: {"design.surface_c1": 1.0, "design.surface_c2": 6.0, "design.surface_c3": 8.0,
                "design.reaching_gain": 1.0, "design.switching_law": 1,
                "design.equivalent_control_weight": 1.0, "design.cancel_sqrt_damper": False, "design.compensate_spool_lag": False,
                "design.limit_current": False, "design.freeze_on_saturation": False,
                "design.estimate_min": 0.1, "design.estimate_max": 10.0},
    }
    for preset, expected in table.items():
        with controller(ctrl_env, {"preset": preset}) as s:
            got = s.get(expected)
            assert got == pytest.approx(expected), (preset, got)
    # comfort is the default, and custom.* start at its values
    with controller(ctrl_env) as s:
        assert s.get(["preset"])["preset"] == COMFORT
        assert s.get(table[COMFORT]) == pytest.approx(table[COMFORT])
    with controller(ctrl_env, {"preset": CUSTOM}) as s:
        assert s.get(table[COMFORT]) == pytest.approx(table[COMFORT])
    # custom takes the custom.* values
    custom = {"preset": CUSTOM, "custom.surface_c1": 100.0, "custom.reaching_gain": 70.0,
              "custom.switching_law": 1, "custom.limit_current": False,
              "custom.equivalent_control_weight": 0.25}
    with controller(ctrl_env, custom) as s:
        got = s.get(["design.surface_c1", "design.reaching_gain", "design.switching_law",
                     "design.limit_current", "design.surface_c2",
                     "design.equivalent_control_weight"])
    assert got == {"design.surface_c1": 100.0, "design.reaching_gain": 70.0,
                   "design.switching_law": 1, "design.limit_current": False,
                   "design.surface_c2": -40294.0, "design.equivalent_control_weight": 0.25}


@pytest.mark.parametrize("preset,scale", [(TUNED, 1.0), (COMFORT, 1e-3)])
def test_declared_feedthrough_matches_behaviour(ctrl_env, preset, scale):
    """Perturb one input at a time at a communication point (after some steps, so the
    internal states are non-zero) and record which outputs move; that set must equal the
    ModelStructure dependencies declared. (With the paper preset u does not use x6: the
    declared set is then a safe superset.) Comfort's surface is steep (c1 = 34490 1/s), so its
    state and perturbations are scaled down to stay inside the boundary layer."""
    md = ctrl_env["md"]
    declared = {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.outputs}
    rng = np.random.default_rng(7)
    with controller(ctrl_env, {"preset": preset}) as s:
        x = np.array([0.001, -0.0005, 0.002, -0.003, 2e5 / scale, 0.0005]) * scale
        for k in range(20):
            evaluate(s, x)
            s.fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        base = evaluate(s, x)
        # a state where no clip hides a dependency
        assert not any(base[n] for n in ("saturation.pressure_command", "saturation.spool_command",
                                         "saturation.current")), base
        observed = {name: set() for name in base}
        for i, name in enumerate(INPUTS):
            for trial in range(3):
                y = x.copy()
                y[i] += (1e-3 if i != 4 else 1e5) * scale * rng.uniform(0.5, 1.5)
                moved = evaluate(s, y)
                for out, value in moved.items():
                    if value != base[out]:
                        observed[out].add(name)
        evaluate(s, x)
    assert observed["rule[2].weight"] == {"body.position", "wheel.position"}
    for out in base:
        if isinstance(base[out], bool) or out in RULE_WEIGHTS:
            # flags flip only at their thresholds and N, P and unused rules are flat here;
            # none of them may depend on anything undeclared
            assert observed[out] <= declared[out], (out, observed[out], declared[out])
        else:
            assert observed[out] == declared[out], (out, observed[out], declared[out])


# --------------------------------------------------------------------------------------------
# outer loop
# --------------------------------------------------------------------------------------------
def weights_at(session, d):
    out = evaluate(session, [d, 0.0, 0.0, 0.0, 0.0, 0.0])
    return np.array([out[n] for n in RULE_WEIGHTS])


@pytest.mark.parametrize("rules", [
    {},  # the spec's N/Z/P over +-x_b
    {"rules.count": 5, "rule[1].centre": -0.1, "rule[2].centre": -0.03, "rule[3].centre": 0.0,
     "rule[4].centre": 0.01, "rule[5].centre": 0.12},
    {"rules.count": 1, "rule[1].centre": 0.02},
    {"rules.count": 7},
], ids=["spec-NZP", "5-uneven", "1-rule", "7-default"])
def test_weights_partition_of_unity(ctrl_env, rules):
    with controller(ctrl_env, rules) as s:
        count = s.get(["rules.count"])["rules.count"]
        centres = [s.get([f"rule[{i}].centre"])[f"rule[{i}].centre"] for i in range(1, count + 1)]
        grid = np.concatenate([np.linspace(-0.5, 0.5, 1001), centres,
                               np.array(centres) + 1e-9, [-1e3, 1e3]])
        worst = 0.0
        for d in grid:
            w = weights_at(s, d)
            worst = max(worst, abs(w.sum() - 1.0))
            assert np.all(w >= 0.0) and np.all(w <= 1.0)
            assert np.all(w[count:] == 0.0)
        for i, c in enumerate(centres):
            w = weights_at(s, c)
            assert w[i] == pytest.approx(1.0, abs=1e-12), (i, c, w)
            # dominant around its centre too: halfway to a neighbour it still has >= 1/2
            for neighbour in (centres[i - 1] if i > 0 else None,
                              centres[i + 1] if i + 1 < count else None):
                if neighbour is not None:
                    w = weights_at(s, c + 0.49 * (neighbour - c))
                    assert w[i] == max(w) and w[i] > 0.5
    assert worst < 1e-12
    report(f"weights {rules or 'spec'}: max |sum - 1| = {worst:.2e} over {len(grid)} deflections")


def spec_nzp_memberships(d):
    """The spec's N, Z, P written out literally (d_c = x_b)."""
    dc = X_B
    n = 1.0 if d <= -dc else (max(0.0, -d / dc) if d < 0 else 0.0)
    p = 1.0 if d >= dc else (max(0.0, d / dc) if d > 0 else 0.0)
    z = max(0.0, 1.0 - abs(d) / dc)
    return np.array([n, z, p])


def test_default_rules_are_the_spec_nzp(ctrl_env):
    with controller(ctrl_env) as s:
        for d in np.linspace(-0.2, 0.2, 161):
            mu = spec_nzp_memberships(d)
            assert weights_at(s, d)[:3] == pytest.approx(mu / mu.sum(), abs=1e-14)


def surface_value(c, x):
    return c[0] * x[0] + c[1] * x[1] + c[2] * x[2] + x[3]


def mechanics_rhs(plant: rp._Model, x, force, road):
    """dx/dt of (x1..x4) with the actuator force held: spec section 2 mechanics."""
    x1, x2, x3, x4 = x
    fp = plant.fp(x1 - x2, x4 - x3)
    return np.array([x3, x4, (fp + force) / plant.Ms,
                     (-fp - plant.Kt * (x2 - road) - force) / plant.Mu])


def rk4(f, x, h):
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


@pytest.mark.parametrize("case", ["tuned-linear-spring", "tuned-cubic-spring", "paper"])
def test_surface_dynamics_through_the_plant(ctrl_env, case):
    """Along the plant's own motion with F = A v_c, ds/dt = K_t r / M_u - W sigma(s) when the
    controller knows the passive force exactly (linear spring, sqrt damper cancelled). With
    the cubic spring or without the cancellation, the difference is exactly the fuzzy model's
    error: + (c3 M_u - M_s) / (M_s M_u) (F_p - sum lambda_i G_i). ds/dt is taken by central
    differences of s over RK4 steps of +-1e-8 s of the plant equations."""
    preset = PAPER if case == "paper" else TUNED
    kn = 0.0 if case == "tuned-linear-spring" else NOMINAL.spring_cubic_stiffness
    plant_params = NOMINAL.replace(spring_cubic_stiffness=kn)
    plant = rp._Model(plant_params)
    params = {"preset": preset, "nominal.spring_cubic_stiffness": kn}
    ms, mu, kt, a = plant.Ms, plant.Mu, plant.Kt, plant.A
    rng = np.random.default_rng({"tuned-linear-spring": 1, "tuned-cubic-spring": 2, "paper": 3}[case])
    worst, checked = 0.0, 0
    with controller(ctrl_env, params) as s:
        design = s.get(["design.surface_c1", "design.surface_c2", "design.surface_c3",
                        "design.reaching_gain", "design.boundary_layer"])
        c = (design["design.surface_c1"], design["design.surface_c2"], design["design.surface_c3"])
        w_gain, phi = design["design.reaching_gain"], design["design.boundary_layer"]
        while checked < 60:
            x2 = rng.uniform(-0.03, 0.03)
            x1 = x2 + rng.uniform(-0.95, 0.95) * X_B
            x3, x4 = rng.uniform(-0.5, 0.5, 2)
            road = rng.uniform(-0.02, 0.02)
            out = evaluate(s, [x1, x2, x3, x4, 0.0, 0.0])
            if out["saturation.pressure_command"]:
                continue
            v_c = out["pressure.command"]
            state = np.array([x1, x2, x3, x4])
            sv = surface_value(c, state)
            assert out["sliding.surface"] == pytest.approx(sv, rel=1e-12, abs=1e-12)
            sigma = math.copysign(1.0, sv) if preset == PAPER else max(-1.0, min(1.0, sv / phi))
            assert out["sliding.switching"] == pytest.approx(sigma, abs=1e-12)

            f = lambda y: mechanics_rhs(plant, y, a * v_c, road)  # noqa: E731
            h = 1e-8
            # the sqrt damper is not smooth at dv = 0: keep the difference quotient on one side
            rel_acc = f(state)[3] - f(state)[2]
            if abs(x4 - x3) < 10 * abs(rel_acc) * h:
                continue
            dsdt = (surface_value(c, rk4(f, state, h)) - surface_value(c, rk4(f, state, -h))) / (2 * h)

            expected = kt * road / mu - w_gain * sigma
            d, dv = x1 - x2, x4 - x3
            lam = [out[n] for n in RULE_WEIGHTS[:3]]
            slopes = [NOMINAL.spring_linear_stiffness + 3 * kn * di**2 for di in (-X_B, 0.0, X_B)]
            g = sum(l * (-k * d) for l, k in zip(lam, slopes)) + plant.Cl * dv + plant.Cs * abs(dv)
            if preset == TUNED:
                g += plant.Cn * math.sqrt(abs(dv)) * math.copysign(1.0, dv)
            model_error = plant.fp(d, dv) - g
            if case == "tuned-linear-spring":
                assert abs(model_error) < 1e-9 * (abs(plant.fp(d, dv)) + 1.0)
            expected += (c[2] * mu - ms) / (ms * mu) * model_error
            err = abs(dsdt - expected) / (abs(kt * road / mu) + w_gain + abs(expected))
            worst = max(worst, err)
            checked += 1
    report(f"ds/dt identity ({case}): worst relative error {worst:.2e} over {checked} states")
    assert worst < 1e-5


# --------------------------------------------------------------------------------------------
# design check
# --------------------------------------------------------------------------------------------
def spec_polynomial_roots(c1, c2, c3, p=NOMINAL):
    ms, mu, kt = p.sprung_mass, p.unsprung_mass, p.tyre_stiffness
    return np.roots([c3 * mu - ms, c1 * mu - c2 * ms, c3 * kt, c1 * kt])


def fmu_poles(session):
    names = [f"design.pole[{i}].{part}" for i in (1, 2, 3) for part in ("real", "imaginary")]
    v = session.get(names)
    return np.array([complex(v[f"design.pole[{i}].real"], v[f"design.pole[{i}].imaginary"])
                     for i in (1, 2, 3)])


def same_roots(a, b, tol):
    a, b = list(a), list(b)
    for r in a:
        j = int(np.argmin([abs(r - q) for q in b]))
        if abs(r - b[j]) > tol:
            return False
        b.pop(j)
    return True


def design_events(session):
    """The design-check findings: events with status OK (a design is judged, the computation
    is exact), never warnings."""
    return [m for st, c, m in session.messages
            if st == 0 and c == "logEvents" and m.startswith("design check")]


def test_design_check_paper_and_tuned(ctrl_env):
    with controller(ctrl_env, {"preset": PAPER}) as s:
        poles = fmu_poles(s)
        stable = s.get(["design.surface_stable"])["design.surface_stable"]
        assert s.warnings() == []
        warnings = design_events(s)
    assert same_roots(poles, [80.10, -101.26, -0.125], 0.01), poles
    assert same_roots(poles, spec_polynomial_roots(1, 6, 8), 1e-9 * 101.26)
    assert not stable
    unstable = [w for w in warnings if "unstable" in w]
    assert len(unstable) == 1, warnings
    quoted = [float(v) for v in re.findall(r"[-+]?\d+\.\d+", unstable[0])]
    for pole in (80.10, -101.26, -0.125):
        assert any(abs(q - pole) < 0.01 for q in quoted), (pole, unstable[0])
    assert any("reaching margin" in w for w in warnings), warnings
    report(f"paper poles {np.round(poles, 4)}; warnings: {warnings}")

    with controller(ctrl_env, {"preset": TUNED}) as s:
        poles = fmu_poles(s)
        stable = s.get(["design.surface_stable"])["design.surface_stable"]
        warnings = s.warnings() + design_events(s)
        margin = s.get(["design.reaching_margin"])["design.reaching_margin"]
    assert same_roots(poles, [-6.28, complex(-30, 51.96), complex(-30, -51.96)], 0.01), poles
    assert same_roots(poles, spec_polynomial_roots(291.13, -213.78, 51.19), 1e-9 * 60)
    assert stable and warnings == []
    assert margin == pytest.approx(60 - NOMINAL.tyre_stiffness * 0.0163 / NOMINAL.unsprung_mass)
    report(f"tuned poles {np.round(poles, 4)}, reaching margin {margin:.3f} m/s2, no findings")

    with controller(ctrl_env) as s:
        poles = fmu_poles(s)
        stable = s.get(["design.surface_stable"])["design.surface_stable"]
        warnings = s.warnings() + design_events(s)
        margin = s.get(["design.reaching_margin"])["design.reaching_margin"]
    assert same_roots(poles, [-2286.02, complex(-0.67, 14.94), complex(-0.67, -14.94)], 0.01), poles
    # the small real parts of comfort's pair are checked to 1e-12 of the largest pole
    assert same_roots(poles, spec_polynomial_roots(34490, -40294, 221.25), 1e-12 * 2286)
    assert stable and warnings == []
    assert margin == pytest.approx(1435 - NOMINAL.tyre_stiffness * 0.0163 / NOMINAL.unsprung_mass)
    report(f"comfort poles {np.round(poles, 4)}, reaching margin {margin:.3f} m/s2, no findings")


def test_design_check_random_surfaces(ctrl_env):
    """Poles against numpy.roots of the spec polynomial, and the stability flag and warning
    against the sign of the largest real part, for random surfaces and nominal masses."""
    rng = np.random.default_rng(11)
    for _ in range(25):
        c1, c2 = rng.uniform(-300, 300, 2)
        c3 = rng.uniform(1, 80)
        ms, mu, kt = rng.uniform(200, 600), rng.uniform(20, 80), rng.uniform(5e4, 3e5)
        if abs(c3 * mu - ms) < 1.0:
            continue
        params = {"preset": CUSTOM, "custom.surface_c1": c1, "custom.surface_c2": c2,
                  "custom.surface_c3": c3, "custom.reaching_gain": 1e4,
                  "nominal.sprung_mass": ms, "nominal.unsprung_mass": mu,
                  "nominal.tyre_stiffness": kt}
        with controller(ctrl_env, params) as s:
            poles = fmu_poles(s)
            stable = s.get(["design.surface_stable"])["design.surface_stable"]
            assert s.warnings() == []
            warned = any("unstable" in w for w in design_events(s))
        expected = np.roots([c3 * mu - ms, c1 * mu - c2 * ms, c3 * kt, c1 * kt])
        assert same_roots(poles, expected, 1e-7 * max(1.0, max(abs(expected)))), (poles, expected)
        assert list(np.real(poles)) == sorted(np.real(poles), reverse=True)
        assert stable == bool(max(np.real(expected)) < 0)
        assert warned == (not stable)


@pytest.mark.parametrize("road_bound", [0.0163, 0.005, 0.0])
def test_reaching_margin_event(ctrl_env, road_bound):
    """Reports (an event, status OK) exactly when W - K_t h / M_u < 0, and publishes that margin."""
    required = NOMINAL.tyre_stiffness * road_bound / NOMINAL.unsprung_mass
    for w_gain in sorted({0.0, 1.0, required * 0.99, required * 1.01, required + 1e-6, 60.0, 200.0}):
        params = {"preset": CUSTOM, "custom.reaching_gain": w_gain, "reaching.road_bound": road_bound}
        with controller(ctrl_env, params) as s:
            margin = s.get(["design.reaching_margin"])["design.reaching_margin"]
            assert s.warnings() == []
            warned = [w for w in design_events(s) if "reaching margin" in w]
        assert margin == pytest.approx(w_gain - required, abs=1e-9)
        assert bool(warned) == (w_gain - required < 0), (w_gain, required, warned)


# --------------------------------------------------------------------------------------------
# inner loop
# --------------------------------------------------------------------------------------------
def hydraulics_rhs(theta, x5, x3, x4, x6, p=NOMINAL):
    drop = p.supply_pressure - math.copysign(1.0, x6) * x5 if x6 != 0 else p.supply_pressure
    q = x6 * math.sqrt(abs(drop)) * math.copysign(1.0, drop)
    return theta * (-p.leakage_coefficient * x5
                    - p.hydraulic_stiffness * p.piston_area * (x3 - x4) + p.flow_gain * q)


@pytest.mark.parametrize("theta,velocity,rho", [
    (1.0, "constant", 1e14), (0.6, "constant", 1e14), (2.0, "constant", 1e14),
    (5.0, "constant", 1e14), (1.0, "sine", 1e14),
    # fast adaptation towards a true scale outside [theta_min, theta_max]: projection binds
    (5.0, "constant", 1e10), (0.1, "constant", 1e10)])
def test_inner_loop_tracks_a_constant_command(ctrl_env, theta, velocity, rho):
    """The inner loop alone: the pressure of the spec's hydraulics (true scale theta, unknown
    to the controller), integrated here by scipy, under prescribed body and wheel velocities and
    an ideal spool (x6 = k u, within its stop); the outer loop replaced by a constant command.
    The error e = x5 - v_cf must vanish, and theta_hat stay within its projection bounds."""
    command = 3.0e6
    params = {"preset": CUSTOM, "custom.compensate_spool_lag": False,
              "command_override.enabled": True, "command_override.pressure": command,
              "adaptation.rho": rho}
    h, steps = 1e-3, 1500
    k, x6max = NOMINAL.valve_gain, NOMINAL.spool_limit
    x5, x6 = 0.0, 0.0
    errors, estimates = [], []
    with controller(ctrl_env, params) as s:
        lo, hi = (s.get(["design.estimate_min"])["design.estimate_min"],
                  s.get(["design.estimate_max"])["design.estimate_max"])
        for n in range(steps):
            t = n * h
            if velocity == "constant":
                x3, x4 = 0.02, -0.03
            else:
                x3, x4 = 0.05 * math.sin(2 * math.pi * 1.3 * t), -0.08 * math.sin(2 * math.pi * 2.1 * t)
            out = evaluate(s, [0.0, 0.0, x3, x4, x5, x6])
            errors.append(out["pressure.tracking_error"])
            estimates.append(out["adaptation.estimate"])
            u = out["valve.current"]
            x6 = max(-x6max, min(x6max, k * u))  # ideal spool
            s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            if velocity == "constant":
                sol = solve_ivp(lambda _t, y: [hydraulics_rhs(theta, y[0], x3, x4, x6)], (0, h),
                                [x5], rtol=1e-10, atol=1e-3)
            else:
                sol = solve_ivp(lambda tt, y: [hydraulics_rhs(
                    theta, y[0], 0.05 * math.sin(2 * math.pi * 1.3 * (t + tt)),
                    -0.08 * math.sin(2 * math.pi * 2.1 * (t + tt)), x6)], (0, h), [x5],
                    rtol=1e-10, atol=1e-3)
            x5 = float(sol.y[0, -1])
        final = evaluate(s, [0.0, 0.0, x3, x4, x5, x6])
    errors = np.abs(errors)
    estimates = np.array(estimates)
    assert np.all(estimates >= lo) and np.all(estimates <= hi)
    if rho < 1e14:
        bound = hi if theta > hi else lo
        assert np.any(estimates == bound), (estimates.min(), estimates.max())
    late = errors[-300:].max()
    report(f"inner loop theta = {theta}, {velocity} velocities: max|e| {errors.max():.3g} Pa, "
           f"last 0.3 s {late:.3g} Pa, final x5 {x5:.6g} Pa (command {command:g}), "
           f"theta_hat {estimates[0]:.3f} -> {final['adaptation.estimate']:.4f} in [{lo}, {hi}]")
    if velocity == "constant":
        # held velocities make the sampled loop exact: the error must vanish
        assert late < 1e-6 * command
        assert abs(x5 - command) < 1e-5 * command
    else:
        # The controller holds x3 - x4 over a step while it changes at up to a = max|d(x3 -
        # x4)/dt|: the pressure drifts by theta alpha A a h^2 / 2 per step, and the loop
        # removes (theta / theta_hat) eps h of the error per step, leaving about
        # theta_hat alpha A a h / (2 eps).
        a = 0.05 * 2 * math.pi * 1.3 + 0.08 * 2 * math.pi * 2.1
        residual = (final["adaptation.estimate"] * NOMINAL.hydraulic_stiffness
                    * NOMINAL.piston_area * a * h / (2 * 150.0))
        report(f"  sampling residual estimate {residual:.3g} Pa, measured/estimate {late / residual:.2f}")
        assert late < 1.2 * residual


# --------------------------------------------------------------------------------------------
# robustness
# --------------------------------------------------------------------------------------------
EXTREMES = [0.0, X_B, -X_B, 10 * X_B, -10 * X_B, P_S, -P_S, 2 * P_S, -2 * P_S, 1e12, -1e12,
            1e300, -1e300, 1.7976931348623157e308, -1.7976931348623157e308, 5e-324]


@pytest.mark.parametrize("preset,bound", [(TUNED, 20.0), (PAPER, 10.0)])
def test_current_finite_and_bounded_for_any_finite_input(ctrl_env, preset, bound):
    """|u| <= u_max (tuned) or x6_max / k (paper: u = x6_d / k, x6_d clipped) for inputs at and
    beyond the supply pressure and the travel limit, up to the largest doubles, and every
    output stays finite, also across steps."""
    rng = np.random.default_rng(preset)
    names = output_names(ctrl_env)
    with controller(ctrl_env, {"preset": preset}) as s:
        lo, hi = s.get(["design.estimate_min"])["design.estimate_min"], s.get(["design.estimate_max"])["design.estimate_max"]
        for n in range(400):
            x = [EXTREMES[i] for i in rng.integers(0, len(EXTREMES), 6)]
            x = [v * rng.choice([1.0, 0.5, -1.0]) if rng.random() < 0.3 else v for v in x]
            out = evaluate(s, x)
            for name in names:
                assert math.isfinite(float(out[name])), (name, x, out[name])
            assert abs(out["valve.current"]) <= bound * (1 + 1e-12), (x, out["valve.current"])
            assert lo <= out["adaptation.estimate"] <= hi
            s.fmu.doStep(currentCommunicationPoint=n * 1e-3, communicationStepSize=1e-3)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), float("-inf")])
def test_non_finite_input_is_an_error_and_changes_nothing(ctrl_env, bad):
    from fmpy.fmi1 import FMICallException  # fmpy raises this one for FMI 2 calls too

    with controller(ctrl_env) as s:
        x = [0.01, 0.0, 0.1, -0.1, 1e6, 0.001]
        before = evaluate(s, x)
        for i, name in enumerate(INPUTS):
            with pytest.raises(FMICallException):
                s.fmu.setReal(s.vr([name]), [bad])
            assert any(st == 3 and name in m or str(s.vars[name].valueReference) in m
                       for st, _c, m in s.messages if st == 3), s.log_text()
            after = s.get(output_names(ctrl_env))
            assert after == before
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)


# --------------------------------------------------------------------------------------------
# agreement with the separately written reference
# --------------------------------------------------------------------------------------------
VARIANTS = {
    "comfort": {},
    "tuned": {"preset": TUNED},
    "custom-eta-half": {"preset": CUSTOM, "custom.equivalent_control_weight": 0.5,
                        "custom.cancel_sqrt_damper": True},
    "paper": {"preset": PAPER},
    "custom-5-rules-mismatch": {
        "preset": CUSTOM, "custom.switching_law": 1, "custom.cancel_sqrt_damper": False,
        "custom.limit_current": False, "custom.freeze_on_saturation": False,
        "rules.count": 5, "rule[1].centre": -0.1, "rule[2].centre": -0.04, "rule[3].centre": 0.0,
        "rule[4].centre": 0.05, "rule[5].centre": 0.1, "rule[2].linearisation_deflection": -0.02,
        "nominal.sprung_mass": 400.0, "nominal.flow_gain": 1.7e9,
        "adaptation.rho": 3e12, "adaptation.initial_estimate": 1.5},
    "override": {"command_override.enabled": True, "command_override.pressure": -2.5e6,
                 "adaptation.rho": 1e12},
}


def compare_outputs(fmu_out, ref_out, names, omega_f):
    worst = 0.0
    for n in names:
        a, b = fmu_out[n], ref_out[n]
        if isinstance(b, bool) or isinstance(a, bool):
            assert bool(a) == bool(b), n
            continue
        # differences of large pressures are compared on the scale of those pressures
        # the spool command on the footing of the current's: 1e-3 mA is 1e-6 m of spool at the
        # gain x6_max / 10 mA = 1e-3 m/mA (a command near zero is the difference of terms
        # far larger than itself)
        scale = {"valve.current": max(abs(b), 1e-3),
                 "spool.command": max(abs(b), 1e-6),
                 "pressure.command_rate": max(abs(b), omega_f * abs(ref_out["pressure.command"]),
                                              omega_f * abs(ref_out["pressure.command_filtered"])),
                 "pressure.tracking_error": max(abs(b), abs(ref_out["pressure.command_filtered"]))
                 }.get(n, max(abs(b), 1e-9))
        err = abs(a - b) / scale
        worst = max(worst, err)
        assert err < 1e-7, (n, a, b)
    return worst


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_agrees_with_the_reference_controller(ctrl_env, variant):
    params = VARIANTS[variant]
    ref = rc.ReferenceController(params)
    # a seed of the variant's name that every process draws alike (str hashes are salted)
    rng = np.random.default_rng(zlib.crc32(variant.encode()))
    names = output_names(ctrl_env)
    worst = 0.0
    with controller(ctrl_env, params) as s:
        omega_f = s.get(["command_filter.bandwidth"])["command_filter.bandwidth"]
        design = s.get([n for n in ref.design])
        for n, expected in ref.design.items():
            got = design[n]
            if isinstance(expected, bool):
                assert bool(got) == expected, n
            else:
                assert got == pytest.approx(expected, rel=1e-9, abs=1e-9), n
        h, t = 1e-3, 0.0
        for k in range(300):
            x = [rng.normal(0, 0.03), rng.normal(0, 0.01), rng.normal(0, 0.3), rng.normal(0, 0.5),
                 rng.normal(0, 3e6), rng.normal(0, 0.004)]
            if k % 50 == 0:
                x[4] = rng.choice([P_S, -1.2 * P_S])
            worst = max(worst, compare_outputs(evaluate(s, x), ref.outputs(x), names, omega_f))
            step = h * rng.choice([1.0, 0.5, 3.0])
            s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            ref.advance(x, step)
            t += step
    report(f"reference agreement ({variant}): worst relative difference {worst:.2e} over 300 steps")


# --------------------------------------------------------------------------------------------
# closed loop with the plant
# --------------------------------------------------------------------------------------------
def closed_loop(plant_env, ctrl_env, preset=None, stop_time=10.0, h=1e-3):
    """The plant and the controller co-simulated by a minimal Gauss-Seidel loop: at t_k read
    the plant's outputs, give them to the controller, give its u (for the coming step) and
    r(t_k) to the plant, step both. preset None is the passive plant."""
    passive = preset is None
    plant = fs.Session(plant_env, "plant")
    plant.initialize({"actuator_enabled": not passive})
    ctrl = None if passive else controller(ctrl_env, {"preset": preset})
    n = int(round(stop_time / h))
    acc, defl, current, estimate, force, command, body = (np.empty(n) for _ in range(7))
    vr_state = plant.vr(INPUTS)
    vr_extra = plant.vr(["body.acceleration", "suspension.deflection", "actuator.force"])
    vr_plant_in = plant.vr(["road.elevation", "valve.current"])
    try:
        for k in range(n):
            t = k * h
            y = plant.fmu.getReal(vr_state)
            acc[k], defl[k], force[k] = plant.fmu.getReal(vr_extra)
            u, theta_hat, command[k] = 0.0, float("nan"), 0.0
            if ctrl is not None:
                ctrl.fmu.setReal(ctrl.vr(INPUTS), y)
                u, theta_hat, command[k] = ctrl.fmu.getReal(
                    ctrl.vr(["valve.current", "adaptation.estimate", "pressure.command"]))
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            current[k], estimate[k] = u, theta_hat
            body[k] = y[0]
            plant.fmu.setReal(vr_plant_in, [float(rp.paper_bump(t)), u])
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    finally:
        plant.close()
        if ctrl is not None:
            ctrl.close()
    return {"rms_acc": float(np.sqrt(np.mean(acc**2))), "peak_acc": float(np.abs(acc).max()),
            "peak_deflection": float(np.abs(defl).max()), "peak_current": float(np.abs(current).max()),
            "estimate": estimate, "time": np.arange(n) * h, "body": body, "force": force,
            "command": command}


def test_closed_loop_paper_bump(plant_env, ctrl_env):
    passive = closed_loop(plant_env, ctrl_env, None)
    tuned = closed_loop(plant_env, ctrl_env, TUNED)
    paper = closed_loop(plant_env, ctrl_env, PAPER)
    comfort = closed_loop(plant_env, ctrl_env, COMFORT)
    r_tuned = tuned["rms_acc"] / passive["rms_acc"]
    r_paper = paper["rms_acc"] / passive["rms_acc"]
    r_comfort = comfort["rms_acc"] / passive["rms_acc"]
    for label, res in (("passive", passive), ("tuned", tuned), ("paper", paper),
                       ("comfort", comfort)):
        report(f"closed loop paper-bump {label}: RMS acc {res['rms_acc']:.4f} m/s2, peak acc "
               f"{res['peak_acc']:.3f} m/s2, peak |d| {res['peak_deflection'] * 1e3:.3f} mm, "
               f"peak |u| {res['peak_current']:.3f} mA")
    report(f"RMS body acceleration ratios: tuned/passive {r_tuned:.3f}, paper/passive {r_paper:.3f}, "
           f"comfort/passive {r_comfort:.3f}")
    # comfort brings the car to rest: within 1 mm after 5 s, a small force, v_c never clipped
    late = comfort["time"] > 5.0
    rms_force_late = float(np.sqrt(np.mean(comfort["force"][late] ** 2)))
    settled = float(np.abs(comfort["body"][late]).max())
    clipped = float(np.mean(np.abs(comfort["command"]) >= 0.9 * P_S * (1 - 1e-12)))
    tuned_clipped = float(np.mean(np.abs(tuned["command"]) >= 0.9 * P_S * (1 - 1e-12)))
    report(f"comfort: max |x1| over 5..10 s {settled * 1e3:.3f} mm, RMS force over 5..10 s "
           f"{rms_force_late:.0f} N, v_c at its clip {100 * clipped:.1f} % (tuned "
           f"{100 * tuned_clipped:.1f} %)")
    assert r_comfort <= 0.44
    assert settled < 1e-3
    assert rms_force_late <= 800.0
    assert clipped == 0.0
    assert tuned_clipped > 0.5  # the limit cycle comfort removes
    assert r_tuned < 0.75  # clearly better than passive
    assert r_paper > 1.0  # the spec: the paper's design makes it worse
    assert tuned["peak_deflection"] < X_B and tuned["peak_current"] <= 20.0
    assert np.all((tuned["estimate"] >= 0.3) & (tuned["estimate"] <= 3.0))
