"""Offline planning baselines that learned policies are compared against.

- :func:`baselines.astar.astar`: A* on a :class:`mqteach.GridWorld`, drift-free,
  with the MDP's own weighted objective (optimal; tested against
  :func:`baselines.dijkstra.dijkstra`).
- :func:`baselines.ompl_planners.plan_ompl`: OMPL's sampling-based planners in the
  continuous world (:class:`mqteach.continuous.ContinuousWorld`). Needs the ``ompl``
  wheel (Linux x86-64, macOS arm64); import it from its module, so that
  ``import baselines`` works everywhere.

Every planner returns a :class:`baselines.plan.Plan`.
"""

from .astar import astar
from .plan import Plan

__all__ = ["Plan", "astar"]
