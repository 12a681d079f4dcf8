"""Wall time of executing each chapter notebook, slowest first.

Run with `.venv/bin/python benchmarks/time_chapters.py` (or `make bench`).  Prints
figures only; nothing here is asserted by the tests.
"""

import pathlib
import time

import nbformat
from nbclient import NotebookClient

BOOK = pathlib.Path(__file__).resolve().parent.parent / "book"


def time_notebook(path):
    nb = nbformat.read(path, as_version=4)
    start = time.perf_counter()
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(BOOK)}}).execute()
    return time.perf_counter() - start


def main():
    times = {p.name: time_notebook(p) for p in sorted(BOOK.glob("*.ipynb"))}
    total = sum(times.values())
    print(f"{'chapter':40s} {'seconds':>8s}")
    for name, t in sorted(times.items(), key=lambda kv: -kv[1]):
        print(f"{name:40s} {t:8.2f}")
    print(f"{'total':40s} {total:8.2f}")


if __name__ == "__main__":
    main()
