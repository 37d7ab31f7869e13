"""QuarterCarPlant with unilateral tyre contact (docs/model.md) against the independent
reference (reference_plant.py, LSODA with the lift-off / touch-down switches located as events),
on a road that throws the wheel off: a 9 cm drop.

    F_t = max(K_t (r - x2), -(M_s + M_u) g)   tyre_lift_off = true (default)
    F_t = K_t (r - x2)                        tyre_lift_off = false

Road: r = 0 until 0.5 s, then down by 9 cm along a 4 ms ramp, then flat (sampled at the
communication points and held over each step, as the FMU is given it). The static tyre
compression is (M_s + M_u) g / K_t = 38 mm, so the road drops away from under the wheel; the
car falls, lands and, because the passive suspension is almost locked by its square-root damper
and the body-on-tyre bounce is lightly damped, keeps hopping (four flights in 2 s).

Independent expectations besides the reference:
- while the wheel is off the road the tyre force is the constant -(M_s + M_u) g, so the total
  momentum M_s x3 + M_u x4 falls at exactly (M_s + M_u) g (free fall of the centre of mass);
- the linear tyre (tyre_lift_off = false) pulls the wheel down instead: a load ratio below -1.

Run: .venv/bin/python -m pytest -q -s tests/python/test_tyre_lift_off.py
"""

from __future__ import annotations

import os
import re
import sys
import time

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import fmu_support as fs  # noqa: E402
import reference_plant as rp  # noqa: E402

# spec section 2 (written again here on purpose)
G = 9.80665
MS, MU, KT = 443.0, 40.0, 124660.0
W = (MS + MU) * G  # static tyre load [N]

DROP_T0, DROP_DEPTH, DROP_RAMP = 0.5, 0.09, 0.004
STOP = 2.0
POSITION_BOUND = 1e-5  # m, at every communication point (the brief's bound)
OUTPUTS = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
           "tyre.dynamic_load_ratio", "tyre.deflection")


def report(msg: str):
    print(f"\n[tyre lift-off] {msg}", flush=True)


def drop_road(t):
    t = np.asarray(t, dtype=float)
    return np.where(t < DROP_T0, 0.0, -DROP_DEPTH * np.minimum((t - DROP_T0) / DROP_RAMP, 1.0))


def held_road(r):
    """The road held over the step that ends at each communication point (r_0 at t_0)."""
    r = np.asarray(r, dtype=float)
    return np.concatenate([[r[0]], r[:-1]])


@pytest.fixture(scope="module")
def plant_env(tmp_path_factory):
    return fs.extracted(fs.existing_fmu("QuarterCarPlant", "QUARTER_CAR_FMU"),
                        str(tmp_path_factory.mktemp("plant_lift_off")))


def run_plant(env, t, r, params):
    """FMU2Slave loop: r_k set at t_k, raw fmi2DoStep(t_k, h), outputs read after the step.
    Returns the outputs at t[0..N], every doStep status and the non-call log messages."""
    s = fs.Session(env, "plant", log_size=None)
    try:
        categories = [c.name for c in env["md"].logCategories if c.name != "logCalls"]
        s.fmu.setDebugLogging(True, categories)
        s.fmu.setupExperiment(startTime=float(t[0]))
        s.set(params)
        s.fmu.enterInitializationMode()
        s.fmu.exitInitializationMode()
        vr_out = s.vr(OUTPUTS)
        vr_in = s.vr(["road.elevation", "valve.current"])
        Y = np.empty((len(t), len(OUTPUTS)))
        Y[0] = s.fmu.getReal(vr_out)
        statuses = []
        for k in range(len(t) - 1):
            s.fmu.setReal(vr_in, [float(r[k]), 0.0])
            status = fs.do_step_status(s.fmu, t[k], t[k + 1] - t[k])
            statuses.append(status)
            assert status <= 1, (f"doStep at t = {t[k]}: {fs.FMI2_STATUS_NAMES.get(status)}\n"
                                 + s.log_text())
            Y[k + 1] = s.fmu.getReal(vr_out)
        messages = [m for m in s.messages if m[1] != "logCalls"]
    finally:
        s.close()
    out = {n: Y[:, i] for i, n in enumerate(OUTPUTS)}
    out["statuses"] = np.array(statuses)
    out["messages"] = messages
    return out


def reference(t, r, lift_off, **kw):
    return rp.simulate(t, r, None, rp.PlantParams(actuator_enabled=False, tyre_lift_off=lift_off),
                       **kw)


def airborne_mask(ref, R, margin_m):
    """Communication points where the reference's wheel is off the road by more than margin_m
    beyond the lift-off point (K_t (r - x2) < -(M_s + M_u) g - K_t margin_m), and those on the
    road by more than margin_m."""
    g = KT * (R - ref["wheel.position"]) + W
    return g < -KT * margin_m, g > KT * margin_m


# --------------------------------------------------------------------------------------------
# the reference itself
# --------------------------------------------------------------------------------------------
def test_reference_contact_events_self_agreement():
    """LSODA with the Hermite-checked, event-located switches (the primary method) against
    Radau with the switches as solve_ivp terminal events and the spool as a state (a different
    method and event logic), and against LSODA at rtol 1e-12 / atol x 0.1."""
    t = rp.time_grid(1.2, 1e-3)
    r = drop_road(t)
    t0 = time.perf_counter()
    a = reference(t, r, True)
    t1 = time.perf_counter()
    b = reference(t, r, True, method="radau")
    t2 = time.perf_counter()
    tight = reference(rp.time_grid(STOP, 1e-3), drop_road(rp.time_grid(STOP, 1e-3)), True,
                      rtol=1e-12, atol_scale=0.1)
    full = reference(rp.time_grid(STOP, 1e-3), drop_road(rp.time_grid(STOP, 1e-3)), True)
    e_radau = max(float(np.max(np.abs(a[n] - b[n]))) for n in ("body.position", "wheel.position"))
    e_tight = max(float(np.max(np.abs(full[n] - tight[n])))
                  for n in ("body.position", "wheel.position"))
    sw_a, sw_b = a["tyre_switches"], b["tyre_switches"]
    dt_sw = max((abs(x - y) for (x, _), (y, _) in zip(sw_a, sw_b)), default=float("nan"))
    report(f"reference self-agreement over 1.2 s: LSODA vs Radau max position difference "
           f"{e_radau:.2e} m; LSODA 1e-10 vs 1e-12 over 2 s {e_tight:.2e} m; switches "
           f"{[(round(s, 6), 'down' if c else 'off') for s, c in sw_a]} (times agree to "
           f"{dt_sw:.1e} s); run times LSODA "
           f"{t1 - t0:.2f} s, Radau {t2 - t1:.2f} s")
    assert [c for _, c in sw_a] == [c for _, c in sw_b]
    assert len(sw_a) >= 3  # lift-off, touch-down, lift-off (the hop)
    assert dt_sw < 1e-8
    assert [c for _, c in full["tyre_switches"]] == [c for _, c in tight["tyre_switches"]]
    assert e_radau < 1e-8
    assert e_tight < 1e-8


def test_reference_free_fall_while_airborne():
    """While off the road the reference's total momentum changes at exactly -(M_s + M_u) g."""
    t = rp.time_grid(STOP, 1e-3)
    ref = reference(t, drop_road(t), True)
    p = MS * ref["body.velocity"] + MU * ref["wheel.velocity"]
    air, _ = airborne_mask(ref, held_road(drop_road(t)), 0.0)
    both = air[1:] & air[:-1]
    rate = np.diff(p)[both] / 1e-3
    err = float(np.max(np.abs(rate / W + 1.0)))
    report(f"reference free fall: {int(both.sum())} airborne steps, max |dp/dt / W + 1| = "
           f"{err:.2e}")
    assert both.sum() > 300
    assert err < 1e-6


# --------------------------------------------------------------------------------------------
# the FMU
# --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("step", [1e-3, 1e-2], ids=["h=1ms", "h=10ms"])
def test_lift_off_matches_reference(plant_env, step):
    v = plant_env["vars"]["tyre_lift_off"]
    assert v.type == "Boolean" and v.causality == "parameter"
    assert str(v.start).lower() in ("true", "1")  # spec: true is the default
    t = rp.time_grid(STOP, step)
    r = drop_road(t)
    R = held_road(r)
    t0 = time.perf_counter()
    out = run_plant(plant_env, t, r, {"actuator_enabled": False})  # tyre_lift_off: the default
    t1 = time.perf_counter()
    ref = reference(t, r, True)
    t2 = time.perf_counter()
    lin = reference(t, r, False)

    e1 = float(np.max(np.abs(out["body.position"] - ref["body.position"])))
    e2 = float(np.max(np.abs(out["wheel.position"] - ref["wheel.position"])))
    ratio = out["tyre.dynamic_load_ratio"]
    air, road = airborne_mask(ref, R, 10 * POSITION_BOUND)
    ref_air = ref["tyre.force"] <= -W * (1 - 1e-15)  # at the lift-off limit
    lift_offs = [s for s, c in ref["tyre_switches"] if not c]
    touch_downs = [s for s, c in ref["tyre_switches"] if c]
    log_off = [(s, m) for s, m in fs.event_messages(out["messages"]) if "lift-off" in m.lower()]
    log_down = [(s, m) for s, m in fs.event_messages(out["messages"])
                if "touch-down" in m.lower()]
    report(f"h = {step * 1e3:g} ms: max|body.position error| {e1:.2e} m, max|wheel.position "
           f"error| {e2:.2e} m; reference airborne at {int(ref_air.sum())} of {len(t)} points, "
           f"lift-offs {np.round(lift_offs, 5).tolist()}, touch-downs "
           f"{np.round(touch_downs, 5).tolist()}; FMU min load ratio {ratio.min()!r}, logged "
           f"lift-offs {len(log_off)}, touch-downs {len(log_down)}; linear tyre would differ by "
           f"{np.max(np.abs(lin['wheel.position'] - ref['wheel.position'])):.3f} m; run times "
           f"FMU {t1 - t0:.2f} s, reference {t2 - t1:.2f} s")

    # the road throws the wheel off: the reference's F_t sits at the limit for a while
    assert len(lift_offs) >= 2 and len(touch_downs) >= 2
    assert ref_air.sum() * step > 0.3  # more than 0.3 s in the air in total
    # and that matters: the linear tyre would give a different motion (the test can fail)
    assert np.max(np.abs(lin["wheel.position"] - ref["wheel.position"])) > 100 * POSITION_BOUND

    assert np.all(out["statuses"] == 0), np.unique(out["statuses"])
    assert e1 <= POSITION_BOUND and e2 <= POSITION_BOUND
    # the load ratio: never below -1, exactly -1 while airborne, K_t (r - x2)/((M_s+M_u) g) on
    # the road (points within 10 x the position bound of the switch are left out)
    assert ratio.min() >= -1.0
    assert air.sum() * step > 0.3
    assert np.all(ratio[air] == -1.0), ratio[air][ratio[air] != -1.0][:5]
    on_road = KT * (R - out["wheel.position"]) / W
    assert np.max(np.abs(ratio[road] - on_road[road])) <= 1e-12 * np.max(np.abs(on_road))
    assert np.all(ratio[road] > -1.0)
    # lift-off and touch-down are logged events with status OK; nothing is a warning
    assert len(log_off) == len(lift_offs) and len(log_down) == len(touch_downs)
    assert all(s == 0 for s, _ in log_off + log_down)
    assert not [m for m in out["messages"] if m[0] != 0], out["messages"][:5]
    # each logged at the communication point that ends the step holding the switch
    for logged, times in ((log_off, lift_offs), (log_down, touch_downs)):
        for (_, m), ts in zip(logged, times):
            found = re.search(r"t\s*=\s*([-+0-9.eE]+)\s*s", m)
            if found:
                assert ts - 1e-9 <= float(found.group(1)) <= ts + step + 1e-9, (m, ts)


def test_free_fall_while_airborne(plant_env):
    """FMU against physics alone: in every step the wheel spends off the road (by the
    reference, away from its switches by 10 x the position bound), the FMU's total momentum
    M_s x3 + M_u x4 changes by exactly -(M_s + M_u) g h."""
    step = 1e-3
    t = rp.time_grid(STOP, step)
    r = drop_road(t)
    out = run_plant(plant_env, t, r, {"actuator_enabled": False})
    ref = reference(t, r, True)
    air, _ = airborne_mask(ref, held_road(r), 10 * POSITION_BOUND)
    both = air[1:] & air[:-1]
    p = MS * out["body.velocity"] + MU * out["wheel.velocity"]
    rate = np.diff(p)[both] / step
    err = float(np.max(np.abs(rate / W + 1.0)))
    report(f"FMU free fall: {int(both.sum())} airborne steps, max |dp/dt / ((M_s+M_u) g) + 1| "
           f"= {err:.2e}")
    assert both.sum() > 300
    assert err < 1e-6


def test_linear_tyre_matches_reference(plant_env):
    """tyre_lift_off = false: the paper's linear tyre, which pulls the wheel down to the road
    (load ratio below -1), against the linear-tyre reference."""
    step = 1e-3
    t = rp.time_grid(STOP, step)
    r = drop_road(t)
    R = held_road(r)
    out = run_plant(plant_env, t, r, {"actuator_enabled": False, "tyre_lift_off": False})
    ref = reference(t, r, False)
    e1 = float(np.max(np.abs(out["body.position"] - ref["body.position"])))
    e2 = float(np.max(np.abs(out["wheel.position"] - ref["wheel.position"])))
    ratio = out["tyre.dynamic_load_ratio"]
    events = [m for s, m in fs.event_messages(out["messages"])
              if "lift-off" in m.lower() or "touch-down" in m.lower()]
    report(f"linear tyre: max|body.position error| {e1:.2e} m, max|wheel.position error| "
           f"{e2:.2e} m, FMU min load ratio {ratio.min():.4f} (reference "
           f"{ref['tyre.dynamic_load_ratio'].min():.4f}), lift-off messages {len(events)}")
    assert ref["tyre_switches"] == []
    assert np.all(out["statuses"] == 0)
    assert e1 <= POSITION_BOUND and e2 <= POSITION_BOUND
    assert ref["tyre.dynamic_load_ratio"].min() < -2.0  # the linear tyre pulls
    lin = KT * (R - out["wheel.position"]) / W
    assert np.max(np.abs(ratio - lin)) <= 1e-12 * np.max(np.abs(lin))
    assert ratio.min() < -2.0
    assert events == []


ENERGY_CASES = {
    # started 9 cm beyond the travel limit, wheel pressed 2 cm into the road: the bump stop
    # throws the wheel up and off the road
    "bump_stop": dict(initial_body_position=0.15, initial_wheel_position=-0.02),
    # the whole car lifted 6 cm (the wheel 2.2 cm above the lift-off point) and let go
    "dropped": dict(initial_body_position=0.06, initial_wheel_position=0.06),
}


@pytest.mark.parametrize("case", list(ENERGY_CASES))
def test_energy_with_lift_off_never_increases(plant_env, case):
    """Passive, road held at 0: the mechanical energy with the unilateral tyre's potential
    (0.5 K_t (x2 - r)^2 up to the lift-off point delta0 = (M_s + M_u) g / K_t, then linear,
    delta0 (M_s + M_u) g / 2 + (M_s + M_u) g (x2 - r - delta0): the potential of F_t) must never
    increase between communication points (1e-9 relative slack), through lift-off and
    touch-down."""
    p = dict(actuator_enabled=False, **ENERGY_CASES[case])
    t = rp.time_grid(3.0, 1e-3)
    out = run_plant(plant_env, t, np.zeros(len(t)), p)
    # spec section 2 parameters, written again
    KL, KN, XB, KBS = 14671.0, 1.0e5, 0.08, 1.0e6
    d = out["body.position"] - out["wheel.position"]
    over = np.maximum(np.abs(d) - XB, 0.0)
    td = out["tyre.deflection"]  # x2 - r
    d0 = W / KT
    tyre = np.where(td > d0, 0.5 * KT * d0**2 + W * (td - d0), 0.5 * KT * td**2)
    E_common = (0.5 * MS * out["body.velocity"] ** 2 + 0.5 * MU * out["wheel.velocity"] ** 2
                + 0.5 * KL * d**2 + 0.25 * KN * d**4 + 0.5 * KBS * over**2)
    E = E_common + tyre
    E_linear = E_common + 0.5 * KT * td**2  # the linear tyre's potential, for the report
    rise = np.diff(E) / E[:-1]
    airborne = int(np.sum(out["tyre.dynamic_load_ratio"] == -1.0))
    report(f"energy {case}: E0 = {E[0]:.6g} J, E(3 s) = {E[-1]:.6g} J, max relative rise per "
           f"step {rise.max():.3g}; {airborne} points off the road; with the linear tyre's "
           f"potential the max rise would be {(np.diff(E_linear) / E_linear[:-1]).max():.3g}")
    assert np.all(out["statuses"] == 0)
    assert airborne >= 10  # the case does lift the wheel
    assert np.all(np.isfinite(E)) and E[-1] < E[0]
    assert rise.max() <= 1e-9
