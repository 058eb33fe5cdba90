"""Exercises of notebook 02, vector TD. Every right answer is computed by the library."""

from __future__ import annotations

import numpy as np

from .. import maps
from ..sof import sof
from ..td import td_update
from . import close, exercise

NB = "02_vector_td"

# The transition of exercises 2 to 4. The notebook imports these names, so what it
# shows and what is graded are one data; it is not the worked example of section 3, so
# its answers are the student's to compute. A straight move (path cost -1) into a cell
# of safety penalty 0.6; Q(s', .) has no ties, so a* is unique.
Q_SA = np.array([-1.0, -3.0])  # Q(s, a): (path, safety)
REWARD = np.array([-1.0, -0.6])  # the vector reward r
Q_NEXT = np.array([[-2.0, -1.0], [-0.5, -3.0], [-1.5, -1.2], [-2.5, 0.0]])  # Q(s', .)
WEIGHTS = (0.5, 0.5)
ALPHA, GAMMA = 0.5, 0.95


def _update(terminal=False):
    # No ties in Q_NEXT: a* does not depend on the generator's draws.
    rng = np.random.default_rng(0)
    return td_update(Q_SA, REWARD, Q_NEXT, WEIGHTS, ALPHA, GAMMA, terminal=terminal, rng=rng)


@exercise(NB, "sof_value")
def sof_value(answer):
    """SOF of Q(s, a) = (-3, -1) with weights (0.25, 0.75)."""
    right = float(sof([-3.0, -1.0], (0.25, 0.75)))
    if close(answer, right):
        return True, f"right: 0.25 * (-3) + 0.75 * (-1) = {right}"
    return False, "weigh each objective: sum_o w_o Q_o"


@exercise(NB, "a_star")
def a_star(answer):
    """a* in s' for the exercise transition."""
    _, _, right = _update()
    if int(answer) == right:
        return True, f"right: action {right} has the largest SOF in s'"
    return False, "compute SOF(Q(s', a')) for every a' and take the largest"


@exercise(NB, "td_delta")
def td_delta(answer):
    """The vector TD error delta of the exercise transition."""
    _, right, _ = _update()
    if close(answer, right):
        return True, f"right: delta = {np.round(right, 4)}"
    return False, "delta = r + gamma Q(s', a*) - Q(s, a), one component per objective"


@exercise(NB, "terminal_update")
def terminal_update(answer):
    """New Q(s, a) if s' were terminal."""
    right, _, _ = _update(terminal=True)
    if close(answer, right):
        return True, f"right: nothing is bootstrapped, Q moves halfway to r: {np.round(right, 4)}"
    return False, "at a terminal s' the target is r alone"


@exercise(NB, "windy_steps")
def windy_steps(answer):
    """Steps of the greedy path learned on the windy gridworld (exercise 5's settings)."""
    from ..experiment import expected_steps
    from ..learner import train
    from ..strategies import EpsilonGreedy

    mdp = maps.windy_gridworld(actions=4).to_mdp()
    r = train(mdp, weights=(1, 0), strategy=EpsilonGreedy(0.1), episodes=300, gamma=1.0, seed=0)
    right = expected_steps(mdp, r.policy)
    if close(answer, right):
        return True, f"right: {right:g} steps, Sutton and Barto's answer for the 4-move windy grid"
    return False, "train, then follow result.policy from the start (expected_steps does it)"
