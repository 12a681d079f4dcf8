"""Throughput of the adaptive kernels against a plain Python loop, padasip and C.

Run with `make bench` (it installs padasip and builds the C reference with gcc -O3).
Prints figures only; nothing here is asserted by the tests.  Each timing is the best
of several repeats, since this 2-core machine is shared and noisy.
"""

import ctypes
import os
import pathlib
import platform
import subprocess
import tempfile
import time

import numpy as np

import control

from adaptive_servo import estimator, experiment, fxlms, hdd, lti, paper

HERE = pathlib.Path(__file__).resolve().parent


def best_of(fn, repeats=5):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def build_c():
    out = pathlib.Path(tempfile.gettempdir()) / "adaptive_servo_lms_ref.so"
    subprocess.run(["gcc", "-O3", "-march=native", "-shared", "-fPIC", "-o", str(out),
                    str(HERE / "lms_ref.c")], check=True)
    lib = ctypes.CDLL(str(out))
    dp = ctypes.POINTER(ctypes.c_double)
    lib.lms_single.argtypes = [dp, ctypes.c_long, ctypes.c_double, ctypes.c_double, dp]
    lib.lms_interleaved.argtypes = [dp, ctypes.c_long, ctypes.c_long, ctypes.c_double,
                                    ctypes.c_double, dp, dp]
    lib.lms_rows.argtypes = [dp, ctypes.c_long, ctypes.c_long, ctypes.c_double,
                             ctypes.c_double, dp]
    return lib


def ptr(a):
    return a.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


def plain_python(x, mu, lam=0.0):
    out = [lam, lam]
    x = x.tolist()
    h = 0.5 * mu
    for k in range(2, len(x)):
        lam += h * (x[k] - 2.0 * lam * x[k - 1] + x[k - 2]) * x[k - 1]
        out.append(lam)
    return out


def cpu_name():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    rng = np.random.default_rng(0)
    mu = 1e-3
    rows = []

    # --- LMS, one long run ----------------------------------------------------------
    n = 5_000_000
    x = rng.standard_normal(n)
    estimator.lms(x[:10], mu)
    estimator.lms(x[:10], mu, final_only=True)
    t_nb = best_of(lambda: estimator.lms(x, mu))
    out_1 = np.empty(n)
    t_nb_reuse = best_of(lambda: estimator.lms(x, mu, out=out_1))
    t_nb_final = best_of(lambda: estimator.lms(x, mu, final_only=True))
    lib = build_c()
    out_c = np.empty(n)
    t_c = best_of(lambda: lib.lms_single(ptr(x), n, mu, 0.0, ptr(out_c)))
    assert np.max(np.abs(out_c - estimator.lms(x, mu))) < 1e-12
    m = 200_000
    t_py = best_of(lambda: plain_python(x[:m], mu), repeats=3) * n / m
    assert np.max(np.abs(np.array(plain_python(x[:m], mu)) - estimator.lms(x[:m], mu))) < 1e-12
    try:
        import padasip
        mp = 20_000
        xs = x[:mp]
        inputs = (2 * xs[1:-1])[:, None]
        desired = xs[2:] + xs[:-2]

        def run_padasip():
            f = padasip.filters.FilterLMS(1, mu=mu / 4, w="zeros")
            return f.run(desired, inputs)

        t_pa = best_of(run_padasip, repeats=3) * n / mp
        w_hist = run_padasip()[2][:, 0]
        # padasip logs w before each update: w_hist[k] is lambda after sample k + 1
        ref = estimator.lms(xs, mu)[1:-1]
        assert np.max(np.abs(w_hist - ref)) < 1e-12, "padasip and (31) disagree"
    except ImportError:
        t_pa = float("nan")
    rows += [("LMS single run, numba, trajectory", n / t_nb),
             ("LMS single run, numba, trajectory into out=", n / t_nb_reuse),
             ("LMS single run, numba, final only", n / t_nb_final),
             ("LMS single run, C -O3, trajectory", n / t_c),
             ("LMS single run, plain Python floats", n / t_py),
             ("LMS single run, padasip FilterLMS", n / t_pa)]

    # --- LMS, 1000 realisations, in both memory layouts -----------------------------
    # Row-major ("C order", x[b, k] with each realisation contiguous) and interleaved
    # ("F order", sample k of all realisations contiguous).  Both languages run on
    # both layouts, on the same numbers; each C loop writes into reused memory.
    B, nb = 1000, 20_000
    xi = np.ascontiguousarray(rng.standard_normal((B, nb)).T)   # interleaved, (nb, B)
    xf = xi.T                                                   # the same memory as (B, nb), F order
    xb = np.ascontiguousarray(xf)                               # row-major copy
    ref = estimator.lms(xb, mu)
    out_i = np.empty((nb, B))
    out_r = np.empty((B, nb))
    lam = np.empty(B)
    t_c_b = best_of(lambda: lib.lms_interleaved(ptr(xi), nb, B, mu, 0.0, ptr(lam), ptr(out_i)), repeats=3)
    assert np.max(np.abs(out_i.T - ref)) < 1e-12
    t_c_r = best_of(lambda: lib.lms_rows(ptr(xb), nb, B, mu, 0.0, ptr(out_r)), repeats=3)
    assert np.max(np.abs(out_r - ref)) < 1e-12
    estimator.lms(xf[:, :10], mu)
    t_nb_f = best_of(lambda: estimator.lms(xf, mu), repeats=3)
    out_f = np.empty((B, nb), order="F")
    t_nb_f_reuse = best_of(lambda: estimator.lms(xf, mu, out=out_f), repeats=3)
    assert np.max(np.abs(out_f - ref)) < 1e-12
    t_nb_ff = best_of(lambda: estimator.lms(xf, mu, final_only=True), repeats=3)
    t_nb_b = best_of(lambda: estimator.lms(xb, mu), repeats=3)
    out_b = np.empty_like(xb)
    t_nb_b_reuse = best_of(lambda: estimator.lms(xb, mu, out=out_b), repeats=3)
    t_nb_bf = best_of(lambda: estimator.lms(xb, mu, final_only=True), repeats=3)
    rows += [("LMS 1000 x 20000 interleaved, numba, trajectory", B * nb / t_nb_f),
             ("LMS 1000 x 20000 interleaved, numba, trajectory into out=", B * nb / t_nb_f_reuse),
             ("LMS 1000 x 20000 interleaved, numba, final only", B * nb / t_nb_ff),
             ("LMS 1000 x 20000 interleaved, C -O3, trajectory into out", B * nb / t_c_b),
             ("LMS 1000 x 20000 row-major, numba, trajectory", B * nb / t_nb_b),
             ("LMS 1000 x 20000 row-major, numba, trajectory into out=", B * nb / t_nb_b_reuse),
             ("LMS 1000 x 20000 row-major, numba, final only", B * nb / t_nb_bf),
             ("LMS 1000 x 20000 row-major, C -O3 row by row, into out", B * nb / t_c_r)]

    print(f"\n{'kernel':60s} {'M samples/s':>12s}")
    for name, rate in rows:
        print(f"{name:60s} {rate / 1e6:12.2f}")
    rate = dict(rows)
    print("\nratios (goals in parentheses):")
    print(f"  numba / C, single run      {rate['LMS single run, numba, trajectory'] / rate['LMS single run, C -O3, trajectory']:.2f}  (>= 0.5)")
    print(f"  numba / padasip            {rate['LMS single run, numba, trajectory'] / rate['LMS single run, padasip FilterLMS']:.0f}  (>= 100)")
    print(f"  numba / plain Python       {rate['LMS single run, numba, trajectory'] / rate['LMS single run, plain Python floats']:.0f}")
    def r(name):
        return rate["LMS 1000 x 20000 " + name]

    c_i = r("interleaved, C -O3, trajectory into out")
    c_r = r("row-major, C -O3 row by row, into out")
    print(f"  numba / C, batched, interleaved, both into reused memory   "
          f"{r('interleaved, numba, trajectory into out=') / c_i:.2f}  (>= 0.4)")
    print(f"  numba / C, batched, interleaved, numba allocates its result "
          f"{r('interleaved, numba, trajectory') / c_i:.2f}")
    print(f"  numba / C, batched, row-major, both into reused memory     "
          f"{r('row-major, numba, trajectory into out=') / c_r:.2f}")
    print(f"  numba row-major / C interleaved (layouts differ)           "
          f"{r('row-major, numba, trajectory into out=') / c_i:.2f}")
    print(f"  numba out= / C, single     {rate['LMS single run, numba, trajectory into out='] / rate['LMS single run, C -O3, trajectory']:.2f}  (both write into reused memory)")

    # --- FXLMS -----------------------------------------------------------------------
    T = 1.0 / paper.FX_SAMPLING_HZ
    Gu, Gd = fxlms.plant()
    G = fxlms.filter_model(paper.FX_CASE_B["zeta"], paper.FX_CASE_B["fn_hz"])
    d, _ = fxlms.chirp(1.0, 40.0, 200.0, T)
    v = fxlms.filtered_reference(G, d)
    fxlms.simulate(Gu, Gd, d[:10], v[:10], 0.1)
    t_chirp = best_of(lambda: fxlms.simulate(Gu, Gd, d, v, 0.1))
    phases, mus = np.linspace(-177.5, 177.5, 40), np.geomspace(3e-3, 3.0, 40)
    fxlms.convergence_map(Gu, Gd, 48.0, phases[:2], mus[:2], seeds=1, n=100)
    t_map = best_of(lambda: fxlms.convergence_map(Gu, Gd, 48.0, phases, mus, seeds=8), repeats=2)
    print(f"\nFXLMS 200-s chirp (120,000 samples with plant states): {t_chirp * 1e3:.1f} ms  (goal < 100 ms)")
    print(f"FXLMS 40 x 40 x 8-seed map of 2,000 samples, with the exact Floquet radii: {t_map:.2f} s  (goal < 5 s)")

    # --- closed-loop simulation of paper 1 (11 states, 40,000 samples) ---------------
    G = hdd.excitation_to_pes(experiment.MODE1.modes, Ts=paper.TS)
    u = rng.standard_normal(40_000)
    t_grid = np.arange(u.size) * paper.TS
    lti.simulate(G, u[:10])
    t_lti = best_of(lambda: lti.simulate(G, u))
    t_ctrl = best_of(lambda: control.forced_response(G, T=t_grid, U=u), repeats=3)
    y_ref = control.forced_response(G, T=t_grid, U=u).outputs
    assert np.max(np.abs(lti.simulate(G, u) - y_ref)) < 1e-12 * np.max(np.abs(y_ref))
    print(f"\nclosed loop of paper 1, 40,000 samples: lti.simulate {t_lti * 1e3:.1f} ms, "
          f"control.forced_response {t_ctrl * 1e3:.1f} ms ({t_ctrl / t_lti:.0f}x)")


if __name__ == "__main__":
    main()
