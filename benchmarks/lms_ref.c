/* Reference C loops of the LMS recursion (31), for benchmarks/bench_kernels.py only.
 * lam_{k+1} = lam_k + mu/2 (x_k - 2 lam_k x_{k-1} + x_{k-2}) x_{k-1}; out[k] = lam after sample k.
 * Built by the benchmark with the machine's gcc at -O3 and called through ctypes. */

void lms_single(const double *x, long n, double mu, double lam, double *out)
{
    double h = 0.5 * mu;
    out[0] = lam;
    out[1] = lam;
    for (long k = 2; k < n; k++) {
        lam += h * (x[k] - 2.0 * lam * x[k - 1] + x[k - 2]) * x[k - 1];
        out[k] = lam;
    }
}

/* B realisations interleaved: x[k * B + b]; out likewise; lam holds the B states. */
void lms_interleaved(const double *x, long n, long B, double mu, double lam0, double *lam, double *out)
{
    double h = 0.5 * mu;
    for (long b = 0; b < B; b++) {
        lam[b] = lam0;
        out[b] = lam0;
        out[B + b] = lam0;
    }
    for (long k = 2; k < n; k++) {
        const double *x0 = x + k * B, *x1 = x0 - B, *x2 = x1 - B;
        double *o = out + k * B;
        for (long b = 0; b < B; b++) {
            lam[b] += h * (x0[b] - 2.0 * lam[b] * x1[b] + x2[b]) * x1[b];
            o[b] = lam[b];
        }
    }
}

/* B realisations one after another (row-major x[b * n + k]), each run by lms_single. */
void lms_rows(const double *x, long n, long B, double mu, double lam0, double *out)
{
    for (long b = 0; b < B; b++)
        lms_single(x + b * n, n, mu, lam0, out + b * n);
}
