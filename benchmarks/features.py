"""Feature designs for notebook 07's last question, measured under its grader's rule.

    python -m benchmarks.features [--training-seeds 10] [--jobs 2] [--only NAME ...]

The rule is question 8's hidden test (read here from instructor/07_function_approximation.ipynb,
its one definition): the features sampled at the centres of 0.5 m squares
(:class:`mqteach.learn.features.Sampled`), the library's learner trained on them in the 2 m/s
double gyre (:func:`mqteach.driftworld.approximate.arrivals`: 400 episodes, replay) with 3
hidden training seeds, each policy flown in pymunk in 20 hidden water seeds, and the points
when the pooled arrivals reach ``PASS``. For each design, over training seeds 0..T-1 (not the
grader's), 20 water seeds each: the arrivals per training seed, their mean and minimum, and
the chance that the rule passes it: the share of the T-choose-3 triples of those seeds whose
pooled arrivals reach ``PASS``. What it measured sets ``PASS`` (docs/drift-world.md).
"""

from __future__ import annotations

import argparse
import itertools
import os
import time
from pathlib import Path

import nbformat
import numpy as np

from mqteach.driftworld.approximate import arrivals, drift_features
from mqteach.learn.features import Sampled, TileCoder, dense
from mqteach.model import maps
from mqteach.model.continuous import ContinuousWorld

NOTEBOOK = Path(__file__).resolve().parents[1] / "instructor" / "07_function_approximation.ipynb"
WATER = 20  # water seeds per training seed, as the grader


def rule() -> dict:
    """The constants of question 8's hidden test (SIDE, D_MAX, PASS, TRAINING_SEEDS, ...)."""
    nb = nbformat.read(NOTEBOOK, as_version=4)
    source = next(
        c.source
        for c in nb.cells
        if c.source.startswith("# HIDDEN") and '"my_features"' in c.source
    )
    ns: dict = {}
    exec(source, ns)
    return ns


def designs(world) -> dict:
    """name -> a feature map of (x, y) (sparse, :mod:`mqteach.learn.features`)."""

    def tiles(side, n):
        return TileCoder.of_world(world, tile=float(side), tilings=n)

    class Constant:
        n_features = 1

        def __call__(self, x, y):
            return np.zeros(1, dtype=np.int64), np.ones(1)

    return {
        "library: 1 m cells + 4 m x 8 (729, over the budget)": drift_features(world),
        "2 m tiles x 2 tilings (242: the solution)": tiles(2, 2),
        "3 m tiles x 4 tilings (256)": tiles(3, 4),
        "4 m tiles x 4 tilings (144)": tiles(4, 4),
        "4 m tiles x 2 tilings (72)": tiles(4, 2),
        "5 m tiles x 1 tiling (25)": tiles(5, 1),
        "8 m tiles x 1 tiling (16)": tiles(8, 1),
        "10 m tiles x 1 tiling (9)": tiles(10, 1),
        "1 m cells alone (441, over the budget)": tiles(1, 1),
        "one constant feature (1)": Constant(),
    }


def _run(name: str, seed: int, side: float) -> tuple[str, int, int, float]:
    world = ContinuousWorld.from_grid(maps.wei_ni_2019())
    f = designs(world)[name]
    sampled = Sampled.of(lambda x, y: dense(f, x, y), world, side=side)
    t = time.perf_counter()
    water = range(50_000 + 100 * seed, 50_000 + 100 * seed + WATER)
    got = arrivals(world, sampled, 2.0, seed=10_000 + seed, water_seeds=water)
    return name, seed, int(got.sum()), time.perf_counter() - t


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--training-seeds", type=int, default=10, help="training seeds per design")
    p.add_argument("--jobs", type=int, default=1, help="worker processes (joblib)")
    p.add_argument("--only", nargs="+", default=None, help="designs whose name starts so")
    args = p.parse_args(argv)
    if args.training_seeds < 3:
        raise SystemExit(
            f"--training-seeds must be >= 3 (the grader pools 3), got {args.training_seeds}"
        )
    r = rule()
    world = ContinuousWorld.from_grid(maps.wei_ni_2019())
    names = [
        n for n in designs(world) if args.only is None or any(n.startswith(o) for o in args.only)
    ]
    jobs = [(n, s) for n in names for s in range(args.training_seeds)]
    print(
        f"07 q8's rule: {r['SIDE']} m squares, d <= {r['D_MAX']}, 1-{r['ACTIVE_MAX']} non-zero, "
        f"{len(r['TRAINING_SEEDS'])} training seeds x {len(r['WATER_SEEDS'])} water seeds, "
        f"pass at {r['PASS']:.0%}; load {os.getloadavg()[0]:.2f}",
        flush=True,
    )
    from joblib import Parallel, delayed
    from tqdm.auto import tqdm

    t0 = time.perf_counter()
    out = Parallel(n_jobs=args.jobs, return_as="generator")(
        delayed(_run)(n, s, r["SIDE"]) for n, s in jobs
    )
    rows = list(tqdm(out, total=len(jobs), desc="designs x training seeds", unit="run"))
    k = len(r["TRAINING_SEEDS"])
    print(f"\n{'design':52s} {'arrivals of 20 by training seed':40s} mean  min  P(pass)  s/run")
    for n in names:
        mine = sorted((s, a, t) for name, s, a, t in rows if name == n)
        counts = [a for _, a, _ in mine]
        triples = list(itertools.combinations(counts, k))
        passing = np.mean([sum(c) / (k * WATER) >= r["PASS"] for c in triples])
        print(
            f"{n:52s} {str(counts):40s} {np.mean(counts) / WATER:4.0%} {min(counts) / WATER:4.0%}"
            f"  {passing:6.0%}  {np.mean([t for *_, t in mine]):5.1f}"
        )
    print(f"\n{len(jobs)} runs in {time.perf_counter() - t0:.0f} s; load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
