#!/usr/bin/env python3
"""The cost of a run against its number of communication steps, two ways, on this machine:
the duration varied at a 1 ms step (1 to 1000 s of paper-bump), and the step varied over a
10 s run (10 ms to 0.05 ms). Each point is the best of 3 runs of `suspension run paper-bump
--no-plot` (active and passive car, CSV every 1 s of simulated time so that writing is not
what is measured), minus the best of 3 runs of one step (loading and instantiating). Prints a
table and writes docs/figures/run-cost.png (log-log). Run from the repository with the venv of
./scripts/test, after `cargo build --release`: `.venv/bin/python scripts/bench_cost.py`."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
SUSPENSION = os.path.join(REPO, "target", "release", "suspension")
REPEATS = 3


def seconds(duration: float, step: float, out: str) -> float:
    """Best wall time of REPEATS runs."""
    interval = max(step, round(1.0 / step) * step) if duration >= 1.0 else step
    best = float("inf")
    for _ in range(REPEATS):
        started = time.perf_counter()
        subprocess.run([SUSPENSION, "run", "paper-bump", "--duration", repr(duration),
                        "--step", repr(step), "--output-interval", repr(interval), "--no-plot",
                        "--out", out], check=True, capture_output=True)
        best = min(best, time.perf_counter() - started)
    return best


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def main() -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    with tempfile.TemporaryDirectory() as out:
        fixed = seconds(1e-3, 1e-3, out)  # one step: load, instantiate, write, exit
        by_duration = []
        for duration in (1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0):
            s = seconds(duration, 1e-3, out)
            by_duration.append((round(duration / 1e-3), duration, 1e-3, s - fixed))
        by_step = []
        for step in (1e-2, 5e-3, 2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5):
            s = seconds(10.0, step, out)
            by_step.append((round(10.0 / step), 10.0, step, s - fixed))

    print(f"suspension run paper-bump (active + passive), best of {REPEATS}, minus the one-step run "
          f"({fixed * 1e3:.1f} ms: loading, instantiating, writing); {os.cpu_count()} cores, {cpu_name()}")
    print(f"{'steps':>9} {'duration [s]':>13} {'step [s]':>9} {'run [s]':>9} {'us/step':>9}")
    for rows in (by_duration, by_step):
        for steps, duration, step, s in rows:
            print(f"{steps:>9} {duration:>13g} {step:>9g} {s:>9.3f} {s / steps * 1e6:>9.2f}")

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for rows, label, marker in ((by_duration, "duration 1 .. 1000 s at a 1 ms step", "o"),
                                (by_step, "10 s at a step of 10 ms .. 0.05 ms", "s")):
        ax.loglog([r[0] for r in rows], [r[3] for r in rows], marker=marker, label=label)
    n = [by_duration[0][0], by_duration[-1][0]]
    per_step = by_duration[-1][3] / by_duration[-1][0]
    ax.loglog(n, [per_step * x for x in n], "k:", label=f"{per_step * 1e6:.1f} us x steps")
    ax.set_xlabel("communication steps")
    ax.set_ylabel("wall time of the run [s] (active + passive)")
    ax.set_title(f"Cost of a paper-bump run, {os.cpu_count()}-core {cpu_name()[:40]}", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(REPO, "docs", "figures", "run-cost.png")
    fig.savefig(path, dpi=110)
    print(f"written: {os.path.relpath(path, REPO)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
