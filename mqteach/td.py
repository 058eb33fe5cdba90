"""Vector temporal differences: the update of the paper's Algorithm 1 (MQ-Learning).

For one transition (s, a, r, s') with vector reward r in R^m,

    a*    = argmax_a' SOF(Q(s', a'))               (greedy, ties broken at random)
    y     = r + gamma Q(s', a*)                    (y = r when s' is terminal)
    delta = y - Q(s, a)                            (a vector: one TD error per objective)
    Q(s, a) <- Q(s, a) + alpha delta               (all m components at once)

Each component is the scalar Q-learning update of its objective, except that all
components bootstrap from the one action a* the synthetic objective picks. With
m = 1 (and weight 1) it is textbook Q-learning (Sutton and Barto, eq. 6.8).
"""

from __future__ import annotations

import numpy as np

from ._checks import _show, check_probability
from .selection import greedy


def td_target(reward, q_next_star, gamma: float, terminal: bool = False) -> np.ndarray:
    """``y = r + gamma Q(s', a*)``, or ``r`` when ``s'`` is terminal: shape (m,)."""
    reward = np.asarray(reward, dtype=float)
    if terminal:
        return reward.copy()
    return reward + gamma * np.asarray(q_next_star, dtype=float)


def td_error(q_sa, target) -> np.ndarray:
    """``delta = y - Q(s, a)``: the vector TD error, shape (m,)."""
    return np.asarray(target, dtype=float) - np.asarray(q_sa, dtype=float)


def td_update(
    q_sa,
    reward,
    q_next,
    weights,
    alpha: float,
    gamma: float,
    terminal: bool = False,
    rng: np.random.Generator | None = None,
) -> tuple[np.ndarray, np.ndarray, int]:
    """One vector TD update, as a pure function.

    Args:
        q_sa: (m,) the current Q(s, a).
        reward: (m,) the vector reward r of the transition.
        q_next: (A, m) the Q-values of the next state s'.
        weights: (m,) the SOF weights that choose a* in s'.
        alpha: the learning rate in (0, 1]. gamma: the discount in [0, 1].
        terminal: whether s' is terminal (then nothing is bootstrapped).
        rng: the ``np.random.Generator`` that breaks ties between equally good a*.
            Required unless ``terminal``: ties are the rule, not the exception (a
            zero-initialised table ties everywhere), and one generator carried from
            call to call is what makes them random, yet reproducible from its seed.

    Returns:
        ``(new_q_sa, delta, a_star)``: the updated (m,) values, the (m,) TD error
        and the action a* whose values were bootstrapped (-1 when terminal).
    """
    alpha = _check_alpha(alpha)
    gamma = check_probability("gamma", gamma)
    q_sa = np.asarray(q_sa, dtype=float)
    q_next = np.asarray(q_next, dtype=float)
    if q_next.ndim != 2 or q_next.shape[1] != q_sa.shape[-1]:
        raise ValueError(
            f"q_next must have shape (A, {q_sa.shape[-1]}) to match q_sa, got {q_next.shape}"
        )
    if terminal:
        a_star = -1
        target = td_target(reward, None, gamma, terminal=True)
    else:
        a_star = greedy(q_next, weights, _check_rng(rng))
        target = td_target(reward, q_next[a_star], gamma)
    delta = td_error(q_sa, target)
    return q_sa + alpha * delta, delta, a_star


def q_update(
    Q: np.ndarray,
    s: int,
    a: int,
    reward,
    s_next: int,
    terminal: bool,
    weights,
    alpha: float,
    gamma: float,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """Apply :func:`td_update` to a table ``Q`` (S, A, m) in place; return delta (m,).

    ``rng`` (a ``np.random.Generator``) is required unless ``terminal``, as there.
    """
    new, delta, _ = td_update(Q[s, a], reward, Q[s_next], weights, alpha, gamma, terminal, rng)
    Q[s, a] = new
    return delta


def _check_rng(rng) -> np.random.Generator:
    if not isinstance(rng, np.random.Generator):
        raise TypeError(
            "rng must be a numpy Generator (np.random.default_rng(seed)) whenever s' is not "
            "terminal: it breaks ties between equally good a*; pass the same one to every "
            f"call, got {_show(rng)}"
        )
    return rng


def _check_alpha(alpha) -> float:
    value = check_probability("alpha", alpha)
    if value == 0.0:
        raise ValueError("alpha must be in (0, 1] (0 would never learn), got 0.0")
    return value
