"""The Pareto front of linear trade-offs: the convex coverage set (CCS), exactly.

Optimistic linear support (Roijers, Whiteson and Oliehoek, 2015): keep the points
found so far, whose upper surface u(w) = max_v w . v is convex and piecewise linear
over the weight simplex. At every vertex ("corner weight") of that surface, solve
the scalarised MDP exactly. If no corner improves on u, the true surface (also
convex, and equal to u at all of u's vertices) equals u everywhere: the set is
complete. No grid of weights is involved.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ._checks import check_gamma
from .dp import DEFAULT_GAMMA, value_iteration
from .momdp import MOMDP

_TOL = 1e-7


@dataclass(frozen=True, eq=False)
class ParetoFront:
    """The CCS at the start state.

    Attributes:
        values: (n, m) expected vector returns from the start, sorted by objective 0.
        weights: (n, m) for each point, a weight at which its policy is optimal.
        policies: (n, S) a deterministic optimal policy reaching each point.
        solved: how many scalarised MDPs were solved to find and certify the set.
    """

    values: np.ndarray
    weights: np.ndarray
    policies: np.ndarray
    solved: int

    def __len__(self) -> int:
        return len(self.values)

    def weight_intervals(self) -> np.ndarray:
        """Two objectives only: (n, 2) the interval [low, high] of the weight ``w`` of
        objective 1 (weights ``(1 - w, w)``) on which each point is optimal.

        Neighbouring points a, b are worth the same where
        ``(1 - w) a_0 + w a_1 = (1 - w) b_0 + w b_1``, i.e.
        ``w = (a_0 - b_0) / ((a_0 - b_0) - (a_1 - b_1))``. Points are sorted by
        objective 0, so the first owns ``w`` up to 1 and the last from 0.
        """
        if self.values.shape[1] != 2:
            raise ValueError(
                f"weight_intervals needs two objectives, this front has {self.values.shape[1]}"
            )
        v = self.values
        a, b = v[1:], v[:-1]  # each point and the one before it (better in objective 1)
        cuts = (a[:, 0] - b[:, 0]) / ((a[:, 0] - b[:, 0]) - (a[:, 1] - b[:, 1]))
        edges = np.concatenate([[1.0], cuts, [0.0]])
        return np.stack([edges[1:], edges[:-1]], axis=1)

    def best_for(self, weights) -> int:
        """Index of the point that maximises ``weights . v``."""
        return int(np.argmax(self.values @ np.asarray(weights, dtype=float)))


def pareto_front(mdp: MOMDP, gamma: float = DEFAULT_GAMMA) -> ParetoFront:
    """Every point of the convex coverage set at the start, with weights and policies."""
    gamma = check_gamma(gamma)
    m = mdp.n_objectives
    start = mdp.start_distribution
    points: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # (value, weight, policy)
    checked: list[np.ndarray] = []
    solved = 0
    while True:
        values = np.array([v for v, _, _ in points]) if points else np.empty((0, m))
        todo = [w for w in corner_weights(values, m) if not any(np.allclose(w, c) for c in checked)]
        if not todo:
            break
        for w in todo:
            checked.append(w)
            sol = value_iteration(mdp, w, gamma)
            solved += 1
            v = start @ sol.V_vector
            current = max((w @ u for u, _, _ in points), default=-np.inf)
            if w @ v > current + _TOL * max(1.0, abs(current) if np.isfinite(current) else 1.0):
                points.append((v, w, sol.policy))
    keep = [
        i
        for i, (v, _, _) in enumerate(points)
        if not any(j != i and _dominates(u, v) for j, (u, _, _) in enumerate(points))
    ]
    keep.sort(key=lambda i: tuple(points[i][0]))
    return ParetoFront(
        values=np.array([points[i][0] for i in keep]),
        weights=np.array([points[i][1] for i in keep]),
        policies=np.array([points[i][2] for i in keep]),
        solved=solved,
    )


def corner_weights(values: np.ndarray, m: int) -> list[np.ndarray]:
    """The vertices of the upper surface ``max_v w . v`` over the weight simplex.

    With no points yet, the simplex's own vertices (one objective at a time).
    A vertex solves m linear equations: sum w = 1 plus m - 1 active constraints,
    each either ``w_k = 0`` or ``w . v_i = w . v_j`` for two points tied on top.
    """
    corners = [np.eye(m)[k] for k in range(m)]
    n = len(values)
    if n < 2:
        return corners
    pairs = list(itertools.combinations(range(n), 2))
    rows = [np.eye(m)[k] for k in range(m)]  # w_k = 0
    rows += [values[i] - values[j] for i, j in pairs]
    for combo in itertools.combinations(range(len(rows)), m - 1):
        A = np.vstack([np.ones(m)] + [rows[c] for c in combo])
        if abs(np.linalg.det(A)) < 1e-12:
            continue
        w = np.linalg.solve(A, np.eye(m)[0])
        if np.any(w < -1e-12):
            continue
        w = np.clip(w, 0.0, None)
        w /= w.sum()
        # A vertex of the surface: the tie it was built from must be on top.
        scores = values @ w
        top = scores.max()
        on_top = scores >= top - _TOL * max(1.0, abs(top))
        ties_ok = all(c < m or on_top[pairs[c - m][0]] and on_top[pairs[c - m][1]] for c in combo)
        if ties_ok and not any(np.allclose(w, c) for c in corners):
            corners.append(w)
    return corners


def _dominates(u: np.ndarray, v: np.ndarray) -> bool:
    return bool(np.all(u >= v - _TOL) and np.any(u > v + _TOL))
