#!/usr/bin/env python3
"""Whether a sweep's threads scale as well as the machine lets them (prints a table).

The default grid (`suspension sweep`, 60 runs of 10 s) three ways, interleaved in rounds:

1. one process, one thread, alone (`--jobs 1`);
2. two such processes started together: what two cores give to two programs that share
   nothing (no allocator, no cache lines, no progress bar, no files);
3. one process, two threads (`--jobs 2`).

The speed-up of 3 over 1 is what `--measure-speedup` reports. The "machine" speed-up,
2 x (1) / mean of (2), is the same figure for two independent programs. When the two agree,
whatever keeps the threads short of 2.0 is the machine (other tenants, clock, shared cache),
not shared state in the sweep.

Run from the repository: `python3 scripts/bench_sweep.py [rounds]` (builds the release CLI).
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
CLI = os.path.join(REPO, "target", "release", "suspension")


def start(jobs: int, out: str) -> subprocess.Popen:
    return subprocess.Popen(
        [CLI, "sweep", "--jobs", str(jobs), "--out", out],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )


def finish(p: subprocess.Popen) -> None:
    _, err = p.communicate()
    if p.returncode != 0:
        sys.exit(f"suspension sweep failed ({p.returncode}): {err.decode().strip()}")


def timed(*jobs: int) -> list[float]:
    """Starts one process per entry of `jobs` at once; the wall time of each."""
    with tempfile.TemporaryDirectory() as tmp:
        begun = time.perf_counter()
        procs = [start(j, os.path.join(tmp, str(i))) for i, j in enumerate(jobs)]
        ended = [0.0] * len(procs)

        def wait(i: int) -> None:
            procs[i].wait()
            ended[i] = time.perf_counter() - begun

        waiters = [threading.Thread(target=wait, args=(i,)) for i in range(len(procs))]
        for w in waiters:
            w.start()
        for w in waiters:
            w.join()
        for p in procs:
            finish(p)
        return ended


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    if rounds < 1:
        sys.exit("rounds: must be at least 1")
    subprocess.run(
        ["cargo", "build", "--release", "--locked", "--quiet"], cwd=REPO, check=True
    )
    # the FMUs are written to their cache folder on first use: not inside a timed run
    timed(2)
    rows = []
    for _ in range(rounds):
        alone = timed(1)[0]
        pair = timed(1, 1)
        threads = timed(2)[0]
        rows.append((alone, pair, threads))
    print(f"default sweep grid (60 runs of 10 s), {rounds} interleaved rounds, {os.cpu_count()} cores")
    print(f"{'round':>5} {'1 thread':>9} {'2 processes':>14} {'2 threads':>10} {'machine x':>10} {'threads x':>10}")
    machine, ours = [], []
    for i, (alone, pair, threads) in enumerate(rows, 1):
        m = 2 * alone / statistics.mean(pair)
        t = alone / threads
        machine.append(m)
        ours.append(t)
        both = f"{pair[0]:.2f} {pair[1]:.2f}"
        print(f"{i:>5} {alone:>9.2f} {both:>14} {threads:>10.2f} {m:>10.2f} {t:>10.2f}")
    print(
        f"median speed-up: two independent processes {statistics.median(machine):.2f}, "
        f"two threads of one sweep {statistics.median(ours):.2f}"
    )


if __name__ == "__main__":
    main()
