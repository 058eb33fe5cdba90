"""Action-selection rules over one state's vector Q-values ``q`` (A, m).

Every rule first scalarises with the synthetic objective, ``v = SOF(q)`` (A,), then:

* greedy:          p(a) = 1 / |argmax v| on the maximisers (ties broken at random);
* epsilon-greedy:  p(a) = (1 - eps) greedy(a) + eps / A
                   (with probability eps a uniformly random action, any action);
* roulette wheel:  p(a) = v(a) / sum_b v(b)  (fitness-proportionate, the paper's
                   Algorithm 2); defined only for v >= 0, which is the paper's point;
* softmax:         p(a) = exp(v(a) / tau) / sum_b exp(v(b) / tau)   (Boltzmann, tau > 0).

``*_probs`` functions return the (A,) distribution; the others draw one action
with a passed ``np.random.Generator``. :func:`roulette_wheel` is the sampling
mechanism both the roulette and the softmax rule use (the paper's Algorithms 2, 3):
spin once, ``u ~ U[0, 1)``, take the first action whose cumulative probability
exceeds ``u``.
"""

from __future__ import annotations

import numbers

import numpy as np

from ._checks import _show, check_probability
from .sof import sof


def _values(q, weights) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] == 0:
        raise ValueError(
            f"q must be one state's Q-values of shape (A, m) with A >= 1, got shape {q.shape}"
        )
    return sof(q, weights)


def _check_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            f"rng must be a numpy Generator (np.random.default_rng(seed)), got {_show(rng)}"
        )
    return rng


def check_tau(tau) -> float:
    """A softmax temperature: a finite number > 0."""
    if isinstance(tau, bool) or not isinstance(tau, numbers.Real):
        raise TypeError(f"tau must be a real number > 0, got {_show(tau)}")
    tau = float(tau)
    if not (np.isfinite(tau) and tau > 0):
        raise ValueError(f"tau must be a finite number > 0 (the temperature), got {tau!r}")
    return tau


# ---------------------------------------------------------------------- greedy
def greedy_probs(q, weights) -> np.ndarray:
    """p(a) = 1/n on the n actions of largest SOF, 0 elsewhere."""
    v = _values(q, weights)
    best = v == v.max()
    return best / best.sum()


def greedy(q, weights, rng: np.random.Generator) -> int:
    """argmax_a SOF(q[a]), a uniformly random one among exact ties."""
    v = _values(q, weights)
    ties = np.flatnonzero(v == v.max())
    if len(ties) == 1:
        return int(ties[0])
    return int(ties[_check_rng(rng).integers(len(ties))])


# --------------------------------------------------------------- epsilon-greedy
def epsilon_greedy_probs(q, weights, epsilon: float) -> np.ndarray:
    """p(a) = (1 - eps) greedy(a) + eps / A."""
    epsilon = check_probability("epsilon", epsilon)
    g = greedy_probs(q, weights)
    return (1.0 - epsilon) * g + epsilon / len(g)


def epsilon_greedy(q, weights, epsilon: float, rng: np.random.Generator) -> int:
    """With probability eps a uniformly random action, else the greedy one."""
    epsilon = check_probability("epsilon", epsilon)
    rng = _check_rng(rng)
    if rng.random() < epsilon:
        return int(rng.integers(np.asarray(q).shape[0]))
    return greedy(q, weights, rng)


# -------------------------------------------------------------- roulette wheel
def roulette_wheel(probs, u: float) -> int:
    """The wheel itself: the first action whose cumulative probability exceeds ``u``.

    ``probs`` (A,) must be a probability vector and ``u`` in [0, 1). The last
    cumulative sum is taken as exactly 1, so rounding never runs off the wheel.
    """
    probs = np.asarray(probs, dtype=float)
    if probs.ndim != 1 or len(probs) == 0 or np.any(probs < 0) or not np.isclose(probs.sum(), 1):
        raise ValueError(f"probs must be a probability vector (>= 0, summing to 1), got {probs}")
    if not 0.0 <= u < 1.0:
        raise ValueError(f"u must be in [0, 1), got {u!r}")
    cum = np.cumsum(probs)
    cum[-1] = 1.0
    return int(np.searchsorted(cum, u, side="right"))


def roulette_probs(q, weights) -> np.ndarray:
    """Fitness-proportionate probabilities p(a) = f(a) / sum_b f(b), f = SOF(q).

    Raises ValueError when any fitness is negative: a negative share of the wheel is
    not a probability. That is the paper's point: pathfinding rewards are costs, so
    Q-values turn negative after the first update and this rule cannot be used.
    All-zero fitness (e.g. a fresh zero table) carries no preference: uniform.
    """
    f = _values(q, weights)
    if np.any(f < 0):
        a = int(np.argmin(f))
        raise ValueError(
            "roulette-wheel (fitness-proportionate) selection needs non-negative fitness: "
            f"p(a) = f(a) / sum f is a probability only when every f(a) >= 0, but "
            f"SOF(Q(s, {a})) = {f[a]:.6g}. Pathfinding rewards are costs, so Q-values go "
            "negative after the first update; this is why Wei and Ni (2019) turn to the "
            "Boltzmann (softmax) rule, which accepts values of any sign"
        )
    total = f.sum()
    if total == 0.0:
        return np.full(len(f), 1.0 / len(f))
    return f / total


def roulette(q, weights, rng: np.random.Generator) -> int:
    """One spin of the fitness-proportionate wheel (the paper's Algorithm 2)."""
    return roulette_wheel(roulette_probs(q, weights), _check_rng(rng).random())


# --------------------------------------------------------------------- softmax
def softmax_probs(q, weights, tau: float) -> np.ndarray:
    """Boltzmann probabilities exp(v/tau) / sum exp(v/tau), computed stably.

    Subtracting max v before exponentiating changes nothing mathematically (the
    factor exp(-max v / tau) cancels) but keeps every exponent <= 0: no overflow for
    tiny tau or huge values, and the best action keeps exp(0) = 1 (no 0 / 0).
    """
    tau = check_tau(tau)
    v = _values(q, weights)
    z = np.exp((v - v.max()) / tau)
    return z / z.sum()


def softmax(q, weights, tau: float, rng: np.random.Generator) -> int:
    """One Boltzmann draw, sampled by the roulette wheel (the paper's Algorithm 3)."""
    return roulette_wheel(softmax_probs(q, weights, tau), _check_rng(rng).random())
