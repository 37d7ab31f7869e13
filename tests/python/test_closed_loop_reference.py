"""The Rust master's closed-loop result on paper-bump against a closed loop written here from
the two independent Python references: reference_plant.py (scipy LSODA, restarted at every
communication point with r and u held) and reference_controller.py (the sampled controller,
its internal states integrated with DOP853). The measures of spec section 5 are computed here
too, the Wk weighting included, without the project's Rust code."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import reference_controller as rc  # noqa: E402
import reference_plant as rp  # noqa: E402
from test_master import REPO, suspension  # noqa: E402,F401  (fixture)

G = 9.80665


def report(msg: str):
    print(f"\n[closed-loop reference] {msg}", flush=True)


def wk_magnitude(f):
    """|Wk(f)| from ISO 2631-1's four factors, as scipy analog filters."""
    w = lambda hz: 2 * math.pi * hz  # noqa: E731
    q = 1 / math.sqrt(2)
    factors = [
        ([1, 0, 0], [1, w(0.4) / q, w(0.4) ** 2]),  # high pass 0.4 Hz
        ([w(100) ** 2], [1, w(100) / q, w(100) ** 2]),  # low pass 100 Hz
        ([1 / w(12.5), 1], [1 / w(12.5) ** 2, 1 / (0.63 * w(12.5)), 1]),  # a-v transition
        ([1, w(2.37) / 0.91, w(2.37) ** 2], [1, w(3.35) / 0.91, w(3.35) ** 2]),  # upward step
    ]
    total = np.ones_like(f, dtype=float)
    for b, a in factors:
        _, h = signal.freqs(b, a, worN=2 * math.pi * np.asarray(f, dtype=float))
        total = total * np.abs(h)
    return total


def wk_rms(x, dt):
    x = np.asarray(x)
    n = len(x)
    spectrum = np.fft.rfft(x)
    f = np.fft.rfftfreq(n, dt)
    weight = np.full(len(f), 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    return math.sqrt(np.sum(weight * np.abs(spectrum) ** 2 * wk_magnitude(f) ** 2) / n**2)


def closed_loop_reference(stop_time, step, active, controller_params=None, rtol=1e-9):
    p = rp.PlantParams(actuator_enabled=active)
    m = rp._Model(p)
    integ = rp._LsodaIntegrator(m, rtol, 1.0)
    ctrl = rc.ReferenceController(controller_params or {}) if active else None
    y = rp._initial_state(p)
    n = int(round(stop_time / step))
    rows = []
    for k in range(n + 1):
        t = k * step
        r = float(rp.paper_bump(t))
        x = y[:6]
        u, theta_hat = 0.0, float("nan")
        if ctrl:
            out = ctrl.outputs(x)
            u, theta_hat = out["valve.current"], out["adaptation.estimate"]
        rows.append((t, y[0], m.acc_body(y), y[0] - y[1], y[1] - r, m.A * y[4] if active else 0.0,
                     u, theta_hat))
        if k == n:
            break
        if ctrl:
            ctrl.advance(x, step)
        integ.r = r
        integ.seg = (t, y[5], m.kv * u)
        integ.restart(t, y)
        y = integ.advance((k + 1) * step)
    return np.array(rows), p


def measures(rows, p, dt):
    rows = rows[1:]  # the communication points after t = 0, as the master takes them
    _, x1, acc, d, tyre, force, u, theta = rows.T
    load = p.tyre_stiffness * np.abs(tyre) / ((p.sprung_mass + p.unsprung_mass) * G)
    rms = lambda v: float(np.sqrt(np.mean(np.square(v))))  # noqa: E731
    out = {
        "rms_body_acceleration": rms(acc),
        "peak_body_acceleration": float(np.max(np.abs(acc))),
        "wk_rms_body_acceleration": wk_rms(acc, dt),
        "peak_suspension_deflection": float(np.max(np.abs(d))),
        "rms_tyre_deflection": rms(tyre),
        "peak_dynamic_tyre_load_ratio": float(np.max(load)),
        "rms_dynamic_tyre_load_ratio": rms(load),
        "peak_actuator_force": float(np.max(np.abs(force))),
        "peak_valve_current": float(np.max(np.abs(u))),
        "body_position_min": float(np.min(x1)),
        "body_position_max": float(np.max(x1)),
    }
    if not np.isnan(theta[-1]):
        out["final_estimate"] = float(theta[-1])
    return out


@pytest.mark.parametrize("scenario,controller_params", [("paper-bump", {}),
                                                        ("paper-bump-paper-preset", {"preset": 2})])
def test_master_closed_loop_matches_the_python_reference(suspension, tmp_path, scenario,  # noqa: F811
                                                         controller_params):
    res = subprocess.run([suspension, "run", scenario, "--out", str(tmp_path), "--no-plot"],
                         cwd=REPO, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    master = json.loads((tmp_path / scenario / "measures.json").read_text())
    for label, active in (("active", True), ("passive", False)):
        rows, p = closed_loop_reference(10.0, 1e-3, active, controller_params)
        ours = measures(rows, p, 1e-3)
        worst = 0.0
        for key, value in ours.items():
            theirs = master[label][key]
            if value == 0.0:
                assert abs(theirs) < 1e-12, (label, key, theirs)
                continue
            rel = abs(theirs - value) / abs(value)
            worst = max(worst, rel)
            assert rel < 0.01, (scenario, label, key, theirs, value, rel)
        report(f"{scenario} {label}: {len(ours)} measures, worst relative difference "
               f"{worst:.2e}; RMS acc master {master[label]['rms_body_acceleration']:.5f}, "
               f"reference {ours['rms_body_acceleration']:.5f} m/s2")
