"""Every command written in a fenced block of README.md and docs/*.md runs as written and exits
0. `cargo run --release -- X` and `suspension X` run the built master; `.venv/bin/python` the
test venv; Python blocks run in the venv. They run in a scratch folder holding what the pages
assume exists: `target/` (the packaged FMUs), the venv, `road.csv` and `system-road.csv`
(documented next to the commands), and the C oscillator's `Oscillator.ssp` with `force.csv`
(docs/ssp.md). The few commands that cannot run here are listed in ELSEWHERE with where they
are exercised; a new command that neither runs nor is listed fails the test."""

from __future__ import annotations

import glob
import os
import re
import shlex
import subprocess
import sys
import zipfile

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

from test_master import REPO, oscillator_fmu, report, suspension  # noqa: E402,F401
from test_ssp import FOREIGN_SSD  # noqa: E402

ELSEWHERE = {
    "./scripts/test": "this suite itself",
    "cargo install --locked --path .": "scripts/test, step 'Installed CLI' (cargo install from a copy of the tree)",
    "python -m venv .venv && .venv/bin/pip install maturin==1.16.0 pandas numpy": "scripts/test, step 'Python package' (the venv from tests/python/requirements.txt)",
    "cd python && ../.venv/bin/maturin build --release --locked --out ../target/wheels && cd ..": "scripts/test, step 'Python package'",
    ".venv/bin/pip install target/wheels/active_suspension-*.whl": "scripts/test, step 'Python package'",
    "OMSimulator target/fmu/ActiveSuspension.ssp --stopTime=10": "OMSimulator is not installable here (its PyPI package downloads binaries at install)",
}
PYTHON_ELSEWHERE = {
    "from OMSimulator import OMSimulator": "OMSimulator, as above",
}


def pages():
    return [os.path.join(REPO, "README.md")] + sorted(glob.glob(os.path.join(REPO, "docs", "*.md")))


def blocks():
    """(page, language, text) of every fenced block."""
    found = []
    for page in pages():
        text = open(page, encoding="utf-8").read()
        for m in re.finditer(r"^```(\w*)\n(.*?)^```", text, re.S | re.M):
            found.append((os.path.relpath(page, REPO), m.group(1), m.group(2)))
    return found


def shell_commands():
    """(page, command) of every line of the sh blocks, comments dropped."""
    out = []
    for page, language, text in blocks():
        if language not in ("sh", "bash", "shell"):
            continue
        for line in text.splitlines():
            command = re.split(r"\s+#\s", line, maxsplit=1)[0].strip()
            if command and not command.startswith("#"):
                out.append((page, command))
    return out


def python_blocks():
    return [(page, text) for page, language, text in blocks() if language == "python"]


@pytest.fixture(scope="module")
def scratch(tmp_path_factory, suspension, oscillator_fmu):
    work = tmp_path_factory.mktemp("doc-commands")
    os.symlink(os.path.join(REPO, "target"), work / "target")
    os.symlink(os.path.join(REPO, ".venv"), work / ".venv")
    (work / "road.csv").write_text("time,road.elevation\n0,0\n1,0\n1.01,0.02\n10,0.02\n")
    (work / "system-road.csv").write_text("time,road_elevation\n0,0\n1,0\n1.01,0.02\n10,0.02\n")
    ssd = FOREIGN_SSD.format(
        system_input='\n      <ssd:Connector name="f" kind="input"><ssc:Real/></ssd:Connector>',
        input_connection='\n      <ssd:Connection startConnector="f" endElement="osc" endConnector="f"/>')
    with zipfile.ZipFile(work / "Oscillator.ssp", "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(oscillator_fmu, "resources/Oscillator.fmu")
    (work / "force.csv").write_text("time,f\n0,15\n10,15\n")
    bin_dir = work / "bin"
    bin_dir.mkdir()
    os.symlink(suspension, bin_dir / "suspension")
    return work


def test_the_pages_hold_commands():
    commands = shell_commands()
    assert len(commands) >= 20, commands
    assert any(c == "cargo run --release -- run paper-bump" for _, c in commands)


@pytest.mark.parametrize("page,command", shell_commands(), ids=lambda x: x if len(x) < 60 else x[:60])
def test_documented_command_runs(scratch, page, command):
    if command in ELSEWHERE:
        pytest.skip(f"{page}: `{command}` runs elsewhere: {ELSEWHERE[command]}")
    words = shlex.split(command)
    if words[:4] == ["cargo", "run", "--release", "--"]:
        command = "suspension " + command.split(" -- ", 1)[1].strip()
    elif words[0] not in ("suspension", ".venv/bin/python"):
        pytest.fail(f"{page}: `{command}` is neither run here nor listed in ELSEWHERE")
    env = dict(os.environ, PATH=f"{scratch / 'bin'}{os.pathsep}{os.environ['PATH']}")
    res = subprocess.run(["bash", "-c", command], cwd=scratch, env=env, capture_output=True,
                         text=True, timeout=900)
    assert res.returncode == 0, f"{page}: `{command}` exited {res.returncode}:\n{res.stderr}"
    report(f"{page}: `{command}` ok")


@pytest.mark.parametrize("page,code", python_blocks(), ids=lambda x: x.splitlines()[0][:50])
def test_documented_python_runs(scratch, page, code):
    first = code.splitlines()[0]
    if first in PYTHON_ELSEWHERE:
        pytest.skip(f"{page}: runs elsewhere: {PYTHON_ELSEWHERE[first]}")
    res = subprocess.run([os.path.join(REPO, ".venv", "bin", "python"), "-c", code], cwd=scratch,
                         capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, f"{page}: the block starting `{first}` failed:\n{res.stderr}"
