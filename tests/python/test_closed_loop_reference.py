"""The Rust master's closed-loop result on paper-bump against a closed loop written here from
the two independent Python references: reference_plant.py (scipy LSODA, restarted at every
communication point where r or u changes, both held over the step, the tyre contact as located
events) and
reference_controller.py (the sampled controller, its internal states integrated with DOP853).
The measures of spec section 5 are computed here too, the Wk weighting included, without the
project's Rust code.

Cases (each: the master's active and passive runs, every measure within 1 %):
- paper-bump as the scenario file has it (the default preset, comfort) at a 1e-4 s
  communication step (the master is run with --step 1e-4);
- paper-bump with preset = tuned named explicitly (a scenario file derived here from
  scenarios/paper-bump.toml), at the file's 1 ms step;
- paper-bump-paper-preset (preset = paper in the file), 1 ms.
The preset each case compares is checked from the scenario file as read, before the runs.
Run times (2 shared cores, measured): the comfort case at 0.1 ms about 32 s (reference closed
loop 28 s of it, the master 1.4 s), each 1 ms case about 5 s; printed with -s."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
import tomllib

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


def closed_loop_reference(stop_time, step, active, controller_params=None, rtol=1e-9,
                          plant_params=None):
    """Gauss-Seidel sampled loop: at t_k the controller reads the plant's state and gives u_k;
    r_k and u_k are held over [t_k, t_k+1). The plant integrator restarts only where r or u
    changes (it always restarts with the controller on, whose u changes every step)."""
    p = rp.PlantParams(actuator_enabled=active).replace(**(plant_params or {}))
    m = rp._Model(p)
    integ = rp._LsodaIntegrator(m, rtol, 1.0)
    ctrl = rc.ReferenceController(controller_params or {}) if active else None
    y = rp._initial_state(p)
    n = int(round(stop_time / step))
    rows = []
    held = None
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
        if held != (r, u):
            integ.r = r
            integ.seg = (t, y[5], m.kv * u)
            integ.restart(t, y)
            held = (r, u)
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


def toml_text(data: dict, prefix: str = "") -> str:
    """A TOML file for a parsed scenario (scalars, then tables; enough for scenarios)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise TypeError(f"cannot write {v!r}")
    lines = [f"{k} = {value(v)}" for k, v in data.items() if not isinstance(v, dict)]
    text = "\n".join(lines) + "\n"
    for k, v in data.items():
        if isinstance(v, dict):
            name = f"{prefix}{k}"
            scalars = {a: b for a, b in v.items() if not isinstance(b, dict)}
            text += f"\n[{name}]\n" + toml_text(scalars) if scalars else ""
            text += toml_text({a: b for a, b in v.items() if isinstance(b, dict)}, name + ".")
    return text if text.strip() else ""


# (id, scenario in scenarios/, controller parameters set over the file's, --step, preset expected)
CASES = [
    ("paper-bump comfort 0.1 ms", "paper-bump", None, 1e-4, rc.PRESET_VALUES["comfort"]),
    ("paper-bump tuned", "paper-bump", {"preset": rc.PRESET_VALUES["tuned"]}, None,
     rc.PRESET_VALUES["tuned"]),
    ("paper-bump-paper-preset", "paper-bump-paper-preset", None, None,
     rc.PRESET_VALUES["paper"]),
]


@pytest.mark.parametrize("case,scenario,override,step,preset", CASES, ids=[c[0] for c in CASES])
def test_master_closed_loop_matches_the_python_reference(suspension, tmp_path, case,  # noqa: F811
                                                         scenario, override, step, preset):
    path = os.path.join(REPO, "scenarios", f"{scenario}.toml")
    with open(path, "rb") as f:
        data = tomllib.load(f)
    road = data["road"]
    assert road["kind"] == "paper-bump"
    assert road.get("a0", rp.PAPER_BUMP_A0) == rp.PAPER_BUMP_A0
    assert road.get("b0", rp.PAPER_BUMP_B0) == rp.PAPER_BUMP_B0
    assert data.get("algorithm", "sampled") == "sampled"
    params = data.get("parameters", {})
    controller_params = dict(params.get("controller", {}))
    plant_params = dict(params.get("plant", {}))
    if override:
        controller_params.update(override)
        data = dict(data, parameters=dict(params, controller=controller_params))
        path = str(tmp_path / f"{scenario}-{case.split()[-1]}.toml")
        with open(path, "w") as f:
            f.write(toml_text(data))
        name = os.path.splitext(os.path.basename(path))[0]
    else:
        name = scenario
    # the design compared is the one the case names (the reference's default is comfort, as the
    # FMU's is by spec section 3)
    assert rc.ReferenceController(controller_params).params["preset"] == preset, case
    duration = float(data["duration"])
    h = float(step or data["step"])
    args = [suspension, "run", path if override else scenario, "--out", str(tmp_path),
            "--no-plot"]
    if step:
        args += ["--step", repr(step)]
    t0 = time.perf_counter()
    res = subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=600)
    t_master = time.perf_counter() - t0
    assert res.returncode == 0, res.stderr
    master = json.loads((tmp_path / name / "measures.json").read_text())
    assert master["step"] == pytest.approx(h, rel=1e-12)
    assert master["duration"] == pytest.approx(duration, rel=1e-12)
    timings = []
    for label, active in (("active", True), ("passive", False)):
        t0 = time.perf_counter()
        rows, p = closed_loop_reference(duration, h, active, controller_params,
                                        plant_params=plant_params)
        timings.append(time.perf_counter() - t0)
        ours = measures(rows, p, h)
        worst, worst_key = 0.0, None
        for key, value in ours.items():
            theirs = master[label][key]
            if value == 0.0:
                assert abs(theirs) < 1e-12, (label, key, theirs)
                continue
            rel = abs(theirs - value) / abs(value)
            if rel > worst:
                worst, worst_key = rel, key
            assert rel < 0.01, (case, label, key, theirs, value, rel)
        report(f"{case} {label} (h = {h:g} s): {len(ours)} measures, worst relative difference "
               f"{worst:.2e} ({worst_key}); RMS acc master "
               f"{master[label]['rms_body_acceleration']:.5f}, reference "
               f"{ours['rms_body_acceleration']:.5f} m/s2")
    report(f"{case}: run times master (active + passive) {t_master:.1f} s, reference active "
           f"{timings[0]:.1f} s, passive {timings[1]:.1f} s")
