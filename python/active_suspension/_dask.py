"""A sweep's runs as tasks on a ``dask.distributed`` cluster (imported only when ``sweep`` is
given a client, so that the package needs Dask only then).

Each sweep registers a worker plugin, under a name of its own, through which our plant and
controller are loaded once per worker (``_native.SweepFmus``, by the worker's first task); a
task finds it on the worker that runs it and instantiates the loaded FMUs, where loading them
per task unzipped and opened both FMUs again for every run. Workers that join during the
sweep get the plugin too. The plugin is removed when the sweep ends, freeing the FMUs.
"""

from __future__ import annotations

import threading
import uuid
import warnings
from typing import Any, Optional

from distributed import WorkerPlugin, get_worker

from . import _native

#: The names of the sweeps' plugins start with this.
PLUGIN_PREFIX = "active-suspension-sweep-"


class SweepFmus(WorkerPlugin):
    """Holds one sweep's FMUs on a worker (``fmus``: a ``_native.SweepFmus``), loaded by the
    worker's first task of the sweep: in a task's thread, not in ``setup``, which runs on the
    worker's event loop (a first write of the FMUs to a slow shared home folder would stall
    it), and not at all on a worker that gets no task."""

    def __init__(self, base_toml: str):
        self.base_toml = base_toml
        self.fmus: Optional[Any] = None
        self._lock: Optional[threading.Lock] = None

    def setup(self, worker: Any) -> None:
        self._lock = threading.Lock()

    def teardown(self, worker: Any) -> None:
        self.fmus = None

    def loaded(self) -> Optional[Any]:
        """The sweep's FMUs on this worker, loaded on first call (one load for the worker's
        threads). A base naming its own FMU files loads nothing: each of its runs loads its
        own."""
        if self._lock is None:  # not set up on this worker
            return None
        with self._lock:
            if self.fmus is None:
                self.fmus = _native.SweepFmus(self.base_toml)
            return self.fmus

    def __getstate__(self):
        # a plugin travels to the workers without what one of them loaded
        return {"base_toml": self.base_toml, "fmus": None, "_lock": None}


def register(client: Any, sweep_id: str, base_toml: str) -> Optional[str]:
    """Installs the sweep's plugin on every worker; its name, or None where this
    ``distributed`` has neither ``register_plugin`` nor ``register_worker_plugin``.

    Best effort: the tasks load their own FMUs wherever the plugin is missing, so a failure
    here (a worker lost as the sweep starts) is a warning, not the sweep's end. The name is
    returned even then, because the scheduler may have kept the plugin: ``unregister`` drops
    it."""
    name = PLUGIN_PREFIX + sweep_id
    plugin = SweepFmus(base_toml)
    try:
        if hasattr(client, "register_plugin"):
            client.register_plugin(plugin, name=name)
        elif hasattr(client, "register_worker_plugin"):  # distributed before 2023.9.2
            client.register_worker_plugin(plugin, name=name)
        else:
            return None
    except Exception as e:
        warnings.warn(
            f"active_suspension.sweep: the FMUs could not be loaded on every worker "
            f"({type(e).__name__}: {e}); the runs that find no loaded FMUs load their own",
            RuntimeWarning,
            stacklevel=3,
        )
    return name


def unregister(client: Any, name: Optional[str]) -> None:
    """Removes the sweep's plugin, freeing its FMUs. A worker lost meanwhile makes this raise
    after the scheduler has dropped the plugin, so that no worker joining later gets it: a
    warning then, since the rows are complete and a lost worker holds nothing."""
    if name is None:
        return
    try:
        client.unregister_worker_plugin(name)
    except Exception as e:
        warnings.warn(
            f"active_suspension.sweep: the FMUs' plugin {name} could not be removed from every "
            f"worker ({type(e).__name__}: {e}); a worker still holding it frees it when it stops",
            RuntimeWarning,
            stacklevel=3,
        )


def new_sweep_id() -> str:
    """A sweep's own id, in its plugin's name and its tasks' keys: two sweeps on one client
    (one interrupted, or two at once) share no task."""
    return uuid.uuid4().hex


def task(base: str, cls: str, speed: float, theta: Optional[float], plugin: Optional[str]) -> bytes:
    """One run of a sweep on a worker, on the FMUs its plugin loaded (picklable by reference:
    workers import this package). Its failure is in the bytes, not raised."""
    fmus = None
    if plugin is not None:
        try:
            held = get_worker().plugins.get(plugin)
        except ValueError:  # not on a worker: a task run by hand
            held = None
        if isinstance(held, SweepFmus):
            fmus = held.loaded()
    if fmus is not None:
        return fmus.point(base, cls, speed, theta)
    return _native.sweep_point(base, cls, speed, theta)
