"""The disk-drive track-following loop of Kang & Kim (2003), Part II of the paper.

Signal convention (Fig. 1): the controller C(z) reads the position error signal
PES = r - y with r = 0 and commands the VCM current u; the notches N(z) sit between
controller and actuator; the actuator P(z) is the ZOH-sampled model (5) with the
computation delay Td of (2).  The loop gain is L(z) = C(z) N(z) P(z), so the
sensitivity is S = 1/(1 + L) and the phase margin is the angle of -L at crossover.

Units: time in s, frequency in Hz at the interface, Ka in (position unit)/s^2/A.  The
position unit is whatever the PES is measured in; the gains (62) fix it implicitly
(the servo chapter shows that a loop with crossover near 1.2 kHz results from them).
"""

import numpy as np
import control
from scipy.optimize import brentq

from ..base import cache, paper
from ..base.checks import (below_nyquist, check_modes, count, finite, finite_array, finite_vector, in_range,
                      notch_list, positive, system)
from ..core.lti import filter_system, response_hz
from .actuator import continuous, zoh_with_delay
from ..core.loop import Loop
from ..core.margins import (closed_loop_stable, crossover_hz, gain_margin_db, is_stable,
                            phase_crossovers_hz, phase_margin_deg)

__all__ = [
    "DEFAULT_MODES", "actuator", "rigid_body_with_bias", "delay_matrices",
    "discretize_with_delay", "printed_eq2", "blended_eq2", "plant", "controller",
    "default_controller", "default_plant", "estimator_poles", "regulator_poles",
    "paper_loop", "open_loop", "perturbed_loop", "fit_gain_and_delay",
    "subresonant_gain", "excitation_to_pes", "peak_gain_db"
]

DEFAULT_MODES = ((paper.MODE1_HZ_ESTIMATED, 0.03), (paper.MODE2_HZ_ESTIMATED, 0.03))
"""Resonance modes ((f_hz, damping), ...) used when none are given.

The frequencies are the paper's estimates (7.4 kHz, 10.05 kHz, section IV); the
damping 0.03 is this book's choice: the paper prints none.  The servo chapter shows how
crossover and margins move with it.
"""


# --- continuous models -----------------------------------------------------------------

def actuator(modes=DEFAULT_MODES, Ka=paper.KA):
    """Continuous actuator model, eq. (5): Ka/s^2 times one low-pass mode per pair.

    P(s) = Ka/s^2 * prod_i w_i^2/(s^2 + 2 xi_i w_i s + w_i^2), w_i = 2 pi f_i.
    With ``modes=()`` this is the rigid body (1).  States: the modes' (output, rate)
    pairs, the last mode first, then position x and velocity v; input the current u
    [A]; output x.  Built by :func:`adaptive_servo.paper1.actuator.continuous`.
    """
    Ka = positive("Ka", Ka)
    modes = check_modes(modes)
    f_hz = np.array([[f for f, _ in modes]]).reshape(1, len(modes))
    damping = np.array([[d for _, d in modes]]).reshape(1, len(modes))
    A, B, C = continuous(f_hz, damping, Ka)
    return control.ss(A[0], B[0][:, None], C[0][None, :], [[0.0]])


def rigid_body_with_bias(Ka=paper.KA):
    """Continuous model behind the estimator: x'' = Ka (u + w), w constant, eq. (1).

    States (x, v, w), input u, output x.
    """
    Ka = positive("Ka", Ka)
    A = [[0.0, 1.0, 0.0], [0.0, 0.0, Ka], [0.0, 0.0, 0.0]]
    return control.ss(A, [[0.0], [Ka], [0.0]], [[1.0, 0.0, 0.0]], [[0.0]])


# --- discretisation with a computation delay --------------------------------------------

def delay_matrices(sys, Ts, Td):
    """(Phi, Gamma0, Gamma1) of the ZOH model with input delay, eq. (2) generalised.

    x_{k+1} = Phi x_k + Gamma0 u_k + Gamma1 u_{k-1} with
    Phi = e^{A Ts}, Gamma0 = int_0^{Ts-Td} e^{A s} ds B,
    Gamma1 = e^{A (Ts-Td)} int_0^{Td} e^{A s} ds B.
    """
    Ts = positive("Ts", Ts)
    Td = in_range("Td", Td, 0.0, high=Ts, high_open=True)
    if not isinstance(sys, (control.StateSpace, control.TransferFunction)) \
            or not control.isctime(sys, strict=True):
        raise ValueError(f"sys must be a continuous-time system, got {sys!r:.60}")
    A, B = (np.asarray(m, float) for m in control.ssdata(sys)[:2])
    return tuple(m[0] for m in zoh_with_delay(A[None], B[None], Ts, Td=Td))


def discretize_with_delay(sys, Ts, Td):
    """ZOH discretisation of a continuous system whose input is delayed by 0 <= Td < Ts.

    Eq. (2) of Kang & Kim for a general state-space system.  For Td > 0 the state is
    augmented with the previous input, [x_k; u_{k-1}]; for Td = 0 the result is the
    plain zero-order-hold model (identical to ``control.c2d(sys, Ts, 'zoh')``).
    Returns a ``control.StateSpace`` with ``dt=Ts``.
    """
    sys = control.ss(sys)
    Ts = positive("Ts", Ts)             # a Python float: python-control takes no float32 dt
    Phi, Gamma0, Gamma1 = delay_matrices(sys, Ts, Td)
    C, D = np.asarray(sys.C, float), np.asarray(sys.D, float)
    if Td == 0:
        return control.ss(Phi, Gamma0, C, D, Ts)
    n, m = Gamma0.shape
    Ad = np.block([[Phi, Gamma1], [np.zeros((m, n)), np.zeros((m, m))]])
    Bd = np.vstack([Gamma0, np.eye(m)])
    # y(k Ts) sees the input applied over the last Td of the previous interval.
    Cd = np.hstack([C, D])
    return control.ss(Ad, Bd, Cd, np.zeros_like(D), Ts)


def printed_eq2(Ka=paper.KA, Ts=paper.TS, Td=paper.TD):
    """(Phi, Gamma0, Gamma1) exactly as printed in eq. (2), for comparison only.

    The printed first entry of Gamma1 is Ka (2Ts - Td) Td; the derivation gives half
    of it (the servo chapter shows why).  The package never uses this form.
    """
    Ka, Ts = positive("Ka", Ka), positive("Ts", Ts)
    Td = in_range("Td", Td, 0.0, high=Ts, high_open=True)
    Phi = np.array([[1.0, Ts, Ka * Ts**2 / 2], [0.0, 1.0, Ka * Ts], [0.0, 0.0, 1.0]])
    Gamma0 = np.array([[Ka * (Ts - Td) ** 2 / 2], [Ka * (Ts - Td)], [0.0]])
    Gamma1 = np.array([[Ka * (2 * Ts - Td) * Td], [Ka * Td], [0.0]])
    return Phi, Gamma0, Gamma1


def blended_eq2(c, Ka=paper.KA, Ts=paper.TS, *, Td=paper.TD):
    """(Phi, Gamma0, Gamma1) of eq. (2) with the position entry of Gamma1 scaled by c.

    ``c = 1`` gives the derived matrices (:func:`delay_matrices` of the rigid body with
    bias), ``c = 2`` the matrices as printed (:func:`printed_eq2`), whose Gamma1
    position entry is twice the derived one; 0 <= c <= 4.
    """
    c = in_range("c", c, 0.0, high=4.0)
    Phi, Gamma0, Gamma1 = delay_matrices(rigid_body_with_bias(Ka), Ts, Td)
    Gamma1 = Gamma1.copy()
    Gamma1[0, 0] *= c
    return Phi, Gamma0, Gamma1


def _estimator_matrices(model):
    try:
        Phi, Gamma0, Gamma1 = model
    except (TypeError, ValueError):
        raise ValueError("estimator_model must be 'derived' or 'printed' (or a (Phi, "
                         f"Gamma0, Gamma1) triple), got {model!r}") from None
    out = []
    for name, m, shape in (("Phi", Phi, (3, 3)), ("Gamma0", Gamma0, (3, 1)),
                           ("Gamma1", Gamma1, (3, 1))):
        m = finite_array(f"estimator_model {name}", m, ndim=2)
        if m.shape != shape:
            raise ValueError(f"estimator_model {name} must have shape {shape}, got {m.shape}")
        out.append(m)
    return out


def plant(modes=DEFAULT_MODES, Ka=paper.KA, Ts=paper.TS, *, Td=paper.TD):
    """Sampled actuator P(z): model (5) through ZOH with computation delay Td, eq. (2)."""
    Ts = positive("Ts", Ts)
    check_modes(modes, Ts)
    P = discretize_with_delay(actuator(modes, Ka), Ts, Td)
    if not all(np.isfinite(m).all() for m in (P.A, P.B, P.C)):
        raise ValueError(f"Ka = {Ka!r} overflows the sampled plant (non-finite matrices)")
    return P


# --- controller: current estimator (3) + state feedback (4) ------------------------------

def controller(estimator_gains=paper.ESTIMATOR_GAINS, feedback_gains=paper.FEEDBACK_GAINS,
               Ka=paper.KA, *, Ts=paper.TS, Td=paper.TD, estimator_model="derived"):
    """Controller C(z) from PES to current u: estimator (3a)/(3b) and feedback (4).

    The estimator model is the rigid body with bias (1) discretised by (2).  With
    measurement y_k = -PES_k:

        xhat_k = xbar_k + l (y_k - xbar_k[0])                     (3a)
        u_k    = -Kx xhat_k - Kv vhat_k - what_k                  (4)
        xbar_{k+1} = Phi xhat_k + Gamma0 u_k + Gamma1 u_{k-1}      (3b)

    Controller state (xbar_k, u_{k-1}).  Returns a ``control.StateSpace`` (dt=Ts)
    with u = C(z) PES.  ``estimator_model="printed"`` builds the estimator from the
    matrices as printed in (2) (see :func:`printed_eq2`) instead of the derived ones;
    a triple ``(Phi, Gamma0, Gamma1)`` of shapes (3, 3), (3, 1), (3, 1) uses those
    (for example :func:`blended_eq2`).
    """
    Ka, Ts = positive("Ka", Ka), positive("Ts", Ts)       # Python floats (float32 too)
    Td = in_range("Td", Td, 0.0, high=Ts, high_open=True)
    gains_l = finite_vector("estimator_gains", estimator_gains, 3)     # (l1, l2, l3)
    kx, kv = finite_vector("feedback_gains", feedback_gains, 2)
    if isinstance(estimator_model, str) and estimator_model == "derived":
        Phi, Gamma0, Gamma1 = delay_matrices(rigid_body_with_bias(Ka), Ts, Td)
    elif isinstance(estimator_model, str) and estimator_model == "printed":
        Phi, Gamma0, Gamma1 = printed_eq2(Ka, Ts, Td)
    elif not isinstance(estimator_model, str):
        Phi, Gamma0, Gamma1 = _estimator_matrices(estimator_model)
    else:
        raise ValueError(f"estimator_model must be 'derived' or 'printed' (or a (Phi, "
                         f"Gamma0, Gamma1) triple), got {estimator_model!r}")
    H = np.array([[1.0, 0.0, 0.0]])
    K = np.array([[kx, kv, 1.0]])
    Lg = gains_l.reshape(3, 1)
    update = np.eye(3) - Lg @ H            # xhat = update @ xbar + Lg y
    # u_k = -K update xbar_k - K Lg y_k
    Cu, Du = -K @ update, -K @ Lg
    A11 = Phi @ update + Gamma0 @ Cu
    B1 = Phi @ Lg + Gamma0 @ Du
    Ac = np.block([[A11, Gamma1], [Cu, np.zeros((1, 1))]])
    By = np.vstack([B1, Du])
    Cc = np.hstack([Cu, np.zeros((1, 1))])
    # input is PES = -y
    return control.ss(Ac, -By, Cc, -Du, Ts)


@cache.read_only(16)
def _matrices(kind, modes, Ts):
    """(A, B, C, D) of the plant (5)/(2) of ``modes`` or of the default controller
    (3)/(4), read-only: chapters and studies ask for the same ones many times."""
    sys = plant(modes, Ts=Ts) if kind == "plant" else controller(Ts=Ts)
    return tuple(np.asarray(m, float) for m in (sys.A, sys.B, sys.C, sys.D))


def default_controller(Ts=paper.TS):
    """:func:`controller` with the paper's gains (62) at ``Ts``: a new
    ``control.StateSpace`` each call, from matrices computed once."""
    Ts = positive("Ts", Ts)
    return control.ss(*_matrices("controller", (), Ts), Ts)


def default_plant(modes=DEFAULT_MODES, Ts=paper.TS):
    """:func:`plant` of ``modes`` with the paper's Ka and Td at ``Ts``: a new
    ``control.StateSpace`` each call, from matrices computed once per modes."""
    Ts = positive("Ts", Ts)
    return control.ss(*_matrices("plant", check_modes(modes, Ts), Ts), Ts)


def estimator_poles(estimator_gains=paper.ESTIMATOR_GAINS, Ka=paper.KA, Ts=paper.TS):
    """Eigenvalues of the current estimator's error dynamics, Phi - l H Phi (3)."""
    Lg = finite_vector("estimator_gains", estimator_gains, 3).reshape(3, 1)
    Phi, _, _ = delay_matrices(rigid_body_with_bias(Ka), Ts, 0.0)
    H = np.array([[1.0, 0.0, 0.0]])
    return np.linalg.eigvals(Phi - Lg @ H @ Phi)


def regulator_poles(feedback_gains=paper.FEEDBACK_GAINS, Ka=paper.KA, Ts=paper.TS,
                    *, Td=paper.TD):
    """Eigenvalues of the delayed rigid body (x, v, u_{k-1}) under u = -Kx x - Kv v."""
    kx, kv = finite_vector("feedback_gains", feedback_gains, 2)
    Phi, Gamma0, Gamma1 = delay_matrices(actuator((), Ka), Ts, Td)
    K = np.array([[kx, kv]])
    A = np.block([[Phi - Gamma0 @ K, Gamma1], [-K, np.zeros((1, 1))]])
    return np.linalg.eigvals(A)


# --- loops --------------------------------------------------------------------------

def paper_loop(modes=DEFAULT_MODES, notches=(), *, Ka=paper.KA, Ts=paper.TS, Td=paper.TD,
               estimator_gains=paper.ESTIMATOR_GAINS, feedback_gains=paper.FEEDBACK_GAINS,
               estimator_model="derived"):
    """Paper 1's drive as a :class:`~adaptive_servo.core.loop.Loop`: the plant (5)/(2) and the
    controller (3)/(4) with the gains (62), notches between them."""
    return Loop(plant(modes, Ka, Ts, Td=Td),
                controller(estimator_gains, feedback_gains, Ka, Ts=Ts, Td=Td, estimator_model=estimator_model), notches)


def open_loop(modes=DEFAULT_MODES, notches=(), *, Ka=paper.KA, Ts=paper.TS, Td=paper.TD,
              estimator_gains=paper.ESTIMATOR_GAINS, feedback_gains=paper.FEEDBACK_GAINS):
    """Loop gain L(z) = C(z) N(z) P(z), discrete with dt=Ts; S = 1/(1 + L).

    ``modes``: sequence of (frequency_hz, damping) for model (5); ``notches``: sequence
    of (b, a) in powers of z^-1 placed between controller and actuator.
    """
    P = plant(modes, Ka, Ts, Td=Td)
    C = controller(estimator_gains, feedback_gains, Ka, Ts=Ts, Td=Td)
    loop = C
    for b, a in notch_list("notches", notches):
        loop = control.series(loop, filter_system(b, a, Ts))
    return control.series(loop, P)


def perturbed_loop(gain=1.0, extra_delay=0.0, modes=DEFAULT_MODES, *, ctrl=None, notches=()):
    """Loop gain with a plant that differs from the controller's model.

    The plant is model (5) with gain ``Ka * gain`` and input delay ``Td + extra_delay``
    (0 <= Td + extra_delay < Ts), sampled by (2); the controller is ``ctrl`` (default:
    :func:`controller` built for the nominal Ka and Td), so the estimator does not know
    about the change.  ``extra_delay = -Td`` removes the computation delay from the
    plant only.  Returns L = C N P (dt = Ts).
    """
    gain = positive("gain", gain)
    extra_delay = finite("extra_delay", extra_delay)
    Td = in_range("Td + extra_delay", paper.TD + extra_delay, 0.0, high=paper.TS, high_open=True)
    if ctrl is not None:
        system("ctrl", ctrl)
    loop = controller() if ctrl is None else ctrl
    for b, a in notch_list("notches", notches):
        loop = control.series(loop, filter_system(b, a, paper.TS))
    return control.series(loop, plant(modes, paper.KA * gain, paper.TS, Td=Td))


def fit_gain_and_delay(target_crossover_hz, target_pm_deg, modes=DEFAULT_MODES,
                       *, gain_range=(0.5, 2.0), delay_range=(0.0, 15e-6), iterations=20):
    """(gain, extra_delay) of :func:`perturbed_loop` that reproduce a measured loop.

    The plant-gain factor mostly sets the crossover and the extra delay the phase
    margin (a delay inside the sampling interval changes abs(L) near crossover only by
    aliasing, about 1e-6 relative), so the two are solved alternately by Brent's method
    in the given brackets until both targets hold to 1e-9.
    """
    target_crossover_hz = positive("target_crossover_hz", target_crossover_hz)
    target_pm_deg = finite("target_pm_deg", target_pm_deg)
    g_lo, g_hi = (positive(f"gain_range[{i}]", g)
                  for i, g in enumerate(finite_vector("gain_range", gain_range, 2)))
    d_lo, d_hi = finite_vector("delay_range", delay_range, 2)
    gain, delay = 1.0, 0.0
    for _ in range(count("iterations", iterations, 1, high=100)):
        gain = brentq(lambda k: crossover_hz(perturbed_loop(k, delay, modes))
                      - target_crossover_hz, g_lo, g_hi, xtol=1e-14)
        delay = brentq(lambda d: phase_margin_deg(perturbed_loop(gain, d, modes))
                       - target_pm_deg, d_lo, d_hi, xtol=1e-16)
        if abs(crossover_hz(perturbed_loop(gain, delay, modes)) - target_crossover_hz) \
                < 1e-9 * target_crossover_hz:
            return gain, delay
    raise ValueError(f"fit_gain_and_delay did not converge in {iterations} iterations")


def subresonant_gain(f_hz, modes=DEFAULT_MODES):
    """Gain of the modes of (5) at f_hz relative to the rigid body, prod_i abs(H_i).

    H_i = w_i^2/(w_i^2 - w^2 + 2 j xi_i w_i w): below the modes each factor exceeds
    one (about 1/(1 - (f/f_i)^2)), which raises the loop gain near crossover.
    """
    f_hz = positive("f_hz", f_hz)
    w = 2 * np.pi * f_hz
    g = 1.0
    for fi, xi in check_modes(modes):
        wi = 2 * np.pi * fi
        g *= abs(wi * wi / (wi * wi - w * w + 2j * xi * wi * w))
    return float(g)


def excitation_to_pes(modes=DEFAULT_MODES, notches=(), *, Ka=paper.KA, Ts=paper.TS,
                      Td=paper.TD, estimator_gains=paper.ESTIMATOR_GAINS,
                      feedback_gains=paper.FEEDBACK_GAINS):
    """Closed loop from an excitation added to the actuator current to the PES.

    The excitation enters after the notches (Fig. 3): PES = -P/(1 + C N P) * ext.
    """
    P = plant(modes, Ka, Ts, Td=Td)
    CN = controller(estimator_gains, feedback_gains, Ka, Ts=Ts, Td=Td)
    for b, a in notch_list("notches", notches):
        CN = control.series(CN, filter_system(b, a, Ts))
    return -control.feedback(P, CN, sign=-1)


# --- margins: computed in core.margins, the one routine; re-exported under these names ---

def peak_gain_db(loop, f_lo_hz, f_hi_hz, *, n=2000):
    """(peak abs(L) in dB, frequency in Hz) of the loop gain over [f_lo_hz, f_hi_hz]."""
    f_lo_hz = below_nyquist("f_lo_hz", f_lo_hz, system("loop", loop))
    f_hi_hz = below_nyquist("f_hi_hz", f_hi_hz, loop.dt)
    if f_hi_hz <= f_lo_hz:
        raise ValueError(f"f_hi_hz must exceed f_lo_hz, got [{f_lo_hz:g}, {f_hi_hz:g}]")
    f = np.linspace(f_lo_hz, f_hi_hz, count("n", n, 2, high=10**6))
    g = 20 * np.log10(np.abs(response_hz(loop, f)))
    i = int(np.argmax(g))
    return float(g[i]), float(f[i])
