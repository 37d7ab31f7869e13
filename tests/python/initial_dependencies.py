"""Which initial unknowns of an FMU move when one known moves during initialisation mode.

The knowns of initialisation mode are the inputs and the variables with initial="exact" (the
parameters); the initial unknowns are the outputs and calculated parameters listed under
ModelStructure/InitialUnknowns. Each known is perturbed alone, in initialisation mode, and every
initial unknown is read again; a value that changes is an observed dependency. An observation
only proves a dependency at that operating point, so callers probe several (a list of
`configurations`: parameter and input settings made before the perturbations) and take the
union."""

from __future__ import annotations

import math

import fmu_support as fs


def initial_unknowns(md):
    return [u.variable for u in md.initialUnknowns]


def knowns(md):
    return [v for v in md.modelVariables
            if v.causality == "input"
            or (v.causality == "parameter" and v.initial in (None, "exact"))]


def declared(md):
    """{initial unknown name: set of known names it declares}."""
    return {u.variable.name: {d.name for d in (u.dependencies or [])} for u in md.initialUnknowns}


def _perturbations(v, current):
    """Values to try for known v, starting from its current value."""
    if v.type == "Real":
        x = float(current)
        lo = float(v.min) if v.min is not None else -math.inf
        hi = float(v.max) if v.max is not None else math.inf
        out = []
        for candidate in (x * (1 + 1e-3) + 1e-4, x * (1 - 1e-3) - 1e-4, x * 1.5 + 0.01,
                          x * 0.5):
            if lo <= candidate <= hi and candidate != x:
                out.append(candidate)
        return out
    if v.type == "Boolean":
        return [not bool(current)]
    if v.type == "Enumeration":
        items = [int(i.value) for i in v.declaredType.items]
        return [i for i in items if i != int(current)]
    if v.type == "Integer":
        x = int(current)
        return [x + 1, x - 1, x + 2]
    return []


def _read(session, names):
    return session.get(names)


def observe(env, configuration: dict, name="probe"):
    """{initial unknown: set of knowns whose perturbation moved it} at one configuration."""
    md = env["md"]
    unknown_names = [v.name for v in initial_unknowns(md)]
    observed = {n: set() for n in unknown_names}
    for known in knowns(md):
        s = fs.Session(env, name)
        try:
            s.fmu.setupExperiment(startTime=0.0)
            s.set(configuration)
            s.fmu.enterInitializationMode()
            base = _read(s, unknown_names)
            current = s.get([known.name])[known.name]
            for value in _perturbations(known, current):
                try:
                    s.set({known.name: value})
                    moved = _read(s, unknown_names)
                except Exception:
                    # a value the FMU refuses (out of its range, an invalid combination)
                    s.set({known.name: current})
                    continue
                for n in unknown_names:
                    a, b = moved[n], base[n]
                    same = (a == b) or (isinstance(a, float) and math.isnan(a) and math.isnan(b))
                    if not same:
                        observed[n].add(known.name)
                s.set({known.name: current})
        finally:
            s.close()
    return observed


def union(observations):
    out = {}
    for o in observations:
        for k, v in o.items():
            out.setdefault(k, set()).update(v)
    return out
