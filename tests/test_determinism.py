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
        for out in cell.get("outputs", []):
            if out.get("output_type") == "stream" and out.get("name") == "stdout":
                texts.append(out["text"])
            elif "data" in out and "text/markdown" in out["data"]:
                texts.append(out["data"]["text/markdown"])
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
    assert first and first == second
