/* AllTypes: a small third-party-style FMI 2.0 Co-Simulation FMU, written against the
 * standard's C headers only. It has a parameter, an input and an output of each FMI 2.0 type,
 * and a step counter, so that a master's setters, getters and recording of every type can be
 * checked by hand.
 *
 * Variables (value references are unique over all types):
 *   Real        real_param (0, parameter, 2.0)   real_in (1, input, 0)    real_out (2)
 *   Integer     int_param (3, parameter, 3)      int_in (4, input, 0)     int_out (5)
 *               counter (6)
 *   Boolean     bool_param (7, parameter, false) bool_in (8, input, false) bool_out (9)
 *   String      string_param (10, parameter, "abc") string_in (11, input, "") string_out (12)
 *   Enumeration enum_param (13, parameter, red)  enum_in (14, input, red) enum_out (15)
 *               of type Colour: red = 1, green = 2, blue = 3
 *
 * Outputs, with t the FMU's time (the start time, then t + h after each fmi2DoStep(t, h)) and
 * k = counter = the number of fmi2DoStep calls done (0 in initialisation mode):
 *   real_out   = real_param * t + real_in
 *   int_out    = int_param + int_in + k
 *   counter    = k
 *   bool_out   = bool_param XOR bool_in XOR (k odd)
 *   string_out = string_param, then string_in, then "/" and k in decimal ("abc" "xy" k=3:
 *                "abcxy/3")
 *   enum_out   = item number ((enum_param - 1) + (enum_in - 1) + k) mod 3, plus 1
 *                (red, green, blue: red + green at k = 0 is green, at k = 1 blue, ...)
 * Outputs are computed when read, from the inputs as they are then, so every output but the
 * counter depends directly on the input of its type (declared in ModelStructure/Outputs).
 *
 * Argument and sequence checks: every function returns fmi2Error (fmi2Instantiate NULL) for a
 * null instance pointer or one that is not a live instance of this FMU (no message: there is
 * no logger to use), and, with a message through the logger (category logStatusError), for a
 * wrong GUID or fmuType at fmi2Instantiate, a null array with a non-zero count, a
 * value reference that is not a variable of the function's type, a variable that cannot be set
 * in the current state (parameters are fixed: instantiated and initialisation mode only;
 * inputs: also between steps; outputs never), a Boolean other than fmi2True/fmi2False, an
 * Enumeration value that is not an item, a null String, a Real that is not finite, a call out
 * of the FMI 2.0 state machine (fmi2SetupExperiment before fmi2EnterInitializationMode and
 * only then, fmi2GetXXX not before initialisation mode, fmi2DoStep only between initialisation
 * and fmi2Terminate), a step that does not start at the FMU's time, a step size that is not
 * positive and finite, and a step past the stop time given to fmi2SetupExperiment. A failed
 * set changes nothing (every value is checked before any is applied). An error does not change
 * the FMU's state. fmi2GetRealStatus(fmi2LastSuccessfulTime) gives the FMU's time,
 * fmi2GetBooleanStatus(fmi2Terminated) fmi2False; other status kinds answer fmi2Discard.
 *
 * The calling sequence and the checks that are not about this FMU's variables are the frame's
 * (../frame.h), shared with the other test FMUs. */
#define GUID "{5f1c9a52-7b0e-4d7e-9a31-a11e7f0c0001}"
#define MAGIC 0x41544659u
#define LOG_CATEGORIES {"logEvents", "logStatusDiscard", "logStatusError"}
#define MODEL_FIELDS \
    long counter; \
    double real_param, real_in; \
    fmi2Integer int_param, int_in, enum_param, enum_in; \
    fmi2Boolean bool_param, bool_in; \
    char *string_param, *string_in; \
    char *string_out; /* the buffer fmi2GetString hands out for string_out */ \
    size_t string_out_size;
#include "../frame.h"

enum {
    VR_REAL_PARAM = 0, VR_REAL_IN = 1, VR_REAL_OUT = 2,
    VR_INT_PARAM = 3, VR_INT_IN = 4, VR_INT_OUT = 5, VR_COUNTER = 6,
    VR_BOOL_PARAM = 7, VR_BOOL_IN = 8, VR_BOOL_OUT = 9,
    VR_STRING_PARAM = 10, VR_STRING_IN = 11, VR_STRING_OUT = 12,
    VR_ENUM_PARAM = 13, VR_ENUM_IN = 14, VR_ENUM_OUT = 15
};

static int model_reset(Inst *o) {
    o->real_param = 2.0; o->real_in = 0.0;
    o->int_param = 3; o->int_in = 0;
    o->bool_param = fmi2False; o->bool_in = fmi2False;
    o->enum_param = 1; o->enum_in = 1;
    o->counter = 0;
    release(o, &o->string_param);
    release(o, &o->string_in);
    o->string_param = dup_string(o, "abc");
    o->string_in = dup_string(o, "");
    return o->string_param && o->string_in;
}

static void model_release(Inst *o) {
    release(o, &o->string_param);
    release(o, &o->string_in);
    release(o, &o->string_out);
}

static void model_start(Inst *o) { (void)o; }

static fmi2Status model_step(Inst *o, double t, double h) {
    o->counter++;
    o->time = t + h;
    return fmi2OK;
}

static double real_out(const Inst *o) { return o->real_param * o->time + o->real_in; }
static fmi2Integer int_out(const Inst *o) { return (fmi2Integer)((long long)o->int_param + o->int_in + o->counter); }
static fmi2Boolean bool_out(const Inst *o) {
    return ((o->bool_param != 0) ^ (o->bool_in != 0) ^ (int)(o->counter & 1)) ? fmi2True : fmi2False;
}
static fmi2Integer enum_out(const Inst *o) {
    long i = ((long)(o->enum_param - 1) + (long)(o->enum_in - 1) + o->counter) % 3;
    return (fmi2Integer)(i + 1);
}
static const char *string_out(Inst *o) {
    char number[32];
    size_t need;
    snprintf(number, sizeof number, "/%ld", o->counter);
    need = strlen(o->string_param) + strlen(o->string_in) + strlen(number) + 1;
    if (need > o->string_out_size) {
        char *p = o->cb.allocateMemory(need, 1);
        if (!p) return NULL;
        release(o, &o->string_out);
        o->string_out = p;
        o->string_out_size = need;
    }
    snprintf(o->string_out, o->string_out_size, "%s%s%s", o->string_param, o->string_in, number);
    return o->string_out;
}

/* ---------------------------------------------------------------------------------------- */
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2GetReal", vr, n, value);
    if (!allowed(o, "fmi2GetReal", S_GETTABLE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_REAL_PARAM: value[i] = o->real_param; break;
        case VR_REAL_IN: value[i] = o->real_in; break;
        case VR_REAL_OUT: value[i] = real_out(o); break;
        default: return FAIL(o, "fmi2GetReal: value reference %u is not a Real variable", vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2GetInteger", vr, n, value);
    if (!allowed(o, "fmi2GetInteger", S_GETTABLE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_INT_PARAM: value[i] = o->int_param; break;
        case VR_INT_IN: value[i] = o->int_in; break;
        case VR_INT_OUT: value[i] = int_out(o); break;
        case VR_COUNTER: value[i] = (fmi2Integer)o->counter; break;
        case VR_ENUM_PARAM: value[i] = o->enum_param; break;
        case VR_ENUM_IN: value[i] = o->enum_in; break;
        case VR_ENUM_OUT: value[i] = enum_out(o); break;
        default: return FAIL(o, "fmi2GetInteger: value reference %u is not an Integer or Enumeration variable", vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2GetBoolean", vr, n, value);
    if (!allowed(o, "fmi2GetBoolean", S_GETTABLE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_BOOL_PARAM: value[i] = o->bool_param; break;
        case VR_BOOL_IN: value[i] = o->bool_in; break;
        case VR_BOOL_OUT: value[i] = bool_out(o); break;
        default: return FAIL(o, "fmi2GetBoolean: value reference %u is not a Boolean variable", vr[i]);
        }
    }
    return fmi2OK;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String value[]) {
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2GetString", vr, n, value);
    if (!allowed(o, "fmi2GetString", S_GETTABLE)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_STRING_PARAM: value[i] = o->string_param; break;
        case VR_STRING_IN: value[i] = o->string_in; break;
        case VR_STRING_OUT:
            value[i] = string_out(o);
            if (!value[i]) return FAIL(o, "fmi2GetString: out of memory");
            break;
        default: return FAIL(o, "fmi2GetString: value reference %u is not a String variable", vr[i]);
        }
    }
    return fmi2OK;
}

/* Which states a variable of the value reference can be set in: 0 for none (an output), -1 for
 * no variable of that type. */
static int settable_states(fmi2ValueReference vr, const fmi2ValueReference *params, const fmi2ValueReference *inputs,
                           const fmi2ValueReference *outputs, size_t np, size_t ni, size_t no) {
    for (size_t i = 0; i < np; i++) if (params[i] == vr) return S_PARAMETER;
    for (size_t i = 0; i < ni; i++) if (inputs[i] == vr) return S_INPUT;
    for (size_t i = 0; i < no; i++) if (outputs[i] == vr) return 0;
    return -1;
}

static fmi2Status check_settable(const Inst *o, const char *fn, const char *type, fmi2ValueReference vr, int states) {
    if (states < 0) return FAIL(o, "%s: value reference %u is not a%s %s variable", fn, vr,
                                type[0] == 'I' || type[0] == 'E' ? "n" : "", type);
    if (states == 0) return FAIL(o, "%s: value reference %u is an output and cannot be set", fn, vr);
    if (!(o->state & (unsigned)states))
        return FAIL(o, "%s: value reference %u is a %s and cannot be set in state '%s'", fn, vr,
                    states == S_PARAMETER ? "fixed parameter" : "input", state_name(o->state));
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    static const fmi2ValueReference p[] = {VR_REAL_PARAM}, in[] = {VR_REAL_IN}, out[] = {VR_REAL_OUT};
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2SetReal", vr, n, value);
    if (!allowed(o, "fmi2SetReal", S_INPUT)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (check_settable(o, "fmi2SetReal", "Real", vr[i], settable_states(vr[i], p, in, out, 1, 1, 1)) != fmi2OK) return fmi2Error;
        if (!isfinite(value[i])) return FAIL(o, "fmi2SetReal: value %g for value reference %u is not finite", value[i], vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_REAL_PARAM) o->real_param = value[i];
        else o->real_in = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer value[]) {
    static const fmi2ValueReference p[] = {VR_INT_PARAM, VR_ENUM_PARAM}, in[] = {VR_INT_IN, VR_ENUM_IN},
                                    out[] = {VR_INT_OUT, VR_COUNTER, VR_ENUM_OUT};
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2SetInteger", vr, n, value);
    if (!allowed(o, "fmi2SetInteger", S_INPUT)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (check_settable(o, "fmi2SetInteger", "Integer or Enumeration", vr[i], settable_states(vr[i], p, in, out, 2, 2, 3)) != fmi2OK)
            return fmi2Error;
        if ((vr[i] == VR_ENUM_PARAM || vr[i] == VR_ENUM_IN) && (value[i] < 1 || value[i] > 3))
            return FAIL(o, "fmi2SetInteger: %d is not an item of Colour (red = 1, green = 2, blue = 3), value reference %u", value[i], vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        switch (vr[i]) {
        case VR_INT_PARAM: o->int_param = value[i]; break;
        case VR_INT_IN: o->int_in = value[i]; break;
        case VR_ENUM_PARAM: o->enum_param = value[i]; break;
        default: o->enum_in = value[i]; break;
        }
    }
    return fmi2OK;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean value[]) {
    static const fmi2ValueReference p[] = {VR_BOOL_PARAM}, in[] = {VR_BOOL_IN}, out[] = {VR_BOOL_OUT};
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2SetBoolean", vr, n, value);
    if (!allowed(o, "fmi2SetBoolean", S_INPUT)) return fmi2Error;
    for (size_t i = 0; i < n; i++) {
        if (check_settable(o, "fmi2SetBoolean", "Boolean", vr[i], settable_states(vr[i], p, in, out, 1, 1, 1)) != fmi2OK) return fmi2Error;
        if (value[i] != fmi2True && value[i] != fmi2False)
            return FAIL(o, "fmi2SetBoolean: %d is neither fmi2True (1) nor fmi2False (0), value reference %u", value[i], vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        if (vr[i] == VR_BOOL_PARAM) o->bool_param = value[i];
        else o->bool_in = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String value[]) {
    static const fmi2ValueReference p[] = {VR_STRING_PARAM}, in[] = {VR_STRING_IN}, out[] = {VR_STRING_OUT};
    char *copies[64];
    Inst *o = inst(c);
    CHECK_ARRAYS(o, "fmi2SetString", vr, n, value);
    if (!allowed(o, "fmi2SetString", S_INPUT)) return fmi2Error;
    if (n > sizeof copies / sizeof copies[0]) return FAIL(o, "fmi2SetString: at most 64 values in one call, got %zu", n);
    for (size_t i = 0; i < n; i++) {
        if (check_settable(o, "fmi2SetString", "String", vr[i], settable_states(vr[i], p, in, out, 1, 1, 1)) != fmi2OK) return fmi2Error;
        if (!value[i]) return FAIL(o, "fmi2SetString: null string for value reference %u", vr[i]);
    }
    for (size_t i = 0; i < n; i++) {
        copies[i] = dup_string(o, value[i]);
        if (!copies[i]) {
            for (size_t j = 0; j < i; j++) o->cb.freeMemory(copies[j]);
            return FAIL(o, "fmi2SetString: out of memory");
        }
    }
    for (size_t i = 0; i < n; i++) {
        char **slot = vr[i] == VR_STRING_PARAM ? &o->string_param : &o->string_in;
        release(o, slot);
        *slot = copies[i];
    }
    return fmi2OK;
}

