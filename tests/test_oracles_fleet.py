"""Oracles for the batched population and fleet (core.population, studies.fleet;
issue 24): ten random drives, each rebuilt here one at a time with python-control.

Per drive: paper 1's model (5) Ka/s^2 prod w_i^2/(s^2 + 2 xi_i w_i s + w_i^2) as a
series of python-control state-space blocks, sampled with the zero-order hold and the
computation delay Td (eq. (2): x(k+1) = Phi x(k) + Gamma0 u(k) + Gamma1 u(k-1), the
integrals from scipy's expm of the augmented matrix), then L = C N P with
control.series and the closed loop with control.feedback; its poles' largest modulus,
its frequency responses (python-control's own evaluation at z = e^{j w Ts}) and its
crossings on the fleet's grid are the oracle for population.response,
population.closed_loop(_radius) and fleet.evaluate.

Tolerances.  Responses: both sides sample the same continuous model; the rounding of
two routes is amplified by the double integrator at low frequency (1/(w Ts)^2, 1e3 at
50 Hz) and near the modes by their peaks (1/(2 xi) <= 100), a priori 1e-9 relative
(measured 5e-14).  Radii: eigenvalues of 13-15-state closed loops, 1e-9 absolute
(LAPACK's backward error eps times norms of 1e2 amplified by the eigenvalues'
condition; measured 1e-14).  A 1 % error in the delay term Gamma1 moves the responses by
7e-3.
Margins read on a grid: the fleet interpolates between two grid points, so its
crossover lies in the oracle's bracket on the same grid and its phase and gain
margins between the bracket ends' values.
"""

import control
import numpy as np
import pytest
from scipy.linalg import expm

from adaptive_servo import fleet, hdd, notch, paper, population, rare

TS, TD, KA = paper.TS, paper.TD, paper.KA
N = 10


def _integral(A, B, h):
    """(e^{A h}, int_0^h e^{A s} ds B) from one expm of [[A, B], [0, 0]] h."""
    n, m = A.shape[0], B.shape[1]
    E = expm(np.block([[A, B], [np.zeros((m, n)), np.zeros((m, m))]]) * h)
    return E[:n, :n], E[:n, n:]


def sampled_drive(f_hz, xi):
    """One drive's P(z), built without the package."""
    s = control.tf("s")
    P = control.ss(KA / s**2)
    for f, z in zip(f_hz, xi):
        w = 2 * np.pi * f
        P = control.series(P, control.ss(control.tf([w * w], [1, 2 * z * w, w * w])))
    A, B, C = (np.asarray(m, float) for m in (P.A, P.B, P.C))
    E_rest, G0 = _integral(A, B, TS - TD)
    E_d, I_d = _integral(A, B, TD)
    Phi, G1 = E_rest @ E_d, E_rest @ I_d
    n = A.shape[0]
    Ad = np.block([[Phi, G1], [np.zeros((1, n)), np.zeros((1, 1))]])
    return control.ss(Ad, np.vstack([G0, [[1.0]]]), np.hstack([C, [[0.0]]]), [[0.0]], TS)


@pytest.fixture(scope="module")
def drives():
    rng = np.random.default_rng(24)
    f = np.column_stack([7400 * rng.uniform(0.85, 1.15, N), 10050 * rng.uniform(0.9, 1.1, N)])
    xi = rng.uniform(0.005, 0.08, (N, 2))
    plants = population.from_product(f, xi, KA, Ts=TS, Td=TD)
    own = [notch.design(fi, TS, -20.0, 0.3) for fi in f[:, 0]]
    strategies = {
        "none": [],
        "fixed": [notch.design(paper.MODE1_HZ_ESTIMATED, TS, -20.0, 0.3),
                  notch.design(paper.MODE2_HZ_ESTIMATED, TS, -15.0, 0.5)],
        "per drive": [tuple(np.array(x) for x in zip(*own))],
    }
    return f, xi, plants, strategies


def test_the_drives_cover_stable_and_unstable_loops_and_finite_gain_margins(drives):
    """Not vacuous: without notches some drives are unstable, with them some are
    stable, and some stable drives have a finite gain margin above crossover."""
    f_hz, xi, plants, strategies = drives
    res = fleet.evaluate(plants, hdd.controller(), strategies, f_hz=rare.grid_hz())
    assert 0 < res["none"].stable.sum() < N or 0 < res["fixed"].stable.sum() < N
    assert np.isfinite(res["per drive"].gain_margin_db).any()


def _notches_of(pairs, i):
    return [(np.atleast_2d(b)[min(i, np.atleast_2d(b).shape[0] - 1)],
             np.atleast_2d(a)[min(i, np.atleast_2d(a).shape[0] - 1)]) for b, a in pairs]


def drive_loop(f_hz, xi, pairs, i):
    P = sampled_drive(f_hz, xi)
    L = control.ss(hdd.controller())
    for b, a in _notches_of(pairs, i):
        L = control.series(L, control.ss(control.tf(b, a, TS)))
    return P, control.series(L, P)


def evalfr(sys, f_hz):
    """python-control's evaluation of sys at z = e^{j w Ts}."""
    return np.atleast_1d(np.squeeze(sys(np.exp(2j * np.pi * np.asarray(f_hz) * TS))))


def test_population_response_equals_each_drives_python_control_model(drives):
    f_hz, xi, plants, _ = drives
    f = np.geomspace(50.0, 0.499 / TS, 400)
    got = population.response(plants, f)
    for i in range(N):
        ref = evalfr(sampled_drive(f_hz[i], xi[i]), f)
        assert np.max(np.abs(got[i] / ref - 1)) < 1e-9


@pytest.mark.parametrize("name", ["none", "fixed", "per drive"])
def test_closed_loop_radius_and_verdict_equal_control_feedback_poles(drives, name):
    f_hz, xi, plants, strategies = drives
    pairs = strategies[name]
    res = fleet.evaluate(plants, hdd.controller(), {name: pairs}, f_hz=rare.grid_hz())[name]
    ctrl = hdd.controller()
    for b, a in pairs:
        B, A_ = np.broadcast_to(b, (N, 3)), np.broadcast_to(a, (N, 3))
        ctrl = population.series_with_filters(ctrl, B, A_, n=N)
    radius = population.closed_loop_radius(plants, ctrl)
    want = np.empty(N)
    for i in range(N):
        _, L = drive_loop(f_hz[i], xi[i], pairs, i)
        want[i] = np.max(np.abs(control.feedback(L, 1, sign=-1).poles()))
    assert np.allclose(radius, want, rtol=0, atol=1e-9)
    assert np.allclose(res.radius, want, rtol=0, atol=1e-9)
    assert np.array_equal(res.stable, want < 1)


def test_closed_loop_matrices_give_each_drives_sensitivities(drives):
    """population.closed_loop's (M, Be, Bd, Cpes, Dpes): PES from the excitation is
    -P/(1 + L) and from the output noise -1/(1 + L), as python-control's feedback of
    each drive gives them."""
    f_hz, xi, plants, strategies = drives
    pairs = strategies["per drive"]
    b, a = pairs[0]
    ctrl = population.series_with_filters(hdd.controller(), b, a, n=N)
    M, Be, Bd, Cpes, Dpes = population.closed_loop(population.state_space(plants), ctrl)
    f = np.linspace(100.0, 11000.0, 60)
    z = np.exp(2j * np.pi * f * TS)
    for i in range(N):
        P, L = drive_loop(f_hz[i], xi[i], pairs, i)
        CN = control.series(control.ss(hdd.controller()), control.ss(control.tf(b[i], a[i], TS)))
        pe = -evalfr(control.feedback(P, CN, sign=-1), f)
        pd = -evalfr(control.feedback(1, L, sign=-1), f)
        X = np.linalg.solve(z[:, None, None] * np.eye(M.shape[1]) - M[i],
                            np.stack([Be[i], Bd[i]], axis=1)[None].repeat(f.size, 0))
        got = np.einsum("k,fkj->fj", Cpes[i], X)
        assert np.max(np.abs(got[:, 0] / pe - 1)) < 1e-9
        assert np.max(np.abs((got[:, 1] + Dpes[i]) / pd - 1)) < 1e-9


@pytest.mark.parametrize("name", ["none", "fixed", "per drive"])
def test_fleet_margins_lie_in_the_brackets_of_each_drives_exact_response(drives, name):
    f_hz, xi, plants, strategies = drives
    pairs = strategies[name]
    grid = rare.grid_hz()
    res = fleet.evaluate(plants, hdd.controller(), {name: pairs}, f_hz=grid)[name]
    for i in range(N):
        _, L = drive_loop(f_hz[i], xi[i], pairs, i)
        H = evalfr(L, grid)
        g = np.log(np.abs(H))
        j = np.nonzero((g[:-1] > 0) & (g[1:] <= 0))[0][0]
        assert grid[j] <= res.crossover_hz[i] <= grid[j + 1]
        pm = np.degrees(np.angle(-H[[j, j + 1]]))
        assert pm.min() - 1e-9 <= res.phase_margin_deg[i] <= pm.max() + 1e-9
        im = H.imag
        cross = np.nonzero((np.sign(im[:-1]) != np.sign(im[1:])) & (H.real[:-1] < 0)
                           & (H.real[1:] < 0) & (grid[1:] > res.crossover_hz[i]))[0]
        if cross.size:
            ends = -20 * np.log10(np.abs(np.stack([H[cross], H[cross + 1]])))
            assert ends.min(axis=0).min() - 1e-9 <= res.gain_margin_db[i] \
                <= ends.max(axis=0).min() + 1e-9
        else:
            assert res.gain_margin_db[i] == np.inf
