"""The controller of a linear vector Q-learner's policy in the pymunk drift world.

The greedy move argmax_a SOF(W_a phi(x, y))
at the robot's position, decided as the training model decides (once per move, held for
the move's duration), flown at top speed with drag feed-forward,
``F = c v* + kv (v* - v)`` (as :class:`~.controllers.LearnedPolicy`), and straight at
the goal within its cell.

Two ways to fly a move (``steer``): ``"heading"``, the model's move itself (top speed along
the move's direction for its duration), or ``"aim"``, toward the centre of the cell the move
aims at from the robot's cell, re-aimed at every control step (as
:class:`~.controllers.LearnedPolicy` flies a grid action). :func:`steering` chooses: aim where
the current is slower than the robot (its peak speed below the robot's top speed: the robot
can reach any point it aims at), else the heading. Measured (30 water seeds, 5 training
seeds, the library's defaults; ``python -m benchmarks.approximate --steer heading`` and
``--steer aim``; docs/drift-world.md): in still water aiming arrives in 100 % with no
collision, where the heading arrives in 100 % with 0.68 collisions per episode (inertia
carries the held heading off the lattice of cell centres the model's still-water moves keep,
into the obstacles' corners; aiming puts the robot back on it); at 3 m/s aiming arrived in
59 % against the heading's 72 % (at the discount 0.95: a point the current carries the robot
away from is pursued against the current, which the model's moves never do).
"""

from __future__ import annotations

import math

import numpy as np

from ..model.actions import MOVES_8
from ..validation import check_nonnegative, check_weights, short_repr

STEERS = ("heading", "aim")


def steering(strength: float, robot) -> str:
    """How :class:`ApproximatePolicy` flies its moves in a current of peak speed
    ``strength`` (m/s) for ``robot``: ``"aim"`` when the current is slower than the robot's
    top speed, else ``"heading"`` (module docstring)."""
    strength = check_nonnegative("strength", strength)
    return "aim" if strength < robot.top_speed else "heading"


class ApproximatePolicy:
    """Drive the pymunk robot with the greedy moves of linear vector Q-values.

    Args:
        W: (A, m, d) weights (``train_linear(...).W``); features: their feature map of
            (x, y); weights: the SOF weights (normalised).
        kv: N s/m, the velocity-tracking gain; label: the name in tables and plots.
        hold: fly each decision for its move's duration, |d| h / v_top seconds, as the
            training model does (default); False: re-decide at every control step.
        steer: ``"heading"`` (default: the model's move, top speed along its direction) or
            ``"aim"`` (toward the centre of the cell the move aims at from the robot's cell
            at the decision, re-aimed every control step); :func:`steering` chooses by the
            current's strength.

    Why hold: the kinematic model decides once per move, so training never asks the
    policy what to do a few centimetres after a decision; a policy re-decided at 20 Hz
    can meet a boundary where the greedy move flips to the opposite one and dither on
    it for the rest of the episode (measured: 1 m/s, training seed 3, 50 % arrivals
    re-deciding against 100 % holding, 20 water seeds).

    Greedy ties are broken by a random preference over actions drawn once per episode
    from the episode's generator (ties happen only where no weight was ever updated).
    """

    def __init__(
        self,
        W,
        features,
        weights,
        kv: float = 2.0,
        label: str = "linear-q",
        hold: bool = True,
        steer: str = "heading",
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
        if steer not in STEERS:
            raise ValueError(f"steer must be one of {STEERS}, got {short_repr(steer)}")
        self.steer = steer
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
        self._move, self._until, self._target = None, -math.inf, None

    def desired_velocity(self, x: float, y: float, t: float | None = None):
        """(v*_x, v*_y) at (x, y): top speed along the greedy move (the one decided at
        most a move's duration before time ``t`` when holding; with ``steer="aim"`` toward
        the centre of the cell it aims at from the robot's cell at the decision), straight
        at the goal, slowing within one cell, in the goal cell. ``t`` None: the greedy move
        here."""
        if self._world.to_cell(x, y) == self._goal_cell:
            tx, ty = self._goal
            dx, dy = tx - x, ty - y
            d = math.hypot(dx, dy)
            scale = min(1.0, d / self._world.cell_size)
            k = 0.0 if d == 0 else scale * self._vmax / d
            return k * dx, k * dy
        cs = self._world.cell_size
        if t is None or not self.hold or self._move is None or t >= self._until - 1e-9:
            a = self.action(x, y, self._prefer)
            if self.steer == "aim":
                dr, dc = MOVES_8[a]
                self._target = ((int(x // cs) + dc + 0.5) * cs, (int(y // cs) + dr + 0.5) * cs)
            if t is not None and self.hold:
                self._move, self._until = a, t + self._lengths[a] * cs / self._vmax
        else:
            a = self._move
        if self.steer == "aim":
            dx, dy = self._target[0] - x, self._target[1] - y
            d = math.hypot(dx, dy)
            if d > 1e-9:  # at the target itself: the move's heading
                return self._vmax * dx / d, self._vmax * dy / d
        ux, uy = self._dirs[a]
        return self._vmax * ux, self._vmax * uy

    def thrust(self, x, y, vx, vy, t):
        ux, uy = self.desired_velocity(x, y, t)
        return (
            self._drag * ux + self.kv * (ux - vx),
            self._drag * uy + self.kv * (uy - vy),
        )


__all__ = ["STEERS", "ApproximatePolicy", "steering"]
