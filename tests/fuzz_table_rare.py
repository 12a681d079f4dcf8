"""The fuzz table's part for rare (importance sampling of rare failures) and scale
(chunked fleets): valid calls and parameter kinds, merged into fuzz_table.SPEC.  The
base calls use two drives and a 20-point grid so every valid call stays cheap."""

import functools

import numpy as np

from fuzz_table import _spec, obj
from adaptive_servo import rare


@functools.cache
def robj(name):
    """Shared valid inputs of the rare-event calls, by name."""
    pop = rare.Population()
    make = {
        "pop": lambda: pop,
        "pilot": lambda: rare.widened(pop),
        # 200 pilot draws; m1 > 0.03 is a 2 % event under p, seen about 40 times
        "x": lambda: robj("pilot").sample(200, np.random.default_rng(0)),
        "w": lambda: robj("pilot").weights(robj("x")),
        "fail": lambda: robj("x")[:, 0] > 0.03,
        "flags": lambda: {"s": {"unstable": robj("fail")}},
        "x2": lambda: pop.sample(2, np.random.default_rng(1)),
        "grid": lambda: rare.grid_hz(10, 10),
    }
    return make[name]()


# f_hz is any grid fleet.evaluate takes (its kind there is "arr": a negative frequency
# is the conjugate response, not an error)
FLEET = dict(pop="pop", n="size", seed="seed", chunk="size", f_hz="grid",
             client="opaque", progress="flag")

RARE = {
    # rare
    "rare.widened": _spec(lambda: dict(pop=robj("pop")),
                          dict(pop="pop", factor="pos", alpha="frac")),
    "rare.cross_entropy_fit": _spec(lambda: dict(x=robj("x"), w=robj("w"), fail=robj("fail"),
                                                 floor_sd=[0.015, 0.015]),
                                    dict(x="arr", w="parr", fail="arr", floor_sd="parr")),
    "rare.rate_estimate": _spec(lambda: dict(w=robj("w"), fail=robj("fail"), alpha=0.2),
                           dict(w="parr", fail="arr", alpha="pos", z="pos")),
    "rare.paper1_strategies": _spec(lambda: dict(plants=obj("plants"), controller=obj("ctrl")),
                                    dict(plants="plants", controller="sys2"), cost=2),
    "rare.failures": _spec(lambda: dict(pop=robj("pop"), x=robj("x2"), f_hz=robj("grid"),
                                        controller=obj("ctrl")),
                           dict(pop="pop", x="arr", f_hz="arr", controller="sys2",
                                gm_min_db="nonneg", pm_min_deg="nonneg", chunk="size"),
                           cost=2),
    "rare.proposal_from_pilot": _spec(lambda: dict(pilot=robj("pilot"), x=robj("x"),
                                                   flags=robj("flags"),
                                                   populations=(robj("pop"),)),
                                      dict(pilot="opaque", x="arr", flags="opaque",
                                           populations="opaque", alpha="pos",
                                           max_rate="frac", min_hits="count",
                                           floor="nonneg")),
    "rare.grid_hz": _spec(lambda: {}, dict(n_low="count", n_high="count", Ts="pos")),
    # scale
    "scale.chunk_flags": _spec(lambda: dict(pop=robj("pop"), size=2,
                                            seed_seq=np.random.SeedSequence(0),
                                            f_hz=robj("grid")),
                               dict(pop="pop", size="size", seed_seq="opaque",
                                    f_hz="arr"), cost=2),
    "scale.flags": _spec(lambda: dict(pop=robj("pop"), n=2, chunk=2, f_hz=robj("grid")),
                         dict(FLEET), cost=2),
    "scale.counts": _spec(lambda: dict(pop=robj("pop"), n=2, chunk=2, f_hz=robj("grid")),
                          dict(FLEET, on_chunk="opaque"), cost=2),
    # bad values only (no valid call: it needs the [scale] extra): each is rejected
    # before a cluster would start
    "scale.local_client": _spec(lambda: dict(workers=1, processes=False),
                                dict(workers="size", processes="flag")) | {"valid": False},
}

NOT_FUZZED_RARE = {
    "scale.main": "the command line (argparse types its options; the numbers go to "
                  "rare.Population and scale.counts, fuzzed here)",
}
