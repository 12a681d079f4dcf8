"""Every public function, every relevant bad input: a clear ValueError (or TypeError)
that names the argument.  The last test makes sure no public function is forgotten."""

import inspect

import control
import numpy as np
import pytest

from adaptive_servo import margins, correction, ieej, population, tracking
from adaptive_servo import (actuator, batched, estimator, experiment, fleet, fxlms, hdd, lti, notch, paper,
                            plotting, report, theorem)
from adaptive_servo import Loop, bias
from adaptive_servo import rare, scale

from fuzz_table import PRESENTATION  # noqa: E402 - the figure helpers, exempt in both

TS = paper.TS
T2 = 1.0 / paper.FX_SAMPLING_HZ
NAN = float("nan")
GU, GD = fxlms.plant()
GB = fxlms.filter_model(0.5, 40.0)
L = hdd.open_loop()
X = np.cos(0.7 * np.arange(200)) + 0.1 * np.sin(0.3 * np.arange(200))
ONE = np.array([7400.0])
RARE_POP = rare.Population()
RARE_X = RARE_POP.sample(4, np.random.default_rng(0))

_SS = control.ss(L)
NAN_L = control.ss(_SS.A * NAN, _SS.B, _SS.C, _SS.D, TS)
INF_C = control.ss(control.ss(hdd.controller()).A, control.ss(hdd.controller()).B * np.inf,
                   control.ss(hdd.controller()).C, control.ss(hdd.controller()).D, TS)

# (function, args, kwargs, exception, fragment of the message)
CASES = [
    # margins, batched, the default systems, (b, a) -> system
    (actuator.continuous, ([[7400.0]], [[0.0]], paper.KA), {}, ValueError, "f_hz and damping must be"),
    (actuator.zoh_with_delay, (np.zeros((1, 2, 2)), np.zeros((1, 2, 1)), TS), {"Td": TS}, ValueError,
     "Td must lie in"),
    (actuator.sampled, ([[7400.0]], [[0.03]], -1.0), {"Ts": TS, "Td": 0.0}, ValueError, "Ka must be > 0"),
    (margins.margins, (hdd.actuator(),), {}, ValueError, "L must be discrete"),
    (margins.gain_crossovers_hz, (hdd.open_loop(), -1.0), {}, ValueError, "f_min_hz must lie in"),
    (hdd.default_controller, (-1.0,), {}, ValueError, "Ts must be > 0"),
    (hdd.default_plant, (((7400.0, -0.1),),), {}, ValueError, "modes\\[0\\] damping must be > 0"),
    (lti.filter_system, ([1.0], [0.0, 1.0], TS), {}, ValueError, "a\\[0\\] must be nonzero"),
    (notch.coefficients_61, (1.5, 0.1, 0.3), {}, ValueError, "lam must lie in \\(-1, 1\\)"),
    (notch.depth_factor, (3.0,), {}, ValueError, "depth_db must be < 0 dB"),
    (correction.parabolic_offset, (NAN, 1.0, 0.0), {}, ValueError, "y_left must contain only finite"),
    (batched.sampled_plant, ([7400.0], [10050.0], 0.03), {"xi2": 0.03, "Ka": paper.KA, "Ts": TS, "Td": TS}, ValueError,
     "Td must lie in"),
    (batched.check_sampling, (-1.0, TS, 0.0), {}, ValueError, "Ka must be > 0"),
    (batched.check_mode_arrays, ([7400.0], [10050.0], 0.03), {"xi2": 0.03, "Ts": NAN}, ValueError,
     "Ts must be finite"),
    (population.check_controller, (1.0, TS), {}, TypeError, "controller must be a discrete"),
    # hdd
    (hdd.actuator, (7400.0,), {}, ValueError, "modes must be a sequence of \\(frequency_hz, damping\\) pairs"),
    (hdd.actuator, (((7400.0, 0.0),),), {}, ValueError, "modes\\[0\\] damping must be > 0"),
    (hdd.actuator, ((), -1.0), {}, ValueError, "Ka must be > 0"),
    (hdd.rigid_body_with_bias, (NAN,), {}, ValueError, "Ka must be finite"),
    (hdd.delay_matrices, (hdd.actuator(), TS, TS), {}, ValueError, "Td must lie in"),
    (hdd.discretize_with_delay, (hdd.actuator(), 0.0, 0.0), {}, ValueError, "Ts must be > 0"),
    (hdd.printed_eq2, (paper.KA, TS, -1e-6), {}, ValueError, "Td must lie in"),
    (hdd.plant, (((12000.0, 0.03),),), {}, ValueError, "modes\\[0\\] frequency_hz must lie in"),
    (hdd.controller, ((1.0, 2.0),), {}, ValueError, "estimator_gains must hold 3 values"),
    (hdd.controller, (), {"feedback_gains": (NAN, 1.0)}, ValueError,
     "feedback_gains must contain only finite values .*, got nan at index 0"),
    (hdd.estimator_poles, ((1.0, 2.0),), {}, ValueError, "estimator_gains must hold 3 values"),
    (hdd.regulator_poles, ((1.0, NAN),), {}, ValueError, "feedback_gains must contain only finite"),
    (hdd.open_loop, (), {"notches": [([1.0, NAN, 1.0], [1.0, 0.0, 0.5])]}, ValueError,
     "notches\\[0\\] b must contain only finite"),
    (hdd.open_loop, (), {"notches": [([1.0, 0.0, 1.0], [0.0, 0.0, 0.5])]}, ValueError,
     "notches\\[0\\] a\\[0\\] must be nonzero"),
    (hdd.excitation_to_pes, (), {"Td": 1.0}, ValueError, "Td must lie in"),
    (margins.crossover_hz, (hdd.actuator(),), {}, ValueError, "loop must be discrete"),
    (margins.phase_margin_deg, (hdd.actuator(),), {}, ValueError, "loop must be discrete"),
    (margins.phase_crossovers_hz, (hdd.actuator(),), {}, ValueError, "loop must be discrete"),
    (margins.gain_margin_db, (hdd.actuator(),), {}, ValueError, "loop must be discrete"),
    (hdd.peak_gain_db, (L, 8000.0, 7000.0), {}, ValueError, "f_hi_hz must exceed f_lo_hz"),
    # a NaN or inf matrix is refused by the shared system check (issue 24, item 8)
    (hdd.peak_gain_db, (NAN_L, 5000.0, 9000.0), {}, ValueError,
     r"loop must have finite matrices .*loop\.A"),
    (margins.margins, (control.tf([1.0, np.inf], [1.0, 0.5], TS),), {}, ValueError,
     r"L must have finite matrices .*L\.num"),
    (Loop, (NAN_L, hdd.controller()), {}, ValueError, r"plant must have finite matrices"),
    (Loop, (hdd.plant(), INF_C), {}, ValueError, r"controller must have finite matrices .*\.B"),
    (lti.response_hz, (NAN_L, 100.0), {}, ValueError, r"sys must have finite matrices"),
    (hdd.peak_gain_db, (L, 7000.0, 12000.0), {}, ValueError, "f_hi_hz must lie in"),
    (hdd.blended_eq2, (-1.0,), {}, ValueError, "c must lie in"),
    (hdd.controller, (), {"estimator_model": (1.0, 2.0)}, ValueError, "estimator_model must be"),
    (hdd.perturbed_loop, (0.0,), {}, ValueError, "gain must be > 0"),
    (hdd.perturbed_loop, (1.0, -30e-6), {}, ValueError, "Td \\+ extra_delay must lie in"),
    (hdd.fit_gain_and_delay, (-1.0, 33.6), {}, ValueError, "target_crossover_hz must be > 0"),
    (hdd.fit_gain_and_delay, (1270.0, NAN), {}, ValueError, "target_pm_deg must be finite"),
    (hdd.subresonant_gain, (0.0,), {}, ValueError, "f_hz must be > 0"),
    # lti
    (lti.response_hz, (L, [1.0, np.inf]), {}, ValueError, "f_hz must contain only finite"),
    (lti.response_hz, (hdd.actuator(), 100.0), {}, ValueError, "sys must be discrete"),
    (lti.filter_response, ([1.0], [1.0], 2e4), {"Ts": TS}, ValueError, "f_hz must lie in"),
    (lti.filter_response, ([1.0], [0.0, 1.0], 100.0), {"Ts": TS}, ValueError, "a\\[0\\] must be nonzero"),
    (lti.filter_response, (np.ones((2, 3)), np.ones((3, 3)), 100.0), {"Ts": TS}, ValueError,
     "with one batch shape"),
    (lti.zoh, (hdd.actuator(), -1.0), {}, ValueError, "Ts must be > 0"),
    (lti.simulate, (L, [1.0, np.nan]), {}, ValueError, "u must contain only finite"),
    (lti.simulate, (hdd.actuator(), np.ones(4)), {}, ValueError, "sys must be discrete"),
    (lti.sampling_period, (hdd.actuator(),), {}, ValueError, "sys must be discrete"),
    # notch
    (notch.continuous, (0.0, -20.0, 0.3), {}, ValueError, "f_hz must be > 0"),
    (notch.continuous, (7400.0, 0.0, 0.3), {}, ValueError, "depth_db must be < 0 dB"),
    (notch.prewarped_omega, (12000.0, TS), {}, ValueError, "f_hz must lie in"),
    (notch.design, (7400.0, TS, -20.0, 0.0), {}, ValueError, "xi must be > 0"),
    (notch.design, (7400.0, TS, 5.0, 0.3), {}, ValueError, "depth_db must be < 0 dB"),
    (notch.from_lambda, (1.5, TS, -20.0, 0.3), {}, ValueError, "lam must lie in \\(-1, 1\\)"),
    (notch.xi_from_coefficients, (-0.5, 1.5), {}, ValueError, "beta2 must lie in"),
    (lti.filter_response, ([1.0, NAN], [1.0], 100.0), {"Ts": TS}, ValueError, "b must contain only finite"),
    (notch.phase_loss_deg, ([1.0], [1.0], 100.0), {"Ts": 0.0}, ValueError, "Ts must be > 0"),
    (notch.width_hz, ([1.0], [1.0], TS), {"level_db": NAN}, ValueError, "level_db must be finite"),
    (notch.band_edges_hz, (7400.0, TS, -20.0), {"xi": 0.3, "level_db": -30.0}, ValueError, "level_db must lie in"),
    (notch.band_edges_hz, (7400.0, TS, -20.0), {"xi": -0.3}, ValueError, "xi must be > 0"),
    (notch.xi_to_cover, (7400.0, TS, -20.0), {"f_lo_hz": 7500.0, "f_hi_hz": 8000.0}, ValueError, "need f_lo_hz < f_hz"),
    (notch.xi_to_cover, (7400.0, TS, -20.0), {"f_lo_hz": 7000.0, "f_hi_hz": 12000.0}, ValueError, "f_hi_hz must lie in"),
    # estimator
    (estimator.excitation, ([7000.0], TS, 10), {"amplitude": 1.0, "phases": [0.0, 1.0]}, ValueError, "phases must have the shape"),
    (estimator.excitation, ([7000.0], -TS, 10), {}, ValueError, "Ts must be > 0"),
    (estimator.bandpass_gain, (7800.0, 1.2, TS), {}, ValueError, "r must lie in \\(0, 1\\)"),
    (estimator.bandpass, (12000.0, 0.6, TS), {}, ValueError, "fc_hz must lie in"),
    (estimator.fir_filter, (-1.5,), {}, ValueError, "lam must lie in"),
    (estimator.fir_output, (X, 2.0), {}, ValueError, "lam must lie in"),
    (estimator.frequency_hz, (-1.2, TS), {}, ValueError, "lam must lie in"),
    (estimator.lambda_of, (NAN, TS), {}, ValueError, "f_hz must contain only finite"),
    (estimator.autocorrelation, (X, 500), {}, ValueError, "max_lag must be an integer in"),
    (estimator.cost, (0.1, [1.0, 0.5]), {}, ValueError, "R must hold R\\(0\\), R\\(1\\), R\\(2\\)"),
    (estimator.lambda_star, (np.zeros(10),), {}, ValueError, "x must not be identically zero"),
    (estimator.lambda_star_from_tones, ([1.0, 2.0], [7000.0], TS), {}, ValueError, "must have one shape"),
    (estimator.theorem1_step_limit, (np.zeros(5),), {}, ValueError, "x must not be identically zero"),
    (estimator.lms, (X, -1e-3), {}, ValueError, "mu must be > 0"),
    (estimator.lms, (X[:2], 1e-3), {}, ValueError, "x must hold at least 3 samples"),
    (estimator.lms, (np.array(["a", "b", "c"]), 1e-3), {}, TypeError, "x must be a real numeric array"),
    # theorem
    (theorem.q, (X, -1.5), {}, ValueError, "lam_star must lie in"),
    (theorem.excitation_level, (X, 0), {}, ValueError, "h must be an integer in"),
    (theorem.measure, (X, 10_000), {}, ValueError, "h must be an integer in"),
    (theorem.bound, (0.0, 1.0, 1.0, 10), {}, ValueError, "mu must be > 0"),
    (theorem.bound_derivative, (1e-3, -1.0, 1.0), {"h": 10}, ValueError, "M must be >= 0"),
    (theorem.bound_limit, (1.0, 0.0, 10), {}, ValueError, "delta must be > 0"),
    (theorem.m_bound, (X, 3.0), {}, ValueError, "lam_star must lie in"),
    (theorem.y_star_bound, ([1.0], [7000.0], NAN), {"Ts": TS}, ValueError, "f_r_hz must be finite"),
    (theorem.y_star_bound_exact, ([1.0], [7000.0], 2.0), {"Ts": TS}, ValueError, "lam_star must lie in"),
    (theorem.error_recursion, (X, 0.0, 0.1), {"lam_star": 0.2}, ValueError, "mu must be > 0"),
    (theorem.best_h, (X, -1.0), {}, ValueError, "mu must be > 0"),
    (theorem.window_assumptions, (X, 3.0), {}, ValueError, "lam_star must lie in"),
    (theorem.bound_infimum, (np.zeros(50),), {}, ValueError, "x must not be identically zero"),
    (theorem.contraction_exponent, (X, 0.0), {}, ValueError, "mu must be > 0"),
    (theorem.transient_gain, (X[:2], 1e-3), {}, ValueError, "x must hold at least 3 samples"),
    (theorem.ultimate_error, (X, -1e-3), {}, ValueError, "mu must be > 0"),
    (theorem.excursion_threshold, (X, [1e-3, 1e-4]), {}, ValueError, "mus must be a strictly increasing"),
    # experiment
    (experiment.simulate, (experiment.MODE1, 0), {}, ValueError, "n must be an integer >= 1"),
    (correction.tone_responses, (X, [7000.0, 20000.0], TS), {}, ValueError, "tones_hz\\[1\\] must lie in"),
    (correction.tone_responses, (X[:3], [7000.0, 7100.0], TS), {}, ValueError, "record must hold at least"),
    (correction.open_loop_from_closed, ([1.0, 2.0], [1.0]), {}, ValueError, "must have one shape"),
    (experiment.simulate_drift, (experiment.MODE1, [7400.0] * 3, [10050.0] * 2), {}, ValueError, "must have one shape"),
    (correction.parabolic_peak, ([1.0, 2.0], [0.0, 1.0]), {}, ValueError, "y must have 2 "),
    (correction.mode_peak, ([7000.0, 7100.0, 7200.0], [1.0, 2.0]), {}, ValueError, "plant_tones must have one value per tone"),
    (correction.parabolic_peak, ([1.0, 2.0, 3.0], [0.0, 1.0]), {}, ValueError, "along its last axis"),
    (tracking.fft_peak_track, (X, TS, 4), {"hop": 10, "f_lo_hz": 100.0, "f_hi_hz": 200.0}, ValueError, "n_fft must be an integer in"),
    (tracking.fft_peak_track, (X, TS, 64), {"hop": 10, "f_lo_hz": 300.0, "f_hi_hz": 200.0}, ValueError, "need 0 <= f_lo_hz < f_hi_hz"),
    # fleet
    (batched.plant_response, (ONE, [10050.0, 1.0], 0.03), {"xi2": 0.03, "f_hz": [100.0]}, ValueError, "f2_hz must have the shape"),
    (batched.plant_response, (ONE, [12000.0], 0.03), {"xi2": 0.03, "f_hz": [100.0]}, ValueError, "f2_hz must lie in"),
    (batched.plant_response, (ONE, [10050.0], 0.0), {"xi2": 0.03, "f_hz": [100.0]}, ValueError, "xi1 must be > 0"),
    (batched.closed_loop_system, (ONE, [10050.0], 0.03), {"xi2": -0.1}, ValueError, "xi2 must be > 0"),
    (fleet.drive_radius, ([NAN], [10050.0], 0.03), {"xi2": 0.03}, ValueError, "f1_hz must contain only finite"),
    (fleet.closed_loop_radii, (ONE, [10050.0], 0.03), {"xi2": 0.03, "strategies": [[]]}, TypeError, "strategies must be a builtins.dict"),
    (fleet.closed_loop_radii, (ONE, [10050.0], 0.03), {"xi2": 0.03, "strategies": {"x": []}, "Td": 1.0}, ValueError, "Td must lie in"),
    (margins.grid_margins, (np.ones((2, 3)), [1.0, 2.0]), {}, ValueError, "L must have shape"),
    (fleet.controller_response, ([NAN],), {}, ValueError, "f_hz must contain only finite"),
    (fleet.notches_from_lambda, ([1.5],), {}, ValueError, "lam must lie in"),
    (fleet.draw, (10,), {"spread": 0.7}, ValueError, "spread must lie in"),
    (fleet.draw, (10,), {"damping": (0.05, 0.01)}, ValueError, "damping must be \\(low, high\\)"),
    (fleet.tone_estimates, (fleet.draw(2).plants(), hdd.controller(), [NAN]), {"bpf": experiment.MODE1.bpf}, ValueError, "tones_hz must contain only finite"),
    (batched.with_notches, (hdd.controller(), [], 0), {}, ValueError, "n must be an integer in"),
    (fleet.fixed_notches, (0, 7400.0, 0.3), {}, ValueError, "n must be an integer in"),
    (fleet.evaluate, (fleet.draw(2).plants(), hdd.controller(), {}), {"f_hz": [100.0, 200.0], "chunk": 0}, ValueError, "chunk must be an integer in"),
    (fleet.evaluate, (fleet.draw(2).plants(), hdd.controller(), {}), {"f_hz": [100.0, 200.0], "radius": 1}, TypeError, "radius must be True or False"),
    (fleet.margin_loss, (fleet.LoopMetrics(ONE, ONE, ONE, np.ones((1, 2)), np.ones(1, bool)),), {"pm_min_deg": 95.0}, ValueError, "pm_min_deg must lie in"),
    # fxlms
    (fxlms.second_order, (0.7, 0.0), {}, ValueError, "fn_hz must be > 0"),
    (fxlms.plant, (), {"tau": -1.0}, ValueError, "tau must be > 0"),
    (fxlms.filter_model, (0.5, 40.0, 0.0), {}, ValueError, "Ts must be > 0"),
    (fxlms.two_tap, (1.0, 300.0, T2), {}, ValueError, "f_hz must lie in \\(0, 300\\)"),
    (fxlms.ideal_compensator, (GU, GD, -1.0), {}, ValueError, "f_hz must lie in"),
    (fxlms.ratio, (GU, GB, NAN), {}, ValueError, "f_hz must contain only finite"),
    (fxlms.phase_ratio_deg, (GU, GB, 48.0, 1e-3), {}, ValueError, "Ts must equal the systems' dt"),
    (fxlms.omega_T, ([10.0, 300.0], T2), {}, ValueError, "f_hz must lie in"),
    (fxlms.tone_period, (48.0 * np.sqrt(2), T2), {}, ValueError, "f_hz must be a tone with a period"),
    (fxlms.spectral_radius, (np.ones((2, 3)),), {}, ValueError, "M must be a square matrix"),
    (lti.shared_dt, (), {"Gu": GU, "Gd": "48"}, TypeError, "Gd must be a discrete"),
    (fxlms.mean_matrix, (1.0, 48.0, T2), {"mu": -1.0, "V": 1.0}, ValueError, "mu must be > 0"),
    (fxlms.mean_spectral_radius, (1.0, 48.0, T2), {"mu": 0.1, "V": 0.0}, ValueError, "V must be > 0"),
    (fxlms.characteristic_coefficients, (1.0, 400.0, T2), {"mu": 0.1, "V": 1.0}, ValueError, "f_hz must lie in"),
    (fxlms.mean_condition_exact, (1.0, 48.0, T2), {"mu": 0.0, "V": 1.0}, ValueError, "mu must be > 0"),
    (fxlms.mu_limit_mean_exact, (1.0, 48.0, T2), {"V": 0.0}, ValueError, "V must be > 0"),
    (fxlms.mean_condition, (1.0, -0.1, 1.0), {}, ValueError, "mu must be > 0"),
    (fxlms.mu_max_mean, (-1.0, 1.0), {}, ValueError, "Re P must be > 0"),
    (fxlms.absolute_phase_condition, (1.0, 0.0, T2), {}, ValueError, "f_hz must lie in"),
    (fxlms.mu_max_absolute, (1.0, 0.0), {}, ValueError, "V must be > 0"),
    (fxlms.mu_max_normalised, (-0.5j - 0.1,), {}, ValueError, "Re P must be > 0"),
    (fxlms.q2, ([1.0, NAN, 1.0], 1.0, 48.0), {"Ts": T2, "mu": 0.1}, ValueError, "v must contain only finite"),
    (fxlms.simulate, (GU, GD, np.ones(10)), {"v": np.ones(10), "mu": 0.0}, ValueError, "mu must be > 0"),
    (fxlms.simulate, (GU, GD, np.ones(10)), {"v": np.ones(10), "mu": 0.1, "noise": np.ones(3)}, ValueError, "noise must have the shape"),
    (fxlms.simulate, (GU, GD, np.ones((2, 10))), {"v": np.ones((2, 10)), "mu": 0.1, "signal_index": [0, 2]}, ValueError,
     "signal_index must be a 1-D integer array with entries in \\[0, 1\\]"),
    (fxlms.simulate, (GU, GD, np.ones((2, 10))), {"v": np.ones((2, 10)), "mu": 0.1, "signal_index": [0.0, 1.0]}, ValueError,
     "signal_index must be a 1-D integer array"),
    (fxlms.simulate, (GU, GD, np.ones((2, 10))), {"v": np.ones((2, 10)), "mu": 0.1, "signal_index": [0, 1, 1], "noise": np.ones((2, 10))}, ValueError, "noise must have the shape of d \\(one row per run\\) \\(3, 10\\)"),
    (fxlms.disturbance_output, (GD, [1.0, NAN]), {}, ValueError, "d must contain only finite"),
    (fxlms.filtered_reference, (GB, [[[1.0]]]), {}, ValueError, "d must have ndim"),
    (fxlms.tone, (400.0, T2, 10), {}, ValueError, "f_hz must lie in"),
    (fxlms.chirp, (1.0, 40.0, 0.0), {"Ts": T2}, ValueError, "duration_s must be > 0"),
    (fxlms.chirp, (1.0, 400.0, 10.0), {"Ts": T2}, ValueError, "f1_hz must lie in"),
    (fxlms.transition_matrix, (GU, np.ones(5), np.ones(4)), {"mu": 0.1}, ValueError, "v must have the shape of d"),
    (fxlms.floquet_radius, (GU, GB, 48.0), {"mu": -0.1}, ValueError, "mu must be > 0"),
    (fxlms.eq28_floquet_radius, (0.9, 48.0, T2), {"mu": 0.0}, ValueError, "mu must be > 0"),
    (fxlms.model_for_ratio, (GU, 0.0, 48.0), {}, ValueError, "P must be a finite nonzero"),
    (fxlms.ratio_model, (GU, complex(NAN), 48.0), {}, ValueError, "P must be a finite nonzero"),
    (fxlms.exact_mu_limit, (GU, GB, 48.0), {"lo": 1.0, "hi": 0.5}, ValueError, "hi must exceed lo"),
    (fxlms.eq9_floquet_radius, (1.0, 48.0, T2), {"mu": 0.0}, ValueError, "mu must be > 0"),
    (fxlms.eq9_floquet_radius, (1.0, 48.0, T2), {"mu": 0.1, "V": -1.0}, ValueError, "V must be > 0"),
    (fxlms.eq9_mu_limit, (1.0, 48.0, T2), {"lo": 1.0, "hi": 0.5}, ValueError, "hi must exceed lo"),
    (fxlms.exact_mu_limit, (GU, GB, 48.0), {"points_per_decade": 0}, ValueError,
     r"points_per_decade must be an integer in \[1, 10000\]"),
    (fxlms.floquet_radii, (GU, GB, 48.0), {"mus": [0.1, -0.1]}, ValueError, "mus must be > 0"),
    (fxlms.convergence_map, (GU, GD, 48.0), {"phases_deg": [0.0], "mu_v2": [-1.0]}, ValueError, r"mu_v2 must hold step sizes > 0"),
    (fxlms.fit_fir, ([10.0, 20.0], [1.0], 2), {"Ts": T2}, ValueError, "H must have the shape of f_hz"),
    (fxlms.fit_fir, ([10.0], [1.0], -1), {"Ts": T2}, ValueError, r"order must be an integer in \[0, 1000\]"),
    (fxlms.fit_iir, ([10.0], [1.0], -1), {"na": 1, "Ts": T2}, ValueError, r"nb and na must be integers in \[0, 1000\]"),
    (fxlms.convergence_time_s, ([1.0, 0.5], T2, 1.5), {}, ValueError, "level must lie in \\(0, 1\\)"),
    (fxlms.growth_steps, ([1.0, NAN],), {}, ValueError, "eps_norm must contain only finite"),
    (bias.expected_autocorrelation, (experiment.MODE1, -1), {}, ValueError, r"lags must be an integer in \[0, 1000000\]"),
    (bias.simulate_open_loop, (experiment.MODE1, 100), {"settle": 200}, ValueError, "settle must be an integer in"),
    (bias.mode_for_lambda_star, (1.5, experiment.MODE1, 0), {}, ValueError, "lam must lie in"),
    (bias.mode_for_lambda_star, (-0.4, experiment.MODE1, 0), {"bracket_hz": (8000.0, 7000.0)}, ValueError,
     "bracket_hz must be increasing"),
    # bias (the closed-loop bias study)
    (bias.tone_set, (7500.0, 1000.0, 30.0), {}, ValueError, "width_hz must be a whole multiple"),
    (bias.scaled_noise, (-1.0,), {}, ValueError, "scale must be >= 0"),
    (bias.bias_hz, (experiment.MODE1, 2), {}, ValueError, "mode_index must be in"),
    (bias.estimate_curve_hz, (experiment.MODE1, 0, [NAN]), {}, ValueError, "modes_hz must contain only finite"),
    (bias.noise_alone, (experiment.Scenario(ONE, ([1.0], [1.0]), noise=experiment.NO_NOISE),), {}, ValueError,
     "scenario.noise must have a nonzero"),
    (experiment.estimate, ("drive", [7000.0], ([1.0], [1.0])), {}, ValueError, "loop must be an adaptive_servo.Loop"),
    (ieej.modes, ("cold",), {}, ValueError, "case must be one of"),
    (ieej.continuous_plant, ("cold",), {}, ValueError, "case must be one of"),
    (ieej.vcm_plant, ("RT", -1.0), {}, ValueError, "Ts must be > 0"),
    (ieej.vcm_controller, (), {"crossover_hz": 2e4}, ValueError, "crossover_hz must lie in"),
    (ieej.loop, ("cold",), {}, ValueError, "case must be one of"),
    (fxlms.classify, ([0.1, 0.2], [0.0]), {}, ValueError, "final_error and max_growth must have one shape"),
    (population.from_modal_sum, ([[5000.0]], [[0.02]], [[1.0]]), {"rigid_gain": NAN, "Ts": 1e-4}, ValueError,
     "rigid_gain must contain only finite"),
    (population.from_product, ([[7000.0]], [[1.5]], 1.0), {"Ts": 1e-4}, ValueError, "damping in \\(0, 1\\)"),
    (population.response, (population.from_product([[7000.0]], [[0.03]], 1.0, Ts=1e-4), [NAN]), {},
     ValueError, "f_hz must contain only finite"),
    (population.series_with_filters, (hdd.controller(), [[1.0, NAN, 1.0]], [[1.0, 0.0, 0.0]]), {"n": 1},
     ValueError, "b must contain only finite"),
    (population.closed_loop_radius, (population.from_product([[7000.0]], [[0.03]], 1.0, Ts=1e-4),
                                     (np.eye(2),) * 4), {}, ValueError, "controller must be a SISO"),
    (population.closed_loop, ((np.eye(2), np.ones(2), np.ones(2)), hdd.controller()), {},
     ValueError, "plant_arrays must be A"),
    (population.spectral_radius, (np.full((1, 2, 2), NAN),), {}, ValueError, "M must be a finite"),
    (population.schur_stable, (np.full((1, 2, 2), NAN),), {}, ValueError, "M must be a finite"),
    (fxlms.relative_rms, ([1.0, 2.0], [1.0]), {}, ValueError, "H must have the shape of reference"),
    (fxlms.fit_candidates, ([1.0, 2.0], [1.0, 1.0], 1 / 600), {}, ValueError,
     "f_lo_hz must leave at least 3 points"),
    # rare (importance sampling of rare failures) and scale (chunked fleets)
    (rare.Population, (), {"spread": -0.01}, ValueError, "spread must lie in"),
    (rare.Population, (), {"screen": 0.12}, ValueError, "above the Nyquist frequency"),
    (rare.Mixture, ((RARE_POP,), (0.5,), np.zeros((1, 2)), np.eye(2)[None], np.array([0.4])), {},
     ValueError, "sum\\(alphas\\) \\+ sum\\(betas\\) must be 1"),
    (rare.widened, (RARE_POP, 0.5), {}, ValueError, "factor must lie in"),
    (rare.cross_entropy_fit, (RARE_X, np.ones(3), np.ones(4, bool)), {"floor_sd": [0.01, 0.01]}, ValueError,
     "w and fail must have shape"),
    (rare.cross_entropy_fit, (RARE_X, np.ones(4), np.zeros(4, bool)), {"floor_sd": [0.01, 0.01]}, ValueError,
     "fail must mark at least 2 points"),
    (rare.rate_estimate, (np.ones(4), np.ones(3, bool)), {}, ValueError, "fail must have the shape of w"),
    (rare.rate_estimate, (-np.ones(4), np.ones(4, bool)), {}, ValueError, "w must be >= 0"),
    (rare.paper1_strategies, (fleet.draw(2).plants(), hdd.controller(Ts=1e-4)), {}, ValueError,
     "controller.dt must equal"),
    (rare.failures, (RARE_POP, np.ones((3, 4)), [100.0]), {}, ValueError, "x must have shape \\(n, 5\\)"),
    (rare.proposal_from_pilot, (rare.widened(RARE_POP), RARE_X, {"s": {"unstable": np.zeros(4, bool)}}), {"populations": (RARE_POP,)}, ValueError, "the pilot found no event"),
    (rare.grid_hz, (5,), {}, ValueError, "n_low must be an integer in \\[10, "),
    (scale.chunk_flags, (RARE_POP, 0, np.random.SeedSequence(0)), {"f_hz": [100.0]}, ValueError, "size must be an integer in \\[1, "),
    (scale.flags, (RARE_POP, 0), {}, ValueError, "n must be an integer in \\[1, "),
    (scale.counts, (RARE_POP, 10), {"chunk": 0}, ValueError, "chunk must be an integer in \\[1, "),
    (scale.local_client, (0,), {}, ValueError, "workers must be an integer in \\[1, "),
    # report
    (report.table, (("a", "b"), [(1.0, 2.0)]), {"formats": (".1f",)}, ValueError, "formats must give one entry per column"),
    (report.Comparison, ("x", "s", 1.0, 1.0, 0.1), {"expect": "perhaps"}, ValueError, "expect must be 'agree' or 'differ'"),
]

# Public names that take no user numbers (systems, results of other functions, strings) or
# only draw: each with the reason it has no bad-input row.
EXEMPT = {
    "margins.is_stable": "takes a control system; nothing numeric to validate",
    "margins.closed_loop_stable": "takes a control system",
    "lti.ss_arrays": "converts a control system",
    "fxlms.tf_coefficients": "converts a control system",
    "fxlms.ideal_filter": "takes control systems; raises for an unstable inverse (tested in test_fxlms)",
    "experiment.printed_bpf": "takes a dictionary of printed constants from paper.py",
    "experiment.noise_to_pes": "takes a Noise record and a Generator; used by simulate",
    "experiment.tone_amplitudes": "takes a Scenario",
    "experiment.predicted_lambda_star": "takes a Scenario",
    "experiment.corrected_estimate_hz": "takes a Run returned by simulate",
    "report.cell": "formats any value as text",
    "report.glue": "stores any value for the prose (its name is checked, tested in test_report)",
    "report.comparison_table": "formats Comparison and Finding rows (tested in test_report)",
    "bias.lambda_star_parts": "takes a Scenario; mode_index checked in test_experiment",
    "experiment.settle_samples": "takes a Loop (validated by Loop itself)",
    "correction.corrected_from_pes": "takes a Loop and the PES of estimate(); tones_hz checked by tone_responses",
    "report.assert_all": "checks Comparison rows (tested in test_report)",
    "report.record": "writes Comparison rows when the build asks (tested in test_report)",
    "ieej.benchmark_vcm_controller": "takes no arguments (published matrices)",
    "experiment.closed_loop_pes": "takes a Loop (validated by Loop) and signals checked by lti.simulate",
    "population.state_space": "takes ModalPlants, validated when they are built",
    "bias.estimate_hz": "takes a Scenario (its lambda* from bias.expected_autocorrelation)",
    "hdd.paper_loop": "passes its arguments to plant and controller (their cases cover them)",
    **PRESENTATION,
    "scale.main": "the command line; its numbers go to rare.Population and scale.counts",
}


def _public_name(func):
    """module.name as a reader calls it: adaptive_servo.fxlms.floquet.x is fxlms.x."""
    parts = func.__module__.split(".")
    short = "fxlms" if parts[1:2] == ["fxlms"] else parts[-1]
    return f"{short}.{func.__name__}"


@pytest.mark.parametrize("func, args, kwargs, exc, fragment", CASES,
                         ids=[f"{_public_name(c[0])}-{i}" for i, c in enumerate(CASES)])
def test_bad_input_raises_a_clear_error(func, args, kwargs, exc, fragment):
    with pytest.raises(exc, match=fragment):
        func(*args, **kwargs)


def _public_functions():
    for module in (hdd, lti, margins, actuator, batched, notch, estimator, theorem, experiment, fleet, fxlms,
                   report, plotting, ieej, bias, correction, tracking, population, rare, scale):
        short = module.__name__.split(".")[-1]
        for name, obj in vars(module).items():
            if name.startswith("_") or not callable(obj) or inspect.isclass(obj) and name != "Comparison":
                continue
            home = getattr(obj, "__module__", None) or ""
            if home != module.__name__ and not home.startswith(module.__name__ + "."):
                continue
            yield f"{short}.{name}"


def test_every_public_function_has_a_bad_input_case_or_a_reason():
    covered = {_public_name(c[0]) for c in CASES}
    missing = sorted(set(_public_functions()) - covered - set(EXEMPT))
    assert not missing, f"public functions without a bad-input case: {missing}"


def test_every_public_function_has_a_docstring():
    undocumented = []
    for qual in _public_functions():
        module_name, name = qual.split(".")
        modules = (hdd, lti, margins, actuator, batched, notch, estimator, theorem, experiment, fleet, fxlms,
                   report, plotting, ieej,
                   bias, correction, tracking, population, rare, scale)
        obj = getattr({m.__name__.split(".")[-1]: m for m in modules}[module_name], name)
        if not (obj.__doc__ or "").strip():
            undocumented.append(qual)
    assert not undocumented, f"public functions without a docstring: {undocumented}"
