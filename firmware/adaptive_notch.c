/* adaptive_notch.c -- see adaptive_notch.h for the formats and the equations. */
#include "adaptive_notch.h"

/* >> of a negative number must be an arithmetic shift (floor); refuse to compile
 * otherwise (C99 has no _Static_assert: a negative array size is the error). */
typedef char an_arithmetic_shift_required[((-3 >> 1) == -2) ? 1 : -1];

/* v 2^-s: floor (rnd = 0) or nearest, ties up (rnd = 1); s <= 0 multiplies (exact;
 * a left shift of a negative number is undefined in C99, a product is not). */
static int64_t shift_round(int64_t v, int s, int rnd)
{
    if (s <= 0)
        return v * ((int64_t)1 << -s);
    if (rnd)
        v += (int64_t)1 << (s - 1);
    return v >> s;
}

/* v clipped to the signed range of a bits-bit word, 2 <= bits <= 32. */
static int64_t saturate(int64_t v, int bits)
{
    const int64_t hi = ((int64_t)1 << (bits - 1)) - 1, lo = -hi - 1;
    return v > hi ? hi : (v < lo ? lo : v);
}

/* ---- biquad -------------------------------------------------------------------------- */

void an_biquad_reset(an_biquad_q15 *f)
{
    f->x1 = f->x2 = f->y1 = f->y2 = 0;
}

void an_biquad_init(an_biquad_q15 *f, const int16_t coef[5], int shift, int rnd)
{
    f->b0 = coef[0];
    f->b1 = coef[1];
    f->b2 = coef[2];
    f->a1 = coef[3];
    f->a2 = coef[4];
    f->shift = (int16_t)shift;
    f->rnd = (int16_t)rnd;
    an_biquad_reset(f);
}

int16_t an_biquad_q15_step(an_biquad_q15 *f, int16_t x0)
{
    /* five 16 x 16 products, each at most 2^30 in magnitude (exact in 32 bits), summed
     * in 64 bits (CMSIS's q63_t; the sum is below 5 2^30 < 2^33, which a 40-bit DSP
     * accumulator holds too): a Q(15 + shift) word */
    int64_t acc = (int64_t)((int32_t)f->b0 * x0) + (int64_t)((int32_t)f->b1 * f->x1)
                + (int64_t)((int32_t)f->b2 * f->x2)
                + (int64_t)((int32_t)f->a1 * f->y1) + (int64_t)((int32_t)f->a2 * f->y2);
    int16_t y0 = (int16_t)saturate(shift_round(acc, f->shift, f->rnd), 16);  /* Q15 */
    f->x2 = f->x1;
    f->x1 = x0;
    f->y2 = f->y1;
    f->y1 = y0;
    return y0;
}

/* ---- LMS estimator (13), (31) ----------------------------------------------------- */

void an_lms_init(an_lms *e, int32_t L0, int m, int s, int frac, int lam_bits,
                 int rnd_y, int rnd_u)
{
    e->L = L0;
    e->x1 = e->x2 = e->y = 0;
    e->m = (int16_t)m;
    e->s = (int16_t)s;
    e->frac = (int16_t)frac;
    e->lam_bits = (int16_t)lam_bits;
    e->rnd_y = (int16_t)rnd_y;
    e->rnd_u = (int16_t)rnd_u;
    e->seen = 0;
}

int32_t an_lms_step(an_lms *e, int16_t x0)
{
    if (e->seen < 2) {                         /* history not yet primed: no update */
        e->x2 = e->x1;
        e->x1 = x0;
        e->seen++;
        return e->L;
    }
    {
        const int64_t x1 = e->x1;
        const int64_t lim = (int64_t)1 << e->lam_bits;  /* the update never needs more */
        /* (13): -2 lambda x1 = -L x1 2^-(frac-1); abs(L x1) <= 2^46 */
        int64_t y = saturate(x0 + e->x2 + shift_round(-(int64_t)e->L * x1,
                                                      e->frac - 1, e->rnd_y), 16);
        /* (31): (mu/2) y x1 in lambda's words = m y x1 2^-s; abs(m y x1) < 2^45 */
        int64_t v = (int64_t)e->m * (y * x1), u;
        if (e->s <= 0) {                       /* shift left, clipped before overflow */
            const int64_t t = lim >> -e->s;
            u = v > t ? lim : (v < -t ? -lim : v * ((int64_t)1 << -e->s));
        } else {
            u = shift_round(v, e->s, e->rnd_u);
            u = u > lim ? lim : (u < -lim ? -lim : u);
        }
        e->L = (int32_t)saturate((int64_t)e->L + u, e->lam_bits);
        e->y = (int16_t)y;
        e->x2 = e->x1;
        e->x1 = x0;
        return e->L;
    }
}

int32_t an_lms_lambda_q31(const an_lms *e)
{
    return (int32_t)((int64_t)e->L * ((int64_t)1 << (31 - e->frac)));   /* exact */
}

int32_t an_estimator_step(an_estimator *e, int16_t pes)
{
    const int16_t x = an_biquad_q15_step(&e->bpf, pes);        /* band-passed, Q0 */
    if (e->settle > 0) {
        e->settle--;
        return e->lms.L;
    }
    return an_lms_step(&e->lms, x);
}

/* ---- integer square root and acos ------------------------------------------------- */

uint32_t an_isqrt64(uint64_t v)
{
    /* bit by bit, 32 iterations, no division: r = floor(sqrt(v)) */
    uint64_t r = 0, bit = (uint64_t)1 << 62;
    while (bit > v)
        bit >>= 2;
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)r;
}

/* sqrt(v) rounded to nearest, for 0 <= v <= 2^62: sqrt of a Q60 word in Q30, or of a
 * Q62 word in Q31. */
static int64_t sqrt_round(uint64_t v)
{
    uint64_t r = an_isqrt64(v);
    return (int64_t)(v - r * r > r ? r + 1 : r);     /* v > r^2 + r: nearer to r + 1 */
}

/* Abramowitz & Stegun 4.4.46, acos(x) = sqrt(1 - x) (a0 + a1 x + ... + a7 x^7) on
 * [0, 1], error <= 2e-8 rad; coefficients round(a_i 2^30). */
static const int32_t acos_poly_q30[8] = {
    1686629690, -230423709, 95540460, -53874249, 33169905, -18348235, 7161955, -1355589
};
#define PI_Q30 INT64_C(3373259426)   /* round(pi 2^30) */

int32_t an_acos_q29(int32_t lambda_q31)
{
    const int neg = lambda_q31 < 0;
    const int64_t one = (int64_t)1 << 31;
    const int64_t x = neg ? -(int64_t)lambda_q31 : lambda_q31;      /* Q31, [0, 2^31] */
    int64_t p = acos_poly_q30[7];                                    /* Q30 */
    int i;
    for (i = 6; i >= 0; i--)                 /* Horner: abs(p x) < 2^31 2^31 = 2^62 */
        p = shift_round(p * x, 31, 1) + acos_poly_q30[i];
    /* sqrt(1 - x) in Q31 from the Q62 word (1 - x) 2^31; p sqrt < 2^31 2^31 */
    p = shift_round(p * sqrt_round((uint64_t)(one - x) << 31), 31, 1);    /* Q30 */
    if (neg)
        p = PI_Q30 - p;                        /* acos(-x) = pi - acos(x) */
    return (int32_t)shift_round(p, 1, 1);      /* Q29 rad: pi 2^29 < 2^31 */
}

int32_t an_frequency_q16(int32_t lambda_q31, int32_t fs_q16)
{
    /* f = acos / (2 pi) fs: cycles per sample in Q32 (<= 2^31), times fs (Q16 Hz) */
    const int64_t inv_2pi_q32 = INT64_C(683565276);             /* round(2^32/(2 pi)) */
    int64_t cycles_q32 = shift_round((int64_t)an_acos_q29(lambda_q31) * inv_2pi_q32,
                                     29, 1);
    return (int32_t)shift_round(cycles_q32 * fs_q16, 32, 1);
}

/* ---- notch (61) from lambda --------------------------------------------------------- */

/* round(n 2^f / d) to nearest, ties away from zero (as fixed_point.quantize); d > 0,
 * abs(n) <= 2^33, f <= 15: abs(n 2^(f+1)) < 2^50. */
static int64_t quotient_q(int64_t n, int64_t d, int f)
{
    const int64_t a = (n < 0 ? -n : n) * ((int64_t)2 << f);
    const int64_t q = (a + d) / (2 * d);                  /* floor(a/d + 1/2), a >= 0 */
    return n < 0 ? -q : q;
}

int an_notch_from_lambda(an_biquad_q15 *notch, int32_t L, int frac, int32_t xi_q30,
                         int32_t xia_q30, int post_shift)
{
    const int64_t lam = (int64_t)L * ((int64_t)1 << (31 - frac));     /* Q31 */
    const int64_t s = sqrt_round((uint64_t)((int64_t)1 << 62) - (uint64_t)(lam * lam));
    const int64_t xs = shift_round(xi_q30 * s, 30, 1);               /* xi s, Q31 */
    const int64_t xas = shift_round(xia_q30 * s, 30, 1);           /* xi a s, Q31 */
    const int64_t one = (int64_t)1 << 31, d = one + xs;        /* D = 1 + xi s, Q31 */
    /* b0, b1, b2, -a1 = beta1, -a2 = beta2 of (61), Q31 numerators over D */
    const int64_t num[5] = { one + xas, -2 * lam, one - xas, -2 * lam, one - xs };
    int64_t q[5];
    int p = post_shift < 0 ? 0 : post_shift, i, fits;
    for (;;) {                  /* post_shift < 0: the smallest 0..3 that holds all five */
        fits = 1;
        for (i = 0; i < 5; i++) {
            q[i] = quotient_q(num[i], d, 15 - p);
            fits &= (q[i] <= 32767 && q[i] >= -32767);
        }
        if (fits || post_shift >= 0 || p == 3)
            break;
        p++;
    }
    notch->b0 = (int16_t)saturate(q[0], 16);                            /* alpha0 */
    notch->b1 = (int16_t)saturate(q[1], 16);                            /* alpha1 */
    notch->b2 = (int16_t)saturate(q[2], 16);                            /* alpha2 */
    notch->a1 = (int16_t)saturate(-q[3], 16);                           /* -beta1 */
    notch->a2 = (int16_t)saturate(-q[4], 16);                           /* -beta2 */
    notch->shift = (int16_t)(15 - p);
    return p;
}
