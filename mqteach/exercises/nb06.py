"""Exercises of notebook 06, the drift world. Every right answer is computed by the
library (the physics, the discretisation, the evaluation), never typed in."""

from __future__ import annotations

import numpy as np

from .. import maps
from . import close, exercise

NB = "06_drift_world"

# Exercise 2: heading straight upstream against a uniform current.
UPSTREAM_CURRENT = 0.4  # m/s, flowing north
# Exercise 3: the drift probability of a uniform stream.
STREAM = 0.45  # m/s
# Exercise 4: the A* plan follower in the double gyre.
GYRE_STRENGTH, GYRE_SEEDS = 2.5, 10


def _world():
    from ..continuous import ContinuousWorld

    return ContinuousWorld.from_grid(maps.wei_ni_2019())


@exercise(NB, "top_speed")
def top_speed(answer):
    """Still-water top speed (m/s) of Robot(max_thrust=3.0, drag=1.5)."""
    from ..driftworld import Robot

    right = Robot(max_thrust=3.0, drag=1.5).top_speed
    if close(answer, right):
        return True, f"right: F_max / c = 3 / 1.5 = {right:g} m/s"
    return False, "at top speed thrust and drag balance: F_max = c v"


@exercise(NB, "upstream_speed")
def upstream_speed(answer):
    """Steady ground speed (m/s) of the default robot at full thrust straight
    against a 0.4 m/s current (measured in the simulator)."""
    from ..driftworld import ConstantThrust, Robot, make_current, simulate
    from ..driftworld.simulate import DT

    world, robot = _world(), Robot()
    water = make_current("uniform", world, UPSTREAM_CURRENT, seed=0, gust=0.0)
    south = ConstantThrust((0.0, robot.max_thrust), label="south")  # y grows south
    ep = simulate(world, water, south, robot, start=(0.5, 0.5), start_jitter=0.0, time_limit=8.0)
    last = round(1.0 / DT)  # steps in the last second
    right = float(np.diff(ep.positions[-last - 1 :, 1]).mean() / DT)
    if close(answer, right, rtol=0.02, atol=0.01):
        return True, f"right: about {right:.3f} m/s, the top speed minus the current"
    return False, "in steady state F + c (u - v) = 0: solve for the ground speed v"


@exercise(NB, "drift_prob")
def drift_prob(answer):
    """The drift probability discretise() gives a cell of a uniform 0.45 m/s stream
    (default robot)."""
    from ..driftworld import make_current
    from ..driftworld.discretise import discretise

    grid = discretise(make_current("uniform", _world(), STREAM, seed=0))
    right = float(grid.drift_prob[0, 0])
    if close(answer, right):
        return True, f"right: p = |u| / v_top = {right:g}"
    return False, "one move takes h / v_top seconds; the current carries |u| h / v_top in it"


@exercise(NB, "astar_success")
def astar_success(answer):
    """Success rate of the A* plan follower (weights (0.5, 0.5)) in the double gyre
    at 2.5 m/s over seeds 0-9."""
    from mqteach.baselines.astar import astar

    from ..driftworld import PlanFollower
    from ..driftworld.evaluate import evaluate, summarise

    world = _world()
    follower = PlanFollower(astar(world.grid, weights=(0.5, 0.5)), label="A*")
    rows = evaluate(world, [follower], "double-gyre", GYRE_STRENGTH, GYRE_SEEDS, progress=False)
    right = summarise(rows)[0]["success_rate"]
    if close(answer, right):
        return True, f"right: {right:g} (the same seeds give the same number)"
    return False, "evaluate(world, [follower], 'double-gyre', 2.5, seeds=10), then summarise"
