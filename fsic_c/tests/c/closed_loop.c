/* The closed loop of the FSIC C library and the plant FMU's binary, with no master: the calls
 * a Gauss-Seidel master makes with the controller first, as `harness run` makes them on the
 * FMU pair (tests/closed_loop.rs compares the two bit for bit).
 *
 *   closed_loop PLANT_SO PLANT_URI PLANT_GUID MODEL Q_MODE STEPS
 *
 * The plant's value references come in FSIC_PLANT_VRS as "tau tau_ext theta model theta0".
 * The excitation is that of tests/tests/closed_loop.rs: theta0 = 0.05 rad on the plant, a
 * theta_ref step of 0.1 rad at 1 s, tau_ext = 0.5 sin(2 pi 0.4 t) N m, H = Ts = 1 ms,
 * t_k = k H. Each stimulus is computed as the harness computes it (signal.rs), in the same
 * order of operations.
 *
 * Prints "build_id ID", then one line per step with the values at t_{k+1}: the plant's theta
 * and the controller's outputs, as %.17g (which reads back to the same double). */
#include <dlfcn.h>
#include <math.h>
#include <stdalign.h>
#include <stdio.h>
#include <stdlib.h>

#include "fsic.h"

typedef void *comp;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*alloc)(size_t, size_t);
    void (*free)(void *);
    void (*step_finished)(void *, int);
    void *env;
} callbacks;

static void logger(void *env, const char *name, int status, const char *cat, const char *msg, ...) {
    (void)env; (void)cat;
    if (status > 1) fprintf(stderr, "%s: %s\n", name, msg);
}

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) { fprintf(stderr, "missing %s\n", name); exit(2); }
    return p;
}

#define CHECK(x) do { if ((x) != 0) { fprintf(stderr, "%s failed\n", #x); exit(3); } } while (0)
#define FSIC(x) do { int32_t c_ = (x); if (c_ != FSIC_OK) { \
    fprintf(stderr, "%s: %s\n", #x, fsic_error_text(c_)); exit(4); } } while (0)

/* The harness's time comparison: t has reached `at` (within 1e-9 relative). */
static int reached(double t, double at) {
    return t >= at || t == at || fabs(t - at) <= 1e-9 * fmax(fabs(t), fabs(at));
}

/* The controller's memory: a static buffer, as firmware would have it. */
static alignas(16) unsigned char memory[8192];

int main(int argc, char **argv) {
    if (argc != 7 || !getenv("FSIC_PLANT_VRS")) { fprintf(stderr, "usage: see the source\n"); return 2; }
    unsigned vr_tau, vr_ext, vr_theta, vr_model, vr_theta0;
    if (sscanf(getenv("FSIC_PLANT_VRS"), "%u %u %u %u %u", &vr_tau, &vr_ext, &vr_theta, &vr_model,
               &vr_theta0) != 5) return 2;
    int model = atoi(argv[4]);
    int32_t q_mode = atoi(argv[5]);
    long steps = atol(argv[6]);
    const double h = 1e-3, pi = 3.14159265358979323846;
    const double ref_time = 1.0, ref_after = 0.1, push_amplitude = 0.5, push_frequency = 0.4;
    const double theta0 = 0.05;

    if (fsic_size() > sizeof memory || fsic_align() > 16) { fprintf(stderr, "memory too small\n"); return 2; }
    FsicParams p;
    FSIC(fsic_params_default(&p));
    p.q_mode = q_mode;
    void *ctl = memory;
    FSIC(fsic_init(ctl, &p));
    printf("build_id %s\n", fsic_build_id());

    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) { fprintf(stderr, "dlopen %s: %s\n", argv[1], dlerror()); return 2; }
    comp (*instantiate)(const char *, int, const char *, const char *, const callbacks *, int, int) =
        sym(lib, "fmi2Instantiate");
    int (*setup)(comp, int, double, double, int, double) = sym(lib, "fmi2SetupExperiment");
    int (*enter)(comp) = sym(lib, "fmi2EnterInitializationMode");
    int (*exit_init)(comp) = sym(lib, "fmi2ExitInitializationMode");
    int (*get_real)(comp, const unsigned *, size_t, double *) = sym(lib, "fmi2GetReal");
    int (*set_real)(comp, const unsigned *, size_t, const double *) = sym(lib, "fmi2SetReal");
    int (*set_int)(comp, const unsigned *, size_t, const int *) = sym(lib, "fmi2SetInteger");
    int (*do_step)(comp, double, double, int) = sym(lib, "fmi2DoStep");
    int (*terminate)(comp) = sym(lib, "fmi2Terminate");
    void (*free_instance)(comp) = sym(lib, "fmi2FreeInstance");

    callbacks cb = {logger, calloc, free, NULL, NULL};
    comp plant = instantiate("plant", 1, argv[3], argv[2], &cb, 0, 0);
    if (!plant) { fprintf(stderr, "instantiation failed\n"); return 3; }
    CHECK(setup(plant, 0, 0.0, 0.0, 1, steps * h));
    CHECK(set_int(plant, &vr_model, 1, &model));
    CHECK(set_real(plant, &vr_theta0, 1, &theta0));
    CHECK(enter(plant));
    /* Initialisation: the stimuli at t0, then the initial exchange (the controller sees the
     * plant's initial angle; the plant gets tau = 0, the controller's output before its first
     * tick). */
    double theta, tau = 0.0, ext = 0.0 + push_amplitude * sin(2.0 * pi * push_frequency * (0.0 - 0.0) + 0.0);
    CHECK(set_real(plant, &vr_ext, 1, &ext));
    CHECK(get_real(plant, &vr_theta, 1, &theta));
    CHECK(set_real(plant, &vr_tau, 1, &tau));
    CHECK(exit_init(plant));

    for (long k = 0; k < steps; k++) {
        double t = 0.0 + (double)k * h;
        CHECK(get_real(plant, &vr_theta, 1, &theta));
        double theta_ref = reached(t, ref_time) ? ref_after : 0.0;
        FsicOutputs out;
        FSIC(fsic_step(ctl, theta_ref, theta, &out));
        CHECK(set_real(plant, &vr_tau, 1, &out.tau));
        ext = reached(t, 0.0) ? 0.0 + push_amplitude * sin(2.0 * pi * push_frequency * (t - 0.0) + 0.0) : 0.0;
        CHECK(set_real(plant, &vr_ext, 1, &ext));
        CHECK(do_step(plant, t, h, 1));
        CHECK(get_real(plant, &vr_theta, 1, &theta));
        printf("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %d\n", theta, out.tau, out.d_hat,
               out.omega_hat, out.error, out.u_fb, out.u_ff, (int)out.saturated);
    }
    terminate(plant);
    free_instance(plant);
    return 0;
}
