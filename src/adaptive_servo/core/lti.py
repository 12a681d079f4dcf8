"""Small helpers for discrete LTI systems shared by both papers' models."""

import warnings

import numpy as np
import control

from ..base.checks import finite_array, positive, system
from ..kernels.state_space import run_blocks

__all__ = [
    "sampling_period", "shared_dt", "response_hz", "filter_response", "filter_system",
    "zoh", "ss_arrays", "simulate"
]


def sampling_period(sys):
    """dt of a discrete system; a continuous one (dt 0 or None) or dt=True is an error."""
    return system("sys", sys, siso=False)


def shared_dt(**systems):
    """The one sampling period of several discrete systems, read from their ``dt``;
    ValueError naming the first system that is not discrete or runs at another rate."""
    Ts = None
    for name, sys in systems.items():
        dt = system(name, sys)                  # SISO: every caller is a SISO loop
        if Ts is None:
            Ts = dt
        elif not np.isclose(dt, Ts, rtol=1e-9, atol=0.0):
            first = next(iter(systems))
            raise ValueError(f"{name}.dt must equal {first}.dt = {Ts!r}, got {dt!r}")
    return Ts


def response_hz(sys, f_hz):
    """Complex response of a discrete SISO system at f_hz: C (zI - A)^-1 B + D, z = e^{j w Ts}.

    Frequencies in Hz, result a complex array (a complex number for scalar f_hz); not
    python-control's ``frequency_response``, which takes rad/s and returns a
    FrequencyResponseData object.
    """
    f = np.atleast_1d(finite_array("f_hz", f_hz, ndim=(0, 1)))
    Ts = system("sys", sys)
    sys = control.ss(sys)
    A, B, C, D = (np.asarray(m, complex) for m in (sys.A, sys.B, sys.C, sys.D))
    z = np.exp(2j * np.pi * f * Ts)
    n = A.shape[0]
    resp = np.full(f.shape, D[0, 0])
    # zI - A is stacked per frequency; in blocks of 512 a 35-state loop on 8000 points
    # needs 10 MB instead of 160 MB, and each solve is its own, so the numbers are the same
    for lo in range(0, f.size if n else 0, 512):
        zb = z[lo:lo + 512]
        X = np.linalg.solve(zb[:, None, None] * np.eye(n) - A,
                            np.broadcast_to(B, (zb.size, n, 1)))
        resp[lo:lo + 512] = (C @ X)[:, 0, 0] + D[0, 0]
    return resp if np.ndim(f_hz) else resp[0]


def filter_response(b, a, f_hz, *, Ts):
    """Complex response of the filter (b, a), in powers of z^-1, at f_hz in [0, Nyquist].

    ``b`` and ``a`` may carry leading batch axes (one filter per row, e.g. one notch per
    drive): the result has shape batch + shape(f_hz).  The one evaluation of (b, a)
    filters in the package (notches, band-pass filters, the FIR filter (13), fitted
    compensators).
    """
    Ts = positive("Ts", Ts)
    f = finite_array("f_hz", f_hz, ndim=(0, 1))
    if np.any(f < 0) or np.any(f > 0.5 / Ts):
        raise ValueError(f"f_hz must lie in [0, {0.5 / Ts:g}] Hz (Nyquist), got {f_hz!r}")
    b = finite_array("b", b)
    a = finite_array("a", a)
    if b.ndim == 0 or a.ndim == 0 or b.shape[:-1] != a.shape[:-1] or not (b.size and a.size):
        raise ValueError(f"b and a must be nonempty coefficient arrays with one batch shape, "
                         f"got {b.shape} and {a.shape}")
    if np.any(a[..., 0] == 0):
        raise ValueError("a[0] must be nonzero (coefficients in powers of z^-1)")
    zinv = np.exp(-2j * np.pi * f * Ts)
    powers = lambda n: zinv[..., None] ** np.arange(n)            # shape(f) + (n,)
    num = np.einsum("...k,fk->...f", b.astype(complex), np.atleast_2d(powers(b.shape[-1])))
    den = np.einsum("...k,fk->...f", a.astype(complex), np.atleast_2d(powers(a.shape[-1])))
    out = num / den
    return out[..., 0] if f.ndim == 0 else out


def filter_system(b, a, Ts):
    """The filter (b, a), in powers of z^-1, as a ``control.StateSpace`` with dt = Ts:
    the one (b, a) -> system conversion (notches, band-pass filters, fitted filters)."""
    b = finite_array("b", b, ndim=1)
    a = finite_array("a", a, ndim=1)
    if a.size == 0 or a[0] == 0:
        raise ValueError(f"a[0] must be nonzero (coefficients in powers of z^-1), got {a!r:.60}")
    n = max(len(b), len(a))
    # (b, a) are in powers of z^-1; padding both to one length turns them into
    # polynomials in z with the same ratio.
    b = np.pad(b, (0, n - len(b)))
    a = np.pad(a, (0, n - len(a)))
    return control.ss(control.tf(b, a, positive("Ts", Ts)))


def zoh(sys, Ts):
    """Zero-order-hold sampling of a continuous system (python-control's c2d)."""
    if not isinstance(sys, (control.StateSpace, control.TransferFunction)) or sys.dt:
        raise ValueError(f"sys must be a continuous control system, got {sys!r:.60}")
    return control.c2d(control.ss(sys), positive("Ts", Ts), "zoh")


def ss_arrays(sys):
    """(A, B, C, D) of a SISO state-space system as contiguous float arrays, B and C 1-D."""
    system("sys", sys)
    sys = control.ss(sys)
    A = np.ascontiguousarray(np.asarray(sys.A, float))
    B = np.ascontiguousarray(np.asarray(sys.B, float)[:, 0])
    C = np.ascontiguousarray(np.asarray(sys.C, float)[0, :])
    return A, B, C, float(np.asarray(sys.D, float)[0, 0])


def simulate(sys, u):
    """Output of a discrete SISO system driven by u from rest: x(k+1) = A x(k) + B u(k),
    y(k) = C x(k) + D u(k).

    The same as ``control.forced_response(sys, T, u).outputs`` on the sampling grid
    (tested to 1e-12), in one compiled loop: python-control steps its state in a Python
    loop, which made the 40,000-sample closed-loop runs of the book cost 0.1 s each.
    """
    system("sys", sys)
    u = finite_array("u", u, ndim=1)
    A, B, C, D = ss_arrays(sys)
    y = np.empty(u.size)
    run_blocks(A[None], B[None, :, None], C[None], np.array([[D]]), max(u.size, 1),
               np.ascontiguousarray(u[:, None]), y)
    if not np.isfinite(y).all():
        # finite input, finite matrices: only an unstable system overflows
        warnings.warn(f"lti.simulate: the output overflowed (largest pole magnitude "
                      f"{np.max(np.abs(np.linalg.eigvals(A))):.6g}; the system is unstable)",
                      RuntimeWarning, stacklevel=2)
    return y
