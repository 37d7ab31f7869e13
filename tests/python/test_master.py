"""The Rust master (`suspension`, built by ./scripts/test) against independent expectations:
a co-simulation loop written here with fmpy's FMU2Slave on the same FMUs, a third-party-style
FMU built here from C against the FMI 2.0 headers that ship with fmpy (checked against its
analytic solution), and clear errors for bad scenario files."""

from __future__ import annotations

import csv
import math
import os
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
import reference_plant as rp  # noqa: E402

REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
STATE = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
         "actuator.pressure", "valve.position")


def report(msg: str):
    print(f"\n[master] {msg}", flush=True)


@pytest.fixture(scope="session")
def suspension():
    path = os.environ.get("SUSPENSION_BIN") or os.path.join(REPO, "target", "release", "suspension")
    if not os.path.isfile(path):
        msg = f"the master binary is not at {path} (cargo build --release)"
        if fs.fmu_required():
            pytest.fail(msg)
        pytest.skip(msg)
    fs.existing_fmu("QuarterCarPlant", "QUARTER_CAR_FMU")
    fs.existing_fmu("FuzzySmcController", "FUZZY_SMC_FMU")
    return path


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(header)}


def run_master(suspension, args, cwd):
    return subprocess.run([suspension, *args], cwd=cwd, capture_output=True, text=True, timeout=600)


# --------------------------------------------------------------------------------------------
# the master against an fmpy loop
# --------------------------------------------------------------------------------------------
def fmpy_loop(plant_env, ctrl_env, columns, stop_time, step, algorithm, active=True):
    """The same system co-simulated by fmpy, each scheme written out: at each t_k the road is
    set, then
    sampled: controller inputs <- plant outputs, plant u <- controller u (the fixed point),
      the row recorded, both FMUs step from t_k;
    jacobi: every connected output read, the row recorded, every input set, both step;
    gauss-seidel: the row recorded, the plant fed the controller's u and stepped, then the
      controller fed the plant's outputs at t_(k+1) and stepped."""
    plant = fs.Session(plant_env, "plant")
    plant.initialize({"actuator_enabled": active})
    ctrl = fs.Session(ctrl_env, "controller") if active else None
    try:
        # initialisation: the master iterates to a fixed point in initialisation mode; the
        # plant's outputs do not depend on u, so one ordered pass reaches it
        if ctrl:
            ctrl.fmu.setupExperiment(startTime=0.0, stopTime=stop_time)
            ctrl.fmu.enterInitializationMode()
            ctrl.fmu.setReal(ctrl.vr(STATE), plant.fmu.getReal(plant.vr(STATE)))
            ctrl.fmu.exitInitializationMode()
        n = int(round(stop_time / step))
        vr_road = plant.vr(["road.elevation"])
        vr_u_plant = plant.vr(["valve.current"])
        probes = []
        for name in columns[2:]:
            component, variable = name.split(":", 1)
            s = plant if component == "plant" else ctrl
            probes.append((s, s.vr([variable])[0]))
        rows = []
        for k in range(n + 1):
            t = min(k * step, stop_time)
            r = float(rp.paper_bump(t))
            plant.fmu.setReal(vr_road, [r])
            last = k == n
            # at the stop no step follows: gauss-seidel sets the inputs as sampled does
            scheme = "sampled" if algorithm == "gauss-seidel" and last else algorithm
            if ctrl and scheme == "sampled":
                ctrl.fmu.setReal(ctrl.vr(STATE), plant.fmu.getReal(plant.vr(STATE)))
                plant.fmu.setReal(vr_u_plant, ctrl.fmu.getReal(ctrl.vr(["valve.current"])))
            if ctrl and scheme == "jacobi":
                y = plant.fmu.getReal(plant.vr(STATE))
                u = ctrl.fmu.getReal(ctrl.vr(["valve.current"]))
            # outputs as they are at t_k when the inputs of the step are decided
            rows.append([t, r] + [s.fmu.getReal([vr])[0] for s, vr in probes])
            if ctrl and scheme == "jacobi":
                ctrl.fmu.setReal(ctrl.vr(STATE), y)
                plant.fmu.setReal(vr_u_plant, u)
            if last:
                break
            h = min((k + 1) * step, stop_time) - t
            if ctrl and scheme == "gauss-seidel":
                # the plant first (the controller's current feeds through), fed the
                # controller's output at t_k; then the controller, fed the plant at t_(k+1)
                plant.fmu.setReal(vr_u_plant, ctrl.fmu.getReal(ctrl.vr(["valve.current"])))
                plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                ctrl.fmu.setReal(ctrl.vr(STATE), plant.fmu.getReal(plant.vr(STATE)))
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
                continue
            if ctrl:
                ctrl.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            plant.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    finally:
        plant.close()
        if ctrl:
            ctrl.close()
    data = np.array(rows)
    return {name: data[:, i] for i, name in enumerate(columns)}


@pytest.fixture(scope="session")
def envs(tmp_path_factory):
    plant = fs.extracted(fs.existing_fmu("QuarterCarPlant", "QUARTER_CAR_FMU"),
                         str(tmp_path_factory.mktemp("plant")))
    ctrl = fs.extracted(fs.existing_fmu("FuzzySmcController", "FUZZY_SMC_FMU"),
                        str(tmp_path_factory.mktemp("ctrl")))
    return plant, ctrl


@pytest.mark.parametrize("algorithm", ["sampled", "jacobi", "gauss-seidel"])
def test_master_agrees_with_an_fmpy_loop(suspension, envs, tmp_path, algorithm):
    scenario = tmp_path / "short.toml"
    scenario.write_text('description = "paper-bump, 3 s"\nduration = 3.0\nstep = 1e-3\n'
                        f'algorithm = "{algorithm}"\n[road]\nkind = "paper-bump"\n')
    res = run_master(suspension, ["run", str(scenario), "--out", str(tmp_path), "--no-plot"], REPO)
    assert res.returncode == 0, res.stderr
    for label, active in (("active", True), ("passive", False)):
        master = read_csv(tmp_path / "short" / f"{label}.csv")
        columns = list(master)
        ours = fmpy_loop(*envs, columns, 3.0, 1e-3, algorithm, active)
        worst = 0.0
        for name in columns:
            scale = max(np.max(np.abs(ours[name])), 1e-300)
            diff = np.max(np.abs(master[name] - ours[name])) / scale
            worst = max(worst, diff)
            assert diff <= 1e-9, (label, name, diff)
        report(f"{algorithm} {label}: {len(columns)} columns x {len(master['time'])} rows, "
               f"worst relative difference {worst:.1e}")


def test_main_command_writes_everything(suspension, tmp_path):
    res = run_master(suspension, ["run", "paper-bump", "--out", str(tmp_path)], REPO)
    assert res.returncode == 0, res.stderr
    out = tmp_path / "paper-bump"
    for name in ("active.csv", "passive.csv", "measures.json", "figure.png"):
        assert (out / name).is_file(), name
    import json
    m = json.loads((out / "measures.json").read_text())
    assert m["ratio"]["rms_body_acceleration"] < 0.75
    with open(out / "figure.png", "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert "RMS body acceleration" in res.stdout
    report("paper-bump table:\n" + res.stdout)


# --------------------------------------------------------------------------------------------
# a third-party-style FMU
# --------------------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def oscillator_fmu(tmp_path_factory):
    import fmpy

    gcc = shutil.which("gcc") or shutil.which("cc")
    if gcc is None:
        pytest.skip("no C compiler")
    headers = os.path.join(os.path.dirname(fmpy.__file__), "c-code")
    work = tmp_path_factory.mktemp("oscillator")
    so = work / "Oscillator.so"
    subprocess.run([gcc, "-shared", "-fPIC", "-O2", "-Wall", "-Werror", "-I", headers,
                    os.path.join(HERE, "oscillator", "oscillator.c"), "-o", str(so), "-lm"],
                   check=True)
    fmu = work / "Oscillator.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(HERE, "oscillator", "modelDescription.xml"), "modelDescription.xml")
        z.write(so, "binaries/linux64/Oscillator.so")
    return fmu


def oscillator_exact(t, m, c, k, x0, f):
    """x(t) of m x'' + c x' + k x = f (constant) from x(0) = x0, v(0) = 0, underdamped."""
    wn = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    wd = wn * math.sqrt(1 - zeta**2)
    xs = f / k
    a = x0 - xs
    return xs + a * np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))


@pytest.mark.parametrize("force", [0.0, 15.0])
def test_master_runs_a_foreign_fmu(suspension, oscillator_fmu, tmp_path, force):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(oscillator_fmu)) == []
    args = ["simulate", str(oscillator_fmu), "--stop", "5", "--step", "0.01",
            "--set", "c=0.4", "--output", str(tmp_path / "osc.csv")]
    if force:
        inputs = tmp_path / "force.csv"
        inputs.write_text(f"time,f\n0,{force}\n5,{force}\n")
        args += ["--input", str(inputs)]
    res = run_master(suspension, args, REPO)
    assert res.returncode == 0, res.stderr
    out = read_csv(tmp_path / "osc.csv")
    exact = oscillator_exact(out["time"], 1.0, 0.4, 39.47841760435743, 1.0, force)
    err = np.max(np.abs(out["x"] - exact))
    report(f"foreign oscillator FMU, f = {force} N: {len(out['time'])} rows, max |x - exact| = {err:.2e} m")
    assert len(out["time"]) == 501 and out["time"][-1] == 5.0
    assert err < 1e-9


# --------------------------------------------------------------------------------------------
# bad scenario files
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("text,expected", [
    ('duration = 1.0\ndurration = 2.0\n[road]\nkind = "curb"\nheight = 0.05\n', "durration"),
    ('duration = -1.0\n[road]\nkind = "curb"\nheight = 0.05\n', "duration = -1"),
    ('duration = 1.0\n[road]\nkind = "speed-bump"\n', "speed-bump"),
    ('duration = 1.0\nstep = 0.0\n[road]\nkind = "curb"\nheight = 0.05\n', "step = 0"),
    ('duration = 1.0\n[road]\nkind = "iso8608"\nclass = "Z"\nspeed = 10.0\n', "road.class"),
    ('duration = 1.0\nalgorithm = "newton"\n[road]\nkind = "curb"\nheight = 0.05\n', "newton"),
    ('duration = 1.0\n[road]\nkind = "curb"\nheight = 0.05\n[parameters.plant]\nsprung_mas = 400.0\n',
     "sprung_mas"),
    ('duration = 1.0\n[road]\nkind = "curb"\nheight = 0.05\n[parameters.controller]\npreset = 7\n',
     "preset"),
])
def test_bad_scenario_files_are_named_and_explained(suspension, tmp_path, text, expected):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    res = run_master(suspension, ["run", str(path), "--out", str(tmp_path), "--no-plot"], REPO)
    assert res.returncode != 0
    assert str(path) in res.stderr and expected in res.stderr, res.stderr
    report(f"bad scenario ({expected}): {res.stderr.strip().splitlines()[0]}")


def test_fine_communication_step(suspension, tmp_path):
    """At 0.2 ms the plant once stopped with Discard: its integrator left a sliver of the
    communication step too short to take. The run must complete, and its measures be within
    0.5 % of the 1 ms run (the step study in docs/master.md)."""
    import json

    res = run_master(suspension, ["run", "paper-bump", "--step", "2e-4", "--out", str(tmp_path),
                                  "--no-plot"], REPO)
    assert res.returncode == 0, res.stderr
    fine = json.loads((tmp_path / "paper-bump" / "measures.json").read_text())
    res = run_master(suspension, ["run", "paper-bump", "--out", str(tmp_path / "coarse"),
                                  "--no-plot"], REPO)
    assert res.returncode == 0, res.stderr
    coarse = json.loads((tmp_path / "coarse" / "paper-bump" / "measures.json").read_text())
    for key in ("rms_body_acceleration", "wk_rms_body_acceleration", "rms_tyre_deflection"):
        rel = abs(coarse["active"][key] / fine["active"][key] - 1)
        assert rel < 5e-3, (key, rel)


def test_master_stops_cleanly_when_an_fmu_fails(suspension, oscillator_fmu, tmp_path):
    """An FMU that answers Discard mid-run: the master stops, names the time and the FMU's
    message, keeps the rows up to the fault, and exits non-zero."""
    out = tmp_path / "osc.csv"
    res = run_master(suspension, ["simulate", str(oscillator_fmu), "--stop", "5", "--step", "0.01",
                                  "--set", "fail_at=2.5", "--output", str(out)], REPO)
    assert res.returncode != 0
    assert "t = 2.5" in res.stderr and "Discard" in res.stderr and "injected fault" in res.stderr, res.stderr
    rows = read_csv(out)
    assert rows["time"][-1] == pytest.approx(2.5) and len(rows["time"]) == 251
    exact = oscillator_exact(rows["time"], 1.0, 0.4, 39.47841760435743, 1.0, 0.0)
    assert np.max(np.abs(rows["x"] - exact)) < 1e-9
    report(f"injected Discard: exit {res.returncode}, {len(rows['time'])} rows kept; "
           f"{res.stderr.strip().splitlines()[-1]}")


# --------------------------------------------------------------------------------------------
# simulate: start values and outputs of every type
# --------------------------------------------------------------------------------------------
def test_simulate_sets_and_records_every_type(suspension, tmp_path):
    """--set parses by the variable's declared type (an Enumeration by value or by item name, a
    Boolean as true/false) and calls the setter of that type; every output is recorded, the
    controller's Boolean saturation flags included (as 1 and 0)."""
    fmus = os.path.join(REPO, "target", "fmu")
    ctrl = os.path.join(fmus, "FuzzySmcController.fmu")
    plant = os.path.join(fmus, "QuarterCarPlant.fmu")
    (tmp_path / "x.csv").write_text("time,body.position\n0,0.001\n1,0.001\n")

    def simulate(fmu, out, *extra, inputs=None):
        args = ["simulate", fmu, "--stop", "0.5", "--step", "0.001", "--output", str(tmp_path / out)]
        if inputs:
            args += ["--input", str(tmp_path / inputs)]
        res = run_master(suspension, args + list(extra), tmp_path)
        assert res.returncode == 0, res.stderr
        return read_csv(tmp_path / out)

    by_name = simulate(ctrl, "by_name.csv", "--set", "preset=paper", inputs="x.csv")
    by_value = simulate(ctrl, "by_value.csv", "--set", "preset=2", inputs="x.csv")
    default = simulate(ctrl, "default.csv", inputs="x.csv")
    assert np.array_equal(by_name["valve.current"], by_value["valve.current"])
    assert not np.array_equal(by_name["valve.current"], default["valve.current"])
    for flag in ("saturation.pressure_command", "saturation.spool_command", "saturation.current"):
        assert set(np.unique(default[flag])) <= {0.0, 1.0}, flag

    # the plant's Boolean tyre_lift_off: over a 9 cm drop the linear tyre pulls (below -1)
    (tmp_path / "drop.csv").write_text("time,road.elevation\n0,0\n0.2,0\n0.205,-0.09\n0.5,-0.09\n")
    unilateral = simulate(plant, "unilateral.csv", "--set", "actuator_enabled=false", inputs="drop.csv")
    linear = simulate(plant, "linear.csv", "--set", "actuator_enabled=false",
                      "--set", "tyre_lift_off=false", inputs="drop.csv")
    assert unilateral["tyre.dynamic_load_ratio"].min() == -1.0
    assert linear["tyre.dynamic_load_ratio"].min() < -1.5

    for args, message in [
        (["--set", "rules.count=1.5"], "'rules.count' is an Integer; '1.5' is not one"),
        (["--set", "preset=sporty"], "'preset' is an Enumeration of tuned (1), paper (2), custom (3), comfort (4)"),
        (["--set", "custom.limit_current=maybe"], "is a Boolean (true, false, 1 or 0)"),
        (["--set", "valve.current=1"], "'valve.current' is Output"),
        (["--set", "nosuch=1"], "has no variable 'nosuch'"),
    ]:
        res = run_master(suspension, ["simulate", ctrl, "--stop", "0.01", "--output",
                                      str(tmp_path / "bad.csv")] + args, tmp_path)
        assert res.returncode == 1, (args, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], (args, res.stderr)
