"""Live controls for the notebooks (ipywidgets): slide, click, retrain, watch.

* :class:`WeightsExplorer`: the synthetic objective's weight against the exact
  optimum (policy, path, values, point on the convex coverage set).
* :class:`MapEditor`: click cells to make obstacles and danger, watch the optimal
  policy reroute.
* :class:`ExplorationLab`: strategy, epsilon, tau, alpha, gamma, episodes; retrain
  MQ-Learning and compare with the optimum.
* :class:`AgentPlayer`: step, run or play MQ-Learning one vector TD update at a time
  and watch the values fill in.
* :class:`DriftSideBySide`: a static plan and a learned policy in the same ocean
  current, animated side by side (built when *run* is pressed).
* :class:`OnDemand`: any of them built on a button's first press (dashboards).

Each is displayed as a notebook cell's value and works in JupyterLab and Voila;
each exposes the numbers it shows as attributes, so cells and tests can assert on
them. Importing this package imports ipywidgets and matplotlib.
"""

from __future__ import annotations

from .agent_player import AgentPlayer
from .drift_player import DriftSideBySide
from .lab import ExplorationLab
from .map_editor import MapEditor
from .on_demand import OnDemand
from .weights import WeightsExplorer

__all__ = [
    "AgentPlayer",
    "DriftSideBySide",
    "ExplorationLab",
    "MapEditor",
    "OnDemand",
    "WeightsExplorer",
]
