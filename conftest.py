"""How `make test` runs: warm chapter kernels, and the longest work units first.

Warm kernels: with ``--nbval-kernel-name adaptive-servo-warm`` (what `make test` passes),
each chapter's kernel is forked from one process that has already imported numpy, scipy,
python-control, matplotlib, numba and adaptive_servo (``tests/warm_kernels/server.py``),
which saves about 1.5 s of CPU per chapter.  ``--nbval-current-env`` starts cold kernels
as before; `make book` always does.

Order: pytest-xdist's ``--dist loadscope`` sends whole work units (a chapter, a test
module) to the workers in the order collected, so units are sorted longest first (the
largest-processing-time rule): a 10 s unit left for the end would keep one core busy while
the other idles.  The times are the last run's, kept in pytest's cache; for a fresh clone,
``tests/scope_seconds.json`` (a past run's).  Stale times change only the order.
"""

import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent
WARM_KERNELS = ROOT / "tests" / "warm_kernels"
WARM_KERNEL_NAME = "adaptive-servo-warm"
SEED_TIMES = ROOT / "tests" / "scope_seconds.json"
CACHE_KEY = "adaptive_servo/scope_seconds"
UNKNOWN_SECONDS = 3.0          # a unit not timed yet: a typical chapter
_unit_seconds = {}


def scope_of(nodeid):
    """The work unit of a test, as pytest-xdist's loadscope splits it."""
    return nodeid.rsplit("::", 1)[0]


def pytest_configure(config):
    paths = os.environ.get("JUPYTER_PATH", "")
    if str(WARM_KERNELS) not in paths.split(os.pathsep):
        os.environ["JUPYTER_PATH"] = os.pathsep.join(p for p in (str(WARM_KERNELS), paths) if p)
    warm = getattr(config.option, "nbval_kernel_name", None) == WARM_KERNEL_NAME
    if warm and not hasattr(config, "workerinput"):    # once, in the controller
        folder = tempfile.mkdtemp(prefix="adaptive-servo-kernels-")
        os.environ["ADAPTIVE_SERVO_KERNEL_SERVER"] = os.path.join(folder, "server.sock")
        server = subprocess.Popen([sys.executable, str(WARM_KERNELS / "server.py"),
                                   os.environ["ADAPTIVE_SERVO_KERNEL_SERVER"]])
        # a launcher that finds this process gone starts a cold kernel instead
        os.environ["ADAPTIVE_SERVO_KERNEL_SERVER_PID"] = str(server.pid)
        config._kernel_server = (folder, server)


def pytest_unconfigure(config):
    folder, server = getattr(config, "_kernel_server", (None, None))
    if server is not None:
        server.terminate()
        server.wait()
        shutil.rmtree(folder, ignore_errors=True)


def pytest_collection_modifyitems(config, items):
    seconds = json.loads(SEED_TIMES.read_text()) if SEED_TIMES.exists() else {}
    if getattr(config, "cache", None) is not None:
        seconds.update(config.cache.get(CACHE_KEY, {}))
    first_seen = {}
    for i, item in enumerate(items):
        first_seen.setdefault(scope_of(item.nodeid), i)
    # a stable sort: within a unit, and between equal units, the collected order stays
    items.sort(key=lambda item: (-seconds.get(scope_of(item.nodeid), UNKNOWN_SECONDS),
                                 first_seen[scope_of(item.nodeid)]))


def pytest_runtest_logreport(report):
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return                                 # the controller sums the workers' reports
    unit = scope_of(report.nodeid)
    _unit_seconds[unit] = _unit_seconds.get(unit, 0.0) + report.duration


def pytest_sessionfinish(session, exitstatus):
    if _unit_seconds and getattr(session.config, "cache", None) is not None \
            and not os.environ.get("PYTEST_XDIST_WORKER"):
        times = session.config.cache.get(CACHE_KEY, {})
        times.update({unit: round(t, 2) for unit, t in _unit_seconds.items()})
        session.config.cache.set(CACHE_KEY, times)
