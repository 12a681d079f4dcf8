"""adaptive_servo: models and adaptive algorithms behind the adaptive-servo book.

``Loop`` (a servo loop as data: plant, controller, notches) is importable from here; the
modules are ``paper`` (printed constants), ``hdd`` (paper 1's drive), ``notch``,
``estimator``, ``theorem``, ``experiment``, ``fleet``, ``fxlms`` (paper 2), ``lti``,
``report`` and ``plotting``.
"""

from .loop import Loop, Margins

__version__ = "0.1.0"
__all__ = ["Loop", "Margins"]
