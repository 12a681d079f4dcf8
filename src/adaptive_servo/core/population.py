"""Populations of drives as data: modal plants, one row per drive, and any controller.

A plant is P(s) = a2/s^2 + a1/s + sum_i r_i/(s - p_i): a rigid body, an optional
integrator term and complex modes (poles p_i with residues r_i, in conjugate pairs), one
row per drive.  Every modal model has this form: the IEEJ benchmark's signed modal sum
(:func:`from_modal_sum`) and paper 1's product (5) after partial fractions
(:func:`from_product`).  Sampling is exact (zero-order hold with an input delay Td,
eq. (2) generalised), per term, so frequency responses cost a few array operations per
drive; closed-loop stability comes from the eigenvalues of the interconnection with the
controller, built from the controller's own state-space matrices: nothing here knows the
state layout of any controller.
"""

from dataclasses import dataclass

import control
import numpy as np

from ..kernels.fleet import plant_rows
from ..base.checks import (MAX_SIZE, as_array, complex_array, count, finite_array, in_range, instance,
                           positive, system)
from .lti import ss_arrays

__all__ = ["ModalPlants", "from_modal_sum", "from_product", "response", "state_space",
           "check_controller", "series_with_filters", "closed_loop", "spectral_radius",
           "schur_stable", "closed_loop_radius"]


@dataclass(frozen=True)
class ModalPlants:
    """P(s) = rigid/s^2 + integrator/s + sum_i residues_i/(s - poles_i), per drive.

    ``rigid`` and ``integrator`` have shape (drives,), ``poles`` and ``residues``
    (drives, terms), complex; ``Ts`` the sampling period and ``Td`` the input delay
    (0 <= Td < Ts) of the zero-order hold.
    """

    rigid: np.ndarray
    integrator: np.ndarray
    poles: np.ndarray
    residues: np.ndarray
    Ts: float
    Td: float = 0.0

    def __post_init__(self):
        for name in ("rigid", "integrator"):
            finite_array(name, getattr(self, name))
        for name in ("poles", "residues"):
            complex_array(name, getattr(self, name))
        n = np.shape(self.rigid)[0] if np.ndim(self.rigid) == 1 else -1
        if n < 1 or np.shape(self.integrator) != (n,) or np.shape(self.poles) != np.shape(self.residues) \
                or np.ndim(self.poles) != 2 or np.shape(self.poles)[0] != n:
            raise ValueError("rigid and integrator must have shape (drives,), poles and residues "
                             f"(drives, terms); got {np.shape(self.rigid)}, {np.shape(self.integrator)}, "
                             f"{np.shape(self.poles)}, {np.shape(self.residues)}")
        if not np.all(np.real(self.poles) < 0):
            raise ValueError("poles must lie in the open left half plane (damped modes)")
        positive("Ts", self.Ts)
        in_range("Td", self.Td, 0.0, high=self.Ts, high_open=True)

    def __len__(self):
        return np.shape(self.rigid)[0]

    def subset(self, n):
        """The first ``n`` drives."""
        return self.rows(0, count("n", n, 1, high=len(self)))

    def rows(self, start, stop):
        """Drives ``start`` to ``stop - 1`` (a chunk of the population)."""
        start = count("start", start, 0, high=len(self) - 1)
        sl = slice(start, count("stop", stop, start + 1, high=MAX_SIZE))   # may pass the end
        return ModalPlants(self.rigid[sl], self.integrator[sl], self.poles[sl],
                           self.residues[sl], self.Ts, self.Td)

    @property
    def mode_hz(self):
        """Undamped frequency of every mode [Hz], (drives, modes): the poles in the upper
        half plane, in the order the constructors store them."""
        upper = self.poles[:, np.imag(self.poles[0]) > 0]
        return np.abs(upper) / (2 * np.pi)


def _mode_poles(f_hz, damping):
    w = 2 * np.pi * f_hz
    return w * (-damping + 1j * np.sqrt(1 - damping**2))


def from_modal_sum(f_hz, damping, gain, *, rigid_gain, Ts, Td=0.0):
    """Plants Kp [rigid/s^2 + sum_i kappa_i/(s^2 + 2 zeta_i w_i s + w_i^2)], per drive.

    ``f_hz``, ``damping``, ``gain`` (signed modal gains kappa_i, already multiplied by
    the gain constant) have shape (drives, modes); ``rigid_gain`` is the rigid body's
    gain, a scalar or (drives,).  The IEEJ benchmark's VCM is of this form.
    """
    f = finite_array("f_hz", f_hz, ndim=2)
    z = finite_array("damping", damping, ndim=2)
    k = finite_array("gain", gain, ndim=2)
    if z.shape != f.shape or k.shape != f.shape:
        raise ValueError(f"damping and gain must have the shape of f_hz {f.shape}, got {z.shape} "
                         f"and {k.shape}")
    if np.any(f <= 0) or np.any((z <= 0) | (z >= 1)):
        raise ValueError("f_hz must be > 0 and damping in (0, 1) for every mode")
    p = _mode_poles(f, z)
    r = k / (p - np.conj(p))                  # residue of kappa/(s^2 + ...) at p
    rigid = np.broadcast_to(finite_array("rigid_gain", rigid_gain, ndim=(0, 1)), (f.shape[0],))
    return ModalPlants(np.array(rigid, float), np.zeros(f.shape[0]),
                       np.hstack([p, np.conj(p)]), np.hstack([r, np.conj(r)]), Ts, Td)


def from_product(f_hz, damping, Ka, *, Ts, Td=0.0):
    """Paper 1's model (5), Ka/s^2 prod_i w_i^2/(s^2 + 2 zeta_i w_i s + w_i^2), per drive,
    in partial fractions (``f_hz`` and ``damping`` of shape (drives, modes))."""
    f = finite_array("f_hz", f_hz, ndim=2)
    z = finite_array("damping", damping, ndim=2)
    if z.shape != f.shape or np.any(f <= 0) or np.any((z <= 0) | (z >= 1)):
        raise ValueError(f"damping must have the shape of f_hz {f.shape}, f_hz > 0 and damping "
                         "in (0, 1)")
    Ka = positive("Ka", Ka)
    w = 2 * np.pi * f
    p = np.hstack([_mode_poles(f, z), np.conj(_mode_poles(f, z))])
    _require_separated(p)
    wall = np.hstack([w, w])
    zall = np.hstack([z, z])
    gain = Ka * np.prod(w**2, axis=1)
    # residue at p_j: gain / (p_j^2 * prod over the other quadratic factors and its own
    # conjugate root)
    res = np.empty_like(p)
    for j in range(p.shape[1]):
        pj = p[:, j]
        den = pj**2 * (pj - np.conj(pj))
        for i in range(w.shape[1]):
            if i != j % w.shape[1]:
                den = den * (pj**2 + 2 * z[:, i] * w[:, i] * pj + w[:, i] ** 2)
        res[:, j] = gain / den
    # 1/s term: d/ds [s^2 P(s)] at 0 = -Ka sum_i 2 zeta_i / w_i
    integrator = -Ka * np.sum(2 * zall[:, : w.shape[1]] / wall[:, : w.shape[1]], axis=1)
    return ModalPlants(np.full(f.shape[0], Ka), integrator, p, res, Ts, Td)


def _require_separated(p, min_separation=1e-3):
    """Partial fractions divide by the poles' separations: their rounding error grows
    like 1e-16 / separation^2 (measured against the physical state space of
    ``fleet.plant_response``: 4e-11 at a relative separation of 1e-3, 0.3 at 1e-6, and
    a division by zero for equal modes).  Reject below 1e-3 rather than return that."""
    d = np.abs(p[:, :, None] - p[:, None, :])
    scale = np.maximum(np.abs(p[:, :, None]), np.abs(p[:, None, :]))
    off = ~np.eye(p.shape[1], dtype=bool)
    rel = np.where(off, d / scale, np.inf)
    if np.any(rel < min_separation):
        drive = int(np.argmin(rel.min(axis=(1, 2))))
        raise ValueError(
            f"f_hz and damping give poles closer than {min_separation:g} (relative) in drive "
            f"{drive} (equal or nearly equal modes, or damping near 1), where partial fractions "
            "lose their accuracy: use fleet.plant_response (physical state space)")


def _hold_terms(plants):
    """Per-term ZOH-with-delay input vectors (g0, g1) and discrete poles."""
    Ts, Td = plants.Ts, plants.Td
    p = plants.poles
    e_rest = np.exp(p * (Ts - Td))
    g0 = plants.residues * (e_rest - 1) / p
    g1 = plants.residues * e_rest * (np.exp(p * Td) - 1) / p
    return np.exp(p * Ts), g0, g1


def response(plants, f_hz):
    """P(e^{j w Ts}) of every drive, shape (drives, len(f_hz)), exact for the ZOH with delay."""
    f = finite_array("f_hz", f_hz, ndim=1)
    Ts, Td = instance("plants", plants, ModalPlants).Ts, plants.Td
    zinv = np.exp(-2j * np.pi * f * Ts)[None, :]
    lam, g0, g1 = _hold_terms(plants)
    b0 = np.array([(Ts - Td) ** 2 / 2, Ts - Td])
    b1 = np.array([(2 * Ts - Td) * Td / 2, Td])
    num = (b0[0] * zinv + b1[0] * zinv**2) * (1 - zinv) + Ts * zinv * (b0[1] * zinv + b1[1] * zinv**2)
    # rigid/s^2 and integrator/s: numerators and denominators per frequency, the
    # terms of each drive and its modal sum compiled (no (drives, frequencies) or
    # (drives, terms, frequencies) temporary; rounded as rigid[:, None] * num / den)
    num1 = (Ts - Td) * zinv + Td * zinv**2
    out = np.empty((len(plants), f.size), complex)
    c = np.ascontiguousarray
    plant_rows(c(plants.rigid, float), c(plants.integrator, float), c(num[0]),
               c(((1 - zinv) ** 2)[0]), c(num1[0]), c((1 - zinv)[0]), c(lam), c(g0), c(g1),
               c(zinv[0]), out)
    return out


def state_space(plants):
    """Batched discrete state space (A, B, C) of the plants; y = C x, no direct term.

    States: the modal terms, a unit double integrator (position and velocity, read with
    the gains of rigid/s^2 and integrator/s, which share its poles at s = 0), and the
    previous input (the delay).  When the modes come as conjugate halves (poles[:, m:]
    = conj(poles[:, :m]), as the constructors store them) each pair is one real 2x2
    rotation block (the real and imaginary parts of the first term; the pair's output
    is twice the real part), so the arrays are real and eigenvalues cost a real
    eigensolver; otherwise the modal coordinates are complex.
    """
    n, m = instance("plants", plants, ModalPlants).poles.shape
    Ts, Td = plants.Ts, plants.Td
    lam, g0, g1 = _hold_terms(plants)
    h = m // 2
    paired = m % 2 == 0 and np.allclose(plants.poles[:, h:], np.conj(plants.poles[:, :h])) \
        and np.allclose(plants.residues[:, h:], np.conj(plants.residues[:, :h]))
    k = m + 3
    dtype = float if paired else complex
    A = np.zeros((n, k, k), dtype)
    B = np.zeros((n, k), dtype)
    C = np.zeros((n, k), dtype)
    if paired:
        re, im = np.arange(0, m, 2), np.arange(1, m, 2)
        lr, li = lam[:, :h].real, lam[:, :h].imag
        A[:, re, re], A[:, re, im], A[:, im, re], A[:, im, im] = lr, -li, li, lr
        A[:, re, k - 1], A[:, im, k - 1] = g1[:, :h].real, g1[:, :h].imag
        B[:, re], B[:, im] = g0[:, :h].real, g0[:, :h].imag
        C[:, re] = 2.0
    else:
        idx = np.arange(m)
        A[:, idx, idx] = lam
        A[:, :m, k - 1] = g1
        B[:, :m] = g0
        C[:, :m] = 1.0
    A[:, m, m], A[:, m, m + 1], A[:, m + 1, m + 1] = 1.0, Ts, 1.0
    A[:, m, k - 1] = (2 * Ts - Td) * Td / 2
    A[:, m + 1, k - 1] = Td
    B[:, m], B[:, m + 1] = (Ts - Td) ** 2 / 2, Ts - Td
    C[:, m], C[:, m + 1] = plants.rigid, plants.integrator
    B[:, k - 1] = 1.0
    return A, B, C


def check_controller(controller, Ts):
    """A control system must be discrete at the plants' sampling period."""
    Ts = positive("Ts", Ts)
    if isinstance(controller, (control.StateSpace, control.TransferFunction)):
        dt = system("controller", controller)
        if not np.isclose(dt, Ts, rtol=1e-9, atol=0.0):
            raise ValueError(f"controller.dt must equal the plants' Ts = {Ts!r}, got {dt!r}")
    elif not (isinstance(controller, tuple) and len(controller) == 4):
        raise TypeError("controller must be a discrete SISO control system or batched "
                        f"(A, B, C, D) arrays, got {type(controller).__name__}")


def _controller_arrays(controller, n):
    """(A, B, C, D) of a SISO discrete controller, batched to n drives (or passed through
    if already batched: A (n, q, q), B (n, q), C (n, q), D (n,))."""
    if isinstance(controller, (control.StateSpace, control.TransferFunction)):
        system("controller", controller)
        A, B, C, D = ss_arrays(controller)
        return (np.broadcast_to(A, (n,) + A.shape), np.broadcast_to(B, (n,) + B.shape),
                np.broadcast_to(C, (n,) + C.shape), np.full(n, D))
    try:
        A, B, C, D = (finite_array("controller", x) for x in controller)
    except (TypeError, ValueError):
        A = B = C = D = np.empty(0)                 # reported as a bad shape below
    if A.ndim != 3 or A.shape[0] != n or B.shape != A.shape[:2] or C.shape != A.shape[:2] \
            or np.shape(D) != (n,):
        raise ValueError(f"controller must be a SISO control system or batched (A, B, C, D) for "
                         f"{n} drives, got shapes {A.shape}, {B.shape}, {C.shape}, {np.shape(D)}")
    return A, B, C, D


def series_with_filters(controller, b, a, *, n):
    """The controller followed by one filter (b, a) per drive (shape (drives, order + 1)),
    as batched (A, B, C, D): the controller and notches of a whole fleet."""
    n = count("n", n, 1, high=MAX_SIZE)
    b, a = finite_array("b", b, ndim=(1, 2)), finite_array("a", a, ndim=(1, 2))
    Ak, Bk, Ck, Dk = _controller_arrays(controller, n)
    b = np.broadcast_to(finite_array("b", b), (n, np.shape(b)[-1])).astype(float)
    a = np.broadcast_to(finite_array("a", a), (n, np.shape(a)[-1])).astype(float)
    order = max(b.shape[1], a.shape[1]) - 1
    b = np.pad(b, ((0, 0), (0, order + 1 - b.shape[1]))) / a[:, :1]
    a = np.pad(a, ((0, 0), (0, order + 1 - a.shape[1]))) / a[:, :1]
    # controllable canonical form of each filter
    An = np.zeros((n, order, order))
    An[:, np.arange(1, order), np.arange(order - 1)] = 1.0
    Bn = np.zeros((n, order))
    if order:                            # an order-0 filter is a gain: no state
        An[:, 0, :] = -a[:, 1:]
        Bn[:, 0] = 1.0
    Cn = b[:, 1:] - b[:, :1] * a[:, 1:]
    Dn = b[:, 0]
    q = Ak.shape[1]
    A = np.zeros((n, q + order, q + order), np.result_type(Ak, float))
    A[:, :q, :q] = Ak
    A[:, q:, :q] = Bn[:, :, None] * Ck[:, None, :]
    A[:, q:, q:] = An
    B = np.concatenate([Bk, Bn * Dk[:, None]], axis=1)
    C = np.concatenate([Dn[:, None] * Ck, Cn], axis=1)
    return A, B, C, Dn * Dk


def closed_loop(plant_arrays, controller):
    """Batched closed-loop matrices of plants (A, B, C) with ``controller``.

    ``plant_arrays``: A (n, k, k), B (n, k), C (n, k), no direct term (a sampled plant
    with its computation delay has none), e.g. from :func:`state_space`; ``controller``
    reads the PES and commands the plant input (a SISO discrete system or batched
    (A, B, C, D) from :func:`series_with_filters`).  The excitation e is added to the
    plant input after the controller and its filters; the output noise d to the measured
    position, so PES = -(y + d).  Returns (M, Be, Bd, Cpes, Dpes) with
    z(k+1) = M z(k) + Be e(k) + Bd d(k), PES(k) = Cpes z(k) + Dpes d(k); the state is the
    plant's followed by the controller's.  Only the matrices are used: nothing here knows
    how either state vector is laid out.
    """
    if isinstance(plant_arrays, (str, bytes)) or not hasattr(plant_arrays, "__len__") \
            or len(plant_arrays) != 3:
        raise TypeError(f"plant_arrays must be (A, B, C) arrays, got {plant_arrays!r:.60}")
    Ap, Bp, Cp = (np.asarray(x) for x in plant_arrays)
    if Ap.ndim != 3 or Ap.shape[1] != Ap.shape[2] or Bp.shape != Ap.shape[:2] \
            or Cp.shape != Ap.shape[:2]:
        raise ValueError("plant_arrays must be A (n, k, k), B (n, k), C (n, k), got shapes "
                         f"{Ap.shape}, {Bp.shape}, {Cp.shape}")
    n, k = Bp.shape
    Ak, Bk, Ck, Dk = _controller_arrays(controller, n)
    q = Ak.shape[1]
    dtype = np.result_type(Ap, Ak, float)
    M = np.zeros((n, k + q, k + q), dtype)
    M[:, :k, :k] = Ap - Dk[:, None, None] * Bp[:, :, None] * Cp[:, None, :]
    M[:, :k, k:] = Bp[:, :, None] * Ck[:, None, :]
    M[:, k:, :k] = -Bk[:, :, None] * Cp[:, None, :]
    M[:, k:, k:] = Ak
    Be = np.concatenate([Bp, np.zeros((n, q), dtype)], axis=1)
    Bd = np.concatenate([-Dk[:, None] * Bp, -Bk], axis=1)
    Cpes = np.concatenate([-Cp, np.zeros((n, q), dtype)], axis=1)
    return M, Be, Bd, Cpes, np.full(n, -1.0)


def _square_batch(M):
    """``M`` as a finite numeric batch of square matrices (n, m, m), or a named error."""
    M = as_array("M", M)
    if M.dtype.kind not in "biufc":
        raise TypeError(f"M must be a numeric batch of square matrices, got dtype {M.dtype}")
    if M.ndim != 3 or M.shape[1] != M.shape[2] or not np.isfinite(M).all():
        raise ValueError(f"M must be a finite batch of square matrices (n, m, m), got shape "
                         f"{M.shape}")
    return M


def spectral_radius(M):
    """Largest eigenvalue modulus of each matrix of a batch (n, m, m)."""
    return np.max(np.abs(np.linalg.eigvals(_square_batch(M))), axis=1)


def schur_stable(M):
    """Spectral radius < 1 of each matrix of a batch (n, m, m), from LAPACK's eigenvalues
    (:func:`spectral_radius`): the discrete closed loops' stability verdicts.

    A compiled QR radius once gave the same verdicts faster; on the job that used it
    most (``rare.failures``, the brute-force count) it bought 1.7-2.0x, measured by
    ``benchmarks/fast_paths.py`` before its removal, under the 2x a fast path must buy.
    """
    return spectral_radius(M) < 1


def closed_loop_radius(plants, controller):
    """Spectral radius of each drive's closed loop with ``controller`` (< 1: stable).

    ``controller`` reads the PES = -y and commands the plant input: a SISO discrete
    control system (one for all drives) or batched (A, B, C, D) from
    :func:`series_with_filters`.  The interconnection is built from the matrices alone
    (:func:`closed_loop`): A_cl = [[Ap - Bp Dk Cp, Bp Ck], [-Bk Cp, Ak]].
    """
    check_controller(controller, instance("plants", plants, ModalPlants).Ts)
    return spectral_radius(closed_loop(state_space(plants), controller)[0])
