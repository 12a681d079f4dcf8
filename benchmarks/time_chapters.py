"""Wall time of executing each chapter (as the book build does) and of `make test`'s
parts (unit tests, then nbval on each chapter), slowest first.

Run with `make bench`.  Prints figures only; nothing here is asserted by the tests.
"""

import pathlib
import subprocess
import sys
import time

import nbformat
from nbclient import NotebookClient

ROOT = pathlib.Path(__file__).resolve().parent.parent
BOOK = ROOT / "book"


def execute(path):
    nb = nbformat.read(path, as_version=4)
    start = time.perf_counter()
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(BOOK)}}).execute()
    return time.perf_counter() - start


def run(args):
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pytest", "-q", *args], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def table(title, times):
    print(f"\n{title}")
    print(f"{'':44s} {'seconds':>8s}")
    for name, t in sorted(times.items(), key=lambda kv: -kv[1]):
        print(f"{name:44s} {t:8.2f}")
    print(f"{'total':44s} {sum(times.values()):8.2f}")


def main():
    chapters = sorted(BOOK.glob("*.ipynb"))
    table("executing each chapter (nbclient, as the book build does)",
          {p.name: execute(p) for p in chapters})
    parts = {"unit tests (pytest tests/)": run(["tests/"])}
    for p in chapters:
        parts[f"nbval {p.name}"] = run(["--nbval-lax", "--nbval-current-env", str(p.relative_to(ROOT))])
    table("make test, part by part", parts)


if __name__ == "__main__":
    main()
