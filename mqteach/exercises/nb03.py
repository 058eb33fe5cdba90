"""Exercises of notebook 03, exploration. Every right answer is computed by the library."""

from __future__ import annotations

import numpy as np

from ..schedules import ExponentialDecay
from ..selection import epsilon_greedy_probs, greedy_probs, roulette_probs, softmax_probs
from . import close, exercise

NB = "03_exploration"

# One state's vector Q-values (A = 4 actions, objectives path and safety): the
# notebook imports Q_EX and W_EX, so what it shows and what is graded are one data.
Q_EX = np.array([[-2.0, -1.0], [-1.5, -1.0], [-3.0, 0.0], [-1.0, -2.5]])
W_EX = (0.5, 0.5)
RULES = ("greedy", "epsilon-greedy", "roulette", "softmax")


@exercise(NB, "eps_probs")
def eps_probs(answer):
    """Epsilon-greedy probabilities of Q_EX with epsilon = 0.2."""
    right = epsilon_greedy_probs(Q_EX, W_EX, 0.2)
    if close(answer, right):
        return True, f"right: {np.round(right, 4)}"
    return False, "the greedy action gets 1 - eps + eps / A, every other action eps / A"


@exercise(NB, "softmax_probs")
def softmax_probs_(answer):
    """Softmax probabilities of Q_EX with tau = 0.5."""
    right = softmax_probs(Q_EX, W_EX, 0.5)
    if close(answer, right):
        return True, f"right: {np.round(right, 4)}"
    return False, "exp(SOF / tau), normalised to sum to 1"


SCALE = 3.0  # exercise 3 multiplies every value by it (the notebook shows shifts, not scalings)


def _invariant_rules() -> set[str]:
    rng = np.random.default_rng(0)
    q = rng.random((5, 2)) + 0.5  # positive, so roulette is defined before and after
    scaled = q * SCALE
    out = set()
    for name, fn in (
        ("greedy", lambda x: greedy_probs(x, W_EX)),
        ("epsilon-greedy", lambda x: epsilon_greedy_probs(x, W_EX, 0.3)),
        ("roulette", lambda x: roulette_probs(x, W_EX)),
        ("softmax", lambda x: softmax_probs(x, W_EX, 0.7)),
    ):
        if np.allclose(fn(q), fn(scaled)):
            out.add(name)
    return out


@exercise(NB, "scale_invariant")
def scale_invariant(answer):
    """The rules whose probabilities do not change when all values are multiplied by SCALE."""
    right = _invariant_rules()
    got = {str(a) for a in answer} if not isinstance(answer, str) else {answer}
    if not got <= set(RULES):
        return False, f"name rules from {RULES}"
    if got == right:
        return True, ("right: softmax alone changes: multiplying v by c is dividing tau by c")
    return False, "try each *_probs function on some positive q and on 3 * q"


@exercise(NB, "floor_episode")
def floor_episode(answer):
    """First episode at which ExponentialDecay(1.0, 0.01, 0.98) is at its floor."""
    v = ExponentialDecay(1.0, 0.01, 0.98).values(1000)
    right = int(np.flatnonzero(v == 0.01)[0])
    if int(answer) == right:
        return True, f"right: episode {right} (0.98 ** e <= 0.01 first at e = {right})"
    return False, "the first e with 0.98 ** e <= 0.01; schedule.values(n) lists them all"
