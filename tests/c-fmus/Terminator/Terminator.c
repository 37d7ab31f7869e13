/* Terminator: a small third-party-style FMI 2.0 Co-Simulation FMU, written against the
 * standard's C headers only, that asks the master to end the simulation early.
 *
 * It integrates x' = rate from x = 0 at the start time (output x, value reference 0; Real
 * parameters rate, 1, default 1, and stop_at, 2, default 0.5). Each step adds rate * (the time
 * advanced) to x, so x(t) = rate * (t - start).
 *
 * The step that reaches or would pass stop_at (t + h >= stop_at - 1e-9 h) advances only to
 * min(t + h, stop_at) and returns fmi2Discard; before returning it logs the reason with status
 * fmi2OK in category logEvents, always (whatever loggingOn), as
 *     "stop_at reached at t = <time reached, %g>: the FMU asks to terminate"
 * From then on fmi2GetBooleanStatus(fmi2Terminated) gives fmi2True and
 * fmi2GetRealStatus(fmi2LastSuccessfulTime) the time reached (before, fmi2False and the time of
 * the last communication point); fmi2GetReal gives x at the time reached. As FMI 2.0 has it for
 * a step that returned fmi2Discard, only the getters, the status functions, fmi2Terminate,
 * fmi2Reset and fmi2FreeInstance are allowed then: a further fmi2DoStep is an error.
 *
 * A stop_at at or before the start time makes the first step advance by 0 and return
 * fmi2Discard.
 *
 * The calling sequence and its checks are the frame's (../frame.h); this file checks its
 * variables: fmi2Error with a message for an unknown value reference, a parameter set after
 * initialisation, an output set, a rate that is not finite and a stop_at that is NaN (an
 * infinite stop_at never stops). */
#define GUID "{5f1c9a52-7b0e-4d7e-9a31-a11e7f0c0002}"
#define MAGIC 0x54524d4eu
#define LOG_CATEGORIES {"logEvents", "logStatusDiscard", "logStatusError"}
#define MODEL_FIELDS double x, rate, stop_at;
#include "../frame.h"

enum { VR_X = 0, VR_RATE = 1, VR_STOP_AT = 2 };

static int model_reset(Inst *o) {
    o->rate = 1.0; o->stop_at = 0.5; o->x = 0.0;
    return 1;
}

static void model_release(Inst *o) { (void)o; }

static void model_start(Inst *o) { o->x = 0.0; }

static fmi2Status model_step(Inst *o, double t, double h) {
    double end = t + h;
    if (end >= o->stop_at - 1e-9 * h) {
        end = fmax(t, fmin(end, o->stop_at));
        o->x += o->rate * (end - t);
        o->time = end;
        o->terminated = 1;
        o->state = S_STEP_FAILED;
        say(o, fmi2OK, "logEvents", "stop_at reached at t = %g: the FMU asks to terminate", end);
        return fmi2Discard;
    }
    o->x += o->rate * h;
    o->time = end;
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2GetReal", vr, n, value);
    if (!allowed(o, "fmi2GetReal", S_GETTABLE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_X: value[i] = o->x; break;
        case VR_RATE: value[i] = o->rate; break;
        case VR_STOP_AT: value[i] = o->stop_at; break;
        default: return FAIL(o, "fmi2GetReal: value reference %u is not a Real variable", vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2SetReal", vr, n, value);
    if (!allowed(o, "fmi2SetReal", S_INSTANTIATED | S_INIT | S_STEP_COMPLETE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_X) return FAIL(o, "fmi2SetReal: value reference %u is an output and cannot be set", vr[i]);
        if (vr[i] != VR_RATE && vr[i] != VR_STOP_AT) return FAIL(o, "fmi2SetReal: value reference %u is not a Real variable", vr[i]);
        if (!(o->state & (S_INSTANTIATED | S_INIT)))
            return FAIL(o, "fmi2SetReal: value reference %u is a fixed parameter and cannot be set in state '%s'", vr[i], state_name(o->state));
        if (vr[i] == VR_RATE ? !isfinite(value[i]) : isnan(value[i]))
            return FAIL(o, "fmi2SetReal: value %g for value reference %u is not allowed (rate must be finite, stop_at not NaN)", value[i], vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_RATE) o->rate = value[i];
        else o->stop_at = value[i];
    }
    return fmi2OK;
}

NO_VARIABLES("n Integer", fmi2GetInteger, fmi2Integer, S_GETTABLE)
NO_VARIABLES(" Boolean", fmi2GetBoolean, fmi2Boolean, S_GETTABLE)
NO_VARIABLES(" String", fmi2GetString, fmi2String, S_GETTABLE)
NO_VARIABLES("n Integer", fmi2SetInteger, const fmi2Integer, S_INSTANTIATED | S_INIT | S_STEP_COMPLETE)
NO_VARIABLES(" Boolean", fmi2SetBoolean, const fmi2Boolean, S_INSTANTIATED | S_INIT | S_STEP_COMPLETE)
NO_VARIABLES(" String", fmi2SetString, const fmi2String, S_INSTANTIATED | S_INIT | S_STEP_COMPLETE)
