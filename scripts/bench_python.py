#!/usr/bin/env python3
"""A 200-run sweep three ways, side by side in one run on this machine (prints a table):

1. `active_suspension.sweep(client=...)` on a LocalCluster of 2 worker processes, 1 thread
   each (the Rust engine in every task);
2. the CLI, `suspension sweep --jobs 2` (the same engine on 2 threads);
3. the same 200 runs as fmpy FMU2Slave loops (sampled-data scheme, same FMUs), submitted to the
   same cluster, each fed the road the Rust run saw.

Grid: ISO 8608 classes A-E x 10/15/20/25/30 m/s x theta 0.5 .. 2 (7 values), 5 s at 1 ms:
25 passive runs (one per road) and 175 active ones. Run from the repository with the venv of
./scripts/test: `.venv/bin/python scripts/bench_python.py` (after `cargo build --release`).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
CLASSES = ["A", "B", "C", "D", "E"]
SPEEDS = [10.0, 15.0, 20.0, 25.0, 30.0]
THETAS = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
DURATION = 5.0
STEP = 1e-3
STATES = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
          "actuator.pressure", "valve.position")

_extracted = {}  # per worker process: FMU path -> (unzip dir, model description)


def _fmu(path):
    from fmpy import extract, read_model_description

    if path not in _extracted:
        _extracted[path] = (extract(path), read_model_description(path))
    return _extracted[path]


def fmpy_run(plant_path, controller_path, road, theta):
    """One run as an fmpy FMU2Slave loop: the sampled-data scheme of the master (road set,
    controller inputs <- plant states, plant current <- controller, then both step). theta None:
    the passive plant. Returns the RMS body acceleration over t_1 .. t_N."""
    from fmpy.fmi2 import FMU2Slave

    def slave(path, name):
        unzipped, md = _fmu(path)
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate(loggingOn=False)
        return s, {v.name: v.valueReference for v in md.modelVariables}

    plant, pv = slave(plant_path, "plant")
    active = theta is not None
    ctrl, cv = slave(controller_path, "controller") if active else (None, None)
    n = len(road) - 1
    stop = n * STEP
    states_out = [pv[s] for s in STATES]
    try:
        for s in (plant, ctrl) if active else (plant,):
            s.setupExperiment(startTime=0.0, stopTime=stop)
            s.enterInitializationMode()
        plant.setBoolean([pv["actuator_enabled"]], [active])
        if active:
            plant.setReal([pv["hydraulic_scale"]], [theta])
            states_in = [cv[s] for s in STATES]
        for s in (plant, ctrl) if active else (plant,):
            s.exitInitializationMode()
        acc = []
        for k in range(n + 1):
            t = min(k * STEP, stop)
            plant.setReal([pv["road.elevation"]], [float(road[k])])
            if active:
                ctrl.setReal(states_in, plant.getReal(states_out))
                plant.setReal([pv["valve.current"]], ctrl.getReal([cv["valve.current"]]))
            if k > 0:
                acc.append(plant.getReal([pv["body.acceleration"]])[0])
            if k == n:
                break
            h = min((k + 1) * STEP, stop) - t
            if active:
                ctrl.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            plant.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        for s in (plant, ctrl) if active else (plant,):
            s.terminate()
    finally:
        for s in (plant, ctrl) if active else (plant,):
            s.freeInstance()
    return float(np.sqrt(np.mean(np.square(acc))))


def main():
    import active_suspension as asp
    from dask.distributed import Client, LocalCluster

    grid = {"classes": CLASSES, "speeds": SPEEDS, "thetas": THETAS}
    runs = len(CLASSES) * len(SPEEDS) * (len(THETAS) + 1)
    suspension = os.path.join(REPO, "target", "release", "suspension")
    plant = os.path.join(asp.fmu_dir(), "QuarterCarPlant.fmu")
    controller = os.path.join(asp.fmu_dir(), "FuzzySmcController.fmu")

    # the roads, from the Rust runs (outside the timings)
    roads = {}
    for c in CLASSES:
        for v in SPEEDS:
            r = asp.run({"duration": DURATION, "step": STEP, "active": False,
                         "road": {"kind": "iso8608", "class": c, "speed": v, "seed": 1}})
            roads[(c, v)] = r.passive["road.elevation"].to_numpy()

    with tempfile.TemporaryDirectory() as out:
        started = time.perf_counter()
        subprocess.run([suspension, "sweep", "--classes", ",".join(CLASSES),
                        "--speeds", ",".join(str(v) for v in SPEEDS),
                        "--thetas", ",".join(str(t) for t in THETAS),
                        "--duration", str(DURATION), "--jobs", "2", "--out", out],
                       check=True, capture_output=True)
        cli_s = time.perf_counter() - started

    started = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    client.run(asp.fmu_dir)  # each worker writes its FMUs once, outside the timings
    cluster_s = time.perf_counter() - started
    try:
        started = time.perf_counter()
        table = asp.sweep(grid, base="iso8608-class-c", client=client, progress=False,
                          duration=DURATION)
        dask_s = time.perf_counter() - started

        started = time.perf_counter()
        futures = {}
        for c in CLASSES:
            for v in SPEEDS:
                road = client.scatter(roads[(c, v)])
                futures[(c, v, None)] = client.submit(fmpy_run, plant, controller, road, None,
                                                      pure=False)
                for th in THETAS:
                    futures[(c, v, th)] = client.submit(fmpy_run, plant, controller, road, th,
                                                        pure=False)
        fmpy_rms = {key: f.result() for key, f in futures.items()}
        fmpy_s = time.perf_counter() - started
    finally:
        client.close()
        cluster.close()

    # the same runs, the same FMUs: fmpy's RMS against the Rust sweep's
    worst = 0.0
    for _, row in table.iterrows():
        key = (row["class"], float(row["speed_m_s"]))
        for theta, column in ((float(row["theta"]), "rms_acc_active"), (None, "rms_acc_passive")):
            ours = fmpy_rms[key + (theta,)]
            worst = max(worst, abs(ours - row[column]) / row[column])
    cpu = os.cpu_count()
    print()
    print(f"{runs} runs of {DURATION:g} s at {STEP * 1e3:g} ms (ISO 8608 {CLASSES[0]}-{CLASSES[-1]} x "
          f"{len(SPEEDS)} speeds x {len(THETAS)} thetas + passive), {cpu} cores")
    print(f"{'path':<58} {'wall [s]':>9} {'ms/run':>8} {'/ CLI':>7}")
    for label, s in [("CLI: suspension sweep --jobs 2 (threads)", cli_s),
                     ("active_suspension.sweep(client=LocalCluster 2x1)", dask_s),
                     ("fmpy FMU2Slave loops on the same LocalCluster", fmpy_s)]:
        print(f"{label:<58} {s:>9.2f} {s / runs * 1e3:>8.1f} {s / cli_s:>7.2f}")
    print(f"LocalCluster start (not in the figures): {cluster_s:.2f} s")
    print(f"fmpy / Rust on the cluster: {fmpy_s / dask_s:.1f}x; fmpy's RMS body acceleration "
          f"vs the Rust sweep's: worst relative difference {worst:.1e}")
    print("BENCH_JSON " + json.dumps({"runs": runs, "cli_s": cli_s, "dask_s": dask_s,
                                      "fmpy_s": fmpy_s, "cluster_s": cluster_s,
                                      "worst_rms_difference": worst}))


if __name__ == "__main__":
    sys.exit(main())
