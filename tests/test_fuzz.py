"""Our own fuzz campaign (issue 16): every public function, per parameter kind, gets
generated bad inputs (NaN, inf, out-of-range, numeric strings, wrong types and shapes,
continuous, MIMO or mis-sampled systems) and valid edge inputs (float32, read-only,
Fortran-ordered arrays, lambda = +-1, a TransferFunction for a StateSpace).

Each function gets every value of its kinds' fixed lists (a costly one every cost-th)
and generated reals from the bad region of its scalar kinds.  The contract: bad input raises ValueError (TypeError for a wrong type) and never another
exception, a silent NaN/inf or a plausible value; valid edges work and stay finite.  The
table and the generator live in tests/fuzz_cases.py; benchmarks/fuzz_report.py tallies
the same calls.  KNOWN_GAPS lists what is not yet fixed, parameter by parameter, so the
test holds the line on everything else; remove an entry when it is fixed.
"""

import pytest

import fuzz_cases as fc

BROKEN = {"another exception", "silent non-finite", "plausible value",
          "numeric string accepted", "hang", "edge failed"}
MIN_CALLS = 3000

# what is not yet fixed, {"module.function": {"param": (rows, ...)}}: remove an entry
# when it is fixed.  These are in paper1/experiment.py and paper1/correction.py, which
# the fix of issue 24's items 5 and 10 (an unstable loop, the engineer's path) rewrites:
# an unstable Loop is not refused, n has no size limit, with_interior is truth-tested
KNOWN_GAPS = {
    "experiment.closed_loop_pes": {"loop": ("plausible value",)},
    "experiment.settle_samples": {"loop": ("plausible value",), "n": ("plausible value",)},
    "experiment.noise_to_pes": {"n": ("another exception",)},
    "correction.corrected_from_pes": {"with_interior": ("plausible value",)},
}


def test_every_public_callable_has_a_parameter_kind_table():
    """Functions, classes, methods and properties: each has an entry or a reason."""
    public = set(fc.public_callables())
    missing = sorted(public - set(fc.SPEC) - set(fc.NOT_FUZZED))
    assert not missing, f"public callables without a fuzz entry in fuzz_cases.SPEC: {missing}"
    assert not sorted(set(fc.SPEC) - public), "SPEC names callables that no longer exist"
    untyped = []
    for qual, spec in fc.SPEC.items():
        params = fc.signature(qual).parameters.values()
        untyped += [f"{qual}({p.name})" for p in params
                    if p.kind not in (p.VAR_KEYWORD, p.VAR_POSITIONAL)
                    and p.name not in spec["kinds"]]
    assert not untyped, f"parameters without a kind: {untyped}"


def test_a_message_names_the_argument_as_a_word():
    assert fc.names("n must be an integer >= 1, got 0", "n")
    assert fc.names("notches[0] b must be finite", "notches")
    assert not fc.names("an integer is needed", "n")
    assert not fc.names("f1_hz must be > 0", "f_hz")
    assert not fc.names("Gu_hat.dt must equal", "Gu")


def test_a_slow_call_is_a_hang():
    import time
    with pytest.raises(fc.Hang):
        fc.timed_call(lambda: time.sleep(fc.LIMIT_S + 5), {})


@pytest.fixture(scope="module")
def calls_made():
    counts = {}
    yield counts
    if len(counts) == len(fc.SPEC):             # the whole table ran in this session
        assert sum(counts.values()) >= MIN_CALLS, f"only {sum(counts.values())} calls"


@pytest.mark.parametrize("qual", sorted(fc.SPEC))
def test_contract_holds_under_generated_input(qual, calls_made):
    calls_made[qual] = 0
    gaps = KNOWN_GAPS.get(qual, {})

    def record(param, value, edge):
        calls_made[qual] += 1
        row, why = fc.classify(qual, param, value, edge)
        if row in BROKEN and row not in gaps.get(param, ()):
            pytest.fail(f"{qual}({param}={value!r:.60}): {row}: {why}")

    fc.drive(qual, record)
