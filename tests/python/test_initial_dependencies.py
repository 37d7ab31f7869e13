"""ModelStructure/InitialUnknowns of the three FMUs against the running FMUs.

A master that builds an initialisation graph (OMSimulator does) takes an initial unknown
without `dependencies` to depend on every known, which turns plant -> controller -> plant into
an algebraic loop of size 7. Each FMU therefore declares its initial dependencies. Here every
input and every parameter is perturbed alone during initialisation mode (initial_dependencies.py)
at several operating points, and:

- nothing moves that is not declared (a missing declaration would let a master read a stale
  value);
- every declared dependency of a Real on an input is seen to act (inputs are what a master wires, so an
  extra one would invent a loop); declared parameter dependencies are a superset of what the
  points reach, and the share seen is reported;
- the plant's initial unknowns do not depend on its valve current, so the closed loop has no
  algebraic loop at initialisation.
"""

from __future__ import annotations

import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
import initial_dependencies as idp  # noqa: E402

X = {"body.position": 1e-4, "wheel.position": -5e-5, "body.velocity": 2e-4,
     "wheel.velocity": -3e-4, "actuator.pressure": 2e5, "valve.position": 5e-4}
SEVEN_RULES = {"rules.count": 7,
               **{f"rule[{i + 1}].centre": c
                  for i, c in enumerate((-0.12, -0.08, -0.04, 0.0, 0.04, 0.08, 0.12))},
               **{f"rule[{i + 1}].linearisation_deflection": c
                  for i, c in enumerate((-0.1, -0.07, -0.03, 0.01, 0.03, 0.07, 0.1))}}
LARGE = {"body.position": -0.1, "wheel.position": 0.05, "body.velocity": 0.5,
         "wheel.velocity": -0.5, "actuator.pressure": 2e6, "valve.position": 5e-3}

CONFIGURATIONS = {
    "QuarterCarPlant": [
        # beyond the travel limit, everything moving, actuator pressurised
        {"initial_body_position": 0.1, "initial_wheel_position": 0.01,
         "initial_body_velocity": 0.3, "initial_wheel_velocity": -0.2,
         "initial_pressure": 1e6, "initial_spool_position": 0.001, "road.elevation": 0.005},
        # the road far below the wheel: off the road at the start
        {"road.elevation": -0.1},
        {"actuator_enabled": False, "initial_body_position": 0.1, "initial_body_velocity": 0.3},
    ],
    "FuzzySmcController": [
        X,
        {"preset": 1, **{k: v * 10 for k, v in X.items() if k != "actuator.pressure"},
         "actuator.pressure": 2e5},
        {"preset": 2, **X},
        {"preset": 3, "custom.equivalent_control_weight": 0.5, "custom.cancel_sqrt_damper": True,
         **SEVEN_RULES, **X},
        {"preset": 3, "custom.equivalent_control_weight": 0.5, **SEVEN_RULES, **LARGE},
        # deflections between the outer rules' centres, so that rules 6 and 7 carry weight
        {"preset": 3, **SEVEN_RULES, **X, "body.position": 0.06},
        {"preset": 3, **SEVEN_RULES, **X, "body.position": 0.1},
        {"preset": 3, "custom.compensate_spool_lag": False, "custom.limit_current": False,
         "custom.switching_law": 1, **X},
        {"command_override.enabled": True, "command_override.pressure": 1e5, **X},
    ],
    "SuspensionMeasures": [
        {"body.acceleration": 1.0, "body.position": 0.01, "suspension.deflection": 0.002,
         "tyre.deflection": 0.003, "actuator.force": 100.0, "valve.current": 2.0,
         "adaptation.estimate": 0.9, "tyre.dynamic_load_ratio": 0.2,
         "suspension.travel_ratio": 0.1},
    ],
}


def report(msg: str):
    print(f"\n[initial dependencies] {msg}", flush=True)


ENV_VARS = {"QuarterCarPlant": "QUARTER_CAR_FMU", "FuzzySmcController": "FUZZY_SMC_FMU",
            "SuspensionMeasures": "SUSPENSION_MEASURES_FMU"}


@pytest.fixture(scope="module", params=list(CONFIGURATIONS))
def probed(request, tmp_path_factory):
    name = request.param
    path = fs.existing_fmu(name, ENV_VARS[name])
    env = fs.extracted(path, str(tmp_path_factory.mktemp(name)))
    md = env["md"]
    observed = idp.union(idp.observe(env, c) for c in CONFIGURATIONS[name])
    return name, md, idp.declared(md), observed


def test_every_initial_unknown_declares_its_dependencies(probed):
    name, md, declared, _ = probed
    missing = [u.variable.name for u in md.initialUnknowns if u.dependencies is None]
    assert missing == [], (name, missing)


def test_nothing_moves_that_is_not_declared(probed):
    name, _, declared, observed = probed
    undeclared = {k: sorted(v - declared[k]) for k, v in observed.items() if v - declared[k]}
    assert undeclared == {}, (name, undeclared)


def test_declared_input_dependencies_are_exactly_the_observed_ones(probed):
    name, md, declared, observed = probed
    inputs = {v.name for v in md.modelVariables if v.causality == "input"}
    flags = {v.name for v in md.modelVariables if v.type == "Boolean"}
    for unknown, deps in declared.items():
        if unknown in flags:
            # a flag flips only at its threshold, which a small perturbation rarely crosses
            continue
        assert deps & inputs == observed[unknown] & inputs, (name, unknown)
    seen = sum(len(v) for v in observed.values())
    total = sum(len(v) for v in declared.values())
    report(f"{name}: {seen} of {total} declared dependencies seen to act at "
           f"{len(CONFIGURATIONS[name])} operating points; none undeclared")


def test_no_algebraic_loop_at_initialisation(tmp_path):
    plant = fs.extracted(fs.existing_fmu("QuarterCarPlant", ENV_VARS["QuarterCarPlant"]), str(tmp_path / "p"))
    deps = idp.declared(plant["md"])
    assert all("valve.current" not in d for d in deps.values()), deps
