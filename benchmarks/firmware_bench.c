/* Timing loops of firmware/adaptive_notch.c, for benchmarks/firmware_cycles.py only.
 * Each loop calls the firmware's one-sample function once per sample over a long
 * record, as the servo interrupt would, and keeps the best of `reps` passes:
 * out[0], out[1]: estimator chain (band-pass (12) + (13) + (31)), TSC ticks and ns
 *                 per sample;
 * out[2], out[3]: the notch (61) as a Q15 biquad, per sample;
 * out[4], out[5]: one notch redesign from lambda (an_notch_from_lambda);
 * out[6], out[7]: one lambda -> Hz conversion (an_frequency_q16).
 * TSC ticks are 0 where the processor has no time-stamp counter (not x86). */
#define _POSIX_C_SOURCE 199309L
#include <time.h>
#include "adaptive_notch.h"

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
static unsigned long long ticks(void) { return __rdtsc(); }
#else
static unsigned long long ticks(void) { return 0; }
#endif

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

volatile uint32_t sink;              /* keeps the results alive under -O2 */

static void best(double *tick_best, double *ns_best, unsigned long long t0,
                 unsigned long long t1, double n0, double n1, double count)
{
    double t = (double)(t1 - t0) / count, ns = (n1 - n0) / count;
    if (*ns_best == 0 || ns < *ns_best) {
        *ns_best = ns;
        *tick_best = t;
    }
}

void bench_run(const int16_t *pes, long n, const int16_t bpf[5], int bpf_shift, int m,
               int s, int lam_bits, int32_t L_notch, int reps, double out[8])
{
    int r;
    long k;
    for (k = 0; k < 8; k++)
        out[k] = 0;
    for (r = 0; r < reps; r++) {
        an_estimator e;
        an_biquad_q15 notch;
        uint32_t acc = 0;             /* unsigned: wraps, never overflows */
        unsigned long long t0, t1;
        double n0, n1;

        an_biquad_init(&e.bpf, bpf, bpf_shift, 0);
        an_lms_init(&e.lms, 0, m, s, lam_bits - 1, lam_bits, 1, 1);
        e.settle = 0;
        n0 = now_ns();
        t0 = ticks();
        for (k = 0; k < n; k++)
            acc += (uint32_t)an_estimator_step(&e, pes[k]);
        t1 = ticks();
        n1 = now_ns();
        best(&out[0], &out[1], t0, t1, n0, n1, (double)n);

        an_biquad_reset(&notch);
        notch.rnd = 0;
        an_notch_from_lambda(&notch, L_notch, 15, 322122547, 32212255, -1);
        n0 = now_ns();
        t0 = ticks();
        for (k = 0; k < n; k++)
            acc += (uint32_t)an_biquad_q15_step(&notch, pes[k]);
        t1 = ticks();
        n1 = now_ns();
        best(&out[2], &out[3], t0, t1, n0, n1, (double)n);

        n0 = now_ns();
        t0 = ticks();
        for (k = 0; k < n / 16; k++)
            acc += (uint32_t)an_notch_from_lambda(&notch, L_notch + (int32_t)(k & 1023),
                                                  15, 322122547, 32212255, -1)
                   + (uint32_t)notch.b1;
        t1 = ticks();
        n1 = now_ns();
        best(&out[4], &out[5], t0, t1, n0, n1, (double)(n / 16));

        n0 = now_ns();
        t0 = ticks();
        for (k = 0; k < n / 16; k++)
            acc += (uint32_t)an_frequency_q16(
                (int32_t)((int64_t)(L_notch + (int32_t)(k & 1023)) * 65536), 1486077098);
        t1 = ticks();
        n1 = now_ns();
        best(&out[6], &out[7], t0, t1, n0, n1, (double)(n / 16));
        sink = acc;
    }
}
