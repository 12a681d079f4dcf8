"""The fuzz table's part for classes (their constructors, methods and properties) and
for the modules the function table does not reach (loop, explorer, explorer_figures,
diagrams), merged into fuzz_table.SPEC (issue 24).

A method or property entry names a valid instance (``self``); its parameters are fuzzed
as a function's are, and a property (no parameters) gets its valid call.  Structured bad
objects (NaN, continuous or mis-sampled systems, bad scenarios, populations, seeds and
generators) reach the constructors and the functions that take them.
"""

import functools

import matplotlib

matplotlib.use("Agg")

import control  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from fuzz_table import TS, T2, _spec, obj  # noqa: E402
from fuzz_table_rare import robj  # noqa: E402
from adaptive_servo import (Loop, bias, experiment, explorer, fleet, fxlms, hdd,  # noqa: E402
                            notch, paper, rare, report)

MODE1 = experiment.MODE1


@functools.cache
def oobj(name):
    """Shared valid instances of the object table, by name."""
    make = {
        "fleet": lambda: fleet.draw(3),
        "parts": lambda: bias.lambda_star_parts(MODE1, 0),
        "finding": lambda: report.Finding("s", "src", 1.0, low=0.0, high=2.0),
        "traj": lambda: fxlms.simulate(obj("GU"), obj("GD"), obj("D"), v=obj("V"), mu=0.1),
        "ax": lambda: plt.figure(figsize=(4, 3)).add_subplot(),
        "slider": lambda: explorer.Slider("a", (1.0, 2.0)),
        "panel": lambda: explorer.Panel((explorer.Curve(np.arange(3.0),
                                                        np.ones((2, 3))),),
                                        "x", "y", (0.0, 2.0), (0.0, 2.0)),
        "explorer": lambda: explorer.explorer("fz", [oobj("slider")], [oobj("panel")],
                                              readout=["a", "b"]),
        "unstable": lambda: Loop(hdd.plant(), hdd.controller(), [([8.0], [1.0])]),
    }
    return make[name]()


def _method(self, base, kinds, cost=1, selves=()):
    """A method or property of the instance ``self()`` (and of each of ``selves``, other
    valid instances: an unstable loop, one of TransferFunctions)."""
    return _spec(base, kinds, cost) | {"self": self, "selves": selves}


def _with_notches(notches=(((1.0, 0.5), (1.0, 0.2)),)):
    """Loop.with_notches takes its notches as positional arguments: a list is spread over
    them, anything else is passed as the one notch (Python itself refuses ``*3.0``)."""
    if isinstance(notches, (list, tuple)):
        return obj("loop").with_notches(*notches)
    return obj("loop").with_notches(notches)


NONE = lambda: {}                 # noqa: E731 - a call with every default
LOOP = lambda: obj("loop")        # noqa: E731
# other valid loops: closed-loop unstable; plant and controller as TransferFunctions
LOOPS = (lambda: obj("unstable"),
         lambda: Loop(control.tf(hdd.plant()), control.tf(hdd.controller())))

OBJECTS = {
    # core.loop
    "loop.Loop": _spec(lambda: dict(plant=hdd.plant(), controller=hdd.controller()),
                       dict(plant="sys", controller="sys2", notches="filters"), cost=2),
    "loop.Loop.Ts": _method(LOOP, NONE, {}, selves=LOOPS),
    "loop.Loop.with_notches": _spec(lambda: {}, dict(notches="filters")) | {
        "target": lambda: _with_notches},
    "loop.Loop.notch_filter": _method(LOOP, NONE, {}, selves=LOOPS),
    "loop.Loop.open_loop": _method(LOOP, NONE, {}, selves=LOOPS),
    "loop.Loop.sensitivity": _method(LOOP, NONE, {}, selves=LOOPS),
    "loop.Loop.excitation_to_pes": _method(LOOP, NONE, {}, selves=LOOPS),
    "loop.Loop.response": _method(LOOP, lambda: dict(f_hz=[100.0, 1000.0]),
                                  dict(f_hz="arr", of="choice"), selves=LOOPS),
    "loop.Loop.is_stable": _method(LOOP, NONE, {}, selves=LOOPS),
    "loop.Loop.margins": _method(LOOP, NONE, dict(f_min_hz="pos"), cost=2, selves=LOOPS),
    # core.population
    "population.ModalPlants": _spec(lambda: dict(
        rigid=obj("modal").rigid, integrator=obj("modal").integrator,
        poles=obj("modal").poles, residues=obj("modal").residues, Ts=TS, Td=paper.TD),
        dict(rigid="arr", integrator="arr", poles="carr", residues="carr", Ts="pos",
             Td="delay")),
    "population.ModalPlants.subset": _method(lambda: obj("modal"), lambda: dict(n=1),
                                             dict(n="size")),
    "population.ModalPlants.rows": _method(lambda: obj("modal"),
                                           lambda: dict(start=0, stop=1),
                                           dict(start="count", stop="size")),
    "population.ModalPlants.mode_hz": _method(lambda: obj("modal"), NONE, {}),
    # bias, experiment, theorem records and inputs
    "bias.LambdaStarParts.weighting_hz": _method(lambda: oobj("parts"), NONE, {}),
    "bias.LambdaStarParts.feedback_hz": _method(lambda: oobj("parts"), NONE, {}),
    "bias.LambdaStarParts.noise_hz": _method(lambda: oobj("parts"), NONE, {}),
    "bias.LambdaStarParts.total_hz": _method(lambda: oobj("parts"), NONE, {}),
    "experiment.Noise": _spec(NONE, dict(nrro_rms="nonneg", nrro_corner_hz="pos",
                                         measurement_rms="nonneg")),
    "experiment.Scenario": _spec(lambda: dict(tones_hz=MODE1.tones_hz, bpf=MODE1.bpf),
                                 dict(tones_hz="tones", bpf="filters", modes="pairs",
                                      noise="noise", Ts="pos")),
    "experiment.Scenario.check": _method(lambda: MODE1, lambda: dict(name="scenario"),
                                         dict(name="opttext")),
    "experiment.Run.x": _method(lambda: obj("run"), NONE, {}),
    # studies.fleet
    "fleet.Fleet": _spec(lambda: dict(f1_hz=np.array([7400.0, 7300.0]),
                                      f2_hz=np.array([10050.0, 10000.0]),
                                      xi1=np.full(2, 0.03), xi2=np.full(2, 0.03),
                                      temp_c=np.zeros(2)),
                         dict(f1_hz="parr", f2_hz="parr", xi1="parr", xi2="parr",
                              temp_c="arr")),
    "fleet.Fleet.subset": _method(lambda: oobj("fleet"), lambda: dict(n=2), dict(n="size")),
    "fleet.Fleet.modes": _method(lambda: oobj("fleet"), NONE, {}),
    "fleet.Fleet.plants": _method(lambda: oobj("fleet"), NONE,
                                  dict(Ka="pos", Ts="pos", Td="delay")),
    "fleet.LoopMetrics": _spec(lambda: dict(crossover_hz=np.ones(2),
                                            phase_margin_deg=np.full(2, 40.0),
                                            gain_margin_db=np.full(2, 6.0),
                                            peak_db=np.ones((2, 2)), stable=np.ones(2, bool)),
                               dict(crossover_hz="arrnan", phase_margin_deg="arrnan",
                                    gain_margin_db="arrnan", peak_db="arrnan",
                                    stable="barr", radius="arrnan")),
    "fleet.LoopMetrics.subset": _method(lambda: obj("metrics"), lambda: dict(n=1),
                                        dict(n="size")),
    # studies.rare
    "rare.Population": _spec(NONE, dict(spread="unit", screen="unit", damping_median="pos",
                                        damping_log_sd="pos", temp_range_c="arr",
                                        temp_coeff="real", ref_temp_c="real",
                                        nominal_hz="parr")),
    "rare.Population.sample": _method(lambda: robj("pop"),
                                      lambda: dict(n=3, rng=np.random.default_rng(0)),
                                      dict(n="size", rng="gen")),
    "rare.Population.log_pdf_m": _method(lambda: robj("pop"), lambda: dict(x=robj("x2")),
                                         dict(x="arr")),
    "rare.Population.fleet": _method(lambda: robj("pop"), lambda: dict(x=robj("x2")),
                                     dict(x="arr")),
    "rare.Mixture": _spec(lambda: dict(populations=(robj("pop"),), alphas=(0.2,),
                                       means=np.zeros((1, 2)),
                                       covs=np.eye(2)[None] * 1e-3, betas=np.array([0.8])),
                          dict(populations="opaque", alphas="arr", means="arr", covs="arr",
                               betas="arr")),
    "rare.Mixture.alpha": _method(lambda: robj("pilot"), lambda: dict(population=robj("pop")),
                                  dict(population="opaque")),
    "rare.Mixture.sample": _method(lambda: robj("pilot"),
                                   lambda: dict(n=3, rng=np.random.default_rng(0)),
                                   dict(n="size", rng="gen")),
    "rare.Mixture.log_pdf_m": _method(lambda: robj("pilot"), lambda: dict(x=robj("x2")),
                                      dict(x="arr")),
    "rare.Mixture.weights": _method(lambda: robj("pilot"), lambda: dict(x=robj("x2")),
                                    dict(x="arr", population="opaque")),
    # fxlms records
    "fxlms.Trajectory.w_final": _method(lambda: oobj("traj"), NONE, {}),
    # bookkit.report
    "report.Comparison.difference": _method(lambda: obj("rows")[0], NONE, {}),
    "report.Comparison.within": _method(lambda: obj("rows")[0], NONE, {}),
    "report.Comparison.ok": _method(lambda: obj("rows")[0], NONE, {}),
    "report.Comparison.verdict": _method(lambda: obj("rows")[0], NONE, {}),
    "report.Comparison.tolerance_text": _method(lambda: obj("rows")[0], NONE, {}),
    "report.NotChecked": _spec(lambda: dict(item="i", source="s", why="w"),
                               dict(item="text", source="text", why="text")),
    "report.Finding": _spec(lambda: dict(statement="s", source="src", value=1.0, low=0.0,
                                         high=2.0),
                            dict(statement="text", source="text", value="num", low="real",
                                 high="real", unit="skip", why="skip")),
    "report.Finding.ok": _method(lambda: oobj("finding"), NONE, {}),
    "report.Finding.range_text": _method(lambda: oobj("finding"), NONE, {}),
    "report.Finding.verdict": _method(lambda: oobj("finding"), NONE, {}),
    "report.Table": _spec(lambda: dict(columns=("a", "b"), rows=[(1.0, 2.0)]),
                          dict(columns="opaque", rows="opaque", caption="skip")),
    "report.Tables": _spec(lambda: dict(tables=[report.table(("a",), [(1.0,)])]),
                           dict(tables="opaque")),
    # bookkit.explorer, explorer_figures, diagrams
    "explorer.Slider": _spec(lambda: dict(label="a", values=(1.0, 2.0)),
                             dict(label="text", values="opaque", fmt="skip",
                                  start="count")),
    "explorer.Curve": _spec(lambda: dict(x=np.arange(3.0), y=np.ones((2, 3))),
                            dict(x="opaque", y="opaque", label="text", colour="skip",
                                 dash="skip", width="pos", marker="flag")),
    "explorer.Panel": _spec(lambda: dict(curves=oobj("panel").curves, xlabel="x", ylabel="y",
                                         xlim=(0.0, 2.0), ylim=(0.0, 2.0)),
                            dict(curves="opaque", xlabel="text", ylabel="text", xlim="arr",
                                 ylim="arr", xlog="flag", ylog="flag", height="size",
                                 width="size", legend="skip")),
    "explorer.Explorer.kilobytes": _method(lambda: oobj("explorer"), NONE, {}),
    "explorer.explorer": _spec(lambda: dict(name="fz", sliders=[oobj("slider")],
                                            panels=[oobj("panel")], readout=["a", "b"]),
                               dict(name="text", sliders="opaque", panels="opaque",
                                    readout="skip", width="size", columns="size")),
    "explorer_figures.notch_explorer": _spec(lambda: dict(xis=(0.1, 0.3), depths_db=(-20.0,),
                                                          n=40),
                                             dict(xis="parr", depths_db="arr", n="size"),
                                             cost=2),
    "explorer_figures.mode_explorer": _spec(lambda: dict(f1_hz=(7400.0,), dampings=(0.03,),
                                                         n=40),
                                            dict(f1_hz="parr", dampings="parr", n="size"),
                                            cost=2),
    "explorer_figures.lms_explorer": _spec(lambda: dict(n=4000, points=50),
                                           dict(fractions="parr", n="size", seed="seed",
                                                points="size"), cost=2),
    "explorer_figures.fxlms_explorer": _spec(lambda: dict(angles_deg=(-30.0, 30.0),
                                                          mu_v2=(0.1,), n=300, every=10),
                                             dict(angles_deg="arr", mu_v2="parr", n="size",
                                                  every="size"), cost=2),
    "diagrams.track_following_loop": _spec(lambda: dict(ax=oobj("ax")), dict(ax="opaque")),
    "diagrams.estimator_chain": _spec(lambda: dict(ax=oobj("ax")), dict(ax="opaque")),
    "diagrams.fxlms_structure": _spec(lambda: dict(ax=oobj("ax")), dict(ax="opaque")),
}

# result records: the package builds them from checked input and returns them; their
# constructors are plain dataclasses (the functions that return them are fuzzed, and so
# are their methods and properties above)
RECORDS = {q: "a result record the package returns (built by checked functions)"
           for q in ("margins.Margins", "bias.LambdaStarParts", "experiment.Run",
                     "experiment.Estimate", "theorem.Assumptions", "rare.RateEstimate",
                     "explorer.Explorer", "explorer_figures.Figure", "fxlms.ConvergenceMap",
                     "fxlms.Trajectory")}
RECORDS["fxlms.StepSizeWarning"] = "a warning class"
