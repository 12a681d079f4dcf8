"""Unit tests of the disk-drive servo model (hdd.py), eqs. (1)-(5) of Kang & Kim."""

import control
import numpy as np
import pytest
import scipy.linalg
from scipy.signal import cont2discrete

from adaptive_servo import lti
from adaptive_servo import hdd, paper

TS, TD = paper.TS, paper.TD


def rel_err(ours, ref):
    return np.abs(np.asarray(ours) - np.asarray(ref)).max() / np.abs(ref).max()


# --- discretisation ----------------------------------------------------------------------

def test_no_delay_equals_control_c2d_for_resonant_actuator():
    G = hdd.actuator()
    ours = hdd.discretize_with_delay(G, TS, 0.0)
    ref = control.c2d(G, TS, "zoh")
    assert rel_err(ours.A, ref.A) < 1e-12
    assert rel_err(ours.B, ref.B) < 1e-12


def test_delay_matrices_against_expm_split():
    """Gamma0 is the ZOH of an interval Ts-Td, Gamma1 = e^{A(Ts-Td)} times the ZOH of Td."""
    G = hdd.actuator(((7000.0, 0.05), (10000.0, 0.02)))
    Phi, G0, G1 = hdd.delay_matrices(G, TS, TD)
    A, B = np.asarray(G.A), np.asarray(G.B)
    assert rel_err(Phi, scipy.linalg.expm(A * TS)) < 1e-12
    zoh = lambda tau: cont2discrete((A, B, np.asarray(G.C), np.asarray(G.D)), tau, "zoh")[1]
    assert rel_err(G0, zoh(TS - TD)) < 1e-12
    assert rel_err(G1, scipy.linalg.expm(A * (TS - TD)) @ zoh(TD)) < 1e-12


def test_delayed_input_matrices_add_up_to_plain_zoh():
    """A command held over the whole interval does not care where the interval is split."""
    G = hdd.actuator()
    _, G0, G1 = hdd.delay_matrices(G, TS, TD)
    assert rel_err(G0 + G1, control.c2d(G, TS, "zoh").B) < 1e-12


def test_rigid_body_matches_closed_form_and_shows_eq2_typo():
    Phi, G0, G1 = hdd.delay_matrices(hdd.rigid_body_with_bias(), TS, TD)
    Ka = paper.KA
    assert np.allclose(G1[:, 0], [Ka * (2 * TS - TD) * TD / 2, Ka * TD, 0.0], rtol=1e-12)
    Phi_p, G0_p, G1_p = hdd.printed_eq2()
    assert np.allclose(Phi, Phi_p, rtol=1e-13) and np.allclose(G0, G0_p, rtol=1e-13)
    assert G1_p[0, 0] == pytest.approx(2 * G1[0, 0], rel=1e-12)


def test_delayed_discretisation_matches_time_simulation():
    """Step the discrete model and integrate the continuous one with a shifted ZOH input."""
    G = hdd.actuator(((7400.0, 0.05),))
    Gd = hdd.discretize_with_delay(G, TS, TD)
    rng = np.random.default_rng(0)
    u = rng.standard_normal(30)
    # continuous: u_k applied on [k Ts + Td, (k+1) Ts + Td)
    A, B = np.asarray(G.A), np.asarray(G.B)
    x = np.zeros(A.shape[0])
    xs = []
    u_prev = 0.0
    for k in range(30):
        xs.append(x.copy())
        for tau, uk in ((TD, u_prev), (TS - TD, u[k])):
            M = np.zeros((A.shape[0] + 1,) * 2)
            M[:-1, :-1], M[:-1, -1:] = A * tau, B * tau
            E = scipy.linalg.expm(M)
            x = E[:-1, :-1] @ x + E[:-1, -1] * uk
        u_prev = u[k]
    y_cont = np.array(xs) @ np.asarray(G.C)[0]
    y_disc = control.forced_response(Gd, T=np.arange(30) * TS, U=u).outputs
    assert np.max(np.abs(y_disc - y_cont)) < 1e-12 * np.max(np.abs(y_cont))


def test_discretisation_of_stable_system_is_stable():
    G = control.ss(hdd.actuator(((7400.0, 0.03),)).A - 1e3 * np.eye(4),
                   hdd.actuator(((7400.0, 0.03),)).B, [[0, 0, 1, 0]], [[0]])
    assert hdd.is_stable(hdd.discretize_with_delay(G, TS, TD))


# --- controller ----------------------------------------------------------------------

def simulate_controller_by_hand(pes, Ka=paper.KA, Ts=TS, Td=TD):
    """Plain difference equations (3a), (4), (3b), written out without state-space algebra."""
    l1, l2, l3 = paper.ESTIMATOR_GAINS
    kx, kv = paper.FEEDBACK_GAINS
    xb = vb = wb = 0.0           # predictions
    u_prev = 0.0
    out = []
    for e in pes:
        y = -e
        res = y - xb
        xh, vh, wh = xb + l1 * res, vb + l2 * res, wb + l3 * res          # (3a)
        u = -kx * xh - kv * vh - wh                                      # (4)
        xb = xh + Ts * vh + Ka * Ts**2 / 2 * wh \
            + Ka * (Ts - Td) ** 2 / 2 * u + Ka * (2 * Ts - Td) * Td / 2 * u_prev   # (3b)
        vb = vh + Ka * Ts * wh + Ka * (Ts - Td) * u + Ka * Td * u_prev
        wb = wh
        u_prev = u
        out.append(u)
    return np.array(out)


def test_controller_realisation_matches_difference_equations():
    rng = np.random.default_rng(1)
    pes = rng.standard_normal(400)
    C = hdd.controller()
    u_ss = control.forced_response(C, T=np.arange(pes.size) * TS, U=pes).outputs
    u_hand = simulate_controller_by_hand(pes)
    assert np.max(np.abs(u_ss - u_hand)) < 1e-9 * np.max(np.abs(u_hand))


def test_estimator_poles_inside_unit_circle_and_independent_of_delay():
    p = hdd.estimator_poles()
    assert np.all(np.abs(p) < 1)
    C = hdd.controller(Td=0.0)
    assert C.nstates == 4  # three predictions and the previous command


# --- loop ------------------------------------------------------------------------------

def test_open_loop_closed_loop_stable_with_default_modes():
    L = hdd.open_loop()
    assert L.isdtime(strict=True) and L.dt == TS
    assert hdd.closed_loop_stable(L)


def test_open_loop_is_product_of_blocks():
    f = np.array([300.0, 1200.0, 7400.0])
    L = lti.response_hz(hdd.open_loop(), f)
    C = lti.response_hz(hdd.controller(), f)
    P = lti.response_hz(hdd.plant(), f)
    assert np.allclose(L, C * P, rtol=1e-9)


def test_frequency_response_matches_python_control():
    L = hdd.open_loop()
    f = np.geomspace(50, 11000, 25)
    ref = np.array([L(np.exp(2j * np.pi * fi * TS)) for fi in f]).ravel()
    assert np.allclose(lti.response_hz(L, f), ref, rtol=1e-9)


def test_margins_of_nominal_loop():
    L = hdd.open_loop()
    fc = hdd.crossover_hz(L)
    assert abs(np.abs(lti.response_hz(L, fc)) - 1) < 1e-8
    pm = hdd.phase_margin_deg(L)
    assert 30 < pm < 45
    gm = hdd.gain_margin_db(L)
    fp = hdd.phase_crossovers_hz(L)
    assert np.allclose(np.imag(lti.response_hz(L, fp)), 0,
                       atol=1e-8 * np.abs(lti.response_hz(L, fp)).max())
    assert 0 < gm < 20


def test_computation_delay_costs_phase():
    pm_nominal = hdd.phase_margin_deg(hdd.open_loop())
    L_fast = control.series(hdd.controller(), hdd.discretize_with_delay(hdd.actuator(), TS, 0.0))
    # 25 us at 1.2 kHz is 10.8 deg of lag
    assert 9 < hdd.phase_margin_deg(L_fast) - pm_nominal < 13


def test_notch_in_open_loop_removes_peak():
    # a crude centred notch from its poles and zeros, independent of notch.py
    w = 2 * np.pi * 7400 * TS
    zeros = np.poly([0.999 * np.exp(1j * w), 0.999 * np.exp(-1j * w)]).real
    poles = np.poly([0.8 * np.exp(1j * w), 0.8 * np.exp(-1j * w)]).real
    b = zeros * poles.sum() / zeros.sum()
    p_before, _ = hdd.peak_gain_db(hdd.open_loop(), 7000, 7800)
    p_after, _ = hdd.peak_gain_db(hdd.open_loop(notches=[(b, poles)]), 7000, 7800)
    assert p_after < p_before - 10


def test_excitation_to_pes_equals_minus_p_times_sensitivity():
    f = np.array([500.0, 7400.0, 10050.0])
    T = lti.response_hz(hdd.excitation_to_pes(), f)
    L = lti.response_hz(hdd.open_loop(), f)
    P = lti.response_hz(hdd.plant(), f)
    assert np.allclose(T, -P / (1 + L), rtol=1e-8)


# --- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, fragment", [
    ({"Td": TS}, "Td must lie in [0, 4.41e-05)"),
    ({"Td": -1e-6}, "Td must lie in"),
    ({"Ts": 0.0}, "Ts must be > 0"),
    ({"Ts": -1.0}, "Ts must be > 0"),
    ({"Ka": float("nan")}, "Ka must be finite"),
])
def test_plant_rejects_bad_timing(kwargs, fragment):
    with pytest.raises(ValueError, match=fragment.replace("[", r"\[").replace("(", r"\(").replace(")", r"\)")):
        hdd.plant(**kwargs)


@pytest.mark.parametrize("modes, fragment", [
    (((7400.0, 0.0),), "modes\\[0\\] damping must be > 0"),
    (((7400.0, -0.1),), "modes\\[0\\] damping must be > 0"),
    (((7400.0, 0.03), (12000.0, 0.03)), "modes\\[1\\] frequency_hz must lie in \\(0, 11337"),
    (((0.5 / TS, 0.03),), "modes\\[0\\] frequency_hz must lie in"),
    ((7400.0,), "modes\\[0\\] must be a \\(frequency_hz, damping\\) pair"),
])
def test_open_loop_rejects_bad_modes(modes, fragment):
    with pytest.raises(ValueError, match=fragment):
        hdd.open_loop(modes)


def test_discretize_rejects_discrete_input():
    with pytest.raises(ValueError, match="continuous-time"):
        hdd.discretize_with_delay(hdd.plant(), TS, TD)


def test_printed_estimator_model_changes_loop_and_bad_name_raises():
    L_printed = control.series(hdd.controller(estimator_model="printed"), hdd.plant())
    L_derived = hdd.open_loop()
    assert hdd.crossover_hz(L_printed) > hdd.crossover_hz(L_derived) + 50
    with pytest.raises(ValueError, match="estimator_model must be 'derived' or 'printed'"):
        hdd.controller(estimator_model="paper")


def test_compiled_simulation_equals_python_control_forced_response():
    """lti.simulate (numba) against control.forced_response on the book's largest loop."""
    from adaptive_servo import experiment, lti
    rng = np.random.default_rng(12)
    for sys in (hdd.excitation_to_pes(experiment.MODE1.modes, Ts=TS),
                control.feedback(1, hdd.open_loop(experiment.MODE2.modes, Ts=TS), sign=-1),
                control.ss(control.tf([0.5, 0.2], [1.0, -0.3], TS))):
        u = rng.standard_normal(3000)
        ref = control.forced_response(sys, T=np.arange(u.size) * TS, U=u).outputs
        assert np.max(np.abs(lti.simulate(sys, u) - ref)) < 1e-12 * np.max(np.abs(ref))


def test_compiled_simulation_rejects_continuous_and_mimo_systems():
    from adaptive_servo import lti
    with pytest.raises(ValueError, match="sys must be discrete"):
        lti.simulate(control.ss(control.tf([1.0], [1.0, 1.0])), np.ones(5))
    with pytest.raises(ValueError, match="sys must be SISO"):
        lti.simulate(control.ss(np.eye(2) * 0.5, np.eye(2), np.eye(2), np.zeros((2, 2)), TS), np.ones(5))


# --- blended estimator, perturbed plant, fit, sub-resonant gain ---------------------------

def test_blended_eq2_spans_derived_and_printed():
    derived = hdd.delay_matrices(hdd.rigid_body_with_bias(), TS, TD)
    printed = hdd.printed_eq2()
    for ours, ref in zip(hdd.blended_eq2(1.0), derived):
        assert np.array_equal(ours, ref)
    for ours, ref in zip(hdd.blended_eq2(2.0), printed):
        assert rel_err(ours, ref) < 1e-14
    L_tuple = control.series(hdd.controller(estimator_model=hdd.blended_eq2(2.0)),
                             hdd.plant())
    L_name = control.series(hdd.controller(estimator_model="printed"), hdd.plant())
    f = np.array([300.0, 1200.0, 5000.0])
    assert rel_err(lti.response_hz(L_tuple, f),
                   lti.response_hz(L_name, f)) < 1e-10


def test_controller_rejects_badly_shaped_matrices():
    Phi, G0, G1 = hdd.blended_eq2(1.0)
    with pytest.raises(ValueError, match="Gamma1 must have shape"):
        hdd.controller(estimator_model=(Phi, G0, G1.ravel()[:2].reshape(2, 1)))


def test_perturbed_loop_nominal_equals_open_loop_and_delay_only_moves_phase():
    f = np.array([200.0, 1200.0, 7000.0])
    nominal = lti.response_hz(hdd.perturbed_loop(), f)
    assert rel_err(nominal, lti.response_hz(hdd.open_loop(), f)) < 1e-10
    # an extra input delay d multiplies the continuous plant by exp(-j w d); sampled,
    # that holds up to aliasing, which is small well below Nyquist
    delayed = lti.response_hz(hdd.perturbed_loop(extra_delay=5e-6), f[:2])
    pure = nominal[:2] * np.exp(-2j * np.pi * f[:2] * 5e-6)
    assert np.allclose(delayed, pure, rtol=5e-5)
    assert not np.allclose(delayed, nominal[:2], rtol=1e-3)
    doubled = lti.response_hz(hdd.perturbed_loop(gain=2.0), f)
    assert np.allclose(doubled, 2 * nominal, rtol=1e-9)


def test_fit_gain_and_delay_lands_on_its_targets():
    k, d = hdd.fit_gain_and_delay(1250.0, 34.0)
    L = hdd.perturbed_loop(k, d)
    assert hdd.crossover_hz(L) == pytest.approx(1250.0, abs=1e-6)
    assert hdd.phase_margin_deg(L) == pytest.approx(34.0, abs=1e-6)
    assert 1.0 < k < 1.05 and 0 < d < 1e-5


def test_subresonant_gain_is_the_modes_magnitude():
    modes = ((7400.0, 0.03), (10050.0, 0.03))
    f = 1210.0
    expected = np.prod([1 / abs(1 - (f / fi) ** 2 + 2j * xi * f / fi) for fi, xi in modes])
    assert hdd.subresonant_gain(f, modes) == pytest.approx(expected, rel=1e-12)
    assert hdd.subresonant_gain(f, ()) == 1.0
    # the modal loop's gain at f is the rigid loop's times this factor
    ratio = (abs(lti.response_hz(hdd.open_loop(modes), f))
             / abs(lti.response_hz(hdd.open_loop(()), f)))
    assert ratio == pytest.approx(expected, rel=2e-3)


@pytest.mark.parametrize("ts", [np.float32(TS), np.array(TS), np.array([TS])[0]],
                         ids=["float32", "0-d", "float64"])
def test_numpy_sampling_periods_are_converted_to_python_floats(ts):
    """Ts given as np.float32 or a 0-d array (issue 24, item 9) is converted at entry:
    python-control, which takes no float32 timebase, gets a Python float, and the
    systems equal those built from float(ts)."""
    for build in (lambda t: hdd.controller(Ts=t), lambda t: hdd.plant(Ts=t),
                  lambda t: hdd.discretize_with_delay(hdd.actuator(), t, 0.0),
                  lambda t: hdd.paper_loop(Ts=t).open_loop()):
        ours, ref = build(ts), build(float(ts))
        assert type(ours.dt) is float and ours.dt == float(ts)
        assert np.array_equal(ours.A, ref.A) and np.array_equal(ours.B, ref.B)
