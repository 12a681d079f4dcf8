"""Rare failures of a drive population: importance sampling with a defensive mixture.

A drive of paper 1 is the point x = (m1, m2, ln xi1, ln xi2, T): the relative
manufacturing deviation of each mode frequency, the log of each mode's damping and the
operating temperature [deg C].  :class:`Population` gives the production density p(x)
(normal deviations truncated by an end-of-line screen, log-normal dampings, uniform
temperature) and maps points to a :class:`adaptive_servo.studies.fleet.Fleet`.
:class:`Mixture` is the proposal q = alpha p + sum_k beta_k N(m; mu_k, S_k) p(rest): the
Gaussians tilt the two frequency deviations m only; the dampings and the temperature
are drawn as in p (tilting the dampings too, from a small pilot, made the weights
heavy-tailed: a Gaussian tail at 1 ppm came out with 5-25 % instead of 2 % relative
error), so the weight p/q is a ratio of densities of m alone.  The defensive
share alpha bounds every weight p/q by 1/alpha, so no event, however rare, can make the
estimator's variance infinite, and one sample serves every strategy and event.
:func:`cross_entropy_fit` places a Gaussian on the failures of a pilot sample (one
cross-entropy step) and :func:`proposal_from_pilot` builds the proposal from them;
:func:`rate_estimate` returns the rate with its confidence interval; :func:`failures`
evaluates points with :func:`adaptive_servo.studies.fleet.evaluate`.
"""

from dataclasses import dataclass

import numpy as np
from scipy.special import ndtr, ndtri

from ..paper1 import estimator, experiment, hdd
from . import fleet
from ..base import paper
from ..core import population
from ..base.checks import (as_array, count, finite, finite_array, finite_vector, generator,
                           in_range, instance, positive, sequence, system)

__all__ = [
    "DIMS", "MAX_DAMPING", "Population", "Mixture", "widened", "cross_entropy_fit",
    "RateEstimate", "rate_estimate", "paper1_strategies", "EVENTS", "failures",
    "proposal_from_pilot", "grid_hz"
]

DIMS = ("m1", "m2", "ln_xi1", "ln_xi2", "temp_c")
MAX_DAMPING = 0.5     # a damping above this is no lightly damped mode: outside p


@dataclass(frozen=True)
class Population:
    """Production population of paper 1's drives (our assumptions; the paper has none).

    f_i = f_nom,i (1 + m_i)(1 + temp_coeff (T - ref_temp_c)); m_i normal with standard
    deviation ``spread``, independent, truncated to abs(m_i) <= ``screen`` (drives
    outside are rejected at the end-of-line test); ln xi_i normal around
    ln ``damping_median`` with standard deviation ``damping_log_sd``; T uniform in
    ``temp_range_c``.
    """

    spread: float = 0.015
    screen: float = 0.10
    damping_median: float = 0.03
    damping_log_sd: float = 0.25
    temp_range_c: tuple = (0.0, 60.0)
    temp_coeff: float = -0.001
    ref_temp_c: float = 25.0
    nominal_hz: tuple = (paper.MODE1_HZ_ESTIMATED, paper.MODE2_HZ_ESTIMATED)

    def __post_init__(self):
        in_range("spread", self.spread, 0.0, high=0.2, low_open=True)
        in_range("screen", self.screen, 0.0, high=0.12, low_open=True)
        in_range("damping_median", self.damping_median, 0.0, high=MAX_DAMPING, low_open=True)
        in_range("damping_log_sd", self.damping_log_sd, 0.0, high=1.0, low_open=True)
        in_range("temp_coeff", self.temp_coeff, -0.01, high=0.01)
        finite("ref_temp_c", self.ref_temp_c)
        if np.any(finite_vector("nominal_hz", self.nominal_hz, 2) <= 0):
            raise ValueError(f"nominal_hz must be two frequencies > 0, got {self.nominal_hz!r}")
        lo, hi = finite_vector("temp_range_c", self.temp_range_c, 2)
        if not lo < hi:
            raise ValueError(f"temp_range_c must be (low, high) with low < high, "
                             f"got {self.temp_range_c!r}")
        top = max(self.nominal_hz) * (1 + self.screen) * max(self._drift(lo), self._drift(hi))
        if top >= 0.5 / paper.TS:
            raise ValueError(f"screen {self.screen!r} lets a mode reach {top:.0f} Hz, above "
                             f"the Nyquist frequency {0.5 / paper.TS:.0f} Hz")

    def _drift(self, temp_c):
        return 1 + self.temp_coeff * (np.asarray(temp_c) - self.ref_temp_c)

    def sample(self, n, rng):
        """``n`` points x (n, 5) drawn from p with the numpy Generator ``rng``."""
        n, rng = count("n", n, 1, high=10**8), generator("rng", rng)
        s = self.spread / self.screen
        # inverse-CDF draws of the truncated normal: no rejection loop, fixed stream use
        lo = ndtr(-1 / s)
        u = rng.uniform(lo, 1 - lo, (n, 2))
        m = self.spread * ndtri(u)
        ln_xi = np.log(self.damping_median) + self.damping_log_sd * rng.standard_normal((n, 2))
        temp = rng.uniform(*self.temp_range_c, n)
        return np.column_stack([m, ln_xi, temp])

    def log_pdf_m(self, x):
        """log p of the frequency deviations (m1, m2) of points x (n, 5), -inf outside
        p's support (a mode beyond the screen or a damping above MAX_DAMPING); the
        dampings' and temperature's densities are left out because every proposal here
        draws them from p."""
        x = finite_array("x", x, ndim=2)
        if x.shape[1] != len(DIMS):
            raise ValueError(f"x must have shape (n, {len(DIMS)}), got {x.shape}")
        m, ln_xi = x[:, :2], x[:, 2:4]
        z = 1 - 2 * ndtr(-self.screen / self.spread)
        lp = (-0.5 * (m / self.spread) ** 2).sum(axis=1) \
            - 2 * np.log(self.spread * np.sqrt(2 * np.pi) * z)
        outside = (np.abs(m) > self.screen).any(axis=1) | (ln_xi > np.log(MAX_DAMPING)).any(axis=1)
        return np.where(outside, -np.inf, lp)

    def fleet(self, x):
        """The drives of points x (n, 5) as a :class:`adaptive_servo.studies.fleet.Fleet`."""
        x = finite_array("x", x, ndim=2)
        if x.shape[1] != len(DIMS) or np.any(np.isinf(self.log_pdf_m(x))):
            raise ValueError("x must be points (n, 5) inside the population's support")
        drift = self._drift(x[:, 4])
        f1 = self.nominal_hz[0] * (1 + x[:, 0]) * drift
        f2 = self.nominal_hz[1] * (1 + x[:, 1]) * drift
        return fleet.Fleet(f1, f2, np.exp(x[:, 2]), np.exp(x[:, 3]), x[:, 4].copy())


@dataclass(frozen=True)
class Mixture:
    """Proposal q = sum_j alpha_j p_j + sum_k beta_k N(m; mu_k, S_k) p(ln xi, T).

    ``populations`` (p_j, differing in spread and screen only: the dampings and the
    temperature are drawn as in the first) with defensive shares ``alphas``; Gaussians
    over the frequency deviations m = (m1, m2): ``means`` (k, 2), ``covs`` (k, 2, 2),
    ``betas`` (k,); all shares add up to 1.  Each p_j/q <= 1/alpha_j.
    """

    populations: tuple
    alphas: tuple
    means: np.ndarray
    covs: np.ndarray
    betas: np.ndarray

    def __post_init__(self):
        pops = tuple(instance(f"populations[{i}]", p, Population)
                     for i, p in enumerate(sequence("populations", self.populations)))
        alphas = tuple(finite_array("alphas", self.alphas, ndim=1))
        [finite_array(k, getattr(self, k)) for k in ("means", "covs", "betas")]
        if not pops or len(alphas) != len(pops):
            raise ValueError(f"populations and alphas must be non-empty and of one length, got "
                             f"{len(pops)} and {len(alphas)}")
        rest = lambda p: (p.damping_median, p.damping_log_sd, tuple(p.temp_range_c),
                          p.temp_coeff, p.ref_temp_c, tuple(p.nominal_hz))
        if any(rest(p) != rest(pops[0]) for p in pops):
            raise ValueError("populations must differ in spread and screen only")
        for i, a in enumerate(alphas):
            in_range(f"alphas[{i}]", a, 0.0, high=1.0)
        k = np.shape(self.betas)[0] if np.ndim(self.betas) == 1 else -1
        if k < 0 or np.shape(self.means) != (k, 2) or np.shape(self.covs) != (k, 2, 2):
            raise ValueError(f"means, covs and betas must have shapes (k, 2), (k, 2, 2), (k,), "
                             f"got {np.shape(self.means)}, {np.shape(self.covs)}, "
                             f"{np.shape(self.betas)}")
        if np.any(np.asarray(self.betas) < 0) or not np.isclose(sum(alphas) + np.sum(self.betas), 1):
            raise ValueError(f"sum(alphas) + sum(betas) must be 1 with betas >= 0, got alphas "
                             f"{alphas!r}, betas {self.betas!r}")
        if k and np.any(np.linalg.eigvalsh(self.covs) <= 0):
            raise ValueError("covs must be positive definite")

    def alpha(self, population):
        """The defensive share of ``population`` in q (0 if it is not one of them)."""
        instance("population", population, Population)
        return sum(a for p, a in zip(self.populations, self.alphas) if p == population)

    def sample(self, n, rng):
        """``n`` points (n, 5): the component of each draw first, then the points."""
        n, rng = count("n", n, 1, high=10**8), generator("rng", rng)
        counts = rng.multinomial(n, np.concatenate([self.alphas, self.betas]))
        j = len(self.populations)
        parts = [p.sample(c, rng) for p, c in zip(self.populations, counts[:j]) if c]
        for c, mu, S in zip(counts[j:], self.means, self.covs):
            if c:
                g = rng.multivariate_normal(mu, S, c, method="cholesky")
                parts.append(np.column_stack([g, self.populations[0].sample(c, rng)[:, 2:]]))
        return rng.permutation(np.concatenate(parts))

    def log_pdf_m(self, x):
        """log q of the frequency deviations (m1, m2) of points x (n, 5)."""
        x = finite_array("x", x, ndim=2)
        terms = [np.log(a) + p.log_pdf_m(x) for p, a in zip(self.populations, self.alphas)
                 if a > 0]
        for b, mu, S in zip(self.betas, self.means, self.covs):
            d = x[:, :2] - mu
            sol = np.linalg.solve(S, d.T).T
            logdet = np.linalg.slogdet(S)[1]
            terms.append(np.log(b) - 0.5 * (np.sum(d * sol, axis=1) + logdet
                                            + 2 * np.log(2 * np.pi)))
        return np.logaddexp.reduce(np.array(terms), axis=0)

    def weights(self, x, population=None):
        """Importance weights p(x)/q(x) for ``population`` (default: the first), 0 outside
        its support: the same draws re-weighted serve every population."""
        p = self.populations[0] if population is None else \
            instance("population", population, Population)
        return np.exp(p.log_pdf_m(x) - self.log_pdf_m(x))


def _flags(name, fail, n):
    """Failure flags of n points: booleans, or numbers that are all 0 or 1 (a NaN or 0.3
    is no flag, and casting it to bool would count it as a failure)."""
    arr = as_array(name, fail)
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be an array of booleans, got dtype {arr.dtype}")
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    if arr.dtype.kind != "b" and not np.all((arr == 0) | (arr == 1)):
        raise ValueError(f"{name} must hold booleans (or 0 and 1 only), got {fail!r:.60}")
    return arr.astype(bool)


def widened(pop, factor=3.0, alpha=0.2):
    """A pilot proposal: alpha p plus a Gaussian in (m1, m2) ``factor`` times wider than
    p's, centred on the nominal modes; ``alpha`` in [0, 1]."""
    instance("pop", pop, Population)
    factor = in_range("factor", factor, 1.0, high=10.0)
    alpha = in_range("alpha", alpha, 0.0, high=1.0)
    cov = np.eye(2) * (factor * pop.spread) ** 2
    return Mixture((pop,), (alpha,), np.zeros((1, 2)), cov[None], np.array([1 - alpha]))


def cross_entropy_fit(x, w, fail, *, floor_sd):
    """Mean and covariance of the Gaussian closest (in Kullback-Leibler divergence) to the
    zero-variance density p 1_F / P over (m1, m2), from pilot points ``x`` (n, 5) with
    weights p/q ``w`` and failure flags ``fail``: the weighted moments of the failures
    (one cross-entropy step).  ``floor_sd`` (2,) bounds the standard deviations from
    below,
    so a pilot with few failures cannot collapse the proposal."""
    x = finite_array("x", x, ndim=2)
    w = finite_array("w", w, ndim=1)
    floor = finite_array("floor_sd", floor_sd, ndim=1)
    if w.shape != (x.shape[0],) or as_array("fail", fail).shape != w.shape or floor.shape != (2,):
        raise ValueError(f"w and fail must have shape ({x.shape[0]},), floor_sd (2,); got "
                         f"{w.shape}, {np.shape(fail)}, {floor.shape}")
    fail = _flags("fail", fail, x.shape[0])
    if np.any(w < 0) or np.any(floor < 0):
        raise ValueError(f"w and floor_sd must be >= 0, got w from {w.min():g}, floor_sd "
                         f"{floor!r}")
    v = w * fail
    if np.count_nonzero(v) < 2:
        raise ValueError(f"fail must mark at least 2 points of positive weight, got "
                         f"{np.count_nonzero(v)}")
    v = v / v.sum()
    mu = v @ x[:, :2]
    d = x[:, :2] - mu
    S = (v[:, None] * d).T @ d
    sd = np.sqrt(np.diag(S))
    scale = np.maximum(floor / np.maximum(sd, 1e-300), 1.0)
    return mu, S * np.outer(scale, scale)


@dataclass(frozen=True)
class RateEstimate:
    """An importance-sampling rate: value, standard error, 95 % interval, drives, failures
    among them, Kish effective sample size of the failures' weights, and the plain Monte
    Carlo sample with the same variance."""

    rate: float
    se: float
    lo: float
    hi: float
    n: int
    hits: int
    ess: float
    n_mc: float


def rate_estimate(w, fail, alpha=None, *, z=1.96):
    """Rate of ``fail`` under p from draws of q with weights ``w`` = p/q: the mean of
    w 1_F, its standard error from the sample variance and a 95 % interval (for the
    default z) from Hall's (1992) transformation of the studentized mean.

    w 1_F is right-skewed (mostly zeros, a few large weights), and a low mean comes with
    a low standard error, so rate +- z se misses high more often than low: on a Gaussian
    tail of 1 ppm from 200 draws of a cross-entropy proposal (tests/test_oracles_rare.py)
    the truth lay above it in 5.8 % of 10,000 repetitions and below in 1.2 % (coverage
    93.1 +- 0.3 %); this interval: 2.2 % and 2.4 % (95.4 +- 0.2 %).  Hall's monotone cubic
    g(t) = t + a t^2/3 + a^2 t^3/27 + a/6, a = skewness / sqrt(n), removes the skewness
    of t = (rate - P)/se to order 1/n; the interval is rate - se g^-1(+-z) (rate +- z se
    when the skewness is 0).  With no failure the interval is [0, 3/(alpha n)]: every
    weight of a defensive mixture is at most 1/alpha, and no failure in n draws bounds
    q(F) by 3/n (95 %)."""
    w = finite_array("w", w, ndim=1)
    if as_array("fail", fail).shape != w.shape or np.any(w < 0):
        raise ValueError(f"fail must have the shape of w {w.shape} and w must be >= 0, got "
                         f"{np.shape(fail)}")
    fail = _flags("fail", fail, w.size)
    z = positive("z", z)
    # checked even when it is not needed, so a bad alpha never passes unnoticed
    a = 1.0 if alpha is None else in_range("alpha", alpha, 0.0, high=1.0, low_open=True)
    n = w.size
    y = w * fail
    rate = float(y.mean())
    se = float(y.std(ddof=1) / np.sqrt(n)) if n > 1 else np.inf
    hits = int(fail.sum())
    ess = float(y.sum() ** 2 / np.sum(y**2)) if hits else 0.0
    if hits == 0:
        return RateEstimate(0.0, 0.0, 0.0, 3.0 / (a * n), n, 0, 0.0, 0.0)
    n_mc = rate * (1 - rate) / se**2 if se > 0 else np.inf
    lo, hi = _hall_interval(y, rate, se, z)
    return RateEstimate(rate, se, max(lo, 0.0), hi, n, hits, ess, n_mc)


def _hall_interval(y, mean, se, z):
    """(lo, hi) of Hall's transformation interval for the mean of y (see rate_estimate).
    g is increasing (g' = (1 + a t/3)^2), so g^-1 exists everywhere, and since a sample's
    skewness is below sqrt(n), g^-1(z) > 0 > g^-1(-z): the interval holds the mean."""
    sd = y.std()
    if not (np.isfinite(se) and se > 0 and sd > 0):
        return mean - z * se, mean + z * se
    a = float(np.mean((y - mean) ** 3) / sd**3 / np.sqrt(y.size))
    if abs(a) < 1e-12:
        return mean - z * se, mean + z * se
    g_inv = lambda u: 3.0 / a * (np.cbrt(1.0 + a * (u - a / 6.0)) - 1.0)
    return float(mean - se * g_inv(z)), float(mean - se * g_inv(-z))


def paper1_strategies(plants, controller=None):
    """The five notch strategies of the ppm study for ``plants`` (paper 1's drives):
    no notch; fixed xi = 0.3 and wide xi = 1 notches at the nominal modes; the adaptive
    notch (61) from the paper's lambda* and from the corrected estimator (both from the
    noise-free tone experiments (63)-(68), :func:`adaptive_servo.studies.fleet.tone_estimates`)."""
    instance("plants", plants, population.ModalPlants)
    if controller is not None:
        system("controller", controller, plants.Ts)
    C0 = hdd.controller() if controller is None else controller
    n, Ts = len(plants), plants.Ts
    lam1, pk1, _ = fleet.tone_estimates(plants, C0, paper.TONES_MODE1_HZ, bpf=experiment.MODE1.bpf)
    lam2, pk2, _ = fleet.tone_estimates(plants, C0, paper.TONES_MODE2_HZ, bpf=experiment.MODE2.bpf)
    nominal = (paper.MODE1_HZ_ESTIMATED, paper.MODE2_HZ_ESTIMATED)
    return {
        "no notch": [],
        "fixed, ξ = 0.3": [fleet.fixed_notches(n, f, paper.NOTCH_XI) for f in nominal],
        "fixed wide, ξ = 1": [fleet.fixed_notches(n, f, 1.0) for f in nominal],
        "adaptive (paper's λ*)": [fleet.notches_from_lambda(lam) for lam in (lam1, lam2)],
        "adaptive (corrected)": [fleet.notches_from_lambda(estimator.lambda_of(f, Ts))
                                 for f in (pk1, pk2)],
    }


EVENTS = ("unstable", "margin loss")


def failures(pop, x, f_hz, *, controller=None, gm_min_db=3.0, pm_min_deg=30.0, chunk=1000):
    """Failure flags of points x (n, 5) under every strategy of :func:`paper1_strategies`:
    {strategy: {"unstable": bool (n,), "margin loss": bool (n,)}} (margin loss as
    :func:`adaptive_servo.studies.fleet.margin_loss`).  Points outside the population's support
    (weight 0) are not evaluated and count as no failure: they stay in the sample, so an
    estimator's mean is still over every draw of the proposal."""
    instance("pop", pop, Population)
    x = finite_array("x", x, ndim=2)
    if x.shape[1] != len(DIMS):
        raise ValueError(f"x must have shape (n, {len(DIMS)}), got {x.shape}")
    # the thresholds are checked by fleet.margin_loss, but only after the evaluation
    in_range("gm_min_db", gm_min_db, 0.0, high=np.inf)
    in_range("pm_min_deg", pm_min_deg, 0.0, high=90.0)
    if controller is not None:
        system("controller", controller, paper.TS)      # Population.fleet's drives' rate
    inside = np.isfinite(pop.log_pdf_m(x))
    C0 = hdd.controller() if controller is None else controller
    out = {}
    if inside.any():
        plants = pop.fleet(x[inside]).plants()
        # verdicts only (no radius kept): the compiled QR decides, at half the cost
        res = fleet.evaluate(plants, C0, paper1_strategies(plants, C0), f_hz=f_hz, chunk=chunk,
                             radius=False)
    for name in ("no notch", "fixed, ξ = 0.3", "fixed wide, ξ = 1", "adaptive (paper's λ*)",
                 "adaptive (corrected)"):
        flags = {e: np.zeros(len(x), bool) for e in EVENTS}
        if inside.any():
            r = res[name]
            flags["unstable"][inside] = ~r.stable
            flags["margin loss"][inside] = fleet.margin_loss(r, gm_min_db, pm_min_deg)
        out[name] = flags
    return out


def proposal_from_pilot(pilot, x, flags, *, populations, alpha=0.1, max_rate=0.05, min_hits=5,
                        floor=1.0):
    """The next proposal after one cross-entropy step: a Gaussian (:func:`cross_entropy_fit`)
    for every (strategy, event, population) whose failures the sample saw at least
    ``min_hits`` (>= 2, what a fit needs) times and estimated below ``max_rate`` in
    (0, 1] (a common event needs no help),
    in equal shares, plus a defensive share ``alpha`` of every population, which bounds
    each population's weights by 1/alpha.  ``floor``: the Gaussians' standard deviations
    are at least ``floor`` times the population's spread; the drives' failure regions
    are broad bands bent by damping and temperature, and narrower Gaussians (0.3, 0.7)
    missed parts of them: against a million-drive brute force their estimates came out
    up to 2.7 standard errors low, with 1.0 within 1.6.

    ``pilot``: the proposal that drew ``x``; ``flags``: :func:`failures` of ``x``.
    Returns (Mixture, list of the (strategy, event, population index) fitted)."""
    instance("pilot", pilot, Mixture)
    x = finite_array("x", x, ndim=2)
    if isinstance(populations, (str, bytes)) or not np.iterable(populations):
        raise TypeError(f"populations must be a sequence of rare.Population, got "
                        f"{populations!r:.60}")
    populations = tuple(populations)
    for i, pop in enumerate(populations):
        instance(f"populations[{i}]", pop, Population)
    flags = _pilot_flags(flags, x.shape[0])
    max_rate = in_range("max_rate", max_rate, 0.0, high=1.0, low_open=True)
    min_hits = count("min_hits", min_hits, 2)       # cross_entropy_fit needs 2
    floor = in_range("floor", floor, 0.0, high=np.inf)
    fits, labels = [], []
    for name, events in flags.items():
        for event, fail in events.items():
            for i, pop in enumerate(populations):
                w = pilot.weights(x, pop)
                hits = int(np.count_nonzero(fail & (w > 0)))
                if hits >= min_hits and rate_estimate(w, fail).rate < max_rate:
                    floor_sd = np.array([floor * pop.spread] * 2)
                    fits.append(cross_entropy_fit(x, w, fail, floor_sd=floor_sd))
                    labels.append((name, event, i))
    if not fits:
        raise ValueError("the pilot found no event rarer than max_rate with min_hits failures")
    k, a = len(fits), in_range("alpha", alpha, 0.0, high=1.0 / len(populations), low_open=True)
    return Mixture(populations, (a,) * len(populations), np.array([f[0] for f in fits]),
                   np.array([f[1] for f in fits]),
                   np.full(k, (1 - a * len(populations)) / k)), labels


def _pilot_flags(flags, n):
    """{strategy: {event: flags (n,)}} as :func:`failures` returns it, checked."""
    if not isinstance(flags, dict) or not all(isinstance(e, dict) for e in flags.values()):
        raise TypeError(f"flags must be {{strategy: {{event: flags}}}} as rare.failures "
                        f"returns, got {flags!r:.60}")
    return {name: {e: _flags(f"flags[{name!r}][{e!r}]", f, n) for e, f in events.items()}
            for name, events in flags.items()}


def grid_hz(n_low=60, n_high=240, Ts=paper.TS):
    """Frequency grid of the margins [Hz]: ``n_low`` log-spaced points from 100 Hz to
    4 kHz (the crossover), ``n_high`` linear ones from 4 kHz to Nyquist (the modes).
    The study_fleet chapter uses 300 and 1200; the ppm study checks that the coarse
    default gives the same verdicts on a sample."""
    n_low = count("n_low", n_low, 10, high=10**5)
    n_high = count("n_high", n_high, 10, high=10**5)
    # the linear part runs from 4 kHz up to Nyquist
    Ts = in_range("Ts", Ts, 0.0, high=0.4999 / 4000, low_open=True, high_open=True)
    return np.concatenate([np.geomspace(100, 4000, n_low),
                           np.linspace(4000, 0.4999 / Ts, n_high + 1)[1:]])
