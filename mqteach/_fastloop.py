"""The training loop of MQ-Learning (the paper's Algorithm 1), compiled when possible.

:func:`train_loop` is plain Python over numpy arrays, written scalar by scalar so that
numba can compile it unchanged (``numba.njit(cache=True)``). Where numba is missing,
or ``MQTEACH_NO_NUMBA=1`` is set, the very same function runs uncompiled: about two
hundred times slower (here 54k against 9.6M steps/s), same numbers. Why numba: the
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
def sof_of(Q, s, a, w):
    """SOF(Q(s, a)) = sum_o w_o Q_o(s, a)."""
    x = 0.0
    for o in range(Q.shape[2]):
        x += w[o] * Q[s, a, o]
    return x


@_jitable
def greedy_action(V, s, key):
    """argmax_a V[s, a] with uniform random tie-breaking (V holds SOF(Q), (S, A))."""
    A = V.shape[1]
    best = V[s, 0]
    n_best = 1
    first = 0
    for a in range(1, A):
        x = V[s, a]
        if x > best:
            best, n_best, first = x, 1, a
        elif x == best:
            n_best += 1
    if n_best == 1:
        return first
    j = int(uniform(key) * n_best)
    for a in range(A):
        if V[s, a] == best:
            if j == 0:
                return a
            j -= 1
    return first  # unreachable: j < n_best


@_jitable
def select_action(V, s, kind, param, p, key):
    """One action of the behaviour policy in state s; -1 if roulette meets negative fitness.

    ``V`` (S, A) holds SOF(Q); ``p`` (A,) is scratch for the wheel's weights.
    """
    A = V.shape[1]
    if kind == EPSILON_GREEDY:
        if uniform(key) < param:
            return min(int(uniform(key) * A), A - 1)
        return greedy_action(V, s, key)
    if kind == GREEDY:
        return greedy_action(V, s, key)
    # The wheel: p(a) proportional to a weight g(a); spin u in [0, total).
    total = 0.0
    if kind == SOFTMAX:
        best = V[s, 0]
        for a in range(1, A):
            if V[s, a] > best:
                best = V[s, a]
        for a in range(A):
            # exp((v - max v) / tau): every exponent <= 0, the best gets exactly 1.
            p[a] = np.exp((V[s, a] - best) / param)
            total += p[a]
    else:  # ROULETTE: fitness-proportionate, defined only for fitness >= 0
        for a in range(A):
            if V[s, a] < 0.0:
                return -1
            p[a] = V[s, a]
            total += p[a]
        if total == 0.0:
            return min(int(uniform(key) * A), A - 1)
    u = uniform(key) * total
    acc = 0.0
    for a in range(A):
        acc += p[a]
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
    S, A, m = Q.shape[0], Q.shape[1], Q.shape[2]
    K = next_state.shape[2]
    p = np.empty(A)
    # V[s, a] = SOF(Q(s, a)), kept in step with Q: every choice reads V.
    V = np.empty((S, A))
    for s in range(S):
        for a in range(A):
            V[s, a] = sof_of(Q, s, a, w)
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
            a = select_action(V, s, kind, param, p, key)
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
                a_star = greedy_action(V, s2, key)
                for o in range(m):
                    target = reward[s, a, k, o] + gamma * Q[s2, a_star, o]
                    Q[s, a, o] += alpha * (target - Q[s, a, o])
            V[s, a] = sof_of(Q, s, a, w)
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
