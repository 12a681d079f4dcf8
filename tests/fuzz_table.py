"""The fuzz campaign's table (issue 16): for every public function a valid call
(``base``: keyword arguments; the others keep their defaults), the kind of every
parameter and a cost (a costly function gets every cost-th case).  The kinds and the
runner are in tests/fuzz_cases.py."""

import copy
import functools

import numpy as np

from adaptive_servo import (actuator, batched, margins, experiment, fleet, fxlms, hdd, notch, paper, population,
                            report)

TS = paper.TS
T2 = 1.0 / paper.FX_SAMPLING_HZ


# --- valid objects the base calls share (built once, on first use) ----------------------

@functools.cache
def obj(name):
    """Shared valid inputs, by name (systems, scenarios, signals)."""
    k = np.arange(400)
    make = {
        "X": lambda: np.cos(0.7 * k) + 0.3 * np.sin(0.31 * k),
        "L": lambda: hdd.open_loop(),
        "loop": lambda: hdd.paper_loop(),
        "ctrl": lambda: hdd.controller(),
        "GU": lambda: fxlms.plant()[0],
        "GD": lambda: fxlms.plant()[1],
        "GB": lambda: fxlms.filter_model(0.5, 40.0),
        "act": lambda: hdd.actuator(),
        "plants": lambda: fleet.draw(2).plants(),
        "modal": lambda: population.from_product([[7400.0, 10050.0]], [[0.03, 0.03]],
                                                 paper.KA, Ts=TS, Td=paper.TD),
        "D": lambda: np.cos(2 * np.pi * 48.0 * T2 * np.arange(300)),
        "V": lambda: np.sin(2 * np.pi * 48.0 * T2 * np.arange(300)),
        "metrics": lambda: fleet.LoopMetrics(np.ones(2), np.full(2, 40.0), np.full(2, 6.0),
                                             np.ones((2, 2)), np.ones(2, bool)),
        "run": lambda: experiment.simulate(experiment.MODE1, n=4000, settle=500),
        "pes": lambda: experiment.estimate(hdd.paper_loop(), experiment.MODE1.tones_hz,
                                           experiment.MODE1.bpf, n=4000).pes,
        "notch": lambda: notch.design(7400.0, TS, -20.0, 0.3),
        "rows": lambda: [report.Comparison("x", "s", 1.0, 1.0, 0.1)],
        "eps": lambda: np.geomspace(1.0, 1e-3, 60),
        "fleet": lambda: fleet.draw(2),
        # Scenario refuses it when built, so it is forced into a frozen one afterwards:
        # the functions that take a scenario must still not trust its fields
        "tone_above_nyquist": lambda: _forced(experiment.MODE1, "tones_hz",
                                              np.array([7000.0, 0.6 / TS])),
        # gain 8 before the plant: the paper's loop with its gain margin exceeded
        "unstable": lambda: hdd.paper_loop(notches=[([8.0], [1.0])]),
    }
    return make[name]()


def _forced(frozen, field, value):
    """A copy of a frozen dataclass with one field set past its own check."""
    out = copy.copy(frozen)
    object.__setattr__(out, field, value)
    return out


# --- the table: every public function, a valid call and its parameters' kinds -----------

def _spec(base, kinds, cost=1):
    return {"base": base, "kinds": kinds, "cost": cost}


MODES = ((7400.0, 0.03), (10050.0, 0.03))
FREQS = np.array([100.0, 1000.0, 7400.0])
AMPS = np.array([1.0, 0.5])
TONES = np.array([7000.0, 7200.0])
F12 = dict(f1_hz=np.array([7400.0, 7300.0]), f2_hz=np.array([10050.0, 10000.0]),
           xi1=0.03, xi2=0.03)
K12 = dict(f1_hz="parr", f2_hz="parr", xi1="parr", xi2="parr")
SAMPLING = dict(Ka="pos", Ts="pos", Td="delay")
BPF = experiment.MODE1.bpf

SPEC = {
    # margins, batched, the default systems and the one (b, a) -> system conversion
    "margins.margins": _spec(lambda: dict(L=obj("L")), dict(L="sys", f_min_hz="pos"), cost=3),
    "margins.gain_crossovers_hz": _spec(lambda: dict(loop=obj("L")),
                                        dict(loop="sys", f_min_hz="pos"), cost=3),
    "actuator.continuous": _spec(lambda: dict(f_hz=[[7400.0, 10050.0]], damping=[[0.03, 0.03]],
                                              Ka=paper.KA), dict(f_hz="arr", damping="arr", Ka="pos")),
    "actuator.zoh_with_delay": _spec(lambda: dict(A=np.array([[[0.0, 1.0], [0.0, 0.0]]]),
                                                  B=np.array([[[0.0], [1.0]]]), Ts=TS, Td=1e-5),
                                     dict(A="arr", B="arr", Ts="pos", Td="delay")),
    "actuator.sampled": _spec(lambda: dict(f_hz=[[7400.0, 10050.0]], damping=[[0.03, 0.03]],
                                           Ka=paper.KA, Ts=TS, Td=paper.TD),
                              dict(f_hz="arr", damping="arr", **SAMPLING)),
    "hdd.default_controller": _spec(lambda: {}, dict(Ts="pos")),
    "hdd.default_plant": _spec(lambda: {}, dict(modes="pairs", Ts="pos")),
    "lti.filter_system": _spec(lambda: dict(b=[1.0, -1.2, 1.0], a=[1.0, -1.0, 0.5], Ts=TS),
                               dict(b="arr", a="arr", Ts="pos")),
    "notch.coefficients_61": _spec(lambda: dict(lam=0.4, depth=0.1, xi=0.3),
                                   dict(lam="lam", depth="unit", xi="pos")),
    "notch.depth_factor": _spec(lambda: dict(depth_db=-20.0), dict(depth_db="real")),
    "correction.parabolic_offset": _spec(lambda: dict(y_left=1.0, y_mid=2.0, y_right=1.5),
                                         dict(y_left="real", y_mid="real", y_right="real")),
    "batched.sampled_plant": _spec(lambda: dict(F12, Ka=paper.KA, Ts=TS, Td=paper.TD),
                                   dict(K12, **SAMPLING)),
    "batched.check_sampling": _spec(lambda: dict(Ka=paper.KA, Ts=TS, Td=paper.TD), SAMPLING),
    "batched.check_mode_arrays": _spec(lambda: dict(F12, Ts=TS), dict(K12, Ts="pos")),
    "population.check_controller": _spec(lambda: dict(controller=obj("ctrl"), Ts=TS),
                                         dict(controller="sys", Ts="pos")),
    # hdd
    "hdd.actuator": _spec(lambda: {}, dict(modes="pairs", Ka="pos")),
    "hdd.blended_eq2": _spec(lambda: dict(c=0.5), dict(c="nonneg", **SAMPLING)),
    "margins.closed_loop_stable": _spec(lambda: dict(loop=obj("L")), dict(loop="sys")),
    "hdd.controller": _spec(lambda: {}, dict(estimator_gains="arr", feedback_gains="arr",
                                             estimator_model="choice", **SAMPLING), cost=2),
    "margins.crossover_hz": _spec(lambda: dict(loop=obj("L")), dict(loop="sys", f_min_hz="pos"), cost=3),
    "hdd.delay_matrices": _spec(lambda: dict(sys=obj("act"), Ts=TS, Td=paper.TD),
                                dict(sys="csys", Ts="pos", Td="delay")),
    "hdd.discretize_with_delay": _spec(lambda: dict(sys=obj("act"), Ts=TS, Td=paper.TD),
                                       dict(sys="csys", Ts="pos", Td="delay")),
    "hdd.estimator_poles": _spec(lambda: {}, dict(estimator_gains="arr", Ka="pos", Ts="pos")),
    "hdd.excitation_to_pes": _spec(lambda: {}, dict(modes="pairs", notches="filters",
                                                    estimator_gains="arr",
                                                    feedback_gains="arr", **SAMPLING), cost=10),
    "hdd.fit_gain_and_delay": _spec(lambda: dict(target_crossover_hz=1270.0, target_pm_deg=33.6,
                                                 iterations=2),
                                    dict(target_crossover_hz="freq", target_pm_deg="real",
                                         modes="pairs", gain_range="rng",
                                         delay_range="rng", iterations="size"), cost=20),
    "margins.gain_margin_db": _spec(lambda: dict(loop=obj("L")), dict(loop="sys", f_min_hz="pos"), cost=3),
    "margins.is_stable": _spec(lambda: dict(sys=obj("L")), dict(sys="msys")),
    "hdd.open_loop": _spec(lambda: {}, dict(modes="pairs", notches="filters",
                                            estimator_gains="arr", feedback_gains="arr",
                                            **SAMPLING), cost=10),
    "hdd.paper_loop": _spec(lambda: {}, dict(modes="pairs", notches="filters",
                                             estimator_gains="arr", feedback_gains="arr",
                                             estimator_model="choice", **SAMPLING), cost=10),
    "hdd.peak_gain_db": _spec(lambda: dict(loop=obj("L"), f_lo_hz=5000.0, f_hi_hz=9000.0),
                              dict(loop="sys", f_lo_hz="freq", f_hi_hz="freq", n="size")),
    "hdd.perturbed_loop": _spec(lambda: {}, dict(gain="pos", extra_delay="real",
                                                 modes="pairs", ctrl="sys2", notches="filters"), cost=4),
    "margins.phase_crossovers_hz": _spec(lambda: dict(loop=obj("L")),
                                     dict(loop="sys", f_min_hz="pos"), cost=3),
    "margins.phase_margin_deg": _spec(lambda: dict(loop=obj("L")), dict(loop="sys", f_min_hz="pos"), cost=3),
    "hdd.plant": _spec(lambda: {}, dict(modes="pairs", **SAMPLING)),
    "hdd.printed_eq2": _spec(lambda: {}, dict(SAMPLING)),
    "hdd.regulator_poles": _spec(lambda: {}, dict(feedback_gains="arr", **SAMPLING), cost=2),
    "hdd.rigid_body_with_bias": _spec(lambda: {}, dict(Ka="pos")),
    "hdd.subresonant_gain": _spec(lambda: dict(f_hz=1000.0), dict(f_hz="pos", modes="pairs")),
    # lti
    "lti.filter_response": _spec(lambda: dict(b=[1.0, -1.2, 1.0], a=[1.0, -1.0, 0.5],
                                              f_hz=FREQS, Ts=TS),
                                 dict(b="arr", a="arr", f_hz="arr", Ts="pos")),
    "lti.response_hz": _spec(lambda: dict(sys=obj("L"), f_hz=FREQS), dict(sys="sys", f_hz="arr")),
    "lti.sampling_period": _spec(lambda: dict(sys=obj("L")), dict(sys="msys")),
    "lti.shared_dt": _spec(lambda: dict(Gu=obj("GU"), Gd=obj("GD")), dict(Gu="sys", Gd="sys2")),
    "lti.simulate": _spec(lambda: dict(sys=obj("L"), u=obj("X")), dict(sys="sys", u="arr")),
    "lti.ss_arrays": _spec(lambda: dict(sys=obj("L")), dict(sys="sys")),
    "lti.zoh": _spec(lambda: dict(sys=obj("act"), Ts=TS), dict(sys="csys", Ts="pos")),
    # notch
    "notch.band_edges_hz": _spec(lambda: dict(f_hz=7400.0, Ts=TS, depth_db=-20.0, xi=0.3),
                                 dict(f_hz="freq", Ts="pos", depth_db="real", xi="pos",
                                      level_db="real")),
    "notch.continuous": _spec(lambda: dict(f_hz=7400.0, depth_db=-20.0, xi=0.3),
                              dict(f_hz="pos", depth_db="real", xi="pos")),
    "notch.design": _spec(lambda: dict(f_hz=7400.0, Ts=TS, depth_db=-20.0, xi=0.3),
                          dict(f_hz="freq", Ts="pos", depth_db="real", xi="pos")),
    "notch.from_lambda": _spec(lambda: dict(lam=0.4, Ts=TS, depth_db=-20.0, xi=0.3),
                               dict(lam="lam", Ts="pos", depth_db="real", xi="pos")),
    "notch.phase_loss_deg": _spec(lambda: dict(b=obj("notch")[0], a=obj("notch")[1],
                                               f_hz=1000.0, Ts=TS),
                                  dict(b="arr", a="arr", f_hz="nonneg", Ts="pos")),
    "notch.prewarped_omega": _spec(lambda: dict(f_hz=7400.0, Ts=TS), dict(f_hz="freq", Ts="pos")),
    "notch.width_hz": _spec(lambda: dict(b=obj("notch")[0], a=obj("notch")[1], Ts=TS),
                            dict(b="arr", a="arr", Ts="pos", level_db="real", n="size")),
    "notch.xi_from_coefficients": _spec(lambda: dict(lam=0.4, beta2=0.5),
                                        dict(lam="lam", beta2="lam")),
    "notch.xi_to_cover": _spec(lambda: dict(f_hz=7400.0, Ts=TS, depth_db=-20.0, f_lo_hz=7000.0,
                                            f_hi_hz=7800.0),
                               dict(f_hz="freq", Ts="pos", depth_db="real", f_lo_hz="freq",
                                    f_hi_hz="freq", level_db="real")),
    # estimator
    "estimator.autocorrelation": _spec(lambda: dict(x=obj("X")), dict(x="arr", max_lag="count")),
    "estimator.bandpass": _spec(lambda: dict(fc_hz=7400.0, r=0.6, Ts=TS),
                                dict(fc_hz="freq", r="unit", Ts="pos")),
    "estimator.bandpass_gain": _spec(lambda: dict(fc_hz=7400.0, r=0.6, Ts=TS),
                                     dict(fc_hz="freq", r="unit", Ts="pos")),
    "estimator.cost": _spec(lambda: dict(lam=0.3, R=[1.0, 0.5, 0.1]), dict(lam="lamc", R="arr")),
    "estimator.excitation": _spec(lambda: dict(tones_hz=TONES, Ts=TS, n=50),
                                  dict(tones_hz="tones", Ts="pos", n="size", phases="arr",
                                       amplitude="parr")),     # one a, or one a_i per tone
    "estimator.fir_filter": _spec(lambda: dict(lam=0.3), dict(lam="lamc")),
    "estimator.fir_output": _spec(lambda: dict(x=obj("X"), lam=0.3), dict(x="arr", lam="lamc")),
    "estimator.frequency_hz": _spec(lambda: dict(lam=0.3, Ts=TS), dict(lam="lamc", Ts="pos")),
    "estimator.lambda_of": _spec(lambda: dict(f_hz=7400.0, Ts=TS), dict(f_hz="arr", Ts="pos")),
    "estimator.lambda_star": _spec(lambda: dict(x=obj("X")), dict(x="arr")),
    "estimator.lambda_star_from_tones": _spec(lambda: dict(amplitudes=AMPS, tones_hz=TONES, Ts=TS),
                                              dict(amplitudes="arr", tones_hz="tones", Ts="pos")),
    "estimator.lms": _spec(lambda: dict(x=obj("X"), mu=1e-3),
                           dict(x="arr", mu="parr", lam0="lamc", every="size",
                                final_only="flag", out="skip")),
    "estimator.theorem1_step_limit": _spec(lambda: dict(x=obj("X")), dict(x="arr")),
    # theorem
    "theorem.best_h": _spec(lambda: dict(x=obj("X"), mu=1e-2),
                            dict(x="arr", mu="pos", lam_star="lamc", h_values="skip"), cost=4),
    "theorem.window_assumptions": _spec(lambda: dict(x=obj("X")),
                                        dict(x="arr", lam_star="lamc", h_values="skip"),
                                        cost=4),
    "theorem.bound": _spec(lambda: dict(mu=1e-3, M=1.0, delta=1.0, h=10),
                           dict(mu="parr", M="nonneg", delta="pos", h="pos")),
    "theorem.bound_derivative": _spec(lambda: dict(mu=1e-3, M=1.0, delta=1.0, h=10),
                                      dict(mu="parr", M="nonneg", delta="pos", h="pos")),
    "theorem.bound_infimum": _spec(lambda: dict(x=obj("X")),
                                   dict(x="arr", lam_star="lamc", h_values="skip"), cost=4),
    "theorem.bound_limit": _spec(lambda: dict(M=1.0, delta=1.0, h=10),
                                 dict(M="nonneg", delta="pos", h="pos")),
    "theorem.contraction_exponent": _spec(lambda: dict(x=obj("X"), mu=1e-2),
                                          dict(x="arr", mu="pos")),
    "theorem.error_recursion": _spec(lambda: dict(x=obj("X"), mu=1e-2, e0=0.1, lam_star=0.2),
                                     dict(x="arr", mu="pos", e0="real", lam_star="lamc")),
    "theorem.excitation_level": _spec(lambda: dict(x=obj("X"), h=10), dict(x="arr", h="size")),
    "theorem.excursion_threshold": _spec(lambda: dict(x=obj("X"), mus=[1e-3, 1e-2]),
                                         dict(x="arr", mus="parr", lam_star="lamc",
                                              limit="pos")),
    "theorem.m_bound": _spec(lambda: dict(x=obj("X"), lam_star=0.2), dict(x="arr", lam_star="lamc")),
    "theorem.measure": _spec(lambda: dict(x=obj("X"), h=10),
                             dict(x="arr", h="size", lam_star="lamc")),
    "theorem.q": _spec(lambda: dict(x=obj("X"), lam_star=0.2), dict(x="arr", lam_star="lamc")),
    "theorem.transient_gain": _spec(lambda: dict(x=obj("X"), mu=1e-2), dict(x="arr", mu="pos")),
    "theorem.ultimate_error": _spec(lambda: dict(x=obj("X"), mu=1e-2),
                                    dict(x="arr", mu="pos", lam_star="lamc", lam0="lamc",
                                         every="size")),
    "theorem.y_star_bound": _spec(lambda: dict(amplitudes=AMPS, tones_hz=TONES, f_r_hz=7400.0,
                                               Ts=TS),
                                  dict(amplitudes="arr", tones_hz="tones", f_r_hz="freq",
                                       Ts="pos")),
    "theorem.y_star_bound_exact": _spec(lambda: dict(amplitudes=AMPS, tones_hz=TONES,
                                                     lam_star=0.2, Ts=TS),
                                        dict(amplitudes="arr", tones_hz="tones", lam_star="lamc",
                                             Ts="pos")),
    # tracking
    "tracking.fft_peak_track": _spec(lambda: dict(x=obj("X"), Ts=TS, n_fft=64, hop=100,
                                                  f_lo_hz=1000.0, f_hi_hz=5000.0),
                                     dict(x="arr", Ts="pos", n_fft="size", hop="size",
                                          f_lo_hz="nonneg", f_hi_hz="freqn")),
}

MODE1 = experiment.MODE1
SPEC |= {
    # experiment, correction, bias (paper 1's experiment)
    "experiment.closed_loop_pes": _spec(lambda: dict(loop=obj("loop"), excitation=obj("X")),
                                        dict(loop="loop", excitation="arr",
                                             output_noise="arr")),
    "experiment.estimate": _spec(lambda: dict(loop=obj("loop"), tones_hz=MODE1.tones_hz,
                                              bpf=BPF, n=2000),
                                 dict(loop="loop", tones_hz="tones", bpf="filters", n="size",
                                      seed="seed", amplitude="pos", noise="noise",
                                      mu="pos", settle="count"), cost=8),
    "experiment.noise_to_pes": _spec(lambda: dict(noise=experiment.Noise(), n=100, Ts=TS,
                                                  rng=np.random.default_rng(0)),
                                     dict(noise="noise", n="size", Ts="pos", rng="gen")),
    "experiment.predicted_lambda_star": _spec(lambda: dict(scenario=MODE1),
                                              dict(scenario="scenario"), cost=4),
    "experiment.printed_bpf": _spec(lambda: dict(spec=paper.BPF_MODE1), dict(spec="opaque")),
    "experiment.settle_samples": _spec(lambda: dict(loop=obj("loop"), n=4000),
                                       dict(loop="loop", n="size")),
    "experiment.simulate": _spec(lambda: dict(scenario=MODE1, n=2000, settle=200),
                                 dict(scenario="scenario", n="size", seed="seed",
                                      settle="count", amplitude="pos"), cost=8),
    "experiment.simulate_drift": _spec(lambda: dict(scenario=MODE1, f1_hz=np.full(1000, 7400.0),
                                                    f2_hz=np.full(1000, 10050.0)),
                                       dict(scenario="scenario", f1_hz="parr", f2_hz="parr",
                                            block="size", seed="seed", amplitude="pos"),
                                       cost=10),
    "experiment.tone_amplitudes": _spec(lambda: dict(scenario=MODE1),
                                        dict(scenario="scenario", amplitude="pos"), cost=4),
    "experiment.corrected_estimate_hz": _spec(lambda: dict(run=obj("run"), scenario=MODE1),
                                              dict(run="opaque", scenario="scenario",
                                                   amplitude="pos"), cost=16),
    "correction.corrected_from_pes": _spec(lambda: dict(loop=obj("loop"), pes=obj("pes"),
                                                        tones_hz=MODE1.tones_hz),
                                           dict(loop="loop", pes="arr", tones_hz="tones",
                                                amplitude="pos", start="count",
                                                with_interior="flag"), cost=16),
    "correction.open_loop_from_closed": _spec(lambda: dict(T_tones=np.array([0.5 + 0.1j, 0.2j]),
                                                           C_tones=np.array([1.0 + 1j, 2.0])),
                                              dict(T_tones="carr", C_tones="carr")),
    "correction.mode_peak": _spec(lambda: dict(tones_hz=np.arange(7000.0, 7201.0, 50.0),
                                               plant_tones=np.array([1, 2, 3, 2, 1]) * (1 + 1j)),
                                  dict(tones_hz="arr", plant_tones="carr", rigid="carr",
                                       warn="flag")),
    "correction.parabolic_peak": _spec(lambda: dict(grid=np.arange(5.0),
                                                    y=np.array([0.0, 1.0, 3.0, 2.0, 0.5])),
                                       dict(grid="arr", y="arr")),
    "correction.tone_responses": _spec(lambda: dict(record=obj("X"), tones_hz=TONES, Ts=TS),
                                       dict(record="arr", tones_hz="tones", Ts="pos",
                                            amplitude="pos")),
    "bias.bias_hz": _spec(lambda: dict(scenario=MODE1),
                          dict(scenario="scenario", mode_index="count", noise="flag"), cost=10),
    "bias.estimate_curve_hz": _spec(lambda: dict(scenario=MODE1, mode_index=0,
                                                 modes_hz=[7400.0], noise=False),
                                    dict(scenario="scenario", mode_index="count", modes_hz="barr",
                                         noise="flag"), cost=8),
    "bias.estimate_hz": _spec(lambda: dict(scenario=MODE1, noise=False),
                              dict(scenario="scenario", noise="flag"), cost=4),
    "bias.expected_autocorrelation": _spec(lambda: dict(scenario=MODE1, grid=1024),
                                           dict(scenario="scenario", lags="count",
                                                amplitude="nonneg", noise="flag", grid="size"),
                                           cost=2),
    "bias.lambda_star_parts": _spec(lambda: dict(scenario=MODE1, mode_index=0),
                                    dict(scenario="scenario", mode_index="count"), cost=4),
    "bias.mode_for_lambda_star": _spec(lambda: dict(lam=-0.4, scenario=MODE1, mode_index=0,
                                                    noise=False),
                                       dict(lam="lamn", scenario="scenario", mode_index="count",
                                            damping="pos", noise="flag", bracket_hz="parr"),
                                       cost=20),
    "bias.noise_alone": _spec(lambda: dict(scenario=MODE1), dict(scenario="scenario"), cost=4),
    "bias.scaled_noise": _spec(lambda: dict(scale=0.5), dict(scale="nonneg", noise="noise")),
    "bias.simulate_open_loop": _spec(lambda: dict(scenario=MODE1, n=2000, settle=200),
                                     dict(scenario="scenario", n="size", settle="count",
                                          amplitude="pos"), cost=4),
    "bias.tone_set": _spec(lambda: dict(center_hz=7500.0, width_hz=1000.0, spacing_hz=50.0),
                           dict(center_hz="pos", width_hz="pos", spacing_hz="pos")),
    # fleet and population
    "fleet.drive_radius": _spec(lambda: dict(F12), dict(K12, notches="filters",
                                                              estimator_model="choice",
                                                              **SAMPLING), cost=6),
    "fleet.closed_loop_radii": _spec(lambda: dict(F12, strategies={"none": []}),
                                     dict(K12, strategies="opaque", estimator_model="choice",
                                          **SAMPLING), cost=6),
    "batched.closed_loop_system": _spec(lambda: dict(F12), dict(K12, notches="filters",
                                                              estimator_model="choice",
                                                              controller="sys2", **SAMPLING),
                                      cost=6),
    "fleet.controller_response": _spec(lambda: dict(f_hz=FREQS),
                                       dict(f_hz="arr", Ts="pos", Td="delay",
                                            estimator_model="choice"), cost=3),
    "fleet.draw": _spec(lambda: dict(n=3), dict(n="size", seed="seed", spread="nonneg",
                                                temp_range_c="arr", temp_coeff="real",
                                                damping="parr", nominal_hz="parr",
                                                ref_temp_c="real")),
    "fleet.evaluate": _spec(lambda: dict(plants=obj("plants"), controller=obj("ctrl"),
                                         strategies={"none": []}, f_hz=np.linspace(50, 2e4, 64)),
                            dict(plants="plants", controller="sys2", strategies="opaque",
                                 f_hz="grid", chunk="size", radius="flag"), cost=4),
    "fleet.fixed_notches": _spec(lambda: dict(n=2, f_hz=7400.0, xi=0.3),
                                 dict(n="size", f_hz="freq", xi="pos", depth_db="real",
                                      Ts="pos")),
    "margins.grid_margins": _spec(lambda: dict(L=np.array([[3.0, 0.5 - 0.5j, -0.2 + 0.01j,
                                                          -0.1 - 0.01j]]),
                                             f_hz=np.array([10.0, 100.0, 1000.0, 2000.0])),
                                dict(L="carr", f_hz="grid")),
    "fleet.margin_loss": _spec(lambda: dict(metrics=obj("metrics")),
                               dict(metrics="opaque", gm_min_db="nonneg", pm_min_deg="nonneg")),
    "fleet.notches_from_lambda": _spec(lambda: dict(lam=[0.3, 0.4]),
                                       dict(lam="arr", depth_db="real", xi="pos", Ts="pos")),
    "batched.plant_response": _spec(lambda: dict(F12, f_hz=FREQS), dict(K12, f_hz="arr",
                                                                      **SAMPLING), cost=2),
    "fleet.tone_estimates": _spec(lambda: dict(plants=obj("plants"), controller=obj("ctrl"),
                                               tones_hz=MODE1.tones_hz, bpf=BPF),
                                  dict(plants="plants", controller="sys2", tones_hz="tones",
                                       bpf="filters"), cost=2),
    "batched.with_notches": _spec(lambda: dict(controller=obj("ctrl"), notches=[obj("notch")], n=2),
                                dict(controller="sys", notches="filters", n="size")),
    "population.closed_loop": _spec(lambda: dict(plant_arrays=population.state_space(obj("modal")),
                                                 controller=obj("ctrl")),
                                    dict(plant_arrays="opaque", controller="sys")),
    "population.closed_loop_radius": _spec(lambda: dict(plants=obj("modal"),
                                                        controller=obj("ctrl")),
                                           dict(plants="plants", controller="sys2")),
    "population.from_modal_sum": _spec(lambda: dict(f_hz=[[5000.0]], damping=[[0.02]],
                                                    gain=[[1.0]], rigid_gain=1.0, Ts=TS),
                                       dict(f_hz="parr", damping="parr", gain="arr",
                                            rigid_gain="arr", Ts="pos", Td="delay")),
    "population.from_product": _spec(lambda: dict(f_hz=[[7400.0, 10050.0]],
                                                  damping=[[0.03, 0.03]], Ka=paper.KA, Ts=TS),
                                     dict(f_hz="parr", damping="parr", **SAMPLING)),
    "population.response": _spec(lambda: dict(plants=obj("modal"), f_hz=FREQS),
                                 dict(plants="plants", f_hz="arr")),
    "population.series_with_filters": _spec(lambda: dict(controller=obj("ctrl"),
                                                         b=[[1.0, -1.2, 1.0]],
                                                         a=[[1.0, -1.0, 0.5]], n=1),
                                            dict(controller="sys", b="arr", a="arr",
                                                 n="size")),
    "population.schur_stable": _spec(lambda: dict(M=np.full((1, 2, 2), 0.3)),
                                  dict(M="arr")),
    "population.spectral_radius": _spec(lambda: dict(M=np.full((1, 2, 2), 0.3)),
                                        dict(M="arr")),
    "population.state_space": _spec(lambda: dict(plants=obj("modal")), dict(plants="plants")),
    # ieej
    "ieej.benchmark_vcm_controller": _spec(lambda: {}, {}),
    "ieej.continuous_plant": _spec(lambda: {}, dict(case="choice", mode_gains="arr")),
    "ieej.loop": _spec(lambda: {}, dict(case="choice", controller="sys2", notches="filters"), cost=3),
    "ieej.modes": _spec(lambda: {}, dict(case="choice")),
    "ieej.vcm_controller": _spec(lambda: {}, dict(crossover_hz="freq", lead_ratio="pos",
                                                  integral_fraction="nonneg", rolloff_hz="freq",
                                                  Ts="pos")),
    "ieej.vcm_plant": _spec(lambda: {}, dict(case="choice", Ts="pos", mode_gains="arr")),
    # report
    "report.Comparison": _spec(lambda: dict(quantity="x", source="s", printed=1.0, ours=1.0,
                                            tol=0.1),
                               dict(quantity="skip", source="skip", printed="real", ours="num",
                                    tol="nonneg", unit="skip", relative="flag", why="skip",
                                    expect="choice", status="skip", chosen="skip")),
    "report.assert_all": _spec(lambda: dict(rows=obj("rows")), dict(rows="opaque",
                                                                   chapter="skip")),
    "report.cell": _spec(lambda: dict(value=1.0), dict(value="skip", fmt="skip")),
    "report.comparison_table": _spec(lambda: dict(rows=obj("rows")), dict(rows="opaque")),
    "report.glue": _spec(lambda: dict(name="fuzz_x", value=1.0),
                         dict(name="skip", value="skip", fmt="skip")),
    "report.record": _spec(lambda: dict(rows=obj("rows"), chapter="fuzz"),
                           dict(rows="opaque", chapter="skip")),
    "report.table": _spec(lambda: dict(columns=("a", "b"), rows=[(1.0, 2.0)]),
                          dict(columns="skip", rows="skip", formats="skip", caption="skip")),
}

from fuzz_table_fxlms import FXLMS  # noqa: E402 - it uses obj and _spec from here

SPEC |= FXLMS

from fuzz_table_rare import NOT_FUZZED_RARE, RARE  # noqa: E402 - it uses obj and _spec too

SPEC |= RARE

from fuzz_table_objects import OBJECTS, RECORDS  # noqa: E402 - classes, methods, properties

SPEC |= OBJECTS

from fuzz_table_fixed_point import FIXED_POINT, RECORDS_FIXED_POINT  # noqa: E402

SPEC |= FIXED_POINT

from fuzz_table_measured import MEASURED, RECORDS_MEASURED  # noqa: E402 - as fixed_point

SPEC |= MEASURED

# presentation only: the figure helpers (tests/test_bad_input.py exempts them too)
PRESENTATION = {
    "plotting.use_book_style": "presentation only",
    "plotting.bode_axes": "presentation only",
    "plotting.bode": "presentation only",
    "plotting.mark_frequency": "presentation only",
    "plotting.class_map": "presentation only",
    "plotting.figure_texts": "measures a Figure for the legibility check (test_figure_legibility)",
    "plotting.shown_points": "arithmetic of the legibility check (test_figure_legibility)",
}
NOT_FUZZED = dict(PRESENTATION)

NOT_FUZZED |= NOT_FUZZED_RARE
NOT_FUZZED |= RECORDS | RECORDS_FIXED_POINT | RECORDS_MEASURED
