/* Feedthrough: a small third-party-style FMI 2.0 Co-Simulation FMU, written against the
 * standard's C headers only; with Integrator.c it makes co-simulation schemes give
 * different, hand-computable results.
 *
 *   state z, z' = u; output y = z + d * u (direct feedthrough of u); z = z0 at the start.
 *   u: Real input (value reference 0, start 0); y: Real output (1); d: Real parameter (2,
 *   default 0.5); z0: Real parameter (3, default 0).
 *
 * y is computed when read, from the input as it is then: in initialisation mode
 * y = z0 + d * u, afterwards y = z + d * u. Within a communication step the input is held,
 * so fmi2DoStep(t, h) computes exactly
 *   z <- z + h * u
 * (one multiplication and one addition in double precision). ModelStructure declares y's
 * dependency on u (Outputs) and on u, d and z0 (InitialUnknowns).
 *
 * The calling sequence and its checks are the frame's (../frame.h); this file checks its
 * variables: fmi2Error with a message for an unknown value reference, a parameter set after
 * initialisation, the output set, and a value that is not finite. */
#define GUID "{5f1c9a52-7b0e-4d7e-9a31-a11e7f0c0004}"
#define MAGIC 0x46445448u
#define LOG_CATEGORIES {"logStatusDiscard", "logStatusError"}
#define MODEL_FIELDS double u, z, d, z0;
#include "../frame.h"

enum { VR_U = 0, VR_Y = 1, VR_D = 2, VR_Z0 = 3 };

static int model_reset(Inst *o) {
    o->u = 0.0; o->d = 0.5; o->z0 = 0.0; o->z = o->z0;
    return 1;
}

static void model_release(Inst *o) { (void)o; }

static void model_start(Inst *o) { o->z = o->z0; }

static fmi2Status model_step(Inst *o, double t, double h) {
    o->z = o->z + h * o->u;
    o->time = t + h;
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2GetReal", vr, n, value);
    if (!allowed(o, "fmi2GetReal", S_GETTABLE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_U: value[i] = o->u; break;
        case VR_Y: value[i] = (o->state == S_INIT ? o->z0 : o->z) + o->d * o->u; break;
        case VR_D: value[i] = o->d; break;
        case VR_Z0: value[i] = o->z0; break;
        default: return FAIL(o, "fmi2GetReal: value reference %u is not a Real variable", vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2SetReal", vr, n, value);
    if (!allowed(o, "fmi2SetReal", S_INPUT)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        unsigned states;
        switch (vr[i]) {
        case VR_U: states = S_INPUT; break;
        case VR_D: case VR_Z0: states = S_PARAMETER; break;
        case VR_Y: return FAIL(o, "fmi2SetReal: value reference %u (y) is an output and cannot be set", vr[i]);
        default: return FAIL(o, "fmi2SetReal: value reference %u is not a Real variable", vr[i]);
        }
        if (!(o->state & states))
            return FAIL(o, "fmi2SetReal: value reference %u is a fixed parameter and cannot be set in state '%s'", vr[i], state_name(o->state));
        if (!isfinite(value[i])) return FAIL(o, "fmi2SetReal: value %g for value reference %u is not finite", value[i], vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_U) o->u = value[i];
        else if (vr[i] == VR_D) o->d = value[i];
        else o->z0 = value[i];
    }
    return fmi2OK;
}

NO_VARIABLES("n Integer", fmi2GetInteger, fmi2Integer, S_GETTABLE)
NO_VARIABLES(" Boolean", fmi2GetBoolean, fmi2Boolean, S_GETTABLE)
NO_VARIABLES(" String", fmi2GetString, fmi2String, S_GETTABLE)
NO_VARIABLES("n Integer", fmi2SetInteger, const fmi2Integer, S_INPUT)
NO_VARIABLES(" Boolean", fmi2SetBoolean, const fmi2Boolean, S_INPUT)
NO_VARIABLES(" String", fmi2SetString, const fmi2String, S_INPUT)
