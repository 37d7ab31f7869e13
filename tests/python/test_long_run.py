"""Memory flat in the length of a run: the master streams its rows to disk, so a run of 1e7
communication steps (10 000 s at 1 ms) peaks at the same resident memory as one of 1e5 steps.
Each run's peak resident memory is read from /proc while it runs."""

from __future__ import annotations

import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
from test_master import report, suspension  # noqa: E402,F401

# what the allocator and page cache may add between two runs of one binary: far below the
# 10 MB a kept row of 20 columns costs every 50 000 steps
SLACK_KB = 4096


def measured(args, cwd):
    """Runs `args` (exit 0 expected); its peak resident set [KB] and stdout. The peak is the
    kernel's high-water mark of the process image (VmHWM in /proc/<pid>/status, which starts
    afresh at exec, unlike a forked child's ru_maxrss), read until the process ends."""
    child = subprocess.Popen(args, cwd=cwd, stdout=open(os.path.join(cwd, "stdout.txt"), "wb"),
                             stderr=subprocess.PIPE)
    peak = 0
    while child.poll() is None:
        try:
            with open(f"/proc/{child.pid}/status") as f:
                for line in f:
                    if line.startswith("VmHWM:"):
                        peak = max(peak, int(line.split()[1]))
        except (FileNotFoundError, ProcessLookupError):
            break
        time.sleep(0.02)
    stderr = child.communicate()[1].decode()
    assert child.returncode == 0, stderr
    assert peak > 0, "no VmHWM read"
    return peak, open(os.path.join(cwd, "stdout.txt")).read()


def test_a_ten_million_step_simulate_keeps_its_memory_flat(suspension, tmp_path):
    plant = fs.existing_fmu("QuarterCarPlant", "QUARTER_CAR_FMU")
    peaks = {}
    for stop in (100.0, 10_000.0):
        out = tmp_path / f"stop-{int(stop)}.csv"
        peaks[stop], stdout = measured(
            [suspension, "simulate", plant, "--stop-time", str(stop), "--step-size", "1e-3",
             "--output-interval", "1", "--output-file", str(out)], str(tmp_path))
        rows = sum(1 for _ in open(out)) - 1
        assert rows == int(stop) + 1, stdout
    report(f"simulate of the plant FMU at 1 ms: peak RSS {peaks[100.0]} KB for 1e5 steps, "
           f"{peaks[10_000.0]} KB for 1e7 steps")
    assert peaks[10_000.0] <= peaks[100.0] + SLACK_KB


def test_a_long_scenario_run_keeps_its_memory_flat(suspension, tmp_path):
    """`run` keeps a thinned copy for the figure (at most ~20 000 rows) and takes the measures
    row by row: 1e5 and 1e6 steps of the active and the passive car peak alike."""
    peaks = {}
    for duration in (100, 1000):
        work = tmp_path / str(duration)
        work.mkdir()
        peaks[duration], stdout = measured(
            [suspension, "run", "paper-bump", "--duration", str(duration),
             "--output-interval", "1", "--out", str(work)], str(work))
        assert "RMS body acceleration" in stdout
    report(f"run paper-bump: peak RSS {peaks[100]} KB for 1e5 steps, {peaks[1000]} KB for 1e6")
    assert peaks[1000] <= peaks[100] + SLACK_KB
