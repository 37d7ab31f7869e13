"""The coupled system as one SSP 1.0 archive (target/fmu/ActiveSuspension.ssp, written by
`suspension package`): its SystemStructure.ssd checked against the SSP 1.0 schema by two
validators, read and simulated by fmpy.ssp, and run by the Rust master; the measures its
system outputs report checked against numpy and scipy recomputations from the recorded
signals."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
import reference_plant as rp  # noqa: E402
from test_closed_loop_reference import wk_rms  # noqa: E402
from test_master import read_csv, suspension  # noqa: E402,F401  (fixture)

REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
STEP = 1e-3
ROAD = "road_elevation"  # the system input; the plant's FMU input is road.elevation
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"}
PLAIN_IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
MEASURE_OUTPUTS = ("rms_body_acceleration", "peak_body_acceleration", "wk_rms_body_acceleration",
                   "peak_suspension_deflection", "working_space_used", "rms_tyre_deflection",
                   "peak_dynamic_tyre_load_ratio", "rms_dynamic_tyre_load_ratio",
                   "peak_actuator_force", "peak_valve_current", "final_estimate",
                   "body_position_min", "body_position_max")


def report(msg: str):
    print(f"\n[ssp] {msg}", flush=True)


@pytest.fixture(scope="session")
def ssp():
    path = os.environ.get("ACTIVE_SUSPENSION_SSP") or os.path.join(fs.FMU_DIR, "ActiveSuspension.ssp")
    if not os.path.isfile(path):
        msg = f"{path} is missing (cargo run --release -- package writes it)"
        if fs.fmu_required():
            pytest.fail(msg)
        pytest.skip(msg)
    return path


def ssd_text(ssp):
    with zipfile.ZipFile(ssp) as z:
        return z.read("SystemStructure.ssd")


@pytest.fixture(scope="session")
def master_runs(suspension, ssp, tmp_path_factory):  # noqa: F811
    """The master's runs of paper-bump: its own scenario (the FMUs in target/fmu) and the SSP,
    Gauss-Seidel and Jacobi."""
    out = tmp_path_factory.mktemp("runs")
    runs = {}
    for key, args in {
        "scenario": ["run", "paper-bump"],
        "ssp": ["run", ssp, "--with", "paper-bump"],
        "ssp-jacobi": ["run", ssp, "--with", "paper-bump", "--algorithm", "jacobi"],
    }.items():
        folder = out / key
        done = subprocess.run([suspension, *args, "--no-plot", "--out", str(folder)], cwd=REPO,
                              capture_output=True, text=True, timeout=600)
        assert done.returncode == 0, done.stdout + done.stderr
        name = "paper-bump" if key == "scenario" else "ActiveSuspension"
        runs[key] = read_csv(folder / name / "active.csv")
        if key == "ssp":
            runs["ssp-stdout"] = done.stdout
    return runs


# --------------------------------------------------------------------------------------------
# the archive
# --------------------------------------------------------------------------------------------
def ssp_1_0_schema():
    import xmlschema
    import fmpy.ssp.ssd as ssd_module

    schema_dir = os.path.join(os.path.dirname(ssd_module.__file__), "schema")
    return xmlschema.XMLSchema(os.path.join(schema_dir, "SystemStructureDescription.xsd"))


def oms_fixed_step_master(root):
    """OMSimulator's FixedStepMaster element in the system's vendor annotation, or None."""
    return root.find("ssd:System/ssd:Annotations/ssc:Annotation[@type='org.openmodelica']"
                     "/oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS)


def test_ssd_is_valid_against_the_ssp_1_0_schema(ssp):
    """xmlschema (pure Python) and lxml (fmpy's read_ssd) both validate against the SSP 1.0
    XSDs shipped with fmpy, with OMSimulator's vendor annotation in the file."""
    from lxml import etree
    from fmpy.ssp.ssd import read_ssd

    assert oms_fixed_step_master(etree.fromstring(ssd_text(ssp))) is not None, \
        "the validated file has the oms annotation"
    schema = ssp_1_0_schema()
    errors = list(schema.iter_errors(ssd_text(ssp).decode("utf-8")))
    assert not errors, "\n".join(str(e) for e in errors[:5])
    read_ssd(ssp, validate=True)
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
    assert {"SystemStructure.ssd", "resources/QuarterCarPlant.fmu",
            "resources/FuzzySmcController.fmu", "resources/SuspensionMeasures.fmu"} <= names


def test_a_broken_ssd_fails_the_schema(ssp, tmp_path):
    """The validation is not vacuous: a connector of an unknown kind is refused, and so is the
    annotation moved to the front of ssd:System (SSP 1.0 orders its children: Connectors,
    ..., Elements, Connections, ..., Annotations last)."""
    from lxml import etree

    schema = ssp_1_0_schema()
    text = ssd_text(ssp).decode("utf-8")
    broken = text.replace('kind="input"', 'kind="sideways"', 1)
    assert list(schema.iter_errors(broken))

    root = etree.fromstring(ssd_text(ssp))
    system = root.find("ssd:System", NS)
    annotations = system.find("ssd:Annotations", NS)
    system.remove(annotations)
    system.insert(0, annotations)
    assert list(schema.iter_errors(etree.tostring(root).decode("utf-8")))


def test_ssd_meets_what_omsimulator_needs(ssp):
    """OMSimulator is not installed here; this checks the two things its import needs.
    1. It takes the system's type from the system's vendor annotation alone: an
       ssc:Annotation of type org.openmodelica holding oms:FixedStepMaster, in the oms
       namespace declared on the root, with the master's step (the 1 ms of paper-bump).
    2. It reads a system connector name that is not a plain identifier as element.variable:
       every system connector is [A-Za-z][A-Za-z0-9_]*, and every connection end without an
       element names one of them."""
    from lxml import etree

    root = etree.fromstring(ssd_text(ssp))
    assert root.nsmap.get("oms") == NS["oms"]
    system = root.find("ssd:System", NS)
    assert etree.QName(system[-1]).localname == "Annotations", "ssd:Annotations comes last"
    master = oms_fixed_step_master(root)
    assert master is not None
    assert master.get("description") == "oms-ma"
    assert float(master.get("stepSize")) == STEP
    assert float(master.get("absoluteTolerance")) == 1e-6
    assert float(master.get("relativeTolerance")) == 1e-6

    names = [c.get("name") for c in system.findall("ssd:Connectors/ssd:Connector", NS)]
    assert len(names) == 15
    bad = [n for n in names if not PLAIN_IDENTIFIER.match(n)]
    assert not bad, bad
    assert ROAD in names
    for con in system.findall("ssd:Connections/ssd:Connection", NS):
        for element, connector in (("startElement", "startConnector"),
                                   ("endElement", "endConnector")):
            if not con.get(element):
                assert con.get(connector) in names, con.attrib
    # the FMU keeps its variable name: the system input feeds the plant's road.elevation
    road = [c.attrib for c in system.findall("ssd:Connections/ssd:Connection", NS)
            if c.get("endConnector") == "road.elevation"]
    assert road == [{"startConnector": ROAD, "endElement": "plant",
                     "endConnector": "road.elevation"}]
    report(f"oms:FixedStepMaster stepSize {master.get('stepSize')}; "
           f"{len(names)} system connectors, all plain identifiers")


def test_read_ssd_structure(ssp, tmp_path):
    """Components, the road as the only system input, the measures as the system outputs, and
    every connection joining an output to an input that exist in the FMUs' descriptions."""
    from fmpy import read_model_description
    from fmpy.ssp.ssd import read_ssd

    s = read_ssd(ssp)
    system = s.system
    assert s.version == "1.0"
    components = {c.name: c for c in system.elements}
    assert set(components) == {"plant", "controller", "measures"}
    inputs = [c.name for c in system.connectors if c.kind == "input"]
    outputs = [c.name for c in system.connectors if c.kind == "output"]
    assert inputs == [ROAD]

    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp_path)
    variables = {}
    for name, c in components.items():
        md = read_model_description(str(tmp_path / c.source))
        variables[name] = {v.name: v for v in md.modelVariables}
    measures_outputs = [n for n, v in variables["measures"].items() if v.causality == "output"]
    assert outputs == measures_outputs
    assert set(MEASURE_OUTPUTS) <= set(outputs)

    fed = set()
    for con in system.connections:
        if con.startElement is not None:
            assert variables[con.startElement][con.startConnector].causality == "output"
        else:
            assert con.startConnector in inputs
        if con.endElement is not None:
            v = variables[con.endElement][con.endConnector]
            assert v.causality == "input"
            assert (con.endElement, con.endConnector) not in fed, "an input fed twice"
            fed.add((con.endElement, con.endConnector))
        else:
            assert con.endConnector in outputs
    every_input = {(c, n) for c, vs in variables.items() for n, v in vs.items()
                   if v.causality == "input"}
    assert fed == every_input, f"unconnected: {every_input - fed}"
    report(f"{len(system.connections)} connections, {len(outputs)} system outputs")


# --------------------------------------------------------------------------------------------
# the master runs the archive
# --------------------------------------------------------------------------------------------
def test_master_runs_the_ssp_as_its_own_scenario(master_runs):
    """The same FMUs and connections from the .ssp as from the scenario: identical bits."""
    own, from_ssp = master_runs["scenario"], master_runs["ssp"]
    shared = [c for c in own if c != "time" and c in from_ssp]
    assert len(shared) >= 12, shared
    assert np.array_equal(own["time"], from_ssp["time"])
    for c in shared:
        assert np.array_equal(own[c], from_ssp[c]), c
    report(f"{len(shared)} columns over {len(own['time'])} rows: identical bits")


def test_system_outputs_are_the_spec_measures(master_runs):
    """The system outputs at the end (the measures FMU, Gauss-Seidel so its inputs at t_N are
    set before it is read) against numpy over the recorded signals at t_1 .. t_N, and the Wk
    RMS against scipy's zero-order-hold discretisation of the ISO 2631-1 filter."""
    from scipy import signal

    r = master_runs["ssp"]
    tail = slice(1, None)
    acc = r["plant:body.acceleration"][tail]
    tyre = r["plant:tyre.deflection"][tail]
    static = (443 + 40) * 9.80665
    load = 124660 * np.abs(tyre) / static
    expect = {
        "rms_body_acceleration": math.sqrt(np.mean(acc**2)),
        "peak_body_acceleration": np.max(np.abs(acc)),
        "peak_suspension_deflection": np.max(np.abs(r["plant:suspension.deflection"][tail])),
        "working_space_used": np.max(np.abs(r["plant:suspension.deflection"][tail])) / 0.08,
        "rms_tyre_deflection": math.sqrt(np.mean(tyre**2)),
        "peak_dynamic_tyre_load_ratio": np.max(load),
        "rms_dynamic_tyre_load_ratio": math.sqrt(np.mean(load**2)),
        "peak_actuator_force": np.max(np.abs(r["plant:actuator.force"][tail])),
        "peak_valve_current": np.max(np.abs(r["controller:valve.current"][tail])),
        "final_estimate": r["controller:adaptation.estimate"][-1],
        "body_position_min": np.min(r["plant:body.position"][tail]),
        "body_position_max": np.max(r["plant:body.position"][tail]),
    }
    for name, value in expect.items():
        got = r[name][-1]
        assert abs(got - value) <= 1e-12 * max(abs(value), 1e-12), (name, got, value)

    # Wk: the analog filter (the same four factors, multiplied out), discretised with the
    # input held over each step, run over every sample from t_0; weighted samples t_1 .. t_N
    w = lambda hz: 2 * math.pi * hz  # noqa: E731
    q = 1 / math.sqrt(2)
    num, den = np.array([1.0]), np.array([1.0])
    for b, a in [([1, 0, 0], [1, w(0.4) / q, w(0.4) ** 2]),
                 ([w(100) ** 2], [1, w(100) / q, w(100) ** 2]),
                 ([w(12.5) ** 2 / w(12.5), w(12.5) ** 2], [1, w(12.5) / 0.63, w(12.5) ** 2]),
                 ([1, w(2.37) / 0.91, w(2.37) ** 2], [1, w(3.35) / 0.91, w(3.35) ** 2])]:
        num, den = np.polymul(num, b), np.polymul(den, a)
    system = signal.StateSpace(*signal.tf2ss(num, den))
    ad, bd, cd, dd, _ = signal.cont2discrete((system.A, system.B, system.C, system.D), STEP,
                                             method="zoh")
    x = np.zeros(ad.shape[0])
    weighted = []
    for a in r["plant:body.acceleration"]:
        weighted.append(float(cd[0] @ x))  # Wk has no direct term (dd = 0)
        x = ad @ x + bd[:, 0] * a
    assert np.all(dd == 0)
    weighted = np.array(weighted[1:])
    wk_scipy = math.sqrt(np.mean(weighted**2))
    wk_fmu = r["wk_rms_body_acceleration"][-1]
    assert abs(wk_fmu - wk_scipy) <= 1e-8 * wk_scipy, (wk_fmu, wk_scipy)

    # the master's own Wk RMS weights the sampled record in the frequency domain; the two
    # definitions differ (held input against band-limited samples) by little at 1 kHz
    wk_fft = wk_rms(acc, STEP)
    assert abs(wk_fmu - wk_fft) <= 0.01 * wk_fft, (wk_fmu, wk_fft)
    report(f"Wk RMS: FMU {wk_fmu:.6f}, scipy ZOH {wk_scipy:.6f}, "
           f"frequency domain {wk_fft:.6f} ({(wk_fmu / wk_fft - 1) * 100:+.3f} %)")
    assert "system outputs at t = 10 s" in master_runs["ssp-stdout"]


# --------------------------------------------------------------------------------------------
# fmpy simulates the archive
# --------------------------------------------------------------------------------------------
def test_fmpy_simulate_ssp_agrees_with_the_master(ssp, master_runs):
    """fmpy.ssp.simulate_ssp is a Jacobi loop: every component steps with the values its
    inputs received after the previous step, and a row stamped t holds the values after the
    step from t. A system input reaches the component one step late, so the road is handed
    over one step early; then fmpy's run is the master's Jacobi run, row k against row k + 1."""
    from fmpy.ssp.simulation import simulate_ssp

    def road(t):
        k = round(t / STEP)
        return float(rp.paper_bump((k + 1) * STEP))

    # fmpy ignores an input whose name is no system connector: make sure this one is
    from fmpy.ssp.ssd import read_ssd
    assert ROAD in [c.name for c in read_ssd(ssp).system.connectors if c.kind == "input"]
    result = simulate_ssp(ssp, stop_time=10.0, step_size=STEP, input={ROAD: road})
    master = master_runs["ssp-jacobi"]
    n = min(len(result), len(master["time"]) - 1)
    assert n >= 9999
    worst = {}
    for column in ("body.position", "wheel.position", "body.velocity", "actuator.pressure",
                   "valve.position", "body.acceleration"):
        ours = master[f"plant:{column}"][1:n + 1]
        theirs = result[f"plant.{column}"][:n]
        scale = max(np.max(np.abs(ours)), 1e-12)
        worst[column] = np.max(np.abs(ours - theirs)) / scale
        assert worst[column] <= 1e-9, (column, worst[column])
    # the controller's current feeds through from its inputs and its internal state, so fmpy
    # records it right after the step (the value the plant gets next, with the old inputs),
    # the master after the new inputs are set; the plant columns above show the same current
    # was applied. Its state output, the adaptive estimate, compares row for row.
    estimate = np.max(np.abs(master["controller:adaptation.estimate"][1:n + 1]
                             - result["controller.adaptation.estimate"][:n]))
    assert estimate <= 1e-9, estimate

    # fmpy reads the measures right after the step, before the next inputs are set, so its
    # last sample stands in for the next one; over 10 000 samples that moves a measure by
    # less than 1e-3
    for name in MEASURE_OUTPUTS:
        ours, theirs = master[name][n], result[name][n - 1]
        assert abs(ours - theirs) <= 1e-3 * max(abs(ours), 1e-9), (name, ours, theirs)
    report("fmpy simulate_ssp vs master (Jacobi), worst relative: "
           + ", ".join(f"{k} {v:.1e}" for k, v in worst.items())
           + f"; RMS acc fmpy {result['rms_body_acceleration'][n - 1]:.6f} "
           f"master {master['rms_body_acceleration'][n]:.6f}")


# --------------------------------------------------------------------------------------------
# the measures FMU alone
# --------------------------------------------------------------------------------------------
def test_measures_fmu_validates_and_measures_a_sine(tmp_path):
    """fmpy's validator finds no problem; driven with a 5 Hz unit sine of acceleration for 20 s
    (and known constant signals elsewhere), the RMS is 1/sqrt 2, the Wk RMS is |Wk(5 Hz)|/sqrt 2
    (ISO 2631-1's weighting of a sinusoid), the peaks and ratios are the inputs' own; after
    fmi2Reset it starts again from no samples."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave
    from fmpy.validation import validate_fmu
    from test_closed_loop_reference import wk_magnitude

    path = fs.existing_fmu("SuspensionMeasures", "SUSPENSION_MEASURES_FMU")
    assert validate_fmu(path) == []
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path, str(tmp_path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="measures")
    fmu.instantiate()
    try:
        for attempt in range(2):
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            assert fmu.getInteger([vr["samples"]]) == [0]
            f, n = 5.0, 20000
            inputs = ["body.acceleration", "tyre.deflection", "suspension.deflection",
                      "valve.current", "actuator.force", "body.position",
                      "tyre.dynamic_load_ratio", "suspension.travel_ratio"]
            load = 124660 * 0.004 / ((443 + 40) * 9.80665)
            for k in range(n + 1):
                t = k * STEP
                fmu.setReal([vr[i] for i in inputs],
                            [math.sin(2 * math.pi * f * t), -0.004, 0.01 * math.cos(t), 7.0,
                             -1500.0, 0.02 * math.sin(t), load, 0.125 * math.cos(t)])
                if k < n:
                    fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            out = dict(zip(MEASURE_OUTPUTS, fmu.getReal([vr[m] for m in MEASURE_OUTPUTS])))
            assert fmu.getInteger([vr["samples"]]) == [n]
            assert abs(out["rms_body_acceleration"] - 1 / math.sqrt(2)) < 1e-4
            assert abs(out["peak_body_acceleration"] - 1) < 1e-6
            wk_expected = float(wk_magnitude(np.array([f]))[0]) / math.sqrt(2)
            # the 0.4 Hz high pass settles within the first seconds of 20
            assert abs(out["wk_rms_body_acceleration"] / wk_expected - 1) < 2e-3, \
                (out["wk_rms_body_acceleration"], wk_expected)
            assert abs(out["peak_dynamic_tyre_load_ratio"] - load) < 1e-12
            assert abs(out["rms_dynamic_tyre_load_ratio"] - load) < 1e-12
            assert abs(out["rms_tyre_deflection"] - 0.004) < 1e-15
            assert abs(out["peak_suspension_deflection"] - 0.01) < 1e-9
            assert abs(out["working_space_used"] - 0.01 / 0.08) < 1e-8
            assert out["peak_valve_current"] == 7.0 and out["peak_actuator_force"] == 1500.0
            assert abs(out["body_position_max"] - 0.02) < 1e-8
            assert abs(out["body_position_min"] + 0.02) < 1e-8
            fmu.reset()
        report(f"sine 5 Hz: Wk RMS {out['wk_rms_body_acceleration']:.6f}, "
               f"|Wk(5 Hz)|/sqrt2 {wk_expected:.6f}")
    finally:
        fmu.freeInstance()  # after the last fmi2Reset the instance is just instantiated


# --------------------------------------------------------------------------------------------
# the generic SSP path: a one-FMU system of a foreign FMU
# --------------------------------------------------------------------------------------------
from test_master import oscillator_exact, oscillator_fmu, run_master  # noqa: E402,F401

FOREIGN_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="Oscillator">
  <ssd:System name="Oscillator">
    <ssd:Connectors>{system_input}
      <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
      <ssd:Connector name="v" kind="output"><ssc:Real/></ssd:Connector>
    </ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="osc" type="application/x-fmu-sharedlibrary" source="resources/Oscillator.fmu">
        <ssd:Connectors>
          <ssd:Connector name="f" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="v" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="c"><ssv:Real value="0.4"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{input_connection}
      <ssd:Connection startElement="osc" startConnector="x" endConnector="x"/>
      <ssd:Connection startElement="osc" startConnector="v" endConnector="v"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


@pytest.mark.parametrize("force", [None, 15.0])
def test_a_one_fmu_ssp_of_a_foreign_fmu_runs_through_the_generic_path(suspension, oscillator_fmu,
                                                                      tmp_path, force):
    """The C oscillator (not ours, no plant) as the only component of an SSP: the master runs
    it through the same SSP reader and engine as our system, records its outputs and the
    system outputs, and reports no suspension measures. x(t) against the exact solution of
    m x'' + c x' + k x = f from x0 = 1, c from the SSD's parameter binding. Without a system
    input the force stays at its start 0; with one, `--input-file` drives it (a constant 15 N
    from a CSV)."""
    ssd = FOREIGN_SSD.format(
        system_input="" if force is None else
        '\n      <ssd:Connector name="f" kind="input"><ssc:Real/></ssd:Connector>',
        input_connection="" if force is None else
        '\n      <ssd:Connection startConnector="f" endElement="osc" endConnector="f"/>')
    ssp = tmp_path / "Oscillator.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(oscillator_fmu, "resources/Oscillator.fmu")
    args = ["run", str(ssp), "--out", str(tmp_path / "out")]
    if force is not None:
        (tmp_path / "force.csv").write_text(f"time,f\n0,{force}\n10,{force}\n")
        args += ["--input-file", str(tmp_path / "force.csv")]
    res = run_master(suspension, args, tmp_path)
    assert res.returncode == 0, res.stderr
    assert "no component 'plant'" in res.stdout, res.stdout
    out = read_csv(tmp_path / "out" / "Oscillator" / "active.csv")
    assert not (tmp_path / "out" / "Oscillator" / "passive.csv").exists()
    exact = oscillator_exact(out["time"], 1.0, 0.4, 39.47841760435743, 1.0, force or 0.0)
    for column in ("osc:x", "x"):
        err = float(np.max(np.abs(out[column] - exact)))
        assert err < 1e-9, (column, err)
    assert np.array_equal(out["osc:v"], out["v"])
    # the paper-bump scenario the run takes its duration and step from: 10 s at 1 ms
    assert len(out["time"]) == 10001 and out["time"][-1] == 10.0
    if force is not None:
        assert np.all(out["f"] == force)
    report(f"foreign one-FMU SSP, f = {force}: {len(out['time'])} rows, max |x - exact| = {err:.2e} m")


def test_an_input_file_must_name_system_inputs(suspension, oscillator_fmu, tmp_path):
    ssp = tmp_path / "Oscillator.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", FOREIGN_SSD.format(system_input="", input_connection=""))
        z.write(oscillator_fmu, "resources/Oscillator.fmu")
    (tmp_path / "wind.csv").write_text("time,wind\n0,1\n")
    res = run_master(suspension, ["run", str(ssp), "--out", str(tmp_path / "out"),
                                  "--input-file", str(tmp_path / "wind.csv")], tmp_path)
    assert res.returncode == 1
    assert res.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'wind.csv'}: column 'wind' is not a system input (the system has [])"]
    assert not (tmp_path / "out").exists()
