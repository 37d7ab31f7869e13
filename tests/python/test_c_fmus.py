"""Third-party-style C FMUs (tests/c-fmus, built by c_fmus.py against the FMI 2.0 headers that
ship with fmpy) run by fmpy and by the master, each against an answer computed here by hand:

- AllTypes: a parameter, an input and an output of every FMI 2.0 type and a step counter;
- Terminator: asks to terminate at stop_at (fmi2Discard, then fmi2Terminated = true);
- Integrator and Feedthrough: a coupled pair on which the sampled, Jacobi and Gauss-Seidel
  schemes give different, hand-computable recurrences.

fmpy side: fmpy.simulate_fmu (AllTypes, Terminator) and loops written here with FMU2Slave (the
three schemes), plus the FMUs' argument and calling-sequence checks. Master side: the same runs
through `suspension simulate`, compared with fmpy and with the hand answers."""

from __future__ import annotations

import csv
import math
import os
import sys
import zipfile
from ctypes import byref, c_char_p, c_double, c_int, c_uint, c_void_p

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import c_fmus as cf  # noqa: E402
import initial_dependencies as idp  # noqa: E402
from c_fmus import (all_types_fmu, c_fmus, feedthrough_fmu, integrator_fmu,  # noqa: E402,F401
                    terminator_fmu)  # (fixtures)
from test_master import run_master, suspension  # noqa: E402,F401  (fixture)

REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
OK, WARNING, DISCARD, ERROR = 0, 1, 2, 3
TOL = 1e-12


def report(msg: str):
    print(f"\n[c-fmus] {msg}", flush=True)


# --------------------------------------------------------------------------------------------
# every FMU
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", cf.NAMES)
def test_c_fmu_passes_fmpy_validation(c_fmus, name):  # noqa: F811
    from fmpy.validation import validate_fmu

    assert validate_fmu(c_fmus[name]) == []


# the declared dependencies of each FMU's initial unknowns against what moves when each known
# is perturbed alone in initialisation mode (initial_dependencies.py), at these points
INITIAL_CONFIGURATIONS = {
    "AllTypes": [{}, {"real_in": 0.5, "int_in": 4, "bool_in": True, "enum_in": 2,
                      "int_param": -3, "bool_param": True, "enum_param": 3}],
    "Terminator": [{}, {"rate": 3.0, "stop_at": 0.2}],
    "Integrator": [{}, {"x0": -2.0, "gain": -1.0, "u": 0.7}],
    "Feedthrough": [{}, {"u": 0.3, "d": -1.5, "z0": 0.25}],
}
# declared but not reachable by the probes: at initialisation the time is the start time 0,
# so real_param * time does not move; initial_dependencies.py does not perturb Strings
UNSEEN = {"AllTypes": {"real_out": {"real_param"}, "string_out": {"string_param", "string_in"}}}


@pytest.mark.parametrize("name", cf.NAMES)
def test_initial_unknowns_declare_what_moves(c_fmus, name):  # noqa: F811
    env = cf.extracted(c_fmus[name])
    declared = idp.declared(env["md"])
    observed = idp.union(idp.observe(env, c) for c in INITIAL_CONFIGURATIONS[name])
    cf.callbacks()  # fmu_support's sessions left fmpy's logger proxy on a freed logger
    for unknown, deps in declared.items():
        assert observed[unknown] <= deps, (unknown, observed[unknown], deps)
        assert deps - observed[unknown] == UNSEEN.get(name, {}).get(unknown, set()), \
            (unknown, deps - observed[unknown])


# --------------------------------------------------------------------------------------------
# argument and calling-sequence checks (all four FMUs)
# --------------------------------------------------------------------------------------------
OUTPUT = {"AllTypes": "real_out", "Terminator": "x", "Integrator": "y", "Feedthrough": "y"}
PARAMETER = {"AllTypes": "real_param", "Terminator": "rate", "Integrator": "x0",
             "Feedthrough": "d"}
fmi2LastSuccessfulTime, fmi2Terminated, fmi2DoStepStatus = 2, 3, 0


def vrs(*refs):
    return (c_uint * len(refs))(*refs)


def reals(*values):
    return (c_double * len(values))(*values)


class Checker:
    """Raw calls on one Slave that must answer fmi2Error with a message naming the fault."""

    def __init__(self, slave):
        self.s = slave
        self.c = slave.fmu.component
        self.refused = 0

    def error(self, function, *args, text):
        before = len(self.s.messages)
        status = self.s.raw(function, *args)
        new = self.s.messages[before:]
        assert status == ERROR, (function, status, new)
        assert any(st == ERROR and cat == "logStatusError" and text in m for st, cat, m in new), \
            (function, text, new)
        self.refused += 1

    def ok(self, function, *args):
        status = self.s.raw(function, *args)
        assert status == OK, (function, status, self.s.messages[-3:])


@pytest.mark.parametrize("name", cf.NAMES)
def test_bad_arguments_and_calling_sequence_are_refused(c_fmus, name):  # noqa: F811
    """Out of sequence calls, null pointers, unknown value references, outputs and fixed
    parameters set, bad step sizes and communication points: fmi2Error and a message under
    logStatusError, and the instance steps on normally afterwards; a null instance gives
    fmi2Error without a crash."""
    with cf.Slave(c_fmus[name], logging_on=True) as s:
        k = Checker(s)
        c = k.c
        y, p = s.vr(OUTPUT[name]), s.vr(PARAMETER[name])
        out = reals(0.0)
        # instantiated
        k.error("fmi2GetReal", c, vrs(y), 1, out, text="not allowed in state 'instantiated'")
        k.error("fmi2DoStep", c, 0.0, 0.1, 1, text="fmi2DoStep: not allowed in state 'instantiated'")
        k.error("fmi2ExitInitializationMode", c, text="not allowed in state 'instantiated'")
        k.error("fmi2Terminate", c, text="not allowed in state 'instantiated'")
        k.error("fmi2EnterInitializationMode", c, text="fmi2SetupExperiment was not called")
        k.error("fmi2SetupExperiment", c, 0, 0.0, 1.0, 1, 0.5, text="before startTime")
        k.error("fmi2SetupExperiment", c, 0, 0.0, math.nan, 0, 0.0, text="is not finite")
        k.ok("fmi2SetupExperiment", c, 0, 0.0, 0.0, 1, 1.0)
        k.ok("fmi2EnterInitializationMode", c)
        # initialisation mode
        k.error("fmi2SetupExperiment", c, 0, 0.0, 0.0, 1, 1.0,
                text="not allowed in state 'initialization mode'")
        k.error("fmi2EnterInitializationMode", c, text="not allowed in state 'initialization mode'")
        k.error("fmi2GetReal", c, vrs(999), 1, out, text="value reference 999 is not a Real variable")
        k.error("fmi2GetReal", c, None, 1, out, text="null array with nvr = 1")
        k.error("fmi2GetReal", c, vrs(y), 1, None, text="null array with nvr = 1")
        k.error("fmi2SetReal", c, vrs(y), 1, reals(1.0), text="is an output and cannot be set")
        k.error("fmi2SetReal", c, vrs(p), 1, reals(math.nan), text="value nan for value reference")
        k.error("fmi2GetInteger", c, vrs(998), 1, (c_int * 1)(), text="value reference 998 is not a")
        k.error("fmi2GetString", c, vrs(997), 1, (c_char_p * 1)(), text="value reference 997 is not a")
        k.error("fmi2SetDebugLogging", c, 1, 1, (c_char_p * 1)(b"logNothing"),
                text="unknown log category 'logNothing'")
        k.error("fmi2SetDebugLogging", c, 1, 2, None, text="null categories")
        k.ok("fmi2SetDebugLogging", c, 1, 0, None)
        k.ok("fmi2SetDebugLogging", c, 1, 1, (c_char_p * 1)(b"logStatusError"))
        k.ok("fmi2GetReal", c, None, 0, None)  # nothing asked, nothing to check
        k.error("fmi2DoStep", c, 0.0, 0.1, 1, text="not allowed in state 'initialization mode'")
        k.error("fmi2GetBooleanStatus", c, fmi2Terminated, byref(c_int()),
                text="not allowed in state 'initialization mode'")
        k.ok("fmi2ExitInitializationMode", c)
        # step complete
        k.error("fmi2ExitInitializationMode", c, text="not allowed in state 'step complete'")
        k.error("fmi2SetReal", c, vrs(p), 1, reals(2.0),
                text="is a fixed parameter and cannot be set in state 'step complete'")
        for h in (0.0, -0.1, math.inf, math.nan):
            k.error("fmi2DoStep", c, 0.0, h, 1, text="is not positive and finite")
        k.error("fmi2DoStep", c, 0.05, 0.1, 1, text="is not the FMU's time")
        k.error("fmi2DoStep", c, math.nan, 0.1, 1, text="is not the FMU's time")
        k.error("fmi2DoStep", c, 0.0, 1.5, 1, text="goes past the stop time")
        k.error("fmi2GetRealStatus", c, fmi2LastSuccessfulTime, None, text="null value pointer")
        k.error("fmi2GetFMUstate", c, byref(c_void_p()), text="not supported by this FMU")
        k.error("fmi2GetDirectionalDerivative", c, vrs(0), 1, vrs(y), 1, reals(1.0), out,
                text="not supported by this FMU")
        k.error("fmi2SetRealInputDerivatives", c, vrs(0), 1, (c_int * 1)(1), reals(1.0),
                text="not supported by this FMU")
        k.error("fmi2CancelStep", c, text="no asynchronous step is in progress")
        status = c_int(-1)
        assert s.raw("fmi2GetStatus", c, fmi2DoStepStatus, byref(status)) == DISCARD
        # a null instance: refused, nothing to log to, no crash
        for function, args in [("fmi2DoStep", (0.0, 0.1, 1)), ("fmi2GetReal", (vrs(y), 1, out)),
                               ("fmi2SetReal", (vrs(p), 1, reals(1.0))), ("fmi2Terminate", ()),
                               ("fmi2Reset", ()), ("fmi2EnterInitializationMode", ()),
                               ("fmi2SetupExperiment", (0, 0.0, 0.0, 0, 0.0)),
                               ("fmi2SetDebugLogging", (1, 0, None)),
                               ("fmi2GetRealStatus", (fmi2LastSuccessfulTime, byref(c_double())))]:
            assert s.raw(function, None, *args) == ERROR, function
        s.fmu._functions["fmi2FreeInstance"](None)
        # after all of that the instance steps on
        k.ok("fmi2DoStep", c, 0.0, 0.1, 1)
        last, terminated = c_double(), c_int(7)
        k.ok("fmi2GetRealStatus", c, fmi2LastSuccessfulTime, byref(last))
        k.ok("fmi2GetBooleanStatus", c, fmi2Terminated, byref(terminated))
        assert abs(last.value - 0.1) < TOL and terminated.value == 0
        k.ok("fmi2Terminate", c)
        # terminated
        k.error("fmi2DoStep", c, 0.1, 0.1, 1, text="not allowed in state 'terminated'")
        k.error("fmi2SetReal", c, vrs(p), 1, reals(1.0), text="not allowed in state 'terminated'")
        k.error("fmi2Terminate", c, text="not allowed in state 'terminated'")
        k.ok("fmi2GetReal", c, vrs(y), 1, out)
        # reset: a fresh instance again
        k.ok("fmi2Reset", c)
        k.error("fmi2GetReal", c, vrs(y), 1, out, text="not allowed in state 'instantiated'")
        s.initialize(stop=1.0)
        assert s.raw("fmi2DoStep", c, 0.0, 0.1, 1) == OK
        assert not [m for m in s.messages if m[0] not in (ERROR, DISCARD)], s.messages
        report(f"{name}: {k.refused} calls refused with a message, 9 null-instance calls refused")


@pytest.mark.parametrize("name", cf.NAMES)
def test_instantiate_refuses_bad_arguments(c_fmus, name):  # noqa: F811
    env = cf.extracted(c_fmus[name])
    with cf.Slave(c_fmus[name]) as s:
        instantiate = s.fmu._functions["fmi2Instantiate"]
        guid = env["md"].guid.encode()
        uri = b"file:///nowhere"
        for args, text in [
            ((b"bad", 1, b"{00000000-0000-0000-0000-000000000000}", uri), "is not this FMU's"),
            ((b"bad", 1, None, uri), "GUID '(null)'"),
            ((b"bad", 0, guid, uri), "only fmi2CoSimulation is supported"),
            ((b"", 1, guid, uri), "empty or null instanceName"),
            ((None, 1, guid, uri), "empty or null instanceName"),
        ]:
            before = len(cf.LOG)
            assert instantiate(*args, byref(cf.callbacks()), 0, 0) is None, args
            assert any(st == ERROR and text in m for _, st, _, m in cf.LOG[before:]), \
                (text, cf.LOG[before:])
        assert instantiate(b"bad", 1, guid, uri, None, 0, 0) is None
        # and a good one beside the Slave's, freed again
        other = instantiate(b"second", 1, guid, uri, byref(cf.callbacks()), 0, 0)
        assert other is not None
        s.fmu._functions["fmi2FreeInstance"](other)


def test_all_types_refuses_bad_values_of_every_type(all_types_fmu):  # noqa: F811
    """Per type: a value of another type's reference, an Enumeration outside its items, a
    Boolean other than 0/1, a null String, outputs set; a refused call changes nothing."""
    with cf.Slave(all_types_fmu) as s:
        k = Checker(s)
        c = k.c
        v = s.vr
        s.fmu.setupExperiment(startTime=0.0, stopTime=1.0)
        s.fmu.enterInitializationMode()
        k.error("fmi2GetInteger", c, vrs(v("real_param")), 1, (c_int * 1)(),
                text="is not an Integer or Enumeration variable")
        k.error("fmi2GetBoolean", c, vrs(v("int_out")), 1, (c_int * 1)(), text="is not a Boolean variable")
        k.error("fmi2GetString", c, vrs(v("bool_in")), 1, (c_char_p * 1)(), text="is not a String variable")
        k.error("fmi2GetReal", c, vrs(v("string_out")), 1, reals(0), text="is not a Real variable")
        for name, bad in (("enum_param", 4), ("enum_in", 0), ("enum_in", -1)):
            k.error("fmi2SetInteger", c, vrs(v(name)), 1, (c_int * 1)(bad),
                    text=f"{bad} is not an item of Colour")
        for bad in (2, -1, 255):
            k.error("fmi2SetBoolean", c, vrs(v("bool_in")), 1, (c_int * 1)(bad),
                    text="is neither fmi2True (1) nor fmi2False (0)")
        k.error("fmi2SetString", c, vrs(v("string_in")), 1, (c_char_p * 1)(None), text="null string")
        for setter, name, arr in (("fmi2SetInteger", "counter", (c_int * 1)(1)),
                                  ("fmi2SetInteger", "enum_out", (c_int * 1)(1)),
                                  ("fmi2SetBoolean", "bool_out", (c_int * 1)(1)),
                                  ("fmi2SetString", "string_out", (c_char_p * 1)(b"x"))):
            k.error(setter, c, vrs(v(name)), 1, arr, text="is an output and cannot be set")
        # all or nothing: a good value beside a bad one is not applied
        k.error("fmi2SetInteger", c, vrs(v("int_in"), 999), 2, (c_int * 2)(5, 1),
                text="value reference 999 is not an Integer")
        k.error("fmi2SetString", c, vrs(v("string_param"), v("string_out")), 2,
                (c_char_p * 2)(b"changed", b"x"), text="is an output")
        k.error("fmi2SetReal", c, vrs(v("real_in"), v("real_param")), 2, reals(1.0, math.inf),
                text="is not finite")
        assert s.get("int_in") == 0 and s.get("string_param") == "abc" and s.get("real_in") == 0.0
        s.fmu.exitInitializationMode()
        for name, value in (("bool_param", True), ("int_param", 1), ("string_param", "x"),
                            ("enum_param", 2)):
            before = len(s.messages)
            with pytest.raises(Exception):
                s.set({name: value})
            assert "is a fixed parameter and cannot be set in state 'step complete'" in \
                s.messages[before][2]
        # inputs of every type can be set between steps
        s.set({"int_in": 5, "bool_in": True, "string_in": "between", "enum_in": 3, "real_in": 1.0})
        assert s.get("string_out") == "abcbetween/0" and s.get("int_out") == 8
        report(f"AllTypes: {k.refused} typed calls refused with a message")


# --------------------------------------------------------------------------------------------
# AllTypes
# --------------------------------------------------------------------------------------------
START = {"real_param": 1.5, "int_param": 7, "bool_param": True, "string_param": "a,b",
         "enum_param": 2, "real_in": 0.25, "int_in": -2, "bool_in": True, "string_in": "xy",
         "enum_in": 3}
# start values for the master's command line (enum_param by item name); negative numbers are
# in a test of their own (test_master_start_values_take_negative_numbers)
MASTER_START = {**START, "int_in": 4}
START_ARGS = ["real_param", "1.5", "int_param", "7", "bool_param", "true", "string_param", "a,b",
              "enum_param", "green", "real_in", "0.25", "int_in", "4", "bool_in", "true",
              "string_in", "xy", "enum_in", "3"]
ALL_TYPES_OUTPUTS = ("real_out", "int_out", "counter", "bool_out", "string_out", "enum_out")


def all_types_expected(t, k, v):
    """AllTypes' outputs by hand (AllTypes.c): time t, k steps done, parameters and inputs v."""
    return {
        "real_out": v["real_param"] * t + v["real_in"],
        "int_out": v["int_param"] + v["int_in"] + k,
        "counter": k,
        "bool_out": bool(v["bool_param"]) ^ bool(v["bool_in"]) ^ (k % 2 == 1),
        "string_out": f"{v['string_param']}{v['string_in']}/{k}",
        "enum_out": ((v["enum_param"] - 1) + (v["enum_in"] - 1) + k) % 3 + 1,
    }


def all_types_by_fmpy(fmu, values=START, stop=1.0, step=0.1, **kwargs):
    """simulate_fmu's result as {column: list}, string_out added: simulate_fmu does not record
    Strings, so a step_finished callback reads it after every step (and the value at the start,
    which no callback sees, is the one the FMU gives after initialisation: checked by hand in
    test_all_types_between_steps_with_every_type_set)."""
    strings = []

    def step_finished(time, recorder):
        strings.append(recorder.fmu.getString([12])[0].decode())
        return True

    result, messages = cf.simulate(fmu, start_time=0.0, stop_time=stop, output_interval=step,
                                   start_values=dict(values), step_finished=step_finished, **kwargs)
    assert messages == [], messages
    out = {name: list(result[name]) for name in result.dtype.names}
    out["string_out"] = [None] + strings
    return out


def test_all_types_with_fmpy_simulate_fmu(all_types_fmu):  # noqa: F811
    """simulate_fmu with start values of every type, parameters and inputs: every recorded
    output equals the hand answer at every point (Reals within 1e-12, the rest exactly)."""
    out = all_types_by_fmpy(all_types_fmu)
    assert set(out) == {"time", *ALL_TYPES_OUTPUTS}
    assert len(out["time"]) == 11
    for k, t in enumerate(out["time"]):
        assert abs(t - 0.1 * k) < TOL
        want = all_types_expected(0.1 * k, k, START)
        assert abs(out["real_out"][k] - want["real_out"]) < TOL, k
        for name in ("int_out", "counter", "enum_out", "bool_out"):
            assert out[name][k] == want[name], (name, k, out[name][k], want[name])
        if k > 0:
            assert out["string_out"][k] == want["string_out"], k
    report(f"AllTypes by simulate_fmu: 11 rows, e.g. at t = 1 {[out[n][-1] for n in ALL_TYPES_OUTPUTS]}")


def test_all_types_between_steps_with_every_type_set(all_types_fmu):  # noqa: F811
    """A hand loop from t = 2 (so time enters real_out) that changes the input of every type
    at every point and reads every output back, initialisation mode included."""
    v = dict(START)
    h, start, n = 0.25, 2.0, 8
    with cf.Slave(all_types_fmu) as s:
        s.fmu.setupExperiment(startTime=start, stopTime=start + n * h)
        s.set({k: START[k] for k in ("real_param", "int_param", "bool_param", "string_param")})
        s.fmu.enterInitializationMode()
        s.set({k: START[k] for k in ("enum_param", "real_in", "int_in", "bool_in", "string_in",
                                      "enum_in")})
        want = all_types_expected(start, 0, v)
        assert {name: s.get(name) for name in ALL_TYPES_OUTPUTS} == want
        s.fmu.exitInitializationMode()
        for k in range(n + 1):
            t = start + k * h
            v.update(real_in=-0.5 * k, int_in=k * k, bool_in=k % 3 == 0, string_in="#" * k,
                     enum_in=k % 3 + 1)
            s.set({name: v[name] for name in ("real_in", "int_in", "bool_in", "string_in", "enum_in")})
            want = all_types_expected(t, k, v)
            got = {name: s.get(name) for name in ALL_TYPES_OUTPUTS}
            assert abs(got.pop("real_out") - want.pop("real_out")) < TOL, k
            assert got == want, (k, got, want)
            if k < n:
                s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        s.fmu.terminate()
        assert s.get("counter") == n  # getters after fmi2Terminate
        assert s.messages == []


def test_fmpy_records_a_feedthrough_output_before_the_next_input(all_types_fmu):  # noqa: F811
    """fmpy's simulate_fmu samples the outputs right after each doStep, before it applies the
    input of the new point: with real_in = 2 t from an input signal, the recorded real_out at
    t_k (k >= 1) is real_param t_k + real_in(t_{k-1}), one step behind the input. A master that
    sets the inputs at t_k and then records (as ours does) records real_param t_k + real_in(t_k);
    the master test below expects that."""
    signal = np.array([(0.0, 0.0), (1.0, 2.0)], dtype=[("time", np.float64), ("real_in", np.float64)])
    result, messages = cf.simulate(all_types_fmu, start_time=0.0, stop_time=1.0, output_interval=0.1,
                                   input=signal, start_values={"real_param": 1.5})
    assert messages == []
    t = result["time"]
    lagged = 1.5 * t + 2.0 * np.concatenate([[0.0], t[:-1]])
    assert np.max(np.abs(result["real_out"] - lagged)) < TOL
    assert np.max(np.abs(result["real_out"] - 3.5 * t)) > 0.19  # not 1.5 t + 2 t


# --------------------------------------------------------------------------------------------
# Terminator
# --------------------------------------------------------------------------------------------
REASON = "stop_at reached at t = 0.5"


def terminator_times(step, stop_at=0.5, stop=1.0):
    """The communication points up to the one where the FMU stops: k h while below stop_at,
    then stop_at itself (the step that reaches or would pass it ends there)."""
    times = []
    k = 0
    while k * step < min(stop_at, stop) - 1e-9 * step:
        times.append(k * step)
        k += 1
    times.append(min(stop_at, stop))
    return np.array(times)


@pytest.mark.parametrize("step,rate", [(0.1, 1.0), (0.2, 1.0), (0.15, 3.0)])
def test_terminator_with_fmpy_simulate_fmu(terminator_fmu, step, rate):  # noqa: F811
    """fmpy's simulate_fmu on fmi2Discard asks fmi2GetBooleanStatus(fmi2Terminated); when true
    it takes fmi2GetRealStatus(fmi2LastSuccessfulTime) as the time, records one more row there
    (the outputs at the time reached), ends the loop without an error, and calls fmi2Terminate.
    So the result ends with one row at t = 0.5, whether 0.5 is on the step grid (0.1) or not
    (0.2, 0.15: the step from 0.4 or 0.45 is cut short), and x = rate t there."""
    result, messages = cf.simulate(terminator_fmu, start_time=0.0, stop_time=1.0,
                                   output_interval=step, start_values={"rate": rate})
    want = terminator_times(step)
    assert len(result) == len(want)
    assert np.max(np.abs(result["time"] - want)) < TOL and result["time"][-1] == 0.5
    assert np.max(np.abs(result["x"] - rate * want)) < TOL
    assert messages == [(OK, "logEvents", f"{REASON}: the FMU asks to terminate")]
    report(f"Terminator, step {step}, rate {rate}: fmpy rows at {list(np.round(result['time'], 12))}, "
           f"x at the end {result['x'][-1]}")


@pytest.mark.parametrize("stop_at,stop,rows", [(0.5, 0.5, 6), (2.0, 1.0, 11), (0.0, 1.0, 2)])
def test_terminator_at_the_edges(terminator_fmu, stop_at, stop, rows):  # noqa: F811
    """stop_at at the stop time: the last step returns fmi2Discard and fmpy records 0.5 once;
    stop_at beyond the stop time: a normal run; stop_at at the start: the first step advances
    by 0 and fmpy records the start point a second time."""
    result, messages = cf.simulate(terminator_fmu, start_time=0.0, stop_time=stop,
                                   output_interval=0.1, start_values={"stop_at": stop_at})
    assert len(result) == rows
    assert result["time"][-1] == min(stop_at, stop)
    assert np.max(np.abs(result["x"] - result["time"])) < TOL
    reasons = [m for m in messages if m[1] == "logEvents"]
    assert len(reasons) == (1 if stop_at <= stop else 0)


def test_terminator_statuses_by_hand(terminator_fmu):  # noqa: F811
    """The statuses a master must ask for after fmi2Discard, step by step."""
    with cf.Slave(terminator_fmu) as s:
        c = s.fmu.component
        s.initialize({"rate": 2.0}, stop=1.0)
        last, terminated = c_double(), c_int()
        t, h = 0.0, 0.2
        for k in range(2):
            assert s.raw("fmi2DoStep", c, t, h, 1) == OK
            t = (k + 1) * h
            assert s.raw("fmi2GetBooleanStatus", c, fmi2Terminated, byref(terminated)) == OK
            assert s.raw("fmi2GetRealStatus", c, fmi2LastSuccessfulTime, byref(last)) == OK
            assert terminated.value == 0 and abs(last.value - t) < TOL
        before = len(s.messages)
        assert s.raw("fmi2DoStep", c, t, h, 1) == DISCARD
        assert s.messages[before:] == [(OK, "logEvents", f"{REASON}: the FMU asks to terminate")]
        assert s.raw("fmi2GetBooleanStatus", c, fmi2Terminated, byref(terminated)) == OK
        assert s.raw("fmi2GetRealStatus", c, fmi2LastSuccessfulTime, byref(last)) == OK
        assert terminated.value == 1 and last.value == 0.5
        assert abs(s.get("x") - 1.0) < TOL
        Checker(s).error("fmi2DoStep", c, 0.5, 0.1, 1,
                         text="not allowed in state 'step failed' (the FMU asked to terminate at t = 0.5)")
        assert s.raw("fmi2Terminate", c) == OK
        assert s.raw("fmi2GetBooleanStatus", c, fmi2Terminated, byref(terminated)) == OK
        assert terminated.value == 1


# --------------------------------------------------------------------------------------------
# Integrator and Feedthrough: three co-simulation schemes
# --------------------------------------------------------------------------------------------
# Integrator: x' = gain u, y = x; Feedthrough: z' = u, y = z + d u. Coupling: Integrator.u =
# -Feedthrough.y, Feedthrough.u = Integrator.y. SSP can put the minus only on the connection (a
# LinearTransformation), so the system here sets the Integrator's gain to -1 and connects
# Feedthrough.y to Integrator.u directly: gain * u is then -y exactly, the same bits.
X0, Z0, D, H, N = 1.0, 0.25, 0.5, 0.1, 20
SCHEMES = ["sampled", "jacobi", "gauss-seidel", "gauss-seidel-reversed"]


def pair_expected(scheme, n=N, h=H, x0=X0, z0=Z0, d=D):
    """Integrator.y and Feedthrough.y at t_k = k h, k = 0..n, by hand. Initialisation settles
    the inputs to the fixed point u_F = x0, u_I = -(z0 + d x0).
      sampled:      x_{k+1} = x_k - h (z_k + d x_k),      z_{k+1} = z_k + h x_k
      jacobi:       x_{k+1} = x_k - h (z_k + d x_{k-1}),  z_{k+1} = z_k + h x_k    (x_{-1} = x_0)
      gauss-seidel (Integrator, then Feedthrough):
                    x_{k+1} = x_k - h (z_k + d x_k),      z_{k+1} = z_k + h x_{k+1}
      gauss-seidel-reversed (Feedthrough, then Integrator):
                    z_{k+1} = z_k + h x_k,                x_{k+1} = x_k - h (z_{k+1} + d x_k)
    The row at t_k holds the outputs as the scheme reads them there: sampled after the fixed
    point; Jacobi when every output is read, before any input is set; Gauss-Seidel before the
    first component of the order is fed. So Integrator.y = x_k always, and Feedthrough.y =
    z_k + d x_k, except for Jacobi and reversed Gauss-Seidel, where Feedthrough's input is
    still x_{k-1}: z_k + d x_{k-1}. At the stop time no step follows, and Gauss-Seidel settles
    the inputs to the fixed point first (reversed: z_n + d x_n); Jacobi does not.
    h in step k is t_{k+1} - t_k as a master computes it from t_k = k h (3 h - 2 h is not h in
    binary), which makes the answer exact to the last bit."""
    x, z, x_prev = x0, z0, x0
    y_i, y_f = [], []
    step = h
    for k in range(n + 1):
        stale = scheme == "jacobi" or (scheme == "gauss-seidel-reversed" and k < n)
        y_i.append(x)
        y_f.append(z + d * (x_prev if stale else x))
        if k == n:
            break
        h = (k + 1) * step - k * step
        if scheme == "sampled":
            x, z = x + h * -(z + d * x), z + h * x
        elif scheme == "jacobi":
            x, z, x_prev = x + h * -(z + d * x_prev), z + h * x, x
        elif scheme == "gauss-seidel":
            x = x + h * -(z + d * x)
            z = z + h * x
        else:
            z_next = z + h * x
            x, x_prev = x + h * -(z_next + d * x), x
            z = z_next
    return np.array(y_i), np.array(y_f)


def pair_by_fmpy(integrator, feedthrough, scheme, n=N, h=H, negate_in_loop=False):
    """The pair co-simulated here with two FMU2Slave instances, each scheme as pair_expected
    describes it, rows recorded the same way. negate_in_loop: gain 1 and Integrator.u =
    -Feedthrough.y written in the loop, instead of gain -1 and a plain copy."""
    with cf.Slave(integrator, "integrator") as i, cf.Slave(feedthrough, "feedthrough") as f:
        sign = -1.0 if negate_in_loop else 1.0
        for s in (i, f):
            s.fmu.setupExperiment(startTime=0.0, stopTime=n * h)
        i.set({"x0": X0, "gain": 1.0 if negate_in_loop else -1.0})
        f.set({"z0": Z0, "d": D})
        for s in (i, f):
            s.fmu.enterInitializationMode()
        # the fixed point: Integrator.y does not depend on u, so one ordered pass reaches it
        f.set({"u": i.get("y")})
        i.set({"u": sign * f.get("y")})
        for s in (i, f):
            s.fmu.exitInitializationMode()
        rows = []
        for k in range(n + 1):
            t = k * h
            if scheme == "sampled" or k == n and scheme.startswith("gauss-seidel"):
                f.set({"u": i.get("y")})
                i.set({"u": sign * f.get("y")})
                rows.append((i.get("y"), f.get("y")))
            elif scheme == "jacobi":
                y_i, y_f = i.get("y"), f.get("y")
                rows.append((y_i, y_f))
                f.set({"u": y_i})
                i.set({"u": sign * y_f})
            else:
                rows.append((i.get("y"), f.get("y")))
            if k == n:
                break
            step = (k + 1) * h - t
            if scheme in ("sampled", "jacobi"):
                i.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                f.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            elif scheme == "gauss-seidel":
                i.set({"u": sign * f.get("y")})
                i.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                f.set({"u": i.get("y")})
                f.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
            else:
                f.set({"u": i.get("y")})
                f.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
                i.set({"u": sign * f.get("y")})
                i.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=step)
        for s in (i, f):
            s.fmu.terminate()
        assert i.messages == [] and f.messages == []
    data = np.array(rows)
    return data[:, 0], data[:, 1]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_pair_with_fmpy_equals_the_hand_recurrence(integrator_fmu, feedthrough_fmu, scheme):  # noqa: F811
    """The fmpy loop of each scheme gives the hand recurrence bit for bit."""
    y_i, y_f = pair_by_fmpy(integrator_fmu, feedthrough_fmu, scheme)
    want_i, want_f = pair_expected(scheme)
    assert np.array_equal(y_i, want_i), np.max(np.abs(y_i - want_i))
    assert np.array_equal(y_f, want_f), np.max(np.abs(y_f - want_f))
    report(f"pair, {scheme}: {N + 1} rows, fmpy loop = hand bit for bit; "
           f"Integrator.y(2) = {float(y_i[-1])!r}, Feedthrough.y(2) = {float(y_f[-1])!r}")


def test_pair_schemes_differ_and_the_gain_is_the_minus(integrator_fmu, feedthrough_fmu):  # noqa: F811
    """The three schemes (and both Gauss-Seidel orders) give results apart by far more than the
    tolerance, so a master running the wrong one cannot pass; gain -1 with a plain copy gives
    the bits of gain 1 with the minus in the loop."""
    runs = {s: pair_expected(s)[0] for s in SCHEMES}
    for a in SCHEMES:
        for b in SCHEMES:
            if a < b:
                gap = np.max(np.abs(runs[a] - runs[b]))
                assert gap > 1e-3, (a, b, gap)
    for scheme in SCHEMES:
        plain = pair_by_fmpy(integrator_fmu, feedthrough_fmu, scheme)
        negated = pair_by_fmpy(integrator_fmu, feedthrough_fmu, scheme, negate_in_loop=True)
        assert np.array_equal(plain[0], negated[0]) and np.array_equal(plain[1], negated[1])


PAIR_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="Pair">
  <ssd:System name="Pair">
    <ssd:Elements>
      <ssd:Component name="integrator" type="application/x-fmu-sharedlibrary" source="resources/Integrator.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="integrator">
                <ssv:Parameters>
                  <ssv:Parameter name="gain"><ssv:Real value="-1"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="feedthrough" type="application/x-fmu-sharedlibrary" source="resources/Feedthrough.fmu">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="feedthrough">
                <ssv:Parameters>
                  <ssv:Parameter name="z0"><ssv:Real value="0.25"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="feedthrough" startConnector="y" endElement="integrator" endConnector="u"/>
      <ssd:Connection startElement="integrator" startConnector="y" endElement="feedthrough" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


@pytest.fixture(scope="session")
def pair_ssp(integrator_fmu, feedthrough_fmu, tmp_path_factory):  # noqa: F811
    path = tmp_path_factory.mktemp("pair") / "Pair.ssp"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", PAIR_SSD)
        z.write(integrator_fmu, "resources/Integrator.fmu")
        z.write(feedthrough_fmu, "resources/Feedthrough.fmu")
    return str(path)


def test_pair_ssd_is_valid_ssp_1_0(pair_ssp):
    from fmpy.ssp.ssd import read_ssd

    system = read_ssd(pair_ssp, validate=True).system
    assert [e.name for e in system.elements] == ["integrator", "feedthrough"]
    assert len(system.connections) == 2


# --------------------------------------------------------------------------------------------
# the master
# --------------------------------------------------------------------------------------------
def read_table(path):
    """The master's CSV as {column: [text, ...]} (csv quoting undone), and the header."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert all(len(r) == len(header) for r in rows[1:]), path
    return {name: [r[i] for r in rows[1:]] for i, name in enumerate(header)}, header


def simulate_args(fmu, out, start=0.0, stop=1.0, step=0.1, interval=None):
    return ["simulate", str(fmu), "--start-time", repr(start), "--stop-time", repr(stop),
            "--step-size", repr(step), "--output-interval", repr(interval or step),
            "--output-file", str(out)]


def master_ok(suspension, args, cwd):  # noqa: F811
    res = run_master(suspension, args, cwd)
    assert res.returncode == 0, f"exit {res.returncode}\nstdout: {res.stdout}\nstderr: {res.stderr}"
    return res


def check_all_types_table(table, header, times, steps, v):
    assert header[0] == "time" and set(header[1:]) == set(ALL_TYPES_OUTPUTS), header
    assert len(table["time"]) == len(times)
    for row, (t, k) in enumerate(zip(times, steps)):
        assert abs(float(table["time"][row]) - t) < TOL, row
        want = all_types_expected(t, k, v)
        assert abs(float(table["real_out"][row]) - want["real_out"]) < TOL, (row, table["real_out"][row])
        for name in ("int_out", "counter", "enum_out"):
            assert float(table[name][row]) == want[name], (name, row, table[name][row], want[name])
        assert table["bool_out"][row] == ("1" if want["bool_out"] else "0"), (row, table["bool_out"][row])
        assert table["string_out"][row] == want["string_out"], (row, table["string_out"][row])


def test_master_all_types_against_fmpy_and_by_hand(suspension, all_types_fmu, tmp_path):  # noqa: F811
    """--start-values of every type (an Enumeration by item name, a negative Integer, a String
    with a comma): every output at every point equals fmpy's simulate_fmu and the hand answer;
    Booleans written 1/0, Strings quoted."""
    out = tmp_path / "all.csv"
    master_ok(suspension, simulate_args(all_types_fmu, out) + ["--start-values", *START_ARGS], tmp_path)
    table, header = read_table(out)
    check_all_types_table(table, header, [0.1 * k for k in range(11)], range(11), MASTER_START)
    assert '"a,bxy/0"' in out.read_text()
    fmpy_out = all_types_by_fmpy(all_types_fmu, MASTER_START)
    for name in ALL_TYPES_OUTPUTS:
        for row in range(11):
            if name == "string_out":
                if row > 0:
                    assert table[name][row] == fmpy_out[name][row]
            elif name == "real_out":
                assert abs(float(table[name][row]) - fmpy_out[name][row]) < TOL
            else:
                assert float(table[name][row]) == float(fmpy_out[name][row]), (name, row)


def test_master_start_values_take_negative_numbers(suspension, all_types_fmu, tmp_path):  # noqa: F811
    """`--start-values int_in -2 real_in -0.25`: a value that starts with a minus is a value,
    not a flag."""
    out = tmp_path / "negative.csv"
    master_ok(suspension, simulate_args(all_types_fmu, out)
              + ["--start-values", "int_in", "-2", "real_in", "-0.25", "real_param", "-1e-1"], tmp_path)
    table, header = read_table(out)
    v = {**START, "real_param": -0.1, "int_in": -2, "real_in": -0.25, "int_param": 3,
         "bool_param": False, "bool_in": False, "string_param": "abc", "string_in": "",
         "enum_param": 1, "enum_in": 1}
    check_all_types_table(table, header, [0.1 * k for k in range(11)], range(11), v)


def test_master_all_types_output_interval_and_variables(suspension, all_types_fmu, tmp_path):  # noqa: F811
    """--output-interval 0.2 with --step-size 0.1: rows at 0, 0.2, ..., 1 with the counter at
    2 per row; --output-variables picks the columns."""
    out = tmp_path / "coarse.csv"
    master_ok(suspension, simulate_args(all_types_fmu, out, interval=0.2)
              + ["--start-values", *START_ARGS], tmp_path)
    table, header = read_table(out)
    check_all_types_table(table, header, [0.2 * j for j in range(6)], [2 * j for j in range(6)],
                          MASTER_START)

    out = tmp_path / "picked.csv"
    master_ok(suspension, simulate_args(all_types_fmu, out)
              + ["--output-variables", "counter", "string_out"], tmp_path)
    table, header = read_table(out)
    assert header[0] == "time" and set(header[1:]) == {"counter", "string_out"}, header
    assert table["string_out"] == [f"abc/{k}" for k in range(11)]


def test_master_all_types_input_file(suspension, all_types_fmu, tmp_path):  # noqa: F811
    """real_in = 2 t from --input-file: the master sets the input at t_k, then records, so
    real_out(t_k) = real_param t_k + 2 t_k (fmpy records one step behind, see above)."""
    inputs = tmp_path / "in.csv"
    inputs.write_text("time,real_in\n0,0\n1,2\n")
    out = tmp_path / "ramp.csv"
    master_ok(suspension, simulate_args(all_types_fmu, out)
              + ["--start-values", "real_param", "1.5", "--input-file", str(inputs)], tmp_path)
    table, _ = read_table(out)
    t = np.array([float(x) for x in table["time"]])
    real_out = np.array([float(x) for x in table["real_out"]])
    assert len(t) == 11
    assert np.max(np.abs(real_out - 3.5 * t)) < TOL, real_out


@pytest.mark.parametrize("step,logging", [(0.1, False), (0.2, False), (0.15, True)])
def test_master_terminator_ends_the_run_cleanly(suspension, terminator_fmu, tmp_path, step, logging):  # noqa: F811
    """fmi2Discard with fmi2Terminated: exit 0, the last row at the time reached (0.5) with x
    there, the reason printed; the rows equal fmpy's."""
    out = tmp_path / "term.csv"
    args = simulate_args(terminator_fmu, out, step=step) + (["--fmi-logging"] if logging else [])
    res = master_ok(suspension, args, tmp_path)
    assert REASON in res.stdout + res.stderr, res.stdout + res.stderr
    table, header = read_table(out)
    assert header == ["time", "x"]
    t = np.array([float(x) for x in table["time"]])
    x = np.array([float(v) for v in table["x"]])
    want = terminator_times(step)
    assert len(t) == len(want) and t[-1] == 0.5, t
    assert np.max(np.abs(t - want)) < TOL and np.max(np.abs(x - want)) < TOL
    fmpy_result, _ = cf.simulate(terminator_fmu, start_time=0.0, stop_time=1.0, output_interval=step)
    assert np.max(np.abs(x - fmpy_result["x"])) < TOL
    report(f"master, Terminator at step {step}: {len(t)} rows, last {t[-1]}; said: "
           f"{[line for line in (res.stdout + res.stderr).splitlines() if REASON in line]}")


MASTER_SCHEMES = {
    "default": ([], "sampled"),
    "sampled": (["--algorithm", "sampled"], "sampled"),
    "jacobi": (["--algorithm", "jacobi"], "jacobi"),
    "gauss-seidel": (["--algorithm", "gauss-seidel", "--order", "integrator,feedthrough"],
                     "gauss-seidel"),
    "gauss-seidel-reversed": (["--algorithm", "gauss-seidel", "--order", "feedthrough,integrator"],
                              "gauss-seidel-reversed"),
}


@pytest.mark.parametrize("case", list(MASTER_SCHEMES))
def test_master_pair_schemes(suspension, pair_ssp, integrator_fmu, feedthrough_fmu, tmp_path, case):  # noqa: F811
    """The pair as an SSP through `suspension simulate --algorithm ...`: integrator:y and
    feedthrough:y equal the fmpy loop of the same scheme and the hand recurrence."""
    flags, scheme = MASTER_SCHEMES[case]
    out = tmp_path / "pair.csv"
    master_ok(suspension, simulate_args(pair_ssp, out, stop=N * H, step=H) + flags, tmp_path)
    table, header = read_table(out)
    assert header[0] == "time" and set(header[1:]) == {"integrator:y", "feedthrough:y"}, header
    t = np.array([float(v) for v in table["time"]])
    y_i = np.array([float(v) for v in table["integrator:y"]])
    y_f = np.array([float(v) for v in table["feedthrough:y"]])
    assert len(t) == N + 1 and np.max(np.abs(t - H * np.arange(N + 1))) < TOL
    want_i, want_f = pair_expected(scheme)
    loop_i, loop_f = pair_by_fmpy(integrator_fmu, feedthrough_fmu, scheme)
    assert np.max(np.abs(y_i - want_i)) <= TOL, np.max(np.abs(y_i - want_i))
    assert np.max(np.abs(y_i - loop_i)) <= TOL
    assert np.max(np.abs(y_f - want_f)) <= TOL, np.max(np.abs(y_f - want_f))
    assert np.max(np.abs(y_f - loop_f)) <= TOL
    report(f"master, pair, {case}: integrator:y(2) = {y_i[-1]!r}")
