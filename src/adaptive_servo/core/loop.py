"""A track-following servo loop as data: plant, controller and the notches between them.

Every experiment past the papers' own drive takes a :class:`Loop`: paper 1's drive is
one (``adaptive_servo.hdd.paper_loop``), a reader's drive another.  Signal
convention (Kang & Kim, Fig. 1 and 3): the controller C reads the position error signal
PES = -position and commands the actuator current; the notches N sit between controller
and plant P; an excitation enters the actuator input after the notches.  The loop gain is
L = C N P, the sensitivity S = 1/(1 + L), and the excitation reaches the PES through
-P S.  Each system carries its own ``dt``; filters are ``(b, a)`` in powers of z^-1.
"""

import control
import numpy as np

from ..base.checks import notch_list, system
from .lti import filter_system, response_hz
from .margins import closed_loop_stable, margins

__all__ = ["Loop"]


def _siso_discrete(name, sys):
    if not isinstance(sys, (control.StateSpace, control.TransferFunction)):
        raise ValueError(f"{name} must be a python-control StateSpace or TransferFunction, "
                         f"got {type(sys).__name__}")
    if sys.ninputs != 1 or sys.noutputs != 1:
        raise ValueError(f"{name} must be SISO, got {sys.ninputs} inputs and {sys.noutputs} outputs")
    system(name, sys)           # discrete, numeric dt, finite matrices
    return control.ss(sys)


class Loop:
    """Plant (current -> position), controller (PES -> current) and notches between them.

    ``plant`` and ``controller`` are SISO discrete python-control systems with the same
    ``dt``; ``notches`` a sequence of ``(b, a)`` in powers of z^-1.
    """

    def __init__(self, plant, controller, notches=()):
        self.plant = _siso_discrete("plant", plant)
        self.controller = _siso_discrete("controller", controller)
        if not np.isclose(float(self.plant.dt), float(self.controller.dt), rtol=1e-12, atol=0):
            raise ValueError(f"plant and controller must share one dt, got {self.plant.dt!r} "
                             f"and {self.controller.dt!r}")
        self.notches = notch_list("notches", notches)

    @property
    def Ts(self):
        """Sampling period [s], read from the plant."""
        return float(self.plant.dt)

    def __repr__(self):
        return (f"Loop(plant: {self.plant.nstates} states, controller: {self.controller.nstates} "
                f"states, {len(self.notches)} notches, Ts={self.Ts:g} s)")

    def with_notches(self, *notches):
        """The same loop with ``notches`` added after the ones it has."""
        return Loop(self.plant, self.controller, self.notches + tuple(notches))

    def notch_filter(self):
        """N(z), the product of the notches (unity without notches), dt = Ts."""
        N = control.ss(control.tf([1.0], [1.0], self.Ts))
        for b, a in self.notches:
            N = control.series(N, filter_system(b, a, self.Ts))
        return N

    def open_loop(self):
        """L = C N P (``control.StateSpace``, dt = Ts)."""
        return control.series(self.controller, self.notch_filter(), self.plant)

    def sensitivity(self):
        """S = 1/(1 + L), from an output disturbance to the position error."""
        return control.feedback(1, self.open_loop(), sign=-1)

    def excitation_to_pes(self):
        """-P S: from an excitation added to the actuator current (after the notches) to
        the PES."""
        return -control.feedback(self.plant, control.series(self.controller, self.notch_filter()),
                                 sign=-1)

    def response(self, f_hz, of="open_loop"):
        """Complex frequency response at ``f_hz`` of the plant, the controller, the
        notches, the open loop, the sensitivity or the excitation-to-PES path."""
        systems = {"plant": lambda: self.plant, "controller": lambda: self.controller,
                   "notches": self.notch_filter, "open_loop": self.open_loop,
                   "sensitivity": self.sensitivity, "excitation_to_pes": self.excitation_to_pes}
        if of not in systems:
            raise ValueError(f"of must be one of {sorted(systems)}, got {of!r}")
        return response_hz(systems[of](), f_hz)

    def is_stable(self):
        """True when the closed loop has every pole strictly inside the unit circle."""
        return closed_loop_stable(self.open_loop())

    def margins(self, f_min_hz=10.0):
        """:class:`~adaptive_servo.core.margins.Margins` of L (:func:`margins`): the
        lowest gain crossover, the phase margin there, the gain margin over the phase
        crossovers above it (Nyquist included), every crossing, and stability."""
        return margins(self.open_loop(), f_min_hz)
