"""adaptive_servo: models and adaptive algorithms behind the adaptive-servo book.

Modules: ``paper`` (printed constants), ``hdd`` (disk-drive servo loop, paper 1).
"""

__version__ = "0.1.0"
