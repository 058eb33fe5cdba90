"""The explicit multi-objective MDP: the arrays that dynamic programming reads.

A finite MOMDP has S states, A actions and m objectives:

* ``P[s, a, s']`` the probability of moving to ``s'`` when taking ``a`` in ``s``;
* ``R[s, a]`` the expected vector reward (length m) of taking ``a`` in ``s``;
* ``terminal[s]`` whether the episode ends on entering ``s``; what happens after
  (the rows ``P[s]`` and ``R[s]`` of a terminal state) is ignored by every algorithm;
* ``start`` the start state, or a probability vector over states.

Alongside, the same model in sparse form, :class:`Outcomes`: for every (s, a) the
K possible outcomes with their probability, next state, vector reward and whether
the move was a collision. Grids build their MOMDP from their outcomes, so the
reward of each single outcome (a collision, say) is kept; a hand-built MOMDP gets
outcomes derived from ``P`` with the expected reward ``R[s, a]`` on each.
Samplers (the Gymnasium environment, the learners) read the outcomes; dynamic
programming reads ``P`` and ``R``. Both are the same model.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

_ATOL = 1e-9


@dataclass(frozen=True, eq=False)
class Outcomes:
    """The model as K outcomes per (state, action), zero-padded where fewer.

    Attributes:
        next_state: (S, A, K) int, the state entered.
        prob: (S, A, K) float, the probability of that outcome (0 for padding).
        reward: (S, A, K, m) float, the vector reward of that outcome.
        collision: (S, A, K) bool, whether that outcome is a collision.
    """

    next_state: np.ndarray
    prob: np.ndarray
    reward: np.ndarray
    collision: np.ndarray

    def __post_init__(self):
        ns = np.asarray(self.next_state)
        prob = np.asarray(self.prob, dtype=float)
        reward = np.asarray(self.reward, dtype=float)
        collision = np.asarray(self.collision, dtype=bool)
        if ns.ndim != 3 or prob.shape != ns.shape or collision.shape != ns.shape:
            raise ValueError(
                "outcomes next_state, prob and collision must share one shape (S, A, K), got "
                f"{ns.shape}, {prob.shape}, {collision.shape}"
            )
        if reward.ndim != 4 or reward.shape[:3] != ns.shape:
            raise ValueError(
                f"outcomes reward must have shape {ns.shape + ('m',)}, got {reward.shape}"
            )
        for name, arr in (("next_state", ns), ("prob", prob), ("collision", collision)):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        ns = ns.astype(np.int64)
        ns.setflags(write=False)
        reward.setflags(write=False)
        object.__setattr__(self, "next_state", ns)
        object.__setattr__(self, "reward", reward)

    @cached_property
    def cumulative(self) -> np.ndarray:
        """(S, A, K) running sums of ``prob``, the last one exactly 1: for inverse-CDF sampling."""
        c = np.cumsum(self.prob, axis=-1)
        c[..., -1] = 1.0
        c.setflags(write=False)
        return c

    def dense(self) -> tuple[np.ndarray, np.ndarray]:
        """The dense arrays ``P`` (S, A, S) and expected ``R`` (S, A, m) of these outcomes."""
        S, A, K = self.next_state.shape
        P = np.zeros((S, A, S))
        s_idx, a_idx = np.indices((S, A))
        for k in range(K):
            np.add.at(P, (s_idx, a_idx, self.next_state[..., k]), self.prob[..., k])
        return P, np.einsum("sak,sakm->sam", self.prob, self.reward)

    def sample(self, state: int, action: int, rng: np.random.Generator) -> int:
        """Index k of one outcome of (state, action), drawn with ``rng``."""
        return int(np.searchsorted(self.cumulative[state, action], rng.random(), side="right"))


@dataclass(frozen=True, eq=False)
class MOMDP:
    """A finite multi-objective MDP, validated on construction.

    Args:
        P: (S, A, S) transition probabilities, each ``P[s, a]`` summing to 1.
        R: (S, A, m) expected vector rewards.
        terminal: (S,) bool, the states where an episode ends.
        start: the start state index, or an (S,) probability vector.
        objectives: m names, in the order of the last axis of ``R``.
        outcomes: the sparse form with per-outcome rewards; derived from ``P`` and
            ``R`` when not given, checked against them when given.
    """

    P: np.ndarray
    R: np.ndarray
    terminal: np.ndarray
    start: int | np.ndarray
    objectives: tuple[str, ...] | None = None
    outcomes: Outcomes | None = field(default=None, repr=False)

    def __post_init__(self):
        P = np.array(self.P, dtype=float)
        R = np.array(self.R, dtype=float)
        if P.ndim != 3 or P.shape[0] != P.shape[2] or P.shape[0] == 0 or P.shape[1] == 0:
            raise ValueError(f"P must have shape (S, A, S) with S, A >= 1, got {P.shape}")
        S, A, _ = P.shape
        if R.ndim == 2 and R.shape == (S, A):
            R = R[..., None]
        if R.ndim != 3 or R.shape[:2] != (S, A) or R.shape[2] == 0:
            raise ValueError(f"R must have shape (S, A, m) = ({S}, {A}, m), got {R.shape}")
        if not np.all(np.isfinite(P)):
            raise ValueError("P must be finite, found NaN or inf")
        if not np.all(np.isfinite(R)):
            raise ValueError("R must be finite, found NaN or inf")
        if np.any(P < 0):
            s, a, t = np.argwhere(P < 0)[0]
            raise ValueError(f"P must be >= 0, got P[{s}, {a}, {t}] = {P[s, a, t]!r}")
        sums = P.sum(axis=2)
        bad = np.abs(sums - 1.0) > 1e-8
        if np.any(bad):
            s, a = np.argwhere(bad)[0]
            raise ValueError(f"each P[s, a] must sum to 1, got P[{s}, {a}].sum() = {sums[s, a]!r}")
        terminal = np.array(self.terminal)
        if terminal.shape != (S,) or terminal.dtype != bool:
            raise ValueError(
                f"terminal must be a bool array of shape ({S},), got {terminal.dtype} {terminal.shape}"
            )
        start = self.start
        if isinstance(start, (int, np.integer)) and not isinstance(start, bool):
            if not 0 <= int(start) < S:
                raise ValueError(f"start must be a state index in [0, {S}), got {start!r}")
            start = int(start)
        else:
            start = np.array(start, dtype=float)
            if (
                start.shape != (S,)
                or not np.all(np.isfinite(start))
                or np.any(start < 0)
                or abs(start.sum() - 1.0) > 1e-8
            ):
                raise ValueError(
                    f"start must be a state index or a probability vector of length {S}, got {start!r}"
                )
        m = R.shape[2]
        objectives = self.objectives
        if objectives is None:
            objectives = tuple(f"o{i + 1}" for i in range(m))
        objectives = tuple(str(o) for o in objectives)
        if len(objectives) != m:
            raise ValueError(f"objectives must name all {m} objectives of R, got {objectives!r}")
        for arr in (P, R, terminal):
            arr.setflags(write=False)
        if isinstance(start, np.ndarray):
            start.setflags(write=False)
        object.__setattr__(self, "P", P)
        object.__setattr__(self, "R", R)
        object.__setattr__(self, "terminal", terminal)
        object.__setattr__(self, "start", start)
        object.__setattr__(self, "objectives", objectives)
        if self.outcomes is None:
            object.__setattr__(self, "outcomes", _outcomes_from_dense(P, R))
        else:
            self._check_outcomes(self.outcomes)

    def _check_outcomes(self, out: Outcomes) -> None:
        S, A, m = self.R.shape
        if out.next_state.shape[:2] != (S, A) or out.reward.shape[3] != m:
            raise ValueError(
                f"outcomes must have shape ({S}, {A}, K) and m = {m}, "
                f"got {out.next_state.shape} and m = {out.reward.shape[3]}"
            )
        P, R = out.dense()
        if not np.allclose(P, self.P, atol=_ATOL):
            raise ValueError("outcomes disagree with P: they must describe the same transitions")
        if not np.allclose(R, self.R, atol=_ATOL):
            raise ValueError("outcomes disagree with R: R[s, a] must be their expected reward")

    @property
    def n_states(self) -> int:
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        return self.P.shape[1]

    @property
    def n_objectives(self) -> int:
        return self.R.shape[2]

    @property
    def start_distribution(self) -> np.ndarray:
        """The start as an (S,) probability vector."""
        if isinstance(self.start, int):
            d = np.zeros(self.n_states)
            d[self.start] = 1.0
            return d
        return np.array(self.start)


def _outcomes_from_dense(P: np.ndarray, R: np.ndarray) -> Outcomes:
    S, A, _ = P.shape
    support = P > 0
    K = max(1, int(support.sum(axis=2).max()))
    # Every next state of each (s, a) with P > 0, in state order, zero-padded to K.
    order = np.argsort(~support, axis=2, kind="stable")[:, :, :K]
    prob = np.take_along_axis(P, order, axis=2)
    next_state = np.where(prob > 0, order, order[:, :, :1])
    reward = np.broadcast_to(R[:, :, None, :], (S, A, K, R.shape[2])).copy()
    return Outcomes(next_state, prob, reward, np.zeros((S, A, K), dtype=bool))
