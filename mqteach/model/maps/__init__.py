"""Problem data: the maps the notebooks use and small models with known answers,
each with its reference.

* grids (:mod:`.grids`): Sutton and Barto's windy gridworld and the default map, a
  reconstruction of Wei and Ni (2019), Figure 2(a) (``grid.mdp.with_objective`` adds
  an objective, e.g. :func:`mqteach.model.energy.energy`).
* :func:`deep_sea_treasure` (Vamplew et al. 2011; convex values of Yang et al. 2019):
  two objectives, its published front :data:`DST_CONVEX_FRONT_099`.
* :func:`fruit_tree` (Yang et al. 2019): six objectives, every leaf on the convex
  coverage set (:func:`fruit_tree_front`).
* :func:`concave_front`: four states whose Pareto front has a policy no linear
  weight finds.
"""

from __future__ import annotations

from .concave import (
    CONCAVE_HIDDEN_ROUTE,
    CONCAVE_MOVES,
    CONCAVE_OBJECTIVES,
    CONCAVE_ROUTES,
    CONCAVE_STATES,
    concave_front,
    concave_route_values,
)
from .deep_sea_treasure import (
    DST_CONVEX_FRONT_099,
    DST_CONVEX_TREASURES,
    DST_MOVES,
    DST_OBJECTIVES,
    DST_ORIGINAL_TREASURES,
    DST_SIZE,
    DST_STEPS,
    DST_TREASURE_ROWS,
    deep_sea_treasure,
    deep_sea_treasure_front,
    dst_cells,
)
from .fruit_tree import (
    FRUIT_NUTRIENTS,
    FRUITS,
    FRUITS_DEPTH_5,
    FRUITS_DEPTH_6,
    fruit_tree,
    fruit_tree_front,
)
from .grids import (
    KING_OPTIMAL_STEPS,
    WEI_NI_CURRENT_COLS,
    WEI_NI_DRIFT_PROB,
    WEI_NI_MAP,
    WIND,
    WINDY_MAP,
    WINDY_OPTIMAL_STEPS,
    wei_ni_2019,
    windy_gridworld,
)

__all__ = [
    "CONCAVE_HIDDEN_ROUTE",
    "CONCAVE_MOVES",
    "CONCAVE_OBJECTIVES",
    "CONCAVE_ROUTES",
    "CONCAVE_STATES",
    "DST_CONVEX_FRONT_099",
    "DST_CONVEX_TREASURES",
    "DST_MOVES",
    "DST_OBJECTIVES",
    "DST_ORIGINAL_TREASURES",
    "DST_SIZE",
    "DST_STEPS",
    "DST_TREASURE_ROWS",
    "FRUITS",
    "FRUITS_DEPTH_5",
    "FRUITS_DEPTH_6",
    "FRUIT_NUTRIENTS",
    "KING_OPTIMAL_STEPS",
    "WEI_NI_CURRENT_COLS",
    "WEI_NI_DRIFT_PROB",
    "WEI_NI_MAP",
    "WIND",
    "WINDY_MAP",
    "WINDY_OPTIMAL_STEPS",
    "concave_front",
    "concave_route_values",
    "deep_sea_treasure",
    "deep_sea_treasure_front",
    "dst_cells",
    "fruit_tree",
    "fruit_tree_front",
    "wei_ni_2019",
    "windy_gridworld",
]
