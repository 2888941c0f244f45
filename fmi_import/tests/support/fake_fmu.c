/*
 * A small FMI 2.0 co-simulation FMU written against the standard's C interface, compiled by
 * the tests with the system C compiler. It lets the loader, the instance wrapper and the
 * command line be tested end to end, including the failure paths a real FMU rarely shows.
 *
 * Model (value references):
 *   0 k            parameter, fixed, Real, start 1
 *   1 u            input, continuous, Real, start 0
 *   2 x            output, continuous: x += k u h per step when mode = on (no feedthrough)
 *   3 y            output, continuous: y = k u, evaluated on every get (direct feedthrough)
 *   4 n            output, discrete, Integer: steps taken
 *   5 mode         parameter, fixed, Enumeration Mode (off = 0, on = 1), start 1
 *   6 fail_at      parameter, fixed, Real: a step ending after this time fails
 *   7 fail_status  parameter, fixed, Integer: the status of that failure (2, 3 or 4)
 *   8 discard_terminates  parameter, fixed, Boolean: fmi2Terminated after a discard
 *   9 label        parameter, fixed, String
 *
 * Compiled with -DX_START=<value>, x starts at that value instead of 0.
 * Compiled with -DINIT_READS_INPUT, fmi2EnterInitializationMode solves the initialisation
 * there, as OpenModelica's FMUs do: x takes the value u has at that moment.
 * Compiled with -DSTEP_SLEEP_US=<microseconds>, every fmi2DoStep sleeps that long first.
 * Compiled with -DFAIL_ENTER_INIT, fmi2EnterInitializationMode returns fmi2Error.
 * Compiled with -DSHORT_WRITE, every get leaves its last value as it was and returns fmi2OK,
 * as an FMU that miscounts its values would.
 *
 * With HARNESS_FAKE_TRACE set to a file name, every call is appended to that file as
 * "<instance> <function> [arguments]", so a test can check which calls a master made.
 * Compiled with -DONLY_A_FEW, the binary exports just three functions. Compiled with
 * -DLOG_ENV_IS_COMPONENT it logs, from fmi2EnterInitializationMode on, with its own component
 * pointer as componentEnvironment, as FMUs built with an old cppfmu do.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef X_START
#define X_START 0.0
#endif

#ifndef FAKE_GUID
#define FAKE_GUID "{fake-0000-guid}"
#endif

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String,
                                   fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

typedef struct {
    double k, u, x, y;
    int n, mode;
    double fail_at;
    int fail_status, discard_terminates;
    double time, last_successful;
    int terminated;
} Model;

typedef struct {
    char name[64];
    char label[64];
    fmi2CallbackFunctions cb;
    Model m;
} Instance;

#define EXPORT __attribute__((visibility("default")))

/* How many of the n values asked for a get writes. */
#ifdef SHORT_WRITE
#define WRITTEN(n) ((n) > 0 ? (n) - 1 : 0)
#else
#define WRITTEN(n) (n)
#endif

static void trace(Instance *inst, const char *function, const char *format, ...) {
    const char *file = getenv("HARNESS_FAKE_TRACE");
    FILE *out;
    va_list args;
    if (file == NULL || file[0] == '\0') {
        return;
    }
    out = fopen(file, "a");
    if (out == NULL) {
        return;
    }
    fprintf(out, "%s %s", inst ? inst->name : "-", function);
    if (format != NULL) {
        fputc(' ', out);
        va_start(args, format);
        vfprintf(out, format, args);
        va_end(args);
    }
    fputc('\n', out);
    fclose(out);
}

EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *cb,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    Instance *inst;
    (void)visible;
    (void)loggingOn;
    if (cb == NULL || cb->logger == NULL || name == NULL) {
        return NULL;
    }
    if (guid == NULL || strcmp(guid, FAKE_GUID) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "wrong GUID %s, expected %s", guid ? guid : "(null)", FAKE_GUID);
        return NULL;
    }
    if (type != fmi2CoSimulation) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "only co-simulation is supported");
        return NULL;
    }
    if (resources == NULL || strncmp(resources, "file:///", 8) != 0) {
        cb->logger(cb->componentEnvironment, name, fmi2Error, "logStatusError",
                   "bad resource location %s", resources ? resources : "(null)");
        return NULL;
    }
    inst = (Instance *)calloc(1, sizeof(Instance));
    strncpy(inst->name, name, sizeof inst->name - 1);
    strcpy(inst->label, "a");
    inst->cb = *cb;
    inst->m.k = 1.0;
    inst->m.x = X_START;
    inst->m.mode = 1;
    inst->m.fail_at = 1e300;
    inst->m.fail_status = fmi2Error;
    inst->m.discard_terminates = 1;
    trace(inst, "fmi2Instantiate", NULL);
    cb->logger(cb->componentEnvironment, name, fmi2OK, "logEvents", "instantiated %s (%d%%)",
               name, 100);
    return inst;
}

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSet) {
    Instance *inst = (Instance *)c;
    Model *m = &inst->m;
    (void)noSet;
#ifdef STEP_SLEEP_US
    usleep(STEP_SLEEP_US);
#endif
    trace(inst, "fmi2DoStep", "%.17g %.17g", t, h);
    if (t + h > m->fail_at) {
        if (m->fail_status == fmi2Discard) {
            m->last_successful = t + h / 2;
            m->terminated = m->discard_terminates;
            inst->cb.logger(inst->cb.componentEnvironment, inst->name, fmi2Discard,
                            "logStatusDiscard", "state not finite after t = %g",
                            m->last_successful);
            return fmi2Discard;
        }
        inst->cb.logger(inst->cb.componentEnvironment, inst->name,
                        (fmi2Status)m->fail_status, "logStatusError", "step from t = %g failed",
                        t);
        return (fmi2Status)m->fail_status;
    }
    if (m->mode == 1) {
        m->x += m->k * m->u * h;
    }
    m->y = m->k * m->u;
    m->n += 1;
    m->time = t + h;
    m->last_successful = m->time;
    return fmi2OK;
}

#ifndef ONLY_A_FEW

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n,
                                      const fmi2String categories[]) {
    (void)on;
    (void)n;
    (void)categories;
    trace((Instance *)c, "fmi2SetDebugLogging", NULL);
    return fmi2OK;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    trace((Instance *)c, "fmi2FreeInstance", NULL);
    free(c);
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol,
                                      fmi2Real start, fmi2Boolean stopDef, fmi2Real stop) {
    Instance *inst = (Instance *)c;
    (void)tolDef;
    (void)tol;
    trace(inst, "fmi2SetupExperiment", "%.17g %d %.17g", start, stopDef, stop);
    inst->m.time = start;
    return fmi2OK;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    trace((Instance *)c, "fmi2EnterInitializationMode", NULL);
#ifdef INIT_READS_INPUT
    ((Instance *)c)->m.x = ((Instance *)c)->m.u;
#endif
#ifdef FAIL_ENTER_INIT
    {
        Instance *inst = (Instance *)c;
        inst->cb.logger(inst->cb.componentEnvironment, inst->name, fmi2Error, "logStatusError",
                        "initialisation failed");
        return fmi2Error;
    }
#endif
#ifdef LOG_ENV_IS_COMPONENT
    {
        Instance *inst = (Instance *)c;
        inst->cb.componentEnvironment = inst;
        inst->cb.logger(inst->cb.componentEnvironment, inst->name, fmi2Error, "logStatusError",
                        "FMI function not supported: %s", "fmi2GetBooleanStatus");
    }
#endif
    return fmi2OK;
}

EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    Instance *inst = (Instance *)c;
    trace(inst, "fmi2ExitInitializationMode", "u=%.17g", inst->m.u);
    inst->m.y = inst->m.k * inst->m.u;
    return fmi2OK;
}

EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    trace((Instance *)c, "fmi2Terminate", NULL);
    return fmi2OK;
}

EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    Instance *inst = (Instance *)c;
    trace(inst, "fmi2Reset", NULL);
    memset(&inst->m, 0, sizeof inst->m);
    inst->m.k = 1.0;
    inst->m.mode = 1;
    inst->m.fail_at = 1e300;
    inst->m.fail_status = fmi2Error;
    inst->m.discard_terminates = 1;
    return fmi2OK;
}

static double *real_ref(Model *m, fmi2ValueReference vr) {
    switch (vr) {
    case 0: return &m->k;
    case 1: return &m->u;
    case 2: return &m->x;
    case 3: return &m->y;
    case 6: return &m->fail_at;
    default: return NULL;
    }
}

static int *int_ref(Model *m, fmi2ValueReference vr) {
    switch (vr) {
    case 4: return &m->n;
    case 5: return &m->mode;
    case 7: return &m->fail_status;
    default: return NULL;
    }
}

static fmi2Status bad_vr(Instance *inst, const char *function, fmi2ValueReference vr) {
    inst->cb.logger(inst->cb.componentEnvironment, inst->name, fmi2Error, "logStatusError",
                    "%s: unknown value reference %u", function, vr);
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              fmi2Real v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < WRITTEN(n); i++) {
        double *p = real_ref(&inst->m, vr[i]);
        if (p == NULL) return bad_vr(inst, "fmi2GetReal", vr[i]);
        /* y has direct feedthrough: it follows u at once, also in initialisation mode. */
        v[i] = vr[i] == 3 ? inst->m.k * inst->m.u : *p;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                              const fmi2Real v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        double *p = real_ref(&inst->m, vr[i]);
        if (p == NULL || vr[i] == 2 || vr[i] == 3) return bad_vr(inst, "fmi2SetReal", vr[i]);
        trace(inst, "fmi2SetReal", "%u=%.17g", vr[i], v[i]);
        *p = v[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Integer v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < WRITTEN(n); i++) {
        int *p = int_ref(&inst->m, vr[i]);
        if (p == NULL) return bad_vr(inst, "fmi2GetInteger", vr[i]);
        v[i] = *p;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Integer v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        int *p = int_ref(&inst->m, vr[i]);
        if (p == NULL || vr[i] == 4) return bad_vr(inst, "fmi2SetInteger", vr[i]);
        trace(inst, "fmi2SetInteger", "%u=%d", vr[i], v[i]);
        *p = v[i];
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 fmi2Boolean v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < WRITTEN(n); i++) {
        if (vr[i] != 8) return bad_vr(inst, "fmi2GetBoolean", vr[i]);
        v[i] = inst->m.discard_terminates;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                 const fmi2Boolean v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != 8) return bad_vr(inst, "fmi2SetBoolean", vr[i]);
        inst->m.discard_terminates = v[i] != 0;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                fmi2String v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < WRITTEN(n); i++) {
        if (vr[i] != 9) return bad_vr(inst, "fmi2GetString", vr[i]);
        v[i] = inst->label;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                const fmi2String v[]) {
    Instance *inst = (Instance *)c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] != 9) return bad_vr(inst, "fmi2SetString", vr[i]);
        strncpy(inst->label, v[i], sizeof inst->label - 1);
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *state) {
    Instance *inst = (Instance *)c;
    if (*state == NULL) *state = malloc(sizeof(Model));
    memcpy(*state, &inst->m, sizeof(Model));
    trace(inst, "fmi2GetFMUstate", NULL);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    Instance *inst = (Instance *)c;
    memcpy(&inst->m, state, sizeof(Model));
    return fmi2OK;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    trace((Instance *)c, "fmi2FreeFMUstate", NULL);
    free(*state);
    *state = NULL;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    (void)c;
    (void)state;
    *size = sizeof(Model);
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[],
                                        size_t size) {
    (void)c;
    if (size != sizeof(Model)) return fmi2Error;
    memcpy(bytes, state, size);
    return fmi2OK;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size,
                                          fmi2FMUstate *state) {
    (void)c;
    if (size != sizeof(Model)) return fmi2Error;
    if (*state == NULL) *state = malloc(sizeof(Model));
    memcpy(*state, bytes, size);
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                               size_t nu, const fmi2ValueReference z[],
                                               size_t nz, const fmi2Real dz[], fmi2Real du[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dz; (void)du;
    return fmi2Error;
}

EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                              size_t n, const fmi2Integer order[],
                                              const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}

EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                               size_t n, const fmi2Integer order[],
                                               fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}

#ifndef OMIT_CANCEL_STEP
EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    (void)c;
    return fmi2Error;
}
#endif

EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) {
    (void)c;
    (void)s;
    *v = fmi2OK;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) {
    Instance *inst = (Instance *)c;
    trace(inst, "fmi2GetRealStatus", "%d", (int)s);
    if (s != fmi2LastSuccessfulTime) return fmi2Discard;
    *v = inst->m.last_successful;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) {
    (void)c;
    (void)s;
    (void)v;
    return fmi2Discard;
}

EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) {
    Instance *inst = (Instance *)c;
    trace(inst, "fmi2GetBooleanStatus", "%d", (int)s);
    if (s != fmi2Terminated) return fmi2Discard;
    *v = inst->m.terminated;
    return fmi2OK;
}

EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) {
    (void)c;
    (void)s;
    *v = "";
    return fmi2Discard;
}

#endif /* ONLY_A_FEW */
