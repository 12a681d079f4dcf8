/* adaptive_notch.h -- Kang & Kim (2003)'s resonance estimator and adaptive notch in
 * fixed point, portable C99: no allocation, no libm, no floating point, one function
 * call per sample.  The arithmetic is the one of the book's fixed-point model
 * (adaptive_servo.fixed_point); tests/test_firmware_c.py holds the two bit for bit.
 *
 * Notation.  A "Qf word" w holds the value w * 2^-f.  Data (PES, band-passed PES,
 * notch input and output) are int16 words; the PES is in DSP counts (the book's Q15
 * scaling: 2^15 counts per unit of position), one count per LSB or shifted up by
 * input_shift bits (the fixed-point chapter recommends 8; then the step size's
 * shift grows by 2 input_shift, see an_lms).  Sums of products are int64; the bound
 * of each is given where it is formed: the biquad's (< 2^33) fits a 16-bit DSP's
 * 40-bit accumulator, and so do the LMS's for a lambda of up to 24 bits.
 *
 * Chain, per PES sample p_k (int16):
 *   x_k   = BPF(p_k)                         band-pass (12), an_biquad_q15
 *   y_k   = x_k - 2 lambda x_{k-1} + x_{k-2}  estimation filter (13)
 *   lambda += (mu/2) y_k x_{k-1}             LMS update (31)        an_lms_step
 *   f_hz  = acos(lambda) / (2 pi Ts)         (22), for telemetry     an_frequency_q16
 * and, once lambda has settled, the notch (61) is redesigned from lambda
 * (an_notch_from_lambda) and filters the controller output (an_biquad_q15).
 *
 * Requirement on the compiler: >> of a negative signed integer is an arithmetic shift
 * (floor division by a power of two).  C99 leaves it implementation-defined; every
 * compiler for DSPs and MCUs does so, and adaptive_notch.c refuses to compile where
 * it does not.
 */
#ifndef ADAPTIVE_NOTCH_H
#define ADAPTIVE_NOTCH_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Direct Form I biquad, Q15 data ------------------------------------------------
 * y0 = sat16( R( b0 x0 + b1 x1 + b2 x2 + a1 y1 + a2 y2 ) ),  R(v) = v 2^-shift
 * rounded down (rnd = 0, CMSIS-DSP's arm_biquad_cascade_df1_q15) or to nearest, ties
 * up (rnd = 1: add 2^(shift-1) first).  Signs as CMSIS-DSP: a1, a2 here are minus the
 * a[1], a[2] of scipy's (b, a).  The coefficients are Q(shift) words, shift = 15 -
 * post_shift (CMSIS's postShift; fixed_point.section picks the smallest that holds
 * the five): shift = 14 holds [-2, 2), enough for every notch (61) and band-pass
 * (12) of the book (a1 reaches 1.7). */
typedef struct {
    int16_t b0, b1, b2;   /* numerator, Q(shift) words                                */
    int16_t a1, a2;       /* -a[1], -a[2] of (b, a), Q(shift) words                   */
    int16_t shift;        /* 0..15: coefficient fraction bits = accumulator shift     */
    int16_t rnd;          /* 0: truncate (floor, as CMSIS-DSP), 1: round to nearest   */
    int16_t x1, x2;       /* input history x_{k-1}, x_{k-2}, same words as the input  */
    int16_t y1, y2;       /* output history y_{k-1}, y_{k-2}                          */
} an_biquad_q15;

/* Set the coefficients and clear the history. */
void an_biquad_init(an_biquad_q15 *f, const int16_t coef[5], int shift, int rnd);
/* Clear the history only (x1 = x2 = y1 = y2 = 0). */
void an_biquad_reset(an_biquad_q15 *f);
/* One sample through the filter: returns y_k, updates the history. */
int16_t an_biquad_q15_step(an_biquad_q15 *f, int16_t x0);

/* ---- The estimator (13) and its LMS update (31) ------------------------------------
 * lambda = L 2^-frac, L a saturating lam_bits-bit word (lam_bits <= 32, frac <= 31,
 * and frac <= lam_bits - 1 so that lambda in [-1, 1) fits).
 * mu/2 = m 2^-s' is given as the integer m (0 < m < 2^15) and s = s' - frac, the
 * shift that takes m y x1 (Q0 x Q0) to lambda's Q(frac) words (s < 0: shift left);
 * the paper's mu = 100 2^-23 is m = 100, s' = 24 (with the PES shifted up by
 * input_shift bits, s' = 24 + 2 input_shift: the same mu for the counts).
 * Per sample (k >= 2; the first two samples only fill the history):
 *   y = sat16( x0 + x2 + R_y(-L x1 2^-(frac-1)) )          (13), int16
 *   L = sat_lam( L + clip( R_u(m y x1 2^-s), +-2^lam_bits ) )  (31)
 * R_y, R_u round down (0) or to nearest, ties up (1). */
typedef struct {
    int32_t L;            /* lambda, Q(frac) word of lam_bits bits                    */
    int16_t x1, x2;       /* band-passed PES x_{k-1}, x_{k-2}, Q0 counts (int16)      */
    int16_t y;            /* last estimation-filter output y_k, Q0 counts             */
    int16_t m;            /* step-size mantissa: mu/2 = m 2^-(s + frac)               */
    int16_t s;            /* shift of the update, -31..62                              */
    int16_t frac;         /* fraction bits of lambda                                   */
    int16_t lam_bits;     /* word length of lambda, 2..32                              */
    int16_t rnd_y, rnd_u; /* rounding of (13) and of (31): 0 floor, 1 nearest          */
    int16_t seen;         /* samples seen, counts to 2 (history primed)               */
} an_lms;

/* Start at lambda = L0 (a Q(frac) word). */
void an_lms_init(an_lms *e, int32_t L0, int m, int s, int frac, int lam_bits,
                 int rnd_y, int rnd_u);
/* One band-passed sample x_k: returns L after the update (L0 for k < 2). */
int32_t an_lms_step(an_lms *e, int16_t x0);

/* ---- The chain: band-pass (12) then (13)/(31) ---------------------------------------
 * Initialise bpf with an_biquad_init (the band-pass words) and lms with an_lms_init,
 * set settle = the number of samples the loop's transient lasts (the LMS sees only
 * the band-passed PES after them, as fixed_point.estimate_lambda's settle). */
typedef struct {
    an_biquad_q15 bpf;    /* band-pass (12), PES words in, x words out               */
    an_lms lms;           /* estimator (13) and update (31) on x                     */
    int32_t settle;       /* samples still to skip before the LMS runs               */
} an_estimator;

/* One PES word (Q0 counts, int16): returns lambda's word L after this sample. */
int32_t an_estimator_step(an_estimator *e, int16_t pes);

/* ---- lambda -> frequency (22), for telemetry ---------------------------------------
 * f = acos(lambda) / (2 pi Ts) in Q16 Hz words; fs_q16 = fs in Q16 Hz (Ts = 44.1 us:
 * fs = 22675.74 Hz, fs_q16 = 1486077098).  acos by the 8-term polynomial of
 * Abramowitz & Stegun 4.4.46 (error <= 2e-8 rad, 7e-5 Hz at this Ts) in Q30/Q31 int64
 * arithmetic and an integer square root; no libm.  lambda_q31 = lambda in Q31. */
int32_t an_acos_q29(int32_t lambda_q31);            /* acos in Q29 rad, [0, pi]      */
int32_t an_frequency_q16(int32_t lambda_q31, int32_t fs_q16);
/* lambda of the estimator as a Q31 word (exact: frac <= 31). */
int32_t an_lms_lambda_q31(const an_lms *e);

/* ---- Notch (61) from lambda ----------------------------------------------------------
 * With s = sqrt(1 - lambda^2) and D = 1 + xi s:
 *   alpha0 = (1 + xi a s)/D, alpha1 = beta1 = -2 lambda/D, alpha2 = (1 - xi a s)/D,
 *   beta2 = (1 - xi s)/D
 * (a = 10^(depth_db/20)), in integers: lambda = L 2^-frac (frac <= 31, as the
 * estimator holds it) taken exactly to Q31, s by an integer square root rounded to
 * nearest in Q31, xi s and xi a s in Q31, and each quotient rounded to nearest (ties
 * away from zero) into Q(15 - post_shift) words, the rule of fixed_point.quantize.
 * post_shift < 0 picks the smallest of 0..3 whose words hold all five coefficients
 * below 2^15 in magnitude (fixed_point.section's rule); the one used is returned and
 * set as the notch's shift.  Written with CMSIS signs (a1 = -beta1, a2 = -beta2).
 * The history and the notch's rounding are kept, so the notch is retuned while it
 * runs.  Once per redesign (five 64-bit divisions and a 32-step square root: a few
 * hundred cycles), never per sample.  No acos is needed: (61) takes lambda itself.
 * xi_q30 = xi in Q30, xia_q30 = xi a in Q30 (the paper's xi = 0.3, a = 0.1:
 * 322122547 and 32212255); xi < 1. */
int an_notch_from_lambda(an_biquad_q15 *notch, int32_t L, int frac, int32_t xi_q30,
                         int32_t xia_q30, int post_shift);

/* Integer square root: floor(sqrt(v)) of a 64-bit unsigned v. */
uint32_t an_isqrt64(uint64_t v);

#ifdef __cplusplus
}
#endif

#endif /* ADAPTIVE_NOTCH_H */
