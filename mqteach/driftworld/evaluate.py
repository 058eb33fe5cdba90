"""Many seeded episodes, many controllers: the drift world's tidy table.

``evaluate`` runs every controller on every seed under one current and strength
and returns one row (a dict) per episode; ``sweep`` repeats it over strengths;
``summarise`` groups rows into means; ``format_table`` prints them. Episode seed s
makes the current with seed s (its gusts, the gyre's phase) and starts the episode
with seed s, so every controller meets the same water from the same start, and
the same seeds give the same table.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping

import numpy as np

from ..validation import check_flag, check_jobs, check_memory, short_repr
from .currents import check_strengths, make_current
from .robot import Robot
from .simulate import DT, METRICS, START_JITTER, TIME_LIMIT, _checked, simulate

KEYS = ("current", "strength", "controller", "seed")
# The columns of summarise(): the episode count, the success rate, then the mean of
# every other metric of simulate.METRICS (time_to_goal over successful episodes only).
SUMMARY = ("n", "success_rate", *(m for m in METRICS if m != "success"))
# Memory of one row (a dict of KEYS and METRICS): what a sweep keeps per episode.
ROW_BYTES = 1200


def _check_rows(n_rows: int, name: str, value) -> None:
    check_memory(
        name,
        value,
        n_rows * ROW_BYTES,
        f"{n_rows:,} episodes, one row of about {ROW_BYTES} bytes each",
    )


def _seeds(seeds) -> list[int]:
    """A count N (seeds 0..N-1) or the seeds themselves (ints >= 0). A string is
    neither: ``"123"`` would otherwise run the seeds 1, 2, 3."""
    if isinstance(seeds, numbers.Integral) and not isinstance(seeds, bool | np.bool_):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1 (a count) or a list of seeds, got {seeds!r}")
        _check_rows(int(seeds), "seeds", seeds)  # before the list of seeds is made
        return list(range(int(seeds)))
    allowed = "a count (an int >= 1) or an iterable of seeds (ints >= 0)"
    if isinstance(seeds, str | bytes) or not isinstance(seeds, Iterable):
        raise TypeError(f"seeds must be {allowed}, got {short_repr(seeds)}")
    out = []
    for s in seeds:
        if isinstance(s, bool | np.bool_) or not isinstance(s, numbers.Integral):
            raise TypeError(f"seeds must be {allowed}, got the element {short_repr(s)}")
        if s < 0:
            raise ValueError(f"seeds must be {allowed}, got the seed {s!r}")
        out.append(int(s))
    if not out:
        raise ValueError("seeds must not be empty")
    return out


def _controllers(controllers) -> list:
    if isinstance(controllers, str | bytes) or not isinstance(controllers, Iterable | Mapping):
        raise TypeError(
            f"controllers must be a list or dict of controllers, got {short_repr(controllers)}"
        )
    items = list(controllers.values()) if isinstance(controllers, Mapping) else list(controllers)
    if not items:
        raise ValueError("controllers must hold at least one controller")
    for c in items:
        if not isinstance(getattr(c, "label", None), str) or not callable(
            getattr(c, "thrust", None)
        ):
            raise TypeError(
                "controllers must hold controllers (a str label, reset() and thrust(), as in "
                f"mqteach.driftworld.controllers), got {short_repr(c)}"
            )
    labels = [c.label for c in items]
    if len(set(labels)) != len(labels):
        raise ValueError(f"controllers must have distinct labels, got {labels}")
    return items


def evaluate(
    world,
    controllers,
    current: str = "double-gyre",
    strength: float = 0.5,
    seeds=10,
    robot=None,
    dt: float = DT,
    time_limit: float = TIME_LIMIT,
    progress: bool = True,
    current_options: dict | None = None,
    jobs: int = 1,
    starts=None,
) -> list[dict]:
    """One row per (controller, seed): :data:`KEYS` and the episode's :data:`METRICS`.

    Args:
        world: the ContinuousWorld.
        controllers: a list of controllers (distinct ``label``) or a dict of them.
        current: a current's name (:data:`mqteach.driftworld.currents.CURRENTS`).
        strength: its peak speed, m/s.
        seeds: a count N (seeds 0..N-1) or the seeds themselves.
        progress: show a tqdm progress bar.
        current_options: extra arguments of :func:`make_current`.
        jobs: worker processes (joblib; -1: one per core), or the workers of the
            joblib backend in force (``joblib.parallel_backend("dask")``). Every
            episode's seed is its own, so the rows are the same for every ``jobs``.
        starts: one start (x, y) in m per seed, or None for ``world.start`` (with
            :func:`simulate`'s jitter).
    """
    return sweep(
        world, controllers, current, [strength], seeds, progress=progress, robot=robot, dt=dt,
        time_limit=time_limit, current_options=current_options, jobs=jobs, starts=starts,
        _desc=f"{current} {strength:g}" if isinstance(strength, numbers.Real) else current,
    )  # fmt: skip


def _seed_rows(world, items, current, strength, seed, options, robot, dt, time_limit, start=None):
    """The rows of one seed, one per controller: a task of :func:`sweep` (every
    controller meets the current of this seed, from the start of this seed)."""
    water = make_current(current, world, strength, seed=seed, **options)
    rows = []
    for ctrl in items:
        ep = simulate(
            world, water, ctrl, robot=robot, seed=seed, dt=dt, time_limit=time_limit, start=start
        )
        rows.append(
            {
                "current": current,
                "strength": float(strength),
                "controller": ctrl.label,
                "seed": seed,
                **ep.metrics,
            }
        )
    return rows


def _starts(starts, n: int) -> list:
    """One start per seed: ``[None] * n`` for the world's start, else n (x, y) points."""
    if starts is None:
        return [None] * n
    if isinstance(starts, str) or not isinstance(starts, Iterable):
        raise TypeError(f"starts must be a list of (x, y) points or None, got {short_repr(starts)}")
    starts = list(starts)
    if len(starts) != n:
        raise ValueError(f"starts must hold one (x, y) per seed: {n} seeds, got {len(starts)}")
    return [tuple(float(v) for v in xy) for xy in starts]


def sweep(
    world,
    lineup: Callable | Mapping | Iterable,
    current: str = "double-gyre",
    strengths=(0.0, 0.25, 0.5, 0.75, 1.0),
    seeds=10,
    progress: bool = True,
    robot=None,
    dt: float = DT,
    time_limit: float = TIME_LIMIT,
    current_options: dict | None = None,
    jobs: int = 1,
    starts=None,
    _desc: str | None = None,
) -> list[dict]:
    """:func:`evaluate` at each strength; ``lineup(strength)`` may build the
    controllers for each (a learned policy trained for that current), or be fixed.

    The controllers of every strength are built first (here, in order: training is
    seeded by the lineup); then every (strength, seed) is one task, run in order or by
    ``jobs`` workers (:func:`mqteach.parallel.run_tasks`): the same rows, in the same
    order, for every ``jobs``."""
    from tqdm.auto import tqdm

    from ..parallel import run_tasks

    strengths = check_strengths(strengths)
    seed_list = _seeds(seeds)
    progress = check_flag("progress", progress)
    jobs = check_jobs("jobs", jobs)
    if current_options is not None and not isinstance(current_options, Mapping):
        raise TypeError(
            f"current_options must be a dict of make_current's options or None, "
            f"got {short_repr(current_options)}"
        )
    options = dict(current_options or {})  # make_current refuses the names it does not take
    robot = Robot() if robot is None else robot
    starts = _starts(starts, len(seed_list))
    tasks = []
    for s in strengths:
        water = make_current(current, world, s, seed=0, **options)  # checked before any run
        _checked(world, water, robot, dt, time_limit, START_JITTER, None)
        items = _controllers(lineup(s) if callable(lineup) else lineup)
        _check_rows(len(items) * len(seed_list) * len(strengths), "seeds", seeds)
        tasks += [(world, items, current, s, seed, options, robot, dt, time_limit, start)
                  for seed, start in zip(seed_list, starts, strict=True)]  # fmt: skip
    total = sum(len(t[1]) for t in tasks)
    rows = []
    with tqdm(total=total, disable=not progress, desc=_desc or f"{current} sweep") as bar:
        for part in run_tasks(_seed_rows, tasks, jobs, on_result=lambda r: bar.update(len(r))):
            rows += part
    return rows


def summarise(rows: list[dict], by=("current", "strength", "controller")) -> list[dict]:
    """Means over the episodes of each group, in first-seen order.

    The columns are :data:`SUMMARY` after the ``by`` keys: ``n`` the episodes,
    ``success_rate`` the fraction of successes, ``time_to_goal`` the mean over
    successful episodes (nan if none), every other metric the mean over all episodes.
    """
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[k] for k in by), []).append(row)
    out = []
    for key, members in groups.items():
        summary = dict(zip(by, key, strict=True))
        summary["n"] = len(members)
        summary["success_rate"] = float(np.mean([m["success"] for m in members]))
        for name in SUMMARY[2:]:
            kept = [m for m in members if m["success"]] if name == "time_to_goal" else members
            summary[name] = float(np.mean([m[name] for m in kept])) if kept else math.nan
        out.append(summary)
    return out


def to_array(rows: list[dict]) -> np.ndarray:
    """The rows as a numpy structured array (one field per column)."""
    if not rows:
        raise ValueError("rows must not be empty")
    names = list(rows[0])
    dtypes = []
    for name in names:
        v = rows[0][name]
        if isinstance(v, str):
            dtypes.append((name, f"U{max(len(r[name]) for r in rows)}"))
        elif isinstance(v, bool | np.bool_):
            dtypes.append((name, bool))
        elif isinstance(v, numbers.Integral):
            dtypes.append((name, np.int64))
        else:
            dtypes.append((name, float))
    return np.array([tuple(r[n] for n in names) for r in rows], dtype=dtypes)


def format_table(rows: list[dict], columns=None, digits: int = 2) -> str:
    """A plain-text table of ``rows`` (dicts), one line each, columns aligned."""
    if not rows:
        return "(no rows)"
    columns = list(rows[0]) if columns is None else list(columns)

    def cell(v):
        if isinstance(v, bool | np.bool_):
            return "yes" if v else "no"
        if isinstance(v, numbers.Integral):
            return str(v)
        if isinstance(v, numbers.Real):
            return "nan" if math.isnan(v) else f"{v:.{digits}f}"
        return str(v)

    body = [[cell(r[c]) for c in columns] for r in rows]
    widths = [max(len(c), *(len(b[i]) for b in body)) for i, c in enumerate(columns)]
    lines = ["  ".join(c.rjust(w) for c, w in zip(columns, widths, strict=True))]
    lines.append("  ".join("-" * w for w in widths))
    lines += ["  ".join(v.rjust(w) for v, w in zip(b, widths, strict=True)) for b in body]
    return "\n".join(lines)


__all__ = [
    "KEYS",
    "METRICS",
    "SUMMARY",
    "evaluate",
    "format_table",
    "summarise",
    "sweep",
    "to_array",
]
