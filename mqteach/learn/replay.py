"""Experience replay for linear vector Q-learning: sweep the semi-gradient update over
every transition stored so far.

One-sample, constant-step TD (:func:`mqteach.learn.approx.update_linear`) moves Q(x, a)
by alpha times the TD error of *one* next state; in a current that scatters the robot,
that error is mostly the noise of the sample (docs/drift-world.md measures it at 8-19
times the gap between the best and second-best action at 1-3 m/s), and a value needs
as many episodes as it is moves from the goal to travel back along the path. Replay
(Lin 1992; the DQN of Mnih et al. 2015 samples mini-batches of it) keeps the
transitions (phi(x), a, r, phi(x'), terminal) and applies the same semi-gradient
update to all of them again, every ``every`` episodes, ``sweeps`` times:

    delta_t   = r_t + gamma Q(x'_t, a*_t) - Q(x_t, a_t)        (a*_t greedy by the SOF;
                                                               y_t = r_t when terminal)
    W[a, o, i] <- W[a, o, i] + alpha sum_t [a_t = a] delta_t,o phi_t,i / n_a,i

with every delta of a sweep computed at the sweep's start (the targets held fixed, as
DQN's target network holds them), and n_a,i = sum_t [a_t = a] phi_t,i (phi_t . phi_t),
the visits of feature i under action a. The step alpha / n_a,i is a Robbins-Monro
averaging step: for one-hot features and alpha = 1 a sweep sets Q(s, a) to the mean of
its sampled targets, one sweep of value iteration on the transitions seen (so the noise
of single samples averages out), and for tile codings it is the mean semi-gradient of
the transitions that touch each weight. Nothing is a model the learner was given: every
target is a stored sample of the environment's own moves, and the update is still the
semi-gradient one (no gradient through the target).

Greedy ties in a sweep go to the lowest action (ties need equal weights, which only
features never updated keep).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..validation import check_positive_int, check_probability


@dataclass(frozen=True)
class Replay:
    """How :func:`mqteach.learn.approx.train_linear` replays: every ``every`` episodes,
    ``sweeps`` sweeps of step ``alpha`` (in (0, 1]) over all stored transitions."""

    every: int = 10
    sweeps: int = 10
    alpha: float = 0.7

    def __post_init__(self):
        check_positive_int("every", self.every)
        check_positive_int("sweeps", self.sweeps)
        value = check_probability("alpha", self.alpha)
        if value == 0.0:
            raise ValueError("alpha must be in (0, 1] (0 would never learn), got 0.0")


class ReplayBuffer:
    """The transitions of a training run, in arrays that grow by doubling.

    Every transition has the same number k of stored features (a map's ``n_active``:
    tile codings and their concatenations; dense maps store all d). Each transition
    refers to its x' among the distinct feature vectors stored (``state2``, rows of
    ``states_index`` and ``states_value``) and to its (x, a) among the distinct pairs
    (``pair``, rows of ``pairs``), so that a sweep computes each Q(x', a*) and Q(x, a)
    once, with the same bits as once per transition.
    """

    def __init__(self, k: int, m: int, capacity: int = 4096):
        self.k, self.m, self.n = k, m, 0
        self._states: dict[tuple[bytes, bytes], int] = {}
        self._pairs: dict[tuple[int, int], int] = {}
        self.states_index = np.zeros((capacity, k), dtype=np.int64)
        self.states_value = np.zeros((capacity, k))
        self.pairs = np.zeros((capacity, 2), dtype=np.int64)  # (state, action)
        self._alloc(capacity)

    def _alloc(self, capacity: int) -> None:
        old = getattr(self, "index", None)
        fields = {
            "index": ((capacity, self.k), np.int64),
            "value": ((capacity, self.k), float),
            "action": ((capacity,), np.int64),
            "reward": ((capacity, self.m), float),
            "terminal": ((capacity,), bool),
            "state2": ((capacity,), np.int64),  # the distinct state of x'
            "pair": ((capacity,), np.int64),  # the distinct (state of x, a)
        }
        for name, (shape, dtype) in fields.items():
            arr = np.zeros(shape, dtype=dtype)
            if old is not None:
                arr[: self.n] = getattr(self, name)[: self.n]
            setattr(self, name, arr)

    @property
    def n_states(self) -> int:
        """The distinct feature vectors stored."""
        return len(self._states)

    @property
    def n_pairs(self) -> int:
        """The distinct (feature vector, action) pairs stored."""
        return len(self._pairs)

    def _state(self, index, value) -> int:
        index = np.asarray(index, dtype=np.int64)
        value = np.asarray(value, dtype=float)
        key = (index.tobytes(), value.tobytes())
        s = self._states.get(key)
        if s is None:
            s = self._states[key] = len(self._states)
            if s == len(self.states_index):
                self.states_index = _grown(self.states_index)
                self.states_value = _grown(self.states_value)
            self.states_index[s], self.states_value[s] = index, value
        return s

    def add(self, index, value, a, reward, index2, value2, terminal) -> None:
        if len(index) != self.k or len(index2) != self.k:
            raise ValueError(
                f"every transition must have {self.k} active features (the map's n_active), "
                f"got {len(index)} and {len(index2)}"
            )
        if self.n == len(self.action):
            self._alloc(2 * len(self.action))
        n = self.n
        self.index[n], self.value[n], self.action[n] = index, value, a
        self.reward[n], self.terminal[n] = reward, terminal
        self.state2[n] = self._state(index2, value2)
        key = (self._state(index, value), int(a))
        p = self._pairs.get(key)
        if p is None:
            p = self._pairs[key] = len(self._pairs)
            if p == len(self.pairs):
                self.pairs = _grown(self.pairs)
            self.pairs[p] = key
        self.pair[n] = p
        self.n += 1

    def steps(self, A: int, d: int, alpha: float) -> tuple[np.ndarray, np.ndarray]:
        """``(flat, step)`` of a sweep over the transitions stored: each stored feature's
        weight index a d + i, and the (A, d) steps alpha / n_a,i (module docstring). They
        depend on the transitions only, so the sweeps between two additions share them."""
        key = (self.n, A, d, alpha)
        if getattr(self, "_steps_key", None) != key:
            n = self.n
            index, value, a = self.index[:n], self.value[:n], self.action[:n]
            flat = (a[:, None] * d + index).ravel()
            norm = (value * value).sum(axis=1, keepdims=True)  # phi . phi per transition
            visits = np.bincount(flat, weights=(value * norm).ravel(), minlength=A * d)
            step = (alpha / np.where(visits > 0, visits, 1.0)).reshape(A, d)  # alpha / n_a,i
            self._steps_key, self._steps = key, (flat, step)
        return self._steps


def replay_sweep(W, w, buffer: ReplayBuffer, alpha: float, gamma: float) -> np.ndarray:
    """One sweep (module docstring) of ``W`` (A, m, d) in place over ``buffer``;
    returns the (n, m) TD errors it applied."""
    A, m, d = W.shape
    n = buffer.n
    S, P = buffer.n_states, buffer.n_pairs
    si, sv = buffer.states_index[:S], buffer.states_value[:S]  # the distinct states
    sof = np.tensordot(w, W, axes=(0, 1))  # (A, d): SOF(W_a phi) = sof[a] . phi
    a_star = np.einsum("ank,nk->an", sof[:, si], sv).argmax(axis=0)  # (S,) SOF-greedy
    flat, step = buffer.steps(A, d, alpha)  # flat: a d + i of every stored (a, i)
    per_weight = W.transpose(0, 2, 1).reshape(A * d, m)  # row a d + i: W[a, :, i]
    q_star = np.einsum("nkm,nk->nm", per_weight[a_star[:, None] * d + si], sv)  # Q(x', a*)
    q_star = q_star[buffer.state2[:n]]
    q_star[buffer.terminal[:n]] = 0.0
    ps, pa = buffer.pairs[:P, 0], buffer.pairs[:P, 1]
    q = np.einsum("nkm,nk->nm", per_weight[pa[:, None] * d + si[ps]], sv[ps])  # Q(x, a)
    q = q[buffer.pair[:n]]  # (n, m)
    value = buffer.value[:n]
    delta = buffer.reward[:n] + gamma * q_star - q
    for o in range(m):
        g = np.bincount(flat, weights=(value * delta[:, o : o + 1]).ravel(), minlength=A * d)
        W[:, o, :] += step * g.reshape(A, d)
    return delta


def _grown(arr: np.ndarray) -> np.ndarray:
    out = np.zeros((2 * len(arr), *arr.shape[1:]), dtype=arr.dtype)
    out[: len(arr)] = arr
    return out


__all__ = ["Replay", "ReplayBuffer", "replay_sweep"]
