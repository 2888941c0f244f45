/* The stack each entry point of the library uses, measured by painting: each call runs on a
 * stack of its own (makecontext), filled with a pattern beforehand; the bytes no longer
 * holding the pattern afterwards are the deepest the call reached. The same measurement of an
 * empty job (the context's own start frame) is subtracted.
 *
 * Prints "NAME BYTES" for fsic_init, fsic_step, fsic_retune (a change of every filter, so that
 * each one is re-seated), fsic_reset and fsic_error_text. */
#include <stdalign.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ucontext.h>

#include "fsic.h"

#define STACK_BYTES (256 * 1024)
#define PATTERN 0xA5

static alignas(16) unsigned char stack[STACK_BYTES];
static alignas(16) unsigned char memory[8192];
static ucontext_t caller, callee;
static void (*job)(void);
static FsicParams params;
static volatile double sink;

static void run_job(void) { job(); }

static size_t painted_use(void (*f)(void)) {
    memset(stack, PATTERN, sizeof stack);
    if (getcontext(&callee) != 0) exit(2);
    callee.uc_stack.ss_sp = stack;
    callee.uc_stack.ss_size = sizeof stack;
    callee.uc_link = &caller;
    job = f;
    makecontext(&callee, run_job, 0);
    if (swapcontext(&caller, &callee) != 0) exit(2);
    /* The stack grows down: untouched bytes are at the bottom of the buffer. */
    size_t untouched = 0;
    while (untouched < sizeof stack && stack[untouched] == PATTERN) untouched++;
    return sizeof stack - untouched;
}

#define FSIC(x) do { int32_t c_ = (x); if (c_ != FSIC_OK) { \
    fprintf(stderr, "%s: %s\n", #x, fsic_error_text(c_)); exit(4); } } while (0)

static void nothing(void) {}

static void init(void) { FSIC(fsic_init(memory, &params)); }

static void step(void) {
    FsicOutputs out;
    /* The first tick (bumpless start), then ticks that saturate and ticks that do not. */
    for (int k = 0; k < 2000; k++) {
        double theta = 0.3 * (double)(k % 97) / 97.0, theta_ref = k < 1000 ? 100.0 : 0.1;
        FSIC(fsic_step(memory, theta_ref, theta, &out));
        sink = out.tau;
    }
}

static void retune(void) {
    FsicParams q = params;
    q.Jn *= 1.1; q.Bn *= 1.2; q.Kp *= 1.3; q.tau_q *= 1.4; q.tau_u *= 0.9; q.tau_l *= 0.8;
    q.tau_qi *= 1.2; q.tau_qo *= 0.8; q.fspac_A *= 0.5; q.fspac_M *= 1.5; q.fspac_D *= 1.1;
    q.tau_f *= 2.0; q.tau_v = 2e-3; q.feedforward = 0;
    FSIC(fsic_retune(memory, &q));
}

static void reset(void) { FSIC(fsic_reset(memory)); }

static void error_text(void) { sink = (double)fsic_error_text(FSIC_E_PARAM)[0]; }

int main(void) {
    if (fsic_size() > sizeof memory || fsic_align() > 16) return 2;
    FSIC(fsic_params_default(&params));
    size_t base = painted_use(nothing);
    int32_t modes[2] = {2, 3};
    size_t worst[5] = {0, 0, 0, 0, 0};
    for (int m = 0; m < 2; m++) {
        params.q_mode = modes[m];
        params.tau_v = m == 0 ? 0.0 : 1e-3;
        /* In this order (an initialiser list would not fix it): init first. */
        void (*jobs[5])(void) = {init, step, retune, reset, error_text};
        for (int i = 0; i < 5; i++) {
            size_t use = painted_use(jobs[i]);
            if (use > worst[i]) worst[i] = use;
        }
    }
    const char *names[5] = {"fsic_init", "fsic_step", "fsic_retune", "fsic_reset", "fsic_error_text"};
    for (int i = 0; i < 5; i++) printf("%s %zu\n", names[i], worst[i] > base ? worst[i] - base : 0);
    return 0;
}
