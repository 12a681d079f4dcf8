"""No hidden state: caches hold read-only arrays only, clearing them changes no result,
and nothing a caller gets back can change a later result."""

import os
import pathlib

import control
import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

from adaptive_servo import bias, estimator, experiment, hdd, paper
from adaptive_servo.base import cache

BOOK = pathlib.Path(__file__).resolve().parent.parent / "book"


def test_the_stale_margin_repro_gives_the_fresh_answer():
    """Issue 21's repro: a loop changed in place after a margin query."""
    L = hdd.open_loop()
    assert hdd.crossover_hz(L) == pytest.approx(1210.2, abs=0.05)
    L.C[:] *= 2
    fresh = hdd.crossover_hz(hdd.open_loop() * 2)
    assert hdd.crossover_hz(L) == pytest.approx(3317.0, abs=0.05)
    assert hdd.crossover_hz(L) == pytest.approx(fresh, rel=1e-9)


def test_a_cache_refuses_a_mutable_object():
    @cache.read_only(2)
    def build(Ts):
        return control.ss([], [], [], [[1.0]], Ts)
    with pytest.raises(TypeError, match="read-only arrays"):
        build(1e-4)
    cache.caches()[-1].cache_clear()


def test_cached_arrays_are_read_only_and_views_are_copied():
    base = np.arange(4.0)

    @cache.read_only(2)
    def view(k):
        return base[:k], (base[k:], 1.0)
    a, (b, _) = view(2)
    assert not a.flags.writeable and not b.flags.writeable
    base[0] = 99.0                                     # the cache made its own copy
    assert view(2)[0][0] == 0.0
    with pytest.raises(ValueError):
        a[0] = 1.0


def test_changing_a_returned_system_changes_no_later_result():
    before = experiment.tone_amplitudes(experiment.MODE1)
    C = hdd.default_controller()
    C.D[:] *= 2                                        # the caller's copy only
    P = hdd.default_plant()
    P.C[:] *= 3
    assert np.array_equal(hdd.default_controller().D, hdd.controller().D)
    assert np.array_equal(hdd.default_plant().C, hdd.plant().C)
    assert np.array_equal(experiment.tone_amplitudes(experiment.MODE1), before)


def test_paper_constants_are_read_only():
    for arr in (paper.TONES_MODE1_HZ, paper.TONES_MODE2_HZ, experiment.MODE1.tones_hz):
        with pytest.raises(ValueError):
            arr[0] = 0.0
    with pytest.raises(TypeError):
        paper.BPF_MODE1["K"] = 1.0


def test_clearing_every_cache_changes_no_result():
    calls = (lambda: experiment.tone_amplitudes(experiment.MODE2),
             lambda: bias.expected_autocorrelation(experiment.MODE1),
             lambda: estimator.excitation(paper.TONES_MODE1_HZ, paper.TS, 500),
             lambda: experiment.simulate(experiment.MODE1, n=3000).pes)
    first = [np.array(c()) for c in calls]
    cache.clear()
    assert all(c.cache_info().currsize == 0 for c in cache.caches())
    assert all(np.array_equal(a, np.array(c())) for a, c in zip(first, calls))


def _numbers(name, env):
    """Every glued value and printed text of a chapter run in a cold kernel."""
    nb = nbformat.read(BOOK / name, as_version=4)
    old = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        NotebookClient(nb, timeout=600, kernel_name="python3",
                       resources={"metadata": {"path": str(BOOK)}}).execute()
    finally:
        for k, v in old.items():
            os.environ.pop(k) if v is None else os.environ.__setitem__(k, v)
    out = []
    for cell in nb.cells:
        # a kernel may split one print into several stream messages: one text per cell
        outs = cell.get("outputs", [])
        out.append("".join(o["text"] for o in outs if o.get("name") == "stdout"))
        for o in outs:
            if "data" in o:                       # a result or display, not a stream
                out += [o["data"].get(k, "") for k in ("text/plain", "text/markdown",
                                                       "text/html")]
    return out


def test_a_chapter_without_caches_prints_the_same_numbers():
    """estimation_filter leans on every paper-1 cache (bias, experiment, estimator,
    correction); with every cache disabled in its kernel it must print the same."""
    cached = _numbers("estimation_filter.ipynb", {})
    uncached = _numbers("estimation_filter.ipynb", {"ADAPTIVE_SERVO_NO_CACHE": "1"})
    assert any(cached) and cached == uncached
