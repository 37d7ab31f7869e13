"""What the fmpy test modules share: locating our FMUs, a logger that collects messages,
and a thin FMU2Slave session with typed parameter setting."""

from __future__ import annotations

import collections
import os
from ctypes import byref

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
FMU_DIR = os.path.normpath(os.path.join(HERE, "..", "..", "target", "fmu"))


def set_typed(fmu, variables: dict, values: dict):
    """Sets each value through the setter of its variable's declared type."""
    for name, value in values.items():
        v = variables[name]
        if v.type == "Real":
            fmu.setReal([v.valueReference], [float(value)])
        elif v.type in ("Integer", "Enumeration"):
            fmu.setInteger([v.valueReference], [int(value)])
        elif v.type == "Boolean":
            fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            fmu.setString([v.valueReference], [str(value)])


def fmu_path(model_identifier: str, env_var: str) -> str:
    """<repo>/target/fmu/<id>.fmu, or where the environment variable `env_var` points."""
    env = os.environ.get(env_var)
    if env:
        return os.path.abspath(env)
    return os.path.join(FMU_DIR, f"{model_identifier}.fmu")


def fmu_required() -> bool:
    return os.environ.get("REQUIRE_FMU", "").strip().lower() not in ("", "0", "false", "no")


def existing_fmu(model_identifier: str, env_var: str) -> str:
    """The FMU's path; skips the test when it is missing, or fails under REQUIRE_FMU."""
    path = fmu_path(model_identifier, env_var)
    if not os.path.isfile(path):
        msg = f"FMU not found at {path} (build it first, or point {env_var} at it)"
        if fmu_required():
            pytest.fail(msg + "; REQUIRE_FMU is set, so a missing FMU is a failure")
        pytest.skip(msg + "; set REQUIRE_FMU=1 to make this a failure")
    return path


def extracted(path: str, directory: str) -> dict:
    from fmpy import extract, read_model_description

    unzipdir = extract(path, unzipdir=directory)
    md = read_model_description(unzipdir)
    return {"file": path, "dir": unzipdir, "md": md,
            "vars": {v.name: v for v in md.modelVariables}}


def make_callbacks(messages):
    """FMI 2 callbacks whose logger appends (status, category, message) to `messages`."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    def logger(env, instance_name, status, category, message):
        messages.append((int(status), (category or b"").decode("utf-8", "replace"),
                         (message or b"").decode("utf-8", "replace")))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(logger)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    return cb


class Session:
    """One instance of an extracted FMU, instantiated with logging on; parameters are set by
    name with the setter their declared type needs. Use as a context manager."""

    def __init__(self, env: dict, name: str = "instance", log_size: int | None = 200):
        from fmpy.fmi2 import FMU2Slave

        self.env = env
        self.vars = env["vars"]
        self.messages = collections.deque(maxlen=log_size)
        self._callbacks = make_callbacks(self.messages)
        md = env["md"]
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=env["dir"],
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)

    def vr(self, names):
        return [self.vars[n].valueReference for n in names]

    def set(self, values: dict):
        set_typed(self.fmu, self.vars, values)

    def get(self, names) -> dict:
        out = {}
        for name in names:
            v = self.vars[name]
            if v.type == "Real":
                out[name] = self.fmu.getReal([v.valueReference])[0]
            elif v.type in ("Integer", "Enumeration"):
                out[name] = self.fmu.getInteger([v.valueReference])[0]
            elif v.type == "Boolean":
                out[name] = bool(self.fmu.getBoolean([v.valueReference])[0])
            else:
                out[name] = self.fmu.getString([v.valueReference])[0]
        return out

    def initialize(self, params: dict | None = None, start_time: float = 0.0):
        self.fmu.setupExperiment(startTime=start_time)
        self.set(params or {})
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def warnings(self):
        return [m for s, c, m in self.messages if s == 1]

    def log_text(self, last: int = 8) -> str:
        return "\n".join(f"  [{s}] {c}: {m}" for s, c, m in list(self.messages)[-last:])

    def close(self):
        try:
            self.fmu.freeInstance()
        finally:
            self._callbacks = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


# --------------------------------------------------------------------------------------------
# raw FMI calls (additions for test_status_ok.py and test_tyre_lift_off.py)
# --------------------------------------------------------------------------------------------
FMI2_STATUS_NAMES = {0: "fmi2OK", 1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error",
                     4: "fmi2Fatal", 5: "fmi2Pending"}


def do_step_status(fmu, t: float, h: float) -> int:
    """fmi2DoStep through the bare ctypes function pointer that fmpy resolved from the binary
    (fmu._functions, restype c_int): the status comes back as it is, never raised (as fmpy's
    wrapper does for Discard and above) nor dropped (as FMU2Slave.doStep does with Warning)."""
    from fmpy.fmi2 import fmi2True

    return int(fmu._functions["fmi2DoStep"](fmu.component, float(t), float(h), fmi2True))


def event_messages(messages, category: str = "logEvents"):
    """(status, message) of the logged messages of one category."""
    return [(s, m) for s, c, m in messages if c == category]
