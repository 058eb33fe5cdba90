"""Exercises of notebook 05, reproducing the paper. Right answers are computed by the library.

Each asks for a number the notebook does not print: another weighting (1), another window
(2), the best run rather than the mean (3), another map (4)."""

from __future__ import annotations

from functools import lru_cache

from .. import maps, value_iteration
from . import close, exercise

NB = "05_reproducing_the_paper"


@lru_cache(maxsize=1)
def _experiment():
    from ..experiment import run_experiment

    return run_experiment(progress=False)  # the defaults: the notebook's experiment


def _summary(name):
    return next(s for s in _experiment().summary() if s.strategy == name)


OPTIMAL_STEPS_WEIGHTS = (0.9, 0.1)  # exercise 1: not the notebook's (0.5, 0.5)
LAST = 100  # exercise 2: the notebook's windows are 200 episodes


@exercise(NB, "optimal_steps")
def optimal_steps(answer):
    """Expected steps of the DP-optimal policy (weights (0.9, 0.1)) from the start."""
    from ..experiment import expected_steps

    mdp = maps.wei_ni_2019().to_mdp()
    right = expected_steps(mdp, value_iteration(mdp, OPTIMAL_STEPS_WEIGHTS).policy)
    if close(answer, right):
        return True, f"right: {right:.4g} steps"
    return False, (
        "solve with value_iteration(mdp, (0.9, 0.1)), then expected_steps(mdp, solution.policy)"
    )


@exercise(NB, "adaptive_last100")
def adaptive_last100(answer):
    """Mean steps over the last 100 episodes of adaptive-epsilon, over the 10 runs."""
    right = float(_experiment().curves["adaptive-epsilon"][:, -LAST:].mean())
    if close(answer, right, rtol=1e-6):
        return True, f"right: {right:.4f}"
    return False, "average ex.curves['adaptive-epsilon'][:, -100:] (all runs, last 100 episodes)"


@exercise(NB, "softmax_share")
def softmax_share(answer):
    """Share of reachable cells where softmax's greedy action is optimal, in its best run."""
    from ..experiment import policy_agreement

    ex = _experiment()
    right = max(
        policy_agreement(r.greedy_actions(), ex.optimal.optimal_actions, ex.cells)
        for r in ex.results["softmax"]
    )
    if close(answer, right, rtol=1e-6):
        return (
            True,
            f"right: {right:.1%} (the mean over runs is {_summary('softmax').optimal_share:.1%})",
        )
    return False, (
        "for each run r in ex.results['softmax']: policy_agreement(r.greedy_actions(), "
        "ex.optimal.optimal_actions, ex.cells); take the largest"
    )


@exercise(NB, "still_water_steps")
def still_water_steps(answer):
    """Expected steps of the DP-optimal policy on the default map without the current."""
    from ..experiment import expected_steps

    mdp = maps.wei_ni_2019(drift_prob=0.0).to_mdp()
    right = expected_steps(mdp, value_iteration(mdp, (0.5, 0.5)).policy)
    if close(answer, right):
        return True, f"right: {right:.4g} steps"
    return False, "maps.wei_ni_2019(drift_prob=0.0), then as in exercise 1"
