"""Live controls for the notebooks (ipywidgets): slide, click, retrain, watch.

* :class:`WeightsExplorer`: the synthetic objective's weight against the exact
  optimum (policy, path, values, point on the convex coverage set).
* :class:`MapEditor`: click cells to make obstacles and danger, watch the optimal
  policy reroute.
* :class:`ExplorationLab`: strategy, epsilon, tau, alpha, gamma, episodes; retrain
  MQ-Learning and compare with the optimum.

Each is displayed as a notebook cell's value and works in JupyterLab and Voila;
each exposes the numbers it shows as attributes, so cells and tests can assert on
them. Importing this package imports ipywidgets and matplotlib.
"""

from __future__ import annotations

from .lab import ExplorationLab
from .map_editor import MapEditor
from .weights import WeightsExplorer

__all__ = ["ExplorationLab", "MapEditor", "WeightsExplorer"]
