"""The book's interactive figures (the explorers page), precomputed with the package.

Each function computes its curves over a small parameter grid with the modules the
chapters use and returns an :class:`~adaptive_servo.bookkit.explorer.Explorer` together with
the numbers it shows, so the page can check them against a direct computation:

* :func:`notch_explorer`: notch damping xi and depth -> notch and loop Bode, margins
  (paper 1's loop, ``hdd``, ``notch``, ``Loop``);
* :func:`mode_explorer`: mode-1 frequency and damping -> the loop gain's resonance peak;
* :func:`lms_explorer`: LMS step as a fraction of Theorem 1's 1/gamma -> lambda_k
  (``experiment``, ``estimator``, ``theorem``);
* :func:`fxlms_explorer`: angle of P and mu V^2 -> the point on the P-plane and the
  error norm of a simulated run (``fxlms``).
"""

import warnings
from dataclasses import dataclass

import numpy as np

from ..paper1 import estimator, experiment, hdd, notch, theorem
from .. import fxlms
from ..core import lti, margins, population
from ..base import paper
from ..base.checks import StepSizeWarning, count, finite_array
from .explorer import Curve, Panel, Slider, explorer

__all__ = [
    "GREY", "Figure", "notch_explorer", "mode_explorer", "lms_explorer",
    "fxlms_explorer"
]

GREY = "#888888"


@dataclass(frozen=True)
class Figure:
    """An explorer and the grid of numbers it displays (for the page's checks)."""

    explorer: object
    data: dict


def _phase_deg(H, shift_deg=0.0):
    """Wrapped phase [deg]; NaN where it wraps, so the line breaks instead of jumping."""
    ph = np.degrees(np.angle(H * np.exp(1j * np.radians(shift_deg))))
    jump = np.abs(np.diff(ph, axis=-1)) > 180
    ph[..., 1:][jump] = np.nan
    return ph


def _db(H):
    return 20 * np.log10(np.abs(H))


def _crossover(f_hz, L):
    """(gain crossover [Hz], phase margin [deg]) of L sampled densely on f_hz."""
    fc, pm, _ = margins.grid_margins(L[None, :], f_hz)
    return float(fc[0]), float(pm[0])


def _axis(name, values, low=-np.inf, high=np.inf):
    """A slider's grid: a nonempty finite 1-D array strictly inside (low, high)."""
    v = finite_array(name, values, ndim=1)
    if v.size == 0 or np.any(v <= low) or np.any(v >= high):
        raise ValueError(f"{name} must be a nonempty grid of values in ({low:g}, {high:g}), "
                         f"got {values!r:.60}")
    return v


def notch_explorer(xis=(0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.7),
                   depths_db=(-6.0, -10.0, -20.0, -30.0, -40.0), n=260):
    """Both notches of paper 1 (centred on the model's modes) with one xi and depth.

    Panels: gain of L without and with the notches and of N alone; phase of L + 180 deg
    (as in the paper's Fig. 6, so the phase margin reads off at crossover) and of N.
    L = C N P is the notch-free loop times the notches' response (exact); the margins
    come from L on a 0.1 Hz grid around the crossover.
    """
    xis, depths_db = _axis("xis", xis, 0.0, np.inf), _axis("depths_db", depths_db, -np.inf, 0.0)
    n = count("n", n, 2, high=10**5)
    loop = hdd.paper_loop()
    f_hz = np.geomspace(100.0, 0.5 / loop.Ts * 0.999, n)
    f_fine = np.arange(300.0, 3000.0, 0.1)
    L0, L0_fine = loop.response(f_hz), loop.response(f_fine)
    centres = [f for f, _ in hdd.DEFAULT_MODES]
    shape = (len(xis), len(depths_db))
    N = np.empty(shape + (n,), complex)
    pm, fc, loss = (np.empty(shape) for _ in range(3))
    for i, xi in enumerate(xis):
        for j, depth in enumerate(depths_db):
            notches = [notch.design(f, loop.Ts, depth, xi) for f in centres]
            N[i, j] = np.prod([lti.filter_response(*ba, f_hz, Ts=loop.Ts) for ba in notches], 0)
            N_fine = np.prod([lti.filter_response(*ba, f_fine, Ts=loop.Ts) for ba in notches], 0)
            fc[i, j], pm[i, j] = _crossover(f_fine, L0_fine * N_fine)
            loss[i, j] = sum(notch.phase_loss_deg(*ba, paper.NOTCH_CROSSOVER_HZ, Ts=loop.Ts)
                             for ba in notches)
    fc0, pm0 = _crossover(f_fine, L0_fine)
    L = L0 * N
    readout = [f"phase margin {pm[i, j]:.1f}° at crossover {fc[i, j]:.0f} Hz "
               f"(no notches: {pm0:.1f}° at {fc0:.0f} Hz)\n"
               f"phase the two notches take at {paper.NOTCH_CROSSOVER_HZ:.0f} Hz: "
               f"{loss[i, j]:.2f}°"
               for i in range(shape[0]) for j in range(shape[1])]
    start = (list(xis).index(paper.NOTCH_XI) if paper.NOTCH_XI in xis else 0,
             list(depths_db).index(paper.NOTCH_DEPTH_DB)
             if paper.NOTCH_DEPTH_DB in depths_db else 0)
    gain = Panel((Curve(f_hz, _db(L0), "L, no notches", GREY, "5 4"),
                  Curve(f_hz, _db(L), "L with notches"),
                  Curve(f_hz, _db(N), "notches N", "#ff7f0e")),
                 "frequency [Hz]", "gain [dB]", (100, f_hz[-1]), (-50, 45), xlog=True,
                 height=210)
    phase = Panel((Curve(f_hz, _phase_deg(L0, 180), "", GREY, "5 4"),
                   Curve(f_hz, _phase_deg(L, 180)),
                   Curve(f_hz, _phase_deg(N), "", "#ff7f0e")),
                  "frequency [Hz]", "phase of L + 180°, of N [deg]", (100, f_hz[-1]),
                  (-180, 180), xlog=True, height=210)
    ex = explorer("notch", [Slider("notch damping ξ [-]", xis, start=start[0]),
                            Slider("notch depth [dB]", depths_db, start=start[1])],
                  [gain, phase], readout=readout)
    return Figure(ex, {"xis": xis, "depths_db": depths_db, "phase_margin_deg": pm,
                       "crossover_hz": fc, "phase_loss_deg": loss, "f_hz": f_hz, "L": L})


def mode_explorer(f1_hz=tuple(np.arange(6200.0, 8601.0, 300.0)),
                  dampings=(0.005, 0.01, 0.02, 0.03, 0.05, 0.1), n=320):
    """The first mode of paper 1's actuator moved and damped, no notches: abs(L) and
    the phase of L + 180 deg from 3 kHz to Nyquist, the mode's peak and stability.

    All settings at once as a modal population (``population``) with paper 1's
    controller; the peak is read on a 2 Hz grid around the mode.
    """
    f1_hz = _axis("f1_hz", f1_hz, 0.0, 0.5 / paper.TS)
    dampings, n = _axis("dampings", dampings, 0.0, 1.0), count("n", n, 2, high=10**5)
    loop0 = hdd.paper_loop()
    Ts, ctrl = loop0.Ts, loop0.controller
    f1, z1 = (a.ravel() for a in np.meshgrid(f1_hz, dampings, indexing="ij"))
    f2, z2 = hdd.DEFAULT_MODES[1]
    plants = population.from_product(np.c_[f1, np.full_like(f1, f2)],
                                     np.c_[z1, np.full_like(z1, z2)], paper.KA, Ts=Ts, Td=paper.TD)
    f_hz = np.linspace(3000.0, 0.5 / Ts * 0.999, n)
    L = lti.response_hz(ctrl, f_hz) * population.response(plants, f_hz)
    near = np.arange(-1500.0, 1500.0, 2.0)
    peak_db, peak_hz = np.empty(f1.size), np.empty(f1.size)
    for k, fk in enumerate(f1):            # one mode frequency per setting
        fk_grid = np.clip(fk + near, 10.0, 0.45 / Ts)
        g = _db(lti.response_hz(ctrl, fk_grid)
                * population.response(plants.rows(k, k + 1), fk_grid)[0])
        peak_db[k], peak_hz[k] = g.max(), fk_grid[int(np.argmax(g))]
    stable = population.closed_loop_radius(plants, ctrl) < 1
    shape = (len(f1_hz), len(dampings))
    readout = [f"mode-1 peak of |L|: {p:+.1f} dB at {f:.0f} Hz\n"
               + ("closed loop stable" if s else "closed loop UNSTABLE")
               for p, f, s in zip(peak_db, peak_hz, stable)]
    f_mode, z_mode = hdd.DEFAULT_MODES[0]
    start = (int(np.argmin(np.abs(np.asarray(f1_hz) - f_mode))),
             list(dampings).index(z_mode) if z_mode in dampings else 0)
    L0 = loop0.response(f_hz)
    zero = Curve([f_hz[0], f_hz[-1]], [0.0, 0.0], "", "#000000", "2 3", 1.2)
    L = L.reshape(shape + (n,))
    gain = Panel((zero, Curve(f_hz, _db(L0), "book's modes", GREY, "5 4"),
                  Curve(f_hz, _db(L), "mode 1 moved")),
                 "frequency [Hz]", "gain of L [dB]", (3000, f_hz[-1]), (-50, 30), height=220)
    phase = Panel((Curve(f_hz, _phase_deg(L0, 180), "", GREY, "5 4"),
                   Curve(f_hz, _phase_deg(L, 180))),
                  "frequency [Hz]", "phase of L + 180° [deg]", (3000, f_hz[-1]), (-180, 180),
                  height=180)
    ex = explorer("modes", [Slider("mode-1 frequency [Hz]", f1_hz, "{:.0f}", start[0]),
                            Slider("mode-1 damping [-]", dampings, start=start[1])],
                  [gain, phase], readout=readout)
    return Figure(ex, {"f1_hz": f1_hz, "dampings": dampings,
                       "peak_db": peak_db.reshape(shape), "peak_hz": peak_hz.reshape(shape),
                       "stable": stable.reshape(shape), "f_hz": f_hz, "L": L})


def lms_explorer(fractions=(0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0, 5.0),
                 n=20000, seed=0, *, points=500):
    """LMS (31) on the band-passed PES of paper 1's mode-1 experiment (with the book's
    noise), for step sizes given as fractions of Theorem 1's 1/gamma (38)."""
    fractions = _axis("fractions", fractions, 0.0, np.inf)
    points = count("points", points, 1, high=10**5)
    run = experiment.simulate(experiment.MODE1, n=n, seed=seed)
    x = run.x
    limit = estimator.theorem1_step_limit(x)
    lam_star = estimator.lambda_star(x)
    every = max(1, x.size // points)
    t_ms = np.arange(x.size)[::every][:x.size // every] * paper.TS * 1e3
    traj, final, bound = [], [], []
    with warnings.catch_warnings():          # steps beyond (38) on purpose
        warnings.simplefilter("ignore", StepSizeWarning)
        for frac in fractions:
            lam = estimator.lms(x, frac * limit)
            traj.append(lam[::every][:t_ms.size])
            final.append(np.mean(lam[lam.size // 2:]) if np.all(np.abs(lam) <= 1)
                         else np.nan)
            if frac < 1:
                a = theorem.best_h(x, frac * limit, lam_star)
                bound.append(float(theorem.bound(frac * limit, a.M, a.delta, a.h)))
            else:
                bound.append(np.nan)
    paper_fracs = ", ".join(f"{mu / limit:.3f}" for mu in paper.STEP_SIZES)
    readout = []
    for frac, lam_end, N in zip(fractions, final, bound):
        head = f"μ = {frac:g}/γ = {frac * limit:.3g}"
        est = (f"time average of λ over the second half {lam_end:.4f} → "
               f"{estimator.frequency_hz(lam_end, paper.TS):.0f} Hz" if np.isfinite(lam_end)
               else "λ left [−1, 1]: the recursion diverges")
        thm = (f"Theorem 1 bounds the final |λ − λ*| by N(μ) = {N:.3g}" if np.isfinite(N)
               else "μ ≥ 1/γ: Theorem 1 says nothing")
        readout.append(f"{head}; {est}\n{thm}; the paper's μ are {paper_fracs} of 1/γ")
    span = (t_ms[0], t_ms[-1])
    panel = Panel((Curve(span, [lam_star] * 2, "λ* = R(1)/R(0)", "#000000", "6 4", 1.5),
                   Curve(span, [paper.LAMBDA_STAR_MODE1] * 2, "paper's λ*", GREY, "2 3", 1.5),
                   Curve(t_ms, np.array(traj), "λ_k")),
                  "time [ms]", "λ [-]", span, (-1.2, 0.4), height=260, legend="upper right")
    ex = explorer("lms", [Slider("step μ as a fraction of 1/γ [-]", fractions, start=3)],
                  [panel], readout=readout)
    return Figure(ex, {"fractions": fractions, "limit": limit, "lam_star": lam_star,
                       "final": np.array(final), "bound": np.array(bound),
                       "trajectories": np.array(traj)})


def fxlms_explorer(angles_deg=tuple(np.arange(-170.0, 171.0, 10.0)),
                   mu_v2=(0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.2, 1.8), n=2400, *, every=12):
    """FXLMS on paper 2's plant at 48 Hz with a model placing P = e^{j angle} (abs(P) = 1):
    the point on the P-plane with the regions of (19) and (26), and the error norm of a
    run from abs(eps(0)) = 1 (adaptation from sample 100, the filters in steady state)."""
    angles_deg, mu_v2 = _axis("angles_deg", angles_deg), _axis("mu_v2", mu_v2, 0.0, np.inf)
    n = count("n", n, 2, high=10**6)
    every = count("every", every, 1, high=n)
    T, F = 1.0 / paper.FX_SAMPLING_HZ, paper.FX_DISTURBANCE_HZ
    Gu, Gd = fxlms.plant()
    W = np.array(fxlms.ideal_compensator(Gu, Gd, F))
    V = abs(lti.response_hz(Gu, F))          # amplitude of v = G^u d for |P| = 1
    d = fxlms.tone(F, T, n, phase=0.3)
    P = np.exp(1j * np.radians(angles_deg))
    models = [fxlms.ratio_model(Gu, p, F) for p in P]
    v = np.array([fxlms.filtered_reference(G, d) for G in models])
    runs = np.repeat(np.arange(P.size), len(mu_v2))
    mus = np.tile(np.asarray(mu_v2) / V**2, P.size)
    with warnings.catch_warnings(), np.errstate(over="ignore", invalid="ignore"):
        warnings.simplefilter("ignore", StepSizeWarning)
        res = fxlms.simulate(Gu, Gd, np.tile(d, (P.size, 1)), v=v, mu=mus,
                             w_init=W - [0.6, 0.8], w_true=W, start=100, every=every,
                             signal_index=runs)
        eps = np.linalg.norm(W - res.w, axis=-1)
    eps = np.where(np.isfinite(eps), eps, 1e30).reshape(P.size, len(mu_v2), -1)
    t_s = np.arange(eps.shape[-1]) * every * T
    rho = np.array([fxlms.floquet_radii(Gu, G, F, mus=np.asarray(mu_v2) / V**2)
                    for G in models])
    wT = 2 * np.pi * F * T
    readout = []
    for i, p in enumerate(P):
        X = p.real
        for j, g in enumerate(mu_v2):
            mean_ok = X > 0 and g < 2 / X
            abs_ok = abs(np.angle(p)) < wT and g < 1 / (2 * X)
            readout.append(
                f"∠P = {angles_deg[i]:+.0f}°, μV² = {g:g}: paper's mean condition (19)-(20) "
                f"{'holds' if mean_ok else 'fails'}, absolute (26)-(27) "
                f"{'holds' if abs_ok else 'fails'}\n"
                f"simulated |ε| after {t_s[-1]:.1f} s: {eps[i, j, -1]:.2g}; exact Floquet "
                f"radius {rho[i, j]:.4f} per sample ("
                + ("converges)" if rho[i, j] < 1 else "diverges)"))
    circle = np.exp(1j * np.linspace(0, 2 * np.pi, 121))
    r = 1.35
    plane = Panel((Curve(circle.real, circle.imag, "", GREY, "3 3", 1.2),
                   Curve([0, 0], [-r, r], "Re P = 0 (19)", "#000000", "6 4", 1.2),
                   Curve([r * np.cos(wT), 0, r * np.cos(wT)],
                         [r * np.sin(wT), 0, -r * np.sin(wT)], "|∠P| = ωT (26)", "#2ca02c",
                         "", 1.5),
                   Curve(np.broadcast_to(P.real[:, None, None], eps.shape[:2] + (1,)),
                         np.broadcast_to(P.imag[:, None, None], eps.shape[:2] + (1,)), "P",
                         "#d62728", marker=True)),
                  "Re P [-]", "Im P [-]", (-r, r), (-r, r), height=230, width=230,
                  legend="lower left")
    trace = Panel((Curve([t_s[0], t_s[-1]], [1.0, 1.0], "", GREY, "5 4", 1.2),
                   Curve(t_s, eps, "error norm |ε(k)|")),
                  "time [s]", "|ε| = |W − Ŵ| [-]", (0, t_s[-1]), (1e-6, 1e3), ylog=True,
                  height=230, legend="upper right")
    ex = explorer("fxlms", [Slider("angle of P [deg]", angles_deg, "{:+.0f}",
                                   list(angles_deg).index(20.0) if 20.0 in angles_deg else 0),
                            Slider("μV² [-]", mu_v2, start=min(3, len(mu_v2) - 1))],
                  [plane, trace], readout=readout, columns=2)
    return Figure(ex, {"angles_deg": angles_deg, "mu_v2": mu_v2, "V": V, "eps": eps,
                       "rho": rho, "t_s": t_s})
