"""Oracle for studies.rare (issue 24): the coverage of rate_estimate's 95 % interval on
an event whose probability is known in closed form.

The event is m1 > 4.75 sigma under the package's own population (a normal deviation
truncated by the screen): P = (Phi(-4.75) - Phi(-screen/sigma)) / (1 - 2 Phi(-screen/sigma)),
1.0 ppm.  The proposal is one cross-entropy step from a pilot (rare.widened,
rare.cross_entropy_fit with the width floor 1.0 sigma of rare.proposal_from_pilot),
fixed; each repetition is an estimate from 200 fresh draws of it.  The 10,000
repetitions come from one q.sample call cut into groups (a random permutation of
i.i.d. draws, so the groups are independent samples of q), which keeps the test at a
few seconds.

Tolerances are binomial: with R = 10,000 repetitions the coverage's standard error is
sqrt(0.95 * 0.05 / R) = 0.22 % and each one-sided miss rate's sqrt(0.025 * 0.975 / R)
= 0.16 %; the test allows 3 of each (0.65 % and 0.47 %).  The symmetric interval
rate +- 1.96 se (the package's before issue 24) covered 93.1 % here, missing high in
5.8 % and low in 1.2 %: it fails both.
"""

import numpy as np
from scipy.special import ndtr

from adaptive_servo import rare

POP = rare.Population(spread=0.015)
T = 4.75 * POP.spread
R, N = 10_000, 200


def exact_tail():
    z = 1 - 2 * ndtr(-POP.screen / POP.spread)
    return (ndtr(-T / POP.spread) - ndtr(-POP.screen / POP.spread)) / z


def _proposal(rng):
    pilot = rare.widened(POP, factor=3.0, alpha=0.2)
    x0 = pilot.sample(2000, rng)
    mu, S = rare.cross_entropy_fit(x0, pilot.weights(x0), x0[:, 0] > T,
                                   floor_sd=np.array([1.0 * POP.spread] * 2))
    return rare.Mixture((POP,), (0.1,), mu[None], S[None], np.array([0.9]))


def _misses(rng, q, exact):
    """(truth below lo, truth above hi) counts over R repetitions of N draws."""
    low = high = 0
    for _ in range(R // 1000):
        x = q.sample(1000 * N, rng)
        w = q.weights(x).reshape(1000, N)
        fail = (x[:, 0] > T).reshape(1000, N)
        for r in range(1000):
            e = rare.rate_estimate(w[r], fail[r], alpha=0.1)
            low += exact < e.lo
            high += exact > e.hi
    return low, high


def test_the_tail_probability_is_one_in_a_million():
    # the closed form against the sampler itself, at a level plain Monte Carlo resolves
    x = POP.sample(400_000, np.random.default_rng(0))
    t = 2.0 * POP.spread
    z = 1 - 2 * ndtr(-POP.screen / POP.spread)
    p = (ndtr(-t / POP.spread) - ndtr(-POP.screen / POP.spread)) / z
    share = np.mean(x[:, 0] > t)
    assert abs(share - p) < 4 * np.sqrt(p * (1 - p) / x.shape[0])
    assert 0.9e-6 < exact_tail() < 1.1e-6


def test_the_95_percent_interval_covers_an_exact_rate_95_percent_of_the_time():
    rng = np.random.default_rng(3)
    q = _proposal(rng)
    low, high = _misses(rng, q, exact_tail())
    coverage = 1 - (low + high) / R
    assert abs(coverage - 0.95) < 3 * np.sqrt(0.95 * 0.05 / R), (coverage, low, high)
    one_side = 3 * np.sqrt(0.025 * 0.975 / R)
    assert abs(low / R - 0.025) < one_side and abs(high / R - 0.025) < one_side, (low, high)
