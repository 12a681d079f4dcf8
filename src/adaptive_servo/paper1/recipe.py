"""Several modes, one recipe: estimate each mode over its own tone set, place its notch,
and estimate the next mode with the notches already in the loop.

From a :class:`~adaptive_servo.core.loop.Loop` the experiment is run mode by mode
(:func:`adaptive_servo.paper1.experiment.estimate`), each on the loop with the notches
designed so far; from logged records, one per tone set
(:func:`~adaptive_servo.paper1.measured.estimate_from_pes`), each record is corrected with
the notches that were in the loop when it was logged.  The corrected estimate undoes the loop's C N, so it does not depend on
which notches were in while logging; the order matters for the paper's LMS estimate and
for a loop that is stable only once the first notch is in.  Put the mode that peaks
highest in the loop gain first.
"""

from dataclasses import dataclass

import numpy as np

from ..base import paper
from ..base.checks import count, finite_array, in_range, notch_list, positive
from ..core.loop import Loop
from ..core.margins import Margins
from . import experiment, notch
from .measured import band_filter, controller_response, estimate_from_pes

__all__ = ["NotchDesign", "design_notches"]


@dataclass(frozen=True)
class NotchDesign:
    """Result of :func:`design_notches`: the designed ``notches`` ((b, a), one per tone
    set), the :class:`~adaptive_servo.paper1.measured.Estimate` of each mode, the tone
    sets, the peak of abs(L) [dB] over each tone set before and after the notches
    (from the loop's response, or from the plant recovered from the records), and the
    loop's :class:`~adaptive_servo.core.margins.Margins` before and after (a Loop only;
    None from records, which hold the plant only at the tones)."""

    notches: tuple
    estimates: tuple
    tone_sets: tuple
    peak_before_db: tuple
    peak_after_db: tuple
    before: Margins = None
    after: Margins = None

    @property
    def frequencies_hz(self):
        """The notch centres: the corrected estimate of each mode [Hz]."""
        return tuple(e.corrected_hz for e in self.estimates)


def _tone_sets(tone_sets):
    if isinstance(tone_sets, np.ndarray) or not hasattr(tone_sets, "__len__") or not len(tone_sets):
        raise ValueError(f"tone_sets must be a non-empty sequence of tone arrays (one per "
                         f"mode), got {tone_sets!r:.60}")
    return tuple(finite_array(f"tone_sets[{i}]", t, ndim=1) for i, t in enumerate(tone_sets))


def _peak_db(L):
    return float(20 * np.log10(np.max(np.abs(L))))


def design_notches(source, tone_sets, *, controller=None, notches=(), Ts=None, amplitude=1.0,
                   settle=None, depth_db=paper.NOTCH_DEPTH_DB, xi=paper.NOTCH_XI, n=20000,
                   noise=None, seed=0):
    """Notch several modes, one tone set each, in the order given.

    ``source`` is a :class:`~adaptive_servo.core.loop.Loop` (the experiment is simulated
    on it with ``n``, ``amplitude``, ``noise``, ``seed``) or a sequence of logged PES
    records, one per tone set (arrays or :class:`~adaptive_servo.paper1.measured.Record`),
    with the drive's ``controller``, the ``notches`` in its loop while logging, ``Ts``
    and the tones' ``amplitude``.  Each mode's notch is (9) at its corrected estimate,
    ``depth_db`` and ``xi`` (default the paper's).  The band-pass filter (12) of each
    set is centred on its band.  Returns a :class:`NotchDesign`.
    """
    sets = _tone_sets(tone_sets)
    depth_db = in_range("depth_db", depth_db, -80.0, high=0.0, high_open=True)
    xi = positive("xi", xi)
    if isinstance(source, Loop):
        extra = {"controller": controller, "Ts": Ts, "notches": notches if len(notches) else None}
        name = next((k for k, v in extra.items() if v is not None), None)
        if name is not None:
            raise ValueError(f"{name} must be left out with a Loop, which carries its own "
                             f"controller, notches and dt; got {name}={extra[name]!r:.60}")
        return _from_loop(source, sets, depth_db, xi, dict(
            n=count("n", n, 1000), amplitude=amplitude, noise=noise, seed=seed, settle=settle))
    if isinstance(source, np.ndarray) and source.ndim == 1 or not hasattr(source, "__len__"):
        raise ValueError(f"source must be a Loop or a sequence of records (one per tone set), "
                         f"got {type(source).__name__}")
    if controller is None:
        raise ValueError("controller must be given with records (the drive's own, a discrete "
                         "python-control system)")
    if len(source) != len(sets):
        raise ValueError(f"source must hold one record per tone set ({len(sets)}), got "
                         f"{len(source)}")
    logged = notch_list("notches", notches)
    Ts = controller.dt if Ts is None else positive("Ts", Ts)
    estimates = tuple(estimate_from_pes(rec, tones, Ts=Ts, controller=controller,
                                        notches=logged, amplitude=amplitude, settle=settle)
                      for rec, tones in zip(source, sets))
    designed = tuple(notch.design(e.corrected_hz, Ts, depth_db, xi) for e in estimates)
    before = tuple(_peak_db(controller_response(controller, logged, t) * e.plant)
                   for t, e in zip(sets, estimates))
    after = tuple(_peak_db(controller_response(controller, logged + designed, t) * e.plant)
                  for t, e in zip(sets, estimates))
    return NotchDesign(designed, estimates, sets, before, after)


def _from_loop(loop, sets, depth_db, xi, run):
    current, estimates = loop, []
    for tones in sets:
        est = experiment.estimate(current, tones, band_filter(tones, loop.Ts), **run)
        estimates.append(est)
        current = current.with_notches(notch.design(est.corrected_hz, loop.Ts, depth_db, xi))
    designed = current.notches[len(loop.notches):]
    return NotchDesign(
        designed, tuple(estimates), sets,
        tuple(_peak_db(loop.response(t)) for t in sets),
        tuple(_peak_db(current.response(t)) for t in sets),
        loop.margins(), current.margins())
