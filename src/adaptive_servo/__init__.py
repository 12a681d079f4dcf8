"""adaptive_servo: models and adaptive algorithms behind the adaptive-servo book.

The package is built in layers, one folder each, bottom to top; a module imports only
from its own layer or below (``tests/test_layers.py`` checks it):

==========  ================================================================
``base``     argument checks, paper-printed constants (``paper``), read-only caches
``kernels``  the compiled loops, each tested against its plain numpy/LAPACK form
``core``     discrete SISO responses and filters (``lti``), margins and stability
             (``margins``), ``Loop``, batched modal plants (``population``)
``paper1``   Kang & Kim: ``actuator`` (model (5), eq. (2)), ``hdd``, ``batched`` (the drive
             for many drives), ``notch``, ``estimator``, ``theorem``,
             ``experiment``, ``measured`` (logged records in), ``recipe`` (several
             modes), ``correction``, ``bias``, ``tracking``, ``fixed_point`` (the chain in
             Q15/Q31/float32)
``fxlms``    M. S. Kang: paper 2's models, conditions, simulation, Floquet analysis
``drives``   published drives as ``Loop`` s (``ieej``)
``studies``  fleets, rare-event rates, distributed evaluation (``fleet``, ``rare``,
             ``scale``)
``bookkit``  the book's helpers: ``report``, ``plotting``, ``diagrams``,
             ``explorer``, ``explorer_figures``
==========  ================================================================

Chapters and readers use the short names: ``from adaptive_servo import hdd`` and
``import adaptive_servo.hdd`` both give :mod:`adaptive_servo.paper1.hdd` (the table
:data:`MODULES` below registers each module under its short name too).
"""

import sys

from .base import paper
from .core import lti, margins, population
from .core.loop import Loop
from .core.margins import Margins
from .paper1 import (actuator, batched, bias, correction, estimator, experiment, fixed_point,
                     hdd, measured, notch, recipe, theorem, tracking)
from . import fxlms
from .drives import ieej
from .studies import fleet, rare, scale
from .bookkit import diagrams, explorer, explorer_figures, plotting, report

__version__ = "0.1.0"

MODULES = (paper, lti, margins, population, actuator, batched, bias, correction, estimator, experiment,
           fixed_point, hdd, measured, notch, recipe, theorem, tracking, ieej, fleet, rare, scale,
           diagrams, explorer,
           explorer_figures, plotting, report)
"""The modules reachable by their short name, ``adaptive_servo.<name>``."""

for _module in MODULES:
    sys.modules[f"{__name__}.{_module.__name__.rpartition('.')[2]}"] = _module

__all__ = ["Loop", "Margins", "MODULES", "fxlms",
           *(m.__name__.rpartition(".")[2] for m in MODULES)]
