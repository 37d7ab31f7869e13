"""The active quarter-car suspension co-simulation (FMI 2.0, Rust) from Python.

``run`` runs a scenario as ``suspension run`` does, active beside passive, and gives its
measures (measures.json's dict) and recordings (pandas DataFrames). ``sweep`` runs a grid of
ISO 8608 roads x speeds x hydraulic scales theta as ``suspension sweep`` does, on local threads
or on a ``dask.distributed`` cluster, and gives sweep.csv's table as a DataFrame.

The engine, the measures, the report and the sweep's rows are the Rust application's own code
(the native module ``active_suspension._native``); nothing here recomputes them. The GIL is
released while the engine runs. The FMUs are inside the native module and are written once to
a folder of the user's cache on first use (``fmu_dir()``).
"""

from __future__ import annotations

import io
import json
import math
import numbers
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

from . import _native
from ._native import (
    ActiveSuspensionError,
    FmuError,
    ScenarioError,
    SimulationError,
)

__all__ = [
    "run",
    "sweep",
    "Result",
    "scenarios",
    "fmu_dir",
    "ActiveSuspensionError",
    "ScenarioError",
    "FmuError",
    "SimulationError",
    "ALGORITHMS",
    "SWEEP_COLUMNS",
    "__version__",
]

__version__: str = _native.VERSION

#: The co-simulation schemes a run may use (``algorithm=``).
ALGORITHMS = ("sampled", "jacobi", "gauss-seidel")

#: The columns of a sweep's table, those of the CLI's sweep.csv.
SWEEP_COLUMNS = (
    "class",
    "speed_m_s",
    "theta",
    "rms_acc_active",
    "rms_acc_passive",
    "rms_acc_ratio",
    "wk_rms_active",
    "wk_rms_passive",
    "peak_deflection_active",
    "rms_tyre_load_active",
    "rms_tyre_load_passive",
    "peak_current_active",
    "final_theta_hat",
    "seconds",
    "error",
)

#: The CLI's default grid (``suspension sweep`` without --classes/--speeds/--thetas).
DEFAULT_GRID = {
    "classes": ["A", "B", "C", "D", "E"],
    "speeds": [10.0, 20.0, 30.0],
    "thetas": [0.5, 1.0, 2.0],
}

ScenarioLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def scenarios() -> List[str]:
    """The names of the bundled scenarios (``suspension list``)."""
    return list(_native.scenarios())


def fmu_dir() -> str:
    """The folder the runs load the FMUs from, written on first use: ``$SUSPENSION_FMU_DIR``
    when set, else ``active-suspension/<version>-<hash>/`` in the user's cache.

    Raises:
        FmuError: the FMUs cannot be written there."""
    return _native.fmu_dir()


@dataclass
class Result:
    """What ``run`` gives.

    Attributes:
        measures: measures.json's content: scenario, description, duration, step, algorithm,
            ``active`` and ``passive`` measures (dicts, or None) and their ``ratio``.
        active: the active run's recording, a DataFrame indexed by ``time`` with one column
            per recorded variable (``plant:body.position``, ...), or None.
        passive: the passive plant's recording on the same road, or None.
        log: the messages the FMUs logged, per run (``{"active": [...], "passive": [...]}``),
            each line as in the CLI's ``<run>.log``.
        terminations: per run, the message of an FMU that ended the run early, if one did.
    """

    measures: Dict[str, Any]
    active: Any = None
    passive: Any = None
    log: Dict[str, List[str]] = field(default_factory=dict)
    terminations: Dict[str, str] = field(default_factory=dict)

    def __repr__(self) -> str:
        shapes = {
            k: (None if v is None else v.shape)
            for k, v in (("active", self.active), ("passive", self.passive))
        }
        return f"Result(scenario={self.measures.get('scenario')!r}, runs={shapes})"


def _frame(columns: Sequence[str], data: Sequence[tuple]):
    import numpy as np
    import pandas as pd

    values = {}
    for name, (dtype, raw, strings) in zip(columns, data):
        if dtype == "str":
            values[name] = list(strings)
        elif dtype == "?":
            values[name] = np.frombuffer(raw, dtype=np.uint8).astype(bool)
        else:
            values[name] = np.frombuffer(raw, dtype="<" + dtype).copy()
    frame = pd.DataFrame(values, columns=list(columns))
    if "time" in frame.columns:
        frame = frame.set_index("time")
    return frame


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _positive(argument: str, value: Any) -> Optional[float]:
    if value is None:
        return None
    if not _is_number(value) or not math.isfinite(float(value)) or float(value) <= 0:
        raise ScenarioError(
            f"{argument}={value!r}: expected a positive, finite number of seconds"
        )
    return float(value)


def _value_text(key: str, value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        return repr(float(value))
    if isinstance(value, str):
        return value
    raise ScenarioError(
        f"set[{key!r}] = {value!r}: expected a number, a bool or a string "
        "(an Enumeration's item name)"
    )


def _assignments(set: Optional[Mapping[str, Any]]) -> List[str]:
    if set is None:
        return []
    if not isinstance(set, Mapping):
        raise ScenarioError(
            f"set={set!r}: expected a dict of 'component:name' to value, "
            "e.g. {'plant:sprung_mass': 400}"
        )
    out = []
    for key, value in set.items():
        component, sep, name = key.partition(":") if isinstance(key, str) else ("", "", "")
        if not sep or not component or not name or "=" in key:
            raise ScenarioError(
                f"set key {key!r}: expected 'component:name' (plant:... or controller:...)"
            )
        out.append(f"{key}={_value_text(key, value)}")
    return out


def _source(scenario: ScenarioLike, argument: str = "scenario"):
    """(source, format, name) for the native module: a bundled name or a file's path as the
    CLI takes it, or a dict as JSON (the keys of a scenario file)."""
    if isinstance(scenario, Mapping):
        name = scenario.get("name") or "scenario"
        try:
            text = json.dumps(scenario, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ScenarioError(f"{argument}: {e}") from None
        return text, "json", str(name)
    if isinstance(scenario, (str, os.PathLike)):
        text = os.fspath(scenario)
        if text.endswith(".ssp"):
            raise ScenarioError(
                f"{argument}={text!r}: an SSP system runs with the CLI "
                "(`suspension run X.ssp --with SCENARIO`), not from Python"
            )
        return text, "named", text
    raise ScenarioError(
        f"{argument}={scenario!r}: expected a bundled scenario's name, a path to a TOML "
        "file or a dict with a scenario file's keys"
    )


def run(
    scenario: ScenarioLike,
    *,
    set: Optional[Mapping[str, Any]] = None,
    duration: Optional[float] = None,
    step: Optional[float] = None,
    algorithm: Optional[str] = None,
) -> Result:
    """Runs a scenario as ``suspension run`` does: the active system and the passive plant on
    the same road, every run assembled before the first starts.

    Args:
        scenario: a bundled scenario's name (``scenarios()``), a path to a scenario TOML file,
            or a dict with the same keys (``{"duration": 2, "road": {"kind": "curb", ...}}``).
        set: parameters over the scenario's, ``{"component:name": value}`` with component
            ``plant`` or ``controller``, parsed by the variable's declared type (``--set``).
        duration: seconds, replacing the scenario's (``--duration``).
        step: communication step in seconds (``--step``).
        algorithm: ``"sampled"``, ``"jacobi"`` or ``"gauss-seidel"`` (``--algorithm``).

    Returns:
        A ``Result``: ``measures`` (measures.json's dict), ``active`` and ``passive``
        DataFrames, ``log``.

    Raises:
        ScenarioError: an unknown scenario, a bad key or value, a bad argument.
        FmuError: an FMU that does not load or instantiate, or our FMUs that cannot be
            written to their cache folder.
        SimulationError: a run that stopped before its end; ``error.result`` holds what it
            made up to there.
    """
    assignments = _assignments(set)
    duration = _positive("duration", duration)
    step = _positive("step", step)
    if algorithm is not None and algorithm not in ALGORITHMS:
        raise ScenarioError(
            f"algorithm={algorithm!r}: expected one of {', '.join(ALGORITHMS)}"
        )
    source, fmt, name = _source(scenario)
    report, runs, failures = _native.run(
        source, fmt, name, assignments, duration, step, algorithm
    )
    result = Result(measures=json.loads(report))
    for label, columns, data, log, termination in runs:
        setattr(result, label, _frame(columns, data))
        result.log[label] = list(log)
        if termination is not None:
            result.terminations[label] = termination
    if failures:
        kinds = {"scenario": ScenarioError, "fmu": FmuError}
        error_type = kinds.get(failures[0][0], SimulationError)
        error = error_type("\n".join(message for _, message in failures))
        error.result = result
        raise error
    return result


def _grid(grid: Optional[Mapping[str, Sequence[Any]]]):
    if grid is None:
        grid = {}
    if not isinstance(grid, Mapping):
        raise ScenarioError(
            f"grid={grid!r}: expected a dict with 'classes', 'speeds' and 'thetas'"
        )
    unknown = sorted(k for k in grid if k not in DEFAULT_GRID)
    if unknown:
        raise ScenarioError(
            f"grid key {unknown[0]!r}: expected 'classes', 'speeds' or 'thetas'"
        )
    full = {k: list(grid.get(k, v)) for k, v in DEFAULT_GRID.items()}
    for c in full["classes"]:
        if not (isinstance(c, str) and len(c) == 1):
            raise ScenarioError(
                f"grid['classes'] item {c!r}: expected one letter of A, B, C, D, E, F, G, H"
            )
    for key in ("speeds", "thetas"):
        for v in full[key]:
            if not _is_number(v) or not math.isfinite(float(v)):
                raise ScenarioError(f"grid[{key!r}] item {v!r}: expected a finite number")
        full[key] = [float(v) for v in full[key]]
    for key, values in full.items():
        if not values:
            raise ScenarioError(f"grid[{key!r}]: needs at least one value")
    return full


def _table(csv_text: str):
    import pandas as pd

    # the CLI writes each number so that it reads back exactly, and pandas (>= 3 by default)
    # reads it back so
    frame = pd.read_csv(
        io.StringIO(csv_text),
        dtype={"class": str, "speed_m_s": float, "theta": float, "error": str},
        keep_default_na=False,
        na_values={c: [""] for c in SWEEP_COLUMNS if c not in ("class", "error")},
    )
    return frame


class _Progress:
    """A counter of finished runs on stderr: every run on a terminal, else every quarter."""

    def __init__(self, total: int, enabled: Union[bool, Callable[[int, int], Any]]):
        self.total, self.done, self.enabled = total, 0, enabled
        self.terminal = enabled is True and sys.stderr.isatty()

    def __call__(self) -> None:
        self.done += 1
        if callable(self.enabled):
            self.enabled(self.done, self.total)
            return
        if not self.enabled:
            return
        if self.terminal:
            end = "\n" if self.done == self.total else ""
            sys.stderr.write(f"\rsweep: {self.done}/{self.total} runs{end}")
        elif self.done == self.total or self.done % max(1, self.total // 4) == 0:
            sys.stderr.write(f"sweep: {self.done}/{self.total} runs\n")
        sys.stderr.flush()


def _sweep_runs(g, base: ScenarioLike, duration: Optional[float], strict: bool):
    """A checked grid's base scenario as TOML text (refused with the CLI's message), its roads
    (class, speed) and its points (class, speed, theta), in the CLI's order."""
    source, fmt, name = _source(base, "base")
    base_toml = _native.sweep_base(
        source, fmt, name, g["classes"], g["speeds"], g["thetas"], duration, bool(strict)
    )
    roads = [(c, v) for c in g["classes"] for v in g["speeds"]]
    points = [(c, v, th) for (c, v) in roads for th in g["thetas"]]
    return base_toml, roads, points


def sweep(
    grid: Optional[Mapping[str, Sequence[Any]]] = None,
    *,
    base: ScenarioLike = "iso8608-class-c",
    client: Any = None,
    progress: Union[bool, Callable[[int, int], Any]] = True,
    duration: Optional[float] = None,
    threads: int = 0,
    strict: bool = False,
):
    """Runs a grid as ``suspension sweep`` does: every ISO 8608 class x speed x true hydraulic
    scale theta on the base scenario (its duration, step, algorithm and parameters kept), one
    passive run per road, one active run per point.

    Args:
        grid: ``{"classes": [...], "speeds": [...], "thetas": [...]}``; a key left out takes
            the CLI's default (A-E, 10/20/30 m/s, 0.5/1/2).
        base: the base scenario, as ``run`` takes it.
        client: a ``dask.distributed.Client``: each run is a task on its cluster (the task
            carries the scenario's TOML text; workers need only this package). None: local
            threads, as the CLI runs.
        progress: a counter of finished runs on stderr; or a callable, called as
            ``progress(done, total)`` after each run.
        duration: seconds per run, replacing the base's (``--duration``).
        threads: without a client, the number of threads (0: all cores; ``--jobs``).
        strict: refuse the whole sweep, before its first run, when the plant refuses one of
            the thetas (as the CLI does); by default such a point is a row with its error.

    Returns:
        A DataFrame with sweep.csv's columns (``SWEEP_COLUMNS``), one row per point in the
        CLI's order (class, then speed, then theta). A failed run leaves its row's measures
        empty and its message in ``error``; the other rows complete.

    Raises:
        ScenarioError: a bad grid, base or argument (refused before the first run, with the
            CLI's message where the CLI refuses it too).
    """
    g = _grid(grid)
    duration = _positive("duration", duration)
    if not (isinstance(threads, numbers.Integral) and not isinstance(threads, bool) and threads >= 0):
        raise ScenarioError(f"threads={threads!r}: expected a whole number >= 0 (0: all cores)")
    base_toml, roads, points = _sweep_runs(g, base, duration, strict)
    tick = _Progress(len(roads) + len(points), progress)
    if client is None:
        csv_text, _wall, _threads = _native.sweep_threads(
            base_toml, g["classes"], g["speeds"], g["thetas"], int(threads), tick
        )
        return _table(csv_text)
    return _table(_on_cluster(client, base_toml, g, roads, points, tick))


def _on_cluster(client, base_toml, g, roads, points, tick, share_fmus: bool = True) -> str:
    from dask.distributed import as_completed

    from . import _dask

    sweep_id = _dask.new_sweep_id()
    plugin = None
    futures = []
    try:
        # each worker loads the FMUs once for the sweep (share_fmus=False: once per task, for
        # scripts/bench_dask.py's comparison)
        if share_fmus:
            plugin = _dask.register(client, sweep_id, base_toml)
        # pure=False: a run is not cached by its arguments; a lost worker's tasks are run
        # again by the scheduler (distributed.scheduler.allowed-failures times)
        passive = [
            client.submit(
                _dask.task, base_toml, c, v, None, plugin,
                pure=False, key=f"passive-{sweep_id}-{i}-{c}-{v}",
            )
            for i, (c, v) in enumerate(roads)
        ]
        active = [
            client.submit(
                _dask.task, base_toml, c, v, th, plugin,
                pure=False, key=f"active-{sweep_id}-{i}-{c}-{v}-{th}",
            )
            for i, (c, v, th) in enumerate(points)
        ]
        futures = passive + active
        results: Dict[str, bytes] = {}
        for future in as_completed(futures):
            try:
                results[future.key] = future.result()
            except Exception as e:  # a task that raised, or lost more than allowed-failures times
                results[future.key] = _native.sweep_failed(f"{type(e).__name__}: {e}")
            tick()
    except BaseException:
        # interrupted (Ctrl-C, a progress callback that raised): the runs left are not wanted
        try:
            client.cancel(futures)
        except Exception:
            pass  # the original exception is the one to see
        raise
    finally:
        _dask.unregister(client, plugin)
    return _native.sweep_table(
        g["classes"],
        g["speeds"],
        g["thetas"],
        [results[f.key] for f in passive],
        [results[f.key] for f in active],
    )
