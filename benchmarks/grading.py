"""The cost of grading in the sandbox: per-submission overhead and the --jobs speed-up.

Targets (issue 17): median overhead per submission <= 3 s, the overhead being the time
`mqteach grade` takes for one submission (sandbox, runner, judge) minus the time the same
notebook takes top to bottom in a plain Jupyter kernel (nbclient), both measured in this
run; ``--jobs 2`` >= 1.7x faster than ``--jobs 1`` on 2 cores, and >= 0.85 of the speed-up
the machine gives two CPU-bound processes in the same run (a shared host's second core is
not always a whole one). The submissions are the
solutions of the fixture assignment (tests/fixtures/instructor) and of notebooks 02 and
03, assigned here into a temporary folder (no answer checks, ``make assign``'s
verification is not what is timed). The machine's load changes both numbers: the load
average is printed.
Run: ``python -m benchmarks.grading [--copies N]``.
"""

from __future__ import annotations

import argparse
import os
import queue
import shutil
import statistics
import tempfile
import time
from pathlib import Path

import nbformat

from benchmarks._timing import row
from mqteach.grading.assign import ROOT, assign
from mqteach.grading.grade import grade_one, load_assignments
from mqteach.grading.sandbox import Limits, find

SOURCES = [
    (ROOT / "tests" / "fixtures" / "instructor", "90_fixture"),
    (ROOT / "instructor", "02_vector_td"),
    (ROOT / "instructor", "03_exploration"),
]


def plain_kernel(path: Path) -> float:
    """Seconds to run a notebook top to bottom in a fresh python3 kernel, in its folder."""
    from nbclient import NotebookClient

    nb = nbformat.read(path, as_version=4)
    t0 = time.perf_counter()
    client = NotebookClient(
        nb, timeout=1800, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
    )
    client.execute()
    return time.perf_counter() - t0


SPIN = "x = 0\nfor i in range(20_000_000):\n    x += i\n"  # ~2 s of one core, no memory traffic


def machine_speedup() -> float:
    """The speed-up this machine gives two CPU-bound processes side by side over the same
    two one after the other: the reference for ``--jobs 2`` measured in the same run (on a
    shared host the second core is sometimes much slower: 1.2x to 1.95x measured here)."""
    import subprocess
    import sys

    cmd = [sys.executable, "-c", SPIN]
    t0 = time.perf_counter()
    for _ in range(2):
        subprocess.run(cmd, check=True)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    procs = [subprocess.Popen(cmd) for _ in range(2)]
    for p in procs:
        p.wait()
    return serial / (time.perf_counter() - t0)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copies", type=int, default=2, help="submissions per notebook (2)")
    args = parser.parse_args(argv)
    box = find()
    if box is None:
        print("no sandbox (install bubblewrap): nothing measured")
        return 1
    print(f"sandbox: {box.describe()}")
    tmp = Path(tempfile.mkdtemp(prefix="mqteach-bench-grading-"))
    try:
        for folder, stem in SOURCES:
            if (folder / f"{stem}.ipynb").exists():
                assign(folder, tmp / "notebooks", tmp / "dist", only=[stem], run_tests=False)
        known = load_assignments(tmp / "dist" / "autograder")
        subs = []
        for stem in known:
            for k in range(args.copies):
                d = tmp / "subs" / f"{stem}_{k}"
                d.mkdir(parents=True)
                shutil.copy(tmp / "dist" / "solutions" / f"{stem}.ipynb", d / f"{stem}.ipynb")
                subs.append(d / f"{stem}.ipynb")
        limits = Limits(wall=1800.0, cpu=1800)
        for a in known.values():
            a.cases()  # the expected values are computed once per run, before any timing

        def timed(path: Path, slot: int = 0) -> float:
            t0 = time.perf_counter()
            outcome, _ = grade_one(path, known, box, limits, slot)
            assert outcome.error is None, f"{path}: {outcome.error}"
            return time.perf_counter() - t0

        print(f"load average before: {os.getloadavg()[0]:.2f}")
        overheads = []
        t_jobs1 = 0.0
        for path in subs:
            t_grade = timed(path)
            t_plain = plain_kernel(path)
            t_jobs1 += t_grade
            overheads.append(t_grade - t_plain)
            print(
                f"  {path.parent.name:<22} graded {t_grade:6.2f} s, plain kernel {t_plain:6.2f} s"
            )
        from concurrent.futures import ThreadPoolExecutor

        before = machine_speedup()
        t0 = time.perf_counter()
        free = queue.Queue()  # a slot per running job, as grade() hands them out
        for slot in range(2):
            free.put(slot)

        def in_a_slot(path: Path) -> float:
            slot = free.get()
            try:
                return timed(path, slot)
            finally:
                free.put(slot)

        with ThreadPoolExecutor(2) as pool:
            list(pool.map(in_a_slot, subs))
        t_jobs2 = time.perf_counter() - t0
        after = machine_speedup()
        print(row("median overhead per submission", statistics.median(overheads), "s", 3.0))
        print(row("  max overhead", max(overheads), "s"))
        speedup = t_jobs1 / t_jobs2
        print(
            f"{'--jobs 2 vs --jobs 1 speed-up':<46} {speedup:10.3g} x  target 1.7 x "
            f"({'OK' if speedup >= 1.7 else 'MISSED'}; {t_jobs1:.1f} s vs {t_jobs2:.1f} s "
            f"for {len(subs)} submissions)"
        )
        machine = (before + after) / 2
        print(
            f"{'  the machine: two CPU-bound processes':<46} {machine:10.3g} x  "
            f"(before {before:.2f} x, after {after:.2f} x; 2 would be two whole cores)"
        )
        print(
            f"{'--jobs 2 speed-up relative to the machine':<46} {speedup / machine:10.3g}    target 0.85 "
            f"({'OK' if speedup / machine >= 0.85 else 'MISSED'}: 1.7 x of 2)"
        )
        print(f"load average after: {os.getloadavg()[0]:.2f}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
