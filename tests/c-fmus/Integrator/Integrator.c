/* Integrator: a small third-party-style FMI 2.0 Co-Simulation FMU, written against the
 * standard's C headers only; with Feedthrough.c it makes co-simulation schemes give
 * different, hand-computable results.
 *
 *   state x, x' = gain * u; output y = x (no direct feedthrough); x = x0 at the start.
 *   u: Real input (value reference 0, start 0); y: Real output (1); x0: Real parameter (2,
 *   default 1); gain: Real parameter (3, default 1).
 *
 * Within a communication step the input is held, so fmi2DoStep(t, h) computes exactly
 *   x <- x + h * (gain * u)
 * (gain * u is exact for gain = 1 and gain = -1, so x + h u and x - h u exactly). In
 * initialisation mode y is x0. The gain is there for a coupling u = -(another FMU's output):
 * SSP expresses the minus only as a LinearTransformation on the connection, which not every
 * master supports; gain = -1 does the same inside the FMU.
 *
 * The calling sequence and its checks are the frame's (../frame.h); this file checks its
 * variables: fmi2Error with a message for an unknown value reference, a parameter set after
 * initialisation, the output set, and a value that is not finite. */
#define GUID "{5f1c9a52-7b0e-4d7e-9a31-a11e7f0c0003}"
#define MAGIC 0x494e5447u
#define LOG_CATEGORIES {"logStatusDiscard", "logStatusError"}
#define MODEL_FIELDS double u, x, x0, gain;
#include "../frame.h"

enum { VR_U = 0, VR_Y = 1, VR_X0 = 2, VR_GAIN = 3 };

static int model_reset(Inst *o) {
    o->u = 0.0; o->x0 = 1.0; o->gain = 1.0; o->x = o->x0;
    return 1;
}

static void model_release(Inst *o) { (void)o; }

static void model_start(Inst *o) { o->x = o->x0; }

static fmi2Status model_step(Inst *o, double t, double h) {
    o->x = o->x + h * (o->gain * o->u);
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
        case VR_Y: value[i] = o->state == S_INIT ? o->x0 : o->x; break;
        case VR_X0: value[i] = o->x0; break;
        case VR_GAIN: value[i] = o->gain; break;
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
        case VR_X0: case VR_GAIN: states = S_PARAMETER; break;
        case VR_Y: return FAIL(o, "fmi2SetReal: value reference %u (y) is an output and cannot be set", vr[i]);
        default: return FAIL(o, "fmi2SetReal: value reference %u is not a Real variable", vr[i]);
        }
        if (!(o->state & states))
            return FAIL(o, "fmi2SetReal: value reference %u is a fixed parameter and cannot be set in state '%s'", vr[i], state_name(o->state));
        if (!isfinite(value[i])) return FAIL(o, "fmi2SetReal: value %g for value reference %u is not finite", value[i], vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_U) o->u = value[i];
        else if (vr[i] == VR_X0) o->x0 = value[i];
        else o->gain = value[i];
    }
    return fmi2OK;
}

NO_VARIABLES("n Integer", fmi2GetInteger, fmi2Integer, S_GETTABLE)
NO_VARIABLES(" Boolean", fmi2GetBoolean, fmi2Boolean, S_GETTABLE)
NO_VARIABLES(" String", fmi2GetString, fmi2String, S_GETTABLE)
NO_VARIABLES("n Integer", fmi2SetInteger, const fmi2Integer, S_INPUT)
NO_VARIABLES(" Boolean", fmi2SetBoolean, const fmi2Boolean, S_INPUT)
NO_VARIABLES(" String", fmi2SetString, const fmi2String, S_INPUT)
