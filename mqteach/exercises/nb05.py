"""Exercises of notebook 05, reproducing the paper. Right answers are computed by the library."""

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


@exercise(NB, "optimal_steps")
def optimal_steps(answer):
    """Expected steps of the DP-optimal policy (weights (0.5, 0.5)) from the start."""
    from ..experiment import expected_steps

    mdp = maps.wei_ni_2019().to_mdp()
    right = expected_steps(mdp, value_iteration(mdp, (0.5, 0.5)).policy)
    if close(answer, right):
        return True, f"right: {right:.4g} steps"
    return False, "solve with value_iteration, then expected_steps(mdp, solution.policy)"


@exercise(NB, "adaptive_last200")
def adaptive_last200(answer):
    """Mean steps over the last 200 episodes of adaptive-epsilon, over the 10 runs."""
    right = _summary("adaptive-epsilon").mean_steps_last
    if close(answer, right, rtol=1e-6):
        return True, f"right: {right:.4f}"
    return False, "average ex.curves['adaptive-epsilon'][:, -200:] (all runs, last 200 episodes)"


@exercise(NB, "softmax_share")
def softmax_share(answer):
    """Share of reachable cells where softmax's greedy action is optimal (mean over runs)."""
    right = _summary("softmax").optimal_share
    if close(answer, right, rtol=1e-6):
        return True, f"right: {right:.1%}"
    return False, "read it from ex.summary() (optimal_share of the softmax row)"


@exercise(NB, "still_water_steps")
def still_water_steps(answer):
    """Expected steps of the DP-optimal policy on the default map without the current."""
    from ..experiment import expected_steps

    mdp = maps.wei_ni_2019(drift_prob=0.0).to_mdp()
    right = expected_steps(mdp, value_iteration(mdp, (0.5, 0.5)).policy)
    if close(answer, right):
        return True, f"right: {right:.4g} steps"
    return False, "maps.wei_ni_2019(drift_prob=0.0), then as in exercise 1"
