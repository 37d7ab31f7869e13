"""fmpy-driven tests of the FMI 2.0 Co-Simulation FMU `QuarterCarPlant`.

The FMU is looked for at <repo>/target/fmu/QuarterCarPlant.fmu (relative to this file:
tests/python/../../target/fmu/), or where the environment variable QUARTER_CAR_FMU points.
If it is missing the FMU tests are skipped, unless REQUIRE_FMU is set (to anything but "" or
"0"), in which case a missing FMU is a failure.

The independent reference is reference_plant.py (written from docs/model.md).
Run with `python -m pytest -q -s tests/python` to see the measured figures.
"""

from __future__ import annotations

import collections
import csv
import math
import os
import subprocess
import sys
import time

import numpy as np
import pytest
import scipy.linalg

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
import reference_plant as rp  # noqa: E402

INPUTS = ("road.elevation", "valve.current")
OUTPUTS = rp.OUTPUT_NAMES
# ratios the plant outputs with its own parameters; checked against the spec formulas below
RATIO_OUTPUTS = ("tyre.dynamic_load_ratio", "suspension.travel_ratio")
READ_OUTPUTS = OUTPUTS + RATIO_OUTPUTS
REAL_PARAMETERS = [n for n in rp.PlantParams.names() if n != "actuator_enabled"] + [
    "integrator_tolerance"
]


# --------------------------------------------------------------------------------------------
# locating and driving the FMU
# --------------------------------------------------------------------------------------------
def report(msg: str):
    print(f"\n[QuarterCarPlant] {msg}", flush=True)


@pytest.fixture(scope="session")
def fmu_file():
    return fs.existing_fmu("QuarterCarPlant", "QUARTER_CAR_FMU")


@pytest.fixture(scope="session")
def fmu_env(fmu_file, tmp_path_factory):
    return fs.extracted(fmu_file, str(tmp_path_factory.mktemp("fmu")))


class FmuRunError(AssertionError):
    pass


def run_fmu(env, t, r, u=None, params: dict | None = None, integrator_tolerance=None):
    """Drive the FMU with FMU2Slave: inputs set at t_k, doStep(t_k, t_k+1 - t_k), outputs read
    right after each step (before the next inputs are set). Returns outputs at t[0..N].
    A failing FMI call becomes an assertion error that quotes the FMU's log messages."""
    from fmpy.fmi2 import FMU2Slave

    md, vars_ = env["md"], env["vars"]
    t = np.asarray(t, dtype=float)
    N = len(t) - 1
    u = np.zeros(N + 1) if u is None else np.asarray(u, dtype=float)
    params = dict(params or {})
    if integrator_tolerance is not None:
        params["integrator_tolerance"] = integrator_tolerance
    messages = collections.deque(maxlen=20)
    callbacks = fs.make_callbacks(messages)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=env["dir"],
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    k = -1
    try:
        fmu.setupExperiment(startTime=float(t[0]))
        for name, value in params.items():
            v = vars_[name]
            if v.type == "Boolean":
                fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                fmu.setReal([v.valueReference], [float(value)])
        vr_in = [vars_[n].valueReference for n in INPUTS]
        vr_out = [vars_[n].valueReference for n in READ_OUTPUTS]
        fmu.setReal(vr_in, [float(r[0]), float(u[0])])
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        Y = np.empty((N + 1, len(READ_OUTPUTS)))
        Y[0] = fmu.getReal(vr_out)
        for k in range(N):
            fmu.setReal(vr_in, [float(r[k]), float(u[k])])
            fmu.doStep(currentCommunicationPoint=float(t[k]),
                       communicationStepSize=float(t[k + 1] - t[k]))
            Y[k + 1] = fmu.getReal(vr_out)
        fmu.terminate()
    except Exception as e:  # FMICallException and the like
        log = "\n".join(f"  [{s}] {c}: {m}" for s, c, m in list(messages)[-6:])
        raise FmuRunError(f"FMU call failed (step {k}, t = {t[max(k, 0)]:.6g} s, "
                          f"parameters {params}): {e}\nFMU log:\n{log}") from e
    finally:
        fmu.freeInstance()
        del callbacks
    out = {"time": t}
    for i, n in enumerate(READ_OUTPUTS):
        out[n] = Y[:, i]
    return out


def timed(label, fn, *a, **kw):
    t0 = time.perf_counter()
    res = fn(*a, **kw)
    report(f"{label}: {time.perf_counter() - t0:.2f} s")
    return res


# --------------------------------------------------------------------------------------------
# reference self-check (needs no FMU)
# --------------------------------------------------------------------------------------------
def test_reference_self_agreement():
    """The reference's primary method (LSODA, closed-form spool, rtol 1e-10) against LSODA at
    rtol 1e-12 and against Radau (spool as ODE state with hard-stop events) on short horizons;
    the agreement must be far below the FMU test bounds (1e-5 m, 0.5 %)."""
    t, r, u = rp.passive_paper_bump_inputs(2.5)
    p = rp.PlantParams(actuator_enabled=False)
    a = rp.simulate(t, r, u, p, "lsoda", 1e-10)
    b = rp.simulate(t, r, u, p, "lsoda", 1e-12, atol_scale=0.1)
    c1 = rp.compare(a, b)
    report(f"reference passive paper-bump 0-2.5 s, lsoda 1e-10 vs 1e-12: "
           f"max|dx1| = {c1['max_abs_body_position_error']:.3g} m, "
           f"RMS acc rel diff = {c1['rms_acc_rel_diff']:.3g}")
    assert c1["max_abs_body_position_error"] < 1e-8
    assert c1["rms_acc_rel_diff"] < 1e-5

    # spool hitting its hard stop (15 mA > 10 mA stroke): closed form vs integrated spool
    t, r, u = rp.active_open_loop_inputs(0.12, amplitude=40.0, freq=3.0)
    p = rp.PlantParams()
    a = rp.simulate(t, r, u, p, "lsoda", 1e-10)
    b = rp.simulate(t, r, u, p, "radau", 1e-10)
    c2 = rp.compare(a, b)
    spool_err = float(np.max(np.abs(a["valve.position"] - b["valve.position"])))
    report(f"reference saturating spool 0-0.12 s, lsoda vs radau: "
           f"max|dx1| = {c2['max_abs_body_position_error']:.3g} m, "
           f"pressure err/peak = {c2['pressure_error_rel_peak']:.3g}, max|dx6| = {spool_err:.3g} m")
    assert np.max(np.abs(a["valve.position"])) == p.spool_limit  # the stop is reached
    assert c2["max_abs_body_position_error"] < 1e-8
    assert c2["pressure_error_rel_peak"] < 1e-5
    assert spool_err < 1e-9


# --------------------------------------------------------------------------------------------
# FMU: structure
# --------------------------------------------------------------------------------------------
def test_validate_fmu(fmu_file):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(fmu_file)
    for p in problems:
        report(f"validation problem: {p}")
    assert problems == []


def test_interface_and_defaults(fmu_env):
    """Variable names, causalities, types and the spec's default parameter values."""
    md, vars_ = fmu_env["md"], fmu_env["vars"]
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None
    for n in INPUTS:
        assert n in vars_, n
        assert vars_[n].causality == "input" and vars_[n].type == "Real"
    for n in READ_OUTPUTS:
        assert n in vars_, n
        assert vars_[n].causality == "output" and vars_[n].type == "Real"
    defaults = rp.PlantParams()
    for n in REAL_PARAMETERS:
        assert n in vars_, n
        v = vars_[n]
        assert v.causality == "parameter" and v.type == "Real", n
        if n != "integrator_tolerance":
            expected = getattr(defaults, n)
            assert float(v.start) == pytest.approx(expected, rel=1e-12, abs=0.0), n
    v = vars_["actuator_enabled"]
    assert v.causality == "parameter" and v.type == "Boolean"
    assert str(v.start).lower() in ("true", "1")
    report(f"integrator_tolerance default = {vars_['integrator_tolerance'].start}")


# --------------------------------------------------------------------------------------------
# FMU: fmpy command line with a CSV road
# --------------------------------------------------------------------------------------------
def write_paper_bump_csv(path, stop_time, step):
    """paper-bump on the communication grid, each discontinuity as two rows at the same time
    (left and right value), as fmpy's CSV input expects."""
    t = rp.time_grid(stop_time, step)
    r = rp.paper_bump(t)
    jumps = rp.paper_bump_limits()
    rows = []
    for tk, rk in zip(t, r):
        hit = [j for j in jumps if math.isclose(tk, j[0], rel_tol=0, abs_tol=1e-9)]
        if hit:
            rows.append((tk, hit[0][1]))
            rows.append((tk, hit[0][2]))
        else:
            rows.append((tk, rk))
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "road.elevation", "valve.current"])
        for tk, rk in rows:
            w.writerow([repr(float(tk)), repr(float(rk)), "0.0"])
    return rows


def test_fmpy_cli_csv_road(fmu_env, tmp_path):
    stop, h = 3.0, 1e-3
    inp = tmp_path / "paper_bump.csv"
    out = tmp_path / "result.csv"
    rows = write_paper_bump_csv(inp, stop, h)
    assert sum(1 for i in range(1, len(rows)) if rows[i][0] == rows[i - 1][0]) == 4
    cmd = [sys.executable, "-m", "fmpy", "simulate", fmu_env["file"],
           "--input-file", str(inp), "--output-file", str(out),
           "--start-time", "0", "--stop-time", str(stop), "--output-interval", str(h),
           "--start-values", "actuator_enabled", "false"]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    report(f"fmpy simulate (CLI, {stop} s): {time.perf_counter() - t0:.2f} s, rc={proc.returncode}")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    from fmpy.util import read_csv

    res = read_csv(str(out))
    names = res.dtype.names
    for n in ("body.position", "wheel.position", "tyre.deflection", "suspension.deflection"):
        assert n in names, names
    tt = res["time"]
    assert tt[0] == 0.0 and tt[-1] == pytest.approx(stop)
    for n in names:
        assert np.all(np.isfinite(res[n])), n
    x1, x2 = res["body.position"], res["wheel.position"]
    # consistency of the derived outputs
    assert np.max(np.abs(res["suspension.deflection"] - (x1 - x2))) < 1e-12
    # the road reaches the tyre: right after the 16.3 mm step at t = 0.2 s the tyre is compressed
    # by about that much (the wheel cannot move far in 1-2 ms), and the body responds
    i_after = np.searchsorted(tt, 0.2 + 1.5e-3)
    step = rp.paper_bump_limits()[0][2]
    assert res["tyre.deflection"][i_after] == pytest.approx(-step, rel=0.2)
    assert np.max(np.abs(x1[tt < 0.199])) < 1e-12
    assert np.max(x1) > 5e-3
    assert np.max(x2) > 5e-3
    if "actuator.pressure" in names:
        assert np.max(np.abs(res["actuator.pressure"])) == 0.0
    # loose comparison with the reference fed with the road as fmpy applies it (right-hand
    # values at the discontinuities); a 1 ms shift of a step would still pass, a wrong model not
    r_cli = np.array([rp.paper_bump(tk + 1e-9) if any(math.isclose(tk, j[0], abs_tol=1e-9)
                                                      for j in rp.paper_bump_limits())
                      else rp.paper_bump(tk) for tk in tt])
    ref = rp.simulate(tt, r_cli, None, rp.PlantParams(actuator_enabled=False))
    err = float(np.max(np.abs(ref["body.position"] - x1)))
    report(f"CLI run vs reference: max |body.position error| = {err:.3g} m "
           f"(peak {np.max(np.abs(x1)):.4g} m)")
    assert err < 1e-3


# --------------------------------------------------------------------------------------------
# FMU: accuracy against the reference
# --------------------------------------------------------------------------------------------
def accuracy_figures(label, fmu_out, ref_out):
    c = rp.compare(fmu_out, ref_out)
    report(f"{label}: max|body.position error| = {c['max_abs_body_position_error']:.3g} m "
           f"(peak {np.max(np.abs(ref_out['body.position'])):.4g} m), "
           f"max|wheel.position error| = {c['max_abs_wheel_position_error']:.3g} m, "
           f"RMS body.acceleration FMU {c['rms_acc_a']:.6g} / ref {c['rms_acc_b']:.6g} m/s^2 "
           f"(rel diff {c['rms_acc_rel_diff']:.3g}), "
           f"max|pressure error|/peak = {c['pressure_error_rel_peak']:.3g} "
           f"(peak {c['pressure_peak']:.6g} Pa)")
    return c


def check_consistency(out, params: rp.PlantParams, r_held):
    A = params.piston_area
    assert np.max(np.abs(out["suspension.deflection"]
                         - (out["body.position"] - out["wheel.position"]))) < 1e-12
    assert np.max(np.abs(out["tyre.deflection"] - (out["wheel.position"] - r_held))) < 1e-12
    assert np.max(np.abs(out["actuator.force"] - A * out["actuator.pressure"])) <= (
        1e-12 * max(1.0, float(np.max(np.abs(out["actuator.force"])))))
    # spec section 5: dynamic tyre load over the static load, standard gravity
    load = (params.tyre_stiffness * (r_held - out["wheel.position"])
            / ((params.sprung_mass + params.unsprung_mass) * 9.80665))
    assert np.max(np.abs(out["tyre.dynamic_load_ratio"] - load)) <= (
        1e-12 * max(1.0, float(np.max(np.abs(load)))))
    assert np.max(np.abs(out["suspension.travel_ratio"]
                         - out["suspension.deflection"] / params.travel_limit)) < 1e-12


def held_road(r):
    """road value held when the outputs at t_k are read (r_{k-1}; r_0 at t_0)."""
    r = np.asarray(r, dtype=float)
    return np.concatenate([[r[0]], r[:-1]])


@pytest.mark.parametrize("step", [1e-3, 1e-2], ids=["h=1ms", "h=10ms"])
def test_accuracy_passive_paper_bump(fmu_env, step):
    t, r, u = rp.passive_paper_bump_inputs(10.0, step)
    params = {"actuator_enabled": False}
    p = rp.PlantParams(**params)
    out = timed(f"FMU passive paper-bump 10 s / {step * 1e3:g} ms", run_fmu, fmu_env, t, r, u,
                params)
    ref = timed(f"reference passive paper-bump 10 s / {step * 1e3:g} ms", rp.simulate, t, r, u, p)
    c = accuracy_figures(f"passive paper-bump, h = {step * 1e3:g} ms", out, ref)
    for n in OUTPUTS:
        assert np.all(np.isfinite(out[n])), n
    check_consistency(out, p, held_road(r))
    assert np.max(np.abs(out["actuator.pressure"])) == 0.0
    assert np.max(np.abs(out["valve.position"])) == 0.0
    assert c["max_abs_body_position_error"] <= 1e-5
    assert c["rms_acc_rel_diff"] <= 5e-3


def test_integrator_tolerance_parameter(fmu_env):
    """integrator_tolerance must act: at 1e-8 the passive paper-bump error against the
    reference must be far below the default-tolerance error bound (and below the default's)."""
    t, r, u = rp.passive_paper_bump_inputs(10.0, 1e-3)
    params = {"actuator_enabled": False}
    p = rp.PlantParams(**params)
    ref = rp.simulate(t, r, u, p)
    out_d = run_fmu(fmu_env, t, r, u, params)
    out_t = timed("FMU passive paper-bump, integrator_tolerance = 1e-8", run_fmu, fmu_env, t, r,
                  u, params, integrator_tolerance=1e-8)
    e_d = rp.compare(out_d, ref)["max_abs_body_position_error"]
    e_t = rp.compare(out_t, ref)["max_abs_body_position_error"]
    report(f"integrator_tolerance: max|body.position error| default {e_d:.3g} m, "
           f"1e-8: {e_t:.3g} m")
    assert e_t <= 1e-7
    assert e_t < e_d


def test_accuracy_active_open_loop(fmu_env):
    t, r, u = rp.active_open_loop_inputs(10.0, 1e-3, amplitude=5.0, freq=1.5)
    p = rp.PlantParams()
    out = timed("FMU active open loop 10 s / 1 ms", run_fmu, fmu_env, t, r, u, {})
    ref = timed("reference active open loop 10 s / 1 ms", rp.simulate, t, r, u, p)
    c = accuracy_figures("active open loop (5 sin(2 pi 1.5 t) mA)", out, ref)
    for n in OUTPUTS:
        assert np.all(np.isfinite(out[n])), n
    check_consistency(out, p, held_road(r))
    spool_err = float(np.max(np.abs(out["valve.position"] - ref["valve.position"])))
    report(f"active open loop: max|valve.position error| = {spool_err:.3g} m")
    assert c["max_abs_body_position_error"] <= 1e-5
    assert c["rms_acc_rel_diff"] <= 5e-3
    assert c["pressure_error_rel_peak"] <= 5e-3
    assert spool_err <= 1e-7


def test_accuracy_spool_hard_stop(fmu_env):
    """valve current beyond the spool stroke (15 mA > x6_max / k = 10 mA): the spool must sit at
    its hard stop, and the response must still match the reference."""
    t, r, u = rp.active_open_loop_inputs(3.0, 1e-3, amplitude=15.0, freq=1.5)
    p = rp.PlantParams()
    out = timed("FMU saturating spool 3 s / 1 ms", run_fmu, fmu_env, t, r, u, {})
    ref = timed("reference saturating spool 3 s / 1 ms", rp.simulate, t, r, u, p)
    c = accuracy_figures("saturating spool (15 sin(2 pi 1.5 t) mA)", out, ref)
    x6 = out["valve.position"]
    spool_err = float(np.max(np.abs(x6 - ref["valve.position"])))
    report(f"saturating spool: max|valve.position| = {np.max(np.abs(x6)):.6g} m, "
           f"max|valve.position error| = {spool_err:.3g} m, "
           f"steps at the stop: {int(np.sum(np.abs(ref['valve.position']) >= p.spool_limit))}")
    assert np.max(np.abs(x6)) <= p.spool_limit * (1 + 1e-12)
    assert np.max(np.abs(x6)) >= p.spool_limit * (1 - 1e-9)
    assert c["max_abs_body_position_error"] <= 1e-5
    assert c["rms_acc_rel_diff"] <= 5e-3
    assert c["pressure_error_rel_peak"] <= 5e-3
    assert spool_err <= 1e-7


# --------------------------------------------------------------------------------------------
# FMU: physics with analytic / independent expectations
# --------------------------------------------------------------------------------------------
REST_CASES = {
    "active": {"actuator_enabled": True},
    "passive": {"actuator_enabled": False},
    # the passive linear quarter car (no sqrt damper) must be able to sit still as well
    "passive_no_sqrt_damper": {"actuator_enabled": False, "damper_sqrt_coefficient": 0.0},
}


@pytest.mark.parametrize("case", list(REST_CASES))
def test_rest_stays_at_rest(fmu_env, case):
    """Flat road, zero current, zero initial state: every output stays 0 for 10 s."""
    t = rp.time_grid(10.0, 1e-3)
    z = np.zeros(len(t))
    out = timed(f"FMU at rest ({case}) 10 s", run_fmu, fmu_env, t, z, z, REST_CASES[case])
    worst = max(float(np.max(np.abs(out[n]))) for n in OUTPUTS)
    report(f"at rest ({case}): max |output| = {worst:.3g}")
    assert worst <= 1e-12


ENERGY_CASES = {
    # body displaced 5 cm (suspension deflection inside the travel)
    "body_5cm": dict(initial_body_position=0.05),
    # both masses moving (sqrt damper active, then the locked bounce on the tyre)
    "velocities": dict(initial_body_velocity=0.5, initial_wheel_velocity=-1.0),
    # started 9 cm beyond the travel limit: in the bump stop for ~0.6 s, then out of it
    "bump_stop": dict(initial_body_position=0.15, initial_wheel_position=-0.02),
    # wheel kicked upward at 3 m/s
    "wheel_kick": dict(initial_wheel_velocity=3.0),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_energy_never_increases(fmu_env, case):
    """Passive, road held at 0: dE/dt = -(C_l dv^2 + C_s |dv| dv + C_n |dv|^1.5) <= 0 for
    |dv| < (C_n / (C_s - C_l))^2 = 1.2e5 m/s, so E (kinetic + linear and cubic spring + tyre +
    bump stop) must not increase between communication points (1e-9 relative slack). With
    lift-off the tyre's potential continues linearly beyond the lift-off point (its force is
    constant there), and the energy of the reference's formula is used."""
    params = dict(actuator_enabled=False, **ENERGY_CASES[case])
    p = rp.PlantParams(**params)
    t = rp.time_grid(3.0, 1e-3)
    z = np.zeros(len(t))
    out = run_fmu(fmu_env, t, z, z, params)
    d = out["suspension.deflection"]
    over = np.maximum(np.abs(d) - p.travel_limit, 0.0)
    on_road = out["tyre.dynamic_load_ratio"] > -1.0
    E_linear_tyre = (0.5 * p.sprung_mass * out["body.velocity"] ** 2
                     + 0.5 * p.unsprung_mass * out["wheel.velocity"] ** 2
                     + 0.5 * p.spring_linear_stiffness * d**2
                     + 0.25 * p.spring_cubic_stiffness * d**4
                     + 0.5 * p.tyre_stiffness * out["tyre.deflection"] ** 2
                     + 0.5 * p.bump_stop_stiffness * over**2)
    E = rp.energy_from_outputs(p, out)
    # while the wheel is on the road the two formulas are one
    assert E[on_road] == pytest.approx(E_linear_tyre[on_road], rel=1e-12)
    # initial outputs must reflect the initial_* parameters
    assert out["body.position"][0] == p.initial_body_position
    assert out["wheel.position"][0] == p.initial_wheel_position
    assert out["body.velocity"][0] == p.initial_body_velocity
    assert out["wheel.velocity"][0] == p.initial_wheel_velocity
    rise = np.diff(E) / E[:-1]
    n_stop = int(np.sum(over > 0))
    report(f"energy {case}: E0 = {E[0]:.6g} J, E(3 s) = {E[-1]:.6g} J, "
           f"max relative rise per step = {rise.max():.3g}, steps in bump stop = {n_stop}, "
           f"off the road = {int(np.sum(~on_road))}")
    if case == "bump_stop":
        assert n_stop > 10 and n_stop < len(t) - 10  # enters and leaves the bump stop region
    assert np.all(np.isfinite(E))
    assert E[-1] < E[0]
    assert rise.max() <= 1e-9


LINEAR = dict(actuator_enabled=False, spring_cubic_stiffness=0.0,
              damper_asymmetric_coefficient=0.0, damper_sqrt_coefficient=0.0)
LIN_Y0 = dict(initial_body_position=0.01, initial_wheel_position=-0.005,
              initial_body_velocity=0.0, initial_wheel_velocity=0.2)


def identified_eigenvalues(out, h):
    """continuous eigenvalues of the least-squares one-step map X_k+1 = Phi X_k (4 states)."""
    X = np.column_stack([out["body.position"], out["wheel.position"], out["body.velocity"],
                         out["wheel.velocity"]])
    Phi_T, *_ = np.linalg.lstsq(X[:-1], X[1:], rcond=None)
    mu = np.linalg.eigvals(Phi_T.T)
    return np.log(mu.astype(complex)) / h


def match_eigs(measured, expected):
    measured = list(measured)
    pairs = []
    for e in expected:
        j = int(np.argmin([abs(m - e) for m in measured]))
        pairs.append((e, measured.pop(j)))
    return pairs


@pytest.mark.parametrize("damping", [100.0, 0.0], ids=["damped", "undamped"])
def test_linear_free_response(fmu_env, damping):
    """Passive linear part (K_n = C_s = C_n = 0): free response against expm(A t) x0, and the
    natural frequencies identified from the FMU's outputs against the eigenvalues."""
    h, T = 1e-3, 3.0
    params = dict(LINEAR, damper_linear_coefficient=damping, **LIN_Y0)
    p = rp.PlantParams(**params)
    t = rp.time_grid(T, h)
    z = np.zeros(len(t))
    out = run_fmu(fmu_env, t, z, z, params)
    Amat, M, C, K = rp.linear_state_matrix(p)
    x0 = np.array([p.initial_body_position, p.initial_wheel_position, p.initial_body_velocity,
                   p.initial_wheel_velocity])
    Phi = scipy.linalg.expm(Amat * h)
    X = np.empty((len(t), 4))
    X[0] = x0
    for k in range(len(t) - 1):
        X[k + 1] = Phi @ X[k]
    # exact at the sample times: compare against expm(A t_k) directly at the end too
    assert np.allclose(X[-1], scipy.linalg.expm(Amat * t[-1]) @ x0, rtol=0, atol=1e-12)
    err_pos = max(float(np.max(np.abs(out["body.position"] - X[:, 0]))),
                  float(np.max(np.abs(out["wheel.position"] - X[:, 1]))))
    err_vel = max(float(np.max(np.abs(out["body.velocity"] - X[:, 2]))),
                  float(np.max(np.abs(out["wheel.velocity"] - X[:, 3]))))
    acc_exact = (Amat @ X.T).T[:, 2]
    err_acc = float(np.max(np.abs(out["body.acceleration"] - acc_exact)))

    lam = np.linalg.eigvals(Amat)
    w2, _ = scipy.linalg.eigh(K, M)
    omega_n = np.sqrt(w2)
    lam_meas = identified_eigenvalues(out, h)
    pairs = match_eigs(lam_meas, lam)
    eig_err = max(abs(m - e) / abs(e) for e, m in pairs)
    upper = sorted([m for _, m in pairs if m.imag > 0], key=lambda z_: z_.imag)
    f_meas = np.array([abs(m) for m in upper]) / (2 * np.pi)
    f_n = omega_n / (2 * np.pi)
    report(f"linear free response (C_l = {damping}): max|position error| = {err_pos:.3g} m, "
           f"max|velocity error| = {err_vel:.3g} m/s, max|body acc error| = {err_acc:.3g} m/s^2; "
           f"eigenvalues expected {np.array2string(np.sort_complex(lam), precision=5)}, "
           f"identified {np.array2string(np.sort_complex(lam_meas), precision=5)}, "
           f"max rel error {eig_err:.3g}; natural frequencies sqrt(eig(K, M))/2pi = "
           f"{np.array2string(f_n, precision=6)} Hz, identified |lambda|/2pi = "
           f"{np.array2string(f_meas, precision=6)} Hz")
    # amplitudes ~1e-2 m, ~0.3 m/s, ~0.5 m/s^2. Bounds: ~15x what an error-controlled
    # integrator at rtol 1e-6 gives here, and >= 30x below what a 1 % error in a mass or the
    # tyre stiffness gives (5e-4 .. 5e-3 m, 3e-3 .. 0.3 m/s, 0.016 .. 0.18 m/s^2).
    assert err_pos <= 1e-5
    assert err_vel <= 5e-4
    assert err_acc <= 5e-4
    assert eig_err <= 1e-4
    # |lambda| of the damped system equals the undamped natural frequency to O(zeta^2)
    zeta = max(-m.real / abs(m) for m in upper)
    assert np.allclose(f_meas, f_n, rtol=1e-4 + 2 * zeta**2)
    if damping == 0.0:
        assert max(abs(m.real) for _, m in pairs) <= 1e-4 * max(omega_n)


@pytest.mark.parametrize("mode", [0, 1], ids=["body_mode", "wheel_mode"])
def test_undamped_pure_mode_frequency(fmu_env, mode):
    """Linear, undamped (C_l = C_s = C_n = K_n = 0), started at rest in a mode shape v of
    K v = w^2 M v: the response is v cos(w t); w from the zero crossings of the dominant
    coordinate must equal sqrt of the generalised eigenvalue."""
    h, T = 1e-3, 5.0
    params = dict(LINEAR, damper_linear_coefficient=0.0)
    p = rp.PlantParams(**params)
    _, M, _, K = rp.linear_state_matrix(p)
    w2, V = scipy.linalg.eigh(K, M)
    v = V[:, mode]
    j = int(np.argmax(np.abs(v)))  # dominant coordinate: body (0) or wheel (1)
    v = 0.01 * v / v[j]
    params.update(initial_body_position=float(v[0]), initial_wheel_position=float(v[1]),
                  initial_body_velocity=0.0, initial_wheel_velocity=0.0)
    t = rp.time_grid(T, h)
    z = np.zeros(len(t))
    out = run_fmu(fmu_env, t, z, z, params)
    x = out["body.position" if j == 0 else "wheel.position"]
    idx = np.nonzero(np.sign(x[:-1]) * np.sign(x[1:]) < 0)[0]
    tc = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    half_period = np.polyfit(np.arange(len(tc)), tc, 1)[0]
    f_zc = 1.0 / (2.0 * half_period)
    f_n = math.sqrt(w2[mode]) / (2 * np.pi)
    # the other coordinate must follow the mode shape
    ratio_err = float(np.max(np.abs(out["body.position"] * v[1] - out["wheel.position"] * v[0])))
    report(f"undamped {'body' if mode == 0 else 'wheel'} mode from {len(tc)} zero crossings: "
           f"{f_zc:.7g} Hz (sqrt(eig(K, M))/2pi = {f_n:.7g} Hz, rel err "
           f"{abs(f_zc - f_n) / f_n:.3g}); mode-shape deviation {ratio_err:.3g} m^2")
    assert len(tc) >= 8
    assert abs(f_zc - f_n) / f_n <= 1e-4
    assert ratio_err <= 1e-4 * 0.01 * 0.01
