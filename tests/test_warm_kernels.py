"""The forked chapter kernels of `make test` (tests/warm_kernels/) against a cold kernel:
the same working directory, module path, environment and figure backend, a failing cell
still fails, and the kernel is in fact warm."""

import json
import os
import pathlib
import subprocess
import sys
import tempfile

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

ROOT = pathlib.Path(__file__).resolve().parent.parent
BOOK = ROOT / "book"
PROBE = """
import json, os, sys
import matplotlib
print(json.dumps({"cwd": os.getcwd(), "path": sys.path, "argv0": sys.argv[0],
                  "backend": matplotlib.get_backend(), "env": sorted(os.environ),
                  "preloaded": "adaptive_servo.fleet" in sys.modules}))
"""


@pytest.fixture(scope="module")
def warm_server():
    """The session's server under `make test`; otherwise one started here."""
    if os.environ.get("ADAPTIVE_SERVO_KERNEL_SERVER"):
        yield
        return
    folder = tempfile.mkdtemp()
    path = os.path.join(folder, "server.sock")
    server = subprocess.Popen([sys.executable, str(ROOT / "tests/warm_kernels/server.py"),
                               path])
    os.environ["ADAPTIVE_SERVO_KERNEL_SERVER"] = path
    os.environ["ADAPTIVE_SERVO_KERNEL_SERVER_PID"] = str(server.pid)
    try:
        yield
    finally:
        del os.environ["ADAPTIVE_SERVO_KERNEL_SERVER"]
        del os.environ["ADAPTIVE_SERVO_KERNEL_SERVER_PID"]
        server.terminate()
        server.wait()


def run(kernel_name, *sources):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(s) for s in sources])
    nbclient.NotebookClient(nb, timeout=120, kernel_name=kernel_name,
                            resources={"metadata": {"path": str(BOOK)}}).execute()
    return nb


def probe(kernel_name):
    (out,) = run(kernel_name, PROBE).cells[0].outputs
    return json.loads(out["text"])


def test_a_warm_kernel_sees_what_a_cold_one_sees(warm_server):
    warm, cold = probe("adaptive-servo-warm"), probe("python3")
    assert warm.pop("preloaded") and not cold.pop("preloaded")
    assert warm == cold
    assert warm["cwd"] == str(BOOK)


def test_a_failing_cell_fails_in_a_warm_kernel(warm_server):
    with pytest.raises(nbclient.exceptions.CellExecutionError, match="AssertionError"):
        run("adaptive-servo-warm", "x = 1", "assert x == 2")


def test_without_its_server_the_warm_kernel_is_a_cold_one(monkeypatch, tmp_path):
    # a server that died (e.g. the package failed to import) must not hang a chapter
    monkeypatch.setenv("ADAPTIVE_SERVO_KERNEL_SERVER", str(tmp_path / "gone.sock"))
    monkeypatch.setenv("ADAPTIVE_SERVO_KERNEL_SERVER_PID", "0")
    got = probe("adaptive-servo-warm")
    assert got["preloaded"] is False and got["cwd"] == str(BOOK)
