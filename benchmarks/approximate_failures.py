"""What the failing episodes of the drift world's policies do: ``python -m benchmarks.approximate
--failures`` (docs/drift-world.md).

Every episode runs until the goal or the time limit, so every failure is a time-out; what
tells failures apart is the robot's last :data:`LAST` seconds (:func:`classify`):

* ``shuttle``: it stays within a box of :data:`BOX` m on each side (a boundary the greedy
  move flips on, a wall it pushes into);
* ``swept back``: it ends more than :data:`SWEPT` m further from the goal than the closest
  it came: it got there and the current carried it away again;
* ``short``: neither: still on its way (or as far as it ever got) when the time ran out.

Beside the kind, per failed episode: the distance to the goal at the end, the closest
it came and when, the collisions, and how much of the episode the robot spent touching a wall.
:func:`failures` sums them per strength and controller (pooled over training seeds).
"""

from __future__ import annotations

import numpy as np

LAST = 30.0  # s, the end of an episode that is classified
BOX = 2.0  # m, a shuttle's extent at most (each axis)
SWEPT = 5.0  # m, the distance lost again since the closest approach, beyond which: swept back
KINDS = ("shuttle", "swept back", "short")


def classify(episode, world) -> dict:
    """The kind (module docstring) and the measures of one failed :class:`Episode`."""
    if episode.metrics["success"]:
        raise ValueError("classify takes a failed episode (success False), got a success")
    times, positions = episode.times, episode.positions
    late = times >= times[-1] - LAST
    span = np.ptp(positions[late], axis=0)
    gx, gy = world.goal
    distance = np.hypot(positions[:, 0] - gx, positions[:, 1] - gy)
    if span.max() <= BOX:
        kind = "shuttle"
    elif distance[-1] - distance.min() > SWEPT:
        kind = "swept back"
    else:
        kind = "short"
    return {
        "kind": kind,
        "final_distance": float(distance[-1]),
        "closest": float(distance.min()),
        "closest_at": float(times[distance.argmin()]),
        "collisions": int(episode.metrics["collisions"]),
        "contact_share": float(episode.metrics["contact_time"] / times[-1]),
    }


def _seed_failures(world, controllers, current, strength, seed):
    """The failures of one water seed: (label, classify(...)) for each controller that fails."""
    from mqteach.driftworld import make_current, simulate

    water = make_current(current, world, strength, seed=seed)
    out = []
    for label, ctrl in controllers.items():
        ep = simulate(world, water, ctrl, seed=seed)
        out.append((label, None if ep.metrics["success"] else classify(ep, world)))
    return out


def failures(world, lineup, strengths, seeds: int, jobs: int = 1) -> list[dict]:
    """One row per strength and controller (training seeds pooled): episodes, failures,
    the count of each kind, the median distance to the goal at the end (and its range), the
    median closest approach and its median time, and the mean collisions and wall-contact share of the failed episodes."""
    from mqteach.driftworld.lineup import strategy_of
    from mqteach.parallel import run_tasks

    rows = []
    for s in strengths:
        controllers = lineup(float(s))
        tasks = [(world, controllers, lineup.current, float(s), seed) for seed in range(seeds)]
        by: dict = {}
        for result in run_tasks(_seed_failures, tasks, jobs):
            for label, failure in result:
                by.setdefault(strategy_of(label), []).append(failure)
        for name, outcomes in by.items():
            failed = [f for f in outcomes if f is not None]
            row = {"strength": float(s), "controller": name, "n": len(outcomes)}
            row["failures"] = len(failed)
            for kind in KINDS:
                row[kind] = sum(f["kind"] == kind for f in failed)
            nan = float("nan")
            final = [f["final_distance"] for f in failed]
            row["final_distance"] = float(np.median(final)) if failed else nan
            row["final_min"] = min(final) if failed else nan
            row["final_max"] = max(final) if failed else nan
            for key in ("closest", "closest_at"):
                row[key] = float(np.median([f[key] for f in failed])) if failed else nan
            for key in ("collisions", "contact_share"):
                row[key] = float(np.mean([f[key] for f in failed])) if failed else nan
            rows.append(row)
    return rows


__all__ = ["BOX", "KINDS", "LAST", "SWEPT", "classify", "failures"]
