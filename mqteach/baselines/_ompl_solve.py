"""The OMPL side of :func:`mqteach.baselines.ompl_planners.plan_ompl`: one planning problem in,
plain lists out.

It reads a problem made of builtins only (no numpy, no mqteach) and returns one, so
it runs the same in this process or in a fresh one:
``python path/to/_ompl_solve.py IN OUT`` reads a pickled problem from IN and writes
the pickled answer to OUT. The fresh process runs this file as a script, not as
``-m mqteach.baselines._ompl_solve``, so that it imports only OMPL and its two
plain-Python siblings (not mqteach, numpy or the package's ``__init__``): a start
costs the interpreter and OMPL, nothing more. A fresh process is how a seed gives the same
plan on every call: OMPL takes its seed once per process, before any planner
exists (``ou.RNG.setSeed``), and keeps drawing from that stream afterwards.
Every OMPL object lives inside :func:`solve`, so none is alive at interpreter
exit (nanobind reports those as leaks on stderr).
"""

from __future__ import annotations

import math
import pickle
import sys
import time

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

if __package__:
    from .clearance import DiscChecker
    from .danger_field import DangerField
else:  # run as a script (see above): this file's folder is sys.path[0]
    from clearance import DiscChecker
    from danger_field import DangerField

LOG_LEVELS = {"none": ou.LOG_NONE, "error": ou.LOG_ERROR, "warn": ou.LOG_WARN, "info": ou.LOG_INFO}
FROZEN_SOLVE_SECONDS = 1.0  # PRM*: how long to wait for start and goal to join the roadmap
_seed_in_force: list = []  # the seed this process's OMPL RNG was given, if any

ou.setLogLevel(ou.LOG_NONE)


def _make_objective(si, problem, field):
    """OMPL's C++ path length, or a Python objective
    ``(w_path L + w_safety int danger ds) / h`` with the admissible heuristics
    ``w_path * distance / h`` for motions and cost-to-go (danger >= 0)."""
    w_path, w_safety = problem["weights"]
    h = problem["cell_size"]
    if w_safety == 0.0:
        return ob.PathLengthOptimizationObjective(si)

    class DangerWeighted(ob.OptimizationObjective):
        def stateCost(self, s):
            return ob.Cost(0.0)

        def motionCost(self, a, b):
            ax, ay, bx, by = a[0], a[1], b[0], b[1]
            length = math.hypot(bx - ax, by - ay)
            return ob.Cost((w_path * length + w_safety * field.integral(ax, ay, bx, by)) / h)

        def motionCostHeuristic(self, a, b):
            return ob.Cost(w_path * math.hypot(b[0] - a[0], b[1] - a[1]) / h)

        # BIT* calls this; Informed RRT*'s rejection sampler does not (it wants
        # setCostToGoHeuristic, which takes no Python callable in OMPL 2.0).
        def costToGo(self, state, goal):
            d = math.hypot(state[0] - gx, state[1] - gy) - tol
            return ob.Cost(w_path * max(0.0, d) / h)

    gx, gy = problem["goal"]
    tol = problem["goal_tolerance"]
    obj = DangerWeighted(si)
    return obj


def solve(problem: dict) -> dict:
    """Plan one problem (see :func:`mqteach.baselines.ompl_planners.plan_ompl` for the keys)."""
    # Over 80 lines on purpose: every OMPL object must live in this one frame, so that
    # none outlives the call (module docstring); splitting it would pass them around.
    ou.setLogLevel(LOG_LEVELS[problem["log_level"]])
    seed = problem["seed"]
    seeded = False
    if seed is not None and not _seed_in_force:
        ou.RNG.setSeed(int(seed) + 1)  # OMPL refuses 0 (it would use 1: seeds 0, 1 alike)
        _seed_in_force.append(int(seed))
        seeded = True

    checker = DiscChecker(problem["rects"], problem["width"], problem["height"], problem["radius"])
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0)
    bounds.setHigh(0, problem["width"])
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, problem["height"])
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    si = ss.getSpaceInformation()
    ss.setStateValidityChecker(lambda s: checker.state_free(s[0], s[1]))

    class ExactMotions(ob.MotionValidator):
        """The swept disc, exactly (no sampling along the motion)."""

        def checkMotion(self, a, b, *rest):
            return checker.motion_free(a[0], a[1], b[0], b[1])

    validator = ExactMotions(si)
    si.setMotionValidator(validator)

    field = None
    if problem["weights"][1] > 0.0:
        field = DangerField(problem["raster"], problem["spacing"], problem["cell_size"])
    ss.setOptimizationObjective(_make_objective(si, problem, field))

    start, goal = space.allocState(), space.allocState()
    start[0], start[1] = problem["start"]
    goal[0], goal[1] = problem["goal"]
    ss.setStartAndGoalStates(start, goal, problem["goal_tolerance"])
    name = problem["planner"]
    planner = getattr(og, name)(si)
    ss.setPlanner(planner)

    # The iteration count each planner exposes; RRTConnect has none: its motion checks.
    if name == "PRMstar":
        count = planner.milestoneCount
    elif name == "RRTConnect":

        def count():
            return checker.motions_checked

    else:
        count = planner.numIterations
    budget, limit = problem["iterations"], problem["time_limit"]
    # Always a wall-clock bound (see mqteach.baselines.ompl_planners): "safety" when it, not the
    # caller's time_limit, is what stops the planner.
    safety = problem.get("safety_timeout")
    stopped = []
    t0 = time.perf_counter()

    def stop() -> bool:
        if budget is not None and count() >= budget:
            stopped.append("iterations")
            return True
        elapsed = time.perf_counter() - t0
        if limit is not None and elapsed >= limit:
            stopped.append("time")
            return True
        if safety is not None and elapsed >= safety:
            stopped.append("safety")
            return True
        return False

    if name != "PRMstar":
        ss.solve(ob.PlannerTerminationCondition(stop))
    elif budget is None:
        # Time only: PRM*'s own threads, a C++ condition (a Python one deadlocks PRM*).
        seconds = limit if safety is None else min(limit, safety)
        ss.solve(ob.timedPlannerTerminationCondition(seconds))
        stopped.append("time" if seconds == limit else "safety")
    else:
        # Reproducible PRM*: grow the roadmap in this thread up to the budget, freeze
        # it (no new valid states), then let solve() add start and goal and return the
        # roadmap's cheapest path at once (any cost satisfies the threshold).
        ss.setup()
        planner.growRoadmapPtc(ob.PlannerTerminationCondition(stop))
        checker.freeze([problem["start"], problem["goal"]])
        ss.getProblemDefinition().getOptimizationObjective().setCostThreshold(ob.Cost(math.inf))
        ss.solve(ob.timedPlannerTerminationCondition(FROZEN_SOLVE_SECONDS))
    exact = bool(ss.haveExactSolutionPath())
    approximate = bool(ss.haveSolutionPath()) and not exact
    if exact and problem["simplify"]:
        ss.simplifySolution()
    elapsed = time.perf_counter() - t0
    waypoints = []
    if exact or approximate:
        waypoints = [(s[0], s[1]) for s in ss.getSolutionPath().getStates()]
    return {
        "exact": exact,
        "approximate": approximate,
        "waypoints": waypoints,
        "iterations": int(count()),
        "time": elapsed,
        "stopped_by": stopped[0] if stopped else "planner",
        "seed": _seed_in_force[0] if (seeded and seed is not None) else None,
        "states_checked": checker.states_checked,
        "motions_checked": checker.motions_checked,
    }


def main(argv) -> int:
    src, dst = argv
    with open(src, "rb") as f:
        problem = pickle.load(f)
    answer = solve(problem)
    with open(dst, "wb") as f:
        pickle.dump(answer, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
