"""A sweep's runs as tasks on a ``dask.distributed`` cluster (imported only when ``sweep`` is
given a client, so that the package needs Dask only then).

Each sweep registers a worker plugin, under a name of its own, that loads our plant and
controller once per worker (``_native.SweepFmus``); a task finds it on the worker that runs
it and instantiates the loaded FMUs, where loading them per task unzipped and opened both
FMUs again for every run. Workers that join during the sweep get the plugin too. The plugin
is removed when the sweep ends, freeing the FMUs.
"""

from __future__ import annotations

import uuid
from typing import Any, Optional

from distributed import WorkerPlugin, get_worker

from . import _native

#: The names of the sweeps' plugins start with this.
PLUGIN_PREFIX = "active-suspension-sweep-"


class SweepFmus(WorkerPlugin):
    """Holds one sweep's loaded FMUs on a worker (``fmus``: a ``_native.SweepFmus``)."""

    def __init__(self, base_toml: str):
        self.base_toml = base_toml
        self.fmus: Optional[Any] = None

    def setup(self, worker: Any) -> None:
        # a base naming its own FMU files loads nothing: each of its runs loads its own
        self.fmus = _native.SweepFmus(self.base_toml)

    def teardown(self, worker: Any) -> None:
        self.fmus = None


def register(client: Any, base_toml: str) -> Optional[str]:
    """Installs a new plugin for one sweep on every worker; its name, or None where this
    ``distributed`` has no ``register_plugin`` (before 2023.9): the tasks then load per run."""
    if not hasattr(client, "register_plugin"):
        return None
    name = PLUGIN_PREFIX + uuid.uuid4().hex
    client.register_plugin(SweepFmus(base_toml), name=name)
    return name


def unregister(client: Any, name: Optional[str]) -> None:
    if name is not None:
        client.unregister_worker_plugin(name)


def task(base: str, cls: str, speed: float, theta: Optional[float], plugin: Optional[str]) -> bytes:
    """One run of a sweep on a worker, on the FMUs its plugin loaded (picklable by reference:
    workers import this package). Its failure is in the bytes, not raised."""
    fmus = None
    if plugin is not None:
        try:
            held = get_worker().plugins.get(plugin)
        except ValueError:  # not on a worker: a task run by hand
            held = None
        fmus = getattr(held, "fmus", None)
    if fmus is not None:
        return fmus.point(base, cls, speed, theta)
    return _native.sweep_point(base, cls, speed, theta)
