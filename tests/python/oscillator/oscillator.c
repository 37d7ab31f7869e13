/* A small third-party-style FMI 2.0 Co-Simulation FMU, written against the standard's C
 * headers only: the damped oscillator  m x'' + c x' + k x = f(t),  input f [N], outputs x [m]
 * and v [m/s], parameters m, c, k, x0, v0, and fail_at (a step past it answers fmi2Discard). Each communication step is integrated with
 * classical RK4 in `substeps` equal parts, f held. The project's tests use it to check that
 * the Rust master runs an FMU it did not come with. */
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include "fmi2Functions.h"

enum { VR_F = 0, VR_X = 1, VR_V = 2, VR_M = 10, VR_C = 11, VR_K = 12, VR_X0 = 13, VR_V0 = 14, VR_FAIL = 15 };
#define SUBSTEPS 200

typedef struct {
    fmi2CallbackFunctions cb;
    fmi2String name;
    double f, x, v, m, c, k, x0, v0, fail_at, time;
    int initialised;
} Osc;

static void deriv(const Osc *o, double x, double v, double *dx, double *dv) {
    *dx = v;
    *dv = (o->f - o->c * v - o->k * x) / o->m;
}

static void log_error(Osc *o, const char *msg) {
    if (o->cb.logger) o->cb.logger(o->cb.componentEnvironment, o->name, fmi2Error, "logStatusError", "%s", msg);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String res,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)res; (void)visible; (void)logging;
    if (!cb || !name || !guid || type != fmi2CoSimulation) return NULL;
    if (strcmp(guid, "{8c4e810f-3df3-4a00-8276-176fa3c9f000}") != 0) return NULL;
    Osc *o = calloc(1, sizeof(Osc));
    if (!o) return NULL;
    o->cb = *cb;
    o->name = name;
    o->m = 1.0; o->c = 0.4; o->k = 39.47841760435743; o->x0 = 1.0; o->v0 = 0.0; o->fail_at = 1e300;
    return o;
}

void fmi2FreeInstance(fmi2Component c) { free(c); }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat; return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                               fmi2Boolean stop_defined, fmi2Real stop) {
    (void)tol_defined; (void)tol; (void)stop_defined; (void)stop;
    ((Osc *)c)->time = start;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Osc *o = c;
    if (o->m <= 0) { log_error(o, "m must be positive"); return fmi2Error; }
    o->x = o->x0; o->v = o->v0; o->initialised = 1;
    return fmi2OK;
}

fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Reset(fmi2Component c) { Osc *o = c; o->initialised = 0; o->x = o->x0; o->v = o->v0; return fmi2OK; }

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Osc *o = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_F: value[i] = o->f; break;
        case VR_X: value[i] = o->initialised ? o->x : o->x0; break;
        case VR_V: value[i] = o->initialised ? o->v : o->v0; break;
        case VR_M: value[i] = o->m; break;
        case VR_C: value[i] = o->c; break;
        case VR_K: value[i] = o->k; break;
        case VR_X0: value[i] = o->x0; break;
        case VR_V0: value[i] = o->v0; break;
        case VR_FAIL: value[i] = o->fail_at; break;
        default: log_error(o, "unknown value reference"); return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Osc *o = c;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_F: o->f = value[i]; break;
        case VR_M: o->m = value[i]; break;
        case VR_C: o->c = value[i]; break;
        case VR_K: o->k = value[i]; break;
        case VR_X0: o->x0 = value[i]; break;
        case VR_V0: o->v0 = value[i]; break;
        case VR_FAIL: o->fail_at = value[i]; break;
        default: log_error(o, "value reference not settable"); return fmi2Error;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Osc *o = c;
    (void)no_prior;
    if (!(h > 0)) { log_error(o, "step size must be positive"); return fmi2Error; }
    if (t + h > o->fail_at) {
        /* a fault on request, to test how a master handles an FMU that cannot go on */
        if (o->cb.logger) o->cb.logger(o->cb.componentEnvironment, o->name, fmi2Discard, "logStatusDiscard", "injected fault: cannot step past t = %g", o->fail_at);
        return fmi2Discard;
    }
    double dt = h / SUBSTEPS;
    for (int i = 0; i < SUBSTEPS; i++) {
        double k1x, k1v, k2x, k2v, k3x, k3v, k4x, k4v;
        deriv(o, o->x, o->v, &k1x, &k1v);
        deriv(o, o->x + 0.5 * dt * k1x, o->v + 0.5 * dt * k1v, &k2x, &k2v);
        deriv(o, o->x + 0.5 * dt * k2x, o->v + 0.5 * dt * k2v, &k3x, &k3v);
        deriv(o, o->x + dt * k3x, o->v + dt * k3v, &k4x, &k4v);
        o->x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        o->v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
    o->time = t + h;
    return fmi2OK;
}

/* Everything below is declared unsupported by the modelDescription, as the standard allows. */
#define UNSUPPORTED(c) do { log_error((Osc *)(c), "not supported by this FMU"); return fmi2Error; } while (0)
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)vr; (void)n; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)vr; (void)n; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)vr; (void)n; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)vr; (void)n; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)vr; (void)n; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)vr; (void)n; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED(c); }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)s; UNSUPPORTED(c); }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)s; UNSUPPORTED(c); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)s; (void)n; UNSUPPORTED(c); }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)s; (void)b; (void)n; UNSUPPORTED(c); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)b; (void)n; (void)s; UNSUPPORTED(c); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real d[]) { (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)d; UNSUPPORTED(c); }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], const fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer o[], fmi2Real v[]) { (void)vr; (void)n; (void)o; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2CancelStep(fmi2Component c) { UNSUPPORTED(c); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) { (void)k; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) { (void)k; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) { (void)k; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) { (void)k; (void)v; UNSUPPORTED(c); }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) { (void)k; (void)v; UNSUPPORTED(c); }
