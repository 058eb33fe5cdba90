"""Exact measures of a policy on a known model: how long it takes, where it collides,
which states the model can reach at all.

These are facts about the model and a policy, computed without sampling (the
learners' results are graded against them in :mod:`mqteach.metrics` and
:mod:`mqteach.experiment`). They read the sparse outcomes ``mdp.outcomes`` only, so
they never build the dense (S, A, S) transition array.
"""

from __future__ import annotations

import numpy as np

from .dp import policy_matrix
from .gridworld import GridWorld
from .momdp import MOMDP

try:  # the model's one GridWorld-or-MOMDP dispatch (cached GridWorld.mdp)
    from .momdp import as_mdp
except ImportError:  # the same contract, uncached, until the model side provides it

    def as_mdp(model) -> MOMDP:
        """A GridWorld's MOMDP, or an MOMDP itself."""
        if isinstance(model, MOMDP):
            return model
        if isinstance(model, GridWorld):
            return model.to_mdp()
        raise TypeError(f"model must be a GridWorld or an MOMDP, got {type(model).__name__}")


def transition_matrix(mdp: MOMDP, policy, stop_at_terminal: bool = False):
    """(S, S) sparse ``P_pi[s, s'] = sum_a pi(a|s) P(s'|s, a)`` from the outcomes.

    ``policy``: (S,) actions or (S, A) probabilities. ``stop_at_terminal``: give
    terminal states no successors (the episode ends there); else their rows are the
    model's (ignored by every algorithm).
    """
    import scipy.sparse as sp

    out = mdp.outcomes
    S, A, K = out.next_state.shape
    pi = policy_matrix(policy, S, A)
    weight = pi[:, :, None] * out.prob  # (S, A, K): pi(a|s) P(k|s, a)
    if stop_at_terminal:
        weight[mdp.terminal] = 0.0
    rows = np.broadcast_to(np.arange(S)[:, None, None], weight.shape)
    keep = weight > 0
    # Two outcomes that enter one state are summed by the conversion to CSR.
    return sp.csr_matrix((weight[keep], (rows[keep], out.next_state[keep])), shape=(S, S))


def reachable_from(support, sources) -> np.ndarray:
    """(S,) bool: the states reached from the ``sources`` (S,) bool along the edges
    (nonzero entries) of the sparse ``support`` (S, S), the sources included: the
    closure of a graph, by one breadth-first search (from an extra node S with an
    edge to every source)."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import breadth_first_order

    g = sp.csr_matrix(support)
    S = g.shape[0]
    src = np.flatnonzero(sources)
    if len(src) == 0:
        return np.zeros(S, dtype=bool)
    indptr = np.append(g.indptr, g.indptr[-1] + len(src))
    indices = np.concatenate([g.indices, src])
    hub = sp.csr_matrix((np.ones(len(indices)), indices, indptr), shape=(S + 1, S + 1))
    seen = np.zeros(S + 1, dtype=bool)
    seen[breadth_first_order(hub, S, directed=True, return_predecessors=False)] = True
    return seen[:S]


def reachable_states(mdp: MOMDP) -> np.ndarray:
    """(S,) bool: the states some sequence of actions (and outcomes) reaches from the
    start (for a GridWorld's MOMDP, ``GridWorld.reachable``)."""
    S, A = mdp.n_states, mdp.n_actions
    uniform = np.full((S, A), 1.0 / A)
    return reachable_from(transition_matrix(mdp, uniform), mdp.start_distribution > 0)


def expected_steps(mdp: MOMDP, policy, start: int | None = None) -> float:
    """The exact expected number of steps from ``start`` (default: the model's start
    distribution) to a terminal state under a policy ((S,) actions or (S, A)
    probabilities): inf if it may never arrive.

    Solves (I - P_pi) x = 1 on the live states the policy reaches from the start: the
    policy evaluation of a reward of 1 per step with gamma = 1. The mean is finite
    exactly when every such state can still reach a terminal state.
    """
    import scipy.sparse as sp
    from scipy.sparse.linalg import spsolve

    P = transition_matrix(mdp, policy, stop_at_terminal=True)
    S = mdp.n_states
    starts = mdp.start_distribution if start is None else np.eye(S)[int(start)]
    seen = reachable_from(P, starts > 0)
    # States from which a terminal state can be reached: the closure of the reversed graph.
    arrives = reachable_from(P.T, mdp.terminal)
    if not arrives[seen].all():
        return float("inf")
    live = np.flatnonzero(seen & ~mdp.terminal)
    x = np.zeros(S)
    if len(live):
        A = sp.identity(len(live), format="csc") - P[live][:, live].tocsc()
        x[live] = spsolve(A, np.ones(len(live)))
    return float(starts @ x)


def path_collisions(mdp: MOMDP, policy, path) -> int:
    """Collisions along a path of states: each step uses the outcome of (s, policy[s])
    that leads to the next state (the most likely such outcome if several do)."""
    out = mdp.outcomes
    policy = np.asarray(policy)
    n = 0
    for s, t in zip(path[:-1], path[1:], strict=True):
        a = policy[s]
        match = (out.next_state[s, a] == t) & (out.prob[s, a] > 0)
        if match.any():
            k = int(np.argmax(np.where(match, out.prob[s, a], -1.0)))
            n += bool(out.collision[s, a, k])
    return n


__all__ = [
    "as_mdp",
    "expected_steps",
    "path_collisions",
    "reachable_from",
    "reachable_states",
    "transition_matrix",
]
