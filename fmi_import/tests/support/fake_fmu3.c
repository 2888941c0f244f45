/*
 * A small FMI 3.0 co-simulation FMU written against the standard's C interface, compiled by
 * the tests with the system C compiler, for the failure paths the Reference FMUs never show.
 *
 * Model (value references):
 *   0 time         independent
 *   1 u            input, Float64, start 0
 *   2 y            output, Float64: y = k u on every get (direct feedthrough)
 *   3 x            output, Float64: x += u h per step
 *   4 k            parameter, Float64, start 1
 *   5 behaviour    parameter, Int32: what a step ending after fail_at does
 *                    0 nothing, 1 returns fail_status, 2 sets terminateSimulation,
 *                    3 returns early (earlyReturn, lastSuccessfulTime = t + h / 2),
 *                    4 returns fmi3Discard with terminateSimulation,
 *                    5 returns early as 3 does, with fmi3Warning
 *   6 fail_at      parameter, Float64, start 1e300
 *   7 fail_status  parameter, Int32, start 3 (fmi3Error)
 *   8 v            output, Float32[3]: v[i] = (i + 1) x
 *   9 positive     output, Boolean: x > 0
 *  10 n            output, UInt16: steps taken
 *  11 label        parameter, String, start "a"
 *  12 blob         parameter, Binary, start 01 02
 *  13 short_get    parameter, Boolean: Get of v with fewer values than it has is answered
 *                  with fmi3Error (the FMU checks nValues, as the standard asks)
 *
 * With -DSHORT_WRITE every get leaves its last value as it was and returns fmi3OK (the
 * types without variables write zeros before it), as an FMU that miscounts its values would.
 *
 * Every step logs "step <t>" in category logEvents through the instanceEnvironment it was
 * given; with -DLOG_NULL_ENV it passes NULL there instead.
 */
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef FAKE_TOKEN
#define FAKE_TOKEN "{fake3-token}"
#endif

typedef void *fmi3Instance;
typedef void *fmi3InstanceEnvironment;
typedef unsigned int fmi3ValueReference;
typedef const char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef enum { fmi3OK, fmi3Warning, fmi3Discard, fmi3Error, fmi3Fatal } fmi3Status;
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment, fmi3Status, fmi3String,
                                       fmi3String);
typedef void (*fmi3IntermediateUpdateCallback)(void);

#define EXPORT __attribute__((visibility("default")))

/* A getter: exported, or under SHORT_WRITE the body the exported wrapper (at the end) calls. */
#ifdef SHORT_WRITE
#define GETTER(name) static fmi3Status get_##name
#else
#define GETTER(name) EXPORT fmi3Status fmi3Get##name
#endif

typedef struct {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    double u, x, k, fail_at, t;
    int behaviour, fail_status;
    unsigned n;
    bool short_get;
    char label[64];
    fmi3Byte blob[16];
    size_t blob_size;
} Fake;

static void say(Fake *f, fmi3Status status, const char *category, const char *message) {
    if (f->log) {
#ifdef LOG_NULL_ENV
        f->log(NULL, status, category, message);
#else
        f->log(f->env, status, category, message);
#endif
    }
}

EXPORT const char *fmi3GetVersion(void) { return "3.0"; }

EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance i, bool on, size_t n, const fmi3String c[]) {
    (void)i; (void)on; (void)n; (void)c;
    return fmi3OK;
}

EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String name, fmi3String token, fmi3String resources, bool visible, bool logging_on,
    bool event_mode_used, bool early_return_allowed, const fmi3ValueReference required[],
    size_t n_required, fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
    fmi3IntermediateUpdateCallback update) {
    (void)name; (void)resources; (void)visible; (void)logging_on; (void)required;
    if (event_mode_used || early_return_allowed || n_required != 0 || update != NULL) {
        if (log) log(env, fmi3Error, "logStatusError", "unexpected instantiation flags");
        return NULL;
    }
    if (token == NULL || strcmp(token, FAKE_TOKEN) != 0) {
        if (log) log(env, fmi3Error, "logStatusError", "wrong instantiationToken");
        return NULL;
    }
    Fake *f = calloc(1, sizeof(Fake));
    f->env = env;
    f->log = log;
    f->k = 1.0;
    f->fail_at = 1e300;
    f->fail_status = fmi3Error;
    strcpy(f->label, "a");
    f->blob[0] = 1;
    f->blob[1] = 2;
    f->blob_size = 2;
    return f;
}

EXPORT void fmi3FreeInstance(fmi3Instance i) { free(i); }

EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance i, bool tol_defined, double tol,
                                              double start, bool stop_defined, double stop) {
    Fake *f = i;
    char text[128];
    snprintf(text, sizeof text, "init %d %g %.17g %d %.17g", tol_defined, tol, start,
             stop_defined, stop);
    say(f, fmi3OK, "logEvents", text);
    f->t = start;
    return fmi3OK;
}

EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance i) { (void)i; return fmi3OK; }
EXPORT fmi3Status fmi3Terminate(fmi3Instance i) { (void)i; return fmi3OK; }

/* Unknown references and types the model does not have are errors. */
static fmi3Status bad(Fake *f, const char *what) {
    say(f, fmi3Error, "logStatusError", what);
    return fmi3Error;
}

GETTER(Float64)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                 double v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        switch (vr[j]) {
        case 0: v[j] = f->t; break;
        case 1: v[j] = f->u; break;
        case 2: v[j] = f->k * f->u; break;
        case 3: v[j] = f->x; break;
        case 4: v[j] = f->k; break;
        case 6: v[j] = f->fail_at; break;
        default: return bad(f, "Float64 reference");
        }
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetFloat64(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                 const double v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        switch (vr[j]) {
        case 1: f->u = v[j]; break;
        case 4: f->k = v[j]; break;
        case 6: f->fail_at = v[j]; break;
        default: return bad(f, "Float64 reference");
        }
    }
    return fmi3OK;
}

GETTER(Int32)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                               int32_t v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] == 5) v[j] = f->behaviour;
        else if (vr[j] == 7) v[j] = f->fail_status;
        else return bad(f, "Int32 reference");
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetInt32(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                               const int32_t v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] == 5) f->behaviour = v[j];
        else if (vr[j] == 7) f->fail_status = v[j];
        else return bad(f, "Int32 reference");
    }
    return fmi3OK;
}

/* v is three values: nValues counts every element. */
GETTER(Float32)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                 float v[], size_t nv) {
    Fake *f = i;
    size_t k = 0;
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] != 8) return bad(f, "Float32 reference");
        for (int e = 0; e < 3; e++) {
            if (k == nv) return bad(f, "nValues is less than the elements asked for");
            v[k++] = (float)((e + 1) * f->x);
        }
    }
    return k == nv ? fmi3OK : bad(f, "nValues");
}

GETTER(Boolean)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                 bool v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] == 9) v[j] = f->x > 0;
        else if (vr[j] == 13) v[j] = f->short_get;
        else return bad(f, "Boolean reference");
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetBoolean(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                 const bool v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] == 13) f->short_get = v[j];
        else return bad(f, "Boolean reference");
    }
    return fmi3OK;
}

GETTER(UInt16)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                uint16_t v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] != 10) return bad(f, "UInt16 reference");
        v[j] = (uint16_t)f->n;
    }
    return fmi3OK;
}

GETTER(String)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                fmi3String v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] != 11) return bad(f, "String reference");
        v[j] = f->label;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetString(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                const fmi3String v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] != 11 || strlen(v[j]) >= sizeof f->label) return bad(f, "String reference");
        strcpy(f->label, v[j]);
    }
    return fmi3OK;
}

GETTER(Binary)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                size_t sizes[], fmi3Binary v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] != 12) return bad(f, "Binary reference");
        sizes[j] = f->blob_size;
        v[j] = f->blob;
    }
    return fmi3OK;
}

EXPORT fmi3Status fmi3SetBinary(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                const size_t sizes[], const fmi3Binary v[], size_t nv) {
    Fake *f = i;
    if (nv != nvr) return bad(f, "nValues");
    for (size_t j = 0; j < nvr; j++) {
        if (vr[j] != 12 || sizes[j] > sizeof f->blob) return bad(f, "Binary reference");
        memcpy(f->blob, v[j], sizes[j]);
        f->blob_size = sizes[j];
    }
    return fmi3OK;
}

#ifdef SHORT_WRITE
#define SHORT 1
#else
#define SHORT 0
#endif

/* The types the model has no variable of. */
#define NONE(T, name, ctype)                                                                  \
    GETTER(name)(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, ctype v[],        \
                 size_t nv) {                                                                 \
        (void)vr; (void)nvr;                                                                  \
        if (SHORT) {                                                                          \
            for (size_t k = 0; k < nv; k++) v[k] = 0;                                         \
            return fmi3OK;                                                                    \
        }                                                                                     \
        return bad(i, #name " reference");                                                    \
    }                                                                                         \
    EXPORT fmi3Status fmi3Set##name(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, \
                                    const ctype v[], size_t nv) {                             \
        (void)vr; (void)nvr; (void)v; (void)nv;                                               \
        return bad(i, #name " reference");                                                    \
    }
NONE(T, Int8, int8_t)
NONE(T, UInt8, uint8_t)
NONE(T, Int16, int16_t)
NONE(T, UInt32, uint32_t)
NONE(T, Int64, int64_t)
NONE(T, UInt64, uint64_t)

EXPORT fmi3Status fmi3SetFloat32(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                 const float v[], size_t nv) {
    (void)vr; (void)nvr; (void)v; (void)nv;
    return bad(i, "Float32 reference");
}

EXPORT fmi3Status fmi3SetUInt16(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                const uint16_t v[], size_t nv) {
    (void)vr; (void)nvr; (void)v; (void)nv;
    return bad(i, "UInt16 reference");
}

EXPORT fmi3Status fmi3DoStep(fmi3Instance i, double t, double h, bool no_set_prior,
                             bool *event_handling_needed, bool *terminate, bool *early_return,
                             double *last_successful_time) {
    Fake *f = i;
    char text[64];
    (void)no_set_prior;
    snprintf(text, sizeof text, "step %.17g", t);
    say(f, fmi3OK, "logEvents", text);
    *event_handling_needed = false;
    *terminate = false;
    *early_return = false;
    /* Deliberately wrong, as the Reference FMUs' can be: only read after an early return. */
    *last_successful_time = -1.0;
    if (t + h > f->fail_at) {
        switch (f->behaviour) {
        case 1:
            say(f, (fmi3Status)f->fail_status, "logStatusError", "failing as asked");
            return (fmi3Status)f->fail_status;
        case 2:
            *terminate = true;
            break;
        case 3:
            *early_return = true;
            *last_successful_time = t + h / 2;
            return fmi3OK;
        case 4:
            *terminate = true;
            return fmi3Discard;
        case 5:
            *early_return = true;
            *last_successful_time = t + h / 2;
            return fmi3Warning;
        default:
            break;
        }
    }
    f->x += f->u * h;
    f->t = t + h;
    f->n++;
    return fmi3OK;
}

#ifdef SHORT_WRITE
/* The exported getters: the model's get, with the last value's bytes put back as they were
   (copied as bytes, so that a bool holding the importer's canary stays as it was). */
#define SHORT_GETTER(name, ctype)                                                              \
    EXPORT fmi3Status fmi3Get##name(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr, \
                                    ctype v[], size_t nv) {                                   \
        unsigned char kept[sizeof(ctype)];                                                    \
        if (nv > 0) memcpy(kept, &v[nv - 1], sizeof kept);                                    \
        fmi3Status status = get_##name(i, vr, nvr, v, nv);                                    \
        if (nv > 0) memcpy(&v[nv - 1], kept, sizeof kept);                                    \
        return status;                                                                        \
    }
SHORT_GETTER(Float32, float)
SHORT_GETTER(Float64, double)
SHORT_GETTER(Int8, int8_t)
SHORT_GETTER(UInt8, uint8_t)
SHORT_GETTER(Int16, int16_t)
SHORT_GETTER(UInt16, uint16_t)
SHORT_GETTER(Int32, int32_t)
SHORT_GETTER(UInt32, uint32_t)
SHORT_GETTER(Int64, int64_t)
SHORT_GETTER(UInt64, uint64_t)
SHORT_GETTER(Boolean, bool)
SHORT_GETTER(String, fmi3String)

EXPORT fmi3Status fmi3GetBinary(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                size_t sizes[], fmi3Binary v[], size_t nv) {
    fmi3Binary kept;
    if (nv > 0) kept = v[nv - 1];
    fmi3Status status = get_Binary(i, vr, nvr, sizes, v, nv);
    if (nv > 0) v[nv - 1] = kept;
    return status;
}
#endif
