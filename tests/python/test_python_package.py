"""The Python package `active_suspension` (python/, built by maturin and installed into .venv
by ./scripts/test) against the CLI `suspension` (target/release/suspension): the same
measures bit for bit, the same sweep rows on threads, on a Dask LocalCluster and in the CLI,
typed errors with the CLI's messages, a failed point as a row, a lost worker retried."""

import json
import math
import os
import signal
import subprocess
import sys
import time
import warnings

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import fmu_support as fs  # noqa: E402
from test_master import suspension  # noqa: E402,F401

REPO = os.path.normpath(os.path.join(HERE, "..", ".."))

try:
    import active_suspension as asp
except ImportError as e:  # pragma: no cover - scripts/test installs it
    if fs.fmu_required():
        raise
    pytest.skip(f"active_suspension is not installed ({e})", allow_module_level=True)

# The 12-point grid of issue 16, short runs: 2 classes x 2 speeds x 3 thetas, 16 runs of 1.5 s.
GRID = {"classes": ["A", "D"], "speeds": [10.0, 25.0], "thetas": [0.5, 1.0, 2.0]}
DURATION = 1.5


def report(msg: str):
    print(f"\n[python] {msg}", flush=True)


def cli(suspension, *args, cwd):
    return subprocess.run([suspension, *args], cwd=cwd, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as c, distributed.Client(c) as client:
        yield c, client


@pytest.fixture(scope="module")
def cli_sweep(suspension, tmp_path_factory):
    out = tmp_path_factory.mktemp("cli-sweep")
    res = cli(
        suspension, "sweep",
        "--classes", ",".join(GRID["classes"]),
        "--speeds", ",".join(str(v) for v in GRID["speeds"]),
        "--thetas", ",".join(str(v) for v in GRID["thetas"]),
        "--duration", str(DURATION), "--jobs", "2", "--out", str(out),
        cwd=str(out),
    )
    assert res.returncode == 0, res.stderr
    with open(out / "sweep.csv") as f:
        return asp._table(f.read())


def without_seconds(frame):
    return frame.drop(columns="seconds")


def test_run_equals_the_cli_measures_json_exactly(suspension, tmp_path):
    res = cli(suspension, "run", "paper-bump", "--no-plot", "--out", str(tmp_path), cwd=str(tmp_path))
    assert res.returncode == 0, res.stderr
    folder = tmp_path / "paper-bump"
    text = (folder / "measures.json").read_text()
    result = asp.run("paper-bump")
    assert result.measures == json.loads(text)
    # every float the same bit for bit: the same JSON text
    assert json.dumps(result.measures, indent=2) == text
    assert result.measures["active"]["rms_body_acceleration"] == pytest.approx(1.258, abs=5e-4)
    # the recordings and logs are the CLI's files
    import pandas as pd

    for label in ("active", "passive"):
        csv = pd.read_csv(folder / f"{label}.csv").set_index("time")
        frame = getattr(result, label)
        assert list(frame.columns) == list(csv.columns)
        assert frame.equals(csv), label
        assert result.log[label] == (folder / f"{label}.log").read_text().splitlines()
    report(
        f"run('paper-bump'): {len(result.measures['active'])} active and "
        f"{len(result.measures['passive'])} passive measures equal measures.json bit for bit; "
        f"active {result.active.shape}, passive {result.passive.shape} equal the CSVs"
    )


def test_run_takes_a_dict_and_the_overrides(suspension, tmp_path):
    scenario = {
        "name": "short-curb",
        "duration": 0.5,
        "road": {"kind": "curb", "height": 0.02, "start": 0.1},
    }
    path = tmp_path / "short-curb.toml"
    path.write_text('duration = 0.5\n[road]\nkind = "curb"\nheight = 0.02\nstart = 0.1\n')
    res = cli(
        suspension, "run", str(path), "--no-plot", "--out", str(tmp_path / "out"),
        "--set", "plant:sprung_mass=400", "--set", "controller:preset=tuned",
        "--step", "0.002", "--algorithm", "jacobi", cwd=str(tmp_path),
    )
    assert res.returncode == 0, res.stderr
    expected = json.loads((tmp_path / "out" / "short-curb" / "measures.json").read_text())
    overrides = dict(set={"plant:sprung_mass": 400, "controller:preset": "tuned"}, step=0.002,
                     algorithm="jacobi")
    assert asp.run(str(path), **overrides).measures == expected
    assert asp.run(scenario, **overrides).measures == expected
    assert expected["algorithm"] == "jacobi" and expected["step"] == 0.002


def test_bad_parameter_raises_scenario_error_with_the_cli_message(suspension, tmp_path):
    res = cli(suspension, "run", "paper-bump", "--set", "plant:sprung_mass=heavy", "--no-plot",
              "--out", str(tmp_path), cwd=str(tmp_path))
    assert res.returncode == 1
    message = res.stderr.strip().removeprefix("error: ")
    with pytest.raises(asp.ScenarioError) as e:
        asp.run("paper-bump", set={"plant:sprung_mass": "heavy"})
    assert str(e.value) == message
    assert "sprung_mass" in message
    # a parameter the plant does not have, and a scenario that does not exist
    res = cli(suspension, "run", "paper-bump", "--set", "plant:no_such=1", "--no-plot",
              "--out", str(tmp_path), cwd=str(tmp_path))
    with pytest.raises(asp.ScenarioError) as e:
        asp.run("paper-bump", set={"plant:no_such": 1})
    assert str(e.value) == res.stderr.strip().removeprefix("error: ")
    res = cli(suspension, "run", "no-such-road", "--no-plot", "--out", str(tmp_path), cwd=str(tmp_path))
    with pytest.raises(asp.ScenarioError) as e:
        asp.run("no-such-road")
    assert str(e.value) == res.stderr.strip().removeprefix("error: ")
    report(f"ScenarioError: {message}")


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(set={"sprung_mass": 400}), ["set key 'sprung_mass'", "component:name"]),
        (dict(set=["plant:sprung_mass=400"]), ["set=", "dict"]),
        (dict(duration=-1.0), ["duration=-1.0", "positive"]),
        (dict(duration=float("nan")), ["duration=nan", "finite"]),
        (dict(step=0), ["step=0", "positive"]),
        (dict(step=True), ["step=True", "number"]),
        (dict(algorithm="euler"), ["algorithm='euler'", "sampled, jacobi, gauss-seidel"]),
    ],
)
def test_bad_arguments_are_refused_before_running(kwargs, words):
    with pytest.raises(asp.ScenarioError) as e:
        asp.run("paper-bump", **kwargs)
    for w in words:
        assert w in str(e.value)


def test_fmu_error_for_an_fmu_that_does_not_load(tmp_path):
    broken = tmp_path / "broken.fmu"
    broken.write_bytes(b"not a zip")
    scenario = {"duration": 0.1, "road": {"kind": "curb", "height": 0.01}, "fmus": {"plant": str(broken)}}
    with pytest.raises(asp.FmuError) as e:
        asp.run(scenario)
    assert "broken.fmu" in str(e.value)


def test_fmus_that_cannot_be_written_are_an_fmu_error_from_fmu_dir_and_from_run(
    tmp_path, monkeypatch
):
    # a folder under a regular file cannot be made
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("SUSPENSION_FMU_DIR", str(blocker / "fmus"))
    with pytest.raises(asp.FmuError) as from_dir:
        asp.fmu_dir()
    with pytest.raises(asp.FmuError) as from_run:
        asp.run("paper-bump", duration=0.01)
    # a parameter set reads the FMU's description first, where the unwritten FMUs were a
    # SimulationError
    with pytest.raises(asp.FmuError) as from_set:
        asp.run("paper-bump", duration=0.01, set={"plant:sprung_mass": 300.0})
    for e in (from_dir, from_run, from_set):
        assert str(blocker) in str(e.value), str(e.value)


def test_sweep_on_threads_and_on_a_local_cluster_equal_the_cli(cli_sweep, cluster):
    _, client = cluster
    threads = asp.sweep(GRID, duration=DURATION, threads=2, progress=False)
    dask = asp.sweep(GRID, duration=DURATION, client=client, progress=False)
    assert list(threads.columns) == list(asp.SWEEP_COLUMNS) == list(cli_sweep.columns)
    assert len(threads) == 12
    assert (threads["error"] == "").all()
    assert without_seconds(threads).equals(without_seconds(cli_sweep))
    assert without_seconds(dask).equals(without_seconds(cli_sweep))
    report(
        "12-point sweep (16 runs of 1.5 s): threads, LocalCluster(2 processes) and the CLI "
        "give equal rows (every column but the wall time 'seconds')"
    )


def on_workers(client):
    """Each worker's sweep plugins, (FMUs loaded, runs served) by name. The probe is made
    here so that it travels by value (workers cannot import this test module)."""

    def plugins(dask_worker):
        from active_suspension import _dask

        return {
            # (False, 0) on a worker that has run no task of the sweep yet
            name: (plugin.fmus is not None and plugin.fmus.loaded,
                   0 if plugin.fmus is None else plugin.fmus.runs)
            for name, plugin in dask_worker.plugins.items()
            if name.startswith(_dask.PLUGIN_PREFIX)
        }

    return client.run(plugins)


def on_scheduler(client):
    """The sweeps' tasks the scheduler still holds."""

    def sweep_tasks(dask_scheduler):
        return [str(k) for k in dask_scheduler.tasks if str(k).startswith(("passive-", "active-"))]

    return client.run_on_scheduler(sweep_tasks)


def settled(probe, timeout=10.0):
    """probe() once it is empty, or its last value after `timeout` seconds (releases and
    removals reach the scheduler and workers asynchronously)."""
    deadline = time.monotonic() + timeout
    while True:
        value = probe()
        if not value or time.monotonic() > deadline:
            return value
        time.sleep(0.1)


def test_dask_workers_load_the_fmus_once_per_sweep_and_free_them_after(cluster, cli_sweep):
    _, client = cluster
    held = {}

    def at_the_last_run(done, total):
        # every task has returned; the sweep's plugin is still on the workers
        if done == total:
            held.update(on_workers(client))

    frame = asp.sweep(GRID, duration=DURATION, client=client, progress=at_the_last_run)
    assert without_seconds(frame).equals(without_seconds(cli_sweep))
    assert len(held) == 2, held
    names = {name for on_worker in held.values() for name in on_worker}
    assert len(names) == 1 and all(len(on_worker) == 1 for on_worker in held.values()), held
    (name,) = names
    # a worker that ran any of the sweep's runs loaded the FMUs, once
    assert all(on_worker[name][0] for on_worker in held.values() if on_worker[name][1]), held
    # the grid's 4 passive and 12 active runs, all on the FMUs the two workers loaded
    assert sum(on_worker[name][1] for on_worker in held.values()) == 16, held
    after = on_workers(client)
    assert all(on_worker == {} for on_worker in after.values()), after
    served = {worker: on_worker[name][1] for worker, on_worker in held.items()}
    report(f"Dask sweep: runs per worker on its one load of the FMUs {served}; plugin removed after")


def test_a_worker_lost_as_the_sweep_ends_keeps_every_row(cluster, cli_sweep):
    _, client = cluster
    killed = []

    def kill_at_the_last_run(done, total):
        # every row is in; the plugin's removal still has to reach this worker
        if done == total and not killed:
            worker = sorted(client.scheduler_info()["workers"])[0]
            pid = client.run(os.getpid, workers=[worker])[worker]
            killed.append(worker)
            os.kill(pid, signal.SIGKILL)

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        frame = asp.sweep(GRID, duration=DURATION, client=client, progress=kill_at_the_last_run)
    assert killed
    assert without_seconds(frame).equals(without_seconds(cli_sweep))
    client.wait_for_workers(2, timeout=60)
    # the restarted worker did not get the finished sweep's plugin, nor kept the other one
    left = settled(lambda: {w: p for w, p in on_workers(client).items() if p})
    assert left == {}, left
    said = [str(w.message) for w in caught if "active_suspension.sweep" in str(w.message)]
    report(f"worker killed after the last run: 12 rows equal the CLI's; warned: {said or 'nothing'}")


def test_an_interrupted_sweep_leaves_nothing_to_the_next_one(cluster, cli_sweep):
    _, client = cluster

    class Interrupt(Exception):
        pass

    def interrupt(done, total):
        raise Interrupt()

    # `interrupted` keeps the traceback, and with it the sweep's futures, as IPython does
    with pytest.raises(Interrupt) as interrupted:
        asp.sweep(GRID, duration=3.0, client=client, progress=interrupt)
    # the same grid at another duration: its own runs, not the interrupted sweep's
    frame = asp.sweep(GRID, duration=DURATION, client=client, progress=False)
    assert without_seconds(frame).equals(without_seconds(cli_sweep))
    assert settled(lambda: on_scheduler(client)) == []
    assert settled(lambda: {w: p for w, p in on_workers(client).items() if p}) == {}
    # the caller sees its own exception, not one of the cleanup's
    assert isinstance(interrupted.value, Interrupt)
    report("a sweep interrupted by its progress callback: its runs cancelled, the next sweep "
           "of the same grid gives its own rows")


def test_a_failing_point_is_a_row_with_its_error(cluster, cli_sweep):
    grid = dict(GRID, thetas=[0.5, 1.0, 2.0, 500.0])  # 500 is outside hydraulic_scale's range
    _, client = cluster
    for frame in (asp.sweep(grid, duration=DURATION, threads=2, progress=False),
                  asp.sweep(grid, duration=DURATION, client=client, progress=False)):
        assert len(frame) == 16
        failed = frame[frame["theta"] == 500.0]
        assert len(failed) == 4
        assert failed["error"].str.contains("hydraulic_scale").all()
        assert failed["rms_acc_active"].isna().all()
        good = frame[frame["theta"] != 500.0].reset_index(drop=True)
        assert (good["error"] == "").all()
        assert without_seconds(good).equals(without_seconds(cli_sweep))
    report(f"failed point's error: {failed['error'].iloc[0]}")
    with pytest.raises(asp.ScenarioError) as e:
        asp.sweep(grid, duration=DURATION, strict=True, progress=False)
    assert str(e.value).startswith("--thetas 500:")


def test_a_lost_worker_is_retried_and_every_row_completes(cluster, cli_sweep):
    _, client = cluster
    killed = []

    def kill_a_busy_worker(done, total):
        # after the first run: SIGKILL the process of a worker that has a task in hand (its
        # nanny starts a new one; the scheduler gives the lost tasks to the workers it has)
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            killed.append(busy[0])
            os.kill(pid, signal.SIGKILL)

    before = set(client.scheduler_info()["workers"])
    frame = asp.sweep(GRID, duration=DURATION, client=client, progress=kill_a_busy_worker)
    assert killed, "no busy worker was found to kill"
    assert len(frame) == 12
    assert (frame["error"] == "").all(), frame["error"].tolist()
    assert without_seconds(frame).equals(without_seconds(cli_sweep))
    client.wait_for_workers(2, timeout=60)
    after = set(client.scheduler_info()["workers"])
    assert killed[0] not in after and before != after
    report(f"worker {killed[0]} killed mid-sweep; its tasks retried, 12 rows equal the CLI's")


def test_sweep_arguments_are_checked():
    with pytest.raises(asp.ScenarioError, match="grid key 'theta'"):
        asp.sweep({"theta": [1.0]})
    with pytest.raises(asp.ScenarioError, match="expected one letter"):
        asp.sweep({"classes": ["AB"]})
    with pytest.raises(asp.ScenarioError, match="road.class"):
        asp.sweep({"classes": ["Z"], "speeds": [10.0], "thetas": [1.0]}, progress=False)
    with pytest.raises(asp.ScenarioError, match="duration=0"):
        asp.sweep(GRID, duration=0)


def test_the_gil_is_released_while_the_engine_runs():
    import threading
    import time

    ticks = []
    stop = threading.Event()

    def counter():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=counter)
    t.start()
    started = time.perf_counter()
    asp.run("paper-bump", duration=2.0)
    elapsed = time.perf_counter() - started
    stop.set()
    t.join()
    during = [x for x in ticks if started <= x <= started + elapsed]
    gaps = [b - a for a, b in zip(during, during[1:])]
    assert during and max(gaps) < 0.05, (len(during), max(gaps, default=math.inf))


def test_the_example_script_sweeps_and_draws_its_map(tmp_path):
    """examples/python_ratio_map.py as a user runs it (short runs): the 25-point map is drawn
    and its table printed."""
    out = tmp_path / "map.png"
    res = subprocess.run([sys.executable, os.path.join(REPO, "examples", "python_ratio_map.py"),
                          "--duration", "0.5", "--out", str(out)],
                         cwd=str(tmp_path), capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    with open(out, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    assert "rms_acc_ratio" in res.stdout and f"written: {out}" in res.stdout
