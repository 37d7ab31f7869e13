"""The paper-bump closed loop (10 s, 1 ms, the default comfort controller, or BENCH_PRESET's) driven by fmpy's
FMU2Slave, the sampled-data scheme of the Rust master (road and the controller's inputs set,
its current read and set, both FMUs stepped); prints BENCH_JSON with the best of 3 wall
times, each from instantiation to the last step."""

import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "python"))

import fmu_support as fs  # noqa: E402
import reference_plant as rp  # noqa: E402

STATE = ("body.position", "wheel.position", "body.velocity", "wheel.velocity",
         "actuator.pressure", "valve.position")


def controller_parameters():
    """The controller's parameters: BENCH_PRESET's preset when set (as the closed_loop
    benchmark takes it), else none (its default, comfort)."""
    text = os.environ.get("BENCH_PRESET")
    if text is None:
        return {}
    try:
        return {"preset": int(text)}
    except ValueError:
        sys.exit(f"error: BENCH_PRESET must be a whole number (a controller preset), got '{text}'")


def run(plant_env, ctrl_env, stop=10.0, h=1e-3):
    plant = fs.Session(plant_env, "plant")
    ctrl = fs.Session(ctrl_env, "controller")
    started = time.perf_counter()
    plant.initialize()
    ctrl.initialize(controller_parameters())
    p, c = plant.fmu, ctrl.fmu
    vr_state, vr_in = plant.vr(STATE), ctrl.vr(STATE)
    vr_road, vr_u = plant.vr(["road.elevation"]), plant.vr(["valve.current"])
    vr_cu, vr_acc = ctrl.vr(["valve.current"]), plant.vr(["body.acceleration"])
    n = int(round(stop / h))
    sum_sq = 0.0
    for k in range(n + 1):
        t = k * h
        p.setReal(vr_road, [float(rp.paper_bump(t))])
        c.setReal(vr_in, p.getReal(vr_state))
        p.setReal(vr_u, c.getReal(vr_cu))
        if k > 0:
            sum_sq += p.getReal(vr_acc)[0] ** 2
        if k == n:
            break
        c.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        p.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    seconds = time.perf_counter() - started
    plant.close()
    ctrl.close()
    return seconds, (sum_sq / n) ** 0.5


def main():
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        plant_env = fs.extracted(fs.fmu_path("QuarterCarPlant", "QUARTER_CAR_FMU"), tmp + "/p")
        ctrl_env = fs.extracted(fs.fmu_path("FuzzySmcController", "FUZZY_SMC_FMU"), tmp + "/c")
        runs = [run(plant_env, ctrl_env) for _ in range(3)]
    seconds = min(r[0] for r in runs)
    print("BENCH_JSON " + json.dumps({"fmpy_s": seconds, "fmpy_rms": runs[0][1]}))


if __name__ == "__main__":
    main()
