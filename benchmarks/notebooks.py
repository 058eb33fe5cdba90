"""Every notebook top to bottom in a fresh kernel: seconds and the kernel's peak memory.

Targets: each notebook runs in <= 20 s on a quiet machine (issue 18; 07, the function
approximation notebook, too since issue 28, where issue 19 allowed it 30 s) and its
kernel stays under 600 MB. The run
is the one of ``tests/test_notebook_seeds.py`` (same kernel, same memory probe, the
default SEED). *Top to bottom* is what a student waits for after *Restart Kernel and Run
All*: from the kernel's start to the end of the last cell. The kernel's end is printed on
a line of its own, untargeted: ``tests/_nbrun.run`` kills the kernel's process group (the
kernel and its joblib workers). A *Restart Kernel* in JupyterLab shuts it down gracefully
instead, and a kernel that used joblib's workers then ends about 2.5 s late: ipykernel 7
signals its child processes until none is left, and the multiprocessing resource trackers
ignore SIGTERM until the kernel itself has gone (a first *Run All* does not wait). The load average is printed first: on a shared machine
the times grow with it; the kernel's CPU time (user + system) grows much less.

Run: ``python -m benchmarks.notebooks`` (``--only 01 03`` for some of them).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import nbformat

from benchmarks._timing import row

ROOT = Path(__file__).resolve().parents[1]
TARGET_S, TARGET_MB = 20.0, 600.0
TARGETS_S: dict[
    str, float
] = {}  # notebooks with a target of their own (07 had 30 s until issue 28)


def bytecode() -> str:
    """Whether the kernels read matplotlib from bytecode: without it (uv installs none by
    default, and PYTHONDONTWRITEBYTECODE keeps Python from writing it) every kernel compiles
    its imports from source, seconds a notebook (the Makefile's dev install compiles them)."""
    import importlib.util

    spec = importlib.util.find_spec("matplotlib")
    cached = spec is not None and os.path.exists(importlib.util.cache_from_source(spec.origin))
    if cached:
        return "bytecode: matplotlib's is installed (imports read it)"
    if sys.flags.dont_write_bytecode:
        return "bytecode: none installed and PYTHONDONTWRITEBYTECODE set: every import compiles"
    return "bytecode: none installed; the first kernel writes it, later ones read it"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", default=[], help="notebook numbers, e.g. 01 03")
    args = parser.parse_args(argv)
    sys.path.insert(0, str(ROOT / "tests"))
    from _nbrun import execute
    from test_notebook_seeds import parameters_cell, run_with  # the one memory probe

    paths = sorted((ROOT / "notebooks").glob("0[0-9]_*.ipynb"))
    paths = [p for p in paths if not p.stem.endswith("-submission")]  # grader.export()'s
    paths = [p for p in paths if not args.only or p.name.startswith(tuple(args.only))]
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(bytecode())
    missed = 0
    for path in paths:
        try:
            parameters_cell(nbformat.read(path, as_version=4))
            seeded = True
        except LookupError:  # 00, the road map: nothing to seed, no probe
            seeded = False
        t0 = time.time()  # the wall clock: the probe cell reports the end on the same clock
        stats: dict = {}
        peak = run_with(path, stats) if seeded else (execute(path), float("nan"))[1]
        total = time.time() - t0
        seconds = stats["end_s"] - t0 if "end_s" in stats else total
        target = TARGETS_S.get(path.name[:2], TARGET_S)
        print(row(f"{path.stem}: top to bottom", seconds, "s", target))
        if "end_s" in stats:
            print(row(f"{path.stem}: kernel killed after it", total - seconds, "s"))
        if "cpu_s" in stats:  # the kernel's own CPU time: what the load does not inflate much
            print(row(f"{path.stem}: kernel CPU time", stats["cpu_s"], "s"))
        if peak == peak:
            print(row(f"{path.stem}: kernel peak", peak, "MB", TARGET_MB))
        missed += seconds > target or peak > TARGET_MB
    return 1 if missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
