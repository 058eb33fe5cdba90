"""The kinematic training model of the drift world: where the linear learner trains.

The continuous kinematic model of
the robot in the same current. A decision is one of the grid's 8 moves (drow, dcol),
held for the time the move takes in still water, |d| h / v_top (one second per cell
for the default robot): the robot's ground velocity is v_top times the move's
direction plus the water's velocity u(x, y, t) at its position, integrated in steps
of at most ``substep`` seconds. Inertia is left out (the drag's time constant M / c
is 0.5 s, half a move); a substep that would put the robot's disc into a wall or an
obstacle is a collision, and the robot slides along the wall: it keeps the component of
the substep that stays free (x first, else y; neither: it stays for that substep), and
the move goes on, as the pymunk disc slides along what it touches. (Until this
release a collision ended the move where it was: the DP policy of the grid, flown in
that model, arrived in 70 % / 57 % of the episodes at 1 / 3 m/s, where it arrives in
100 % in pymunk and in the sliding model; ``python -m benchmarks.approximate
--diagnose`` measures it.) Vector reward, as the
grid's: path = -|d| h (the commanded move), safety = -(the continuous danger field at
the new position, :meth:`~mqteach.model.continuous.ContinuousWorld.danger`, looked up on a
raster of ``RASTER`` m) - the grid's collision penalty if it collided. Terminal
on entering the goal cell, as in the grid: from anywhere in that cell the controller flies
straight at the goal (:class:`~.approximate_policy.ApproximatePolicy`). (Until this release the model ended an
episode only within the goal radius, 0.5 m of the goal: in still water, where every move
is exactly one cell, a robot whose position is offset from the cell centres by more than
0.5 m can never land there, and about a fifth of the exploring starts wandered the
episode out next to the goal, teaching the goal cell's neighbours that it is worth
nothing; started at the DP weights, the one-sample learner's policy then arrived in none of
the still-water episodes.) Each episode meets one of ``pool`` currents, seeded from the
environment's ``seed`` (gusts and the gyre's phase), never the evaluation seeds'.

Why not pymunk itself: it is the same current and the same walls, and one simulated
second costs about 30 times less in the kinematic model (0.03 ms against 0.85 ms on
the project's machine: ``python -m benchmarks.approximate`` prints both), which makes
training about ten times faster once the learner's own work is counted (some 3-4 s
for 400 episodes instead of half a minute or more): the difference between a
classroom cell and a coffee break. The policy is then evaluated in pymunk with
everything else, so the model's error shows in the numbers.
"""

from __future__ import annotations

import math

import numpy as np

from ..learn.splitmix import uniform
from ..model.actions import MOVES_8
from ..validation import check_nonnegative
from .currents import make_current
from .robot import Robot
from .simulate import START_JITTER

RASTER = 0.05  # m, the resolution of the free-space and danger lookups
SUBSTEP = 0.25  # s, the longest integration step of the kinematic model
ANYWHERE = 0.5  # the share of training episodes that start at a random free position
POOL = 8  # currents met in training (their seeds drawn from the env's seed)
TRAIN_SEED_BASE = 1_000_000  # training currents' seeds start here: never an evaluation seed


class KinematicDrift:
    """The kinematic training model of the drift world (:mod:`mqteach.driftworld.kinematic`).

    Args:
        world: the ContinuousWorld; current: a current's name; strength: m/s.
        robot: the Robot (default ``Robot()``); seed: seeds the pool of currents.
        pool: how many differently seeded currents the episodes cycle through (drawn
            per episode); substep: s; current_options: extra :func:`make_current` arguments.
        anywhere: the probability that an episode starts at a uniformly random free
            position (exploring starts) instead of the world's start.

    State: ``(x, y, t, current index)``; ``observation`` gives ``(x, y)``.
    """

    n_objectives = 2

    def __init__(
        self,
        world,
        current: str = "double-gyre",
        strength: float = 1.0,
        robot: Robot | None = None,
        seed: int = 0,
        pool: int = POOL,
        substep: float = SUBSTEP,
        current_options: dict | None = None,
        anywhere: float = ANYWHERE,
    ):
        from ..validation import check_probability

        self.anywhere = check_probability("anywhere", anywhere)
        self.world = world
        self.robot = Robot() if robot is None else robot
        if not isinstance(self.robot, Robot):
            raise TypeError(f"robot must be a Robot, got {type(self.robot).__name__}")
        if isinstance(pool, bool) or not isinstance(pool, int) or pool < 1:
            raise ValueError(f"pool must be an integer >= 1, got {pool!r}")
        self.substep = check_nonnegative("substep", substep)
        if self.substep == 0:
            raise ValueError("substep must be > 0 seconds, got 0")
        seeds = np.random.default_rng(seed).integers(0, 2**31, size=pool) + TRAIN_SEED_BASE
        options = dict(current_options or {})
        self.currents = [
            make_current(current, world, strength, seed=int(s), **options) for s in seeds
        ]
        self.moves = [tuple(m) for m in MOVES_8]
        self.n_actions = len(self.moves)
        grid = world.grid
        self.collision_penalty = float(grid.collision_penalty)
        self._free, self._danger = _rasters(world, self.robot.radius)
        self._nx, self._ny = self._free.shape[1], self._free.shape[0]
        # the same rasters as lists: step reads one entry per substep, faster from a list
        self._free_rows, self._danger_rows = self._free.tolist(), self._danger.tolist()
        gx, gy = world.goal
        fy, fx = np.nonzero(self._free)
        px, py = (fx + 0.5) * RASTER, (fy + 0.5) * RASTER
        gr, gc = grid.goal
        h = world.cell_size
        self._goal_box = (gc * h, (gc + 1) * h, gr * h, (gr + 1) * h)  # x0, x1, y0, y1
        away = (np.floor(px / h) != gc) | (np.floor(py / h) != gr)
        self._anywhere = np.column_stack([px[away], py[away]]).tolist()
        v = self.robot.top_speed
        h = world.cell_size
        # per move: (ground velocity without water (vx, vy), duration, path reward)
        self._plan = []
        for dr, dc in self.moves:
            length = math.hypot(dr, dc)
            self._plan.append((v * dc / length, v * dr / length, length * h / v, -length * h))

    def reset(self, key):
        """A current from the pool and a start: with probability ``anywhere`` any free
        position (exploring starts), else in the start jitter's disc around the start."""
        u1, key = uniform(key)
        u2, key = uniform(key)
        u3, key = uniform(key)
        u4, key = uniform(key)
        which = min(int(u3 * len(self.currents)), len(self.currents) - 1)
        if u4 < self.anywhere:
            x, y = self._anywhere[min(int(u1 * len(self._anywhere)), len(self._anywhere) - 1)]
            return (x, y, 0.0, which), key
        sx, sy = self.world.start
        rad = START_JITTER * self.world.cell_size * math.sqrt(u1)
        ang = 2 * math.pi * u2
        return (sx + rad * math.cos(ang), sy + rad * math.sin(ang), 0.0, which), key

    def observation(self, state):
        return state[0], state[1]

    def _cell(self, x, y):
        i = min(max(int(y / RASTER), 0), self._ny - 1)
        j = min(max(int(x / RASTER), 0), self._nx - 1)
        return i, j

    def step(self, state, a, key):
        """``(state2, reward (2,), terminal, collided, key)`` of move ``a``."""
        x, y, t, which = state
        # the unchecked velocity (the simulator's path): the checks cost more than the field
        velocity = self.currents[which]._velocity
        vx, vy, duration, path = self._plan[a]
        n = max(1, math.ceil(duration / self.substep - 1e-9))
        dt = duration / n
        x0, x1, y0, y1 = self._goal_box
        free, top, right = self._free_rows, self._ny - 1, self._nx - 1
        collided = terminal = False
        for _ in range(n):
            u, v = velocity(x, y, t)
            nx, ny = x + (vx + u) * dt, y + (vy + v) * dt
            t += dt
            # self._cell(nx, ny), inlined: this loop is most of a training run's time
            i = min(max(int(ny / RASTER), 0), top)
            j = min(max(int(nx / RASTER), 0), right)
            if not free[i][j]:
                # a contact: slide along the wall (keep the component of the step that
                # stays free, x first), as the pymunk disc does, or stay if neither does
                collided = True
                if free[min(max(int(y / RASTER), 0), top)][j]:
                    ny = y
                elif free[i][min(max(int(x / RASTER), 0), right)]:
                    nx = x
                else:
                    continue
            x, y = nx, ny
            if x0 <= x < x1 and y0 <= y < y1:  # the goal cell (:mod:`mqteach.driftworld.kinematic`)
                terminal = True
                break
        i, j = self._cell(x, y)
        safety = -self._danger_rows[i][j]
        if collided:
            safety -= self.collision_penalty
        return (x, y, t, which), np.array([path, safety]), terminal, collided, key

    def __repr__(self) -> str:
        c = self.currents[0]
        return f"KinematicDrift({c.name} {c.strength:g} m/s, pool of {len(self.currents)})"


def _rasters(world, radius: float):
    """(free, danger) on a raster of RASTER m: the robot's disc clear of walls at each
    raster cell's centre; the continuous danger field there."""
    nx = math.ceil(world.width / RASTER)
    ny = math.ceil(world.height / RASTER)
    xs = (np.arange(nx) + 0.5) * RASTER
    ys = (np.arange(ny) + 0.5) * RASTER
    X, Y = np.meshgrid(xs, ys)
    return world.clearance(X, Y) > radius, world.danger(X, Y)


__all__ = ["KinematicDrift"]
