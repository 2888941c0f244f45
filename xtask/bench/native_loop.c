/* The closed loop of the two FMUs with no master at all: dlopen both FMU binaries and make
 * the calls a Gauss-Seidel master makes (controller first), with the stimuli of
 * scenarios/compliance.toml: per step fmi2GetReal/fmi2SetReal of theta, fmi2SetReal of
 * theta_ref = 0, fmi2DoStep of the controller, fmi2GetReal/fmi2SetReal of tau, fmi2SetReal of
 * tau_ext = 0.5 sin(2 pi 0.4 t), fmi2DoStep of the plant; t_k = k H. With RECORD = 1 it also
 * reads the six recorded outputs after every step (one fmi2Get call each, as the harness).
 * With the optional BATCH = 1 it sets each FMU's two inputs in one fmi2SetReal, as the
 * harness's master does (its connected input, then its stimulus).
 *
 *   native_loop CTL_SO CTL_URI CTL_GUID PLANT_SO PLANT_URI PLANT_GUID MODEL STEPS RECORD [BATCH]
 *
 * Value references are those of the packaged modelDescription.xml files, passed by
 * `cargo xtask bench` in the environment variable FSIC_BENCH_VRS as
 * "ctl.theta ctl.theta_ref ctl.tau ctl.d_hat ctl.saturated ctl.q_mode ctl.Ts
 *  plant.tau plant.tau_ext plant.theta plant.theta_link plant.model".
 * Prints "CPU_SECONDS PEAK_KB CHECKSUM": the CPU time of the stepping loop alone and VmHWM,
 * the peak resident memory of this process image. */
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

typedef void *comp;
typedef int (*inst_f)(const char *, int, const char *, const char *, const void *, int, int);
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*alloc)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *env;
} callbacks;

typedef struct {
    comp (*instantiate)(const char *, int, const char *, const char *, const callbacks *, int, int);
    int (*setup)(comp, int, double, double, int, double);
    int (*enter)(comp);
    int (*exit_)(comp);
    int (*get_real)(comp, const unsigned *, size_t, double *);
    int (*set_real)(comp, const unsigned *, size_t, const double *);
    int (*get_int)(comp, const unsigned *, size_t, int *);
    int (*set_int)(comp, const unsigned *, size_t, const int *);
    int (*get_bool)(comp, const unsigned *, size_t, int *);
    int (*do_step)(comp, double, double, int);
    int (*terminate)(comp);
    void (*free_instance)(comp);
} api;

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
    (void)env; (void)cat;
    if (status > 1) fprintf(stderr, "%s: %s\n", name, msg);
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
    a.instantiate = sym(lib, "fmi2Instantiate");
    a.setup = sym(lib, "fmi2SetupExperiment");
    a.enter = sym(lib, "fmi2EnterInitializationMode");
    a.exit_ = sym(lib, "fmi2ExitInitializationMode");
    a.get_real = sym(lib, "fmi2GetReal");
    a.set_real = sym(lib, "fmi2SetReal");
    a.get_int = sym(lib, "fmi2GetInteger");
    a.set_int = sym(lib, "fmi2SetInteger");
    a.get_bool = sym(lib, "fmi2GetBoolean");
    a.do_step = sym(lib, "fmi2DoStep");
    a.terminate = sym(lib, "fmi2Terminate");
    a.free_instance = sym(lib, "fmi2FreeInstance");
    return a;
}

#define CHECK(x) do { if ((x) != 0) { fprintf(stderr, "%s failed\n", #x); exit(3); } } while (0)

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

int main(int argc, char **argv) {
    if ((argc != 10 && argc != 11) || !getenv("FSIC_BENCH_VRS")) { fprintf(stderr, "usage: see the source\n"); return 2; }
    unsigned v[12];
    if (sscanf(getenv("FSIC_BENCH_VRS"), "%u %u %u %u %u %u %u %u %u %u %u %u", &v[0], &v[1], &v[2],
               &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10], &v[11]) != 12) return 2;
    unsigned c_theta = v[0], c_ref = v[1], c_tau = v[2], c_dhat = v[3], c_sat = v[4], c_q = v[5],
             c_ts = v[6], p_tau = v[7], p_ext = v[8], p_theta = v[9], p_link = v[10], p_model = v[11];
    int model = atoi(argv[7]);
    long steps = atol(argv[8]);
    int record = atoi(argv[9]);
    int batch = argc == 11 && atoi(argv[10]) != 0;
    const unsigned c_in[2] = {c_theta, c_ref}, p_in[2] = {p_tau, p_ext};
    const double h = 0.001, stop = steps * h;
    callbacks cb = {logger, calloc, free, NULL, NULL};
    api c = load(argv[1]), p = load(argv[4]);
    comp ci = c.instantiate("controller", 1, argv[3], argv[2], &cb, 0, 0);
    comp pi = p.instantiate("plant", 1, argv[6], argv[5], &cb, 0, 0);
    if (!ci || !pi) { fprintf(stderr, "instantiation failed\n"); return 3; }
    CHECK(c.setup(ci, 0, 0.0, 0.0, 1, stop));
    CHECK(p.setup(pi, 0, 0.0, 0.0, 1, stop));
    int q_mode = 2;
    double ts = h, zero = 0.0, x;
    CHECK(c.set_int(ci, &c_q, 1, &q_mode));
    CHECK(c.set_real(ci, &c_ts, 1, &ts));
    CHECK(p.set_int(pi, &p_model, 1, &model));
    CHECK(c.enter(ci));
    CHECK(p.enter(pi));
    CHECK(c.set_real(ci, &c_ref, 1, &zero));
    CHECK(p.set_real(pi, &p_ext, 1, &zero));
    CHECK(p.get_real(pi, &p_theta, 1, &x));
    CHECK(c.set_real(ci, &c_theta, 1, &x));
    CHECK(c.get_real(ci, &c_tau, 1, &x));
    CHECK(p.set_real(pi, &p_tau, 1, &x));
    CHECK(c.exit_(ci));
    CHECK(p.exit_(pi));
    double sum = 0.0, rec[6];
    int sat;
    const double w = 2.0 * 3.141592653589793 * 0.4;
    double start = cpu_seconds();
    for (long k = 0; k < steps; k++) {
        double t = k * h;
        CHECK(p.get_real(pi, &p_theta, 1, &x));
        if (batch) {
            const double in[2] = {x, zero};
            CHECK(c.set_real(ci, c_in, 2, in));
        } else {
            CHECK(c.set_real(ci, &c_theta, 1, &x));
            CHECK(c.set_real(ci, &c_ref, 1, &zero));
        }
        CHECK(c.do_step(ci, t, h, 1));
        CHECK(c.get_real(ci, &c_tau, 1, &x));
        double ext = 0.5 * sin(w * t);
        if (batch) {
            const double in[2] = {x, ext};
            CHECK(p.set_real(pi, p_in, 2, in));
        } else {
            CHECK(p.set_real(pi, &p_tau, 1, &x));
            CHECK(p.set_real(pi, &p_ext, 1, &ext));
        }
        CHECK(p.do_step(pi, t, h, 1));
        if (record) {
            CHECK(p.get_real(pi, &p_ext, 1, &rec[0]));
            CHECK(p.get_real(pi, &p_theta, 1, &rec[1]));
            CHECK(p.get_real(pi, &p_link, 1, &rec[2]));
            CHECK(c.get_real(ci, &c_tau, 1, &rec[3]));
            CHECK(c.get_real(ci, &c_dhat, 1, &rec[4]));
            CHECK(c.get_bool(ci, &c_sat, 1, &sat));
            sum += rec[1] + rec[3] + sat;
        }
    }
    double cpu = cpu_seconds() - start;
    CHECK(p.get_real(pi, &p_theta, 1, &x));
    sum += x;
    c.terminate(ci);
    p.terminate(pi);
    c.free_instance(ci);
    p.free_instance(pi);
    printf("%.9f %ld %.17g\n", cpu, peak_kb(), sum);
    return 0;
}
