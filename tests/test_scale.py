"""Chunked fleets: the same per-drive results in this process and on dask."""

import numpy as np
import pytest

from adaptive_servo import rare, scale

POP = rare.Population(spread=0.03)
GRID = rare.grid_hz(30, 80)


def test_a_drive_depends_on_its_chunk_not_on_the_fleet_size():
    small = scale.flags(POP, 40, seed=11, chunk=40, f_hz=GRID)
    large = scale.flags(POP, 80, seed=11, chunk=40, f_hz=GRID)
    assert np.array_equal(small, large[:40])
    assert not np.array_equal(large[:40], large[40:])      # chunks draw other drives
    assert np.array_equal(scale.counts(POP, 80, seed=11, chunk=40, f_hz=GRID),
                          large.sum(axis=0))


def test_dask_gives_the_in_process_results():
    pytest.importorskip("dask")
    pytest.importorskip("distributed")
    here = scale.flags(POP, 150, seed=3, chunk=50, f_hz=GRID)
    # worker threads, not processes: the same scheduler, chunks and seeds without
    # starting and importing two interpreters (seconds on a loaded machine)
    client = scale.local_client(2, processes=False)
    try:
        there = scale.flags(POP, 150, seed=3, chunk=50, f_hz=GRID, client=client)
        total = scale.counts(POP, 150, seed=3, chunk=50, f_hz=GRID, client=client)
    finally:
        client.close()
    assert there.shape == (150, len(scale.COLUMNS))
    assert np.array_equal(here, there)
    assert np.array_equal(total, here.sum(axis=0))
    assert here.any(axis=0).sum() >= 2        # something to compare beyond all-false
