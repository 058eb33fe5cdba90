"""A continuous current as the grid's drift: the MDP a learned policy is trained on.

In one move the robot crosses a cell in tau = h / v_top (h the cell size, v_top the
robot's still-water top speed). A current of mean velocity u_bar over a cell
carries it |u_bar| tau = (|u_bar| / v_top) h in that time. The grid's drift rule
adds one whole cell along the drift with probability p, an expected displacement
of p cells; matching the two,

    drift(cell) = the move (of the grid's 4 or 8) nearest in direction to u_bar,
    p(cell)     = min(|u_bar| / v_top, cap),

with u_bar averaged over sample points in the cell and over one period of a
time-varying field, gusts excluded (the learner meets them as noise). ``cap`` < 1
keeps every move possible, so the goal stays reachable. For the ``"grid-drift"``
current this returns the grid's own drift with p = strength / v_top (at strength
0.3 and the default robot, :func:`mqteach.maps.wei_ni_2019` exactly).
"""

from __future__ import annotations

import numpy as np

from .._checks import check_probability
from .robot import Robot

SUBSAMPLES = 3  # per axis, points averaged in each cell
TIME_SAMPLES = 24  # over one period of a time-varying field


def mean_cell_velocity(current, times=None) -> np.ndarray:
    """(H, W, 2) the current's mean (u, v) over each cell (and over ``times``)."""
    world = current.world
    H, W = world.grid.shape
    h = world.cell_size
    if times is None:
        period = getattr(current, "period", None)
        times = [0.0] if period is None else np.arange(TIME_SAMPLES) * period / TIME_SAMPLES
    offs = (np.arange(SUBSAMPLES) + 0.5) / SUBSAMPLES
    # Sample points: (H, SUB, W, SUB) grid of x, y.
    ys = ((np.arange(H)[:, None] + offs[None, :]) * h).reshape(-1)
    xs = ((np.arange(W)[:, None] + offs[None, :]) * h).reshape(-1)
    X, Y = np.meshgrid(xs, ys)
    U = np.zeros(X.shape)
    V = np.zeros(X.shape)
    for t in times:
        u, v = current.field(X, Y, float(t), gust=False)
        U += u
        V += v
    U /= len(times)
    V /= len(times)
    U = U.reshape(H, SUBSAMPLES, W, SUBSAMPLES).mean(axis=(1, 3))
    V = V.reshape(H, SUBSAMPLES, W, SUBSAMPLES).mean(axis=(1, 3))
    return np.stack([U, V], axis=-1)


def discretise(current, robot: Robot | None = None, cap: float = 0.95, times=None):
    """The world's GridWorld with drift and drift_prob matching ``current`` (module
    docstring): the grid MDP on which a policy for that current is learned."""
    robot = Robot() if robot is None else robot
    cap = check_probability("cap", cap)
    if cap >= 1.0:
        raise ValueError(f"cap must be < 1 (so every move stays possible), got {cap!r}")
    grid = current.world.grid
    mean = mean_cell_velocity(current, times)
    speed = np.hypot(mean[..., 0], mean[..., 1])
    moves = grid.moves.astype(float)  # (A, 2) (drow, dcol); in (x, y) that is (dcol, drow)
    unit = moves[:, ::-1] / np.hypot(moves[:, 0], moves[:, 1])[:, None]
    best = np.argmax(mean @ unit.T, axis=-1)  # the move nearest in direction
    drift = grid.moves[best].copy()
    prob = np.minimum(speed / robot.top_speed, cap)
    drift[speed == 0] = 0
    prob[speed == 0] = 0.0
    return grid.replace(drift=drift, drift_prob=prob)
