"""Small helpers for discrete LTI systems shared by both papers' models."""

import numpy as np
import control

from ._checks import finite_array, positive


def frequency_response(sys, f_hz):
    """Complex response of a discrete SISO system at f_hz: C (zI - A)^-1 B + D, z = e^{j w Ts}."""
    f = np.atleast_1d(finite_array("f_hz", f_hz, ndim=(0, 1)))
    Ts = sys.dt
    if not Ts or Ts is True:
        raise ValueError(f"sys must be discrete with a numeric dt, got dt={Ts!r}")
    sys = control.ss(sys)
    A, B, C, D = (np.asarray(m, complex) for m in (sys.A, sys.B, sys.C, sys.D))
    z = np.exp(2j * np.pi * f * Ts)
    n = A.shape[0]
    if n == 0:
        resp = np.full(f.shape, D[0, 0])
    else:
        X = np.linalg.solve(z[:, None, None] * np.eye(n) - A, np.broadcast_to(B, (len(f), n, 1)))
        resp = (C @ X)[:, 0, 0] + D[0, 0]
    return resp if np.ndim(f_hz) else resp[0]


def zoh(sys, Ts):
    """Zero-order-hold sampling of a continuous system (python-control's c2d)."""
    return control.c2d(control.ss(sys), positive("Ts", Ts), "zoh")


def ss_arrays(sys):
    """(A, B, C, D) of a SISO state-space system as contiguous float arrays, B and C 1-D."""
    sys = control.ss(sys)
    A = np.ascontiguousarray(np.asarray(sys.A, float))
    B = np.ascontiguousarray(np.asarray(sys.B, float)[:, 0])
    C = np.ascontiguousarray(np.asarray(sys.C, float)[0, :])
    return A, B, C, float(np.asarray(sys.D, float)[0, 0])
