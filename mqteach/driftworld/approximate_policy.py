"""The controller of a linear vector Q-learner's policy in the pymunk drift world.

The greedy move argmax_a SOF(W_a phi(x, y))
at the robot's position, decided as the training model decides (once per move, held for
the move's duration), flown at top speed with drag feed-forward,
``F = c v* + kv (v* - v)`` (as :class:`~.controllers.LearnedPolicy`), and straight at
the goal within its cell.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.actions import MOVES_8
from ..validation import check_nonnegative, check_weights, short_repr


class ApproximatePolicy:
    """Drive the pymunk robot with the greedy moves of linear vector Q-values.

    Args:
        W: (A, m, d) weights (``train_linear(...).W``); features: their feature map of
            (x, y); weights: the SOF weights (normalised).
        kv: N s/m, the velocity-tracking gain; label: the name in tables and plots.
        hold: fly each decision for its move's duration, |d| h / v_top seconds, as the
            training model does (default); False: re-decide at every control step.

    Why hold: the kinematic model decides once per move, so training never asks the
    policy what to do a few centimetres after a decision; a policy re-decided at 20 Hz
    can meet a boundary where the greedy move flips to the opposite one and dither on
    it for the rest of the episode (measured: 1 m/s, training seed 3, 50 % arrivals
    re-deciding against 100 % holding, 20 water seeds).

    Greedy ties are broken by a random preference over actions drawn once per episode
    from the episode's generator (ties happen only where no weight was ever updated).
    """

    def __init__(
        self, W, features, weights, kv: float = 2.0, label: str = "linear-q", hold: bool = True
    ):
        W = np.asarray(W, dtype=float)
        if W.ndim != 3 or W.shape[0] != len(MOVES_8) or W.shape[2] != features.n_features:
            raise ValueError(
                f"W must have shape ({len(MOVES_8)}, m, {features.n_features}) (8 moves, "
                f"objectives, features), got {W.shape}"
            )
        self.W, self.features = W, features
        self.weights = check_weights(weights, W.shape[1])
        self.sof_weights = W.transpose(0, 2, 1) @ self.weights  # (A, d): SOF(W_a phi) = this . phi
        self.kv = check_nonnegative("kv", kv)
        self.label = label
        if not isinstance(hold, bool):
            raise TypeError(f"hold must be True or False, got {short_repr(hold)}")
        self.hold = hold
        self._dirs = [(dc / math.hypot(dr, dc), dr / math.hypot(dr, dc)) for dr, dc in MOVES_8]
        self._lengths = [math.hypot(dr, dc) for dr, dc in MOVES_8]

    def action(self, x: float, y: float, prefer=None) -> int:
        """The greedy move at (x, y) (ties: the highest ``prefer``, else the lowest index)."""
        index, value = self.features(x, y)
        v = self.sof_weights[:, index] @ value
        if prefer is None:
            return int(np.argmax(v))
        best = v.max()
        return int(np.argmax(np.where(v == best, prefer, -1.0)))

    def reset(self, world, robot, rng) -> None:
        self._prefer = rng.random(len(MOVES_8))
        self._goal_cell, self._goal = world.grid.goal, world.goal
        self._world = world
        self._vmax, self._drag = robot.top_speed, robot.drag
        self._move, self._until = None, -math.inf

    def desired_velocity(self, x: float, y: float, t: float | None = None):
        """(v*_x, v*_y) at (x, y): top speed along the greedy move (the one decided at
        most a move's duration before time ``t`` when holding), straight at the goal,
        slowing within one cell, in the goal cell. ``t`` None: the greedy move here."""
        if self._world.to_cell(x, y) == self._goal_cell:
            tx, ty = self._goal
            dx, dy = tx - x, ty - y
            d = math.hypot(dx, dy)
            scale = min(1.0, d / self._world.cell_size)
            k = 0.0 if d == 0 else scale * self._vmax / d
            return k * dx, k * dy
        if t is None or not self.hold:
            a = self.action(x, y, self._prefer)
        else:
            if self._move is None or t >= self._until - 1e-9:
                self._move = self.action(x, y, self._prefer)
                self._until = t + self._lengths[self._move] * self._world.cell_size / self._vmax
            a = self._move
        ux, uy = self._dirs[a]
        return self._vmax * ux, self._vmax * uy

    def thrust(self, x, y, vx, vy, t):
        ux, uy = self.desired_velocity(x, y, t)
        return (
            self._drag * ux + self.kv * (ux - vx),
            self._drag * uy + self.kv * (uy - vy),
        )


__all__ = ["ApproximatePolicy"]
