"""Cost per sample of the C firmware (firmware/adaptive_notch.c), printed, never asserted.

Builds the firmware and benchmarks/firmware_bench.c with the system C compiler at
-O2 (C99) and times, over a long record (the paper's mode-1 PES, 20,000 samples
repeated to 2^20), one call per sample of the estimator chain (band-pass (12), the
estimation filter (13), the LMS update (31)) and of the notch (61), then the notch's
redesign from lambda and the lambda -> Hz conversion, each the best of 15
passes.  Times come from clock_gettime(CLOCK_MONOTONIC) and the x86 time-stamp
counter (rdtsc); the TSC runs at a constant rate (its ticks per ns are printed, the
"cycles" below are TSC ticks, equal to core cycles when the core runs at the TSC's
rate).  This is a desktop/server core: a 16-bit DSP or a Cortex-M has a single-cycle
16x16 MAC but no out-of-order execution; count the operations in the source
(five MACs per biquad, two for (13)/(31)) for such a target.

Run: .venv/bin/python benchmarks/firmware_cycles.py
"""

import ctypes
import pathlib
import platform
import shutil
import subprocess
import tempfile

import numpy as np

from adaptive_servo import experiment, fixed_point as fx, paper

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent


def build():
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        raise SystemExit("no C compiler (cc, gcc or clang) on PATH")
    out = pathlib.Path(tempfile.mkdtemp()) / "firmware_bench.so"
    subprocess.run([cc, "-std=c99", "-O2", "-shared", "-fPIC", "-I", str(ROOT / "firmware"),
                    str(ROOT / "firmware" / "adaptive_notch.c"),
                    str(HERE / "firmware_bench.c"), "-o", str(out)], check=True)
    version = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout
    return ctypes.CDLL(str(out)), version.splitlines()[0]


def main():
    lib, compiler = build()
    pes = experiment.simulate(experiment.MODE1, n=20000, seed=0).pes
    words = np.resize(fx.quantize(pes, fx.QFormat(16, 0)), 1 << 20).astype(np.int16)
    sec = fx.section(*experiment.MODE1.bpf)
    bpf = np.array(sec.coeffs, dtype=np.int16)
    mu = fx.PAPER_STEPS[0]
    lam_bits = 16
    L_notch = int(fx.quantize(paper.LAMBDA_STAR_MODE1, fx.Q15))
    out = np.zeros(8)
    i16 = ctypes.POINTER(ctypes.c_int16)
    lib.bench_run.argtypes = [i16, ctypes.c_long, i16, ctypes.c_int, ctypes.c_int,
                              ctypes.c_int, ctypes.c_int, ctypes.c_int32, ctypes.c_int,
                              ctypes.POINTER(ctypes.c_double)]
    lib.bench_run(words.ctypes.data_as(i16), words.size, bpf.ctypes.data_as(i16),
                  15 - sec.post_shift, mu.mantissa, mu.shift + 1 - (lam_bits - 1),
                  lam_bits, L_notch, 15, out.ctypes.data_as(ctypes.POINTER(ctypes.c_double)))
    rate = out[0] / out[1] if out[1] else float("nan")
    print(f"C firmware, {compiler}, -O2, on {platform.machine()} "
          f"({platform.processor() or 'processor not reported'})")
    print(f"record: {words.size} samples (mode-1 PES repeated), best of 15 passes; "
          f"TSC {rate:.3f} ticks/ns ({rate:.3f} GHz)")
    print(f"{'':44s}{'TSC cycles':>12s}{'ns':>10s}")
    rows = [("estimator chain (12)+(13)+(31)", "per sample", 0),
            ("notch (61), Q15 biquad", "per sample", 2),
            ("notch redesign from lambda", "per call", 4),
            ("lambda -> Hz (integer acos)", "per call", 6)]
    for name, unit, i in rows:
        print(f"{name + ', ' + unit:44s}{out[i]:12.1f}{out[i + 1]:10.2f}")
    per = out[1] + out[3]
    print(f"chain + notch: {per:.1f} ns per sample = {100 * per * 1e-9 / paper.TS:.3f} % "
          f"of the paper's sample period Ts = {paper.TS * 1e6:.1f} us")


if __name__ == "__main__":
    main()
