"""Paper 1's drive for many drives at once: model (5) with two modes per drive, sampled
with the delay of (2), in the model's physical coordinates, batched over the drives.

:func:`closed_loop_system` is what a simulation whose modes drift needs (its state
keeps its physical meaning when a drive's modes switch:
:func:`adaptive_servo.paper1.experiment.simulate_drift`); :func:`plant_response` evaluates the
same sampled plants on a grid.  ``hdd.plant`` is the one-drive form (tested equal).
"""

import numpy as np

from ..base import paper
from ..base.checks import count, finite_array, in_range, notch_list, positive
from ..core import population
from . import hdd
from .actuator import sampled

__all__ = ["plant_response", "sampled_plant", "closed_loop_system", "with_notches",
           "check_sampling", "check_mode_arrays"]


def check_sampling(Ka, Ts, Td):
    """Validated (Ka, Ts, Td): gain and sampling period > 0, delay in [0, Ts)."""
    Ka, Ts = positive("Ka", Ka), positive("Ts", Ts)
    return Ka, Ts, in_range("Td", Td, 0.0, high=Ts, high_open=True)


def check_mode_arrays(f1_hz, f2_hz, xi1, xi2, *, Ts):
    """Validated (f1, f2) arrays of one length, below Nyquist, with positive dampings."""
    Ts = positive("Ts", Ts)
    f1 = finite_array("f1_hz", f1_hz, ndim=1)
    f2 = finite_array("f2_hz", f2_hz, ndim=1)
    for name, arr in (("f2_hz", f2), ("xi1", finite_array("xi1", xi1)),
                      ("xi2", finite_array("xi2", xi2))):
        if np.shape(arr) not in (f1.shape, () if name != "f2_hz" else f1.shape):
            raise ValueError(f"{name} must have the shape of f1_hz {f1.shape}"
                             f"{' (or be one number)' if name != 'f2_hz' else ''}, got "
                             f"{np.shape(arr)}")
    nyq = 0.5 / Ts
    for name, arr in (("f1_hz", f1), ("f2_hz", f2)):
        if np.any(arr <= 0) or np.any(arr >= nyq):
            raise ValueError(f"{name} must lie in (0, {nyq:g}) Hz")
    for name, arr in (("xi1", xi1), ("xi2", xi2)):
        if np.any(finite_array(name, arr) <= 0):
            raise ValueError(f"{name} must be > 0 (mode damping), got {arr!r:.60}")
    return f1, f2


def plant_response(f1_hz, f2_hz, xi1, xi2, *, f_hz, Ka=paper.KA, Ts=paper.TS, Td=paper.TD):
    """P(e^{j w Ts}) of model (5) for many drives: arrays (drives,) -> (drives, len(f_hz)).

    Evaluated from the sampled state space in physical coordinates (ZOH with the delay
    Td, eq. (2)), C (zI - A)^-1 B, so equal or close modes and dampings >= 1 need no
    special care (a partial-fraction form divides by the modes' separation).  It equals
    ``hdd.plant`` (tested); :func:`adaptive_servo.core.population.response` is the faster
    modal route for well-separated underdamped modes.
    """
    Ka, Ts, Td = check_sampling(Ka, Ts, Td)
    f1_hz, f2_hz = check_mode_arrays(f1_hz, f2_hz, xi1, xi2=xi2, Ts=Ts)
    f = finite_array("f_hz", f_hz, ndim=1)
    A, B, C = sampled_plant(f1_hz, f2_hz, xi1, xi2=xi2, Ka=Ka, Ts=Ts, Td=Td)
    z = np.exp(2j * np.pi * f * Ts)
    eye = np.eye(A.shape[1])
    out = np.empty((len(f1_hz), f.size), complex)
    for k, zk in enumerate(z):               # one batched solve per frequency
        x = np.linalg.solve(zk * eye - A, B[:, :, None])[:, :, 0]
        out[:, k] = np.einsum("ni,ni->n", C, x)
    return out


def sampled_plant(f1_hz, f2_hz, xi1, xi2, *, Ka, Ts, Td):
    """Batched (A, B, C) of plant (5) with two modes per drive, sampled with ZOH and
    delay Td, eq. (2) (:func:`adaptive_servo.paper1.actuator.sampled`): the physical
    states (p2, p2', p1, p1', x, v), then the previous input (the delay state)."""
    Ka, Ts, Td = check_sampling(Ka, Ts, Td)
    f1_hz, f2_hz = check_mode_arrays(f1_hz, f2_hz, xi1, xi2=xi2, Ts=Ts)
    xi1, xi2 = (np.broadcast_to(np.asarray(x, float), f1_hz.shape) for x in (xi1, xi2))
    return sampled(np.column_stack([f1_hz, f2_hz]), np.column_stack([xi1, xi2]), Ka, Ts=Ts, Td=Td)


def closed_loop_system(f1_hz, f2_hz, xi1, xi2, *, notches=(), Ka=paper.KA, Ts=paper.TS, Td=paper.TD,
                       estimator_model="derived", controller=None):
    """Closed-loop state-space matrices of each drive of model (5), batched, in the
    model's physical coordinates (so a simulation may switch a drive's modes and keep
    its state: :func:`adaptive_servo.paper1.experiment.simulate_drift`).

    ``controller`` defaults to paper 1's (3)/(4) with the form of eq. (2) that
    ``estimator_model`` names ("derived" or "printed", :func:`adaptive_servo.paper1.hdd.controller`);
    any SISO discrete controller at ``Ts`` may be given instead.  ``notches``: (b, a)
    pairs, each of shape (3,) or (drives, 3), between controller and plant.

    State: plant (6: p2, p2', p1, p1', x, v), previous plant input (1, when Td > 0), then the
    controller's and the notches' states.  Returns (M, Be, Bd, Cp, Dp) of
    :func:`adaptive_servo.core.population.closed_loop`.
    """
    Ka, Ts, Td = check_sampling(Ka, Ts, Td)
    f1_hz, f2_hz = check_mode_arrays(f1_hz, f2_hz, xi1, xi2=xi2, Ts=Ts)
    if controller is None:
        controller = hdd.controller(Ts=Ts, Td=Td, Ka=Ka, estimator_model=estimator_model)
    population.check_controller(controller, Ts)
    return population.closed_loop(sampled_plant(f1_hz, f2_hz, xi1, xi2=xi2, Ka=Ka, Ts=Ts, Td=Td),
                                  with_notches(controller, notches, len(f1_hz)))


def with_notches(controller, notches, n):
    """``controller`` followed by each notch (b, a) of ``notches`` (each of shape (k,) or
    (n, k)), as batched (A, B, C, D) for n drives
    (:func:`adaptive_servo.core.population.series_with_filters`).  The controller carries
    its own ``dt``; callers that pair it with plants check it against theirs
    (``population.check_controller``)."""
    n = count("n", n, 1, high=10**7)
    for b, a in notch_list("notches", notches, batched=True):
        controller = population.series_with_filters(controller, b, a, n=n)
    return controller
