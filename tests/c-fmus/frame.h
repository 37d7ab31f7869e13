/* The frame the four hand-written test FMUs share: the FMI 2.0 Co-Simulation calling sequence,
 * the instance and its checks, logging, the status functions, and the functions the
 * modelDescriptions declare unsupported. Each FMU's .c file defines, before including this:
 *   GUID, MAGIC       its GUID and the tag that marks a live instance of it;
 *   LOG_CATEGORIES    the categories of its modelDescription, as an initializer list;
 *   MODEL_FIELDS      its variables and state, as struct members;
 * and, after including it, the model's part:
 *   static int model_reset(Inst *o)          the model's defaults (0: out of memory);
 *   static void model_release(Inst *o)       frees what model_reset allocated;
 *   static void model_start(Inst *o)         the state at fmi2ExitInitializationMode;
 *   static fmi2Status model_step(Inst *o, double t, double h)
 *                                            one checked step from t (= the FMU's time) by h;
 * and its getters and setters (NO_VARIABLES for a type it has none of).
 *
 * Checks, each fmi2Error with a message through the logger (category logStatusError; none for
 * a null instance, which has no logger): a call out of the FMI 2.0 state machine, a null array,
 * unknown log categories, a step not starting at the FMU's time, a step size not positive and
 * finite, a step past the stop time given to fmi2SetupExperiment. An FMU that ends the run
 * (Terminator) sets `terminated` and the state StepFailed in its step; fmi2GetBooleanStatus
 * (fmi2Terminated) then says so. Written against the standard's C headers only. */
#ifndef TEST_FMU_FRAME_H
#define TEST_FMU_FRAME_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

typedef enum {
    S_INSTANTIATED = 1, S_INIT = 2, S_STEP_COMPLETE = 4, S_STEP_FAILED = 8, S_TERMINATED = 16
} State;
#define S_GETTABLE (S_INIT | S_STEP_COMPLETE | S_STEP_FAILED | S_TERMINATED)
#define S_PARAMETER (S_INSTANTIATED | S_INIT)
#define S_INPUT (S_INSTANTIATED | S_INIT | S_STEP_COMPLETE)

typedef struct {
    unsigned magic;
    fmi2CallbackFunctions cb;
    char *name;
    State state;
    int experiment_set, stop_defined, terminated;
    double start, stop, time;
    MODEL_FIELDS
} Inst;

static int model_reset(Inst *o);
static void model_release(Inst *o);
static void model_start(Inst *o);
static fmi2Status model_step(Inst *o, double t, double h);

/* ---------------------------------------------------------------------------------------- */
static void say(const Inst *o, fmi2Status status, const char *category, const char *fmt, ...) {
    char buf[600];
    va_list ap;
    if (!o->cb.logger) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    o->cb.logger(o->cb.componentEnvironment, o->name, status, category, "%s", buf);
}
#define FAIL(o, ...) (say((o), fmi2Error, "logStatusError", __VA_ARGS__), fmi2Error)

static Inst *inst(fmi2Component c) {
    Inst *o = (Inst *)c;
    return (o && o->magic == MAGIC) ? o : NULL;
}

static const char *state_name(State s) {
    switch (s) {
    case S_INSTANTIATED: return "instantiated";
    case S_INIT: return "initialization mode";
    case S_STEP_COMPLETE: return "step complete";
    case S_STEP_FAILED: return "step failed";
    case S_TERMINATED: return "terminated";
    }
    return "?";
}

static int allowed(const Inst *o, const char *fn, unsigned states) {
    if (o->state & states) return 1;
    if (o->state == S_STEP_FAILED && o->terminated)
        say(o, fmi2Error, "logStatusError", "%s: not allowed in state '%s' (the FMU asked to terminate at t = %g)",
            fn, state_name(o->state), o->time);
    else
        say(o, fmi2Error, "logStatusError", "%s: not allowed in state '%s'", fn, state_name(o->state));
    return 0;
}

static char *dup_string(const Inst *o, const char *s) {
    size_t n = strlen(s) + 1;
    char *p = o->cb.allocateMemory(n, 1);
    if (p) memcpy(p, s, n);
    return p;
}

static void release(const Inst *o, char **p) {
    if (*p) o->cb.freeMemory(*p);
    *p = NULL;
}

/* The state of a fresh instance: the frame's, then the model's defaults. */
static int reset(Inst *o) {
    o->start = o->time = o->stop = 0.0;
    o->experiment_set = o->stop_defined = o->terminated = 0;
    o->state = S_INSTANTIATED;
    return model_reset(o);
}

/* ---------------------------------------------------------------------------------------- */
const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    Inst tmp;
    Inst *o;
    (void)resources; (void)visible; (void)logging;
    if (!cb) return NULL;
    memset(&tmp, 0, sizeof tmp);
    tmp.cb = *cb;
    tmp.name = (char *)(name ? name : "?");
    if (!name || !name[0]) { say(&tmp, fmi2Error, "logStatusError", "fmi2Instantiate: empty or null instanceName"); return NULL; }
    if (!cb->allocateMemory || !cb->freeMemory) { say(&tmp, fmi2Error, "logStatusError", "fmi2Instantiate: allocateMemory and freeMemory are required"); return NULL; }
    if (type != fmi2CoSimulation) { say(&tmp, fmi2Error, "logStatusError", "fmi2Instantiate: only fmi2CoSimulation is supported"); return NULL; }
    if (!guid || strcmp(guid, GUID) != 0) { say(&tmp, fmi2Error, "logStatusError", "fmi2Instantiate: GUID '%s' is not this FMU's %s", guid ? guid : "(null)", GUID); return NULL; }
    o = cb->allocateMemory(1, sizeof(Inst));
    if (!o) { say(&tmp, fmi2Error, "logStatusError", "fmi2Instantiate: out of memory"); return NULL; }
    memset(o, 0, sizeof *o);
    o->cb = *cb;
    o->name = dup_string(o, name);
    o->magic = MAGIC;
    if (!o->name || !reset(o)) {
        o->magic = 0;
        model_release(o);
        release(o, &o->name);
        cb->freeMemory(o);
        return NULL;
    }
    return o;
}

void fmi2FreeInstance(fmi2Component c) {
    Inst *o = inst(c);
    if (!o) return;
    o->magic = 0;
    model_release(o);
    release(o, &o->name);
    o->cb.freeMemory(o);
}

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    static const char *known[] = LOG_CATEGORIES;
    const size_t n_known = sizeof known / sizeof known[0];
    Inst *o = inst(c);
    (void)on;
    if (!o) return fmi2Error;
    if (n > 0 && !cat) return FAIL(o, "fmi2SetDebugLogging: null categories with nCategories = %zu", n);
    for (size_t i = 0; i < n; i++) {
        size_t k = 0;
        while (k < n_known && !(cat[i] && strcmp(cat[i], known[k]) == 0)) k++;
        if (k == n_known) return FAIL(o, "fmi2SetDebugLogging: unknown log category '%s'", cat[i] ? cat[i] : "(null)");
    }
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    Inst *o = inst(c);
    (void)tol_defined; (void)tol;
    if (!o) return fmi2Error;
    if (!allowed(o, "fmi2SetupExperiment", S_INSTANTIATED)) return fmi2Error;
    if (!isfinite(start)) return FAIL(o, "fmi2SetupExperiment: startTime %g is not finite", start);
    if (stop_defined && !(stop >= start)) return FAIL(o, "fmi2SetupExperiment: stopTime %g is before startTime %g", stop, start);
    o->start = o->time = start;
    o->stop_defined = stop_defined != fmi2False;
    o->stop = stop;
    o->experiment_set = 1;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    Inst *o = inst(c);
    if (!o) return fmi2Error;
    if (!allowed(o, "fmi2EnterInitializationMode", S_INSTANTIATED)) return fmi2Error;
    if (!o->experiment_set) return FAIL(o, "fmi2EnterInitializationMode: fmi2SetupExperiment was not called");
    o->state = S_INIT;
    return fmi2OK;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Inst *o = inst(c);
    if (!o) return fmi2Error;
    if (!allowed(o, "fmi2ExitInitializationMode", S_INIT)) return fmi2Error;
    model_start(o);
    o->state = S_STEP_COMPLETE;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    Inst *o = inst(c);
    if (!o) return fmi2Error;
    if (!allowed(o, "fmi2Terminate", S_STEP_COMPLETE | S_STEP_FAILED)) return fmi2Error;
    o->state = S_TERMINATED;
    return fmi2OK;
}

fmi2Status fmi2Reset(fmi2Component c) {
    Inst *o = inst(c);
    if (!o) return fmi2Error;
    if (!reset(o)) return FAIL(o, "fmi2Reset: out of memory");
    return fmi2OK;
}

/* ---------------------------------------------------------------------------------------- */
#define CHECK_ARRAYS(o, fn, vr, n, value) \
    do { \
        if (!(o)) return fmi2Error; \
        if ((n) > 0 && (!(vr) || !(value))) return FAIL((o), "%s: null array with nvr = %zu", (fn), (n)); \
    } while (0)

/* The getter or setter of a type the FMU has no variable of. */
#define NO_VARIABLES(T, fn, what, states) \
    fmi2Status fn(fmi2Component c, const fmi2ValueReference vr[], size_t n, what value[]) { \
        Inst *o = inst(c); \
        CHECK_ARRAYS(o, #fn, vr, n, value); \
        if (!allowed(o, #fn, (states))) return fmi2Error; \
        if (n > 0) return FAIL(o, "%s: value reference %u is not a%s variable (the FMU has none)", #fn, vr[0], T); \
        return fmi2OK; \
    }

/* ---------------------------------------------------------------------------------------- */
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Inst *o = inst(c);
    (void)no_prior;
    if (!o) return fmi2Error;
    if (!allowed(o, "fmi2DoStep", S_STEP_COMPLETE)) return fmi2Error;
    if (!(h > 0) || !isfinite(h)) return FAIL(o, "fmi2DoStep: communicationStepSize %g is not positive and finite", h);
    if (!isfinite(t) || fabs(t - o->time) > 1e-9 * fmax(1.0, fabs(o->time)))
        return FAIL(o, "fmi2DoStep: currentCommunicationPoint %.17g is not the FMU's time %.17g", t, o->time);
    if (o->stop_defined && t + h > o->stop + 1e-9 * fmax(1.0, fabs(o->stop)))
        return FAIL(o, "fmi2DoStep: the step to %.17g goes past the stop time %.17g", t + h, o->stop);
    return model_step(o, t, h);
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    Inst *o = inst(c);
    if (!o) return fmi2Error;
    return FAIL(o, "fmi2CancelStep: no asynchronous step is in progress");
}

static fmi2Status status_unavailable(const Inst *o, const char *fn, int kind) {
    say(o, fmi2Discard, "logStatusDiscard", "%s: status kind %d is not available", fn, kind);
    return fmi2Discard;
}

#define STATUS_PROLOGUE(fn) \
    Inst *o = inst(c); \
    if (!o) return fmi2Error; \
    if (!value) return FAIL(o, "%s: null value pointer", fn); \
    if (!allowed(o, fn, S_STEP_COMPLETE | S_STEP_FAILED | S_TERMINATED)) return fmi2Error

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *value) {
    STATUS_PROLOGUE("fmi2GetStatus");
    return status_unavailable(o, "fmi2GetStatus", (int)k);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *value) {
    STATUS_PROLOGUE("fmi2GetRealStatus");
    if (k != fmi2LastSuccessfulTime) return status_unavailable(o, "fmi2GetRealStatus", (int)k);
    *value = o->time;
    return fmi2OK;
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *value) {
    STATUS_PROLOGUE("fmi2GetIntegerStatus");
    return status_unavailable(o, "fmi2GetIntegerStatus", (int)k);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *value) {
    STATUS_PROLOGUE("fmi2GetBooleanStatus");
    if (k != fmi2Terminated) return status_unavailable(o, "fmi2GetBooleanStatus", (int)k);
    *value = o->terminated ? fmi2True : fmi2False;
    return fmi2OK;
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *value) {
    STATUS_PROLOGUE("fmi2GetStringStatus");
    return status_unavailable(o, "fmi2GetStringStatus", (int)k);
}

/* Declared unsupported by the modelDescriptions (canGetAndSetFMUstate, canSerializeFMUstate,
 * providesDirectionalDerivative and canInterpolateInputs false, maxOutputDerivativeOrder 0). */
static fmi2Status unsupported(fmi2Component c, const char *fn) {
    Inst *o = inst(c);
    if (!o) return fmi2Error;
    return FAIL(o, "%s: not supported by this FMU", fn);
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2GetFMUstate"); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; return unsupported(c, "fmi2SetFMUstate"); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; return unsupported(c, "fmi2FreeFMUstate"); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; return unsupported(c, "fmi2SerializedFMUstateSize"); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; return unsupported(c, "fmi2SerializeFMUstate"); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)b; (void)n; (void)s; return unsupported(c, "fmi2DeSerializeFMUstate"); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz,
                                        const fmi2Real dv[], fmi2Real d[]) {
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)d;
    return unsupported(c, "fmi2GetDirectionalDerivative");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real v[]) {
    (void)vr; (void)n; (void)order; (void)v;
    return unsupported(c, "fmi2SetRealInputDerivatives");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real v[]) {
    (void)vr; (void)n; (void)order; (void)v;
    return unsupported(c, "fmi2GetRealOutputDerivatives");
}

#endif
