"""mqteach: multi-objective Q-learning for robot pathfinding under disturbance.

A teaching library for Wei and Ni (2019), "Multiobjective model-free learning for
robot pathfinding with environmental disturbances". ``import mqteach`` stays light:
the Gymnasium environment and the toy-text bridge load on first use.
"""

from __future__ import annotations

from importlib import import_module

from . import maps
from .actions import ARROWS_8, MOVES_8, NAMES_8
from .config import TrainConfig
from .dp import DEFAULT_GAMMA, Solution, improper_states, policy_evaluation, value_iteration
from .gridworld import GridWorld
from .momdp import MOMDP, Outcomes
from .pareto import ParetoFront, pareto_front
from .paths import most_likely_path
from .registration import register_when_gymnasium_loads
from .rewards import OBJECTIVES, safety_penalty

# Below: the functions a student derives, the very lines the learner runs (Algorithm 1).
# ``mqteach.sof`` is the function; its module's other names: ``from mqteach.sof import``.
from .schedules import Constant, ExponentialDecay, LinearDecay, VisitCount
from .selection import (
    epsilon_greedy,
    epsilon_greedy_probs,
    greedy,
    greedy_probs,
    roulette,
    roulette_probs,
    softmax,
    softmax_probs,
)
from .sof import sof
from .td import td_update

__version__ = "0.1.0"

_LAZY = {
    "DriftGridEnv": "mqteach.env",
    "from_toy_text": "mqteach.toy_text",
    "train": "mqteach.learner",
    "TrainResult": "mqteach.learner",
    "train_linear": "mqteach.approx",
    "LinearResult": "mqteach.approx",
    "Agent": "mqteach.agent",
    "run_experiment": "mqteach.experiment",
    "as_mdp": "mqteach.momdp",
    "deterministic_front": "mqteach.pareto",
}


# Submodules loaded on first use: those with heavy imports (matplotlib, ipywidgets,
# gymnasium, numba, pymunk), and the measuring layer (exact measures, policy metrics,
# run summaries, the paper's claims): ``mqteach.metrics`` works without an import.
_LAZY_MODULES = {
    "measures",
    "metrics",
    "summary",
    "claims",
    "reach",
    "plotting",
    "widgets",
    "env",
    "toy_text",
    "learner",
    "experiment",
    "driftworld",
    "baselines",
    "validation",
    "kernel",
    "agent",
    "approx",
    "features",
}

# Gymnasium >= 1.0 reads no plugin entry points: gym.make's id is registered here, now
# if Gymnasium is loaded, else when it loads (mqteach.registration; imports nothing).
register_when_gymnasium_loads()


def __getattr__(name):
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    if name in _LAZY_MODULES:
        return import_module(f"mqteach.{name}")
    raise AttributeError(f"module 'mqteach' has no attribute {name!r}")


__all__ = [
    "ARROWS_8",
    "DEFAULT_GAMMA",
    "MOMDP",
    "MOVES_8",
    "NAMES_8",
    "OBJECTIVES",
    "GridWorld",
    "Outcomes",
    "ParetoFront",
    "Solution",
    "DriftGridEnv",
    "from_toy_text",
    "improper_states",
    "maps",
    "most_likely_path",
    "pareto_front",
    "policy_evaluation",
    "safety_penalty",
    "value_iteration",
    "train",
    "TrainResult",
    "train_linear",
    "LinearResult",
    "TrainConfig",
    "Agent",
    "run_experiment",
    "as_mdp",
    "deterministic_front",
    "measures",
    "metrics",
    "summary",
    "claims",
    "reach",
    "sof",
    "td_update",
    "greedy",
    "epsilon_greedy",
    "softmax",
    "roulette",
    "greedy_probs",
    "epsilon_greedy_probs",
    "softmax_probs",
    "roulette_probs",
    "Constant",
    "LinearDecay",
    "ExponentialDecay",
    "VisitCount",
]
