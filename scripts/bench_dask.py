#!/usr/bin/env python3
"""What loading the FMUs once per Dask worker saves a sweep (prints a table).

The default grid (`suspension sweep`: 15 passive and 45 active runs of 10 s) through
`active_suspension.sweep` on a LocalCluster of two single-threaded worker processes, two
ways, interleaved in rounds:

1. per task: every run unzips and opens both FMUs again (what the package did before);
2. per worker: the sweep's worker plugin loads them once on each worker, and each run
   instantiates them (what `sweep(client=...)` does).

Every sweep gives the same rows (checked here, every column but the wall time). Run from the
repository with the venv of ./scripts/test: `.venv/bin/python scripts/bench_dask.py [rounds]`.
"""

from __future__ import annotations

import statistics
import sys
import time

import active_suspension as asp
import distributed


def sweep(client, share_fmus: bool):
    """One sweep of the default grid; (wall seconds, its table)."""
    g = asp._grid(None)
    base, roads, points = asp._sweep_runs(g, "iso8608-class-c", None, False)
    begun = time.perf_counter()
    csv_text = asp._on_cluster(client, base, g, roads, points, lambda: None, share_fmus)
    return time.perf_counter() - begun, asp._table(csv_text)


def main() -> None:
    rounds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, distributed.Client(cluster) as client:
        sweep(client, True)  # warm-up: workers import the package, the FMUs are written
        _, first = sweep(client, False)
        reference = first.drop(columns=["seconds"])
        times = {False: [], True: []}
        for r in range(rounds):
            # each way first in every other round, so that an order effect falls on both
            for share in (False, True) if r % 2 == 0 else (True, False):
                seconds, table = sweep(client, share)
                times[share].append(seconds)
                if not table.drop(columns=["seconds"]).equals(reference):
                    sys.exit(f"round {r + 1}: the rows differ from the first sweep's")
    per_task, per_worker = statistics.median(times[False]), statistics.median(times[True])
    print(f"default grid, 60 runs of 10 s, LocalCluster(2 processes x 1 thread), {rounds} rounds")
    print(f"{'FMUs loaded':<14} {'median [s]':>11} {'min [s]':>9} {'max [s]':>9}")
    for label, share in (("per task", False), ("per worker", True)):
        t = times[share]
        print(f"{label:<14} {statistics.median(t):>11.3f} {min(t):>9.3f} {max(t):>9.3f}")
    print(f"per task / per worker = {per_task / per_worker:.2f} (medians); rows equal")


if __name__ == "__main__":
    main()
