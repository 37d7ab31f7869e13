"""A second conformance checker besides fmpy's validator: fmu-manipulation-toolbox's
`fmutool -input X.fmu -check` (generic conformity and semantic checks against FMI 2.0)."""

import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402


@pytest.mark.parametrize("model,env", [("QuarterCarPlant", "QUARTER_CAR_FMU"),
                                       ("FuzzySmcController", "FUZZY_SMC_FMU"),
                                       ("SuspensionMeasures", "SUSPENSION_MEASURES_FMU")])
def test_fmutool_check_finds_no_error(model, env):
    path = fs.existing_fmu(model, env)
    fmutool = os.path.join(os.path.dirname(sys.executable), "fmutool")
    res = subprocess.run([fmutool, "-input", path, "-check"], capture_output=True, text=True,
                         timeout=300)
    text = res.stdout + res.stderr
    print(f"\n[fmutool] {model}:\n{text}")
    assert res.returncode == 0, text
    assert "compliant with FMI-2.0" in text and "No semantic error" in text, text
    assert not any(line.startswith(("ERROR", "WARNING")) or "| ERROR" in line
                   for line in text.splitlines()), text
