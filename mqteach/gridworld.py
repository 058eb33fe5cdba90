"""The drifting robot's grid world, built from an ASCII map.

Map characters::

    #   obstacle (a collision when touched)
    S   start            G   goal (the episode ends on entering it)
    .   free water       1-9 unsafe cell with that danger level

Coordinates are (row, col), row 0 at the top. States are the non-obstacle cells,
numbered in row-major order (``grid.state_of[r, c]``, ``grid.cells[s]``).
Moves are :mod:`mqteach.actions`; the current is :mod:`mqteach.drift`; rewards are
:mod:`mqteach.rewards` (objective 0 path, objective 1 safety).
"""

from __future__ import annotations

import textwrap
from collections import deque
from functools import cached_property

import numpy as np

from ._checks import _show, check_nonnegative
from .actions import move_length, moves
from .drift import land, land_many
from .momdp import MOMDP, Outcomes
from .rewards import OBJECTIVES, safety_penalty

MAP_CHARS = "#SG.123456789"


class GridWorld:
    """A grid MDP with obstacles, unsafe cells, a start, a goal and a current.

    Args:
        obstacles: (H, W) bool.
        danger: (H, W) int danger levels, 0 for safe cells, 1-9 for unsafe ones.
        start, goal: (row, col) cells, free and distinct.
        actions: 4 or 8 (4- or 8-connected moves).
        drift: (H, W, 2) integer (drow, dcol) displacement of the current in each
            cell, or one (drow, dcol) for all cells; None for still water.
        drift_prob: probability that the current acts on a move, a scalar or (H, W)
            per cell; otherwise the robot moves exactly as commanded.
        danger_radius: how far (in cells) the safety penalty reaches around
            unsafe cells (see :mod:`mqteach.rewards`).
        collision_penalty: added to the safety cost of a move that collides.
    """

    def __init__(
        self,
        obstacles,
        danger,
        start,
        goal,
        actions: int = 8,
        drift=None,
        drift_prob=1.0,
        danger_radius: float = 2.0,
        collision_penalty: float = 5.0,
    ):
        obstacles = np.array(obstacles, dtype=bool)
        if obstacles.ndim != 2 or 0 in obstacles.shape:
            raise ValueError(
                f"obstacles must be a non-empty (H, W) array, got shape {obstacles.shape}"
            )
        H, W = obstacles.shape
        danger = np.array(danger)
        if danger.shape != (H, W) or not np.issubdtype(danger.dtype, np.integer):
            raise ValueError(
                f"danger must be an integer array of shape ({H}, {W}), got {danger.dtype} {danger.shape}"
            )
        if danger.min() < 0 or danger.max() > 9:
            raise ValueError(f"danger levels must be in 0..9, got values {np.unique(danger)}")
        if np.any(danger[obstacles] != 0):
            raise ValueError("danger must be 0 on obstacle cells")
        self.obstacles = obstacles
        self.danger = danger.astype(np.int64)
        self.start = self._check_cell("start", start)
        self.goal = self._check_cell("goal", goal)
        if self.start == self.goal:
            raise ValueError(f"start and goal must differ, both are {self.start}")
        self.moves = moves(actions)
        self.drift = _check_drift(drift, (H, W))
        self.drift_prob = _check_drift_prob(drift_prob, (H, W))
        self.danger_radius = check_nonnegative("danger_radius", danger_radius)
        self.collision_penalty = check_nonnegative("collision_penalty", collision_penalty)
        for arr in (self.obstacles, self.danger, self.moves, self.drift, self.drift_prob):
            arr.setflags(write=False)
        if not self.reachable[self.state_of[self.goal]]:
            raise ValueError(
                f"the goal {self.goal} cannot be reached from the start {self.start} "
                "under any sequence of moves and currents"
            )

    # ------------------------------------------------------------------ building
    @classmethod
    def from_ascii(cls, text: str, actions: int = 8, drift=None, drift_prob=1.0, **kwargs):
        """Parse a map (see the module docstring); leading indentation is ignored."""
        if not isinstance(text, str):
            raise TypeError(f"text must be a str holding the map, got {type(text).__name__}")
        lines = [line.strip() for line in textwrap.dedent(text).strip("\n").splitlines()]
        while lines and not lines[-1]:
            lines.pop()
        if not lines or not lines[0]:
            raise ValueError("text must hold a map of at least one row, got an empty map")
        width = len(lines[0])
        for i, line in enumerate(lines):
            if len(line) != width:
                raise ValueError(
                    f"map rows must all have the same length: row 0 has {width} characters, "
                    f"row {i} has {len(line)} ({line!r})"
                )
            for j, ch in enumerate(line):
                if ch not in MAP_CHARS:
                    raise ValueError(
                        f"map character {ch!r} at (row {i}, col {j}) is not one of {MAP_CHARS!r}"
                    )
        chars = np.array([list(line) for line in lines])
        cells = {}
        for mark, name in (("S", "start"), ("G", "goal")):
            found = [tuple(int(v) for v in rc) for rc in np.argwhere(chars == mark)]
            if len(found) != 1:
                raise ValueError(
                    f"the map must have exactly one {mark} ({name}), found {len(found)}: {found}"
                )
            cells[name] = found[0]
        danger = np.zeros(chars.shape, dtype=np.int64)
        for level in range(1, 10):
            danger[chars == str(level)] = level
        return cls(
            chars == "#",
            danger,
            cells["start"],
            cells["goal"],
            actions=actions,
            drift=drift,
            drift_prob=drift_prob,
            **kwargs,
        )

    def to_ascii(self) -> str:
        """The map as text; ``GridWorld.from_ascii(g.to_ascii(), ...)`` rebuilds it."""
        chars = np.full(self.shape, ".")
        chars[self.obstacles] = "#"
        chars[self.danger > 0] = self.danger[self.danger > 0].astype(str)
        chars[self.start] = "S"
        chars[self.goal] = "G"
        return "\n".join("".join(row) for row in chars)

    def replace(self, **changes) -> GridWorld:
        """A copy with some constructor arguments changed (e.g. ``drift_prob=0.3``)."""
        args = dict(
            obstacles=self.obstacles,
            danger=self.danger,
            start=self.start,
            goal=self.goal,
            actions=self.n_actions,
            drift=self.drift,
            drift_prob=self.drift_prob,
            danger_radius=self.danger_radius,
            collision_penalty=self.collision_penalty,
        )
        unknown = set(changes) - set(args)
        if unknown:
            raise TypeError(
                f"replace() got unknown arguments {sorted(unknown)}; allowed: {sorted(args)}"
            )
        args.update(changes)
        return GridWorld(**args)

    def with_cell(self, cell, kind: str) -> GridWorld:
        """A copy with one cell set to ``kind``: '.', '#', or a danger level '1'-'9'."""
        r, c = self._check_cell("cell", cell, allow_obstacle=True)
        if kind not in ".#123456789":
            raise ValueError(f"kind must be '.', '#' or a danger level '1'-'9', got {kind!r}")
        if (r, c) in (self.start, self.goal):
            raise ValueError(f"cell {(r, c)} is the start or the goal and cannot be changed")
        obstacles, danger = self.obstacles.copy(), self.danger.copy()
        obstacles[r, c] = kind == "#"
        danger[r, c] = int(kind) if kind.isdigit() else 0
        return self.replace(obstacles=obstacles, danger=danger)

    def check_cell(self, name: str, cell, allow_obstacle: bool = False) -> tuple[int, int]:
        """``cell`` as a (row, col) of this grid, or an error naming ``name`` (public: the
        planners in :mod:`mqteach.baselines` check their start and goal with it)."""
        return self._check_cell(name, cell, allow_obstacle)

    def _check_cell(self, name, cell, allow_obstacle=False) -> tuple[int, int]:
        try:
            r, c = (int(v) for v in cell)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be a (row, col) pair, got {_show(cell)}") from None
        H, W = self.obstacles.shape
        if not (0 <= r < H and 0 <= c < W):
            raise ValueError(f"{name} {(r, c)} is outside the {H} x {W} grid")
        if self.obstacles[r, c] and not allow_obstacle:
            raise ValueError(f"{name} {(r, c)} is on an obstacle; it must be a free cell")
        return (r, c)

    # ---------------------------------------------------------------- structure
    @property
    def shape(self) -> tuple[int, int]:
        return self.obstacles.shape

    @property
    def n_actions(self) -> int:
        return len(self.moves)

    @cached_property
    def cells(self) -> np.ndarray:
        """(S, 2) the (row, col) of each state."""
        cells = np.argwhere(~self.obstacles)
        cells.setflags(write=False)
        return cells

    @cached_property
    def state_of(self) -> np.ndarray:
        """(H, W) the state index of each cell, -1 on obstacles."""
        idx = np.full(self.shape, -1, dtype=np.int64)
        idx[tuple(self.cells.T)] = np.arange(len(self.cells))
        idx.setflags(write=False)
        return idx

    @property
    def n_states(self) -> int:
        return len(self.cells)

    @cached_property
    def penalty(self) -> np.ndarray:
        """(H, W) the safety penalty of entering each cell (see :mod:`mqteach.rewards`)."""
        p = safety_penalty(self.danger, self.danger_radius)
        p[self.obstacles] = 0.0
        p.setflags(write=False)
        return p

    # -------------------------------------------------------------------- model
    def step_outcomes(
        self, cell, action: int
    ) -> list[tuple[float, tuple[int, int], np.ndarray, bool]]:
        """The outcomes ``(prob, next_cell, vector_reward, collided)`` of one move.

        The goal is absorbing: from it every action stays put with zero reward.
        """
        cell = (int(cell[0]), int(cell[1]))
        if cell == self.goal:
            return [(1.0, cell, np.zeros(2), False)]
        move = self.moves[action]
        p = float(self.drift_prob[cell])
        drift = self.drift[cell]
        branches = [(p, move + drift), (1.0 - p, move)] if drift.any() else [(1.0, move)]
        merged: dict[tuple, float] = {}
        for prob, displacement in branches:
            if prob > 0:
                key = land(cell, displacement, self.obstacles)
                merged[key] = merged.get(key, 0.0) + prob
        out = []
        for (nxt, collided), prob in merged.items():
            reward = np.array(
                [-move_length(move), 0.0 - self.penalty[nxt] - self.collision_penalty * collided]
            )
            out.append((prob, nxt, reward, collided))
        return out

    @cached_property
    def outcomes(self) -> Outcomes:
        """The whole model in sparse form (see :class:`mqteach.momdp.Outcomes`).

        The same rule as :meth:`step_outcomes`, for all states and actions at once:
        outcome 0 is "the current acts" (probability drift_prob), outcome 1 "it does
        not"; where both land alike they are merged into outcome 0.
        """
        S, A = self.n_states, self.n_actions
        cells = np.repeat(self.cells, A, axis=0)  # (S*A, 2), state-major
        move = np.tile(self.moves, (S, 1))
        drift = self.drift[cells[:, 0], cells[:, 1]]
        p = self.drift_prob[cells[:, 0], cells[:, 1]]
        p = np.where(drift.any(axis=1), p, 0.0)
        branches = [
            land_many(cells, move + drift, self.obstacles),
            land_many(cells, move, self.obstacles),
        ]
        K = 2 if (p > 0).any() else 1
        branches = branches[2 - K :]
        probs = [p, 1.0 - p][2 - K :]
        ns = np.stack([self.state_of[e[:, 0], e[:, 1]] for e, _ in branches], axis=1)
        col = np.stack([c for _, c in branches], axis=1)
        prob = np.stack(probs, axis=1)
        if K == 2:
            same = (ns[:, 0] == ns[:, 1]) & (col[:, 0] == col[:, 1])
            prob[same, 0] = 1.0
            prob[same, 1] = 0.0
            unused = prob[:, 0] == 0  # the current never acts here: outcome 1 moves first
            ns[unused] = ns[unused][:, ::-1]
            col[unused] = col[unused][:, ::-1]
            prob[unused] = prob[unused][:, ::-1]
        entered = self.cells[ns]
        reward = np.empty((S * A, K, len(OBJECTIVES)))
        reward[..., 0] = -np.hypot(move[:, 0], move[:, 1])[:, None]
        entered_penalty = self.penalty[entered[..., 0], entered[..., 1]]
        # 0.0 - x, not -x: a safe move's safety reward is +0.0, not -0.0
        reward[..., 1] = 0.0 - entered_penalty - self.collision_penalty * col
        goal = self.state_of[self.goal]
        shape = (S, A, K)
        ns, prob, col = ns.reshape(shape), prob.reshape(shape), col.reshape(shape)
        reward = reward.reshape(shape + (len(OBJECTIVES),))
        ns[goal], prob[goal], col[goal], reward[goal] = goal, 0.0, False, 0.0
        prob[goal, :, 0] = 1.0  # the goal is absorbing
        return Outcomes(ns, prob, reward, col)

    @cached_property
    def reachable(self) -> np.ndarray:
        """(S,) bool: the states some sequence of actions reaches from the start."""
        out = self.outcomes
        seen = np.zeros(self.n_states, dtype=bool)
        first = self.state_of[self.start]
        seen[first] = True
        queue = deque([first])
        while queue:
            s = queue.popleft()
            for t in np.unique(out.next_state[s][out.prob[s] > 0]):
                if not seen[t]:
                    seen[t] = True
                    queue.append(t)
        seen.setflags(write=False)
        return seen

    def to_mdp(self) -> MOMDP:
        """The explicit MOMDP (dense P and expected R) built from :attr:`outcomes`."""
        out = self.outcomes
        P, R = out.dense()
        S = self.n_states
        terminal = np.zeros(S, dtype=bool)
        terminal[self.state_of[self.goal]] = True
        return MOMDP(P, R, terminal, int(self.state_of[self.start]), OBJECTIVES, outcomes=out)

    # ------------------------------------------------------------------ display
    def render_text(self, state: int | None = None) -> str:
        """The map as text, with the robot as ``R`` in ``state`` if given."""
        rows = [list(line) for line in self.to_ascii().splitlines()]
        if state is not None:
            r, c = self.cells[state]
            rows[r][c] = "R"
        return "\n".join("".join(row) for row in rows)

    def __repr__(self) -> str:
        H, W = self.shape
        return (
            f"GridWorld({H}x{W}, actions={self.n_actions}, states={self.n_states}, "
            f"start={self.start}, goal={self.goal}, drift={'yes' if self.drift.any() else 'none'})"
        )


def _check_drift(drift, shape) -> np.ndarray:
    H, W = shape
    if drift is None:
        return np.zeros((H, W, 2), dtype=np.int64)
    arr = np.asarray(drift)
    if arr.shape == (2,):
        arr = np.broadcast_to(arr, (H, W, 2))
    if arr.shape != (H, W, 2):
        raise ValueError(
            f"drift must have shape ({H}, {W}, 2) (a (drow, dcol) per cell) or (2,), got {arr.shape}"
        )
    if not np.issubdtype(arr.dtype, np.number) or not np.all(np.isfinite(arr)):
        raise ValueError("drift must hold finite numbers")
    if np.any(arr != np.round(arr)):
        raise ValueError("drift must hold whole cells (integers); got fractional displacements")
    return np.array(arr, dtype=np.int64)


def _check_drift_prob(drift_prob, shape) -> np.ndarray:
    try:
        arr = np.asarray(drift_prob, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"drift_prob must be a number or an array, got {_show(drift_prob)}"
        ) from None
    if arr.ndim == 0:
        arr = np.full(shape, float(arr))
    if arr.shape != shape:
        raise ValueError(f"drift_prob must be a scalar or have shape {shape}, got {arr.shape}")
    if not np.all((arr >= 0) & (arr <= 1)):
        bad = arr[~((arr >= 0) & (arr <= 1))][0]
        raise ValueError(f"drift_prob must be in [0, 1], got {float(bad)!r}")
    return arr.copy()
