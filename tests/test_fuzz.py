"""Our own fuzz campaign (issues 16 and 24): every public callable (functions, classes,
methods and properties, fuzz_cases.public_callables) gets generated bad inputs per
parameter kind (NaN, inf, out-of-range, numeric strings, wrong types and shapes; NaN,
continuous, MIMO or mis-sampled systems; an unstable loop, a Fleet for plants, a
Mixture for a Population, a Scenario with a tone above Nyquist; truth-tested flags;
True, 0 and 10^12 as counts; negative or float seeds and a RandomState for a Generator;
frequencies at and just above Nyquist; descending grids) and valid edge inputs
(float32 and 0-d scalars, numpy ints, read-only and Fortran-ordered arrays, a
TransferFunction for a StateSpace), each call under a watchdog (fuzz_cases.LIMIT_S).

The contract: bad input raises ValueError or TypeError and never another exception,
a silent NaN/inf, a plausible value or a hang; valid edges work and stay finite.  A
message names the argument only as a whole word.  The table and the generator live
in tests/fuzz_cases.py; benchmarks/fuzz_report.py tallies the same calls.  KNOWN_GAPS
lists what is not yet fixed, parameter by parameter, so the test holds the line on
everything else; remove an entry when it is fixed.
"""

import pytest

import fuzz_cases as fc

BROKEN = {"poor message", "another exception", "silent non-finite", "plausible value",
          "numeric string accepted", "hang", "edge failed"}
MIN_CALLS = 3000

# what is not yet fixed, {"module.function": {"param": (rows, ...)}}: remove an entry
# when it is fixed (empty: nothing known is left)
KNOWN_GAPS = {}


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
        fc.timed_call(lambda: time.sleep(5), {}, limit=0.2)
    assert fc.timed_call(lambda: 3, {}, limit=0.2) == 3          # the alarm is off again
    time.sleep(0.3)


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
