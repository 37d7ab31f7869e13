"""Self-checks of reference_controller.py against analytic facts (no FMU involved).

Run: cd /work/main && .venv/bin/python -m pytest -q tests/python/test_reference_controller.py
"""

from __future__ import annotations

import math
import pathlib
import sys

import numpy as np
import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

from reference_controller import (  # noqa: E402
    COMFORT,
    DEFAULTS,
    DESIGN_NAMES,
    OUTPUT_NAMES,
    ReferenceController,
    TUNED,
    sliding_matrix,
)

# The tuned design through the custom preset (custom.* start at the comfort values).
TUNED_AS_CUSTOM = {"preset": 3, **{f"custom.{k}": v for k, v in TUNED.items()}}

# Plant nominal values, spec section 2 (written again here on purpose).
MS, MU, KL, KN, CL, CS, CN, KT = 443.0, 40.0, 14671.0, 1.0e5, 100.0, 220.0, 41400.0, 124660.0
XB, KBS, A, ALPHA, BETA, GAMMA, PS = 0.08, 1.0e6, 3.35e-4, 4.515e13, 1.0, 1.545e9, 10342500.0
TAU, KV, X6MAX = 1.0 / 30.0, 1.0e-3, 0.01


def sgn(x):
    return float(np.sign(x))


def plant_accelerations(x, r, p):
    """Spec section 2 mechanics: returns (dx3/dt, dx4/dt) for the plant parameters p."""
    x1, x2, x3, x4, x5, _x6 = x
    d = x1 - x2
    dv = x4 - x3
    if d > p["xb"]:
        fstop = -p["kbs"] * (d - p["xb"])
    elif d < -p["xb"]:
        fstop = -p["kbs"] * (d + p["xb"])
    else:
        fstop = 0.0
    fp = (-p["Kl"] * d - p["Kn"] * d ** 3 + p["Cl"] * dv + p["Cs"] * abs(dv)
          + p["Cn"] * math.sqrt(abs(dv)) * sgn(dv) + fstop)
    a3 = (fp + p["A"] * x5) / p["Ms"]
    a4 = (-fp - p["Kt"] * (x2 - r) - p["A"] * x5) / p["Mu"]
    return a3, a4


PLANT = dict(Ms=MS, Mu=MU, Kl=KL, Kn=KN, Cl=CL, Cs=CS, Cn=CN, Kt=KT, xb=XB, kbs=KBS, A=A)


def q(x6, x5):
    dp = PS - sgn(x6) * x5
    return x6 * math.sqrt(abs(dp)) * sgn(dp)


# --------------------------------------------------------------------------- defaults / API

def test_defaults_cover_the_parameters():
    assert DEFAULTS["preset"] == 4  # comfort
    assert DEFAULTS["custom.surface_c1"] == 34490.0
    assert DEFAULTS["custom.switching_law"] == 2
    assert DEFAULTS["custom.equivalent_control_weight"] == 0.0
    assert DEFAULTS["nominal.spool_time_constant"] == pytest.approx(1.0 / 30.0, rel=1e-15)
    assert DEFAULTS["rules.count"] == 3
    assert [DEFAULTS[f"rule[{i}].centre"] for i in range(1, 8)] == \
        [-0.08, 0.0, 0.08, 0.16, 0.24, 0.32, 0.4]
    assert len(DEFAULTS) == 55


def test_output_and_design_names():
    c = ReferenceController()
    out = c.outputs((0.0,) * 6)
    assert set(out) == set(OUTPUT_NAMES)
    assert len(out) == 20
    assert set(c.design) == set(DESIGN_NAMES)
    assert isinstance(out["saturation.current"], bool)
    assert isinstance(c.design["design.surface_stable"], bool)
    assert isinstance(c.design["design.switching_law"], int)
    assert c.v_cf == 0.0 and c.theta_hat == 0.5


def test_presets_in_effect():
    t = ReferenceController({"preset": 1, "custom.surface_c1": 5.0})  # ignored: preset tuned
    assert t.design["design.surface_c1"] == 291.13
    assert t.design["design.switching_law"] == 2
    assert t.design["design.limit_current"] is True
    assert t.design["design.equivalent_control_weight"] == 1.0
    assert t.design["design.cancel_sqrt_damper"] is True
    p = ReferenceController({"preset": 2})
    d = p.design
    assert (d["design.surface_c1"], d["design.surface_c2"], d["design.surface_c3"]) == (1, 6, 8)
    assert d["design.reaching_gain"] == 1.0 and d["design.switching_law"] == 1
    assert d["design.boundary_layer"] == 0.5 and d["design.spool_lag_gain"] == 400.0
    assert d["design.current_limit"] == 20.0
    assert not any(d[f"design.{k}"] for k in ("cancel_sqrt_damper", "compensate_spool_lag",
                                              "limit_current", "freeze_on_saturation"))
    assert (d["design.estimate_min"], d["design.estimate_max"]) == (0.1, 10.0)
    assert d["design.equivalent_control_weight"] == 1.0
    c = ReferenceController({"preset": 3, "custom.reaching_gain": 70.0,
                             "custom.switching_law": 1, "custom.equivalent_control_weight": 0.25})
    assert c.design["design.reaching_gain"] == 70.0
    assert c.design["design.switching_law"] == 1
    assert c.design["design.equivalent_control_weight"] == 0.25
    assert c.design["design.surface_c3"] == 221.25  # custom.* start at comfort
    assert c.eta == 0.25


def test_comfort_is_the_default_and_the_spec_table():
    """spec section 3, Presets, column `comfort` (written out here again from the spec)."""
    for c in (ReferenceController(), ReferenceController({"preset": 4}),
              ReferenceController({"preset": "comfort"})):
        d = c.design
        assert (d["design.surface_c1"], d["design.surface_c2"], d["design.surface_c3"]) == \
            (34490.0, -40294.0, 221.25)
        assert d["design.reaching_gain"] == 1435.0
        assert d["design.switching_law"] == 2 and d["design.boundary_layer"] == 4.353
        assert d["design.equivalent_control_weight"] == 0.0
        assert d["design.cancel_sqrt_damper"] is False
        assert d["design.compensate_spool_lag"] is True and d["design.spool_lag_gain"] == 400.0
        assert d["design.limit_current"] is True and d["design.current_limit"] == 20.0
        assert d["design.freeze_on_saturation"] is True
        assert (d["design.estimate_min"], d["design.estimate_max"]) == (0.3, 3.0)
        assert (c.eps, c.rho, c.omega_f, c.theta_hat) == (150.0, 1e14, 300.0, 0.5)
    # the custom.* start values are the comfort column
    assert {k: DEFAULTS[f"custom.{k}"] for k in COMFORT} == COMFORT
    same = ReferenceController({"preset": 3})
    assert {k: v for k, v in same.design.items()} == ReferenceController().design


def test_comfort_design_figures():
    """spec section 3: comfort poles -2286 and -0.67 +- 14.9j, reaching margin 1435 - 50.8,
    (M_s M_u / (c3 M_u - M_s)) W = 3025 N below the 3118 N force limit."""
    c = ReferenceController()
    p = _poles(c)
    assert p[0].real == pytest.approx(-0.67, abs=0.005)
    assert p[0].imag == pytest.approx(14.9, abs=0.05)
    assert p[1] == p[0].conjugate()
    assert p[2].real == pytest.approx(-2286.0, abs=0.5) and p[2].imag == 0.0
    assert c.design["design.surface_stable"] is True
    roots = np.roots([221.25 * MU - MS, 34490.0 * MU + 40294.0 * MS, 221.25 * KT, 34490.0 * KT])
    assert np.allclose(np.sort_complex(roots), np.sort_complex(np.array(p)), rtol=1e-10)
    req = KT * 0.0163 / MU
    assert c.design["design.reaching_margin"] == pytest.approx(1435.0 - req, rel=1e-14)
    bound = MS * MU / (221.25 * MU - MS) * 1435.0
    assert bound == pytest.approx(3025.0, abs=1.0)
    assert bound < 0.9 * PS * A == pytest.approx(3118.0, abs=1.0)
    # inside the layer the force command is bounded by that figure plus the passive terms:
    # with d = dv = 0 (no passive terms) and s far outside the layer, |F| = bound exactly
    for sign in (1.0, -1.0):
        out = c.outputs((sign * 0.01, sign * 0.01, 0.0, 0.0, 0.0, 0.0))  # d = 0, s = 0.01 (c1 + c2)
        assert abs(out["sliding.switching"]) == 1.0
        assert out["force.command"] == pytest.approx(-sign * np.sign(34490.0 - 40294.0) * bound,
                                                     rel=1e-13)
        assert not out["saturation.pressure_command"]


def test_comfort_linear_law_inside_the_layer():
    """spec section 3: with eta = 0 and no damper cancellation the law inside the boundary
    layer is approximately F = -2.40e7 d + 4.03e6 x2 - 1.54e5 x3 N. Central differences of
    force.command at rest against those slopes (3 significant figures as printed; the
    x1/x2 slopes include the linear spring K_l = 14671 of the rule consequent, which is 0.06 %
    of 2.4e7, below the printed precision)."""
    c = ReferenceController()
    h = {0: 1e-7, 1: 1e-7, 2: 1e-6, 3: 1e-6}
    slope = []
    for i in range(4):
        xp, xm = [0.0] * 6, [0.0] * 6
        xp[i], xm[i] = h[i], -h[i]
        slope.append((c.outputs(xp)["force.command"] - c.outputs(xm)["force.command"])
                     / (2 * h[i]))
    dF_dd = slope[0]  # x1 enters only through d (and s)
    dF_dx2 = slope[1] + slope[0]  # F(d, x2): dF/dx2|_x1 = -dF/dd + dF/dx2|_d
    assert dF_dd == pytest.approx(-2.40e7, rel=2.5e-3)
    assert dF_dx2 == pytest.approx(4.03e6, rel=2.5e-3)
    # x3 enters s (c3) and dv (C_l, C_s |dv|: asymmetric, so a central difference sees C_l)
    assert slope[2] == pytest.approx(-1.54e5, rel=2.5e-3)


# --------------------------------------------------------------------------- design

def test_design_poles_match_characteristic_polynomial():
    rng = np.random.default_rng(1)
    for _ in range(50):
        c1, c2, c3 = rng.uniform(-300, 300, 3)
        ms, mu, kt = rng.uniform(100, 600), rng.uniform(10, 80), rng.uniform(5e4, 2e5)
        if abs(c3 * mu - ms) < 1.0:
            continue
        ev = np.sort_complex(np.linalg.eigvals(sliding_matrix(c1, c2, c3, ms, mu, kt)))
        roots = np.sort_complex(np.roots([c3 * mu - ms, c1 * mu - c2 * ms, c3 * kt, c1 * kt]))
        scale = max(1.0, np.max(np.abs(roots)))
        assert np.max(np.abs(ev - roots)) < 1e-8 * scale


def _poles(c):
    return [complex(c.design[f"design.pole[{i}].real"], c.design[f"design.pole[{i}].imaginary"])
            for i in range(1, 4)]


def test_design_paper_and_tuned_figures():
    paper = ReferenceController({"preset": 2})
    p = _poles(paper)
    assert [z.real for z in p] == pytest.approx([80.10, -0.125, -101.26], abs=0.01)
    assert all(z.imag == 0.0 for z in p)
    assert paper.design["design.surface_stable"] is False
    req = KT * 0.0163 / MU
    assert paper.design["design.required_reaching_gain"] == pytest.approx(req, rel=1e-14)
    assert paper.design["design.reaching_margin"] == pytest.approx(1.0 - req, rel=1e-14)
    assert req == pytest.approx(50.8, abs=0.01)

    tuned = ReferenceController({"preset": 1})
    t = _poles(tuned)
    assert t[0].real == pytest.approx(-6.28, abs=0.01) and t[0].imag == 0.0
    assert t[1].real == pytest.approx(-30.0, abs=0.01)
    assert t[1].imag == pytest.approx(51.96, abs=0.01)
    assert t[2].real == pytest.approx(-30.0, abs=0.01)
    assert t[2].imag == pytest.approx(-51.96, abs=0.01)
    assert tuned.design["design.surface_stable"] is True
    assert tuned.design["design.reaching_margin"] == pytest.approx(60.0 - req, rel=1e-14)
    # same ordered set as numpy.roots of the spec's polynomial
    c1, c2, c3 = 291.13, -213.78, 51.19
    roots = np.roots([c3 * MU - MS, c1 * MU - c2 * MS, c3 * KT, c1 * KT])
    assert np.allclose(np.sort_complex(roots), np.sort_complex(np.array(t)), rtol=1e-10)


def test_design_degenerate_surface():
    with pytest.raises(ValueError):
        ReferenceController({"preset": 3, "custom.surface_c3": 10.0,
                             "nominal.sprung_mass": 400.0, "nominal.unsprung_mass": 40.0})


# --------------------------------------------------------------------------- rules

def test_weights_partition_and_centres():
    rng = np.random.default_rng(2)
    for R in range(1, 8):
        c = ReferenceController({"rules.count": R})
        centres = [DEFAULTS[f"rule[{i}].centre"] for i in range(1, R + 1)]
        for d in np.concatenate([rng.uniform(-0.3, 0.6, 200), centres]):
            lam = c.weights(float(d))
            assert sum(lam) == pytest.approx(1.0, abs=1e-15)
            assert all(l >= 0.0 for l in lam)
            assert all(l == 0.0 for l in lam[R:])
        for i, di in enumerate(centres):
            lam = c.weights(di)
            assert lam[i] == 1.0
        out = c.outputs((0.5, 0.5 - centres[-1], 0, 0, 0, 0))
        assert out[f"rule[{R}].weight"] == 1.0


def test_weights_default_shape():
    c = ReferenceController()
    assert c.weights(-0.5)[:3] == [1.0, 0.0, 0.0]
    assert c.weights(0.5)[:3] == [0.0, 0.0, 1.0]
    assert c.weights(-0.02)[:3] == pytest.approx([0.25, 0.75, 0.0])
    assert c.weights(0.06)[:3] == pytest.approx([0.0, 0.25, 0.75])
    one = ReferenceController({"rules.count": 1})
    assert one.weights(123.0) == [1.0] + [0.0] * 6


def test_rule_slopes_use_linearisation_deflection():
    # at a rule centre only that rule acts; its slope uses linearisation_deflection
    par = {**TUNED_AS_CUSTOM, "rule[3].linearisation_deflection": 0.05,
           "custom.cancel_sqrt_damper": False}
    c = ReferenceController(par)
    x = (0.05 + 0.08, 0.05, 0.0, 0.0, 0.0, 0.0)  # d = 0.08 = centre 3, x3 = x4 = 0
    out = c.outputs(x)
    d, x2 = 0.08, 0.05
    s = 291.13 * x[0] - 213.78 * x2
    sigma = max(-1.0, min(1.0, s / 0.5))
    k3 = KL + 3 * KN * 0.05 ** 2
    force = k3 * d - (MS * MU / (51.19 * MU - MS)) * (-(KT / MU) * x2 + 60.0 * sigma)
    vc = max(-0.9 * PS, min(0.9 * PS, force / A))
    assert out["pressure.command"] == pytest.approx(vc, rel=1e-13)
    assert out["force.command"] == pytest.approx(A * vc, rel=1e-13)


# --------------------------------------------------------------------------- outer loop

def test_switching_functions():
    sign = ReferenceController({"preset": 2})
    assert sign.outputs((0.0,) * 6)["sliding.switching"] == 0.0
    assert sign.outputs((1e-9, 0, 0, 0, 0, 0))["sliding.switching"] == 1.0
    assert sign.outputs((-1e-9, 0, 0, 0, 0, 0))["sliding.switching"] == -1.0
    bl = ReferenceController({"preset": 1})
    # s = c3 x3 + x4
    assert bl.outputs((0, 0, 0, 0.2, 0, 0))["sliding.switching"] == pytest.approx(0.4)
    assert bl.outputs((0, 0, 0, 3.0, 0, 0))["sliding.switching"] == 1.0
    assert bl.outputs((0, 0, 0, -3.0, 0, 0))["sliding.switching"] == -1.0
    s = bl.outputs((0.01, -0.02, 0.3, -0.4, 0, 0))["sliding.surface"]
    assert s == pytest.approx(291.13 * 0.01 + 213.78 * 0.02 + 51.19 * 0.3 - 0.4, rel=1e-14)


@pytest.mark.parametrize("law", [1, 2])
def test_sliding_derivative_with_cancellation(law):
    """K_n = 0, cancel_sqrt_damper, x5 = v_c: ds/dt = K_t r / M_u - W sigma."""
    c = ReferenceController({**TUNED_AS_CUSTOM, "custom.switching_law": law,
                             "nominal.spring_cubic_stiffness": 0.0})
    plant = dict(PLANT, Kn=0.0)
    rng = np.random.default_rng(3 + law)
    checked = 0
    for _ in range(400):
        x1, x2 = rng.uniform(-0.05, 0.05, 2)
        if abs(x1 - x2) > XB:
            continue
        x3, x4 = rng.uniform(-1.0, 1.0, 2) * 10.0 ** rng.uniform(-4, 0, 2)
        r = rng.uniform(-0.03, 0.03)
        out = c.outputs((x1, x2, x3, x4, 0.0, 0.0))
        if out["saturation.pressure_command"]:
            continue
        vc = out["pressure.command"]
        a3, a4 = plant_accelerations((x1, x2, x3, x4, vc, 0.0), r, plant)
        dsdt = 291.13 * x3 - 213.78 * x4 + 51.19 * a3 + a4
        expected = KT * r / MU - 60.0 * out["sliding.switching"]
        assert dsdt == pytest.approx(expected, rel=1e-9, abs=1e-9 * abs(KT * 0.03 / MU))
        checked += 1
    assert checked > 100


@pytest.mark.parametrize("eta", [0.0, 0.3, 1.0])
def test_sliding_derivative_with_equivalent_control_weight(eta):
    """The law with weight eta, passive terms cancelled (K_n = 0, cancel_sqrt_damper), x5 = v_c:
    ds/dt = (1 - eta) (c1 x3 + c2 x4 - K_t x2 / M_u) + K_t r / M_u - W sigma, for the tuned and
    the comfort surfaces (derived by hand from spec sections 2 and 3)."""
    for design in (TUNED, COMFORT):
        par = {"preset": 3, **{f"custom.{k}": v for k, v in design.items()},
               "custom.cancel_sqrt_damper": True, "custom.equivalent_control_weight": eta,
               "nominal.spring_cubic_stiffness": 0.0}
        c = ReferenceController(par)
        c1, c2, c3, W = (design[k] for k in ("surface_c1", "surface_c2", "surface_c3",
                                             "reaching_gain"))
        plant = dict(PLANT, Kn=0.0)
        rng = np.random.default_rng(int(eta * 10) + 7)
        checked = 0
        for _ in range(600):
            x1, x2 = rng.uniform(-0.05, 0.05, 2) * 10.0 ** rng.uniform(-4, 0)
            if abs(x1 - x2) > XB:
                continue
            x3, x4 = rng.uniform(-1.0, 1.0, 2) * 10.0 ** rng.uniform(-4, 0, 2)
            r = rng.uniform(-0.03, 0.03)
            out = c.outputs((x1, x2, x3, x4, 0.0, 0.0))
            if out["saturation.pressure_command"]:
                continue
            vc = out["pressure.command"]
            a3, a4 = plant_accelerations((x1, x2, x3, x4, vc, 0.0), r, plant)
            dsdt = c1 * x3 + c2 * x4 + c3 * a3 + a4
            expected = ((1.0 - eta) * (c1 * x3 + c2 * x4 - KT * x2 / MU) + KT * r / MU
                        - W * out["sliding.switching"])
            scale = abs(c1 * x3) + abs(c2 * x4) + abs(KT * x2 / MU) + KT * 0.03 / MU + W
            assert dsdt == pytest.approx(expected, rel=1e-9, abs=1e-11 * scale)
            checked += 1
        assert checked > 50, (design["surface_c1"], checked)


def test_equivalent_control_weight_enters_linearly():
    """force.command(eta) = force.command(0) - eta (M_s M_u / D)(c1 x3 + c2 x4 - K_t x2 / M_u)
    when no clip binds (D = c3 M_u - M_s)."""
    rng = np.random.default_rng(8)
    base = {"preset": 3, "command_filter.bandwidth": 300.0}
    c0 = ReferenceController({**base, "custom.equivalent_control_weight": 0.0})
    checked = 0
    for _ in range(300):
        x = (rng.normal(0, 1e-4), rng.normal(0, 1e-4), rng.normal(0, 1e-3), rng.normal(0, 1e-3),
             0.0, 0.0)
        eta = float(rng.uniform(0, 1))
        ce = ReferenceController({**base, "custom.equivalent_control_weight": eta})
        f0, fe = c0.outputs(x), ce.outputs(x)
        if f0["saturation.pressure_command"] or fe["saturation.pressure_command"]:
            continue
        k = MS * MU / (221.25 * MU - MS)
        eq = 34490.0 * x[2] - 40294.0 * x[3] - KT * x[1] / MU
        assert fe["force.command"] == pytest.approx(f0["force.command"] - eta * k * eq,
                                                    rel=1e-10, abs=1e-9)
        checked += 1
    assert checked > 100


# --------------------------------------------------------------------------- inner loop

def _random_inner_state(rng):
    x1, x2 = rng.uniform(-0.03, 0.03, 2)
    x3, x4 = rng.uniform(-0.05, 0.05, 2)
    x5 = rng.uniform(-0.8, 0.8) * PS
    return [x1, x2, x3, x4, x5]


@pytest.mark.parametrize("preset", [1, 2, 4])
def test_ideal_spool_realises_the_flow_law(preset):
    """x6 = x6_d (not clipped): gamma q(x6, x5) = beta x5 + alpha A (x3-x4) + (dv_cf - eps e)/th."""
    rng = np.random.default_rng(10 + preset)
    checked = 0
    for _ in range(400):
        c = ReferenceController({"preset": preset})
        c.v_cf = rng.uniform(-0.8, 0.8) * PS
        c.theta_hat = rng.uniform(c.theta_min, c.theta_max)
        x = _random_inner_state(rng)
        out0 = c.outputs(x + [0.0])
        x6 = out0["spool.command"]
        if out0["saturation.spool_command"]:
            continue
        out = c.outputs(x + [x6])  # x6_d does not depend on x6
        assert out["spool.command"] == x6
        x5, x3, x4 = x[4], x[2], x[3]
        lhs = GAMMA * q(x6, x5)
        rhs = (BETA * x5 + ALPHA * A * (x3 - x4)
               + (out["pressure.command_rate"] - 150.0 * out["pressure.tracking_error"])
               / c.theta_hat)
        assert lhs == pytest.approx(rhs, rel=1e-10, abs=1e-6)
        # u: without compensation x6_d/k; with compensation and x6 = x6_d also x6_d/k
        if not out["saturation.current"]:
            assert out["valve.current"] == pytest.approx(x6 / KV, rel=1e-12, abs=1e-12)
        checked += 1
    assert checked > 100


def test_spool_lag_compensation_formula():
    c = ReferenceController()
    x = (0.0, 0.0, 0.0, 0.0, 1.0e6, 0.0)
    x6d = c.outputs(x)["spool.command"]
    for x6 in (0.0, 1e-4, -2e-3, 0.03):
        out = c.outputs(x[:5] + (x6,))
        x6c = max(-X6MAX, min(X6MAX, x6))
        u = (x6c + TAU * 400.0 * (x6d - x6c)) / KV
        assert out["valve.current"] == pytest.approx(max(-20.0, min(20.0, u)), rel=1e-13)
        assert out["saturation.current"] == (abs(u) > 20.0)


def test_saturation_flags_and_clips():
    c = ReferenceController({"command_override.enabled": True,
                             "command_override.pressure": 2.0 * PS})
    out = c.outputs((0.0,) * 6)
    assert out["pressure.command"] == 0.9 * PS
    assert out["saturation.pressure_command"] is True
    assert out["force.command"] == A * 0.9 * PS
    assert out["saturation.spool_command"] is False
    # x5 just below P_s: the 1e3 Pa floor under the square root is active, x6_d is clipped,
    # and the compensated current (x6 = 0: tau k6 x6_max / k = 133 mA) is clipped
    out = c.outputs((0.0, 0.0, 0.0, 0.0, PS - 500.0, 0.0))
    w = (BETA * (PS - 500.0) + (300.0 * 0.9 * PS - 150.0 * (PS - 500.0)) / 0.5) / GAMMA
    assert w / math.sqrt(1e3) > X6MAX
    assert out["spool.command"] == X6MAX and out["saturation.spool_command"] is True
    assert out["valve.current"] == 20.0 and out["saturation.current"] is True
    ok = ReferenceController({"command_override.enabled": True,
                              "command_override.pressure": 0.9 * PS})
    assert ok.outputs((0.0,) * 6)["saturation.pressure_command"] is False
    paper = ReferenceController({"preset": 2, "command_override.enabled": True,
                                 "command_override.pressure": 2.0 * PS})
    out = paper.outputs((0.0, 0.0, 0.0, 0.0, PS - 500.0, 0.0))
    assert out["saturation.spool_command"] is True
    assert out["saturation.current"] is False
    assert out["valve.current"] == pytest.approx(X6MAX / KV)


# --------------------------------------------------------------------------- advance

def test_advance_command_filter_is_exponential():
    rng = np.random.default_rng(20)
    c = ReferenceController({"preset": 2})
    for _ in range(30):
        x = tuple(_random_inner_state(rng) + [rng.uniform(-0.01, 0.01)])
        h = float(rng.choice([1e-4, 1e-3, 5e-3, 0.02]))
        v0 = c.v_cf
        vc = c.outputs(x)["pressure.command"]
        c.advance(x, h)
        exact = vc + (v0 - vc) * math.exp(-300.0 * h)
        assert c.v_cf == pytest.approx(exact, rel=1e-10, abs=1e-9 * PS * 1e-3)


def _theta_integral(x5, vc, v0, t, omega=300.0):
    """int_0^t (x5 - v_cf(s)) ds with v_cf(s) = vc + (v0 - vc) exp(-omega s)."""
    return (x5 - vc) * t - (v0 - vc) * (1.0 - math.exp(-omega * t)) / omega


def _override(p, **extra):
    par = {"preset": 2, "command_override.enabled": True, "command_override.pressure": p}
    par.update(extra)
    return ReferenceController(par)


def test_advance_estimate_free():
    c = _override(3.0e6, **{"adaptation.rho": 1e16})
    c.v_cf = 1.0e6
    x = (0.0, 0.0, 0.01, -0.02, 2.0e6, 1e-3)
    x5 = x[4]
    phi_m = -BETA * x5 - ALPHA * A * (x[2] - x[3]) + GAMMA * q(x[5], x5)
    th0 = c.theta_hat
    h = 0.01
    c.advance(x, h)
    expected = th0 + phi_m / 1e16 * _theta_integral(x5, 3.0e6, 1.0e6, h)
    assert 0.1 < expected < 10.0
    assert c.theta_hat == pytest.approx(expected, rel=1e-10)


def test_advance_projection_pin_and_release():
    """theta_hat hits theta_max while e > 0, stays there, and leaves it when e changes sign."""
    rho = 1e13
    c = _override(3.0e6, **{"adaptation.rho": rho, "adaptation.initial_estimate": 9.9})
    c.v_cf = 0.0
    x = (0.0, 0.0, 0.0, 0.0, 2.0e6, 2e-3)
    x5 = x[4]
    phi_m = -BETA * x5 + GAMMA * q(x[5], x5)
    assert phi_m > 0
    vc, v0, omega = 3.0e6, 0.0, 300.0
    t_star = -math.log((x5 - vc) / (v0 - vc)) / omega  # e = 0
    # free rise reaches 10 before t_star?
    assert 9.9 + phi_m / rho * _theta_integral(x5, vc, v0, t_star) > 10.0
    h = t_star + 0.001
    c.advance(x, h)
    # after t_star, theta decreases from theta_max by the integral of e
    v_star = x5
    expected = 10.0 + phi_m / rho * _theta_integral(x5, vc, v_star, h - t_star)
    assert 0.1 < expected < 10.0
    assert c.theta_hat == pytest.approx(expected, rel=1e-10)
    # hitting the lower bound and staying there
    c2 = _override(-3.0e6, **{"adaptation.rho": 1e10, "adaptation.initial_estimate": 0.2})
    c2.v_cf = 0.0
    c2.advance((0.0, 0.0, 0.0, 0.0, -1.0e6, 2e-3), 0.001)  # e < 0 throughout, phi_m > 0
    assert c2.theta_hat == 0.1


def test_advance_pinned_at_start_then_released():
    rho = 1e13
    c = _override(3.0e6, **{"adaptation.rho": rho, "adaptation.initial_estimate": 10.0})
    c.v_cf = 0.0
    x = (0.0, 0.0, 0.0, 0.0, 2.0e6, 2e-3)
    x5 = x[4]
    phi_m = -BETA * x5 + GAMMA * q(x[5], x5)
    t_star = -math.log((x5 - 3.0e6) / (0.0 - 3.0e6)) / 300.0
    h = t_star + 0.001
    c.advance(x, h)
    expected = 10.0 + phi_m / rho * _theta_integral(x5, 3.0e6, x5, h - t_star)
    assert 0.1 < expected < 10.0
    assert c.theta_hat == pytest.approx(expected, rel=1e-10)


def test_advance_freeze_on_saturation():
    c = ReferenceController({"command_override.enabled": True,
                             "command_override.pressure": 2.0 * PS})
    x = (0.0, 0.0, 0.0, 0.0, 1.0e6, 1e-3)
    assert c.outputs(x)["saturation.pressure_command"]
    c.advance(x, 1e-3)
    assert c.theta_hat == 0.5
    assert c.v_cf == pytest.approx(0.9 * PS * (1.0 - math.exp(-0.3)), rel=1e-10)
    # no freeze in the paper preset: theta_hat moves
    p = ReferenceController({"preset": 2, "command_override.enabled": True,
                             "command_override.pressure": 2.0 * PS, "adaptation.rho": 1e12})
    p.advance(x, 1e-3)
    assert p.theta_hat != 0.5


def test_advance_zero_step_and_negative_step():
    c = ReferenceController()
    c.advance((0.0, 0.0, 0.0, 0.0, 1e6, 1e-3), 0.0)
    assert c.v_cf == 0.0 and c.theta_hat == 0.5
    with pytest.raises(ValueError):
        c.advance((0.0,) * 6, -1e-3)


@pytest.mark.parametrize("preset,rho", [(1, 1e11), (2, 1e10), (2, 1e14), (4, 1e11)])
def test_estimate_stays_within_bounds_in_long_random_run(preset, rho):
    rng = np.random.default_rng(30 + preset)
    c = ReferenceController({"preset": preset, "adaptation.rho": rho})
    lo, hi = c.theta_min, c.theta_max
    seen_bounds = set()
    for _ in range(1500):
        x = (rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.5, 0.5),
             rng.uniform(-0.5, 0.5), rng.uniform(-1.0, 1.0) * PS, rng.uniform(-0.012, 0.012))
        c.advance(x, float(rng.choice([1e-4, 1e-3, 3e-3])))
        assert lo <= c.theta_hat <= hi
        out = c.outputs(x)
        assert out["adaptation.estimate"] == c.theta_hat
        assert abs(out["pressure.command"]) <= 0.9 * PS
        assert abs(out["spool.command"]) <= X6MAX
        if c.theta_hat in (lo, hi):
            seen_bounds.add(c.theta_hat)
    if rho <= 1e11:
        assert seen_bounds  # the projection was exercised


# --------------------------------------------------------------------------- validation

@pytest.mark.parametrize("params", [
    {"preset": 3, "custom.estimate_min": 2.0, "custom.estimate_max": 1.0},
    {"adaptation.initial_estimate": 5.0},
    {"adaptation.initial_estimate": 0.2},
    {"nominal.sprung_mass": 0.0},
    {"nominal.unsprung_mass": -1.0},
    {"preset": 3, "custom.boundary_layer": 0.0},
    {"command_filter.bandwidth": 0.0},
    {"adaptation.rho": -1.0},
    {"nominal.valve_gain": 0.0},
    {"nominal.piston_area": 0.0},
    {"nominal.flow_gain": 0.0},
    {"nominal.supply_pressure": 0.0},
    {"rules.count": 0},
    {"rules.count": 8},
    {"rule[2].centre": -0.08},
    {"rules.count": 5, "rule[5].centre": 0.1},
    {"preset": 5},
    {"preset": 0},
    {"preset": 3, "custom.switching_law": 3},
    {"preset": 3, "custom.equivalent_control_weight": 1.5},
    {"preset": 3, "custom.equivalent_control_weight": -0.1},
    {"no.such.parameter": 1.0},
])
def test_invalid_parameters(params):
    with pytest.raises(ValueError):
        ReferenceController(params)


def test_valid_edge_parameters():
    ReferenceController({"rules.count": 2, "rule[3].centre": -5.0})  # rule 3 unused
    ReferenceController({"adaptation.initial_estimate": 3.0})
    ReferenceController({"preset": 2, "adaptation.initial_estimate": 0.1})
    ReferenceController({"preset": 3, "custom.equivalent_control_weight": 1.0})
    ReferenceController({"preset": 3, "custom.equivalent_control_weight": 0.0})
    # an out-of-range custom value does not matter while another preset is in effect
    ReferenceController({"preset": 1, "custom.equivalent_control_weight": 1.5})


def _projected_exact(th0, v0, vc, x5, phi_m, rho, h, lo, hi, omega=300.0):
    """Exact projected solution over one held step (test-side analytic expectation).

    v_cf is monotone towards v_c, so e = x5 - v_cf changes sign at most once, at t_star; on each
    side of t_star theta_hat is monotone, and the projected solution of a monotone piece is the
    clipped free solution.
    """
    def integral(v_start, t):
        return (x5 - vc) * t - (v_start - vc) * (1.0 - math.exp(-omega * t)) / omega

    pieces = [(v0, h)]
    if (x5 - v0) * (x5 - vc) < 0.0:  # x5 strictly between v0 and vc
        t_star = -math.log((x5 - vc) / (v0 - vc)) / omega
        if t_star < h:
            pieces = [(v0, t_star), (x5, h - t_star)]
    th = th0
    for v_start, dt in pieces:
        th = min(hi, max(lo, th + phi_m / rho * integral(v_start, dt)))
    return th


def test_advance_projection_random_against_exact():
    rng = np.random.default_rng(40)
    hits = 0
    for _ in range(300):
        rho = 10.0 ** rng.uniform(11, 14)
        vc = rng.uniform(-0.9, 0.9) * PS
        c = _override(vc, **{"adaptation.rho": rho})
        c.v_cf = rng.uniform(-0.9, 0.9) * PS
        c.theta_hat = float(rng.choice([0.1, 10.0, rng.uniform(0.1, 10.0)]))
        x = (0.0, 0.0, rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2),
             rng.uniform(-0.9, 0.9) * PS, rng.uniform(-0.01, 0.01))
        x5 = x[4]
        phi_m = -BETA * x5 - ALPHA * A * (x[2] - x[3]) + GAMMA * q(x[5], x5)
        h = float(rng.choice([1e-4, 1e-3, 5e-3, 2e-2]))
        expected = _projected_exact(c.theta_hat, c.v_cf, vc, x5, phi_m, rho, h, 0.1, 10.0)
        c.advance(x, h)
        assert c.theta_hat == pytest.approx(expected, rel=1e-9, abs=1e-12)
        hits += expected in (0.1, 10.0)
    assert hits > 30
