/* Reference C loops of the LMS recursion (31), for benchmarks/bench_kernels.py only.
 * out[k] = lambda after sample k (out[0] = out[1] = lam0).  One update, two forms:
 *   plain: lam += mu/2 (x_k - 2 lam x_{k-1} + x_{k-2}) x_{k-1}
 *   FMA:   lam  = lam (1 - mu x_{k-1}^2) + mu/2 x_{k-1} (x_k + x_{k-2})
 * The FMA form is the one estimator.lms evaluates: only one multiply-add depends on the
 * previous lambda, against a chain of five operations in the plain form, so a loop
 * that is limited by that dependency is compared with the same dependency.  `form` selects
 * 0 = plain, 1 = FMA.  The loops are written the obvious way (no prefetch, no
 * unrolling by hand).  Built by the benchmark with gcc -O3 -march=native and called
 * through ctypes. */

static inline double update_plain(double lam, double x0, double x1, double x2, double h)
{
    return lam + h * (x0 - 2.0 * lam * x1 + x2) * x1;
}

static inline double update_fma(double lam, double x0, double x1, double x2, double mu,
                                double h)
{
    return lam * (1.0 - mu * x1 * x1) + h * x1 * (x0 + x2);
}

void lms_single(const double *x, long n, double mu, double lam, double *out, int form)
{
    double h = 0.5 * mu;
    out[0] = lam;
    out[1] = lam;
    if (form == 0)
        for (long k = 2; k < n; k++) {
            lam = update_plain(lam, x[k], x[k - 1], x[k - 2], h);
            out[k] = lam;
        }
    else
        for (long k = 2; k < n; k++) {
            lam = update_fma(lam, x[k], x[k - 1], x[k - 2], mu, h);
            out[k] = lam;
        }
}

/* FMA form, only the final lambda (what lms(..., final_only=True) returns). */
double lms_final(const double *x, long n, double mu, double lam)
{
    double h = 0.5 * mu;
    for (long k = 2; k < n; k++)
        lam = update_fma(lam, x[k], x[k - 1], x[k - 2], mu, h);
    return lam;
}

/* B realisations interleaved: x[k * B + b]; out likewise (NULL: final values only);
 * lam holds the B states. */
void lms_interleaved(const double *x, long n, long B, double mu, double lam0, double *lam,
                     double *out, int form)
{
    double h = 0.5 * mu;
    for (long b = 0; b < B; b++) {
        lam[b] = lam0;
        if (out) {
            out[b] = lam0;
            out[B + b] = lam0;
        }
    }
    for (long k = 2; k < n; k++) {
        const double *x0 = x + k * B, *x1 = x0 - B, *x2 = x1 - B;
        if (!out)
            for (long b = 0; b < B; b++)
                lam[b] = update_fma(lam[b], x0[b], x1[b], x2[b], mu, h);
        else if (form == 0)
            for (long b = 0; b < B; b++) {
                lam[b] = update_plain(lam[b], x0[b], x1[b], x2[b], h);
                out[k * B + b] = lam[b];
            }
        else
            for (long b = 0; b < B; b++) {
                lam[b] = update_fma(lam[b], x0[b], x1[b], x2[b], mu, h);
                out[k * B + b] = lam[b];
            }
    }
}

/* B realisations one after another (row-major x[b * n + k]), each run by lms_single
 * (out NULL: lms_final, the final values into lam). */
void lms_rows(const double *x, long n, long B, double mu, double lam0, double *lam,
              double *out, int form)
{
    for (long b = 0; b < B; b++)
        if (out)
            lms_single(x + b * n, n, mu, lam0, out + b * n, form);
        else
            lam[b] = lms_final(x + b * n, n, mu, lam0);
}
