"""Every chapter produces identical numbers on two runs: one stochastic chapter, run twice."""

import os
import pathlib

import nbformat
from nbclient import NotebookClient

BOOK = pathlib.Path(__file__).resolve().parent.parent / "book"


def printed_output(name, kernel_name="python3"):
    nb = nbformat.read(BOOK / name, as_version=4)
    NotebookClient(nb, timeout=300, kernel_name=kernel_name,
                   resources={"metadata": {"path": str(BOOK)}}).execute()
    texts = []
    for cell in nb.cells:
        # a kernel may split one print into several stream messages: one text per cell
        outs = cell.get("outputs", [])
        texts.append("".join(o["text"] for o in outs if o.get("output_type") == "stream"
                             and o.get("name") == "stdout"))
        texts += [o["data"]["text/markdown"] for o in outs
                  if "text/markdown" in o.get("data", {})]
    return texts


def test_stochastic_chapter_is_deterministic():
    """study_drift draws noise and excitation (seeded) and simulates the LMS tracker; it
    is the cheapest chapter that does both (lms_convergence took 9 s a run).  Two
    processes with different hash seeds: under `make test` one is a kernel forked from
    the warm server (tests/warm_kernels/, seeded once when it started), the other a cold
    kernel; otherwise two cold kernels."""
    warm = os.environ.get("ADAPTIVE_SERVO_KERNEL_SERVER")
    first = printed_output("study_drift.ipynb",
                           "adaptive-servo-warm" if warm else "python3")
    second = printed_output("study_drift.ipynb")
    assert any(first) and first == second
