"""The explicit multi-objective MDP: the model every algorithm of the package reads.

A finite MOMDP has S states, A actions and m objectives. Its transitions live in
one sparse form, :class:`Outcomes`: for every (state s, action a) the K possible
outcomes (K small: 1 or 2 on a grid), each with

* ``next_state[s, a, k]`` the state entered,
* ``prob[s, a, k]`` its probability (0 for padding where (s, a) has fewer than K),
* ``reward[s, a, k]`` its vector reward (length m; a collision costs on its own),
* ``collision[s, a, k]`` whether the move was a collision.

Alongside: ``terminal[s]`` whether the episode ends on entering ``s`` (what happens
after, the outcomes of a terminal state, is ignored by every algorithm) and
``start``, the start state or a probability vector over states.

The textbook arrays are views built from the outcomes on first use:

* ``P[s, a, s']`` the probability of moving to ``s'`` (dense, (S, A, S)),
* ``R[s, a]`` the expected vector reward (S, A, m).

``P`` grows as S squared (a 200 x 200 map would need 90 GiB), so it is refused
above :data:`DENSE_LIMIT_BYTES` with an error naming the size; nothing in the
package needs it. ``mdp.transition_matrix()`` gives the same numbers as a
scipy.sparse matrix at any size.
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ._checks import _show

_ATOL = 1e-9
_SUM_TOL = 1e-8
DENSE_LIMIT_BYTES = 256 * 2**20  # the largest dense P a view may allocate (256 MB)


class DenseModelTooLarge(MemoryError):
    """A dense view (``mdp.P``) was asked for a model too large to hold it."""


@dataclass(frozen=True, eq=False, repr=False)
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
        if 0 in ns.shape:
            raise ValueError(f"outcomes need S, A, K >= 1, got shape {ns.shape}")
        if reward.ndim != 4 or reward.shape[:3] != ns.shape or reward.shape[3] == 0:
            raise ValueError(
                f"outcomes reward must have shape {ns.shape + ('m',)} with m >= 1, got {reward.shape}"
            )
        if not np.issubdtype(ns.dtype, np.integer):
            raise TypeError(f"outcomes next_state must hold integers, got dtype {ns.dtype}")
        # Own read-only copies: the model cannot change under an algorithm's feet.
        for name, arr in (
            ("next_state", ns.astype(np.int64)),
            ("prob", np.array(prob)),
            ("reward", np.array(reward)),
            ("collision", np.array(collision)),
        ):
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def shape(self) -> tuple[int, int, int]:
        """(S, A, K)."""
        return self.next_state.shape

    @property
    def n_objectives(self) -> int:
        return self.reward.shape[3]

    @cached_property
    def cumulative(self) -> np.ndarray:
        """(S, A, K) running sums of ``prob``, exactly 1 from each (s, a)'s last outcome of
        positive probability on: for inverse-CDF sampling (padding is never drawn)."""
        c = np.cumsum(self.prob, axis=-1)
        K = c.shape[-1]
        last = K - 1 - np.argmax(self.prob[..., ::-1] > 0, axis=-1)
        c[np.arange(K) >= last[..., None]] = 1.0
        c.setflags(write=False)
        return c

    @cached_property
    def expected_reward(self) -> np.ndarray:
        """(S, A, m) the expected vector reward of each (s, a): the textbook R."""
        R = np.einsum("sak,sakm->sam", self.prob, self.reward)
        R.setflags(write=False)
        return R

    def dense(self) -> tuple[np.ndarray, np.ndarray]:
        """The dense arrays ``P`` (S, A, S) and expected ``R`` (S, A, m) of these outcomes
        (refused above :data:`DENSE_LIMIT_BYTES`, see :class:`DenseModelTooLarge`)."""
        S, A, K = self.shape
        check_dense_size(S, A)
        P = np.zeros((S, A, S))
        s_idx, a_idx = np.indices((S, A))
        for k in range(K):
            np.add.at(P, (s_idx, a_idx, self.next_state[..., k]), self.prob[..., k])
        return P, np.array(self.expected_reward)

    def sample(self, state: int, action: int, rng: np.random.Generator) -> int:
        """Index k of one outcome of (state, action), drawn with ``rng``."""
        return int(np.searchsorted(self.cumulative[state, action], rng.random(), side="right"))

    def __repr__(self) -> str:
        S, A, K = self.shape
        n = int((self.prob > 0).sum())
        return (
            f"Outcomes(states={S}, actions={A}, K={K}, objectives={self.n_objectives}, "
            f"transitions={n}, collisions={int((self.collision & (self.prob > 0)).sum())})"
        )


def check_dense_size(S: int, A: int, what: str = "mdp.P", name: str | None = None) -> None:
    """Refuse a dense (S, A, S) float array above :data:`DENSE_LIMIT_BYTES`."""
    need = 8 * S * A * S
    if need > DENSE_LIMIT_BYTES:
        model = f"the {name}" if name else "a model"
        raise DenseModelTooLarge(
            f"{what} would be a dense (S, A, S) = ({S}, {A}, {S}) array of {_size(need)} for "
            f"{model} with {S} states, over the {_size(DENSE_LIMIT_BYTES)} limit of "
            "mqteach.momdp.DENSE_LIMIT_BYTES. Every algorithm in mqteach reads the sparse "
            "mdp.outcomes; use them, or mdp.transition_matrix() (scipy.sparse, any size)."
        )


def _size(n: int) -> str:
    return f"{n / 2**30:.1f} GiB" if n >= 2**30 else f"{n / 2**20:.0f} MiB"


class MOMDP:
    """A finite multi-objective MDP, validated on construction and immutable.

    Two ways to build one:

    * ``MOMDP(P, R, terminal, start, objectives)`` from the textbook's dense arrays
      (small models, teaching): converted to outcomes with the expected reward
      ``R[s, a]`` on every outcome;
    * ``MOMDP.from_outcomes(outcomes, terminal, start, objectives)`` from the sparse
      form (grids, large models; per-outcome rewards kept).

    Args:
        P: (S, A, S) transition probabilities, each ``P[s, a]`` summing to 1.
        R: (S, A, m) expected vector rewards ((S, A) for m = 1).
        terminal: (S,) bool, the states where an episode ends.
        start: the start state index, or an (S,) probability vector.
        objectives: m names, in the order of the last axis of ``R``.
        outcomes: the sparse form; with ``P`` and ``R`` it is checked against them,
            without them it is the model (as :meth:`from_outcomes`).
        name: a short description for messages and the repr (e.g. ``"20x20 map"``).
    """

    def __init__(
        self, P=None, R=None, terminal=None, start=None, objectives=None, outcomes=None, name=None
    ):
        if outcomes is not None and not isinstance(outcomes, Outcomes):
            raise TypeError(f"outcomes must be an Outcomes, got {type(outcomes).__name__}")
        if P is None and R is None:
            if outcomes is None:
                raise TypeError("MOMDP needs P and R, or outcomes (see MOMDP.from_outcomes)")
            out = outcomes
        elif P is None or R is None:
            raise TypeError("MOMDP needs both P and R (or neither, with outcomes)")
        else:
            out = _outcomes_from_dense(*_check_dense(P, R))
            if outcomes is not None:
                _check_agree(outcomes, out)
                out = outcomes
        if terminal is None or start is None:
            raise TypeError("MOMDP needs terminal (an (S,) bool array) and start")
        _check_outcomes(out)
        S = out.shape[0]
        d = self.__dict__
        d["outcomes"] = out
        d["terminal"] = _check_terminal(terminal, S)
        d["start"] = _check_start(start, S)
        d["objectives"] = _check_objectives(objectives, out.n_objectives)
        d["name"] = None if name is None else str(name)

    @classmethod
    def from_outcomes(cls, outcomes: Outcomes, terminal, start, objectives=None, name=None):
        """The MOMDP whose transitions and rewards are ``outcomes`` (no dense array built)."""
        return cls(None, None, terminal, start, objectives, outcomes=outcomes, name=name)

    def __setattr__(self, key, value):
        raise AttributeError(f"MOMDP is immutable (cannot set {key!r}); build a new one")

    def __delattr__(self, key):
        raise AttributeError(f"MOMDP is immutable (cannot delete {key!r})")

    # ------------------------------------------------------------------ sizes
    @property
    def n_states(self) -> int:
        return self.outcomes.shape[0]

    @property
    def n_actions(self) -> int:
        return self.outcomes.shape[1]

    @property
    def n_objectives(self) -> int:
        return self.outcomes.n_objectives

    @property
    def start_distribution(self) -> np.ndarray:
        """The start as an (S,) probability vector."""
        if isinstance(self.start, int):
            d = np.zeros(self.n_states)
            d[self.start] = 1.0
            return d
        return np.array(self.start)

    # ------------------------------------------------------------------ views
    @cached_property
    def P(self) -> np.ndarray:
        """(S, A, S) dense transition probabilities, built from the outcomes on first use
        (refused above :data:`DENSE_LIMIT_BYTES`: use ``outcomes`` or
        :meth:`transition_matrix` for large models)."""
        check_dense_size(self.n_states, self.n_actions, name=self.name)
        P, _ = self.outcomes.dense()
        P.setflags(write=False)
        return P

    @property
    def R(self) -> np.ndarray:
        """(S, A, m) expected vector rewards (small: S x A x m numbers)."""
        return self.outcomes.expected_reward

    def transition_matrix(self):
        """P as a scipy.sparse CSR matrix of shape (S * A, S): row ``s * A + a``."""
        from scipy import sparse

        out = self.outcomes
        S, A, K = out.shape
        rows = np.repeat(np.arange(S * A), K)
        return sparse.csr_matrix(
            (out.prob.ravel(), (rows, out.next_state.ravel())), shape=(S * A, S)
        )

    def with_objective(self, name: str, reward) -> MOMDP:
        """A copy with one more objective: ``reward`` (S, A) per state and action, or
        (S, A, K) per outcome, appended as the last reward component.

        The way to add, e.g., energy to a grid:
        ``grid.mdp.with_objective("energy", mqteach.rewards.energy(grid))``.
        """
        out = self.outcomes
        S, A, K = out.shape
        r = np.asarray(reward)
        if r.dtype == bool or not np.issubdtype(r.dtype, np.number):
            raise TypeError(f"reward must be a numeric array, got dtype {r.dtype}")
        r = r.astype(float)
        if r.shape == (S, A):
            r = np.broadcast_to(r[:, :, None], (S, A, K))
        if r.shape != (S, A, K):
            raise ValueError(
                f"reward must have shape (S, A) = ({S}, {A}) or (S, A, K) = ({S}, {A}, {K}), "
                f"got {r.shape}"
            )
        rewards = np.concatenate([out.reward, r[..., None]], axis=3)
        new = Outcomes(out.next_state, out.prob, rewards, out.collision)
        objectives = (*self.objectives, str(name))
        return MOMDP.from_outcomes(new, self.terminal, self.start, objectives, self.name)

    # ------------------------------------------------------------------ display
    def _start_text(self) -> str:
        if isinstance(self.start, int):
            return str(self.start)
        return f"{int((self.start > 0).sum())} states"

    def __repr__(self) -> str:
        label = f"{self.name!r}, " if self.name else ""
        objectives = ", ".join(self.objectives)
        if len(objectives) > 60:
            objectives = objectives[:57] + "..."
        return (
            f"MOMDP({label}states={self.n_states}, actions={self.n_actions}, "
            f"objectives=({objectives}), K={self.outcomes.shape[2]}, "
            f"terminal={int(self.terminal.sum())}, start={self._start_text()})"
        )

    def _repr_html_(self) -> str:
        rows = [
            ("states", self.n_states),
            ("actions", self.n_actions),
            ("objectives", ", ".join(self.objectives)),
            ("outcomes per (s, a), K", self.outcomes.shape[2]),
            ("transitions (prob > 0)", int((self.outcomes.prob > 0).sum())),
            ("terminal states", int(self.terminal.sum())),
            ("start", self._start_text()),
        ]
        body = "".join(
            f"<tr><th style='text-align:left'>{k}</th><td>{v}</td></tr>" for k, v in rows
        )
        title = f"MOMDP {self.name}" if self.name else "MOMDP"
        return f"<table><caption>{title}</caption>{body}</table>"


def as_mdp(model) -> MOMDP:
    """The MOMDP of ``model``: a GridWorld's (built once, ``grid.mdp``) or an MOMDP itself.
    The one dispatch for every function that accepts either."""
    if isinstance(model, MOMDP):
        return model
    from .gridworld import GridWorld

    if isinstance(model, GridWorld):
        return model.mdp
    raise TypeError(f"model must be a GridWorld or an MOMDP, got {type(model).__name__}")


# ---------------------------------------------------------------------- checks
def _check_dense(P, R) -> tuple[np.ndarray, np.ndarray]:
    P = _float_array("P", P)
    R = _float_array("R", R)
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
    bad = np.abs(sums - 1.0) > _SUM_TOL
    if np.any(bad):
        s, a = np.argwhere(bad)[0]
        raise ValueError(f"each P[s, a] must sum to 1, got P[{s}, {a}].sum() = {sums[s, a]!r}")
    return P, R


def _float_array(name: str, value) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == object):
        raise TypeError(f"{name} must be an array of numbers, got dtype {arr.dtype}")
    try:
        return arr.astype(float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {_show(value)}") from None


def _check_outcomes(out: Outcomes) -> None:
    S = out.shape[0]
    prob, ns = out.prob, out.next_state
    if not np.all(np.isfinite(prob)) or np.any(prob < 0):
        raise ValueError("outcomes prob must be finite and >= 0")
    sums = prob.sum(axis=2)
    bad = np.abs(sums - 1.0) > _SUM_TOL
    if np.any(bad):
        s, a = np.argwhere(bad)[0]
        raise ValueError(
            f"the outcomes of each (s, a) must have probabilities summing to 1, "
            f"got {sums[s, a]!r} for (s, a) = ({s}, {a})"
        )
    if ns.min() < 0 or ns.max() >= S:
        raise ValueError(
            f"outcomes next_state must be states in [0, {S}), got values in [{ns.min()}, {ns.max()}]"
        )
    if not np.all(np.isfinite(out.reward)):
        raise ValueError("outcomes reward must be finite, found NaN or inf")


def _check_agree(given: Outcomes, derived: Outcomes) -> None:
    """Outcomes passed along with P and R must describe the same model."""
    if given.shape[:2] != derived.shape[:2] or given.n_objectives != derived.n_objectives:
        S, A, _ = derived.shape
        raise ValueError(
            f"outcomes must have shape ({S}, {A}, K) and m = {derived.n_objectives}, "
            f"got {given.shape} and m = {given.n_objectives}"
        )
    _check_outcomes(given)
    P, R = given.dense()
    P0, R0 = derived.dense()
    if not np.allclose(P, P0, atol=_ATOL):
        raise ValueError("outcomes disagree with P: they must describe the same transitions")
    if not np.allclose(R, R0, atol=_ATOL):
        raise ValueError("outcomes disagree with R: R[s, a] must be their expected reward")


def _check_terminal(terminal, S: int) -> np.ndarray:
    terminal = np.array(terminal)
    if terminal.shape != (S,) or terminal.dtype != bool:
        raise ValueError(
            f"terminal must be a bool array of shape ({S},), got {terminal.dtype} {terminal.shape}"
        )
    terminal.setflags(write=False)
    return terminal


def _check_start(start, S: int):
    if isinstance(start, bool):
        raise TypeError(f"start must be a state index or a probability vector, got {start!r}")
    if isinstance(start, numbers.Integral):
        if not 0 <= int(start) < S:
            raise ValueError(f"start must be a state index in [0, {S}), got {start!r}")
        return int(start)
    if isinstance(start, numbers.Real):
        raise TypeError(f"start as a state index must be an integer, got {start!r}")
    try:
        arr = np.array(start, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"start must be a state index or a probability vector, got {_show(start)}"
        ) from None
    if (
        arr.shape != (S,)
        or not np.all(np.isfinite(arr))
        or np.any(arr < 0)
        or abs(arr.sum() - 1.0) > _SUM_TOL
    ):
        raise ValueError(
            f"start must be a state index or a probability vector of length {S}, got {_show(start)}"
        )
    arr.setflags(write=False)
    return arr


def _check_objectives(objectives, m: int) -> tuple[str, ...]:
    if objectives is None:
        return tuple(f"o{i + 1}" for i in range(m))
    if isinstance(objectives, str):
        objectives = (objectives,)
    objectives = tuple(str(o) for o in objectives)
    if len(objectives) != m:
        raise ValueError(f"objectives must name all {m} objectives of R, got {objectives!r}")
    if len(set(objectives)) != m:
        raise ValueError(f"objectives must have distinct names, got {objectives!r}")
    return objectives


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
