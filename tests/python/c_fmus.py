"""The hand-written C test FMUs of tests/c-fmus (AllTypes, Terminator, Integrator, Feedthrough),
each compiled here against the standard FMI 2.0 headers that ship with fmpy and zipped with its
modelDescription.xml, as the `oscillator_fmu` fixture of test_master.py does. Tests import the
fixtures from here (`from c_fmus import all_types_fmu, ...`)."""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile

import pytest

from fmu_support import set_typed

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCES = os.path.normpath(os.path.join(HERE, "..", "c-fmus"))
NAMES = ("AllTypes", "Terminator", "Integrator", "Feedthrough")


def compiler() -> str | None:
    return shutil.which("gcc") or shutil.which("cc")


def fmi2_headers() -> str:
    import fmpy

    return os.path.join(os.path.dirname(fmpy.__file__), "c-code")


def build_fmu(name: str, work_dir, cc: str | None = None, extra_flags=()) -> str:
    """Compiles tests/c-fmus/<name>/<name>.c into <work_dir>/<name>.so and zips it with the
    modelDescription.xml as <work_dir>/<name>.fmu (binaries/linux64/<name>.so); returns the
    FMU's path."""
    cc = cc or compiler()
    if cc is None:
        raise RuntimeError("no C compiler")
    src = os.path.join(SOURCES, name)
    so = os.path.join(str(work_dir), f"{name}.so")
    subprocess.run([cc, "-shared", "-fPIC", "-O2", "-Wall", "-Werror", *extra_flags,
                    "-I", fmi2_headers(), os.path.join(src, f"{name}.c"), "-o", so, "-lm"],
                   check=True)
    fmu = os.path.join(str(work_dir), f"{name}.fmu")
    with zipfile.ZipFile(fmu, "w") as z:
        z.write(os.path.join(src, "modelDescription.xml"), "modelDescription.xml")
        z.write(so, f"binaries/linux64/{name}.so")
    return fmu


@pytest.fixture(scope="session")
def c_fmus(tmp_path_factory) -> dict:
    """{name: path of the built .fmu} for every FMU of tests/c-fmus."""
    if compiler() is None:
        pytest.skip("no C compiler")
    work = tmp_path_factory.mktemp("c-fmus")
    # C_FMUS_CFLAGS: more compiler flags, e.g. "-fsanitize=address,undefined" (then run Python
    # with LD_PRELOAD=$(gcc -print-file-name=libasan.so) ASAN_OPTIONS=detect_leaks=0)
    extra = os.environ.get("C_FMUS_CFLAGS", "").split()
    return {name: build_fmu(name, work, extra_flags=extra) for name in NAMES}


@pytest.fixture(scope="session")
def all_types_fmu(c_fmus):
    return c_fmus["AllTypes"]


@pytest.fixture(scope="session")
def terminator_fmu(c_fmus):
    return c_fmus["Terminator"]


@pytest.fixture(scope="session")
def integrator_fmu(c_fmus):
    return c_fmus["Integrator"]


@pytest.fixture(scope="session")
def feedthrough_fmu(c_fmus):
    return c_fmus["Feedthrough"]


# --------------------------------------------------------------------------------------------
# instances with a logger that stays valid
# --------------------------------------------------------------------------------------------
# fmpy's logger proxy (fmpy.logging.addLoggerProxy) formats the variadic message in C and then
# calls one process-wide Python logger: the one of the latest callbacks it was added to. Once
# that logger is garbage collected, any FMU logging through the proxy crashes the process
# (simulate_fmu(logger=f) leaves such a dangling logger behind when it returns). So every
# instance here gets callbacks built around one module-level logger that is never freed, and
# every message lands in LOG as (instance name, status, category, message).
LOG: list[tuple[str, int, str, str]] = []
_LOGGER = None
_KEPT = []


def _log(env, instance_name, status, category, message):
    LOG.append(((instance_name or b"").decode("utf-8", "replace"), int(status),
                (category or b"").decode("utf-8", "replace"),
                (message or b"").decode("utf-8", "replace")))


def callbacks():
    """A fresh fmi2CallbackFunctions with the proxy in front of the module's logger; kept alive
    for the rest of the process."""
    global _LOGGER
    from ctypes import byref
    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    if _LOGGER is None:
        _LOGGER = fmi2CallbackLoggerTYPE(_log)
    cb = fmi2CallbackFunctions()
    cb.logger = _LOGGER
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(cb))
    _KEPT.append(cb)
    return cb


_EXTRACTED: dict[str, dict] = {}


def extracted(fmu: str) -> dict:
    """{"file", "dir", "md", "vars"} of the FMU, extracted once per process."""
    import tempfile
    from fmpy import extract, read_model_description

    fmu = str(fmu)
    if fmu not in _EXTRACTED:
        unzipdir = extract(fmu, unzipdir=tempfile.mkdtemp(prefix="c-fmu-"))
        md = read_model_description(unzipdir)
        _EXTRACTED[fmu] = {"file": fmu, "dir": unzipdir, "md": md,
                           "vars": {v.name: v for v in md.modelVariables}}
    return _EXTRACTED[fmu]


class Slave:
    """One instantiated FMU2Slave of a C test FMU, logging into LOG; variables by name, typed
    by their declaration; `raw` calls an FMI function through its bare ctypes pointer and
    returns the status as it is (fmpy's wrappers raise for Discard and above)."""

    def __init__(self, fmu: str, name: str | None = None, logging_on: bool = False):
        from fmpy.fmi2 import FMU2Slave

        self.env = extracted(fmu)
        md = self.env["md"]
        self.vars = self.env["vars"]
        self.name = name or md.coSimulation.modelIdentifier
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.env["dir"],
                             modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=self.name)
        self._log_start = len(LOG)
        self.fmu.instantiate(callbacks=callbacks(), loggingOn=logging_on)
        self.closed = False

    @property
    def messages(self):
        """(status, category, message) logged by this instance since it was created."""
        return [(s, c, m) for n, s, c, m in LOG[self._log_start:] if n == self.name]

    def vr(self, name: str) -> int:
        return self.vars[name].valueReference

    def set(self, values: dict):
        set_typed(self.fmu, self.vars, values)

    def get(self, name: str):
        v = self.vars[name]
        if v.type == "Real":
            return self.fmu.getReal([v.valueReference])[0]
        if v.type in ("Integer", "Enumeration"):
            return self.fmu.getInteger([v.valueReference])[0]
        if v.type == "Boolean":
            return bool(self.fmu.getBoolean([v.valueReference])[0])
        return self.fmu.getString([v.valueReference])[0].decode("utf-8")

    def raw(self, function: str, *args) -> int:
        return int(self.fmu._functions[function](*args))

    def initialize(self, values: dict | None = None, start: float = 0.0, stop: float | None = None):
        self.fmu.setupExperiment(startTime=start, stopTime=stop)
        self.set(values or {})
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        if not self.closed:
            self.closed = True
            self.fmu.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def simulate(fmu: str, **kwargs):
    """fmpy.simulate_fmu on an instance of Slave (so on the module's logger); returns (result,
    messages of the instance)."""
    from fmpy import simulate_fmu

    with Slave(fmu) as s:
        result = simulate_fmu(s.env["dir"], model_description=s.env["md"], fmu_instance=s.fmu,
                              **kwargs)
        return result, s.messages
