"""Issue 12: operating limits are events, not warnings. Every fmi2DoStep of the plant and the
controller must answer fmi2OK on every bundled scenario, and the plant alone must answer
fmi2OK at constant valve currents up to far beyond the valve's rating.

The status is that of the bare C function: fmu_support.do_step_status calls the ctypes
function pointer that fmpy resolved from the binary, so an fmi2Warning is seen (fmpy's
FMU2Slave.doStep drops it) and Discard or Error come back as values (fmpy would raise).

Roads: each scenario's road is taken from the Rust master's CSV for that scenario (the
`road.elevation` column, the value set at each communication point), since the ISO 8608 road
comes from the master's seeded generator; duration, step and the FMU parameters (the
controller's preset among them) come from the scenario file itself. The loop is the master's
Gauss-Seidel order, and its body position is checked against the master's, so that the
statuses seen are those of the same runs.

Run: .venv/bin/python -m pytest -q -s tests/python/test_status_ok.py
"""

from __future__ import annotations

import collections
import glob
import os
import subprocess
import sys
import time
import tomllib

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
from test_master import REPO, envs, read_csv, suspension  # noqa: E402,F401  (fixtures)

STATE = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
         "actuator.pressure", "valve.position")
BUNDLED = ("paper-bump", "iso8608-class-c", "smooth-bump", "pothole", "curb", "sine-sweep",
           "paper-bump-paper-preset")
P_S = 10342500.0  # spec section 2


def report(msg: str):
    print(f"\n[status OK] {msg}", flush=True)


def not_ok(statuses) -> dict:
    """{status name: count} of the statuses that are not fmi2OK."""
    c = collections.Counter(int(s) for s in statuses if s != 0)
    return {fs.FMI2_STATUS_NAMES.get(k, str(k)): v for k, v in sorted(c.items())}


def first_not_ok(statuses, times):
    bad = [i for i, s in enumerate(statuses) if s != 0]
    return None if not bad else (float(times[bad[0]]), fs.FMI2_STATUS_NAMES.get(statuses[bad[0]]))


def warnings_logged(session, last=3):
    return [m for s, c, m in session.messages if s != 0][-last:]


def scenario_files():
    return sorted(os.path.splitext(os.path.basename(p))[0]
                  for p in glob.glob(os.path.join(REPO, "scenarios", "*.toml")))


def test_the_raw_status_comes_through(envs):
    """The mechanism itself: the bare function pointers return fmi2Warning (1) and fmi2Error
    (3) as values; fmpy's own doStep raises on the Error (and has no return value at all)."""
    from ctypes import c_double, c_int, c_uint

    from fmpy.fmi1 import FMICallException

    plant_env, _ = envs
    s = fs.Session(plant_env, "plant", log_size=50)
    try:
        s.initialize({})
        vr = (c_uint * 1)(*s.vr(["road.elevation"]))
        # a second-order input derivative: the plant ignores it and warns (its XML says so)
        warn = s.fmu._functions["fmi2SetRealInputDerivatives"](
            s.fmu.component, vr, 1, (c_int * 1)(2), (c_double * 1)(1.0))
        assert int(warn) == 1, s.log_text()
        assert fs.do_step_status(s.fmu, 0.0, 1e-3) == 0
        assert fs.do_step_status(s.fmu, 1e-3, -1e-3) == 3  # a refused step, as a value
        with pytest.raises(FMICallException):
            s.fmu.doStep(currentCommunicationPoint=1e-3, communicationStepSize=-1e-3)
        assert fs.do_step_status(s.fmu, 1e-3, 1e-3) == 0  # still usable
    finally:
        s.close()


def test_the_bundled_scenarios_are_all_covered():
    assert set(BUNDLED) <= set(scenario_files()), scenario_files()


@pytest.mark.parametrize("scenario", scenario_files())
def test_every_step_ok_on_scenario(suspension, envs, tmp_path, scenario):  # noqa: F811
    with open(os.path.join(REPO, "scenarios", f"{scenario}.toml"), "rb") as f:
        data = tomllib.load(f)
    duration, step = float(data["duration"]), float(data.get("step", 1e-3))
    params = data.get("parameters", {})
    plant_params = dict(params.get("plant", {}))
    ctrl_params = dict(params.get("controller", {}))
    active = bool(data.get("active", True))
    assert data.get("algorithm", "sampled") == "sampled"
    assert "connection" not in data and "fmus" not in data  # the plain wiring, our FMUs

    res = subprocess.run([suspension, "run", scenario, "--out", str(tmp_path), "--no-plot"],
                         cwd=REPO, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    master = read_csv(tmp_path / scenario / ("active.csv" if active else "passive.csv"))
    road = master["road.elevation"]
    n = int(round(duration / step))
    assert len(road) == n + 1

    plant_env, ctrl_env = envs
    plant = fs.Session(plant_env, "plant", log_size=50)
    ctrl = fs.Session(ctrl_env, "controller", log_size=50) if active else None
    plant_st, ctrl_st, x1 = [], [], np.empty(n + 1)
    t0 = time.perf_counter()
    try:
        plant.fmu.setupExperiment(startTime=0.0, stopTime=duration)
        plant.set({"actuator_enabled": active, **plant_params})
        plant.fmu.setReal(plant.vr(["road.elevation"]), [float(road[0])])
        plant.fmu.enterInitializationMode()
        plant.fmu.exitInitializationMode()
        vr_state, vr_road, vr_u = plant.vr(STATE), plant.vr(["road.elevation"]), \
            plant.vr(["valve.current"])
        if ctrl:
            ctrl.fmu.setupExperiment(startTime=0.0, stopTime=duration)
            ctrl.set(ctrl_params)
            ctrl.fmu.enterInitializationMode()
            ctrl.fmu.setReal(ctrl.vr(STATE), plant.fmu.getReal(vr_state))
            ctrl.fmu.exitInitializationMode()
            vr_in, vr_out = ctrl.vr(STATE), ctrl.vr(["valve.current"])
            preset = ctrl.get(["preset"])["preset"]
        else:
            preset = None
        for k in range(n + 1):
            t = min(k * step, duration)
            plant.fmu.setReal(vr_road, [float(road[k])])
            if ctrl:
                ctrl.fmu.setReal(vr_in, plant.fmu.getReal(vr_state))
                plant.fmu.setReal(vr_u, ctrl.fmu.getReal(vr_out))
            x1[k] = plant.fmu.getReal(vr_state[:1])[0]
            if k == n:
                break
            h = min((k + 1) * step, duration) - t
            if ctrl:
                ctrl_st.append(fs.do_step_status(ctrl.fmu, t, h))
                if ctrl_st[-1] > 1:
                    break
            plant_st.append(fs.do_step_status(plant.fmu, t, h))
            if plant_st[-1] > 1:
                break
        elapsed = time.perf_counter() - t0
        times = np.arange(n) * step
        msg = (f"{scenario} ({duration:g} s / {step:g} s, preset {preset}, plant parameters "
               f"{plant_params}): plant {len(plant_st)} steps, not OK {not_ok(plant_st)} "
               f"(first at {first_not_ok(plant_st, times)}); controller {len(ctrl_st)} steps, "
               f"not OK {not_ok(ctrl_st)}; fmpy loop {elapsed:.1f} s")
        report(msg)
        plant_log, ctrl_log = warnings_logged(plant), (warnings_logged(ctrl) if ctrl else [])
    finally:
        plant.close()
        if ctrl:
            ctrl.close()
    assert len(plant_st) == n, msg
    assert all(s == 0 for s in plant_st), f"{msg}\nplant log: {plant_log}"
    if active:
        assert len(ctrl_st) == n, msg
        assert all(s == 0 for s in ctrl_st), f"{msg}\ncontroller log: {ctrl_log}"
        if "preset" in ctrl_params:
            assert preset == ctrl_params["preset"]
    # the same run as the master's (same road, parameters and order)
    scale = max(float(np.max(np.abs(master["plant:body.position"]))), 1e-12)
    assert np.max(np.abs(x1 - master["plant:body.position"])) <= 1e-9 * scale


@pytest.mark.parametrize("current", [1.0, 10.0, 1000.0], ids=lambda c: f"{c:g}mA")
def test_plant_alone_every_step_ok_at_constant_current(envs, current):
    """Flat road, actuator on, valve current held at 1, 10 (full stroke) and 1000 mA (100 x
    the rating: spool on its stop, load pressure driven to the supply pressure) for 10 s at
    1 ms: every doStep fmi2OK."""
    plant_env, _ = envs
    step, n = 1e-3, 10_000
    s = fs.Session(plant_env, "plant", log_size=50)
    statuses, peak_p = [], 0.0
    t0 = time.perf_counter()
    try:
        s.initialize({"actuator_enabled": True})
        vr_in = s.vr(["road.elevation", "valve.current"])
        vr_p = s.vr(["actuator.pressure", "valve.position"])
        for k in range(n):
            s.fmu.setReal(vr_in, [0.0, current])
            statuses.append(fs.do_step_status(s.fmu, k * step, step))
            if statuses[-1] > 1:
                break
            p, x6 = s.fmu.getReal(vr_p)
            peak_p = max(peak_p, abs(p))
        log = warnings_logged(s)
        events = len(fs.event_messages(s.messages))
    finally:
        s.close()
    msg = (f"plant alone at {current:g} mA, 10 s / 1 ms: {len(statuses)} steps, not OK "
           f"{not_ok(statuses)} (first at {first_not_ok(statuses, np.arange(n) * step)}); "
           f"peak |x5| / P_s = {peak_p / P_S:.6f}; final x6 = {x6:.6g} m; "
           f"{time.perf_counter() - t0:.1f} s")
    report(msg)
    assert len(statuses) == n, msg
    assert all(st == 0 for st in statuses), f"{msg}\nlog: {log}"
    assert peak_p <= P_S  # spec: the pressure stays at or below P_s
    if current >= 10.0:
        assert abs(x6) == pytest.approx(0.01, rel=1e-12)  # full stroke / on the stop
    assert events >= 0
