"""Offline planning baselines that learned policies are compared against.

- :func:`baselines.astar.astar`: A* on a :class:`mqteach.GridWorld`, drift-free,
  with the MDP's own weighted objective (optimal; tested against
  :func:`baselines.dijkstra.dijkstra`).
- :func:`baselines.ompl_planners.plan_ompl`: OMPL's sampling-based planners in the
  continuous world (:class:`mqteach.continuous.ContinuousWorld`). Needs the ``ompl``
  wheel (Linux x86-64, macOS arm64); import it from its module, so that
  ``import baselines`` works everywhere.

Every planner returns a :class:`baselines.plan.Plan`. The names load on first use,
so the OMPL worker process (:mod:`baselines._ompl_solve`) imports neither mqteach
nor numpy.
"""

from importlib import import_module

_LAZY = {"Plan": "baselines.plan", "astar": "baselines.astar"}


def __getattr__(name):
    if name in _LAZY:
        value = getattr(import_module(_LAZY[name]), name)
        # importing baselines.astar binds the submodule to the name "astar": rebind
        globals()[name] = value
        return value
    raise AttributeError(f"module 'baselines' has no attribute {name!r}")


__all__ = ["Plan", "astar"]
