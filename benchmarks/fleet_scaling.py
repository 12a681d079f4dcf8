"""Cost of a brute-force fleet against its size, in this process and on a dask cluster.

Evaluates fleets of 10^2 ... 10^6 drives of the ppm study's wide population (every
notch strategy, both failure events, adaptive_servo.scale.counts) in this process,
draws time and throughput against fleet size, then runs the largest fleet on a
LocalCluster of two single-threaded workers.  Needs the optional extra:
``pip install -e '.[book,scale]'`` (``make bench-scale`` does it).

The machine is shared (other people's tests run on the same two cores), so the times
are noisy: read the speed-up as indicative, not as a property of dask.  The last line
printed is the summary:
``fleet scaling: <N> drives in-process <X> drives/s; dask 2 workers <Y> drives/s (speed-up <S>)``.
"""

import argparse
import os
import pathlib
import time

import numpy as np

from adaptive_servo import rare, scale

ROOT = pathlib.Path(__file__).resolve().parents[1]


def timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-n", type=int, default=10**6, help="largest fleet (a power of 10)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--chunk", type=int, default=10_000)
    ap.add_argument("--png", default=str(ROOT / "_build" / "benchmarks" / "fleet_scaling.png"))
    args = ap.parse_args()
    pop = rare.Population(spread=0.025)
    scale.counts(pop, 50, seed=0, chunk=50)          # compile the kernels once, untimed
    sizes = [10**k for k in range(2, int(round(np.log10(args.max_n))) + 1)]
    seconds = []
    for n in sizes:
        seconds.append(timed(lambda: scale.counts(pop, n, seed=1, chunk=min(n, args.chunk))))
        print(f"in-process {n:>9,d} drives: {seconds[-1]:8.1f} s, "
              f"{n / seconds[-1]:6.0f} drives/s", flush=True)
    draw(sizes, seconds, args.png)
    client = scale.local_client(args.workers)
    try:
        scale.counts(pop, 2 * args.workers, seed=0, chunk=1, client=client)   # warm workers
        n = sizes[-1]
        dask_s = timed(lambda: scale.counts(pop, n, seed=1, chunk=args.chunk, client=client,
                                            progress=True))
    finally:
        client.close()
    x, y = n / seconds[-1], n / dask_s
    print(f"(shared machine, load {os.getloadavg()[0]:.1f}: timings are noisy; "
          f"figure {args.png})")
    print(f"fleet scaling: {n} drives in-process {x:.0f} drives/s; dask {args.workers} workers "
          f"{y:.0f} drives/s (speed-up {y / x:.2f})")


def draw(sizes, seconds, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    n, s = np.array(sizes, float), np.array(seconds)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), layout="constrained")
    axes[0].loglog(n, s, "o-")
    axes[0].loglog(n, s[-1] * n / n[-1], "k:", label="linear in drives")
    axes[0].set(xlabel="fleet size [drives]", ylabel="time [s]", title="Cost")
    axes[0].legend()
    axes[1].semilogx(n, n / s, "o-")
    axes[1].set(xlabel="fleet size [drives]", ylabel="throughput [drives/s]",
                title="In-process throughput")
    pathlib.Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    main()
