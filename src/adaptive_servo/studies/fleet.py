"""Many drives at once: notch strategies evaluated over a population, vectorised.

:func:`evaluate`, :func:`tone_estimates` and :func:`margin_loss` take any population of
modal plants (:class:`adaptive_servo.core.population.ModalPlants`) and any SISO discrete
controller: frequency responses cost a few array operations per drive, stability comes
from the eigenvalues of the batched interconnection, and no controller's state layout is
assumed.  The rest is the Part III study's population of paper 1's drives: :func:`draw`
makes a :class:`Fleet` of model (5) drives; :func:`~adaptive_servo.paper1.batched.closed_loop_system` gives their closed
loops in the model's physical coordinates, which a simulation with drifting modes needs.
"""

from dataclasses import dataclass

import numpy as np

from ..base import paper
from ..base.checks import (as_array, below_nyquist, count, filter_pair, finite, finite_array,
                           finite_vector, in_range, instance, positive)
from ..core import population
from ..core.lti import filter_response, response_hz
from ..kernels.fleet import loop_rows
from ..paper1 import correction, estimator, hdd, notch
# paper 1's batched drive lives in paper1.batched; the fleet's readers find it here too
from ..paper1.batched import (check_mode_arrays, check_sampling, closed_loop_system,
                              plant_response, sampled_plant, with_notches)

__all__ = ["drive_radius",
           "closed_loop_radii", "controller_response", "notches_from_lambda", "Fleet", "draw",
           "tone_estimates", "fixed_notches", "LoopMetrics", "evaluate", "margin_loss"]


def drive_radius(f1_hz, f2_hz, xi1, xi2, *, notches=(), Ka=paper.KA, Ts=paper.TS, Td=paper.TD,
                       estimator_model="derived"):
    """Spectral radius of the closed loop of each drive (< 1: stable).

    ``notches``: sequence of (b, a) pairs, each b and a of shape (drives, 3) or (3,);
    ``estimator_model``: the controller's form of eq. (2), "derived" or "printed".
    """
    return closed_loop_radii(f1_hz, f2_hz, xi1, xi2=xi2, strategies={0: notches}, Ka=Ka, Ts=Ts, Td=Td,
                             estimator_model=estimator_model)[0]


def closed_loop_radii(f1_hz, f2_hz, xi1, xi2, *, strategies, Ka=paper.KA, Ts=paper.TS,
                      Td=paper.TD, estimator_model="derived"):
    """:func:`drive_radius` under every notch strategy ({name: notches}), as
    {name: radius}: the plants are sampled once (three batched matrix exponentials
    per drive), not once per strategy."""
    Ka, Ts, Td = check_sampling(Ka, Ts, Td)
    f1_hz, f2_hz = check_mode_arrays(f1_hz, f2_hz, xi1, xi2=xi2, Ts=Ts)
    instance("strategies", strategies, dict)
    ctrl = hdd.controller(Ts=Ts, Td=Td, Ka=Ka, estimator_model=estimator_model)
    plant, n = sampled_plant(f1_hz, f2_hz, xi1, xi2=xi2, Ka=Ka, Ts=Ts, Td=Td), len(f1_hz)
    return {name: population.spectral_radius(population.closed_loop(
        plant, with_notches(ctrl, notches, n))[0]) for name, notches in strategies.items()}


def controller_response(f_hz, Ts=paper.TS, Td=paper.TD, *, estimator_model="derived"):
    """C(e^{j w Ts}) of the paper's controller (3)/(4) on a grid; ``estimator_model``
    is the form of eq. (2) its estimator uses ("derived" or "printed")."""
    return response_hz(hdd.controller(Ts=Ts, Td=Td, estimator_model=estimator_model), f_hz)


def notches_from_lambda(lam, depth_db=paper.NOTCH_DEPTH_DB, xi=paper.NOTCH_XI, *, Ts=paper.TS):
    """(b, a) arrays (drives, 3) of the notches (61) for an array of lambda*."""
    lam = np.atleast_1d(finite_array("lam", lam, ndim=(0, 1)))
    if lam.size == 0:
        raise ValueError("lam must hold at least one lambda*, got an empty array")
    positive("Ts", Ts)
    b, a = notch.coefficients_61(lam, notch.depth_factor(depth_db), xi)
    return np.column_stack(b), np.column_stack([np.ones_like(lam), *a])


# --- a drawn fleet and the notch strategies evaluated on it ------------------------------

@dataclass(frozen=True)
class Fleet:
    """A population of drives: each drive's two modes (frequency [Hz], damping) and its
    operating temperature [deg C].  Arrays of one length (the number of drives)."""

    f1_hz: np.ndarray
    f2_hz: np.ndarray
    xi1: np.ndarray
    xi2: np.ndarray
    temp_c: np.ndarray

    def __post_init__(self):
        names = ("f1_hz", "f2_hz", "xi1", "xi2", "temp_c")
        arrays = [finite_array(k, getattr(self, k), ndim=1) for k in names]
        if arrays[0].size == 0 or any(a.shape != arrays[0].shape for a in arrays):
            raise ValueError(f"f1_hz, f2_hz, xi1, xi2 and temp_c must be 1-D arrays of one "
                             f"nonzero length, got shapes {[a.shape for a in arrays]}")
        for k, a in zip(names[:4], arrays):
            if np.any(a <= 0):
                raise ValueError(f"{k} must be > 0, got {a!r:.60}")

    def __len__(self):
        return self.f1_hz.size

    def subset(self, n):
        """The first ``n`` drives (the draws are independent, so this is a smaller fleet)."""
        n = count("n", n, 1, high=len(self))
        return Fleet(*(getattr(self, k)[:n] for k in ("f1_hz", "f2_hz", "xi1", "xi2", "temp_c")))

    @property
    def modes(self):
        """(f1_hz, f2_hz, xi1, xi2), the arguments of :func:`~adaptive_servo.paper1.batched.plant_response`."""
        return self.f1_hz, self.f2_hz, self.xi1, self.xi2

    def plants(self, Ka=paper.KA, Ts=paper.TS, Td=paper.TD):
        """The drives' plants (5) as :class:`adaptive_servo.core.population.ModalPlants`."""
        return population.from_product(np.column_stack([self.f1_hz, self.f2_hz]),
                                       np.column_stack([self.xi1, self.xi2]), Ka, Ts=Ts, Td=Td)


def draw(n, seed=0, spread=0.1, *, temp_range_c=(0.0, 60.0), temp_coeff=-0.001,
         damping=(0.015, 0.045), nominal_hz=(paper.MODE1_HZ_ESTIMATED, paper.MODE2_HZ_ESTIMATED),
         ref_temp_c=25.0):
    """Draw a fleet of model (5) drives (the Part III study's assumptions; the paper gives
    no spread).

    f_i = f_nom,i (1 + m_i)(1 + temp_coeff (T - ref_temp_c)) with m_i uniform in
    [-spread, spread], independent for the two modes; T uniform in ``temp_range_c``;
    dampings uniform in ``damping``.  Draw order: T, m_1, m_2, xi_1, xi_2 from
    ``numpy.random.default_rng(seed)``, so a fleet drawn with other spreads or dampings
    keeps the same random numbers.
    """
    n = count("n", n, 1, high=10**7)
    spread = in_range("spread", spread, 0.0, high=0.5)
    t_lo, t_hi = finite_vector("temp_range_c", temp_range_c, 2)
    d_lo, d_hi = finite_vector("damping", damping, 2)
    if not t_lo <= t_hi:
        raise ValueError(f"temp_range_c must be (low, high) with low <= high, got {temp_range_c!r}")
    if not 0 < d_lo <= d_hi < 1:
        raise ValueError(f"damping must be (low, high) with 0 < low <= high < 1, got {damping!r}")
    temp_coeff = in_range("temp_coeff", temp_coeff, -0.01, high=0.01)
    f_nom = finite_array("nominal_hz", nominal_hz, ndim=1)
    if f_nom.shape != (2,) or np.any(f_nom <= 0):
        raise ValueError(f"nominal_hz must be two frequencies > 0, got {nominal_hz!r}")
    rng = np.random.default_rng(count("seed", seed))
    temp = rng.uniform(t_lo, t_hi, n)
    drift = 1 + temp_coeff * (temp - finite("ref_temp_c", ref_temp_c))
    f1 = f_nom[0] * (1 + rng.uniform(-spread, spread, n)) * drift
    f2 = f_nom[1] * (1 + rng.uniform(-spread, spread, n)) * drift
    xi1 = rng.uniform(d_lo, d_hi, n)
    xi2 = rng.uniform(d_lo, d_hi, n)
    check_mode_arrays(f1, f2, xi1, xi2=xi2, Ts=paper.TS)
    return Fleet(f1, f2, xi1, xi2, temp)


def tone_estimates(plants, controller, tones_hz, *, bpf):
    """Both estimators of each drive's mode from a noise-free closed-loop tone experiment.

    ``plants``: :class:`adaptive_servo.core.population.ModalPlants`; ``controller``: a SISO
    discrete system at ``plants.Ts`` (reads the PES, commands the plant input).  The
    paper's lambda* (21) weights the tones (10) by abs(P S)^2 abs(H_BPF)^2 (the steady
    state (11) through the band-pass filter (12)); the corrected estimator
    (:func:`adaptive_servo.paper1.experiment.corrected_estimate_hz`, noise-free, so P is
    recovered exactly) locates the peak of abs(w^2 P) on the tone grid.  A peak at an end
    of the grid is no estimate; there the corrected estimator falls back to lambda*.

    Returns (lambda_star, corrected_hz, interior) arrays of shape (drives,).
    """
    population.check_controller(controller, instance("plants", plants, population.ModalPlants).Ts)
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    for i, f in enumerate(tones):
        below_nyquist(f"tones_hz[{i}]", f, plants.Ts)
    bpf = filter_pair("bpf", bpf)
    P = population.response(plants, tones)
    C = response_hz(controller, tones)
    amp = np.abs(P / (1 + C * P)) * np.abs(filter_response(*bpf, tones, Ts=plants.Ts))
    cosw = np.cos(2 * np.pi * tones * plants.Ts)
    lam = (amp**2 @ cosw) / (amp**2).sum(axis=1)
    peak, interior = correction.parabolic_peak(tones, np.log(np.abs(P) * (2 * np.pi * tones) ** 2))
    peak = np.where(interior, peak, estimator.frequency_hz(lam, plants.Ts))
    return lam, peak, interior


def fixed_notches(n, f_hz, xi, *, depth_db=paper.NOTCH_DEPTH_DB, Ts=paper.TS):
    """The same notch (9) for ``n`` drives: (b, a) arrays of shape (n, 3)."""
    b, a = notch.design(f_hz, Ts, depth_db, xi)
    n = count("n", n, 1, high=10**7)
    return np.broadcast_to(b, (n, 3)), np.broadcast_to(a, (n, 3))


@dataclass(frozen=True)
class LoopMetrics:
    """Loop metrics of every drive under one notch strategy (arrays over the drives):
    crossover [Hz], phase margin [deg], gain margin above crossover [dB]
    (:func:`adaptive_servo.core.margins.grid_margins`), the largest loop gain [dB] within 3 % of each mode
    (drives, modes), closed-loop stability and, from :func:`evaluate`, the spectral
    radius it was decided by (None when the metrics were given without it)."""

    crossover_hz: np.ndarray
    phase_margin_deg: np.ndarray
    gain_margin_db: np.ndarray
    peak_db: np.ndarray
    stable: np.ndarray
    radius: np.ndarray = None

    def __post_init__(self):
        stable = as_array("stable", self.stable)
        if stable.dtype.kind != "b" or stable.ndim != 1 or stable.size == 0:
            raise TypeError(f"stable must be a 1-D boolean array, got {self.stable!r:.60}")
        n = stable.size
        for k in ("crossover_hz", "phase_margin_deg", "gain_margin_db", "peak_db"):
            a = finite_array(k, getattr(self, k), check_finite=False)    # inf gm: no crossing
            if a.shape[:1] != (n,) or a.ndim != (2 if k == "peak_db" else 1):
                raise ValueError(f"{k} must have {n} rows (one per drive), got shape {a.shape}")
        if self.radius is not None:
            r = finite_array("radius", self.radius, ndim=1)
            if r.shape != (n,) or np.any(r < 0):
                raise ValueError(f"radius must be {n} values >= 0, got {self.radius!r:.60}")

    def subset(self, n):
        """The metrics of the first ``n`` drives."""
        n = count("n", n, 1, high=len(self.stable))
        return LoopMetrics(self.crossover_hz[:n], self.phase_margin_deg[:n], self.gain_margin_db[:n],
                           self.peak_db[:n], self.stable[:n],
                           None if self.radius is None else self.radius[:n])


def evaluate(plants, controller, strategies, *, f_hz, chunk=1000, radius=True):
    """:class:`LoopMetrics` of every drive of ``plants`` with ``controller`` under every
    notch strategy.

    ``plants``: :class:`adaptive_servo.core.population.ModalPlants`; ``controller``: a SISO
    discrete system at ``plants.Ts``; ``strategies`` maps a name to a sequence of (b, a)
    notch arrays of shape (drives, k) or (k,), placed between controller and plant.  Each
    chunk's plant responses on the grid ``f_hz`` are computed once and shared by the
    strategies; stability comes from the eigenvalues of the interconnection
    (:func:`adaptive_servo.core.population.closed_loop_radius`, kept as ``radius``).  With
    ``radius=False`` the verdicts are :func:`adaptive_servo.core.population.schur_stable`'s
    (the same, at about half the cost) and no radius is kept (None).  Returns
    {name: LoopMetrics}.
    """
    population.check_controller(controller, instance("plants", plants, population.ModalPlants).Ts)
    f = finite_array("f_hz", f_hz, ndim=1)
    if f.size < 2 or np.any(np.diff(f) < 0):
        raise ValueError(f"f_hz must be a non-descending grid of at least 2 frequencies, got "
                         f"{f_hz!r:.60}")
    instance("strategies", strategies, dict)
    chunk = count("chunk", chunk, 1, high=10**6)
    if not isinstance(radius, (bool, np.bool_)):
        raise TypeError(f"radius must be True or False, got {radius!r:.60}")
    n, Ts = len(plants), plants.Ts
    C = response_hz(controller, f)
    modes = plants.mode_hz
    cols = {name: {k: [] for k in LoopMetrics.__dataclass_fields__} for name in strategies}
    for name, pairs in strategies.items():
        for b, a in pairs:
            for label, x in (("b", b), ("a", a)):
                if np.ndim(x) not in (1, 2) or (np.ndim(x) == 2 and np.shape(x)[0] != n):
                    raise ValueError(f"notch {label} of strategy {name!r} must have shape (k,) "
                                     f"or ({n}, k), got {np.shape(x)}")
    zinv = np.exp(-2j * np.pi * f * Ts)
    # per strategy, once: the product of the notches every drive shares (applied to the
    # loop gain directly; None if there is none) and the per-drive notches as
    # (drives, k) arrays (to the kernel)
    shared, full = {}, {}
    for name, pairs in strategies.items():
        shared[name], full[name] = None, []
        for b, a in pairs:
            full[name].append((np.broadcast_to(b, (n, np.shape(b)[-1])),
                               np.broadcast_to(a, (n, np.shape(a)[-1]))))
            if _shared(b) and _shared(a):
                h = filter_response(*(x[0] for x in full[name][-1]), f, Ts=Ts)
                shared[name] = h if shared[name] is None else shared[name] * h
    for lo in range(0, n, chunk):
        part = plants.rows(lo, lo + chunk)
        m = len(part)
        PC = C * population.response(part, f)
        for name, pairs in strategies.items():
            rows = [(b[lo:lo + m], a[lo:lo + m]) for b, a in full[name]]
            own = [r for r, (b, a) in zip(rows, pairs) if not (_shared(b) and _shared(a))]
            c = cols[name]
            out = [np.empty(m), np.empty(m), np.empty(m), np.empty((m, modes.shape[1]))]
            L = PC if shared[name] is None else PC * shared[name]
            loop_rows(np.ascontiguousarray(L), f, *_stacked(own, m, zinv),
                      np.ascontiguousarray(modes[lo:lo + m]), *out)
            for key, v in zip(("crossover_hz", "phase_margin_deg", "gain_margin_db", "peak_db"), out):
                c[key].append(v)
            ctrl = with_notches(controller, rows, m)
            if radius:
                c["radius"].append(population.closed_loop_radius(part, ctrl))
                c["stable"].append(c["radius"][-1] < 1)
            else:
                c["stable"].append(population.schur_stable(population.closed_loop(
                    population.state_space(part), ctrl)[0]))
    return {name: LoopMetrics(**{k: np.concatenate(v) if v else None for k, v in c.items()})
            for name, c in cols.items()}


def _shared(x):
    """A coefficient array that is the same for every drive: 1-D, or broadcast (stride 0)."""
    x = np.asarray(x)
    return x.ndim == 1 or x.strides[0] == 0


def _stacked(pairs, m, zinv):
    """Powers z^-k (F, K) and the notches' coefficients (notches, m, K), zero-padded, as :func:`adaptive_servo.kernels.fleet.loop_rows` takes them."""
    K = max([1] + [max(np.shape(b)[-1], np.shape(a)[-1]) for b, a in pairs])
    B = np.zeros((len(pairs), m, K))
    A = np.zeros((len(pairs), m, K))
    for q, (b, a) in enumerate(pairs):
        B[q, :, :np.shape(b)[-1]] = finite_array("b", b)
        A[q, :, :np.shape(a)[-1]] = finite_array("a", a)
    return zinv[:, None] ** np.arange(K), B, A


def margin_loss(metrics, gm_min_db=3.0, pm_min_deg=30.0):
    """Drives that lose margin: unstable, or gain margin below ``gm_min_db``, or phase
    margin below ``pm_min_deg`` (boolean array; ``metrics`` is a :class:`LoopMetrics`)."""
    instance("metrics", metrics, LoopMetrics)
    gm_min_db = in_range("gm_min_db", gm_min_db, 0.0, high=np.inf)
    pm_min_deg = in_range("pm_min_deg", pm_min_deg, 0.0, high=90.0)
    return ~metrics.stable | (metrics.gain_margin_db < gm_min_db) | \
        (metrics.phase_margin_deg < pm_min_deg)
