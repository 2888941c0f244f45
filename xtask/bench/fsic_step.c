/* The cost of one fsic_step of the C library, call by call: CALLS ticks of a closed loop with
 * a rigid joint simulated here (J = 2 J_n, a 0.5 N m push at 0.4 Hz, a reference step every
 * 2 s), each tick timed alone with clock_gettime(CLOCK_MONOTONIC).
 *
 *   fsic_step CALLS Q_MODE
 *
 * Prints "MEDIAN_NS P99_NS WORST_NS MEAN_NS TIMER_NS": the median, 99th percentile and worst
 * of the timed calls (each includes one timer read, TIMER_NS, the median of an empty timed
 * bracket), and the mean of the same CALLS ticks replayed untimed on a fresh controller (the
 * recorded angles fed back, one bracket around the whole loop, no plant in it). */
#include <math.h>
#include <stdalign.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "fsic.h"

static alignas(16) unsigned char memory[8192];

static int64_t now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000 + t.tv_nsec;
}

static int compare(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The joint: theta'' = (tau + d - B theta')/J, semi-implicit Euler at Ts. */
typedef struct { double theta, omega, ts, j, b; } joint;

static double reference(long k) { return (k / 2000) % 2 ? 0.2 : 0.0; }

static void fail(int32_t code) {
    fprintf(stderr, "fsic_step: %s\n", fsic_error_text(code));
    exit(4);
}

/* One timed tick of the loop; the angle the controller saw goes to *seen. */
static void tick(void *ctl, joint *q, long k, int64_t *cost, double *seen) {
    double t = (double)k * q->ts;
    FsicOutputs out;
    *seen = q->theta;
    int64_t start = now_ns();
    int32_t code = fsic_step(ctl, reference(k), q->theta, &out);
    *cost = now_ns() - start;
    if (code != FSIC_OK) fail(code);
    double d = 0.5 * sin(2.0 * 3.141592653589793 * 0.4 * t);
    q->omega += q->ts * (out.tau + d - q->b * q->omega) / q->j;
    q->theta += q->ts * q->omega;
}

int main(int argc, char **argv) {
    if (argc != 3) { fprintf(stderr, "usage: fsic_step CALLS Q_MODE\n"); return 2; }
    long calls = atol(argv[1]);
    FsicParams p;
    if (fsic_size() > sizeof memory || fsic_params_default(&p) != FSIC_OK) return 2;
    p.q_mode = atoi(argv[2]);
    int64_t *cost = malloc(sizeof *cost * (size_t)calls);
    double *seen = malloc(sizeof *seen * (size_t)calls);
    if (!cost || !seen || fsic_init(memory, &p) != FSIC_OK) return 2;
    joint q = {0.0, 0.0, p.Ts, 2.0 * p.Jn, p.Bn};
    for (long k = 0; k < calls; k++) tick(memory, &q, k, &cost[k], &seen[k]);
    qsort(cost, (size_t)calls, sizeof *cost, compare);
    int64_t median = cost[calls / 2], p99 = cost[calls - calls / 100 - 1], worst = cost[calls - 1];
    /* The timer alone. */
    for (long k = 0; k < calls; k++) { int64_t s = now_ns(); cost[k] = now_ns() - s; }
    qsort(cost, (size_t)calls, sizeof *cost, compare);
    int64_t timer = cost[calls / 2];
    /* The same ticks untimed: the mean. */
    if (fsic_init(memory, &p) != FSIC_OK) return 2;
    FsicOutputs out;
    volatile double sink = 0.0;
    int64_t start = now_ns();
    for (long k = 0; k < calls; k++) {
        int32_t code = fsic_step(memory, reference(k), seen[k], &out);
        if (code != FSIC_OK) fail(code);
        sink += out.tau;
    }
    double mean = (double)(now_ns() - start) / (double)calls;
    free(cost);
    free(seen);
    printf("%lld %lld %lld %.1f %lld\n", (long long)median, (long long)p99, (long long)worst, mean,
           (long long)timer);
    return sink == sink ? 0 : 1;
}
