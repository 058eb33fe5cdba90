"""The training loop of MQ-Learning (the paper's Algorithm 1), compiled when possible.

:func:`train_loop` is plain Python over numpy arrays, written scalar by scalar so that
numba can compile it unchanged (``numba.njit(cache=True)``). Where numba is missing,
or ``MQTEACH_NO_NUMBA=1`` is set, the very same function runs uncompiled: about two
hundred times slower (here 36k against 7.5M steps/s), same numbers. Why numba: the
loop stays readable Python with a single source for both paths, and the compiled
loop runs within a few times of a C loop (about 30M steps/s on this machine), fast
enough to retrain live under a slider.

Random numbers. One numpy Generator is the only source of randomness: the learner
draws one 64-bit key from it per run, and the loop expands that key with SplitMix64
(Steele, Lea and Flood 2014), a counter-based generator: the i-th draw is a fixed
mixing function of key + i * 0x9E3779B97F4A7C15. Its 53 high bits give a uniform
double in [0, 1). Implemented here once in uint64 arithmetic, it gives identical
streams compiled and uncompiled; so the same seed gives the same curves either way.

Draws per step, in order: one for an epsilon-greedy coin (plus one for the random
action if exploring), or one for the roulette/softmax wheel; one more whenever a
greedy choice has ties; one for the outcome of the move (inverse CDF over
``mdp.outcomes.cumulative``, as :meth:`mqteach.momdp.Outcomes.sample` does); one
more for a tie in the TD target's a*. Episodes start with one draw when the start
is a distribution.
"""

from __future__ import annotations

import os
from functools import lru_cache

import numpy as np

try:  # helpers stay plain Python functions, and numba compiles them into the loop
    from numba.extending import register_jitable as _jitable

    _HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised where numba is absent

    def _jitable(fn):
        return fn

    _HAVE_NUMBA = False

# SplitMix64 constants (uint64 scalars so both numpy and numba stay in uint64).
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)
_TO_UNIT = 1.0 / 9007199254740992.0  # 2**-53

GREEDY, EPSILON_GREEDY, SOFTMAX, ROULETTE = 0, 1, 2, 3  # as in mqteach.strategies


@_jitable
def uniform(key):
    """Advance the SplitMix64 counter ``key`` (a 1-element uint64 array); a U[0, 1) draw."""
    z = key[0] + _GOLDEN
    key[0] = z
    z = (z ^ (z >> _S30)) * _MIX1
    z = (z ^ (z >> _S27)) * _MIX2
    z = z ^ (z >> _S31)
    return float(z >> _S11) * _TO_UNIT


@_jitable
def greedy_action(Q, s, w, v, key):
    """argmax_a SOF(Q[s, a]) with uniform random tie-breaking; ``v`` is scratch (A,)."""
    A, m = Q.shape[1], Q.shape[2]
    best = -np.inf
    n_best = 0
    first = 0
    for a in range(A):
        x = 0.0
        for o in range(m):
            x += w[o] * Q[s, a, o]
        v[a] = x
        if x > best:
            best, n_best, first = x, 1, a
        elif x == best:
            n_best += 1
    if n_best == 1:
        return first
    j = int(uniform(key) * n_best)
    for a in range(A):
        if v[a] == best:
            if j == 0:
                return a
            j -= 1
    return first  # unreachable: j < n_best


@_jitable
def select_action(Q, s, w, kind, param, v, key):
    """One action of the behaviour policy in state s; -1 if roulette meets negative fitness."""
    A, m = Q.shape[1], Q.shape[2]
    if kind == EPSILON_GREEDY:
        if uniform(key) < param:
            return min(int(uniform(key) * A), A - 1)
        return greedy_action(Q, s, w, v, key)
    if kind == GREEDY:
        return greedy_action(Q, s, w, v, key)
    # The wheel: p(a) proportional to a weight g(a); spin u in [0, total).
    best = -np.inf
    for a in range(A):
        x = 0.0
        for o in range(m):
            x += w[o] * Q[s, a, o]
        v[a] = x
        if x > best:
            best = x
    total = 0.0
    if kind == SOFTMAX:
        for a in range(A):
            # exp((v - max v) / tau): every exponent <= 0, the best gets exactly 1.
            v[a] = np.exp((v[a] - best) / param)
            total += v[a]
    else:  # ROULETTE: fitness-proportionate, defined only for fitness >= 0
        for a in range(A):
            if v[a] < 0.0:
                return -1
            total += v[a]
        if total == 0.0:
            return min(int(uniform(key) * A), A - 1)
    u = uniform(key) * total
    acc = 0.0
    for a in range(A):
        acc += v[a]
        if u < acc:
            return a
    return A - 1  # rounding at the wheel's end


def train_loop(
    next_state,
    cumulative,
    reward,
    collision,
    terminal,
    start_state,
    start_cdf,
    w,
    Q,
    kind,
    explore,
    max_steps,
    alpha,
    gamma,
    key,
    steps_out,
    returns_out,
    collisions_out,
):
    """Run ``len(explore)`` episodes of MQ-Learning, updating ``Q`` (S, A, m) in place.

    Fills ``steps_out`` (episodes,), ``returns_out`` (episodes, m) (undiscounted sums
    of vector rewards) and ``collisions_out`` (episodes,). Returns -1 when done, or
    the state where the roulette rule met a negative fitness (training stops there;
    the episodes after it are left at zero).
    """
    A, m = Q.shape[1], Q.shape[2]
    K = next_state.shape[2]
    S = Q.shape[0]
    v = np.empty(A)
    for ep in range(explore.shape[0]):
        param = explore[ep]
        s = start_state
        if s < 0:  # a start distribution: inverse CDF
            u = uniform(key)
            s = 0
            while s < S - 1 and start_cdf[s] <= u:
                s += 1
        t = 0
        while t < max_steps:
            a = select_action(Q, s, w, kind, param, v, key)
            if a < 0:
                return s
            # Sample the outcome k of (s, a): first k with cumulative > u.
            u = uniform(key)
            k = 0
            while k < K - 1 and cumulative[s, a, k] <= u:
                k += 1
            s2 = next_state[s, a, k]
            t += 1
            # ---- Algorithm 1: a* = argmax SOF(Q(s2, .)); delta = r + gamma Q(s2, a*) - Q(s, a)
            if terminal[s2]:
                for o in range(m):
                    Q[s, a, o] += alpha * (reward[s, a, k, o] - Q[s, a, o])
            else:
                a_star = greedy_action(Q, s2, w, v, key)
                for o in range(m):
                    target = reward[s, a, k, o] + gamma * Q[s2, a_star, o]
                    Q[s, a, o] += alpha * (target - Q[s, a, o])
            for o in range(m):
                returns_out[ep, o] += reward[s, a, k, o]
            if collision[s, a, k]:
                collisions_out[ep] += 1
            s = s2
            if terminal[s]:
                break
        steps_out[ep] = t
    return -1


def use_numba() -> bool:
    """Whether the compiled path is used: numba importable and MQTEACH_NO_NUMBA unset."""
    return _HAVE_NUMBA and os.environ.get("MQTEACH_NO_NUMBA", "") in ("", "0")


@lru_cache(maxsize=1)
def _compiled():
    import numba

    return numba.njit(cache=True)(train_loop)


def run(*args) -> int:
    """Call :func:`train_loop`, compiled if :func:`use_numba`, else as plain Python."""
    if use_numba():
        return int(_compiled()(*args))
    with np.errstate(over="ignore"):  # uint64 wrap-around is SplitMix64's arithmetic
        return int(train_loop(*args))
