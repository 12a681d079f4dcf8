/* Record-at-a-time wrappers of firmware/adaptive_notch.c for tests/test_firmware_c.py
 * (called through ctypes): each runs the firmware's one-sample functions over a whole
 * record, so the test compares records, not single calls. */
#include "adaptive_notch.h"

/* The biquad over a record from a zero history. */
void drv_biquad(const int16_t *x, long n, const int16_t coef[5], int shift, int rnd,
                int16_t *y)
{
    an_biquad_q15 f;
    long k;
    an_biquad_init(&f, coef, shift, rnd);
    for (k = 0; k < n; k++)
        y[k] = an_biquad_q15_step(&f, x[k]);
}

/* The chain over a PES record: L[k] = lambda's word after PES sample settle + k. */
void drv_estimator(const int16_t *pes, long n, const int16_t bpf[5], int bpf_shift,
                   int bpf_rnd, long settle, int32_t L0, int m, int s, int lam_bits,
                   int rnd, int32_t *L, int16_t *y)
{
    an_estimator e;
    long k;
    an_biquad_init(&e.bpf, bpf, bpf_shift, bpf_rnd);
    an_lms_init(&e.lms, L0, m, s, lam_bits - 1, lam_bits, rnd, rnd);
    e.settle = (int32_t)settle;
    for (k = 0; k < n; k++) {
        int32_t l = an_estimator_step(&e, pes[k]);
        if (k >= settle) {            /* y is 0 until the history is primed */
            L[k - settle] = l;
            y[k - settle] = e.lms.y;
        }
    }
}

/* Notch (61) from each lambda word: coef[6 i .. 6 i + 4] the words, coef[6 i + 5]
 * the post_shift used. */
void drv_notch_coefficients(const int32_t *L, long n, int frac, int32_t xi_q30,
                            int32_t xia_q30, int post_shift, int16_t *coef)
{
    long i;
    for (i = 0; i < n; i++) {
        an_biquad_q15 f;
        int p = an_notch_from_lambda(&f, L[i], frac, xi_q30, xia_q30, post_shift);
        coef[6 * i] = f.b0;
        coef[6 * i + 1] = f.b1;
        coef[6 * i + 2] = f.b2;
        coef[6 * i + 3] = f.a1;
        coef[6 * i + 4] = f.a2;
        coef[6 * i + 5] = (int16_t)p;
    }
}

/* The adaptive notch over a record: designed at lambda L_a (a Q(frac) word) and run
 * until sample `retune`, then redesigned at L_b without clearing its history. */
void drv_notch_retuned(const int16_t *x, long n, int32_t L_a, int32_t L_b, long retune,
                       int frac, int32_t xi_q30, int32_t xia_q30, int post_shift,
                       int rnd, int16_t *y)
{
    an_biquad_q15 f;
    long k;
    an_biquad_reset(&f);
    f.rnd = (int16_t)rnd;
    an_notch_from_lambda(&f, L_a, frac, xi_q30, xia_q30, post_shift);
    for (k = 0; k < n; k++) {
        if (k == retune)
            an_notch_from_lambda(&f, L_b, frac, xi_q30, xia_q30, post_shift);
        y[k] = an_biquad_q15_step(&f, x[k]);
    }
}

/* Frequency (22) in Q16 Hz of each lambda word. */
void drv_frequency(const int32_t *L, long n, int frac, int32_t fs_q16, int32_t *f_q16)
{
    long i;
    for (i = 0; i < n; i++) {
        an_lms e;
        an_lms_init(&e, L[i], 1, 0, frac, 32, 1, 1);
        f_q16[i] = an_frequency_q16(an_lms_lambda_q31(&e), fs_q16);
    }
}
