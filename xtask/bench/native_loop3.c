/* native_loop.c over the FMI 3.0 archives: dlopen both FMU binaries and make the calls a
 * Gauss-Seidel master makes (controller first) through the FMI 3.0 functions, with the
 * stimuli of scenarios/compliance.toml: per step fmi3GetFloat64/fmi3SetFloat64 of theta,
 * fmi3SetFloat64 of theta_ref = 0, fmi3DoStep of the controller, fmi3GetFloat64/fmi3SetFloat64
 * of tau, fmi3SetFloat64 of tau_ext = 0.5 sin(2 pi 0.4 t), fmi3DoStep of the plant; t_k = k H.
 * With RECORD = 1 it also reads the six recorded outputs after every step (one fmi3Get call
 * each), so that each row measures the same work as its FMI 2.0 twin in native_loop.c.
 *
 *   native_loop3 CTL_SO CTL_RESOURCES CTL_TOKEN PLANT_SO PLANT_RESOURCES PLANT_TOKEN MODEL STEPS RECORD
 *
 * The signatures are those of the standard's header, included from fmi3_types/fmi-3.0.2/headers
 * (`cargo xtask bench` passes -I). Value references, in the environment variable FSIC_BENCH_VRS,
 * are those of the packaged FMI 3.0 modelDescription.xml files, in the order of native_loop.c.
 * Prints "CPU_SECONDS PEAK_KB CHECKSUM" as native_loop.c does. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "fmi3Functions.h"

typedef struct {
    fmi3InstantiateCoSimulationTYPE *instantiate;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *exit_;
    fmi3GetFloat64TYPE *get_real;
    fmi3SetFloat64TYPE *set_real;
    fmi3SetInt32TYPE *set_int;
    fmi3GetBooleanTYPE *get_bool;
    fmi3DoStepTYPE *do_step;
    fmi3TerminateTYPE *terminate;
    fmi3FreeInstanceTYPE *free_instance;
} api;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String cat, fmi3String msg) {
    (void)cat;
    if (status > fmi3Warning) fprintf(stderr, "%s: %s\n", (const char *)env, msg);
}

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return p;
}

static api load(const char *so) {
    void *lib = dlopen(so, RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen %s: %s\n", so, dlerror()); exit(2); }
    api a;
    a.instantiate = sym(lib, "fmi3InstantiateCoSimulation");
    a.enter = sym(lib, "fmi3EnterInitializationMode");
    a.exit_ = sym(lib, "fmi3ExitInitializationMode");
    a.get_real = sym(lib, "fmi3GetFloat64");
    a.set_real = sym(lib, "fmi3SetFloat64");
    a.set_int = sym(lib, "fmi3SetInt32");
    a.get_bool = sym(lib, "fmi3GetBoolean");
    a.do_step = sym(lib, "fmi3DoStep");
    a.terminate = sym(lib, "fmi3Terminate");
    a.free_instance = sym(lib, "fmi3FreeInstance");
    return a;
}

#define CHECK(x) do { if ((x) != fmi3OK) { fprintf(stderr, "%s failed\n", #x); exit(3); } } while (0)

static double cpu_seconds(void) {
    struct rusage r;
    getrusage(RUSAGE_SELF, &r);
    return r.ru_utime.tv_sec + r.ru_stime.tv_sec + 1e-6 * (r.ru_utime.tv_usec + r.ru_stime.tv_usec);
}

static long peak_kb(void) {
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = 0;
    if (!f) return 0;
    while (fgets(line, sizeof line, f))
        if (strncmp(line, "VmHWM:", 6) == 0) kb = atol(line + 6);
    fclose(f);
    return kb;
}

/* One fmi3DoStep, with the out-arguments every step must pass. */
static fmi3Status step(const api *a, fmi3Instance c, double t, double h) {
    fmi3Boolean event, terminate, early;
    fmi3Float64 last;
    return a->do_step(c, t, h, fmi3True, &event, &terminate, &early, &last);
}

int main(int argc, char **argv) {
    if (argc != 10 || !getenv("FSIC_BENCH_VRS")) { fprintf(stderr, "usage: see the source\n"); return 2; }
    fmi3ValueReference v[12];
    if (sscanf(getenv("FSIC_BENCH_VRS"), "%u %u %u %u %u %u %u %u %u %u %u %u", &v[0], &v[1], &v[2],
               &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11]) != 12) return 2;
    fmi3ValueReference c_theta = v[0], c_ref = v[1], c_tau = v[2], c_dhat = v[3], c_sat = v[4],
                       c_q = v[5], c_ts = v[6], p_tau = v[7], p_ext = v[8], p_theta = v[9],
                       p_link = v[10], p_model = v[11];
    int model = atoi(argv[7]);
    long steps = atol(argv[8]);
    int record = atoi(argv[9]);
    const double h = 0.001, stop = steps * h;
    api c = load(argv[1]), p = load(argv[4]);
    fmi3Instance ci = c.instantiate("controller", argv[3], argv[2], fmi3False, fmi3False, fmi3False,
                                    fmi3False, NULL, 0, (fmi3InstanceEnvironment)"controller", logger, NULL);
    fmi3Instance pi = p.instantiate("plant", argv[6], argv[5], fmi3False, fmi3False, fmi3False,
                                    fmi3False, NULL, 0, (fmi3InstanceEnvironment)"plant", logger, NULL);
    if (!ci || !pi) { fprintf(stderr, "instantiation failed\n"); return 3; }
    int q_mode = 2;
    double ts = h, zero = 0.0, x;
    CHECK(c.set_int(ci, &c_q, 1, &q_mode, 1));
    CHECK(c.set_real(ci, &c_ts, 1, &ts, 1));
    CHECK(p.set_int(pi, &p_model, 1, &model, 1));
    CHECK(c.enter(ci, fmi3False, 0.0, 0.0, fmi3True, stop));
    CHECK(p.enter(pi, fmi3False, 0.0, 0.0, fmi3True, stop));
    CHECK(c.set_real(ci, &c_ref, 1, &zero, 1));
    CHECK(p.set_real(pi, &p_ext, 1, &zero, 1));
    CHECK(p.get_real(pi, &p_theta, 1, &x, 1));
    CHECK(c.set_real(ci, &c_theta, 1, &x, 1));
    CHECK(c.get_real(ci, &c_tau, 1, &x, 1));
    CHECK(p.set_real(pi, &p_tau, 1, &x, 1));
    CHECK(c.exit_(ci));
    CHECK(p.exit_(pi));
    double sum = 0.0, rec[6];
    fmi3Boolean sat;
    const double w = 2.0 * 3.141592653589793 * 0.4;
    double start = cpu_seconds();
    for (long k = 0; k < steps; k++) {
        double t = k * h;
        CHECK(p.get_real(pi, &p_theta, 1, &x, 1));
        CHECK(c.set_real(ci, &c_theta, 1, &x, 1));
        CHECK(c.set_real(ci, &c_ref, 1, &zero, 1));
        CHECK(step(&c, ci, t, h));
        CHECK(c.get_real(ci, &c_tau, 1, &x, 1));
        CHECK(p.set_real(pi, &p_tau, 1, &x, 1));
        double ext = 0.5 * sin(w * t);
        CHECK(p.set_real(pi, &p_ext, 1, &ext, 1));
        CHECK(step(&p, pi, t, h));
        if (record) {
            CHECK(p.get_real(pi, &p_ext, 1, &rec[0], 1));
            CHECK(p.get_real(pi, &p_theta, 1, &rec[1], 1));
            CHECK(p.get_real(pi, &p_link, 1, &rec[2], 1));
            CHECK(c.get_real(ci, &c_tau, 1, &rec[3], 1));
            CHECK(c.get_real(ci, &c_dhat, 1, &rec[4], 1));
            CHECK(c.get_bool(ci, &c_sat, 1, &sat, 1));
            sum += rec[1] + rec[3] + sat;
        }
    }
    double cpu = cpu_seconds() - start;
    CHECK(p.get_real(pi, &p_theta, 1, &x, 1));
    sum += x;
    c.terminate(ci);
    p.terminate(pi);
    c.free_instance(ci);
    p.free_instance(pi);
    printf("%.9f %ld %.17g\n", cpu, peak_kb(), sum);
    return 0;
}
